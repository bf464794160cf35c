//! The real-robot path end to end on one machine: the server's Go1 driver talks UDP, byte for
//! byte as on the robot's network, to a virtual Go1 that serves the protocol from the
//! simulation; faults are injected on the robot's side of the link.

mod common;

use std::time::Duration;

use common::{Client, height, server_on};
use pawlink::{BackendConfig, Go1Config, RobotKind};
use pawlink_server::ServerConfig;
use pawlink_virtual_go1::{Faults, Start, VirtualConfig, VirtualGo1};

async fn setup(faults: Faults) -> (VirtualGo1, pawlink_server::RunningServer) {
    setup_robot(VirtualConfig { faults, ..VirtualConfig::default() }).await
}

async fn setup_robot(config: VirtualConfig) -> (VirtualGo1, pawlink_server::RunningServer) {
    let robot = VirtualGo1::spawn(config).unwrap();
    let backend = BackendConfig {
        robot: RobotKind::Go1,
        go1: Go1Config { high: robot.high_addr(), local: "127.0.0.1:0".parse().unwrap(), ..Go1Config::default() },
        ..BackendConfig::default()
    };
    let server = server_on(ServerConfig::default(), &backend).await;
    (robot, server)
}

fn x(state: &serde_json::Value) -> f64 {
    state["base"]["pos"][0].as_f64().unwrap()
}

#[tokio::test]
async fn stand_walk_stop_and_sit_through_the_udp_protocol() {
    let (_robot, server) = setup(Faults::default()).await;
    let mut op = Client::operator(&server).await;
    let first = op.link_up().await;
    assert_eq!(first["robot"], "go1");
    op.accepted("STAND").await;
    let (state, stood) = op.until(4.0, |s| s["mode"] == "standing" && (0.27..=0.31).contains(&height(s))).await;
    assert!(stood, "stands through HighCmd mode 6 → 1: {} m, {}", height(&state), state["mode"]);
    let q = state["joints"]["q"].as_array().unwrap();
    assert!(q.iter().any(|v| v.as_f64().unwrap().abs() > 0.5), "joint states arrive from the HighState");

    let start = x(&state);
    op.accepted("MOVE_FWD").await;
    let (state, walked) = op.until(5.0, |s| x(s) - start >= 0.3).await;
    assert!(walked, "walks ≥ 0.3 m in 5 s through mode 2: {:.3}", x(&state) - start);
    op.accepted("STOP").await;
    let (_, stopped) = op
        .until(1.5, |s| s["base"]["vel"][0].as_f64().unwrap().hypot(s["base"]["vel"][1].as_f64().unwrap()) < 0.05)
        .await;
    assert!(stopped);
    op.accepted("SIT").await;
    let (state, sat) = op.until(4.0, |s| height(s) < 0.15).await;
    assert!(sat, "sits through mode 5: {}", height(&state));
    assert!(op.events.iter().all(|e| e["event"] != "fault"), "no fault on a clean link");
}

#[tokio::test]
async fn a_go1_found_standing_is_standing_and_walks_without_a_stand_up() {
    let (_robot, server) = setup_robot(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).await;
    let mut op = Client::operator(&server).await;
    let mut seen = vec![op.state().await];
    // While the link connects the driver leaves the dog as it is (idle), never damping it.
    let wait = async {
        loop {
            let state = op.state().await;
            let done = state["robot_link"] == "up" && state["mode"] == "standing";
            seen.push(state);
            if done {
                return;
            }
        }
    };
    tokio::time::timeout(common::PATIENCE, wait).await.expect("the dog is reported standing once the link is up");
    let lowest = seen.iter().map(height).fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.26, "the dog stayed up while the link connected: lowest {lowest:.3} m");
    assert!(seen.iter().all(|s| s["mode"] != "fault"), "no fault");

    let start = x(seen.last().unwrap());
    op.accepted("MOVE_FWD").await;
    let (state, walked) = op.until(5.0, |s| x(s) - start >= 0.3).await;
    assert!(walked, "walks at once through mode 2: {:.3} m", x(&state) - start);
    op.accepted("STOP").await;
    op.accepted("SIT").await;
    let (state, sat) = op.until(4.0, |s| s["mode"] == "lying" && height(s) < 0.15).await;
    assert!(sat, "and sits down: {} at {:.3} m", state["mode"], height(&state));
}

