//! The Foxglove WebSocket protocol's messages, as far as a read-only server needs them: the
//! `serverInfo` and `advertise` it sends, the `subscribe`, `unsubscribe` and `fetchAsset` a
//! client may send, and the binary message-data and asset frames.
//!
//! Both names of the protocol are spoken: `foxglove.websocket.v1` (Lichtblick, the
//! `@foxglove/ws-protocol` client) and `foxglove.sdk.v1` (Foxglove's SDK and current app); the
//! two differ in name only.

use serde::Deserialize;
use serde_json::json;

use super::channels::ChannelSpec;

/// The subprotocols offered, the preferred first.
pub const SUBPROTOCOLS: [&str; 2] = ["foxglove.sdk.v1", "foxglove.websocket.v1"];
/// The `assets` capability: the client may fetch the robot description's mesh files.
pub const ASSETS: &str = "assets";

/// The `serverInfo` message, with `capabilities` and this run's `session_id`.
pub fn server_info(capabilities: &[&str], session_id: &str) -> String {
    json!({
        "op": "serverInfo",
        "name": format!("pawlink {}", env!("CARGO_PKG_VERSION")),
        "capabilities": capabilities,
        "supportedEncodings": [],
        "metadata": { "read_only": "true" },
        "sessionId": session_id,
    })
    .to_string()
}

/// The `advertise` message for `channels`, channel `i` getting id `i + 1`.
pub fn advertise(channels: &[ChannelSpec]) -> String {
    let channels: Vec<_> = channels
        .iter()
        .enumerate()
        .map(|(i, c)| {
            json!({
                "id": i + 1, "topic": c.topic, "encoding": "json",
                "schemaName": c.schema_name, "schema": c.schema, "schemaEncoding": "jsonschema",
            })
        })
        .collect();
    json!({ "op": "advertise", "channels": channels }).to_string()
}

/// A `status` message (0 info, 1 warning, 2 error).
pub fn status(level: u8, message: &str) -> String {
    json!({ "op": "status", "level": level, "message": message }).to_string()
}

/// One subscription in a `subscribe` message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Subscription {
    /// The client's id for it.
    pub id: u32,
    /// The channel (as advertised).
    pub channel_id: u32,
}

/// What a client may ask of this server.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(tag = "op", rename_all = "camelCase")]
pub enum ClientOp {
    /// Start receiving channels.
    Subscribe {
        /// What to subscribe.
        subscriptions: Vec<Subscription>,
    },
    /// Stop receiving them.
    #[serde(rename_all = "camelCase")]
    Unsubscribe {
        /// The subscriptions' ids.
        subscription_ids: Vec<u32>,
    },
    /// A file the robot description names.
    #[serde(rename_all = "camelCase")]
    FetchAsset {
        /// As the URDF names it (`package://…`).
        uri: String,
        /// The client's id for the answer.
        request_id: u32,
    },
}

/// Why a client's text frame was not understood.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OpError {
    /// An operation this read-only server does not offer (publishing, services, parameters…).
    Unsupported(String),
    /// Not the protocol's JSON.
    Malformed(String),
}

impl std::fmt::Display for OpError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OpError::Unsupported(op) => write!(f, "{op}: not offered (this server is read-only)"),
            OpError::Malformed(why) => write!(f, "not understood: {why}"),
        }
    }
}

/// Read a client's text frame.
pub fn parse(text: &str) -> Result<ClientOp, OpError> {
    match serde_json::from_str::<ClientOp>(text) {
        Ok(op) => Ok(op),
        Err(e) => {
            let op = serde_json::from_str::<serde_json::Value>(text)
                .ok()
                .and_then(|v| v.get("op").and_then(|op| op.as_str()).map(str::to_owned));
            match op {
                Some(op) if !["subscribe", "unsubscribe", "fetchAsset"].contains(&op.as_str()) => {
                    Err(OpError::Unsupported(op.chars().take(40).collect()))
                }
                _ => Err(OpError::Malformed(e.to_string())),
            }
        }
    }
}

/// A message-data frame: opcode 1, the subscription, the log time (ns) and the payload.
pub fn message_data(subscription: u32, log_ns: u64, payload: &[u8]) -> Vec<u8> {
    let mut frame = Vec::with_capacity(13 + payload.len());
    frame.push(0x01);
    frame.extend_from_slice(&subscription.to_le_bytes());
    frame.extend_from_slice(&log_ns.to_le_bytes());
    frame.extend_from_slice(payload);
    frame
}

/// A fetch-asset answer: opcode 4, the request, then the file or why there is none.
pub fn asset(request_id: u32, answer: Result<&[u8], &str>) -> Vec<u8> {
    let (status, error, data): (u8, &[u8], &[u8]) = match answer {
        Ok(data) => (0, b"", data),
        Err(why) => (1, why.as_bytes(), b""),
    };
    let mut frame = Vec::with_capacity(10 + error.len() + data.len());
    frame.push(0x04);
    frame.extend_from_slice(&request_id.to_le_bytes());
    frame.push(status);
    frame.extend_from_slice(&(error.len() as u32).to_le_bytes());
    frame.extend_from_slice(error);
    frame.extend_from_slice(data);
    frame
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn client_ops_parse_and_the_rest_is_refused_by_name() {
        let sub = parse(r#"{"op":"subscribe","subscriptions":[{"id":3,"channelId":5}]}"#).unwrap();
        assert_eq!(sub, ClientOp::Subscribe { subscriptions: vec![Subscription { id: 3, channel_id: 5 }] });
        let unsub = parse(r#"{"op":"unsubscribe","subscriptionIds":[3]}"#).unwrap();
        assert_eq!(unsub, ClientOp::Unsubscribe { subscription_ids: vec![3] });
        let fetch = parse(r#"{"op":"fetchAsset","uri":"package://go1/a.stl","requestId":9}"#).unwrap();
        assert_eq!(fetch, ClientOp::FetchAsset { uri: "package://go1/a.stl".into(), request_id: 9 });
        assert_eq!(parse(r#"{"op":"advertise","channels":[]}"#), Err(OpError::Unsupported("advertise".into())));
        assert!(matches!(parse(r#"{"op":"subscribe"}"#), Err(OpError::Malformed(_))));
        assert!(matches!(parse("not json"), Err(OpError::Malformed(_))));
    }

    #[test]
    fn binary_frames_are_laid_out_as_the_protocol_says() {
        let frame = message_data(7, 0x0102_0304_0506_0708, b"{}");
        assert_eq!(frame, [&[1u8, 7, 0, 0, 0, 8, 7, 6, 5, 4, 3, 2, 1][..], b"{}"].concat());
        assert_eq!(asset(2, Ok(b"ab")), [4u8, 2, 0, 0, 0, 0, 0, 0, 0, 0, b'a', b'b']);
        assert_eq!(asset(1, Err("no")), [&[4u8, 1, 0, 0, 0, 1, 2, 0, 0, 0][..], b"no"].concat());
    }
}
