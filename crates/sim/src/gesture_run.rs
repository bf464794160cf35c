//! A gesture controller running on the simulated Go1: called once per control period, its PD
//! targets turned into torques at every physics step (the low-level mode of the real Go1).

use pawlink_robot::{GestureController, GestureStatus, JointCommand, JointKind, NUM_JOINTS, RobotCommand};

use crate::physics::Physics;

/// The running gesture, the targets of its current period and what comes after it.
pub struct GestureRun {
    controller: Box<dyn GestureController>,
    gesture_command: RobotCommand,
    current: Option<JointCommand>,
    next_call: f64,
    pending: Option<RobotCommand>,
}

impl GestureRun {
    /// Start running `controller` at robot time `t`.
    pub fn new(controller: Box<dyn GestureController>, t: f64) -> Self {
        let gesture_command = RobotCommand::Gesture(controller.status().gesture);
        GestureRun { controller, gesture_command, current: None, next_call: t, pending: None }
    }

    /// Return to the stand now, then carry out `command`.
    pub fn finish_then(&mut self, command: RobotCommand) {
        self.controller.finish();
        self.pending = Some(command);
    }

    /// The command to carry out once the gesture has returned, if one came in meanwhile.
    pub fn into_pending(self) -> Option<RobotCommand> {
        self.pending
    }

    /// The command being executed (the gesture itself).
    pub fn command(&self) -> RobotCommand {
        self.gesture_command
    }

    /// Name, policy and phase.
    pub fn status(&self) -> GestureStatus {
        self.controller.status()
    }

    /// Torques for the next physics step; `None` once the gesture has ended.
    pub fn torques(&mut self, physics: &Physics) -> Result<Option<[f64; NUM_JOINTS]>, String> {
        let t = physics.time();
        // Half a physics step of slack keeps the call on the same step despite rounding.
        if self.current.is_none() || t + 0.5 * physics.timestep() >= self.next_call {
            self.current = self.controller.step(&physics.joint_sensors())?;
            self.next_call += self.controller.period();
        }
        let Some(command) = self.current else { return Ok(None) };
        let q = physics.joint_positions();
        let dq = physics.joint_velocities();
        let mut tau = [0.0; NUM_JOINTS];
        for i in 0..NUM_JOINTS {
            let limit = JointKind::ALL[i % 3].torque_limit();
            tau[i] = (command.kp * (command.q[i] - q[i]) - command.kd * dq[i]).clamp(-limit, limit);
        }
        Ok(Some(tau))
    }
}
