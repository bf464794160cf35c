//! A server killed (SIGKILL) while the robot — a virtual Go1 in joint mode, in its own process —
//! is in the middle of a gesture, then started again: it finds the robot, brings it to a safe
//! state (motors damped, no motion, no gesture; a fault latched if the robot was found fallen,
//! as a dog left holding three-leg targets without its balance may be) instead of resuming, and
//! its event log still holds everything up to the kill.

mod common;

use common::process::{Killed, serve_joint_mode, spawn};
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

const TOKEN: &str = "restart-operator-token-of-the-test";

fn serve(low: &str, log: &std::path::Path) -> (Killed, String) {
    let log = log.to_string_lossy().into_owned();
    serve_joint_mode(low, TOKEN, &["--event-log", &log])
}

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn connect(addr: &str, role: &str) -> Socket {
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.unwrap();
    let mut hello = json!({"type": "hello", "role": role});
    if role == "operator" {
        hello["token"] = TOKEN.into();
    }
    ws.send(Message::Text(hello.to_string().into())).await.unwrap();
    ws
}

/// States until `done` holds (robot time from the first state read, at most `seconds`).
async fn states_until(ws: &mut Socket, seconds: f64, mut done: impl FnMut(&Value) -> bool) -> Vec<Value> {
    let mut seen: Vec<Value> = Vec::new();
    loop {
        let frame =
            tokio::time::timeout(common::PATIENCE, ws.next()).await.expect("the stream goes on").unwrap().unwrap();
        let Message::Text(text) = frame else { continue };
        let msg: Value = serde_json::from_str(text.as_str()).unwrap();
        if msg["type"] != "state" {
            continue;
        }
        let t = msg["t"].as_f64().unwrap();
        let stop = done(&msg) || seen.first().is_some_and(|f| t - f["t"].as_f64().unwrap() >= seconds);
        seen.push(msg);
        if stop {
            return seen;
        }
    }
}

async fn command(ws: &mut Socket, id: u64, command: &str) {
    ws.send(Message::Text(json!({"type": "command", "id": id, "command": command}).to_string().into())).await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_killed_mid_gesture_restarts_into_a_safe_state_and_keeps_its_log() {
    let log = std::env::temp_dir().join(format!("pawlink-restart-{}.sqlite", std::process::id()));
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", log.display()));
    }
    let (_robot, line) = spawn(&["virtual-go1", "--high", "127.0.0.1:0", "--low", "127.0.0.1:0", "--level", "low"]);
    let low =
        line.split("udp://").nth(2).and_then(|r| r.split_whitespace().next()).expect("the low address").to_owned();

    let (server, addr) = serve(&low, &log);
    let mut op = connect(&addr, "operator").await;
    let up = states_until(&mut op, 10.0, |s| s["robot_link"] == "up").await;
    assert_eq!(up.last().unwrap()["robot_link"], "up", "the link comes up: {}", up.last().unwrap());
    command(&mut op, 1, "STAND").await;
    let stood = states_until(&mut op, 8.0, |s| s["mode"] == "standing").await;
    assert_eq!(
        stood.last().unwrap()["mode"],
        "standing",
        "the virtual Go1 stood up through LowCmd: {}",
        stood.last().unwrap()
    );
    command(&mut op, 2, "G1").await;
    let gesturing = states_until(&mut op, 5.0, |s| s["gesture"]["phase"] == "active").await;
    assert_eq!(gesturing.last().unwrap()["gesture"]["phase"], "active", "the gesture is running");
    drop(server); // SIGKILL, mid-gesture
    drop(op);

    let (_server, addr) = serve(&low, &log);
    let mut viewer = connect(&addr, "viewer").await;
    let after = states_until(&mut viewer, 3.0, |_| false).await;
    let first_t = after[0]["t"].as_f64().unwrap();
    let last_t = after.last().unwrap()["t"].as_f64().unwrap();
    assert!(last_t - first_t >= 2.9, "the restarted server found the robot: its clock runs ({first_t} → {last_t})");
    for s in &after {
        assert!(s["gesture"].is_null() && s["motion"].is_null(), "nothing resumed: {s}");
        let mode = s["mode"].as_str().unwrap();
        assert!(mode == "damped" || mode == "fault", "the motors are damped until told otherwise: {s}");
    }
    // The operator takes over: RESET clears a fault, the robot stays damped.
    let mut op = connect(&addr, "operator").await;
    command(&mut op, 1, "RESET").await;
    let reset = states_until(&mut op, 2.0, |s| s["mode"] == "damped").await;
    assert_eq!(reset.last().unwrap()["mode"], "damped");

    let db = rusqlite::Connection::open(&log).unwrap();
    let first_run: Vec<(String, String)> = db
        .prepare("SELECT kind, status FROM events WHERE session = 1 AND category = 'command' ORDER BY id")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(first_run, [("STAND".to_owned(), "accepted".to_owned()), ("G1".to_owned(), "accepted".to_owned())]);
    let sessions: i64 = db.query_row("SELECT COUNT(*) FROM sessions", [], |r| r.get(0)).unwrap();
    assert_eq!(sessions, 2);
}
