//! Walking through the real server and simulation, checked in robot time.

mod common;

use common::{Client, height, server, server_with};
use pawlink_server::ServerConfig;
use pawlink_server::arbiter::ArbiterConfig;
use serde_json::Value;

fn pos(state: &Value) -> [f64; 3] {
    let p = &state["base"]["pos"];
    [p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), p[2].as_f64().unwrap()]
}

fn rpy(state: &Value, i: usize) -> f64 {
    state["base"]["rpy"][i].as_f64().unwrap()
}

fn planar_speed(state: &Value) -> f64 {
    let v = &state["base"]["vel"];
    v[0].as_f64().unwrap().hypot(v[1].as_f64().unwrap())
}

#[tokio::test]
async fn forward_stop_turn_and_sit_do_what_the_caregiver_asked() {
    let server = server().await;
    let mut op = Client::operator(&server).await;
    op.accepted("STAND").await;
    assert!(op.until(3.0, |s| s["mode"] == "standing").await.1);

    let start = pos(&op.state().await);
    op.accepted("MOVE_FWD").await;
    let mut max_tilt: f64 = 0.0;
    let (state, walked) = op
        .until(5.0, |s| {
            max_tilt = max_tilt.max(rpy(s, 0).abs()).max(rpy(s, 1).abs());
            pos(s)[0] - start[0] >= 0.3
        })
        .await;
    assert!(walked, "forward ≥ 0.3 m within 5 s; got {:.3} m", pos(&state)[0] - start[0]);
    assert!(max_tilt < 0.3, "roll and pitch stay under 0.3 rad: {max_tilt}");

    op.accepted("STOP").await;
    let (state, stopped) = op.until(1.0, |s| planar_speed(s) < 0.05).await;
    assert!(stopped, "speed under 0.05 m/s within 1 s of STOP: {:.3}", planar_speed(&state));

    let before = op.state().await;
    op.accepted("TURN_LEFT").await;
    let (state, turned) = op.until(5.0, |s| rpy(s, 2) - rpy(&before, 2) > 0.3).await;
    assert!(turned, "heading +0.3 rad within 5 s: {:.3}", rpy(&state, 2) - rpy(&before, 2));
    let (a, b) = (pos(&before), pos(&state));
    assert!((b[0] - a[0]).hypot(b[1] - a[1]) < 0.3, "turning in place");

    op.accepted("SIT").await;
    let (state, sat) = op.until(4.0, |s| height(s) < 0.15).await;
    assert!(sat, "sits below 0.15 m: {:.3}", height(&state));
}

#[tokio::test]
async fn a_walk_stops_by_itself_after_the_configured_time() {
    let config =
        ServerConfig { arbiter: ArbiterConfig { walk_timeout: 2.0, ..ArbiterConfig::default() }, ..Default::default() };
    let server = server_with(config).await;
    let mut op = Client::operator(&server).await;
    op.accepted("STAND").await;
    assert!(op.until(3.0, |s| s["mode"] == "standing").await.1);
    op.accepted("MOVE_BWD").await;
    let started = op.state().await["t"].as_f64().unwrap();
    let (state, ended) = op.until(4.0, |s| s["mode"] == "standing").await;
    assert!(ended, "the walk ended by itself");
    let after = state["t"].as_f64().unwrap() - started;
    assert!((1.9..2.5).contains(&after), "after {after:.2} s of robot time (timeout 2 s)");
    let finished = op.events.iter().find(|e| e["event"] == "motion_finished" && e["motion"] == "walk_backward");
    assert!(finished.expect("a finished event")["detail"].as_str().unwrap().contains("no renewed command"));
    let (state, still) = op.until(1.5, |s| planar_speed(s) < 0.05).await;
    assert!(still, "{state}");
}
