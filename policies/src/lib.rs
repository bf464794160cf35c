//! The learned social gestures at run time: a policy's manifest (checked against the robot), its
//! observation built from the robot's sensors, ONNX inference, the post-processing of actions
//! into safe joint targets, and the settle → active → return schedule that wraps a policy into
//! a gesture a backend can run.
//!
//! Observation and action conventions are those of `policies/train`; the parity test replays
//! vectors written by the Python side.

pub mod action;
pub mod library;
pub mod manifest;
pub mod mirror;
pub mod observation;
pub mod onnx;
pub mod placement;
pub mod player;
pub mod policy;

pub use library::PolicyLibrary;
pub use manifest::{Manifest, ManifestError, RobotSpec};
pub use policy::Policy;
