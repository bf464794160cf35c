//! The Go1's high-level modes, emulated with the simulated Go1's behaviours.

use pawlink_go1::HighCmd;
use pawlink_go1::high::mode;
use pawlink_robot::{Activity, RobotCommand, RobotSnapshot};

/// Turns the stream of HighCmds into behaviour changes: a behaviour starts when the mode (or,
/// when walking, the velocity) changes, as on the robot.
#[derive(Debug, Default)]
pub struct ModeEmulator {
    mode: u8,
    walk: Option<(f64, f64)>,
}

impl ModeEmulator {
    /// The mode the robot reports.
    pub fn mode(&self) -> u8 {
        self.mode
    }

    /// The behaviour to start for this command, if any.
    pub fn on_command(&mut self, cmd: &HighCmd, robot: &RobotSnapshot) -> Option<RobotCommand> {
        let previous = std::mem::replace(&mut self.mode, cmd.mode);
        match cmd.mode {
            mode::WALK => {
                let velocity = (f64::from(cmd.velocity[0]), f64::from(cmd.yaw_speed));
                let standing = robot.activity != Activity::Damped;
                if standing && self.walk != Some(velocity) {
                    self.walk = Some(velocity);
                    return Some(RobotCommand::Walk { vx: velocity.0, yaw_rate: velocity.1 });
                }
                None
            }
            m if m == previous => None,
            mode::STAND_UP | mode::RECOVERY => self.start(RobotCommand::StandUp),
            mode::STAND_DOWN => self.start(RobotCommand::LieDown),
            mode::DAMPING => self.start(RobotCommand::Damp),
            // Idle and force stand hold the stand; from lying or damping they do nothing.
            mode::IDLE | mode::FORCE_STAND if matches!(previous, mode::WALK | mode::STAND_UP | mode::RECOVERY) => {
                self.start(RobotCommand::BalanceStand)
            }
            _ => None,
        }
    }

    fn start(&mut self, command: RobotCommand) -> Option<RobotCommand> {
        self.walk = None;
        Some(command)
    }
}
