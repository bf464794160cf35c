//! What the server is given to drive: a robot link, the worker behind it, and what that robot
//! can and cannot do. The server never chooses or builds a backend (the `pawlink` binary does:
//! the simulation, a Go1 over UDP or MQTT), so it builds without a simulator or ONNX Runtime.

use pawlink_robot::{Gesture, RobotLink};

/// Whatever runs the robot behind a [`RobotLink`] (a simulation thread, a UDP loop): kept
/// alive while the server runs, and dropped, which stops it, when the server is.
pub struct Worker {
    _guard: Box<dyn std::any::Any + Send>,
}

impl Worker {
    /// Keep `handle` (a thread's or a loop's guard) for as long as the server runs.
    pub fn new(handle: impl std::any::Any + Send) -> Self {
        Worker { _guard: Box::new(handle) }
    }
}

/// A robot ready to be driven.
pub struct Backend {
    /// Commands in, states out.
    pub link: RobotLink,
    /// What runs the robot.
    pub worker: Worker,
    /// The backend's kind as the event log records it (`sim`, `go1`).
    pub kind: &'static str,
    /// The robot's name as clients see it (`sim`, `go1`, `Go1 Air (MQTT)`).
    pub label: String,
    /// The social gestures it can perform.
    pub gestures: Vec<Gesture>,
    /// Why it cannot walk (refused with this reason), when it cannot.
    pub no_walking: Option<String>,
    /// Why it performs no social gestures (refused with this reason), when it cannot.
    pub no_gestures: Option<String>,
}

impl Backend {
    /// A backend of `kind` that walks, with the gestures given; its label is its kind.
    pub fn new(link: RobotLink, worker: Worker, kind: &'static str, gestures: Vec<Gesture>) -> Self {
        Backend { link, worker, kind, label: kind.to_owned(), gestures, no_walking: None, no_gestures: None }
    }
}
