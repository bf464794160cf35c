//! The shipped G1 policy on the simulated Go1, through the same code the server runs
//! (SimulatedGo1 + the policies runtime), timed in robot time.

use std::sync::Arc;

use pawlink_policies::player::SetDown;
use pawlink_policies::{PolicyLibrary, RobotSpec};
use pawlink_robot::{Activity, Gesture, GesturePhase, GestureTiming, Leg, RobotCommand, RobotSnapshot};
use pawlink_sim::{PhysicsParams, SimulatedGo1};

mod common;
use common::shipped_library;

const FL: usize = Leg::FrontLeft as usize;

fn standing_robot(timing: GestureTiming) -> SimulatedGo1 {
    let library = shipped_library();
    assert!(pawlink_robot::GestureLibrary::available(&library).contains(&Gesture::G1));
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap().with_gestures(Arc::new(library), timing);
    robot.place_standing(0.31, &pawlink_robot::poses::stand_pose());
    robot.apply(RobotCommand::BalanceStand);
    run_for(&mut robot, 1.0, |_| {});
    robot
}

fn run_for(robot: &mut SimulatedGo1, seconds: f64, mut each: impl FnMut(&RobotSnapshot)) {
    let end = robot.time() + seconds;
    while robot.time() < end {
        robot.step();
        each(&robot.snapshot());
    }
}

fn foot_height(s: &RobotSnapshot, leg: usize) -> f64 {
    pawlink_robot::kinematics::foot_heights(s.base.pos, s.base.quat, &s.joints.q)[leg]
}

fn lifted(s: &RobotSnapshot) -> bool {
    s.foot_force[FL] < 5.0 && foot_height(s, FL) > 0.02
}

#[test]
fn g1_lifts_the_paw_within_1_5_s_holds_it_and_returns_to_a_four_leg_stand() {
    let timing = GestureTiming { settle: 0.5, active: Some(5.0), ret: 1.0 };
    let mut robot = standing_robot(timing);
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    let t0 = robot.time();
    let mut first_lift = None;
    let mut held = (0usize, 0usize);
    let mut phases = Vec::new();
    run_for(&mut robot, timing.settle + 5.0, |s| {
        if first_lift.is_none() && lifted(s) {
            first_lift = Some(s.t - t0);
        }
        if s.t - t0 > 1.5 {
            held.1 += 1;
            held.0 += usize::from(lifted(s));
        }
        let phase = s.gesture.as_ref().map(|g| g.phase);
        if phases.last() != Some(&phase) {
            phases.push(phase);
        }
        assert!(s.fault.is_none(), "fault at {:.2}: {:?}", s.t, s.fault);
    });
    let first_lift = first_lift.expect("the paw was lifted");
    assert!(first_lift <= 1.5, "paw lifted {first_lift:.2} s after the command");
    assert!(held.0 as f64 >= 0.95 * held.1 as f64, "paw up in {} of {} steps", held.0, held.1);
    // The return begins on the last control period of the active window.
    assert_eq!(phases[..2], [Some(GesturePhase::Settling), Some(GesturePhase::Active)]);
    assert!(phases.len() == 2 || phases[2..] == [Some(GesturePhase::Returning)], "{phases:?}");
    // Return (the paw placed, then the stand controller's hand-back), then the stand.
    let place = pawlink_policies::placement::LONGEST;
    let hand_back = pawlink_robot::behaviour::TAKE_OVER_TIME;
    run_for(&mut robot, place + hand_back + 0.5, |s| assert!(s.fault.is_none(), "{:?}", s.fault));
    let s = robot.snapshot();
    assert!(s.gesture.is_none(), "the gesture ended");
    assert_eq!(s.activity, Activity::Holding);
    assert!(s.foot_force.iter().all(|&f| f > 10.0), "four feet loaded: {:?}", s.foot_force);
    assert!((0.27..0.32).contains(&s.base.pos[2]), "stand height {:.3}", s.base.pos[2]);
}

