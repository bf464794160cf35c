//! The arbiter as a state machine: every pair of commands from every state, and races.

use super::*;

const OP: Role = Role::Operator;

/// A backend as the arbiter sees it: applies commands, finishes transitions after a while.
struct Backend {
    snapshot: RobotSnapshot,
    since: f64,
}

impl Backend {
    fn new() -> Self {
        Backend { snapshot: RobotSnapshot { link: LinkState::Up, ..RobotSnapshot::default() }, since: 0.0 }
    }

    fn apply(&mut self, command: Option<RobotCommand>) {
        if let Some(command) = command {
            self.snapshot.command = Some(command);
            self.snapshot.commands_applied += 1;
            self.snapshot.activity = match command {
                RobotCommand::Damp => Activity::Damped,
                RobotCommand::HoldPose => Activity::Holding,
                RobotCommand::Walk { .. } => Activity::Walking,
                RobotCommand::Gesture(_) => Activity::Gesturing,
                _ => Activity::Transition,
            };
            self.since = self.snapshot.t;
        }
    }

    fn advance(&mut self, dt: f64) {
        self.snapshot.t += dt;
        if self.snapshot.activity == Activity::Transition && self.snapshot.t - self.since > 2.0 {
            self.snapshot.activity = Activity::Holding;
        }
        // A gesture: settle, active, return, then the short move to the stand.
        if self.snapshot.activity == Activity::Gesturing && self.snapshot.t - self.since > 7.0 {
            self.snapshot.activity = Activity::Holding;
        }
    }
}

/// Run a command through arbiter and backend.
fn send(a: &mut Arbiter, b: &mut Backend, command: Command, role: Role) -> Decision {
    let d = a.command(command, role, b.snapshot.t);
    b.apply(d.robot);
    d
}

/// Let `seconds` of robot time pass, observing every 20 ms.
fn wait(a: &mut Arbiter, b: &mut Backend, seconds: f64) {
    let steps = (seconds / 0.02).round() as usize;
    for _ in 0..steps {
        b.advance(0.02);
        let d = a.observe(&b.snapshot);
        b.apply(d.robot);
    }
}

fn accepted(d: &Decision) -> bool {
    matches!(d.verdict, Some(Ok(_)))
}

/// Named starting states, reached through the public interface.
fn states() -> Vec<(&'static str, Arbiter, Backend)> {
    let mut out = Vec::new();
    let fresh = || (Arbiter::new(ArbiterConfig::default()).with_gestures(vec![Gesture::G1]), Backend::new());
    let (a, b) = fresh();
    out.push(("damped", a, b));
    let (mut a, mut b) = fresh();
    send(&mut a, &mut b, Command::Stand, OP);
    out.push(("standing_up", a.clone(), Backend { ..clone_backend(&b) }));
    wait(&mut a, &mut b, 3.0);
    out.push(("standing", a.clone(), clone_backend(&b)));
    let mut gesturing = (a.clone(), clone_backend(&b));
    send(&mut gesturing.0, &mut gesturing.1, Command::G1, OP);
    out.push(("gesturing", gesturing.0, gesturing.1));
    send(&mut a, &mut b, Command::MoveFwd, OP);
    out.push(("walking", a.clone(), clone_backend(&b)));
    send(&mut a, &mut b, Command::Sit, OP);
    out.push(("sitting_down", a.clone(), clone_backend(&b)));
    wait(&mut a, &mut b, 3.0);
    out.push(("lying", a.clone(), clone_backend(&b)));
    send(&mut a, &mut b, Command::Estop, OP);
    out.push(("estop", a.clone(), clone_backend(&b)));
    let (mut a, mut b) = fresh();
    b.snapshot.activity = Activity::Holding;
    wait(&mut a, &mut b, 0.1);
    out.push(("found_standing", a, b));
    let (mut a, mut b) = fresh();
    send(&mut a, &mut b, Command::Stand, OP);
    b.snapshot.fault = Some("fall detected".into());
    let d = a.observe(&b.snapshot);
    b.apply(d.robot);
    out.push(("fault", a, b));
    out
}

