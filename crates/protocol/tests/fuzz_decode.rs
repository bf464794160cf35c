//! The client-message decoder under random and mutated input (proptest, a bounded run in CI):
//! it never panics, every refusal carries an error code, a command id is echoed whenever the
//! frame had a readable one, and well-formed messages decode to what they say.

use pawlink_protocol::{ClientMessage, Command, ErrorCode, decode_client};
use proptest::prelude::*;

const COMMANDS: [&str; 17] = [
    "STAND",
    "SIT",
    "MOVE_FWD",
    "MOVE_BWD",
    "TURN_LEFT",
    "TURN_RIGHT",
    "STOP",
    "SPEED_UP",
    "SPEED_DOWN",
    "ESTOP",
    "RESET",
    "G1",
    "G2",
    "G3",
    "G4",
    "G5",
    "DANCE",
];

/// JSON-ish values built from the protocol's own pieces, so that the decoder's deeper paths
/// (types, ids, commands, sources) are reached, not only the JSON parser's.
fn field_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("null".to_owned()),
        any::<i64>().prop_map(|v| v.to_string()),
        any::<u64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| if v.is_finite() { v.to_string() } else { "1e999".to_owned() }),
        proptest::sample::select(COMMANDS.to_vec()).prop_map(|c| format!("\"{c}\"")),
        proptest::sample::select(vec![
            "hello",
            "command",
            "viewer",
            "operator",
            "button",
            "gesture",
            "key",
            "request_control",
            "handover",
        ])
        .prop_map(|c| format!("\"{c}\"")),
        "[a-zA-Z0-9_<>\"\\\\ ]{0,40}".prop_map(|s| serde_json::to_string(&s).unwrap()),
        Just(r#"{"kind":"gesture","gesture":"NOD","latency_ms":12}"#.to_owned()),
        Just(r#"{"kind":"gesture","gesture":"x y"}"#.to_owned()),
        Just("[1,2,3]".to_owned()),
    ]
}

fn object() -> impl Strategy<Value = String> {
    let key =
        proptest::sample::select(vec!["type", "id", "command", "role", "token", "source", "to", "accept", "extra", ""]);
    proptest::collection::vec((key, field_value()), 0..6).prop_map(|fields| {
        let body: Vec<String> = fields.iter().map(|(k, v)| format!("\"{k}\":{v}")).collect();
        format!("{{{}}}", body.join(","))
    })
}

fn check(text: &str) {
    match decode_client(text) {
        Ok(ClientMessage::Command { id, command, source }) => {
            // What decoded is what the frame said.
            let value: serde_json::Value = serde_json::from_str(text).expect("decoded frames are JSON");
            assert_eq!(value["id"].as_u64(), Some(id));
            assert_eq!(value["command"].as_str(), Some(command.to_string().as_str()));
            if let Some(source) = source {
                assert!(source.gesture.as_ref().is_none_or(|g| g.len() <= pawlink_protocol::MAX_GESTURE_NAME));
            }
        }
        Ok(
            ClientMessage::Hello { .. }
            | ClientMessage::Beat
            | ClientMessage::RequestControl { .. }
            | ClientMessage::Handover { .. },
        ) => {}
        Err(e) => {
            assert!(!e.message.is_empty());
            // A command frame with a readable id gets an ack even when refused.
            if let Ok(value) = serde_json::from_str::<serde_json::Value>(text)
                && value["type"] == "command"
                && e.code != ErrorCode::BadJson
                && let Some(id) = value["id"].as_u64()
                && value["command"].is_string()
            {
                assert_eq!(e.command_id, Some(id), "{text}: {e:?}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        check(&text);
    }

    #[test]
    fn protocol_shaped_objects_decode_or_are_refused_with_a_code(text in object()) {
        check(&text);
    }

    #[test]
    fn mutated_valid_frames_never_panic(
        base in proptest::sample::select(vec![
            r#"{"type":"hello","role":"operator","token":"abc"}"#,
            r#"{"type":"command","id":7,"command":"STAND"}"#,
            r#"{"type":"command","id":8,"command":"MOVE_FWD","source":{"kind":"gesture","gesture":"OPEN_PALM","latency_ms":45.5}}"#,
        ]),
        cut in 0usize..120,
        byte in any::<u8>(),
    ) {
        let mut bytes = base.as_bytes().to_vec();
        let at = cut.min(bytes.len().saturating_sub(1));
        bytes[at] = byte;
        if let Ok(text) = String::from_utf8(bytes.clone()) {
            check(&text);
        }
        bytes.truncate(at);
        if let Ok(text) = String::from_utf8(bytes) {
            check(&text);
        }
    }

    #[test]
    fn every_known_command_round_trips(id in any::<u64>(), name in proptest::sample::select(COMMANDS[..16].to_vec())) {
        let text = format!(r#"{{"type":"command","id":{id},"command":"{name}"}}"#);
        let decoded = decode_client(&text).unwrap();
        let expected: Command = name.parse().unwrap();
        prop_assert_eq!(decoded, ClientMessage::Command { id, command: expected, source: None });
    }
}
