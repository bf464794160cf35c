//! Interpolation between states, the live clock (smooth display-rate playback a little behind
//! the newest state; stale detection) and replay of a recorded log.

use glam::{Quat, Vec3};
use pawlink_viz::sample::Sample;
use pawlink_viz::timeline::{LIVE_DELAY_S, LiveClock, ReplayClock, STALE_AFTER_MS, Timeline, parse_state_log};

fn sample(t: f64, thigh: f32, x: f32, yaw: f32) -> Sample {
    let mut q = [0.0; 12];
    q[4] = thigh;
    Sample {
        t,
        base_pos: Vec3::new(x, 0.0, 0.3),
        base_rot: Quat::from_rotation_z(yaw),
        q,
        foot_force: [30.0 + thigh; 4],
        gesture: None,
        foot_target: None,
        mode: "standing".into(),
    }
}

#[test]
fn halfway_between_two_states_is_halfway_in_every_quantity() {
    let mut timeline = Timeline::live();
    timeline.push(sample(1.0, 0.0, 0.0, 0.0));
    timeline.push(sample(1.02, 1.0, 0.1, 0.4));
    let mid = timeline.at(1.01).unwrap();
    assert!((mid.q[4] - 0.5).abs() < 1e-5);
    assert!((mid.base_pos.x - 0.05).abs() < 1e-6);
    assert!((mid.base_rot.angle_between(Quat::from_rotation_z(0.2))).abs() < 1e-4);
    assert!((mid.foot_force[0] - 30.5).abs() < 1e-4);
    // Clamped at the ends.
    assert_eq!(timeline.at(0.5).unwrap().q[4], 0.0);
    assert_eq!(timeline.at(9.0).unwrap().q[4], 1.0);
}

#[test]
fn late_states_are_dropped_and_a_restarted_robot_clock_starts_over() {
    let mut timeline = Timeline::live();
    assert!(timeline.push(sample(5.0, 0.0, 0.0, 0.0)));
    assert!(timeline.push(sample(5.02, 0.0, 0.0, 0.0)));
    assert!(!timeline.push(sample(5.01, 0.0, 0.0, 0.0)), "out of order");
    assert_eq!(timeline.len(), 2);
    assert!(timeline.push(sample(0.0, 0.0, 0.0, 0.0)), "a restart");
    assert_eq!(timeline.span(), Some((0.0, 0.0)));
}

#[test]
fn the_live_view_bounds_its_memory() {
    let mut timeline = Timeline::live();
    for i in 0..1000 {
        timeline.push(sample(f64::from(i) * 0.02, 0.0, 0.0, 0.0));
    }
    assert_eq!(timeline.len(), pawlink_viz::timeline::LIVE_CAPACITY);
}

#[test]
fn the_live_clock_draws_a_little_behind_the_newest_state_and_moves_smoothly() {
    let mut clock = LiveClock::default();
    assert!(clock.is_stale(0.0), "no state yet");
    assert_eq!(clock.robot_time(0.0), None);
    // States every 20 ms of robot time, arriving with up to 8 ms of network jitter.
    let jitter = [0.0, 6.0, 2.0, 8.0, 1.0, 5.0];
    for i in 0..60 {
        let t = 10.0 + f64::from(i) * 0.02;
        clock.arrived(t, 1000.0 + f64::from(i) * 20.0 + jitter[i as usize % jitter.len()]);
    }
    // The state of t = 11.18 would arrive at 2180 ms without jitter: at that wall time the view
    // draws LIVE_DELAY_S behind it (the clock follows the fastest arrivals, not the late ones).
    let t = clock.robot_time(2180.0).unwrap();
    assert!((11.18 - t - LIVE_DELAY_S).abs() < 0.003, "{t}");
    // 60 fps frames over the next 100 ms: robot time advances monotonically at wall speed.
    let mut last = f64::NEG_INFINITY;
    for k in 0..6 {
        let now = 2180.0 + f64::from(k) * 16.7;
        let t = clock.robot_time(now).unwrap();
        assert!(t >= last, "time went back: {t} after {last}");
        if k > 0 {
            assert!((t - last - 0.0167).abs() < 0.002, "step {}", t - last);
        }
        last = t;
    }
    // The last state arrived at 2185 ms.
    assert!(!clock.is_stale(2185.0 + STALE_AFTER_MS - 1.0));
    assert!(clock.is_stale(2185.0 + STALE_AFTER_MS + 1.0));
}

