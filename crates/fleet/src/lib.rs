//! pawlink's fleet: several dogs, each driven by its own `pawlink serve`, watched and stopped
//! from one staff page (`pawlink hub`) over Eclipse Zenoh. No relay of our own: Zenoh carries
//! every message, peer to peer on a LAN or through Zenoh routers across sites.
//!
//! Modules, one job each:
//! - [`keys`] names the key expressions under `pawlink/NAME/` and checks dog names;
//! - [`wire`] is what travels: a dog's status, an E-STOP request and its answer;
//! - [`network`] turns the command line's endpoints into a Zenoh configuration;
//! - [`member`] is a dog's side: it publishes and answers E-STOP requests;
//! - [`roster`] is the hub's side: it follows every dog, tells live from lost, and asks for
//!   E-STOPs.
//!
//! A dog obeys nothing from the fleet but E-STOP: the member declares one queryable, for it.

pub mod keys;
pub mod member;
pub mod network;
pub mod roster;
pub mod wire;

pub use keys::{DogName, InvalidName};
pub use network::{FleetNetwork, NetworkError};
pub use wire::{DogStatus, EstopAnswer, EstopRequest};
