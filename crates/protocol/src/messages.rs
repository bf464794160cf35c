//! Client and server messages, and decoding of client frames with precise errors.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::command::Command;
use crate::state::{Mode, Motion, StateMessage};

/// The role a client asks for in its `hello`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Controls the robot; one at a time; needs the operator token.
    Operator,
    /// Watches; may send only `ESTOP`.
    Viewer,
}

/// A message from a client.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ClientMessage {
    /// First message of every connection.
    Hello {
        /// Requested role.
        role: Role,
        /// Operator (or, off loopback, viewer) token.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        token: Option<String>,
        /// The client's script will send a [`ClientMessage::Beat`] every 100 ms: for such an
        /// operator the server stops a running motion when its script goes silent for 500 ms
        /// (a frozen or hidden tab), even while the connection still answers pings.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        heartbeat: bool,
    },
    /// The heartbeat of a client that declared one in its hello; nothing answers it.
    Beat,
    /// A robot command; answered by an `ack` with the same id.
    Command {
        /// Client-chosen id echoed in the ack.
        id: u64,
        /// The command.
        command: Command,
        /// Where it came from (for the event log); optional.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        source: Option<CommandSource>,
    },
    /// From a viewer holding the operator link while someone else operates: ask the operator to
    /// hand over control (answered by `role_changed`, or an error if they keep it).
    RequestControl {
        /// The operator token.
        token: String,
    },
    /// From the operator: the answer to a `handover_request`.
    Handover {
        /// The client that asked.
        to: u64,
        /// Hand over (`true`) or keep control.
        accept: bool,
    },
}

/// What made a client send a command: a button, a key, or a recognised gesture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceKind {
    /// A button on the page.
    Button,
    /// A keyboard shortcut.
    Key,
    /// A hand or head gesture seen by the camera.
    Gesture,
}

/// Where a command came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandSource {
    /// Button, key or gesture.
    pub kind: SourceKind,
    /// The recognised gesture (`OPEN_PALM`, `NOD`, …), for a gesture: at most
    /// [`MAX_GESTURE_NAME`] letters, digits and `_`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gesture: Option<String>,
    /// Camera frame → command sent, ms, for a gesture.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub latency_ms: Option<f64>,
}

/// Longest gesture name a command's source may carry.
pub const MAX_GESTURE_NAME: usize = 32;

impl CommandSource {
    /// Why this source is not acceptable, if it is not.
    fn problem(&self) -> Option<&'static str> {
        if let Some(name) = &self.gesture
            && (name.len() > MAX_GESTURE_NAME || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
        {
            return Some("source.gesture must be at most 32 letters, digits or _");
        }
        if self.latency_ms.is_some_and(|ms| !(ms.is_finite() && (0.0..=60_000.0).contains(&ms))) {
            return Some("source.latency_ms must be a number of milliseconds from 0 to 60000");
        }
        None
    }
}

/// Outcome of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AckStatus {
    /// The arbiter took the command.
    Accepted,
    /// The arbiter refused it; `reason` says why.
    Rejected,
}

/// What an `event` reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A motion began.
    MotionStarted,
    /// A motion reached its goal (or a walk timed out and stopped).
    MotionFinished,
    /// A motion was ended by another command, an E-stop, a fault or the operator leaving.
    MotionInterrupted,
    /// The E-stop latched.
    EstopLatched,
    /// The E-stop or fault was cleared by RESET.
    EstopCleared,
    /// The robot reported a fault; it is damped.
    Fault,
    /// The walking speed changed.
    SpeedChanged,
    /// The battery is low (a warning) or critical (the robot sits down).
    LowBattery,
    /// An operator took control.
    OperatorConnected,
    /// The operator left; the robot stopped.
    OperatorDisconnected,
    /// The operator's page declared a heartbeat and went silent for 500 ms: a running motion
    /// was stopped (the page keeps control).
    HeartbeatLost,
    /// This run's recording could not be written and stopped (`detail` says why); the robot
    /// keeps being driven.
    RecordingFailed,
}

