//! The simulated Go1: MuJoCo physics of the project's MJCF (`models/go1.xml`, generated from
//! `pawlink-robot`'s description) and the joint-level behaviour controller
//! (`pawlink_robot::behaviour`), run in real time on its own thread behind the same [`pawlink_robot::RobotLink`] as the real
//! robot. Social gestures run as joint-level controllers from a
//! [`pawlink_robot::GestureLibrary`] (the learned policies), at their own period, with PD
//! torques at every physics step (`gesture_run`).
//!
//! MuJoCo's shared library comes from its PyPI wheel (`cargo xtask setup`); the build links it
//! through `MUJOCO_DYNAMIC_LINK_DIR` and records an rpath.

pub mod battery;
pub mod gesture_run;
pub mod physics;
pub mod runner;

pub use physics::{GO1_MJCF, Physics, PhysicsError, PhysicsParams};
pub use runner::{SimConfig, SimHandle, SimulatedGo1, spawn, spawn_with_gestures};