#[test]
fn stop_during_the_gesture_returns_at_once_and_safely() {
    let timing = GestureTiming { settle: 0.5, active: Some(5.0), ret: 1.0 };
    let mut robot = standing_robot(timing);
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    run_for(&mut robot, 2.0, |_| {});
    assert!(lifted(&robot.snapshot()));
    robot.apply(RobotCommand::BalanceStand);
    let stopped = robot.time();
    let mut returning = false;
    run_for(&mut robot, 0.1, |s| returning |= s.gesture.as_ref().is_some_and(|g| g.phase == GesturePhase::Returning));
    assert!(returning, "STOP started the return");
    // The paw placed (at the longest) and the stand controller's hand-back, with 0.25 s to spare.
    let limit = pawlink_policies::placement::LONGEST + pawlink_robot::behaviour::TAKE_OVER_TIME + 0.25;
    let mut ended = None;
    run_for(&mut robot, limit, |s| {
        assert!(s.fault.is_none(), "{:?}", s.fault);
        if ended.is_none() && s.gesture.is_none() && s.activity == Activity::Holding {
            ended = Some(s.t - stopped);
        }
    });
    let ended = ended.unwrap_or_else(|| panic!("the robot is back in the stand within {limit:.2} s of STOP"));
    assert!(ended < limit, "back in the stand {ended:.2} s after STOP");
    assert!(robot.snapshot().foot_force.iter().all(|&f| f > 10.0));
}

#[test]
fn damping_drops_the_gesture_immediately() {
    let mut robot = standing_robot(GestureTiming::default());
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    run_for(&mut robot, 1.0, |_| {});
    robot.apply(RobotCommand::Damp);
    robot.step();
    let s = robot.snapshot();
    assert!(s.gesture.is_none());
    assert_eq!(s.activity, Activity::Damped);
}

#[test]
fn a_gesture_asked_for_while_walking_starts_once_the_robot_stands() {
    let timing = GestureTiming { settle: 0.5, active: Some(2.0), ret: 1.0 };
    let mut robot = standing_robot(timing);
    robot.apply(RobotCommand::Walk { vx: 0.2, vy: 0.0, yaw_rate: 0.0 });
    run_for(&mut robot, 2.0, |_| {});
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    let asked = robot.time();
    let mut started = None;
    let mut ended = false;
    let mut ever_lifted = false;
    run_for(&mut robot, 4.0, |s| {
        ended |= started.is_some() && s.gesture.is_none();
        if !ended {
            let why = "walking stops and the gesture follows: one command from the ask to the gesture's end";
            assert_eq!(s.activity, Activity::Gesturing, "{why}");
        }
        if started.is_none() && s.gesture.is_some() {
            started = Some(s.t - asked);
        }
        ever_lifted |= s.gesture.is_some() && lifted(s);
        assert!(s.fault.is_none(), "{:?}", s.fault);
    });
    let started = started.expect("the gesture started");
    assert!(started > 0.1, "the robot stopped walking first ({started:.2} s)");
    assert!(ever_lifted, "and then lifted its paw");
}

#[test]
fn foot_heights_from_kinematics_match_the_simulated_feet() {
    let mut robot = standing_robot(GestureTiming::default());
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    run_for(&mut robot, 2.0, |_| {});
    let s = robot.snapshot();
    let sites = robot.physics().foot_site_positions();
    for (leg, site) in sites.iter().enumerate() {
        let from_sim = site[2] - pawlink_robot::description::FOOT_RADIUS;
        assert!((foot_height(&s, leg) - from_sim).abs() < 2e-3, "leg {leg}: {} vs {from_sim}", foot_height(&s, leg));
    }
    assert!(foot_height(&s, FL) > 0.02 && foot_height(&s, 0).abs() < 0.01);
}

