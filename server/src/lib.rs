//! The pawlink server: serves the operator page, speaks protocol v1 on `/ws`, arbitrates
//! control and drives the robot backend it is given ([`Backend`]: a robot link and its
//! worker; the `pawlink` binary builds the simulated or the real Go1's).
//!
//! Modules, one job each:
//! - [`app`] wires the parts into a running server (configuration, listeners), [`backend`] is
//!   what it is given to drive, and [`connections`] accepts and caps the connections;
//! - [`arbiter`] decides (one motion at a time, E-stop latched), and [`control`] is the actor
//!   that owns it, the robot link and the operator seat ([`handover`]: who holds control and
//!   handing it between pages), streaming states and events;
//! - [`session`] reads one websocket connection, [`outbox`] writes it;
//! - [`auth`] checks tokens, [`limits`] guards the edge (Origin, message rate), [`pairing`]
//!   and [`tls`] make LAN mode;
//! - [`event_log`] commits what happened (SQLite) and [`history`] shows it; [`recorder`]
//!   writes each run as MCAP, [`retention`] keeps the recordings within a budget, and
//!   [`foxglove`] serves the live session to Foxglove and Lichtblick;
//! - [`assets`] serves the embedded page and the generated assets (and keeps the file-path
//!   policy), [`robot_files`] the robot description;
//! - [`fleet_member`] joins a fleet over Zenoh (`--fleet`), and [`hub`] is the staff's page
//!   over the whole fleet (`pawlink hub`).

pub mod app;
pub mod arbiter;
pub mod assets;
pub mod auth;
pub mod backend;
pub mod connections;
pub mod control;
pub mod event_log;
pub mod fleet_member;
pub mod foxglove;
pub mod handover;
pub mod history;
pub mod hub;
pub mod limits;
pub mod outbox;
pub mod pairing;
pub mod recorder;
pub mod retention;
pub mod robot_files;
pub mod session;
pub mod tls;

pub use app::{AppState, RunningServer, ServerConfig, start};
pub use backend::Backend;