fn clone_backend(b: &Backend) -> Backend {
    Backend { snapshot: b.snapshot.clone(), since: b.since }
}

#[test]
fn starting_states_have_the_expected_modes() {
    let modes: Vec<_> = states().into_iter().map(|(name, a, _)| (name, a.mode(), a.motion())).collect();
    assert_eq!(
        modes,
        vec![
            ("damped", Mode::Damped, None),
            ("standing_up", Mode::Transition, Some(Motion::StandUp)),
            ("standing", Mode::Standing, None),
            ("gesturing", Mode::Gesturing, Some(Motion::Gesture)),
            ("walking", Mode::Walking, Some(Motion::WalkForward)),
            ("sitting_down", Mode::Transition, Some(Motion::SitDown)),
            ("lying", Mode::Lying, None),
            ("estop", Mode::Estop, None),
            ("found_standing", Mode::Standing, None),
            ("fault", Mode::Fault, None),
        ]
    );
}

#[test]
fn until_the_first_command_the_posture_is_the_one_the_robot_reports() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    b.snapshot.activity = Activity::Holding;
    b.snapshot.link = LinkState::Connecting;
    wait(&mut a, &mut b, 0.1);
    assert_eq!(a.mode(), Mode::Damped, "nothing is taken from a link that is not up");
    b.snapshot.link = LinkState::Up;
    wait(&mut a, &mut b, 0.1);
    assert_eq!(a.mode(), Mode::Standing, "a booted Go1 stands");
    assert!(accepted(&send(&mut a, &mut b, Command::MoveFwd, OP)), "and may walk at once");
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    b.snapshot.activity = Activity::Holding;
    wait(&mut a, &mut b, 0.1);
    b.snapshot.activity = Activity::Damped;
    wait(&mut a, &mut b, 0.1);
    assert_eq!(a.mode(), Mode::Damped, "laid down with the remote: damped again");
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    send(&mut a, &mut b, Command::Estop, OP);
    send(&mut a, &mut b, Command::Reset, OP);
    b.snapshot.activity = Activity::Holding;
    wait(&mut a, &mut b, 0.1);
    assert_eq!(a.mode(), Mode::Damped, "once commanded, the arbiter's own account counts");
}

/// Invariants that hold after any decision.
fn check_decision(state: &str, what: &str, d: &Decision, a: &Arbiter) {
    let ctx = format!("{state}: {what}");
    assert!(d.verdict.is_some(), "{ctx}: every command gets a verdict");
    if !accepted(d) {
        assert!(d.robot.is_none(), "{ctx}: a rejected command sends nothing to the robot");
        assert!(d.happenings.is_empty(), "{ctx}: a rejected command changes nothing");
    }
    if matches!(a.mode(), Mode::Estop | Mode::Fault) {
        assert!(matches!(d.robot, None | Some(RobotCommand::Damp)), "{ctx}: latched means damped");
        assert!(a.motion().is_none(), "{ctx}: nothing runs while latched");
    }
    match (a.mode(), a.motion()) {
        (Mode::Walking, Some(m)) => assert!(is_walk(m), "{ctx}"),
        (Mode::Gesturing, Some(m)) => assert_eq!(m, Motion::Gesture, "{ctx}"),
        (Mode::Gesturing, None) => panic!("{ctx}: gesturing without a gesture motion"),
        (Mode::Transition, Some(m)) => assert!(!is_walk(m) && m != Motion::Gesture, "{ctx}"),
        (Mode::Walking, None) => panic!("{ctx}: walking without a walk motion"),
        (_, Some(_)) if !matches!(a.mode(), Mode::Transition | Mode::Gesturing) => {
            panic!("{ctx}: motion in mode {:?}", a.mode())
        }
        _ => {}
    }
}