#[test]
fn a_mirrored_policy_lifts_the_other_paw() {
    // The shipped G1 policy, reflected left ↔ right, run as G3: the front-right paw goes up.
    let models = pawlink_policies::library::shipped_models_dir();
    let mut manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(models.join("g1.json")).unwrap()).unwrap();
    manifest["name"] = "g1_mirrored".into();
    manifest["gesture"] = "G3".into();
    manifest["mirror"] = true.into();
    manifest["onnx"] = models.join("g1.onnx").to_string_lossy().into_owned().into();
    let dir = std::env::temp_dir().join(format!("pawlink-mirror-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("g3.json"), manifest.to_string()).unwrap();
    let library = PolicyLibrary::load_dir(&dir, &RobotSpec::go1(Some(pawlink_sim::GO1_MJCF))).unwrap();
    let timing = GestureTiming { settle: 0.5, active: Some(3.0), ret: 1.0 };
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap().with_gestures(Arc::new(library), timing);
    robot.place_standing(0.31, &pawlink_robot::poses::stand_pose());
    robot.apply(RobotCommand::BalanceStand);
    run_for(&mut robot, 1.0, |_| {});
    robot.apply(RobotCommand::Gesture(Gesture::G3));
    let mut up = (0usize, 0usize);
    run_for(&mut robot, 3.5, |s| {
        assert!(s.fault.is_none(), "{:?}", s.fault);
        if s.gesture.as_ref().is_some_and(|g| g.phase == GesturePhase::Active) && s.t > 2.5 {
            up.1 += 1;
            let fr = Leg::FrontRight as usize;
            up.0 += usize::from(s.foot_force[fr] < 5.0 && foot_height(s, fr) > 0.03 && s.foot_force[FL] > 10.0);
        }
    });
    assert!(up.1 > 0 && up.0 as f64 >= 0.95 * up.1 as f64, "FR up, FL down in {} of {} states", up.0, up.1);
}

#[test]
fn a_gesture_that_cannot_start_is_a_fault_and_the_motors_stay_damped() {
    // No policies at all: the simulation reports the fault and damps, rather than holding.
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap();
    robot.place_standing(0.31, &pawlink_robot::poses::stand_pose());
    robot.apply(RobotCommand::BalanceStand);
    run_for(&mut robot, 1.0, |_| {});
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    robot.step();
    let s = robot.snapshot();
    assert!(s.fault.as_deref().is_some_and(|f| f.contains("could not start")), "{:?}", s.fault);
    assert_eq!(s.activity, Activity::Damped);
    assert!(s.gesture.is_none());
}

#[test]
fn pointing_begins_with_the_paw_lift_and_waving_alternates_lift_and_reach() {
    let library = shipped_library();
    assert_eq!(pawlink_robot::GestureLibrary::available(&library), Gesture::ALL.to_vec());
    let program = |g: Gesture| {
        library
            .program(g)
            .unwrap()
            .segments
            .iter()
            .map(|s| (s.policy.lock().unwrap().manifest().name.clone(), s.seconds))
            .collect::<Vec<_>>()
    };
    let lead = pawlink_policies::library::EXTENSION_LEAD_IN;
    assert_eq!(program(Gesture::G2), [("g1".to_owned(), lead), ("g2".to_owned(), f64::INFINITY)]);
    assert_eq!(program(Gesture::G3), [("g1_mirror".to_owned(), lead), ("g3".to_owned(), f64::INFINITY)]);
    let waving = pawlink_policies::library::WAVING_SEGMENT;
    assert_eq!(program(Gesture::G5), [("g1".to_owned(), waving), ("g2".to_owned(), waving)]);
}

#[test]
fn every_return_sets_the_paw_down_first() {
    let library = shipped_library();
    for gesture in Gesture::ALL {
        let set_down = library.program(gesture).unwrap().set_down.as_ref().expect("a set-down");
        // G4 rests in its active phase and sets the paw down with its own rest; the others place
        // the paw they hold up.
        match (gesture, set_down) {
            (Gesture::G4, SetDown::Policy(rest)) => {
                let name = rest.policy.lock().unwrap().manifest().name.clone();
                assert_eq!((name.as_str(), rest.seconds), ("rest", pawlink_policies::library::SET_DOWN_TIME));
            }
            // The pointers hold still when their return begins: their paw is placed at once.
            (Gesture::G3, SetDown::Place { leg, still }) => assert_eq!((*leg, *still), (Leg::FrontRight, 0.0)),
            (Gesture::G1 | Gesture::G2, SetDown::Place { leg, still }) => {
                assert_eq!((*leg, *still), (Leg::FrontLeft, 0.0))
            }
            // The wave first comes to a still hold.
            (Gesture::G5, SetDown::Place { leg, still }) => {
                assert_eq!((*leg, *still), (Leg::FrontLeft, pawlink_policies::library::WAVE_STILL))
            }
            _ => panic!("{gesture}: not the set-down expected"),
        }
    }
}

/// A standing robot that has run `gesture` for `active` s after its settle: its return begins.
fn at_the_end_of(gesture: Gesture, active: f64) -> SimulatedGo1 {
    let timing = GestureTiming { settle: 0.5, active: Some(active), ret: 1.0 };
    let mut robot = standing_robot(timing);
    robot.apply(RobotCommand::Gesture(gesture));
    run_for(&mut robot, timing.settle + active, |_| {});
    robot
}

fn assert_back_on_four_feet(s: &RobotSnapshot) {
    assert!(s.gesture.is_none() && s.activity == Activity::Holding, "back in the stand");
    assert!(s.foot_force.iter().all(|&f| f > 10.0), "four feet loaded: {:?}", s.foot_force);
}

#[test]
fn g1_returns_by_placing_the_paw_under_balance_then_handing_back_to_the_stand() {
    let mut robot = at_the_end_of(Gesture::G1, 3.0);
    let hold = robot.snapshot();
    assert!(lifted(&hold), "the paw is up when the return begins");
    let mut returning = Vec::new();
    let hand_back = pawlink_robot::behaviour::TAKE_OVER_TIME;
    run_for(&mut robot, pawlink_policies::placement::LONGEST + hand_back + 0.5, |s| {
        assert!(s.fault.is_none(), "{:?}", s.fault);
        if let Some(g) = s.gesture.as_ref().filter(|g| g.phase == GesturePhase::Returning) {
            returning.push((g.policy.clone(), s.foot_force, foot_height(s, FL)));
        }
    });
    assert!(!returning.is_empty(), "the gesture returned");
    assert!(returning.iter().all(|(p, ..)| p == "g1"), "the lift balances the placement");
    assert!(
        returning.len() as f64 * pawlink_robot::mjcf::TIMESTEP <= pawlink_policies::placement::LONGEST + 0.05,
        "the placement ended in time: {} steps",
        returning.len()
    );
    // The paw comes down without a fall: it is lowered, never raised above where it was held,
    // and the gesture hands back only once it carries weight.
    let held_height = foot_height(&hold, FL);
    assert!(returning.iter().all(|(_, _, h)| *h <= held_height + 0.01), "the paw only comes down");
    let (_, last_force, last_height) = returning.last().unwrap();
    assert!(last_force[FL] > pawlink_policies::placement::TOUCHDOWN_FORCE - 2.0, "the paw is loaded: {last_force:?}");
    assert!(*last_height < 0.01, "the paw is on the floor: {last_height:.3} m");
    // Until it touches, the support feet keep the hold's loads within a quarter of the share.
    let share = hold.foot_force.iter().sum::<f64>() / 4.0;
    for (_, f, h) in returning.iter().filter(|(_, f, _)| f[FL] < 1.0) {
        for leg in [0, 2, 3] {
            assert!(
                f[leg] < hold.foot_force[leg] + 0.25 * share,
                "a support foot took {:.1} N (hold {:.1}) at {h:.3} m",
                f[leg],
                hold.foot_force[leg]
            );
        }
    }
    assert_back_on_four_feet(&robot.snapshot());
}

#[test]
fn g5_ends_its_wave_held_by_the_policy_it_was_in_then_places_the_paw() {
    // 2.2 s of waving (0.4 s of lift, 0.4 s of reach, in turn) ends 0.2 s into a reach.
    let mut robot = at_the_end_of(Gesture::G5, 2.2);
    let still = pawlink_policies::library::WAVE_STILL;
    let hand_back = pawlink_robot::behaviour::TAKE_OVER_TIME;
    let mut returning = Vec::new();
    run_for(&mut robot, still + pawlink_policies::placement::LONGEST + hand_back + 0.5, |s| {
        assert!(s.fault.is_none(), "{:?}", s.fault);
        if let Some(g) = s.gesture.as_ref().filter(|g| g.phase == GesturePhase::Returning) {
            returning.push((g.policy.clone(), s.foot_force));
        }
    });
    assert!(returning.iter().all(|(p, _)| p == "g2"), "the reach the wave was in holds it: no switch to the lift");
    let seconds = returning.len() as f64 * pawlink_robot::mjcf::TIMESTEP;
    assert!(seconds >= still, "the paw is placed after the wave has come still: the return took {seconds:.2} s");
    let (_, last) = returning.last().unwrap();
    assert!(last[FL] > pawlink_policies::placement::FIRST_TOUCH, "the paw is loaded: {last:?}");
    assert_back_on_four_feet(&robot.snapshot());
}

#[test]
fn g4_sets_the_paw_down_and_loads_it_in_every_rest() {
    let timing = GestureTiming { settle: 0.5, active: Some(6.0), ret: 1.0 };
    let mut robot = standing_robot(timing);
    robot.apply(RobotCommand::Gesture(Gesture::G4));
    let mut rests: Vec<Vec<f64>> = Vec::new();
    let mut resting = false;
    run_for(&mut robot, timing.settle + 6.0, |s| {
        assert!(s.fault.is_none(), "{:?}", s.fault);
        let now = s.gesture.as_ref().is_some_and(|g| g.phase == GesturePhase::Active && g.policy == "rest");
        if now && !resting {
            rests.push(Vec::new());
        }
        if now {
            rests.last_mut().unwrap().push(s.foot_force[FL]);
        }
        resting = now;
    });
    assert!(rests.len() >= 3, "{} rests", rests.len());
    let steps = (0.3 / pawlink_robot::mjcf::TIMESTEP).round() as usize;
    for (i, forces) in rests.iter().enumerate().take(rests.len() - 1) {
        let longest = forces.split(|&f| f <= 10.0).map(<[f64]>::len).max().unwrap_or(0);
        assert!(longest >= steps, "rest {i}: the paw carried > 10 N for {longest} steps at most");
    }
}

#[test]
fn g3_lifts_the_front_right_paw_and_points_it_to_its_mirrored_target() {
    let timing = GestureTiming { settle: 0.5, active: Some(4.0), ret: 1.0 };
    let mut robot = standing_robot(timing);
    robot.apply(RobotCommand::Gesture(Gesture::G3));
    let fr = Leg::FrontRight as usize;
    let start = robot.time();
    let (mut judged, mut near) = (0usize, 0usize);
    run_for(&mut robot, 4.5, |s| {
        assert!(s.fault.is_none(), "{:?}", s.fault);
        let Some(g) = &s.gesture else { return };
        if s.t - start < 2.5 || g.phase != GesturePhase::Active {
            return;
        }
        let target = g.foot_target_body.expect("the extension policy reports its target");
        assert!(target[1] < 0.0, "a right-side target");
        let foot = pawlink_robot::kinematics::feet_in_body(&s.joints.q)[fr];
        let d = (0..3).map(|i| (foot[i] - target[i]).powi(2)).sum::<f64>().sqrt();
        judged += 1;
        near += usize::from(d < 0.03 && s.foot_force[fr] < 5.0 && s.foot_force[FL] > 10.0);
    });
    assert!(judged > 500 && near as f64 >= 0.9 * judged as f64, "FR on target in {near} of {judged} states");
}
