//! The Unitree Go1's protocols, written from the facts in the project's protocol notes, and the
//! drivers that speak them. No simulator here: the virtual Go1 builds on this crate too.
//!
//! - The UDP protocol (legged SDK v3.8, Go1 firmware): byte-exact codecs for the four messages
//!   ([`high`], [`low`], [`common`]), the checksum and its "encrypted" variant, both accepted on
//!   receive ([`crc`]), and the vendor's safety helpers ([`safety`]).
//! - The consumer models' (Air, Pro) MQTT payloads ([`mqtt`]).
//! - The high-level driver ([`driver`]): sport mode over UDP, or for an Air or Pro idle HighCmds
//!   for the state and motions over the dog's MQTT broker ([`app_client`]).
//! - The low-level driver ([`low_driver`]) and the joint-mode backend on it ([`low_backend`]).
//! - What both drivers share: the link rule ([`link`]), their 2 ms pace ([`pace`]) and real-time
//!   scheduling ([`realtime`]).
//!
//! Everything on the wire is little-endian and packed. Decoders check length, head bytes and
//! CRC, and never panic on any input.

pub mod app_client;
pub mod common;
pub mod crc;
pub mod driver;
pub mod error;
pub mod high;
pub mod link;
pub mod low;
pub mod low_backend;
pub mod low_driver;
pub mod mqtt;
pub mod pace;
pub mod realtime;
pub mod safety;
mod wire;

pub use common::{Bms, HIGH_LEVEL, Header, Imu, LOW_LEVEL, MOTOR_SLOTS, MotorState};
pub use crc::CrcForm;
pub use error::DecodeError;
pub use high::{HIGH_CMD_LENGTH, HIGH_STATE_LENGTH, HighCmd, HighState};
pub use low::{LOW_CMD_LENGTH, LOW_STATE_LENGTH, LowCmd, LowState, MotorCmd};

/// Default address of the high-level controller on the robot's wired network.
pub const DEFAULT_HIGH_ADDR: &str = "192.168.123.161:8082";
/// Default address of a consumer Go1's (Air, Pro) MQTT broker, on the dog's Wi-Fi hotspot.
pub const DEFAULT_MQTT_ADDR: &str = "192.168.12.1:1883";
/// Default address of the low-level motor controller.
pub const DEFAULT_LOW_ADDR: &str = "192.168.123.10:8007";
