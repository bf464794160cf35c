//! The robot state streamed to every client, and the names of modes and motions.

use serde::{Deserialize, Serialize};

/// Base pose and velocity in the world frame (z up; metres, radians, m/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct BaseState {
    /// Position of the base frame, m.
    pub pos: [f64; 3],
    /// Orientation, quaternion w, x, y, z.
    pub quat: [f64; 4],
    /// Roll, pitch, yaw (z-y-x convention), rad.
    pub rpy: [f64; 3],
    /// Linear velocity, world frame, m/s.
    pub vel: [f64; 3],
    /// Angular velocity, body frame (what the IMU's gyroscope reads), rad/s.
    pub gyro: [f64; 3],
}

impl Default for BaseState {
    fn default() -> Self {
        BaseState { pos: [0.0; 3], quat: [1.0, 0.0, 0.0, 0.0], rpy: [0.0; 3], vel: [0.0; 3], gyro: [0.0; 3] }
    }
}

/// Joint positions (rad), velocities (rad/s) and torques (N·m) in the Unitree SDK order:
/// FR, FL, RR, RL legs × hip, thigh, calf.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct JointState {
    /// Positions.
    pub q: [f64; 12],
    /// Velocities.
    pub dq: [f64; 12],
    /// Torques.
    pub tau: [f64; 12],
}

/// The control mode of the robot as the arbiter sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Motors passive (damping only), e.g. after power-on or after an E-stop is cleared.
    Damped,
    /// Lying on the ground under position control.
    Lying,
    /// Between postures (standing up, sitting down) or stopped midway.
    Transition,
    /// Balanced four-leg stand.
    Standing,
    /// Walking or turning.
    Walking,
    /// Performing a social gesture (joint-level control by a learned policy).
    Gesturing,
    /// Emergency stop latched: damped, motion refused until RESET.
    Estop,
    /// A fault (fall, lost robot) latched: damped, motion refused until RESET.
    Fault,
}

impl Mode {
    /// Every mode.
    pub const ALL: [Mode; 8] = [
        Mode::Damped,
        Mode::Lying,
        Mode::Transition,
        Mode::Standing,
        Mode::Walking,
        Mode::Gesturing,
        Mode::Estop,
        Mode::Fault,
    ];

    /// The name on the wire (as serde writes it).
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Damped => "damped",
            Mode::Lying => "lying",
            Mode::Transition => "transition",
            Mode::Standing => "standing",
            Mode::Walking => "walking",
            Mode::Gesturing => "gesturing",
            Mode::Estop => "estop",
            Mode::Fault => "fault",
        }
    }
}

/// How the link between the server and the robot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum LinkState {
    /// No states from the robot yet, or states for less than a second: the motors stay damped,
    /// motion commands are refused, and a silence is no fault (the robot is still starting).
    #[default]
    Connecting,
    /// The robot has answered steadily: from now on a silence is a lost link (a latched fault).
    Up,
}

/// A motion the arbiter runs; at most one at a time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Rising to the stand.
    StandUp,
    /// Lowering to the ground.
    SitDown,
    /// Walking forward.
    WalkForward,
    /// Walking backward.
    WalkBackward,
    /// Turning left in place.
    TurnLeft,
    /// Turning right in place.
    TurnRight,
    /// A social gesture (G1 … G5); the state's `gesture` says which and where it is.
    Gesture,
}

impl Motion {
    /// Every variant, in declaration order.
    pub const ALL: [Motion; 7] = [
        Motion::StandUp,
        Motion::SitDown,
        Motion::WalkForward,
        Motion::WalkBackward,
        Motion::TurnLeft,
        Motion::TurnRight,
        Motion::Gesture,
    ];

    /// The name on the wire (as serde writes it).
    pub fn as_str(self) -> &'static str {
        match self {
            Motion::StandUp => "stand_up",
            Motion::SitDown => "sit_down",
            Motion::WalkForward => "walk_forward",
            Motion::WalkBackward => "walk_backward",
            Motion::TurnLeft => "turn_left",
            Motion::TurnRight => "turn_right",
            Motion::Gesture => "gesture",
        }
    }
}

/// One foot, from the joint angles and the base pose.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FootState {
    /// Centre of the foot in the body (trunk) frame, m.
    pub pos_body: [f64; 3],
    /// Height of the foot's sole above the ground plane (z = 0), m.
    pub height: f64,
}

/// The social gesture being performed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct GestureState {
    /// `G1` … `G5`.
    pub gesture: String,
    /// The policy performing it.
    pub policy: String,
    /// `settling`, `active` or `returning`.
    pub phase: String,
    /// Where the lifted foot is being sent, body frame, m (G2/G3 pointing); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub foot_target_body: Option<[f64; 3]>,
}

/// The robot's health: battery, temperatures, link quality. `None` where the backend cannot tell.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Health {
    /// Battery state of charge, %.
    pub battery_percent: Option<f64>,
    /// Battery voltage, V.
    pub battery_voltage: Option<f64>,
    /// Hottest battery sensor, °C.
    pub battery_temperature_c: Option<f64>,
    /// Hottest motor, °C.
    pub motor_temperature_max_c: Option<f64>,
    /// Commands without an answering state over the last second, %.
    pub link_loss_percent: Option<f64>,
}

/// Battery charge below which the page warns, %.
pub const LOW_BATTERY_PERCENT: f64 = 20.0;
/// Battery charge below which the robot sits down by itself, %.
pub const CRITICAL_BATTERY_PERCENT: f64 = 10.0;

/// The `state` message, streamed at 50 Hz.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct StateMessage {
    /// Robot time, s (simulation time for the simulated robot).
    pub t: f64,
    /// Control mode.
    pub mode: Mode,
    /// The running motion, if any.
    pub motion: Option<Motion>,
    /// Selected walking speed, m/s.
    pub speed: f64,
    /// Base pose and velocity.
    pub base: BaseState,
    /// Joint states.
    pub joints: JointState,
    /// Vertical foot contact forces, N, in leg order FR, FL, RR, RL.
    pub foot_force: [f64; 4],
    /// Foot positions (body frame) and heights above the ground, leg order FR, FL, RR, RL.
    pub feet: [FootState; 4],
    /// The social gesture being performed, if any.
    pub gesture: Option<GestureState>,
    /// Whether an operator is connected.
    pub operator_connected: bool,
    /// Which robot backend drives this state (`sim` or `go1`).
    pub robot: String,
    /// Milliseconds from the server receiving the latest robot command to the robot backend
    /// applying it.
    pub command_latency_ms: Option<f64>,
    /// Battery, temperatures, link.
    pub health: Health,
    /// Whether the robot's link is still connecting or up (a lost link is a fault: `mode`).
    #[serde(default)]
    pub robot_link: LinkState,
    /// While connecting: what the link is waiting for, for people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_link_note: Option<String>,
    /// Set once this run's recording could not be written (a full disk): why. The robot keeps
    /// being driven; only the recording stopped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recording_failure: Option<String>,
}
