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

/// An operator that declared a heartbeat, beating every 100 ms until the handle is dropped.
async fn operator_with_heartbeat(server: &pawlink_server::RunningServer) -> (Client, tokio::task::JoinHandle<()>) {
    let hello =
        json!({"type": "hello", "role": "operator", "token": "operator-secret-of-the-server-tests", "heartbeat": true});
    let (op, welcome) = Client::hello_with(server, &hello).await;
    assert_eq!(welcome["type"], "welcome", "{welcome}");
    let beating = beat(&op);
    (op, beating)
}

fn beat(op: &Client) -> tokio::task::JoinHandle<()> {
    let sender = op.sender();
    tokio::spawn(async move {
        while sender.send(Message::Text(r#"{"type":"beat"}"#.into())).is_ok() {
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        }
    })
}

/// A frozen tab: its connection still answers pings, but its script stopped beating. The walk
/// stops within half a second of robot time; the page keeps control, and nothing happens while
/// nothing moves.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_operator_whose_heartbeat_stops_keeps_control_but_the_walk_stops_within_half_a_second() {
    let server = server().await;
    let (mut op, beating) = operator_with_heartbeat(&server).await;
    op.accepted("STAND").await;
    assert!(op.until(4.0, |s| s["mode"] == "standing" && s["motion"].is_null()).await.1);
    // Beats alone keep a walk going well past the deadman's 500 ms.
    op.accepted("MOVE_FWD").await;
    let (walking, _) = op.until(1.5, |_| false).await;
    assert_eq!(walking["mode"], "walking", "{walking}");
    beating.abort();
    let silent_at = op.state().await["t"].as_f64().unwrap();
    let (stopped, seen) = op.until(3.0, |s| s["motion"].is_null()).await;
    assert!(seen, "the walk stopped: {stopped}");
    let after = stopped["t"].as_f64().unwrap() - silent_at;
    // 500 ms of silence checked every 100 ms, the last beat up to 100 ms before, a state period.
    assert!(after <= 0.75, "stopped {after:.3} s of robot time after the last beat");
    assert!(after >= 0.35, "not before the deadman's 500 ms ({after:.3} s)");
    println!("stopped {after:.3} s of robot time after the last beat");
    assert_eq!(stopped["operator_connected"], true, "the page keeps control");
    let (state, _) = op.until(1.5, |_| false).await;
    assert_eq!(state["mode"], "standing", "{state}");
    let lost = |op: &Client| op.events.iter().filter(|e| e["event"] == "heartbeat_lost").count();
    assert_eq!(lost(&op), 1, "one heartbeat_lost event: {:?}", op.events);
    // Silent while nothing moves: nothing more happens. Beating again, it drives again.
    let _beating = beat(&op);
    op.accepted("MOVE_FWD").await;
    let (walking, _) = op.until(1.0, |_| false).await;
    assert_eq!(walking["mode"], "walking", "{walking}");
    assert_eq!(lost(&op), 1);
}
