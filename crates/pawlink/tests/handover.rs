//! Handing control to another page with the operator link, confirmed by the operator: a
//! refusal keeps it, an acceptance stops the robot and swaps the roles.

mod common;

use common::{Client, healthz, server};
use serde_json::{Value, json};

async fn next_of(client: &mut Client, kind: &str) -> Value {
    loop {
        let message = client.next_non_state().await.expect("the server answers");
        if message["type"] == kind {
            return message;
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_operator_confirms_a_handover_and_the_robot_stops_while_control_changes_hands() {
    let server = server().await;
    let mut first = Client::operator(&server).await;
    first.accepted("STAND").await;
    assert!(first.until(4.0, |s| s["mode"] == "standing").await.1);
    first.accepted("MOVE_FWD").await;
    assert!(first.until(1.0, |s| s["mode"] == "walking").await.1);

    // Another page with the link watches (control is held) and asks for control.
    let (mut second, welcome) = Client::hello(&server, "viewer", None).await;
    let second_id = welcome["client_id"].as_u64().unwrap();
    second.send_json(&json!({"type": "request_control", "token": "wrong"})).await;
    assert_eq!(next_of(&mut second, "error").await["code"], "unauthorized");
    second.send_json(&json!({"type": "request_control", "token": "operator-secret-of-the-server-tests"})).await;
    let asked = next_of(&mut first, "handover_request").await;
    assert_eq!(asked["from"], second_id);

    // Refused: nothing changes.
    first.send_json(&json!({"type": "handover", "to": second_id, "accept": false})).await;
    let kept = next_of(&mut second, "error").await;
    assert_eq!(
        (kept["code"].as_str(), kept["message"].as_str()),
        (Some("control_held"), Some("the operator kept control"))
    );
    assert_eq!(first.state().await["mode"], "walking", "the walk goes on");

    // Accepted: the robot stops, the roles swap.
    second.send_json(&json!({"type": "request_control", "token": "operator-secret-of-the-server-tests"})).await;
    assert_eq!(next_of(&mut first, "handover_request").await["from"], second_id);
    first.send_json(&json!({"type": "handover", "to": second_id, "accept": true})).await;
    assert_eq!(next_of(&mut first, "role_changed").await["role"], "viewer");
    assert_eq!(next_of(&mut second, "role_changed").await["role"], "operator");
    let (state, stopped) = second.until(3.0, |s| s["mode"] == "standing" && s["motion"].is_null()).await;
    assert!(stopped, "the walk stopped for the handover: {state}");
    let (ack, _) = first.command("MOVE_FWD").await;
    assert_eq!(ack["status"], "rejected", "the old operator now only watches");
    second.accepted("SIT").await;
    // An answer with no request behind it is an error.
    second.send_json(&json!({"type": "handover", "to": 99, "accept": true})).await;
    assert_eq!(next_of(&mut second, "error").await["code"], "bad_message");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_nobody_in_control_the_request_is_granted_at_once() {
    let server = server().await;
    let (mut page, _) = Client::hello(&server, "viewer", None).await;
    page.send_json(&json!({"type": "request_control", "token": "operator-secret-of-the-server-tests"})).await;
    assert_eq!(next_of(&mut page, "role_changed").await["role"], "operator");
    page.accepted("STAND").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_requester_that_leaves_is_no_handover_and_a_former_operator_that_leaves_stops_nothing() {
    let server = server().await;
    let mut first = Client::operator(&server).await;
    first.accepted("STAND").await;
    assert!(first.until(4.0, |s| s["mode"] == "standing").await.1);

    // Asked, then gone before the answer: the answer finds no request, and control stays.
    let (mut leaving, welcome) = Client::hello(&server, "viewer", None).await;
    let leaving_id = welcome["client_id"].as_u64().unwrap();
    leaving.send_json(&json!({"type": "request_control", "token": "operator-secret-of-the-server-tests"})).await;
    assert_eq!(next_of(&mut first, "handover_request").await["from"], leaving_id);
    drop(leaving);
    // Its session has ended (and so left the seat) once only `first` and this request are open.
    while healthz(server.addr).await["connections"]["open"] != 2 {
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
    first.send_json(&json!({"type": "handover", "to": leaving_id, "accept": true})).await;
    let error = next_of(&mut first, "error").await;
    assert_eq!(error["code"], "bad_message", "{error}");
    first.accepted("MOVE_FWD").await;
    assert!(first.until(1.0, |s| s["mode"] == "walking").await.1, "still the operator");

    // Handed over for real: the old operator's page closing no longer stops the robot.
    let (mut second, welcome) = Client::hello(&server, "viewer", None).await;
    let second_id = welcome["client_id"].as_u64().unwrap();
    second.send_json(&json!({"type": "request_control", "token": "operator-secret-of-the-server-tests"})).await;
    assert_eq!(next_of(&mut first, "handover_request").await["from"], second_id);
    first.send_json(&json!({"type": "handover", "to": second_id, "accept": true})).await;
    assert_eq!(next_of(&mut second, "role_changed").await["role"], "operator");
    second.accepted("MOVE_FWD").await;
    assert!(second.until(1.0, |s| s["mode"] == "walking").await.1);
    drop(first);
    let (state, stopped) =
        second.until(1.0, |s| s["mode"] != "walking" || !s["operator_connected"].as_bool().unwrap()).await;
    assert!(!stopped, "a viewer's page closing stops nothing: {}", state["mode"]);
}