impl EventKind {
    /// Every variant, in declaration order.
    pub const ALL: [EventKind; 12] = [
        EventKind::MotionStarted,
        EventKind::MotionFinished,
        EventKind::MotionInterrupted,
        EventKind::EstopLatched,
        EventKind::EstopCleared,
        EventKind::Fault,
        EventKind::SpeedChanged,
        EventKind::LowBattery,
        EventKind::OperatorConnected,
        EventKind::OperatorDisconnected,
        EventKind::HeartbeatLost,
        EventKind::RecordingFailed,
    ];

    /// The name on the wire (as serde writes it).
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::MotionStarted => "motion_started",
            EventKind::MotionFinished => "motion_finished",
            EventKind::MotionInterrupted => "motion_interrupted",
            EventKind::EstopLatched => "estop_latched",
            EventKind::EstopCleared => "estop_cleared",
            EventKind::Fault => "fault",
            EventKind::SpeedChanged => "speed_changed",
            EventKind::LowBattery => "low_battery",
            EventKind::OperatorConnected => "operator_connected",
            EventKind::OperatorDisconnected => "operator_disconnected",
            EventKind::HeartbeatLost => "heartbeat_lost",
            EventKind::RecordingFailed => "recording_failed",
        }
    }
}

/// A machine-readable error code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorCode {
    /// The frame is not JSON (or not a JSON object).
    BadJson,
    /// The JSON lacks a field or has one of the wrong type.
    BadMessage,
    /// `type` names no client message.
    UnknownType,
    /// `command` names no command.
    UnknownCommand,
    /// The first message must be `hello`.
    HelloRequired,
    /// `hello` was already sent on this connection.
    AlreadyGreeted,
    /// The client's role may not do this (viewers may send only ESTOP).
    NotAllowed,
    /// Binary frames are not part of the protocol.
    BinaryNotSupported,
    /// The `hello` carried no token or a wrong one for the role.
    Unauthorized,
    /// Another operator holds control.
    ControlHeld,
    /// The client sends more messages than the server takes (20 a second, bursts of 40); the
    /// message was dropped.
    RateLimited,
    /// In LAN mode a viewer needs a pairing of its own: enter the code shown on the operator's
    /// page (`POST /pair`).
    PairingRequired,
    /// The server holds as many viewer sessions as it takes (from this address, or in all).
    TooManySessions,
}

impl ErrorCode {
    /// Every variant, in declaration order.
    pub const ALL: [ErrorCode; 13] = [
        ErrorCode::BadJson,
        ErrorCode::BadMessage,
        ErrorCode::UnknownType,
        ErrorCode::UnknownCommand,
        ErrorCode::HelloRequired,
        ErrorCode::AlreadyGreeted,
        ErrorCode::NotAllowed,
        ErrorCode::BinaryNotSupported,
        ErrorCode::Unauthorized,
        ErrorCode::ControlHeld,
        ErrorCode::RateLimited,
        ErrorCode::PairingRequired,
        ErrorCode::TooManySessions,
    ];

    /// The name on the wire (as serde writes it).
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorCode::BadJson => "bad_json",
            ErrorCode::BadMessage => "bad_message",
            ErrorCode::UnknownType => "unknown_type",
            ErrorCode::UnknownCommand => "unknown_command",
            ErrorCode::HelloRequired => "hello_required",
            ErrorCode::AlreadyGreeted => "already_greeted",
            ErrorCode::NotAllowed => "not_allowed",
            ErrorCode::BinaryNotSupported => "binary_not_supported",
            ErrorCode::Unauthorized => "unauthorized",
            ErrorCode::ControlHeld => "control_held",
            ErrorCode::RateLimited => "rate_limited",
            ErrorCode::PairingRequired => "pairing_required",
            ErrorCode::TooManySessions => "too_many_sessions",
        }
    }
}

