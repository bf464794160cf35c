//! The pawlink server: serves the operator page, speaks protocol v1 on `/ws`, arbitrates
//! control and drives a robot backend (the simulated Go1 by default).
//!
//! Modules, one job each: [`arbiter`] decides, [`control`] is the actor that owns the arbiter
//! and the robot link, [`session`] runs one websocket connection, [`auth`] checks tokens,
//! [`limits`] guards the edge (Origin check, message rate),
//! [`assets`] serves the embedded page, [`app`] wires them into a running server.

pub mod app;
pub mod arbiter;
pub mod assets;
pub mod auth;
pub mod control;
pub mod eval;
pub mod event_log;
pub mod handover;
pub mod history;
pub mod limits;
pub mod pairing;
pub mod recorder;
pub mod robot_files;
pub mod session;
pub mod tls;

pub use app::{AppState, Go1Config, Go1Level, RobotKind, RunningServer, ServerConfig, start};
