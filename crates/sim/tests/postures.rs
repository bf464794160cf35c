//! The simulated Go1's postures, physically, in simulation time.

use pawlink_robot::{Activity, RobotCommand};
use pawlink_sim::{PhysicsParams, SimulatedGo1};

fn run_for(robot: &mut SimulatedGo1, seconds: f64) {
    let end = robot.time() + seconds;
    while robot.time() < end {
        robot.step();
    }
}

fn height(robot: &SimulatedGo1) -> f64 {
    robot.snapshot().base.pos[2]
}

#[test]
fn starts_lying_damped_and_stands_up_within_three_seconds() {
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap();
    run_for(&mut robot, 0.5);
    assert!(height(&robot) < 0.15, "lying at {}", height(&robot));
    assert_eq!(robot.snapshot().activity, Activity::Damped);
    robot.apply(RobotCommand::StandUp);
    run_for(&mut robot, 3.0);
    let s = robot.snapshot();
    assert!((0.27..=0.31).contains(&s.base.pos[2]), "stand height {}", s.base.pos[2]);
    assert!(s.base.rpy[0].abs() < 0.05 && s.base.rpy[1].abs() < 0.05, "level: {:?}", s.base.rpy);
    assert_eq!(s.activity, Activity::Holding);
    let load: f64 = s.foot_force.iter().sum();
    assert!((load - 12.74 * 9.81).abs() < 15.0, "feet carry the weight: {:?}", s.foot_force);
}

#[test]
fn lies_down_below_fifteen_centimetres_and_damps_softly() {
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap();
    robot.apply(RobotCommand::StandUp);
    run_for(&mut robot, 3.0);
    robot.apply(RobotCommand::LieDown);
    run_for(&mut robot, 2.5);
    assert!(height(&robot) < 0.15, "lying at {}", height(&robot));
    robot.apply(RobotCommand::StandUp);
    run_for(&mut robot, 3.0);
    assert!(height(&robot) > 0.27);
    robot.apply(RobotCommand::Damp);
    run_for(&mut robot, 2.0);
    let s = robot.snapshot();
    assert!(s.base.pos[2] < 0.2, "damped robot sinks: {}", s.base.pos[2]);
    assert!(s.fault.is_none(), "a damped fold is not a fall: {:?}", s.fault);
    assert!(s.joints.tau.iter().zip(s.joints.dq.iter()).all(|(t, v)| t * v <= 1e-9), "damping only resists");
}

#[test]
fn hold_pose_freezes_a_transition_midway() {
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap();
    robot.apply(RobotCommand::StandUp);
    run_for(&mut robot, 1.2);
    robot.apply(RobotCommand::HoldPose);
    let q = robot.snapshot().joints.q;
    run_for(&mut robot, 1.0);
    let later = robot.snapshot().joints.q;
    let drift = q.iter().zip(later.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(drift < 0.08, "joints drift {drift} rad while held");
    assert_eq!(robot.snapshot().activity, Activity::Holding);
}

/// A dog dropped rolled `roll` rad, damped for `lying` s, then told to stand up: the robot
/// time it took to stand (body up, level, holding), or why it did not within `patience` s.
fn get_up(roll: f64, lying: f64, params: PhysicsParams, patience: f64) -> Result<f64, String> {
    let mut robot = SimulatedGo1::new(params).unwrap();
    robot.place_fallen(roll);
    run_for(&mut robot, lying);
    let rpy = robot.snapshot().base.rpy;
    if rpy[0].abs() < pawlink_robot::righting::FALLEN {
        return Err(format!("not fallen at the start: roll {:.2}", rpy[0]));
    }
    robot.apply(RobotCommand::StandUp);
    let start = robot.time();
    while robot.time() < start + patience {
        run_for(&mut robot, 0.05);
        let s = robot.snapshot();
        if let Some(fault) = s.fault {
            return Err(fault);
        }
        let level = s.base.rpy[0].abs() < 0.05 && s.base.rpy[1].abs() < 0.05;
        if s.activity == Activity::Holding && level && s.base.pos[2] > 0.26 {
            return Ok(robot.time() - start);
        }
    }
    Err(format!("still down after {patience} s: {:?}", robot.snapshot().base.rpy))
}

#[test]
fn a_fallen_dog_rights_itself_then_stands_from_either_side_and_its_back() {
    for roll in [1.57, -1.57, 1.1, -2.2, 3.1] {
        let took = get_up(roll, 0.6, PhysicsParams::default(), 12.0).unwrap_or_else(|why| panic!("roll {roll}: {why}"));
        println!("fallen at roll {roll:+.2}: standing after {took:.2} s");
        assert!(took < 8.0, "roll {roll}: {took:.2} s");
    }
    let light = PhysicsParams { trunk_mass_scale: 0.85, ..PhysicsParams::default() };
    assert!(get_up(1.57, 1.5, light, 12.0).is_ok(), "a lighter trunk");
}

#[test]
fn righting_is_no_fall_damping_stops_it_and_a_dog_that_stays_down_is_a_fault() {
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap();
    robot.place_fallen(1.57);
    run_for(&mut robot, 0.6);
    robot.apply(RobotCommand::StandUp);
    run_for(&mut robot, 0.5);
    assert!(robot.snapshot().fault.is_none(), "righting is no fall");
    assert_eq!(robot.snapshot().activity, Activity::Transition);
    robot.apply(RobotCommand::Damp);
    run_for(&mut robot, 0.5);
    assert_eq!(robot.snapshot().activity, Activity::Damped, "damping stops a righting at once");
    // A trunk far too heavy to roll over: three tries, then the fall is reported.
    let heavy = PhysicsParams { trunk_mass_scale: 4.0, ..PhysicsParams::default() };
    let why = get_up(1.57, 0.6, heavy, 15.0).expect_err("too heavy to right");
    assert!(why.contains("fall detected"), "{why}");
}
