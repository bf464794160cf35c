//! The Go1 as the rest of pawlink knows it: one description of its body (from which the MJCF
//! for the simulation and the URDF for the viewer are rendered), its joint order and limits, leg
//! kinematics, the reference poses (stand, body pose), the joint-level behaviour controller and
//! its trot, the executive that runs them and the gestures for every joint-level backend, and
//! the interface every robot backend offers the server.

pub mod backend;
pub mod behaviour;
pub mod description;
pub mod executive;
pub mod gait;
pub mod geometry;
pub mod gesture;
pub mod joints;
pub mod kinematics;
pub mod mjcf;
pub mod poses;
pub mod righting;
pub mod urdf;
pub mod worker;

pub use backend::{Activity, BackendEnd, BackendGone, RobotCommand, RobotLink, RobotSnapshot, StampedCommand, link};
pub use description::{RobotDescription, go1};
pub use gesture::{
    Gesture, GestureController, GestureLibrary, GesturePhase, GestureStatus, GestureTiming, JointCommand, JointSensors,
};
pub use joints::{JointKind, Leg, NUM_JOINTS, NUM_LEGS};
pub use pawlink_protocol::LinkState;
pub use worker::Worker;

/// Path of the generated MJCF, relative to the repository root.
pub const MJCF_PATH: &str = "crates/sim/models/go1.xml";
/// Path of the generated URDF, relative to the repository root.
pub const URDF_PATH: &str = "static/robots/go1/go1.urdf";
