//! pawlink's wire protocol, version 1: the JSON messages exchanged over the `/ws` websocket
//! between browsers (or any client) and the server. Types only; no I/O. The prose
//! specification is `docs/protocol.md`.

pub mod command;
pub mod messages;
pub mod state;

pub use command::{Command, UnknownCommand};
pub use messages::{
    AckStatus, ClientMessage, CommandSource, DecodeError, ErrorCode, Event, EventKind, MAX_GESTURE_NAME, Role,
    ServerMessage, SourceKind, Welcome, decode_client,
};
pub use state::{
    BaseState, CRITICAL_BATTERY_PERCENT, FootState, GestureState, Health, JointState, LOW_BATTERY_PERCENT, LinkState,
    Mode, Motion, StateMessage,
};

/// Protocol version announced in `welcome`.
pub const PROTOCOL_VERSION: u32 = 1;
/// Largest client frame the server reads; larger frames close the connection (code 1009).
pub const MAX_FRAME_BYTES: usize = 64 * 1024;
/// Rate of the `state` stream, Hz.
pub const STATE_RATE_HZ: f64 = 50.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_message_has_the_contract_fields() {
        let state = StateMessage {
            t: 1.5,
            mode: Mode::Standing,
            motion: None,
            speed: 0.2,
            base: BaseState::default(),
            joints: JointState::default(),
            foot_force: [0.0; 4],
            feet: [FootState::default(); 4],
            gesture: None,
            operator_connected: true,
            robot: "sim".into(),
            command_latency_ms: Some(1.5),
            health: Health::default(),
            robot_link: LinkState::Connecting,
            robot_link_note: None,
            recording_failure: None,
        };
        let json = serde_json::to_value(ServerMessage::State(Box::new(state))).unwrap();
        assert_eq!(json["type"], "state");
        assert_eq!(json["mode"], "standing");
        assert!(json["motion"].is_null());
        for key in ["t", "speed", "base", "joints", "foot_force"] {
            assert!(json.get(key).is_some(), "{key}");
        }
        for key in ["pos", "quat", "rpy", "vel"] {
            assert!(json["base"].get(key).is_some(), "{key}");
        }
        assert_eq!(json["joints"]["q"].as_array().unwrap().len(), 12);
        assert_eq!(json["foot_force"].as_array().unwrap().len(), 4);
        assert_eq!(json["robot_link"], "connecting");
        assert!(json.get("robot_link_note").is_none(), "no note, no key");
    }
}
