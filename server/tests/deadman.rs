//! The deadman: an operator whose connection stops answering pings (tab frozen, network cut,
//! laptop asleep) is dropped after 500 ms, and that stops the robot: a walk ends in a stand, a
//! gesture returns to the stand. Times are robot time, read from the state stream.

mod common;

use common::{Client, PATIENCE, server};
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

/// A hand-driven operator: says hello, sends `commands`, reads until the robot is in `mode`,
/// then stops reading (and so stops answering pings) while keeping the connection open.
/// Returns the socket (to keep it open) and the robot time of the last state it read.
async fn operator_that_falls_silent(
    server: &pawlink_server::RunningServer,
    commands: &[&str],
    until: impl Fn(&Value) -> bool,
) -> (impl Sized, f64) {
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{}/ws", server.addr)).await.unwrap();
    let hello = json!({"type": "hello", "role": "operator", "token": "operator-secret-of-the-server-tests"});
    ws.send(Message::Text(hello.to_string().into())).await.unwrap();
    for (id, command) in commands.iter().enumerate() {
        let command = json!({"type": "command", "id": id + 1, "command": command});
        ws.send(Message::Text(command.to_string().into())).await.unwrap();
    }
    loop {
        let frame = tokio::time::timeout(PATIENCE, ws.next()).await.expect("the stream goes on").unwrap().unwrap();
        if let Message::Text(text) = frame {
            let msg: Value = serde_json::from_str(text.as_str()).unwrap();
            if msg["type"] == "state" && until(&msg) {
                return (ws, msg["t"].as_f64().unwrap());
            }
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_operator_is_dropped_within_half_a_second_and_the_walk_stops() {
    let server = server().await;
    let mut viewer = Client::viewer(&server).await;
    let (_stand, _) = operator_that_falls_silent(&server, &["STAND"], |s| s["mode"] == "standing").await;
    drop(_stand);
    assert!(viewer.until(3.0, |s| s["operator_connected"] == false).await.1);
    let (_silent, silent_at) = operator_that_falls_silent(&server, &["MOVE_FWD"], |s| s["mode"] == "walking").await;
    let (dropped, seen) = viewer.until(3.0, |s| s["operator_connected"] == false).await;
    assert!(seen, "the silent operator was dropped: {dropped}");
    let after = dropped["t"].as_f64().unwrap() - silent_at;
    // 500 ms of silence, checked every 100 ms, plus a state period.
    assert!(after <= 0.65, "dropped {after:.3} s of robot time after its last answer");
    assert!(after >= 0.45, "not before the deadman's 500 ms ({after:.3} s)");
    let (state, stopped) = viewer.until(3.0, |s| s["mode"] == "standing" && s["motion"].is_null()).await;
    assert!(stopped, "the walk ended in a stand: {state}");
    assert!(viewer.events.iter().any(|e| e["event"] == "operator_disconnected"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_operator_during_a_gesture_brings_the_paw_back_to_the_stand() {
    let server = server().await;
    let mut viewer = Client::viewer(&server).await;
    let (_stand, _) = operator_that_falls_silent(&server, &["STAND"], |s| s["mode"] == "standing").await;
    drop(_stand);
    assert!(viewer.until(3.0, |s| s["operator_connected"] == false).await.1);
    let (_silent, silent_at) =
        operator_that_falls_silent(&server, &["G1"], |s| s["gesture"]["phase"] == "active").await;
    let (dropped, seen) = viewer.until(3.0, |s| s["operator_connected"] == false).await;
    assert!(seen);
    assert!(dropped["t"].as_f64().unwrap() - silent_at <= 0.65);
    let (state, back) = viewer.until(4.0, |s| s["mode"] == "standing" && s["gesture"].is_null()).await;
    assert!(back, "the gesture returned to the stand: {state}");
    // Four feet down once the stand controller has taken over (a second later).
    let (settled, _) = viewer.until(1.0, |_| false).await;
    assert!(
        settled["foot_force"].as_array().unwrap().iter().all(|f| f.as_f64().unwrap() > 10.0),
        "four feet down: {settled}"
    );
}
