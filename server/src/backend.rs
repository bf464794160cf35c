//! What the server is given to drive: a robot link, the worker behind it, and what that robot
//! can and cannot do. The server never chooses or builds a backend (the `pawlink` binary does:
//! the simulation, a Go1 over UDP or MQTT), so it builds without a simulator or ONNX Runtime.

use pawlink_robot::{Gesture, RobotLink, Worker};

/// A robot ready to be driven.
pub struct Backend {
    /// Commands in, states out.
    pub link: RobotLink,
    /// The thread that runs the robot (the simulation, a UDP loop): kept while the server
    /// runs, and dropped, which stops it, with the server.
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
