//! Start-up is not a fault: a virtual Go1 in joint mode, in its own process, that answers its
//! first state only 0.5 s after the server's first command (`--first-state-after 0.5`, a robot
//! still starting), with the server in its own process as in the browser tests. The page is
//! told the link is connecting (and why), motion waits, and once the states have flowed for a
//! second the link is up with no fault, and the dog stands.

mod common;

use common::PATIENCE;
use common::process::{serve_joint_mode, spawn};
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

const TOKEN: &str = "start-up-operator-token-of-the-test";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_go1_that_answers_late_is_connecting_then_up_with_no_fault() {
    let (_robot, line) = spawn(&[
        "virtual-go1",
        "--high",
        "127.0.0.1:0",
        "--low",
        "127.0.0.1:0",
        "--level",
        "low",
        "--first-state-after",
        "0.5",
    ]);
    let low = line.split("udp://").nth(2).and_then(|r| r.split_whitespace().next()).expect("the low address");
    let (_server, addr) = serve_joint_mode(low, TOKEN, &["--no-event-log", "--no-recordings"]);
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.unwrap();
    let hello = json!({"type": "hello", "role": "operator", "token": TOKEN});
    ws.send(Message::Text(hello.to_string().into())).await.unwrap();

    let mut states: Vec<Value> = Vec::new();
    let mut others: Vec<Value> = Vec::new();
    let mut stand_sent = false;
    loop {
        let frame = tokio::time::timeout(PATIENCE, ws.next()).await.expect("the stream goes on").unwrap().unwrap();
        let Message::Text(text) = frame else { continue };
        let msg: Value = serde_json::from_str(text.as_str()).unwrap();
        if msg["type"] != "state" {
            others.push(msg);
            continue;
        }
        if msg["robot_link"] == "connecting" && !stand_sent {
            // Motion asked for while connecting is refused with a reason, and changes nothing.
            let stand = json!({"type": "command", "id": 1, "command": "STAND"});
            ws.send(Message::Text(stand.to_string().into())).await.unwrap();
            stand_sent = true;
        }
        let up = msg["robot_link"] == "up";
        states.push(msg);
        if up {
            break;
        }
    }
    let connecting = states.iter().filter(|s| s["robot_link"] == "connecting").count();
    assert!(connecting > 10, "the page saw the link connecting ({connecting} states)");
    let waiting = states.iter().find_map(|s| s["robot_link_note"].as_str()).unwrap_or_default();
    assert!(waiting.contains("first state"), "and what it waits for: {waiting}");
    assert!(states.iter().all(|s| s["mode"] == "damped"), "damped throughout, never a fault");
    let ack = others.iter().find(|m| m["type"] == "ack" && m["id"] == 1).expect("the STAND was answered");
    assert_eq!(ack["status"], "rejected", "{ack}");
    assert!(ack["reason"].as_str().unwrap_or_default().contains("connecting"), "{ack}");

    let stand = json!({"type": "command", "id": 2, "command": "STAND"});
    ws.send(Message::Text(stand.to_string().into())).await.unwrap();
    let start = states.last().unwrap()["t"].as_f64().unwrap();
    loop {
        let frame = tokio::time::timeout(PATIENCE, ws.next()).await.expect("the stream goes on").unwrap().unwrap();
        let Message::Text(text) = frame else { continue };
        let msg: Value = serde_json::from_str(text.as_str()).unwrap();
        if msg["type"] == "event" {
            assert_ne!(msg["event"], "fault", "no fault: {msg}");
        }
        if msg["type"] == "ack" {
            assert_eq!(msg["status"], "accepted", "STAND once the link is up: {msg}");
        }
        if msg["type"] == "state" {
            if msg["mode"] == "standing" {
                break;
            }
            let t = msg["t"].as_f64().unwrap();
            assert!(t - start < 8.0, "stands within 8 s of robot time: {msg}");
        }
    }
    assert!(others.iter().all(|m| m["event"] != "fault"), "no fault event: {others:?}");
}