#[test]
fn every_pair_of_commands_from_every_state_keeps_the_invariants() {
    for (name, base_a, base_b) in states() {
        for first in Command::ALL {
            for second in Command::ALL {
                let mut a = base_a.clone();
                let mut b = clone_backend(&base_b);
                let d1 = send(&mut a, &mut b, first, OP);
                check_decision(name, &format!("{first}"), &d1, &a);
                let mid = a.mode();
                let motion_before_second = a.motion();
                let d2 = send(&mut a, &mut b, second, OP);
                check_decision(name, &format!("{first} then {second}"), &d2, &a);
                if mid == Mode::Estop && !matches!(second, Command::Estop | Command::Reset) {
                    assert!(!accepted(&d2), "{name}: {second} after ESTOP must be refused");
                }
                if second == Command::Estop {
                    assert!(accepted(&d2) && a.mode() == Mode::Estop, "{name}: ESTOP always wins");
                    assert!(mid == Mode::Estop || d2.robot == Some(RobotCommand::Damp), "{name}: ESTOP damps");
                }
                let interleaved = matches!(
                    (motion_before_second, second),
                    (Some(Motion::StandUp), Command::Sit) | (Some(Motion::SitDown), Command::Stand)
                );
                if interleaved {
                    assert!(!accepted(&d2), "{name}: {first} then {second} interleaved postures");
                }
                assert_eq!(a.robot_commands, b.snapshot.commands_applied, "{name}: {first} {second}");
            }
        }
    }
}

#[test]
fn viewers_may_only_send_estop_and_change_nothing_otherwise() {
    for (name, base_a, base_b) in states() {
        for command in Command::ALL {
            let mut a = base_a.clone();
            let mut b = clone_backend(&base_b);
            let (mode, motion, speed) = (a.mode(), a.motion(), a.speed());
            let d = send(&mut a, &mut b, command, Role::Viewer);
            if command == Command::Estop {
                assert!(accepted(&d));
                assert_eq!(a.mode(), Mode::Estop, "{name}");
            } else {
                assert!(matches!(d.verdict, Some(Err(Rejection::NotAllowed(_)))), "{name}: viewer {command}");
                assert_eq!((a.mode(), a.motion(), a.speed()), (mode, motion, speed), "{name}: viewer {command}");
            }
        }
    }
}

#[test]
fn stand_and_sit_never_interleave() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    assert!(accepted(&send(&mut a, &mut b, Command::Stand, OP)));
    let d = send(&mut a, &mut b, Command::Sit, OP);
    assert!(matches!(d.verdict, Some(Err(Rejection::Busy(_)))));
    assert_eq!(a.motion(), Some(Motion::StandUp));
    wait(&mut a, &mut b, 3.0);
    assert!(accepted(&send(&mut a, &mut b, Command::Sit, OP)));
    let d = send(&mut a, &mut b, Command::Stand, OP);
    assert!(matches!(d.verdict, Some(Err(Rejection::Busy(_)))));
    assert_eq!(a.motion(), Some(Motion::SitDown));
    // STOP ends the transition midway; then either posture may be asked for.
    assert_eq!(send(&mut a, &mut b, Command::Stop, OP).robot, Some(RobotCommand::HoldPose));
    assert_eq!(a.mode(), Mode::Transition);
    assert_eq!(send(&mut a, &mut b, Command::Stand, OP).robot, Some(RobotCommand::StandUp));
}

#[test]
fn a_new_motion_stops_the_previous_one_at_once() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    send(&mut a, &mut b, Command::MoveFwd, OP);
    let d = send(&mut a, &mut b, Command::TurnLeft, OP);
    assert_eq!(d.robot, Some(RobotCommand::Walk { vx: 0.0, vy: 0.0, yaw_rate: 0.5 }));
    let kinds: Vec<_> = d.happenings.iter().map(|h| (h.kind, h.motion)).collect();
    assert_eq!(
        kinds,
        vec![
            (EventKind::MotionInterrupted, Some(Motion::WalkForward)),
            (EventKind::MotionStarted, Some(Motion::TurnLeft))
        ]
    );
    let d = send(&mut a, &mut b, Command::Sit, OP);
    assert_eq!(d.robot, Some(RobotCommand::LieDown));
    assert_eq!(a.motion(), Some(Motion::SitDown));
}

