//! A client that stops reading its socket (a frozen tab, a phone on a bad Wi-Fi) must not hold
//! up anything it sends: its E-STOP is read and carried out at once, however many state frames
//! are stuck on their way to it. Times are robot time, read by a second client.
//!
//! Three seconds of 50 Hz states fill the server's bounded send buffer and the client's small
//! receive buffer, so the server's writer is blocked when the E-STOP comes (before the session
//! was split into a reader and a writer, the send timed out and the connection was dropped, and
//! with it the E-STOP).

mod common;

use std::time::Duration;

use common::{Client, PATIENCE, server};
use futures_util::SinkExt;
use serde_json::json;
use tokio::net::TcpSocket;
use tokio_tungstenite::tungstenite::Message;

/// The stalled client's receive buffer: small, so that the server's frames pile up at once.
const RECEIVE_BUFFER: u32 = 2048;
/// How long the client reads nothing before it sends E-STOP (robot time).
const STALLED_FOR: f64 = 3.0;
/// One state period at 50 Hz: the observer's latest state may be that old.
const STATE_PERIOD: f64 = 0.02;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_estop_from_a_client_that_stopped_reading_damps_the_robot_within_50_ms() {
    let server = server().await;
    let mut operator = Client::operator(&server).await;
    operator.accepted("STAND").await;
    let (_, standing) = operator.until(5.0, |s| s["mode"] == "standing").await;
    assert!(standing, "the robot stands first");

    // A viewer that says hello and then never reads again: it only writes (pings, so that the
    // server hears from it and keeps it connected), as a frozen page's socket would.
    let socket = TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(RECEIVE_BUFFER).unwrap();
    let stream = socket.connect(server.addr).await.unwrap();
    let (mut stalled, _) =
        tokio_tungstenite::client_async(format!("ws://{}/ws", server.addr), stream).await.expect("websocket connects");
    let hello = json!({"type": "hello", "role": "viewer"});
    stalled.send(Message::Text(hello.to_string().into())).await.unwrap();
    let (start, _) = operator.until(0.1, |_| false).await;
    let started_at = start["t"].as_f64().unwrap();
    loop {
        tokio::time::timeout(PATIENCE, stalled.send(Message::Ping(Default::default())))
            .await
            .expect("writing to the server never blocks")
            .unwrap();
        let (state, _) = operator.until(0.1, |_| false).await;
        if state["t"].as_f64().unwrap() - started_at >= STALLED_FOR {
            break;
        }
    }
    // Make sure the state stream is still fresh for the observer before the E-STOP.
    let (before, _) = operator.until(1.0, |_| true).await;
    assert_eq!(before["mode"], "standing", "nothing else moved the robot: {before}");
    let sent_at = before["t"].as_f64().unwrap();
    let estop = json!({"type": "command", "id": 1, "command": "ESTOP"});
    tokio::time::timeout(PATIENCE, stalled.send(Message::Text(estop.to_string().into())))
        .await
        .expect("the E-STOP leaves the client")
        .unwrap();
    let (damped, seen) = operator.until(2.0, |s| s["mode"] == "estop").await;
    assert!(seen, "the stalled client's E-STOP was carried out: {damped}");
    let after = damped["t"].as_f64().unwrap() - sent_at;
    assert!(after <= 0.05 + STATE_PERIOD, "damped {after:.3} s of robot time after the E-STOP was sent");
    drop(stalled);
    tokio::time::sleep(Duration::from_millis(10)).await;
}
