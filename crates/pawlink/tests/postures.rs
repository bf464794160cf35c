//! The real server and simulation, driven over the websocket: postures and the E-stop, checked
//! in robot time (the state's `t`).

mod common;

use common::{Client, height, server};

#[tokio::test]
async fn stand_reaches_standing_height_within_three_seconds_and_sit_goes_below_fifteen_centimetres() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    let first = op.state().await;
    assert_eq!(first["mode"], "damped", "the robot starts lying, damped");
    assert!(height(&first) < 0.15);

    op.accepted("STAND").await;
    let (state, stood) = op.until(3.0, |s| (0.27..=0.31).contains(&height(s)) && s["mode"] == "standing").await;
    assert!(stood, "standing 0.27–0.31 m within 3 s of robot time; got {} m in mode {}", height(&state), state["mode"]);
    let roll = state["base"]["rpy"][0].as_f64().unwrap();
    let pitch = state["base"]["rpy"][1].as_f64().unwrap();
    assert!(roll.abs() < 0.1 && pitch.abs() < 0.1, "level stand: roll {roll}, pitch {pitch}");
    let load: f64 = state["foot_force"].as_array().unwrap().iter().map(|f| f.as_f64().unwrap()).sum();
    assert!(load > 100.0, "the four feet carry the body: {load} N");

    op.accepted("SIT").await;
    let (state, sat) = op.until(3.0, |s| height(s) < 0.15 && s["mode"] == "lying").await;
    assert!(sat, "below 0.15 m within 3 s; got {} m, mode {}", height(&state), state["mode"]);
    let kinds: Vec<_> = op.events.iter().map(|e| (e["event"].clone(), e["motion"].clone())).collect();
    assert!(kinds.contains(&("motion_finished".into(), "stand_up".into())), "{kinds:?}");
    assert!(kinds.contains(&("motion_finished".into(), "sit_down".into())), "{kinds:?}");
}

#[tokio::test]
async fn estop_damps_the_robot_and_refuses_motion_until_reset() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    op.accepted("STAND").await;
    let (_, stood) = op.until(3.0, |s| s["mode"] == "standing").await;
    assert!(stood);

    let mut viewer = Client::viewer(&server).await;
    viewer.accepted("ESTOP").await;
    let (state, damped) = op.until(2.0, |s| s["mode"] == "estop" && height(s) < 0.2).await;
    assert!(damped, "damped motors let the body down: {} m, mode {}", height(&state), state["mode"]);
    let torques = state["joints"]["tau"].as_array().unwrap();
    let speeds = state["joints"]["dq"].as_array().unwrap();
    for (tau, dq) in torques.iter().zip(speeds) {
        assert!(tau.as_f64().unwrap() * dq.as_f64().unwrap() <= 1e-9, "damping only resists motion");
    }

    for command in ["STAND", "SIT", "MOVE_FWD", "TURN_LEFT", "SPEED_UP", "STOP"] {
        let (ack, _) = op.command(command).await;
        assert_eq!(ack["status"], "rejected", "{command} while latched");
        assert!(ack["reason"].as_str().unwrap().contains("RESET"), "{ack}");
    }
    let (ack, error) = viewer.command("RESET").await;
    assert_eq!(ack["status"], "rejected", "a viewer cannot clear the E-stop");
    assert_eq!(error.unwrap()["code"], "not_allowed");

    op.accepted("RESET").await;
    assert_eq!(op.state().await["mode"], "damped");
    op.accepted("STAND").await;
    let (state, stood) = op.until(3.0, |s| (0.27..=0.31).contains(&height(s)) && s["mode"] == "standing").await;
    assert!(stood, "stands again after RESET: {} m", height(&state));
}

#[tokio::test]
async fn losing_the_operator_stops_a_walk() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    let mut viewer = Client::viewer(&server).await;
    op.accepted("STAND").await;
    assert!(op.until(3.0, |s| s["mode"] == "standing").await.1);
    op.accepted("MOVE_FWD").await;
    assert_eq!(viewer.until(1.0, |s| s["mode"] == "walking").await.0["mode"], "walking");
    drop(op);
    let (state, stopped) = viewer.until(2.0, |s| s["mode"] == "standing" && s["operator_connected"] == false).await;
    assert!(stopped, "{state}");
    assert!(viewer.events.iter().any(|e| e["event"] == "operator_disconnected"));
}

#[tokio::test]
async fn a_critical_battery_refuses_to_stand_and_says_why() {
    let mut backend = pawlink::BackendConfig::default();
    backend.sim.battery_percent = 9.0;
    let server = common::server_on(pawlink_server::ServerConfig::default(), &backend).await;
    let mut op = Client::operator(&server).await;
    let (state, reported) = op.until(1.0, |s| s["health"]["battery_percent"].as_f64().is_some_and(|p| p < 10.0)).await;
    assert!(reported, "the state carries the battery: {}", state["health"]);
    assert!(state["health"]["battery_voltage"].as_f64().unwrap() > 18.0);
    let (ack, _) = op.command("STAND").await;
    assert_eq!(ack["status"], "rejected");
    assert!(ack["reason"].as_str().unwrap().contains("battery"), "{ack}");
    // The one-time `low_battery` event may come before this client connects (the arbiter's
    // unit tests check it); the state's battery figure is what every client sees.
}