#[test]
fn walking_needs_a_stand_and_uses_the_selected_speed() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    assert_eq!(send(&mut a, &mut b, Command::MoveFwd, OP).verdict, Some(Err(Rejection::NotStanding)));
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    assert!((a.speed() - 0.2).abs() < 1e-12, "starts at 0.2 m/s");
    assert_eq!(
        send(&mut a, &mut b, Command::MoveBwd, OP).robot,
        Some(RobotCommand::Walk { vx: -0.2, vy: 0.0, yaw_rate: 0.0 })
    );
    let d = send(&mut a, &mut b, Command::SpeedUp, OP);
    assert_eq!(
        d.robot,
        Some(RobotCommand::Walk { vx: -0.3, vy: 0.0, yaw_rate: 0.0 }),
        "speed applies to the running walk"
    );
    for _ in 0..2 {
        assert!(accepted(&send(&mut a, &mut b, Command::SpeedUp, OP)));
    }
    assert!((a.speed() - 0.5).abs() < 1e-12);
    assert!(matches!(send(&mut a, &mut b, Command::SpeedUp, OP).verdict, Some(Err(Rejection::SpeedLimit(_)))));
    for _ in 0..4 {
        send(&mut a, &mut b, Command::SpeedDown, OP);
    }
    assert!((a.speed() - 0.1).abs() < 1e-12);
    assert!(matches!(send(&mut a, &mut b, Command::SpeedDown, OP).verdict, Some(Err(Rejection::SpeedLimit(_)))));
}

#[test]
fn a_walk_stops_by_itself_unless_renewed() {
    let mut a = Arbiter::new(ArbiterConfig { walk_timeout: 2.0, ..ArbiterConfig::default() });
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    send(&mut a, &mut b, Command::MoveFwd, OP);
    wait(&mut a, &mut b, 1.5);
    assert_eq!(send(&mut a, &mut b, Command::MoveFwd, OP).robot, None, "a renewal sends nothing new");
    wait(&mut a, &mut b, 1.5);
    assert_eq!(a.mode(), Mode::Walking, "renewed 1.5 s ago, timeout 2 s");
    wait(&mut a, &mut b, 0.6);
    assert_eq!(a.mode(), Mode::Standing);
    assert_eq!(b.snapshot.command, Some(RobotCommand::BalanceStand));
}

#[test]
fn estop_latches_until_reset_and_leaves_the_robot_damped() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    let d = send(&mut a, &mut b, Command::Estop, Role::Viewer);
    assert_eq!(d.robot, Some(RobotCommand::Damp));
    assert_eq!(d.happenings[0].kind, EventKind::MotionInterrupted);
    for command in [Command::Stand, Command::Sit, Command::MoveFwd, Command::Stop, Command::SpeedUp] {
        assert!(matches!(send(&mut a, &mut b, command, OP).verdict, Some(Err(Rejection::Latched(_)))));
    }
    assert!(!accepted(&send(&mut a, &mut b, Command::Reset, Role::Viewer)), "only the operator clears it");
    assert!(accepted(&send(&mut a, &mut b, Command::Reset, OP)));
    assert_eq!(a.mode(), Mode::Damped);
    assert_eq!(send(&mut a, &mut b, Command::MoveFwd, OP).verdict, Some(Err(Rejection::NotStanding)));
    assert_eq!(send(&mut a, &mut b, Command::Stand, OP).robot, Some(RobotCommand::StandUp));
}

