//! The low-level driver's safety layers, against a stand-in robot on a loopback socket that
//! records the LowCmds on the wire and answers with LowStates of its choosing.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use pawlink_go1::low::{LOW_CMD_LENGTH, MODE_DAMPING, MODE_SERVO};
use pawlink_go1::low_driver::{DampReason, LowDriverConfig, LowLink, MotorTargets, spawn};
use pawlink_go1::{CrcForm, LowCmd, LowState};
use pawlink_robot::{JointKind, LinkState, NUM_JOINTS};

struct StandIn {
    socket: UdpSocket,
    peer: Option<SocketAddr>,
}

impl StandIn {
    fn new() -> StandIn {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        socket.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        StandIn { socket, peer: None }
    }

    /// The next command on the wire; answered with `reply` unless it is `None`.
    fn exchange(&mut self, reply: Option<&LowState>) -> LowCmd {
        let mut buf = [0u8; 1024];
        let (n, from) = self.socket.recv_from(&mut buf).expect("the driver sends every 2 ms");
        assert_eq!(n, LOW_CMD_LENGTH);
        self.peer = Some(from);
        if let Some(state) = reply {
            self.socket.send_to(&state.encode(CrcForm::Plain), from).unwrap();
        }
        LowCmd::decode(&buf[..n]).expect("a valid LowCmd").0
    }
}

fn healthy(q: f32) -> LowState {
    let mut state = LowState::default();
    state.imu.quaternion = [1.0, 0.0, 0.0, 0.0];
    for m in state.motors.iter_mut().take(NUM_JOINTS) {
        m.q = q;
    }
    state
}

/// Answer healthy states until the driver's link is up (a second of steady states): until then
/// it sends only damping, whatever it is asked for.
fn warm_up(robot: &mut StandIn, link: &LowLink) {
    let start = Instant::now();
    loop {
        let cmd = robot.exchange(Some(&healthy(0.0)));
        // The driver publishes its snapshot before it sends: a command seen on the wire while
        // the snapshot still says connecting was sent while connecting.
        if link.snapshot().link == LinkState::Up {
            return;
        }
        assert!(cmd.motors.iter().all(|m| m.mode == MODE_DAMPING), "damping while connecting");
        assert!(start.elapsed() < Duration::from_secs(10), "the link comes up");
    }
}

fn driver(robot: &StandIn, power_factor: u32) -> LowLink {
    spawn(LowDriverConfig {
        robot: robot.socket.local_addr().unwrap(),
        local: "127.0.0.1:0".parse().unwrap(),
        power_factor,
        max_step: 0.01,
        realtime: false,
    })
    .unwrap()
}

#[test]
fn targets_are_clamped_to_the_joint_limits_and_ramped() {
    let mut robot = StandIn::new();
    let link = driver(&robot, 10);
    let state = healthy(0.0);
    warm_up(&mut robot, &link);
    link.set(MotorTargets::hold([5.0; NUM_JOINTS], 20.0, 0.5));
    let mut last = [0.0f32; NUM_JOINTS];
    let mut servo_seen = false;
    for _ in 0..600 {
        let cmd = robot.exchange(Some(&state));
        if cmd.motors[0].mode != MODE_SERVO {
            continue;
        }
        for (i, (motor, last)) in cmd.motors.iter().zip(last.iter_mut()).enumerate() {
            let (lo, hi) = JointKind::ALL[i % 3].position_limits();
            let q = f64::from(motor.q);
            assert!(q >= lo - 1e-6 && q <= hi + 1e-6, "joint {i} target {q} within limits");
            if servo_seen {
                assert!((motor.q - *last).abs() <= 0.0101, "joint {i} ramps");
            }
            *last = motor.q;
        }
        servo_seen = true;
    }
    assert!(servo_seen);
    let hip_hi = JointKind::Hip.position_limits().1 as f32;
    assert!((last[0] - hip_hi).abs() < 1e-5, "the ramp ends at the limit: {}", last[0]);
    drop(link);
}

