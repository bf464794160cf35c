//! The Go1's high-level modes, emulated with the simulated Go1's behaviours.

use pawlink_go1::HighCmd;
use pawlink_go1::high::mode;
use pawlink_robot::{Activity, RobotCommand, RobotSnapshot};

/// Turns the stream of HighCmds into behaviour changes: a behaviour starts when the mode (or,
/// when walking, the velocity; in mode 1, the body pose) changes, as on the robot.
#[derive(Debug, Default)]
pub struct ModeEmulator {
    mode: u8,
    walk: Option<(f64, f64)>,
    /// The body pose last asked for in mode 1 (`None`: the plain stand).
    pose: Option<(f64, [f64; 3])>,
}

/// A body pose that differs from the one held by less than this (m or rad) is the same pose.
const POSE_RESOLUTION: f64 = 0.002;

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
                    self.pose = None;
                    return Some(RobotCommand::Walk { vx: velocity.0, yaw_rate: velocity.1 });
                }
                None
            }
            // Leaving a walk or a stand-up, mode 1 first balances in the plain stand.
            mode::FORCE_STAND if matches!(previous, mode::WALK | mode::STAND_UP | mode::RECOVERY) => {
                self.start(RobotCommand::BalanceStand)
            }
            mode::FORCE_STAND => self.body_pose(cmd, robot),
            m if m == previous => None,
            mode::STAND_UP | mode::RECOVERY => self.start(RobotCommand::StandUp),
            mode::STAND_DOWN => self.start(RobotCommand::LieDown),
            mode::DAMPING => self.start(RobotCommand::Damp),
            // Idle holds the plain stand; from lying or damping it does nothing.
            mode::IDLE if matches!(previous, mode::WALK | mode::STAND_UP | mode::RECOVERY) || self.pose.is_some() => {
                self.start(RobotCommand::BalanceStand)
            }
            _ => None,
        }
    }

    /// Mode 1 on a dog that stands still: follow `bodyHeight` and `euler` once they change.
    fn body_pose(&mut self, cmd: &HighCmd, robot: &RobotSnapshot) -> Option<RobotCommand> {
        // A pose changed while the last one is still being taken is followed at once.
        let standing = match robot.command {
            Some(RobotCommand::BodyPose { .. }) => robot.activity != Activity::Damped,
            Some(RobotCommand::StandUp | RobotCommand::BalanceStand) => robot.activity == Activity::Holding,
            _ => false,
        };
        if !standing {
            return None;
        }
        let asked = (f64::from(cmd.body_height), cmd.euler.map(f64::from));
        let held = self.pose.unwrap_or((0.0, [0.0; 3]));
        let moved =
            (asked.0 - held.0).abs().max(asked.1.iter().zip(held.1).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
        if moved < POSE_RESOLUTION {
            return None;
        }
        self.pose = Some(asked);
        Some(RobotCommand::BodyPose { height: asked.0, rpy: asked.1 })
    }

    fn start(&mut self, command: RobotCommand) -> Option<RobotCommand> {
        self.walk = None;
        self.pose = None;
        Some(command)
    }
}