#[test]
fn a_robot_fault_damps_and_latches_once() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    b.snapshot.fault = Some("fall detected".into());
    let d = a.observe(&b.snapshot);
    assert_eq!(d.robot, Some(RobotCommand::Damp));
    b.apply(d.robot);
    assert_eq!(a.mode(), Mode::Fault);
    assert_eq!(a.observe(&b.snapshot).robot, None, "the same fault is handled once");
    send(&mut a, &mut b, Command::Reset, OP);
    assert_eq!(a.observe(&b.snapshot).robot, None, "a stale report does not latch again");
    assert_eq!(a.mode(), Mode::Damped);
}

#[test]
fn a_stale_report_does_not_finish_a_new_transition() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    send(&mut a, &mut b, Command::Sit, OP);
    // The backend has not applied SIT yet: its report still says "holding" the stand.
    let mut stale = b.snapshot.clone();
    stale.commands_applied -= 1;
    stale.activity = Activity::Holding;
    assert!(a.observe(&stale).happenings.is_empty());
    assert_eq!(a.motion(), Some(Motion::SitDown));
}

#[test]
fn losing_the_operator_stops_the_robot() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    send(&mut a, &mut b, Command::TurnRight, OP);
    let d = a.operator_lost();
    assert_eq!(d.robot, Some(RobotCommand::BalanceStand));
    assert_eq!(a.mode(), Mode::Standing);
    assert!(d.happenings.iter().any(|h| h.kind == EventKind::OperatorDisconnected));
}

#[test]
fn a_lost_heartbeat_stops_a_walk_but_lets_a_stand_up_finish_and_leaves_an_idle_robot_alone() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    assert_eq!(a.heartbeat_lost(), Decision::default(), "nothing runs: nothing happens");
    send(&mut a, &mut b, Command::Stand, OP);
    assert_eq!(a.heartbeat_lost(), Decision::default(), "a stand-up finishes");
    wait(&mut a, &mut b, 3.0);
    assert_eq!(a.mode(), Mode::Standing);
    send(&mut a, &mut b, Command::MoveFwd, OP);
    let d = a.heartbeat_lost();
    assert_eq!(d.robot, Some(RobotCommand::BalanceStand));
    assert_eq!(d.verdict, None, "no command to answer");
    assert!(d.happenings.iter().any(|h| h.kind == EventKind::HeartbeatLost));
    assert_eq!(a.mode(), Mode::Standing);
    assert_eq!(a.heartbeat_lost(), Decision::default(), "stopped once");
}

#[test]
fn a_low_battery_warns_once_and_a_critical_one_sits_the_robot_down() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    send(&mut a, &mut b, Command::MoveFwd, OP);
    assert!(a.battery(50.0, b.snapshot.t).happenings.is_empty());
    let d = a.battery(18.0, b.snapshot.t);
    assert_eq!(d.happenings.len(), 1);
    assert_eq!(d.robot, None, "a low battery only warns");
    assert!(a.battery(17.0, b.snapshot.t).happenings.is_empty(), "once");
    let d = a.battery(9.0, b.snapshot.t);
    assert_eq!(d.robot, Some(RobotCommand::LieDown));
    b.apply(d.robot);
    assert_eq!(a.motion(), Some(Motion::SitDown));
    for command in [Command::Stand, Command::MoveFwd, Command::TurnLeft] {
        assert!(matches!(send(&mut a, &mut b, command, OP).verdict, Some(Err(Rejection::Battery(_)))));
    }
    assert!(accepted(&send(&mut a, &mut b, Command::Estop, OP)), "the E-stop still works");
    assert!(a.battery(95.0, b.snapshot.t).happenings.is_empty(), "a fresh battery clears the warnings");
    send(&mut a, &mut b, Command::Reset, OP);
    assert!(accepted(&send(&mut a, &mut b, Command::Stand, OP)));
}

/// Deterministic pseudo-random numbers (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