#[test]
fn the_power_guard_damps_after_five_overloaded_cycles_and_can_be_released() {
    let mut robot = StandIn::new();
    let link = driver(&robot, 1);
    let mut hot = healthy(0.0);
    for m in hot.motors.iter_mut().take(NUM_JOINTS) {
        m.tau_est = 5.0;
        m.dq = 2.0;
    }
    warm_up(&mut robot, &link);
    link.set(MotorTargets::hold([0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8], 20.0, 0.5));
    let mut cycles = 0;
    loop {
        let cmd = robot.exchange(Some(&hot));
        if cmd.motors[0].mode == MODE_SERVO {
            cycles += 1;
        }
        if cycles > 0 && cmd.motors.iter().take(NUM_JOINTS).all(|m| m.mode == MODE_DAMPING) {
            break;
        }
        assert!(cycles < 100, "the guard trips");
    }
    assert!(cycles >= 5, "not before the vendor's count: {cycles}");
    assert_eq!(link.snapshot().damped, Some(DampReason::Power));
    // Damped it stays, until released with the power back to normal.
    for _ in 0..20 {
        assert_eq!(robot.exchange(Some(&healthy(0.0))).motors[0].mode, MODE_DAMPING);
    }
    link.release();
    let servo = (0..50).any(|_| robot.exchange(Some(&healthy(0.0))).motors[0].mode == MODE_SERVO);
    assert!(servo, "released, the targets are followed again");
}

#[test]
fn silence_or_a_broken_state_damps_the_robot() {
    let mut robot = StandIn::new();
    let link = driver(&robot, 10);
    warm_up(&mut robot, &link);
    link.set(MotorTargets::hold([0.0; NUM_JOINTS], 20.0, 0.5));
    assert!((0..50).any(|_| robot.exchange(Some(&healthy(0.0))).motors[0].mode == MODE_SERVO));
    // The robot stops answering.
    let quiet = Instant::now();
    let mut damped_after = None;
    for _ in 0..200 {
        if robot.exchange(None).motors[0].mode == MODE_DAMPING {
            damped_after = Some(quiet.elapsed());
            break;
        }
    }
    assert!(damped_after.is_some(), "silence damps");
    assert_eq!(link.snapshot().damped, Some(DampReason::LinkLost));

    // The link is back: a release lets the targets through again.
    for _ in 0..10 {
        assert_eq!(robot.exchange(Some(&healthy(0.0))).motors[0].mode, MODE_DAMPING, "still damped until released");
    }
    link.release();
    assert!((0..50).any(|_| robot.exchange(Some(&healthy(0.0))).motors[0].mode == MODE_SERVO));
    let mut broken = healthy(0.0);
    broken.imu.quaternion = [f32::NAN; 4];
    let damped = (0..50).any(|_| robot.exchange(Some(&broken)).motors[0].mode == MODE_DAMPING);
    assert!(damped);
    assert!(matches!(link.snapshot().damped, Some(DampReason::BadState(_))));
}

#[test]
fn a_robot_that_starts_late_or_stutters_while_connecting_is_damped_and_no_fault() {
    let mut robot = StandIn::new();
    let link = driver(&robot, 10);
    link.set(MotorTargets::hold([0.0; NUM_JOINTS], 20.0, 0.5));
    // Silent for 0.5 s, then 0.5 s of states, 0.3 s of silence, then steady.
    let start = Instant::now();
    let phases = [(0.5, false), (1.0, true), (1.3, false)];
    while let Some(&(_, answer)) = phases.iter().find(|(until, _)| start.elapsed().as_secs_f64() < *until) {
        let cmd = robot.exchange(answer.then_some(&healthy(0.0)));
        assert!(cmd.motors.iter().all(|m| m.mode == MODE_DAMPING), "damped while connecting");
    }
    let s = link.snapshot();
    assert_eq!((s.link, s.damped), (LinkState::Connecting, None), "silence while connecting is no fault");
    assert!(s.link_note.unwrap_or_default().contains("went quiet"), "the note says what happened");
    let steady = Instant::now();
    warm_up(&mut robot, &link);
    assert!(steady.elapsed() >= Duration::from_millis(950), "a fresh second of steady states: {:?}", steady.elapsed());
    let servo = (0..50).any(|_| robot.exchange(Some(&healthy(0.0))).motors[0].mode == MODE_SERVO);
    assert!(servo, "up, the targets are followed without a release");
}
