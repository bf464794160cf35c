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