#[test]
fn racing_operators_viewers_and_robot_reports_keep_the_invariants() {
    for seed in 1..=40u64 {
        let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut a = Arbiter::new(ArbiterConfig { walk_timeout: 1.0, ..ArbiterConfig::default() });
        let mut b = Backend::new();
        let mut last_renewal = 0.0;
        for step in 0..600 {
            match rng.next() % 10 {
                0..=4 => {
                    let command = Command::ALL[(rng.next() % Command::ALL.len() as u64) as usize];
                    let role = if rng.next().is_multiple_of(4) { Role::Viewer } else { OP };
                    let d = send(&mut a, &mut b, command, role);
                    check_decision("race", &format!("seed {seed} step {step}: {role:?} {command}"), &d, &a);
                    if accepted(&d) && walk_motion(command).is_some() {
                        last_renewal = b.snapshot.t;
                    }
                }
                5 if rng.next().is_multiple_of(20) => {
                    b.snapshot.fault = Some(format!("fault at step {step}"));
                    wait(&mut a, &mut b, 0.02);
                    assert_eq!(a.mode(), Mode::Fault, "seed {seed} step {step}");
                    b.snapshot.fault = None;
                }
                _ => wait(&mut a, &mut b, 0.02 * (1 + rng.next() % 10) as f64),
            }
            if a.mode() == Mode::Walking {
                assert!(
                    b.snapshot.t - last_renewal <= 1.0 + 0.021,
                    "seed {seed} step {step}: walk outlived its timeout"
                );
            }
            assert_eq!(a.robot_commands, b.snapshot.commands_applied);
        }
    }
}

#[test]
fn gestures_start_only_from_the_stand() {
    let mut a = Arbiter::new(ArbiterConfig::default()).with_gestures(vec![Gesture::G1]);
    let mut b = Backend::new();
    let d = send(&mut a, &mut b, Command::G1, OP);
    assert_eq!(d.verdict, Some(Err(Rejection::NotStanding)), "not while damped");
    send(&mut a, &mut b, Command::Stand, OP);
    let d = send(&mut a, &mut b, Command::G1, OP);
    assert!(matches!(d.verdict, Some(Err(Rejection::Busy(_)))), "not while standing up");
    wait(&mut a, &mut b, 3.0);
    let d = send(&mut a, &mut b, Command::G1, OP);
    assert!(accepted(&d));
    assert_eq!(d.robot, Some(RobotCommand::Gesture(Gesture::G1)));
    assert_eq!((a.mode(), a.motion()), (Mode::Gesturing, Some(Motion::Gesture)));
    wait(&mut a, &mut b, 8.0);
    assert_eq!((a.mode(), a.motion()), (Mode::Standing, None), "the gesture ends in the stand");
}

#[test]
fn a_gesture_without_a_policy_is_refused_and_changes_nothing() {
    let mut a = Arbiter::new(ArbiterConfig::default()).with_gestures(vec![Gesture::G1]);
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    let d = send(&mut a, &mut b, Command::G2, OP);
    assert!(matches!(d.verdict, Some(Err(Rejection::Unsupported(_)))));
    assert!(d.robot.is_none() && d.happenings.is_empty());
    assert_eq!(a.mode(), Mode::Standing);
}

#[test]
fn stop_or_a_lost_operator_returns_a_gesture_to_the_stand_and_estop_damps_it() {
    for how in ["stop", "operator lost", "estop", "walk"] {
        let mut a = Arbiter::new(ArbiterConfig::default()).with_gestures(vec![Gesture::G1]);
        let mut b = Backend::new();
        send(&mut a, &mut b, Command::Stand, OP);
        wait(&mut a, &mut b, 3.0);
        send(&mut a, &mut b, Command::G1, OP);
        wait(&mut a, &mut b, 1.0);
        let d = match how {
            "stop" => send(&mut a, &mut b, Command::Stop, OP),
            "operator lost" => a.operator_lost(),
            "walk" => send(&mut a, &mut b, Command::MoveFwd, OP),
            _ => send(&mut a, &mut b, Command::Estop, OP),
        };
        let expected = match how {
            "estop" => RobotCommand::Damp,
            "walk" => RobotCommand::Walk { vx: 0.2, vy: 0.0, yaw_rate: 0.0 },
            _ => RobotCommand::BalanceStand,
        };
        assert_eq!(d.robot, Some(expected), "{how}");
        assert!(
            d.happenings.iter().any(|h| h.kind == EventKind::MotionInterrupted && h.motion == Some(Motion::Gesture)),
            "{how}: the gesture is reported interrupted"
        );
    }
}

