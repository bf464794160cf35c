//! The robot backend interface: what the server asks of a robot, real or simulated, and what
//! it hears back. A backend runs on its own thread (it owns the hardware link or the physics)
//! and is reached through a [`RobotLink`].

use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use pawlink_protocol::{BaseState, Health, JointState, LinkState};

use crate::gesture::{Gesture, GestureStatus};

/// A high-level behaviour request, the vocabulary shared by the simulated and the real Go1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobotCommand {
    /// Rise from wherever the legs are to the balanced four-leg stand.
    StandUp,
    /// Lower the body to lie on the ground (the Go1's "stand down"), legs folded.
    LieDown,
    /// Hold the balanced stand (stops walking).
    BalanceStand,
    /// Freeze the joints where they are now (stops a posture transition midway).
    HoldPose,
    /// Stand with the trunk raised or lowered and turned, the feet staying where they are (the
    /// Go1's sport mode 1 with `bodyHeight` and `euler`; [`crate::poses::body_pose`]). From a
    /// walk it first stops, as [`RobotCommand::BalanceStand`]: ask again once standing.
    BodyPose {
        /// Trunk height above the stand's, m (negative: lower; −0.13…0.03).
        height: f64,
        /// Roll, pitch, yaw of the trunk, rad (±0.75, ±0.75, ±0.6).
        rpy: [f64; 3],
    },
    /// Walk with a body-frame velocity command.
    Walk {
        /// Forward speed, m/s (negative: backwards).
        vx: f64,
        /// Sideways speed, m/s (positive: left; a side step).
        vy: f64,
        /// Yaw rate, rad/s (positive: left).
        yaw_rate: f64,
    },
    /// Motors passive with joint damping only: the robot folds down softly.
    Damp,
    /// Run a social gesture from the stand (settle → active → return, then stand).
    Gesture(Gesture),
}

/// A command with the moment the server received the request that caused it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedCommand {
    /// The command.
    pub command: RobotCommand,
    /// When the server received it (for the command latency).
    pub received_at: Instant,
}

/// What the robot is doing, as the backend reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Activity {
    /// Damped (passive) motors.
    #[default]
    Damped,
    /// Moving to a posture.
    Transition,
    /// Holding a posture after a finished transition.
    Holding,
    /// Walking.
    Walking,
    /// Running a social gesture.
    Gesturing,
}

/// A consistent sample of the robot's state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotSnapshot {
    /// Robot time, seconds (simulation time for the simulated Go1).
    pub t: f64,
    /// Base pose and velocity, world frame.
    pub base: BaseState,
    /// Joint positions, velocities and torques, SDK order.
    pub joints: JointState,
    /// Vertical foot contact forces, N, SDK leg order.
    pub foot_force: [f64; 4],
    /// The command the backend is executing.
    pub command: Option<RobotCommand>,
    /// What that command has reached.
    pub activity: Activity,
    /// How many commands the backend has applied since it started: lets the server tell a
    /// report about its latest command from one about an earlier command.
    pub commands_applied: u64,
    /// A fault the backend detected (fall, lost link); the backend damps the robot itself.
    pub fault: Option<String>,
    /// Time from the server receiving the latest command to the backend applying it.
    pub last_command_latency: Option<Duration>,
    /// Battery, temperatures, link.
    pub health: Health,
    /// The running social gesture, if any.
    pub gesture: Option<GestureStatus>,
    /// Whether the link to the robot is up or still connecting (the default, until the backend
    /// has said otherwise; the simulation is always up).
    pub link: LinkState,
    /// While connecting: what the link is waiting for, for people.
    pub link_note: Option<String>,
    /// The model the robot says it is (a consumer Go1's `firmware/version`: `Go1 Pro`), where
    /// it says.
    pub reported_model: Option<String>,
}

/// The server's end of a running backend.
#[derive(Debug, Clone)]
pub struct RobotLink {
    commands: mpsc::Sender<StampedCommand>,
    latest: Arc<Mutex<RobotSnapshot>>,
}

/// The backend's end: it receives commands and publishes snapshots.
#[derive(Debug)]
pub struct BackendEnd {
    /// Incoming commands, to be drained every control cycle.
    pub commands: mpsc::Receiver<StampedCommand>,
    latest: Arc<Mutex<RobotSnapshot>>,
}

/// A connected pair of ends.
pub fn link() -> (RobotLink, BackendEnd) {
    let (tx, rx) = mpsc::channel();
    let latest = Arc::new(Mutex::new(RobotSnapshot::default()));
    (RobotLink { commands: tx, latest: latest.clone() }, BackendEnd { commands: rx, latest })
}

/// The backend has stopped (its thread ended).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BackendGone;

impl std::fmt::Display for BackendGone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the robot backend is not running")
    }
}

impl std::error::Error for BackendGone {}

impl RobotLink {
    /// Send a command caused by a request received at `received_at`; it is applied at the
    /// backend's next control cycle.
    pub fn send(&self, command: RobotCommand, received_at: Instant) -> Result<(), BackendGone> {
        self.commands.send(StampedCommand { command, received_at }).map_err(|_| BackendGone)
    }

    /// The most recent snapshot.
    pub fn snapshot(&self) -> RobotSnapshot {
        self.latest.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

impl BackendEnd {
    /// Publish a new snapshot.
    pub fn publish(&self, snapshot: &RobotSnapshot) {
        self.latest.lock().unwrap_or_else(|e| e.into_inner()).clone_from(snapshot);
    }
}
