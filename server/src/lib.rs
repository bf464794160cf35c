//! The pawlink server: serves the operator page, speaks protocol v1 on `/ws`, arbitrates
//! control and drives a robot backend (the simulated Go1 by default).

pub mod arbiter;
