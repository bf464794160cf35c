//! What travels on the fleet's keys, as JSON.

use pawlink_protocol::{Health, LinkState, Mode, Motion};
use serde::{Deserialize, Serialize};

/// A dog's summary for the fleet view, published at [`STATUS_RATE_HZ`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DogStatus {
    /// Robot time, s.
    pub t: f64,
    /// Control mode.
    pub mode: Mode,
    /// The running motion, if any.
    pub motion: Option<Motion>,
    /// The backend (`sim`, `Go1 Pro`, …).
    pub robot: String,
    /// The robot's link.
    pub robot_link: LinkState,
    /// Battery, temperatures, link quality.
    pub health: Health,
    /// Whether an operator's page holds control.
    pub operator_connected: bool,
    /// Base position, m, and orientation (w, x, y, z), for the tile's small 3D view.
    pub base_pos: [f64; 3],
    /// Base orientation, quaternion w, x, y, z.
    pub base_quat: [f64; 4],
    /// Joint positions, rad, leg order FR, FL, RR, RL.
    pub q: [f64; 12],
    /// Where the dog's own page is, as its server printed it (no token).
    pub page: Option<String>,
}

/// How often a dog publishes its [`DogStatus`], Hz.
pub const STATUS_RATE_HZ: f64 = 10.0;

/// An E-STOP asked of a dog by the hub.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstopRequest {
    /// The hub that asks (its name, for the dog's event log).
    pub hub: String,
    /// Who pressed it on the hub's page (or the API's caller).
    pub user: String,
}

/// The longest `hub` or `user` a dog writes into its log, bytes.
pub const MAX_WHO: usize = 64;

impl EstopRequest {
    /// Read a request; `None` for anything that is not one (the dog then still stops: see
    /// [`crate::member`]).
    pub fn parse(bytes: &[u8]) -> Option<Self> {
        let request: Self = serde_json::from_slice(bytes).ok()?;
        let fits = |s: &str| s.len() <= MAX_WHO && !s.chars().any(char::is_control);
        (fits(&request.hub) && fits(&request.user)).then_some(request)
    }
}

/// A dog's answer to an E-STOP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstopAnswer {
    /// The dog that answers.
    pub dog: String,
    /// Whether the arbiter took it (it always does while the server runs).
    pub accepted: bool,
    /// The arbiter's note or reason.
    pub reason: Option<String>,
    /// Robot time of the decision, s.
    pub t: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_are_bounded() {
        assert!(EstopRequest::parse(br#"{"hub":"office","user":"nurse"}"#).is_some());
        assert!(EstopRequest::parse(br#"{"hub":"office"}"#).is_none());
        assert!(EstopRequest::parse(br#"{"hub":"office","user":"x","extra":1}"#).is_none());
        assert!(EstopRequest::parse(br#"{"hub":"office","user":"a\nb"}"#).is_none());
        let long = format!(r#"{{"hub":"office","user":"{}"}}"#, "u".repeat(MAX_WHO + 1));
        assert!(EstopRequest::parse(long.as_bytes()).is_none());
        assert!(EstopRequest::parse(b"\xff").is_none());
    }
}