#[tokio::test]
async fn stand_up_on_a_fallen_go1_is_a_recovery_stand_that_rights_it() {
    let (_robot, server) = setup_robot(VirtualConfig { start: Start::OnSide, ..VirtualConfig::default() }).await;
    let mut op = Client::operator(&server).await;
    let up = op.link_up().await;
    assert!(up["base"]["rpy"][0].as_f64().unwrap().abs() > 1.0, "on its side: {}", up["base"]["rpy"]);
    op.accepted("STAND").await;
    let (state, stood) = op.until(9.0, |s| s["mode"] == "standing" && height(s) > 0.26).await;
    assert!(stood, "mode 8 rights it and stands it up: {} at {:.3} m", state["mode"], height(&state));
    let roll = state["base"]["rpy"][0].as_f64().unwrap();
    assert!(roll.abs() < 0.1, "level: roll {roll}");
    assert!(op.events.iter().all(|e| e["event"] != "fault"), "righting is no fall: {:?}", op.events);
}

#[tokio::test]
async fn a_commanded_go1_that_falls_is_damped_and_the_fall_reported() {
    let (robot, server) = setup(Faults::default()).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    op.accepted("STAND").await;
    assert!(op.until(5.0, |s| s["mode"] == "standing" && height(s) > 0.27).await.1);
    robot.set_faults(Faults { rolled: Some(1.3), ..Faults::default() });
    let (state, faulted) = op.until(1.0, |s| s["mode"] == "fault").await;
    assert!(faulted, "a fall is a fault: {}", state["mode"]);
    let fault = op.events.iter().find(|e| e["event"] == "fault").expect("a fault event");
    assert!(fault["detail"].as_str().unwrap().contains("fall detected"), "{fault}");
    let (state, down) = op.until(3.0, |s| height(s) < 0.2).await;
    assert!(down, "damped motors let the body down: {}", height(&state));
}

#[tokio::test]
async fn twenty_percent_loss_and_fifty_milliseconds_of_delay_are_ridden_out() {
    for faults in
        [Faults { loss: 0.2, ..Faults::default() }, Faults { delay: Duration::from_millis(50), ..Faults::default() }]
    {
        let (_robot, server) = setup(faults).await;
        let mut op = Client::operator(&server).await;
        op.link_up().await;
        op.accepted("STAND").await;
        let (state, stood) = op.until(5.0, |s| s["mode"] == "standing" && height(s) > 0.27).await;
        assert!(stood, "{faults:?}: {}", state["mode"]);
        assert!(op.events.iter().all(|e| e["event"] != "fault"), "{faults:?}: {:?}", op.events);
    }
}

#[tokio::test]
async fn a_silent_robot_is_a_fault_and_the_link_recovers_after_reset() {
    let (robot, server) = setup(Faults::default()).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    op.accepted("STAND").await;
    assert!(op.until(5.0, |s| s["mode"] == "standing").await.1);
    op.accepted("MOVE_FWD").await;

    robot.set_faults(Faults { silent: true, ..Faults::default() });
    let before = op.state().await["t"].as_f64().unwrap();
    let (state, faulted) = op.until(1.0, |s| s["mode"] == "fault").await;
    assert!(faulted, "silence is a fault: {}", state["mode"]);
    let after = state["t"].as_f64().unwrap() - before;
    // 100 ms of silence, then the next arbiter tick and state frame; generous for a loaded machine.
    assert!(after < 0.6, "reported {after:.3} s after the robot fell silent (timeout 100 ms)");
    let fault = op.events.iter().find(|e| e["event"] == "fault").expect("a fault event");
    assert!(fault["detail"].as_str().unwrap().contains("no valid state"), "{fault}");
    let (ack, _) = op.command("MOVE_FWD").await;
    assert_eq!(ack["status"], "rejected", "no motion while the fault is latched");

    robot.set_faults(Faults::default());
    tokio::time::sleep(Duration::from_millis(300)).await;
    op.accepted("RESET").await;
    op.accepted("STAND").await;
    let (state, stood) = op.until(5.0, |s| s["mode"] == "standing" && height(s) > 0.27).await;
    assert!(stood, "recovers once the link does: {}", state["mode"]);
}

