//! Bad input over the websocket gets its error or close, changes nothing, and the server keeps
//! serving everyone else.

mod common;

use common::{Client, server};
use serde_json::json;
use tokio_tungstenite::tungstenite::Message;

#[tokio::test]
async fn malformed_frames_get_errors_and_the_connection_stays_up() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    let cases = [
        ("{not json", "bad_json"),
        ("[1,2,3]", "bad_json"),
        (r#"{"role":"viewer"}"#, "bad_message"),
        (r#"{"type":"dance"}"#, "unknown_type"),
        (r#"{"type":"command","command":"STAND"}"#, "bad_message"),
        (r#"{"type":"hello","role":"operator","token":"operator-secret-of-the-server-tests"}"#, "already_greeted"),
    ];
    for (frame, code) in cases {
        op.send_text(frame).await;
        let answer = op.next_non_state().await.expect("an error, not a close");
        assert_eq!(answer["type"], "error", "{frame}");
        assert_eq!(answer["code"], code, "{frame}: {answer}");
    }
    op.send_frame(Message::Binary(vec![1, 2, 3].into()));
    assert_eq!(op.next_non_state().await.unwrap()["code"], "binary_not_supported");

    let (ack, error) = op.command("JUMP").await;
    assert_eq!(ack["status"], "rejected");
    assert_eq!(error.expect("an error too")["code"], "unknown_command");

    // Nothing changed: the robot still lies damped, and a good command still works.
    assert_eq!(op.state().await["mode"], "damped");
    op.accepted("STAND").await;
}

#[tokio::test]
async fn viewers_may_send_only_estop() {
    let server = server().await;
    let mut viewer = Client::viewer(&server).await;
    for command in ["STAND", "SIT", "MOVE_FWD", "RESET", "SPEED_UP", "G1"] {
        let (ack, error) = viewer.command(command).await;
        assert_eq!(ack["status"], "rejected", "{command}");
        assert_eq!(error.expect("an error")["code"], "not_allowed", "{command}");
    }
    assert_eq!(viewer.state().await["mode"], "damped");
    viewer.accepted("ESTOP").await;
    assert_eq!(viewer.until(1.0, |s| s["mode"] == "estop").await.0["mode"], "estop");
}

#[tokio::test]
async fn the_first_message_must_be_a_valid_hello() {
    let server = server().await;
    let mut client = Client::raw(&server).await;
    client.send_json(&json!({"type": "command", "id": 1, "command": "STAND"})).await;
    assert_eq!(client.next().await.unwrap()["code"], "hello_required");
    assert!(client.next().await.is_none(), "then the server closes");
    assert_eq!(client.close_frame.as_ref().map(|f| f.0), Some(1008));

    let (mut client, answer) = Client::hello(&server, "operator", Some("wrong")).await;
    assert_eq!(answer["code"], "unauthorized");
    assert!(client.next().await.is_none());
    assert!(client.close_frame.unwrap().1.contains("operator token"));

    let (mut client, answer) = Client::hello(&server, "operator", None).await;
    assert_eq!(answer["code"], "unauthorized");
    assert!(client.next().await.is_none());

    let (_, answer) = Client::hello(&server, "admin", None).await;
    assert_eq!(answer["code"], "bad_message");
}

#[tokio::test]
async fn a_second_operator_is_told_who_holds_control_and_can_reclaim_it_later() {
    let server = server().await;
    let mut first = Client::operator(&server).await;
    let (mut second, answer) = Client::hello(&server, "operator", Some("operator-secret-of-the-server-tests")).await;
    assert_eq!(answer["code"], "control_held");
    assert!(answer["message"].as_str().unwrap().contains("client 1"), "{answer}");
    assert!(second.next().await.is_none());
    first.accepted("STAND").await;

    first.send_frame(Message::Close(None));
    drop(first);
    // The old connection is gone: reopening the operator link takes control again.
    let mut reclaimed = None;
    for _ in 0..50 {
        let (client, answer) = Client::hello(&server, "operator", Some("operator-secret-of-the-server-tests")).await;
        if answer["type"] == "welcome" {
            reclaimed = Some(client);
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    let mut op = reclaimed.expect("control reclaimed");
    op.accepted("SIT").await;
}

#[tokio::test]
async fn a_one_mebibyte_frame_closes_only_that_connection() {
    let server = server().await;
    let mut viewer = Client::viewer(&server).await;
    let mut op = Client::operator(&server).await;
    let huge = format!(r#"{{"type":"command","id":1,"command":"{}"}}"#, "A".repeat(1 << 20));
    op.send_frame(Message::Text(huge.into()));
    while op.next().await.is_some() {}
    if let Some((code, _)) = &op.close_frame {
        assert_eq!(*code, 1009, "message too big");
    }
    // Everyone else is still served, and the operator slot is free again.
    let t0 = viewer.state().await["t"].as_f64().unwrap();
    let t1 = viewer.state().await["t"].as_f64().unwrap();
    assert!(t1 > t0);
    let mut again = None;
    for _ in 0..50 {
        let (client, answer) = Client::hello(&server, "operator", Some("operator-secret-of-the-server-tests")).await;
        if answer["type"] == "welcome" {
            again = Some(client);
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    again.expect("a new operator can connect").accepted("STAND").await;
}

#[tokio::test]
async fn racing_commands_from_two_clients_are_each_acked_and_estop_wins() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    let mut viewer = Client::viewer(&server).await;
    op.accepted("STAND").await;
    let commands = ["MOVE_FWD", "TURN_LEFT", "STOP", "SIT", "STAND", "SPEED_UP", "MOVE_BWD", "SPEED_DOWN"];
    let operator_side = async {
        let mut acks = 0;
        for round in 0..5 {
            for (i, command) in commands.iter().enumerate() {
                let (ack, _) = op.command(command).await;
                assert!(ack["status"] == "accepted" || ack["status"] == "rejected");
                acks += 1;
                if round == 2 && i == 3 {
                    tokio::task::yield_now().await;
                }
            }
        }
        acks
    };
    let viewer_side = async {
        tokio::time::sleep(std::time::Duration::from_millis(30)).await;
        let (ack, _) = viewer.command("ESTOP").await;
        ack
    };
    let (acks, estop_ack) = tokio::join!(operator_side, viewer_side);
    assert_eq!(acks, 5 * commands.len());
    assert_eq!(estop_ack["status"], "accepted");
    let (state, latched) = op.until(1.0, |s| s["mode"] == "estop").await;
    assert!(latched, "ESTOP wins over every racing command: {}", state["mode"]);
    let (ack, _) = op.command("STAND").await;
    assert_eq!(ack["status"], "rejected");
}

#[tokio::test]
async fn a_foreign_origin_is_refused_with_403() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let server = server().await;
    let mut request = format!("ws://{}/ws", server.addr).into_client_request().unwrap();
    request.headers_mut().insert("Origin", "http://evil.example".parse().unwrap());
    match tokio_tungstenite::connect_async(request).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => assert_eq!(response.status(), 403),
        other => panic!("expected 403, got {:?}", other.map(|(_, r)| r.status())),
    }
    let mut request = format!("ws://{}/ws", server.addr).into_client_request().unwrap();
    request.headers_mut().insert("Origin", format!("http://{}", server.addr).parse().unwrap());
    assert!(tokio_tungstenite::connect_async(request).await.is_ok(), "the page's own origin is fine");
}

#[tokio::test]
async fn dns_rebinding_another_host_name_gets_nothing() {
    use std::io::{Read, Write};
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let server = server().await;
    let addr = server.addr;
    // A page on evil.example whose name now resolves to this machine: Host and Origin are its own.
    let evil = format!("evil.example:{}", addr.port());
    let mut request = format!("ws://{addr}/ws").into_client_request().unwrap();
    request.headers_mut().insert("Host", evil.parse().unwrap());
    request.headers_mut().insert("Origin", format!("http://{evil}").parse().unwrap());
    match tokio_tungstenite::connect_async(request).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => assert_eq!(response.status(), 421),
        other => panic!("expected 421, got {:?}", other.map(|(_, r)| r.status())),
    }
    let get = move |host: String, path: &'static str| {
        let mut stream = std::net::TcpStream::connect(addr).unwrap();
        write!(stream, "GET {path} HTTP/1.0\r\nHost: {host}\r\n\r\n").unwrap();
        let mut answer = String::new();
        stream.read_to_string(&mut answer).unwrap();
        answer.lines().next().unwrap_or("").to_owned()
    };
    let answers = tokio::task::spawn_blocking(move || {
        [
            get(evil.clone(), "/history/events.csv"),
            get(evil.clone(), "/"),
            get(format!("localhost:{}", addr.port()), "/healthz"),
            get(addr.to_string(), "/healthz"),
        ]
    })
    .await
    .unwrap();
    assert!(answers[0].contains(" 421 ") && answers[1].contains(" 421 "), "{answers:?}");
    assert!(answers[2].contains(" 200 ") && answers[3].contains(" 200 "), "its own names still work: {answers:?}");
}

#[tokio::test]
async fn a_flood_of_commands_is_rate_limited_and_every_command_still_acked() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    for id in 1..=200u64 {
        op.send_json(&json!({"type": "command", "id": id, "command": "SPEED_UP"})).await;
    }
    let (mut acks, mut limited) = (0, 0);
    while acks < 200 {
        let message = op.next_non_state().await.expect("the server keeps answering");
        match message["type"].as_str() {
            Some("ack") => acks += 1,
            Some("error") if message["code"] == "rate_limited" => limited += 1,
            _ => {}
        }
    }
    // The bucket holds 40 and refills at 20/s while the server works through the burst; the
    // limiter itself is unit-tested with exact counts (limits.rs).
    assert!(limited > 50, "much of a 200-message burst is dropped: {limited}");
    // The connection survives and normal use works again after a pause.
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
    op.accepted("STAND").await;
}

#[tokio::test]
async fn a_flood_of_other_commands_never_crowds_out_stop_and_estop() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    // 60 quick commands empty the bucket (40), then STOP and E-STOP come at once.
    for id in 1..=60u64 {
        op.send_json(&json!({"type": "command", "id": id, "command": "SPEED_UP"})).await;
    }
    op.send_json(&json!({"type": "command", "id": 61, "command": "STOP"})).await;
    op.send_json(&json!({"type": "command", "id": 62, "command": "ESTOP"})).await;
    let (mut limited, mut stop, mut estop) = (0, None, None);
    while stop.is_none() || estop.is_none() {
        let message = op.next_non_state().await.expect("the server keeps answering");
        match (message["type"].as_str(), message["id"].as_u64()) {
            (Some("ack"), Some(61)) => stop = Some(message["status"].clone()),
            (Some("ack"), Some(62)) => estop = Some(message["status"].clone()),
            (Some("error"), _) if message["code"] == "rate_limited" => limited += 1,
            _ => {}
        }
    }
    assert!(limited > 0, "the burst before them was over the rate");
    assert_eq!(stop.unwrap(), "accepted", "STOP has a bucket of its own");
    assert_eq!(estop.unwrap(), "accepted", "so has E-STOP");
    let (state, latched) = op.until(1.0, |s| s["mode"] == "estop").await;
    assert!(latched, "the robot is in estop: {}", state["mode"]);
}

/// A websocket client over a plain TCP socket, to send frames no library would send.
mod raw {
    use std::io::{Read, Write};
    use std::net::{SocketAddr, TcpStream};
    use std::time::Duration;

    pub struct Raw(TcpStream);

    impl Raw {
        /// Upgrade and say hello as a viewer.
        pub fn viewer(addr: SocketAddr) -> Raw {
            let mut raw = Raw::connect(addr);
            raw.send(0x81, br#"{"type":"hello","role":"viewer"}"#);
            raw
        }

        /// Upgrade, and say nothing yet.
        pub fn connect(addr: SocketAddr) -> Raw {
            let mut stream = TcpStream::connect(addr).unwrap();
            stream.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            write!(
                stream,
                "GET /ws HTTP/1.1\r\nHost: {addr}\r\nOrigin: http://{addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
                 Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
            )
            .unwrap();
            let mut head = Vec::new();
            let mut byte = [0u8; 1];
            while !head.ends_with(b"\r\n\r\n") {
                stream.read_exact(&mut byte).unwrap();
                head.push(byte[0]);
            }
            assert!(String::from_utf8_lossy(&head).starts_with("HTTP/1.1 101"), "upgraded");
            Raw(stream)
        }

        /// One masked frame with the first byte `first` (FIN, RSV bits, opcode).
        pub fn send(&mut self, first: u8, payload: &[u8]) {
            assert!(payload.len() < 126);
            let mask = [1u8, 2, 3, 4];
            let mut frame = vec![first, 0x80 | payload.len() as u8];
            frame.extend_from_slice(&mask);
            frame.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
            self.0.write_all(&frame).unwrap();
        }

        /// Read frames until a close frame; its code (`None` when the connection ends first).
        pub fn close_code(&mut self) -> Option<u16> {
            loop {
                let mut head = [0u8; 2];
                self.0.read_exact(&mut head).ok()?;
                let mut len = u64::from(head[1] & 0x7f);
                if len == 126 {
                    let mut l = [0u8; 2];
                    self.0.read_exact(&mut l).ok()?;
                    len = u64::from(u16::from_be_bytes(l));
                } else if len == 127 {
                    let mut l = [0u8; 8];
                    self.0.read_exact(&mut l).ok()?;
                    len = u64::from_be_bytes(l);
                }
                let mut payload = vec![0u8; len as usize];
                self.0.read_exact(&mut payload).ok()?;
                if head[0] & 0x0f == 0x8 {
                    return (payload.len() >= 2).then(|| u16::from_be_bytes([payload[0], payload[1]]));
                }
            }
        }
    }
}

#[tokio::test]
async fn invalid_utf8_and_reserved_bits_get_their_close_codes() {
    let server = server().await;
    let addr = server.addr;
    let codes = tokio::task::spawn_blocking(move || {
        let mut utf8 = raw::Raw::viewer(addr);
        utf8.send(0x81, &[b'{', 0xff, 0xfe, b'}']);
        let mut rsv = raw::Raw::viewer(addr);
        rsv.send(0x81 | 0x40, br#"{"type":"ping"}"#);
        let mut first = raw::Raw::connect(addr);
        first.send(0x81, &[0xc0, 0x80]);
        (utf8.close_code(), rsv.close_code(), first.close_code())
    })
    .await
    .unwrap();
    assert_eq!(
        codes,
        (Some(1007), Some(1002), Some(1007)),
        "1007 for invalid UTF-8 (before hello too), 1002 for a protocol error"
    );
    // Everyone else is served as before.
    let mut op = Client::operator(&server).await;
    op.accepted("STAND").await;
}