/// A message from the server.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// Answer to a valid `hello`.
    Welcome(Welcome),
    /// Answer to every `command`.
    Ack {
        /// The command's id.
        id: u64,
        /// Accepted or rejected.
        status: AckStatus,
        /// Why it was rejected (or a note on an accepted one), for people.
        reason: Option<String>,
    },
    /// Robot state, 50 Hz (boxed: it is by far the largest message).
    State(Box<StateMessage>),
    /// Something happened.
    Event(Event),
    /// To the operator: another page with the operator link asks for control.
    HandoverRequest {
        /// The client asking.
        from: u64,
        /// Its address.
        peer: String,
    },
    /// This connection's role changed (a handover): the page now operates, or only watches.
    RoleChanged {
        /// The new role.
        role: Role,
        /// Why, for people.
        detail: String,
    },
    /// To the operator of a server in LAN mode: the code a supervisor's browser must enter to
    /// pair; sent after `welcome` and whenever it changes.
    Pairing {
        /// Six digits.
        code: String,
        /// Seconds until it is replaced.
        expires_in_s: f64,
        /// Codes replaced so far in this run because ten wrong ones were tried in all (someone
        /// may be guessing): the page warns when this grows.
        #[serde(default)]
        guessed: u32,
    },
    /// The client sent something the server cannot take; nothing changed.
    Error {
        /// What kind of error.
        code: ErrorCode,
        /// For people.
        message: String,
    },
}

/// Contents of `welcome`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Welcome {
    /// Protocol version ([`crate::PROTOCOL_VERSION`]).
    pub protocol: u32,
    /// This connection's id.
    pub client_id: u64,
    /// Granted role.
    pub role: Role,
    /// Robot backend (`sim` or `go1`).
    pub robot: String,
    /// Speed levels the operator can choose, m/s.
    pub speed_levels: Vec<f64>,
    /// Seconds after which a walk without a renewed command stops by itself.
    pub walk_timeout_s: f64,
    /// The social gestures this robot can perform (`G1` …).
    #[serde(default)]
    pub gestures: Vec<String>,
}

/// Contents of `event`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Event {
    /// Robot time, s.
    pub t: f64,
    /// What happened.
    pub event: EventKind,
    /// The motion concerned, if any.
    pub motion: Option<Motion>,
    /// The mode after the event.
    pub mode: Mode,
    /// Detail for people.
    pub detail: Option<String>,
}

/// Why a client frame could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeError {
    /// Error code to send back.
    pub code: ErrorCode,
    /// For people.
    pub message: String,
    /// The command id, when the frame was a command with a readable id (it still gets an ack).
    pub command_id: Option<u64>,
}

impl DecodeError {
    fn new(code: ErrorCode, message: impl Into<String>) -> Self {
        DecodeError { code, message: message.into(), command_id: None }
    }

    /// The `error` message for this failure.
    pub fn to_message(&self) -> ServerMessage {
        ServerMessage::Error { code: self.code, message: self.message.clone() }
    }
}

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}: {}", self.code, self.message)
    }
}

impl std::error::Error for DecodeError {}

/// Decode one client text frame.
pub fn decode_client(text: &str) -> Result<ClientMessage, DecodeError> {
    let value: Value =
        serde_json::from_str(text).map_err(|e| DecodeError::new(ErrorCode::BadJson, format!("not valid JSON: {e}")))?;
    let object = value.as_object().ok_or_else(|| DecodeError::new(ErrorCode::BadJson, "expected a JSON object"))?;
    let kind = match object.get("type") {
        Some(Value::String(kind)) => kind.as_str(),
        Some(_) => return Err(DecodeError::new(ErrorCode::BadMessage, "\"type\" must be a string")),
        None => return Err(DecodeError::new(ErrorCode::BadMessage, "missing \"type\"")),
    };
    match kind {
        "hello" => serde_json::from_value(value.clone())
            .map_err(|e| DecodeError::new(ErrorCode::BadMessage, format!("bad hello: {e}"))),
        "command" => decode_command(object),
        "beat" => Ok(ClientMessage::Beat),
        "request_control" | "handover" => serde_json::from_value(value.clone())
            .map_err(|e| DecodeError::new(ErrorCode::BadMessage, format!("bad {kind}: {e}"))),
        other => Err(DecodeError::new(ErrorCode::UnknownType, format!("unknown message type {other:?}"))),
    }
}

