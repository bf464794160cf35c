//! Social gestures as the robot backends see them: a gesture is a joint-level controller that a
//! backend runs at the controller's own period (the learned policies, in the `policies` crate),
//! with a settle → active → return schedule. The backends know nothing of ONNX: they ask a
//! [`GestureLibrary`] for a controller and feed it their sensors.

use std::fmt;

use crate::joints::NUM_JOINTS;

/// The robot's social gestures (the paper's G1–G5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gesture {
    /// Attract attention: three-leg stance, front-left paw raised.
    G1,
    /// Go left: the front-left leg raised and extended forward.
    G2,
    /// Go right: the front-right leg raised and extended forward.
    G3,
    /// Waiting: the front-left paw lifted and lowered rhythmically.
    G4,
    /// Waving: the front-left leg extended and swung gently.
    G5,
}

impl Gesture {
    /// Every gesture.
    pub const ALL: [Gesture; 5] = [Gesture::G1, Gesture::G2, Gesture::G3, Gesture::G4, Gesture::G5];

    /// `G1` … `G5`.
    pub fn name(self) -> &'static str {
        match self {
            Gesture::G1 => "G1",
            Gesture::G2 => "G2",
            Gesture::G3 => "G3",
            Gesture::G4 => "G4",
            Gesture::G5 => "G5",
        }
    }

    /// The gesture named `name` (`G1` … `G5`).
    pub fn from_name(name: &str) -> Option<Gesture> {
        Gesture::ALL.into_iter().find(|g| g.name() == name)
    }
}

impl fmt::Display for Gesture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a running gesture is in its schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GesturePhase {
    /// Blending from the pose the gesture started in into the controller's targets.
    Settling,
    /// The controller alone.
    Active,
    /// Blending back to the stand; the backend stands afterwards.
    Returning,
}

impl GesturePhase {
    /// `settling`, `active`, `returning`.
    pub fn name(self) -> &'static str {
        match self {
            GesturePhase::Settling => "settling",
            GesturePhase::Active => "active",
            GesturePhase::Returning => "returning",
        }
    }
}

/// A running gesture's name and phase, for the state stream.
#[derive(Debug, Clone, PartialEq)]
pub struct GestureStatus {
    /// Which gesture.
    pub gesture: Gesture,
    /// The controller (policy) behind it.
    pub policy: String,
    /// Where it is.
    pub phase: GesturePhase,
    /// Where the lifted foot is being sent, body frame, m, for a gesture that has such a target
    /// (G2/G3 pointing); `None` otherwise.
    pub foot_target_body: Option<[f64; 3]>,
}

/// What the robot reports that a joint-level controller may use: the real Go1's low-level
/// state has every one of these.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointSensors {
    /// Robot time, s.
    pub t: f64,
    /// IMU orientation (w, x, y, z).
    pub quat: [f64; 4],
    /// IMU angular velocity, body frame, rad/s.
    pub gyro: [f64; 3],
    /// IMU specific force (accelerometer), body frame, m/s².
    pub accel: [f64; 3],
    /// Joint positions, SDK order, rad.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub dq: [f64; NUM_JOINTS],
    /// Foot contact forces, N, SDK leg order.
    pub foot_force: [f64; 4],
}

/// PD targets for one control period: τ = kp (q* − q) − kd q̇, clamped to the torque limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCommand {
    /// Position targets, rad.
    pub q: [f64; NUM_JOINTS],
    /// Proportional gain, N·m/rad.
    pub kp: f64,
    /// Derivative gain, N·m·s/rad.
    pub kd: f64,
}

/// A running gesture: called once per `period()` with fresh sensors.
pub trait GestureController: Send {
    /// The gesture and its schedule position.
    fn status(&self) -> GestureStatus;
    /// Control period, s.
    fn period(&self) -> f64;
    /// Targets for the next period, or `None` once the gesture has returned to the stand.
    fn step(&mut self, sensors: &JointSensors) -> Result<Option<JointCommand>, String>;
    /// Cut the active phase short and return to the stand (STOP, or a new command).
    fn finish(&mut self);
}

/// Active time of a gesture when neither the caller nor the gesture says otherwise, s.
pub const DEFAULT_ACTIVE: f64 = 5.0;

/// How long a gesture's phases last, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GestureTiming {
    /// Blend into the policy.
    pub settle: f64,
    /// The policy alone; `None`: the gesture's own default ([`DEFAULT_ACTIVE`], or longer for
    /// a gesture that needs it, such as G4's 8 s).
    pub active: Option<f64>,
    /// Blend back to the stand, s, for a gesture without a set-down (one that has one sets the
    /// paw down and hands back to the stand controller).
    pub ret: f64,
}

impl Default for GestureTiming {
    fn default() -> Self {
        GestureTiming { settle: 0.5, active: None, ret: 1.0 }
    }
}

/// Where backends get gesture controllers from.
pub trait GestureLibrary: Send + Sync {
    /// The gestures this library can run.
    fn available(&self) -> Vec<Gesture>;
    /// Start `gesture` from the robot's present state.
    fn start(
        &self,
        gesture: Gesture,
        timing: GestureTiming,
        sensors: &JointSensors,
    ) -> Result<Box<dyn GestureController>, String>;
}