#[tokio::test]
async fn a_link_of_only_corrupted_states_never_comes_up_and_counts_them() {
    let (_robot, server) = setup(Faults { corrupt: 1.0, ..Faults::default() }).await;
    let mut op = Client::operator(&server).await;
    let (state, _) = op.until(2.0, |_| false).await;
    assert_eq!(state["robot_link"], "connecting", "a link with only corrupted states is no link: {state}");
    assert_eq!(state["mode"], "damped", "and no fault: it never was up");
    let note = state["robot_link_note"].as_str().expect("the page is told what the link waits for");
    let refused: u64 = note.split("refused ").nth(1).and_then(|r| r.trim_end_matches(')').parse().ok()).unwrap_or(0);
    assert!(refused > 0, "refused datagrams are counted: {note}");
    let (ack, _) = op.command("STAND").await;
    assert_eq!(ack["status"], "rejected", "no motion on a link that is not up: {ack}");
    assert!(ack["reason"].as_str().unwrap_or_default().contains("connecting"), "{ack}");
}

#[tokio::test]
async fn a_robot_that_answers_late_is_connecting_then_up_never_a_fault() {
    // Long enough that the operator connects well before the link is up (0.5 s in the
    // two-process test of `go1_start_up.rs`).
    let late = Duration::from_millis(1500);
    let (_robot, server) = setup_robot(VirtualConfig { first_state_after: late, ..VirtualConfig::default() }).await;
    let mut op = Client::operator(&server).await;
    let first = op.state().await;
    assert_eq!(first["robot_link"], "connecting", "{first}");
    let note = first["robot_link_note"].as_str().unwrap_or_default();
    assert!(note.contains("waiting for the first state"), "the page says what it waits for: {note}");
    let (ack, _) = op.command("STAND").await;
    assert_eq!(ack["status"], "rejected", "motion waits for the link: {ack}");
    let up = op.link_up().await;
    assert_eq!(up["mode"], "damped", "up, with the motors still damped: {up}");
    assert!(op.events.iter().all(|e| e["event"] != "fault"), "start-up is no fault: {:?}", op.events);
    op.accepted("STAND").await;
    let (state, stood) = op.until(5.0, |s| s["mode"] == "standing").await;
    assert!(stood, "stands once up: {}", state["mode"]);
}

#[tokio::test]
async fn an_obstacle_ahead_stops_forward_walking() {
    let (robot, server) = setup(Faults::default()).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    op.accepted("STAND").await;
    assert!(op.until(5.0, |s| s["mode"] == "standing").await.1);
    op.accepted("MOVE_FWD").await;
    assert!(op.until(3.0, |s| s["base"]["vel"][0].as_f64().unwrap() > 0.1).await.1, "walking");
    robot.set_faults(Faults { obstacle: Some(0.2), ..Faults::default() });
    let (_, stopped) = op.until(1.0, |s| s["mode"] == "fault").await;
    assert!(stopped);
    let fault = op.events.iter().find(|e| e["event"] == "fault").expect("a fault event");
    assert!(fault["detail"].as_str().unwrap().contains("obstacle"), "{fault}");
    let (state, still) = op.until(1.5, |s| s["base"]["vel"][0].as_f64().unwrap().abs() < 0.05).await;
    assert!(still, "the robot stops: {}", state["base"]["vel"]);
}

#[tokio::test]
async fn an_out_of_range_state_damps_the_robot() {
    let (robot, server) = setup(Faults::default()).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    op.accepted("STAND").await;
    assert!(op.until(5.0, |s| s["mode"] == "standing" && height(s) > 0.27).await.1);
    robot.set_faults(Faults { garbage: true, ..Faults::default() });
    let (_, faulted) = op.until(1.0, |s| s["mode"] == "fault").await;
    assert!(faulted);
    let fault = op.events.iter().find(|e| e["event"] == "fault").expect("a fault event");
    assert!(fault["detail"].as_str().unwrap().contains("out-of-range"), "{fault}");
    robot.set_faults(Faults::default());
    let (state, down) = op.until(3.0, |s| height(s) < 0.2).await;
    assert!(down, "damped motors let the body down: {}", height(&state));
}