fn decode_command(object: &serde_json::Map<String, Value>) -> Result<ClientMessage, DecodeError> {
    let id = object
        .get("id")
        .and_then(Value::as_u64)
        .ok_or_else(|| DecodeError::new(ErrorCode::BadMessage, "command needs an unsigned integer \"id\""))?;
    let name = object.get("command").and_then(Value::as_str).ok_or_else(|| DecodeError {
        command_id: Some(id),
        ..DecodeError::new(ErrorCode::BadMessage, "command needs a string \"command\"")
    })?;
    let command = name.parse::<Command>().map_err(|e| DecodeError {
        command_id: Some(id),
        ..DecodeError::new(ErrorCode::UnknownCommand, e.to_string())
    })?;
    let source = match object.get("source") {
        None | Some(Value::Null) => None,
        Some(value) => {
            let bad = |message: String| DecodeError {
                command_id: Some(id),
                ..DecodeError::new(ErrorCode::BadMessage, message)
            };
            let source: CommandSource =
                serde_json::from_value(value.clone()).map_err(|e| bad(format!("bad command source: {e}")))?;
            if let Some(problem) = source.problem() {
                return Err(bad(problem.to_owned()));
            }
            Some(source)
        }
    };
    Ok(ClientMessage::Command { id, command, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_hello_and_command() {
        assert_eq!(
            decode_client(r#"{"type":"hello","role":"operator","token":"abc"}"#).unwrap(),
            ClientMessage::Hello { role: Role::Operator, token: Some("abc".into()), heartbeat: false }
        );
        assert_eq!(
            decode_client(r#"{"type":"hello","role":"viewer"}"#).unwrap(),
            ClientMessage::Hello { role: Role::Viewer, token: None, heartbeat: false }
        );
        assert_eq!(
            decode_client(r#"{"type":"command","id":7,"command":"STAND"}"#).unwrap(),
            ClientMessage::Command { id: 7, command: Command::Stand, source: None }
        );
        assert_eq!(
            decode_client(
                r#"{"type":"command","id":8,"command":"MOVE_FWD","source":{"kind":"gesture","gesture":"OPEN_PALM","latency_ms":45.5}}"#
            )
            .unwrap(),
            ClientMessage::Command {
                id: 8,
                command: Command::MoveFwd,
                source: Some(CommandSource {
                    kind: SourceKind::Gesture,
                    gesture: Some("OPEN_PALM".into()),
                    latency_ms: Some(45.5)
                })
            }
        );
    }

    #[test]
    fn a_bad_source_is_refused_with_the_commands_id() {
        for bad in [
            r#"{"kind":"telepathy"}"#,
            r#"{"kind":"gesture","gesture":"<script>"}"#,
            r#"{"kind":"gesture","latency_ms":-1}"#,
            r#"{"kind":"button","extra":1}"#,
            r#"5"#,
        ] {
            let err =
                decode_client(&format!(r#"{{"type":"command","id":9,"command":"STOP","source":{bad}}}"#)).unwrap_err();
            assert_eq!((err.code, err.command_id), (ErrorCode::BadMessage, Some(9)), "{bad}");
        }
    }

    #[test]
    fn each_malformation_has_its_code() {
        let code = |s: &str| decode_client(s).unwrap_err().code;
        assert_eq!(code("{"), ErrorCode::BadJson);
        assert_eq!(code("[1,2]"), ErrorCode::BadJson);
        assert_eq!(code(r#"{"role":"viewer"}"#), ErrorCode::BadMessage);
        assert_eq!(code(r#"{"type":5}"#), ErrorCode::BadMessage);
        assert_eq!(code(r#"{"type":"dance"}"#), ErrorCode::UnknownType);
        assert_eq!(code(r#"{"type":"hello","role":"admin"}"#), ErrorCode::BadMessage);
        assert_eq!(code(r#"{"type":"command","command":"STAND"}"#), ErrorCode::BadMessage);
        assert_eq!(code(r#"{"type":"command","id":-1,"command":"STAND"}"#), ErrorCode::BadMessage);
        let unknown = decode_client(r#"{"type":"command","id":3,"command":"FLY"}"#).unwrap_err();
        assert_eq!(unknown.code, ErrorCode::UnknownCommand);
        assert_eq!(unknown.command_id, Some(3));
    }

    #[test]
    fn server_messages_carry_their_type_tag() {
        let ack = ServerMessage::Ack { id: 1, status: AckStatus::Rejected, reason: Some("no".into()) };
        let json: Value = serde_json::to_value(&ack).unwrap();
        assert_eq!(json["type"], "ack");
        assert_eq!(json["status"], "rejected");
        let error = ServerMessage::Error { code: ErrorCode::UnknownType, message: "x".into() };
        assert_eq!(serde_json::to_value(&error).unwrap()["code"], "unknown_type");
    }
}