#[test]
fn a_robot_that_cannot_walk_refuses_every_walk_with_its_reason_and_changes_nothing() {
    let mut a = Arbiter::new(ArbiterConfig::default())
        .with_gestures(vec![Gesture::G1])
        .without_walking("joint mode: switch to sport mode to walk");
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    for walk in [Command::MoveFwd, Command::MoveBwd, Command::TurnLeft, Command::TurnRight] {
        let d = send(&mut a, &mut b, walk, OP);
        assert!(matches!(&d.verdict, Some(Err(Rejection::Unsupported(why))) if why.contains("sport mode")), "{walk:?}");
        assert_eq!(d.robot, None, "{walk:?} sends nothing to the robot");
        assert_eq!(a.mode(), Mode::Standing);
    }
    assert!(accepted(&send(&mut a, &mut b, Command::G1, OP)), "gestures still run");
}

#[test]
fn a_robot_without_gestures_refuses_each_with_its_reason_and_still_walks() {
    let mut a = Arbiter::new(ArbiterConfig::default())
        .with_gestures(vec![Gesture::G1])
        .without_gestures("the Go1 Air and Pro have no joint mode");
    let mut b = Backend::new();
    send(&mut a, &mut b, Command::Stand, OP);
    wait(&mut a, &mut b, 3.0);
    for gesture in [Command::G1, Command::G2, Command::G5] {
        let d = send(&mut a, &mut b, gesture, OP);
        assert!(
            matches!(&d.verdict, Some(Err(Rejection::Unsupported(why))) if why.contains("no joint mode")),
            "{gesture:?}"
        );
        assert_eq!(d.robot, None, "{gesture:?} sends nothing to the robot");
        assert_eq!(a.mode(), Mode::Standing);
    }
    assert!(accepted(&send(&mut a, &mut b, Command::MoveFwd, OP)), "walking still runs");
}

#[test]
fn a_connecting_robot_takes_no_motion_but_an_estop_and_is_no_fault() {
    let mut a = Arbiter::new(ArbiterConfig::default());
    let mut b = Backend::new();
    b.snapshot.link = LinkState::Connecting;
    b.snapshot.link_note = Some("waiting for the first state from the Go1 at 127.0.0.1:1".into());
    wait(&mut a, &mut b, 0.1);
    for command in [Command::Stand, Command::Sit, Command::MoveFwd, Command::TurnLeft, Command::G1] {
        let d = send(&mut a, &mut b, command, OP);
        match &d.verdict {
            Some(Err(Rejection::Connecting(why))) => assert!(why.contains("first state"), "{why}"),
            other => panic!("{command:?} while connecting: {other:?}"),
        }
        assert_eq!(d.robot, None, "nothing reaches the robot");
    }
    assert!(accepted(&send(&mut a, &mut b, Command::SpeedUp, OP)), "the speed is no motion");
    assert_eq!(a.mode(), Mode::Damped, "connecting is no fault");
    let d = send(&mut a, &mut b, Command::Estop, OP);
    assert!(accepted(&d) && d.robot == Some(RobotCommand::Damp), "E-stop always wins");
    assert!(accepted(&send(&mut a, &mut b, Command::Reset, OP)));
    b.snapshot.link = LinkState::Up;
    b.snapshot.link_note = None;
    wait(&mut a, &mut b, 0.1);
    assert!(accepted(&send(&mut a, &mut b, Command::Stand, OP)), "once up, the robot obeys");
}
