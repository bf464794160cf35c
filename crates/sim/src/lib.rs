//! The simulated Go1: MuJoCo physics of the project's MJCF (`models/go1.xml`, generated from
//! `pawlink-robot`'s description) under the joint-level executive
//! (`pawlink_robot::executive`: the behaviour controller and the social gestures from a
//! [`pawlink_robot::GestureLibrary`], the one the Go1 in joint mode runs too), its motor targets
//! turned into PD torques at every physics step; run in real time on its own thread behind the
//! same [`pawlink_robot::RobotLink`] as the real robot.
//!
//! MuJoCo's shared library comes from its PyPI wheel (`cargo xtask setup`); the build links it
//! through `MUJOCO_DYNAMIC_LINK_DIR` and records an rpath.

pub mod battery;
pub mod disturbance;
pub mod physics;
pub mod rng;
pub mod runner;

pub use disturbance::{Disturbances, Push, SensorNoise};
pub use physics::{GO1_MJCF, NOMINAL_CONTACT_TIMECONST, Physics, PhysicsError, PhysicsParams};
pub use runner::{SimConfig, SimHandle, SimulatedGo1, spawn, spawn_with_gestures};