#[test]
fn the_replay_clock_plays_at_any_speed_and_pauses() {
    let mut clock = ReplayClock::new(2.0);
    let span = (2.0, 12.0);
    assert_eq!(clock.robot_time(0.0, span), 2.0);
    clock.speed = 4.0;
    assert!((clock.robot_time(1000.0, span) - 6.0).abs() < 1e-9);
    clock.paused = true;
    assert!((clock.robot_time(3000.0, span) - 6.0).abs() < 1e-9);
    clock.paused = false;
    assert_eq!(clock.robot_time(10_000.0, span), 12.0, "held at the end");
    clock.seek(3.0);
    assert_eq!(clock.robot_time(10_000.0, span), 3.0);
}

fn state_line(t: f64, envelope: bool) -> String {
    let zeros = vec![0.0; 12];
    let foot = serde_json::json!({ "pos_body": [0.0, 0.0, -0.3], "height": 0.0 });
    let mut state = serde_json::json!({
        "t": t, "mode": "standing", "motion": null, "speed": 0.2,
        "base": { "pos": [0.0, 0.0, 0.3], "quat": [1.0, 0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "vel": [0.0, 0.0, 0.0], "gyro": [0.0, 0.0, 0.0] },
        "joints": { "q": zeros, "dq": zeros, "tau": zeros },
        "foot_force": [30.0, 30.0, 30.0, 30.0],
        "feet": [foot, foot, foot, foot],
        "gesture": { "gesture": "G2", "policy": "g2", "phase": "active", "foot_target_body": [0.35, 0.15, -0.1] },
        "operator_connected": true, "robot": "sim", "command_latency_ms": null,
        "health": {}
    });
    if envelope {
        state["type"] = "state".into();
    }
    state.to_string()
}

#[test]
fn a_recorded_log_reads_with_or_without_envelopes_and_skips_other_messages() {
    let log = [
        state_line(1.0, true),
        r#"{"type":"event","event":"motion_started"}"#.to_owned(),
        String::new(),
        state_line(1.02, false),
    ]
    .join("\n");
    let timeline = parse_state_log(&log).unwrap();
    assert_eq!(timeline.len(), 2);
    let s = timeline.at(1.0).unwrap();
    assert_eq!(s.gesture, Some(("G2".into(), "active".into())));
    assert_eq!(s.foot_target, Some((1, Vec3::new(0.35, 0.15, -0.1))), "G2 points with the front left leg");
    let bad = format!("{}\n{{\"t\": \"soon\"}}\n", state_line(1.0, true));
    assert!(parse_state_log(&bad).unwrap_err().starts_with("line 2:"));
    assert!(parse_state_log("not json").unwrap_err().contains("line 1"));
    assert_eq!(parse_state_log("\n\n").unwrap_err(), "the log holds no state messages");
}

#[test]
fn a_robot_at_rest_looks_the_same_and_any_visible_change_does_not() {
    let a = sample(1.0, 0.5, 0.0, 0.0);
    let mut b = sample(1.02, 0.5 + 1e-5, 1e-6, 0.0);
    assert!(a.looks_like(&b), "sensor noise draws the same picture");
    b.q[4] += 1e-3;
    assert!(!a.looks_like(&b), "a joint moved");
    let mut c = sample(1.02, 0.5, 0.0, 0.0);
    c.foot_force[0] += 1.0;
    assert!(!a.looks_like(&c), "a force arrow grew");
    let mut d = sample(1.02, 0.5, 0.0, 0.0);
    d.mode = "estop".into();
    assert!(!a.looks_like(&d), "the mode colours the picture");
}
