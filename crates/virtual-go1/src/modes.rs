//! The Go1's high-level modes, emulated with the simulated Go1's behaviours.

use pawlink_go1::HighCmd;
use pawlink_go1::high::{gait, mode};
use pawlink_robot::gait::SWING_HEIGHT;
use pawlink_robot::{Activity, RobotCommand, RobotSnapshot};

/// Turns the stream of HighCmds into behaviour changes: a behaviour starts when the mode (or,
/// when walking, the velocity; in mode 1, the body pose) changes, as on the robot.
#[derive(Debug, Default)]
pub struct ModeEmulator {
    mode: u8,
    /// The gait and the foot-raise delta (m) of the last walking command.
    gait_type: u8,
    foot_raise: f32,
    walk: Option<[f64; 3]>,
    /// The body pose last asked for in mode 1 (`None`: the plain stand).
    pose: Option<(f64, [f64; 3])>,
}

/// The speeds a gait allows (the HighCmd ranges of the protocol notes): forward, backward,
/// sideways m/s and turning rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
struct GaitLimits {
    forward: f64,
    backward: f64,
    sideways: f64,
    yaw: f64,
}

impl GaitLimits {
    /// A walking command's velocity `[vx, vy, yaw]` within the limits (a value that is not a
    /// number counts as zero).
    fn clamp(&self, cmd: &HighCmd) -> [f64; 3] {
        let finite = |v: f32| if v.is_finite() { f64::from(v) } else { 0.0 };
        [
            finite(cmd.velocity[0]).clamp(-self.backward, self.forward),
            finite(cmd.velocity[1]).clamp(-self.sideways, self.sideways),
            finite(cmd.yaw_speed).clamp(-self.yaw, self.yaw),
        ]
    }
}

/// The limits of `gait_type`: trot (1, and any other value), trot running (2), stairs (3).
/// The simulated dog trots in every gait; running only allows more speed than it reaches.
fn gait_limits(gait_type: u8) -> GaitLimits {
    match gait_type {
        gait::TROT_RUNNING => GaitLimits { forward: 3.5, backward: 2.5, sideways: 1.0, yaw: 4.0 },
        gait::CLIMB_STAIR => GaitLimits { forward: 0.25, backward: 0.2, sideways: 0.2, yaw: 0.7 },
        _ => GaitLimits { forward: 1.5, backward: 1.1, sideways: 1.0, yaw: 4.0 },
    }
}

/// The range of `footRaiseHeight`, a change of the swing height, m (PROTOCOL.md's notes: about
/// the Go1's 0.09 m; here about the simulated trot's own [`SWING_HEIGHT`]).
pub const FOOT_RAISE_RANGE: (f32, f32) = (-0.06, 0.03);

/// A body pose that differs from the one held by less than this (m or rad) is the same pose.
const POSE_RESOLUTION: f64 = 0.002;

impl ModeEmulator {
    /// The mode the robot reports.
    pub fn mode(&self) -> u8 {
        self.mode
    }

    /// The gait of the last walking command, as HighState reports it (0, idle, before any).
    pub fn gait_type(&self) -> u8 {
        self.gait_type
    }

    /// The foot-raise delta in effect, m, as HighState reports it.
    pub fn foot_raise(&self) -> f32 {
        self.foot_raise
    }

    /// The swing apex the walks use: the simulated trot's own plus the foot-raise delta, m.
    pub fn swing_height(&self) -> f64 {
        SWING_HEIGHT + f64::from(self.foot_raise)
    }

    /// The behaviour to start for this command, if any.
    pub fn on_command(&mut self, cmd: &HighCmd, robot: &RobotSnapshot) -> Option<RobotCommand> {
        // The jump turn and the raised leg are not played: a standing dog stays in mode 1 and
        // says so (from any other mode they change nothing).
        if matches!(cmd.mode, mode::JUMP_YAW | mode::STRAIGHT_HAND) {
            return None;
        }
        let previous = std::mem::replace(&mut self.mode, cmd.mode);
        match cmd.mode {
            mode::WALK => {
                self.gait_type = cmd.gait_type;
                if cmd.foot_raise_height.is_finite() {
                    self.foot_raise = cmd.foot_raise_height.clamp(FOOT_RAISE_RANGE.0, FOOT_RAISE_RANGE.1);
                }
                let velocity = gait_limits(cmd.gait_type).clamp(cmd);
                let standing = robot.activity != Activity::Damped;
                if standing && self.walk != Some(velocity) {
                    self.walk = Some(velocity);
                    self.pose = None;
                    let [vx, vy, yaw_rate] = velocity;
                    return Some(RobotCommand::Walk { vx, vy, yaw_rate });
                }
                None
            }
            // Leaving a walk or a stand-up, mode 1 first balances in the plain stand.
            mode::FORCE_STAND if matches!(previous, mode::WALK | mode::STAND_UP | mode::RECOVERY) => {
                self.start(RobotCommand::BalanceStand)
            }
            mode::FORCE_STAND => self.body_pose(cmd, robot),
            m if m == previous => None,
            // Both rise, a fallen dog first righting itself: switching between them goes on.
            mode::STAND_UP | mode::RECOVERY if matches!(previous, mode::STAND_UP | mode::RECOVERY) => None,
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
