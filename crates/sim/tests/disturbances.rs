//! The physical parameters and control-loop disturbances of the robustness evaluation act on
//! the simulation as they say (`pawlink eval --perturb`).

use pawlink_robot::RobotCommand;
use pawlink_sim::{Disturbances, PhysicsParams, Push, SimulatedGo1};

/// A robot hung in a stand (feet clear of the floor), its right front hip driven by `torque`
/// for `seconds`; gives the hip's velocity and the torque the physics reports.
fn hip_swing(params: PhysicsParams, torque: f64, seconds: f64) -> (f64, f64) {
    let mut robot = SimulatedGo1::new(params).unwrap();
    robot.hang(0.5);
    let mut tau = [0.0; 12];
    tau[0] = torque;
    let end = robot.time() + seconds;
    while robot.time() < end {
        robot.step_with_torques(&tau);
    }
    let joints = robot.physics().joints();
    (joints.dq[0], joints.tau[0])
}

#[test]
fn a_weaker_motor_gives_less_torque_and_swings_slower() {
    let (nominal_speed, nominal_tau) = hip_swing(PhysicsParams::default(), 2.0, 0.05);
    let weak = PhysicsParams { motor_strength: 0.8, ..PhysicsParams::default() };
    let (weak_speed, weak_tau) = hip_swing(weak, 2.0, 0.05);
    assert!((nominal_tau - 2.0).abs() < 1e-12 && (weak_tau - 1.6).abs() < 1e-12, "{nominal_tau} {weak_tau}");
    assert!(weak_speed > 0.0 && weak_speed < 0.9 * nominal_speed, "{weak_speed} vs {nominal_speed}");
    // A stronger motor beyond the control range still gives more than the nominal limit.
    let strong = PhysicsParams { motor_strength: 1.2, ..PhysicsParams::default() };
    let (_, strong_tau) = hip_swing(strong, 100.0, 0.002);
    assert!((strong_tau - 1.2 * 23.7).abs() < 1e-9, "{strong_tau}");
}

#[test]
fn more_joint_damping_and_friction_slow_a_joint() {
    let (nominal, _) = hip_swing(PhysicsParams::default(), 2.0, 0.1);
    let damped = PhysicsParams { joint_damping_scale: 3.0, ..PhysicsParams::default() };
    let stiff = PhysicsParams { joint_friction_scale: 5.0, ..PhysicsParams::default() };
    assert!(hip_swing(damped, 2.0, 0.1).0 < 0.95 * nominal, "damping");
    assert!(hip_swing(stiff, 2.0, 0.1).0 < 0.95 * nominal, "friction loss");
}

fn standing(params: PhysicsParams, disturbances: Disturbances) -> SimulatedGo1 {
    let mut robot = SimulatedGo1::new(params).unwrap().with_disturbances(disturbances);
    robot.place_standing(0.31, &pawlink_robot::poses::stand_pose());
    robot.apply(RobotCommand::BalanceStand);
    run_for(&mut robot, 1.5);
    robot
}

fn run_for(robot: &mut SimulatedGo1, seconds: f64) {
    let end = robot.time() + seconds;
    while robot.time() < end {
        robot.step();
    }
}

#[test]
fn softer_contact_lets_the_feet_sink_further() {
    let hard = standing(PhysicsParams::default(), Disturbances::default()).snapshot().base.pos[2];
    let soft_params = PhysicsParams { contact_timeconst: 0.06, ..PhysicsParams::default() };
    let soft = standing(soft_params, Disturbances::default()).snapshot().base.pos[2];
    assert!(soft < hard - 0.001, "soft {soft} vs hard {hard}");
}

#[test]
fn a_push_moves_the_trunk_only_while_it_lasts_and_the_stand_recovers() {
    let mut robot = standing(PhysicsParams::default(), Disturbances::default());
    let start = robot.time() + 0.1;
    let push = Push { start, duration: 0.2, force: [60.0, 0.0, 0.0] };
    let mut pushed = standing(PhysicsParams::default(), Disturbances { pushes: vec![push], ..Disturbances::default() });
    run_for(&mut robot, 0.3);
    run_for(&mut pushed, 0.3);
    let (calm, shoved) = (robot.snapshot().base, pushed.snapshot().base);
    assert!(calm.vel[0].abs() < 0.02, "unpushed {:?}", calm.vel);
    assert!(shoved.vel[0] > 0.1, "pushed forward: {:?}", shoved.vel);
    run_for(&mut pushed, 2.0);
    let after = pushed.snapshot().base;
    assert!(after.vel[0].abs() < 0.05 && after.rpy[0].abs() < 0.1, "recovered: {after:?}");
}

#[test]
fn late_targets_and_gains_off_still_hold_the_stand() {
    let disturbances = Disturbances { action_delay_steps: 10, kp_scale: 0.8, kd_scale: 1.2, ..Disturbances::default() };
    let robot = standing(PhysicsParams::default(), disturbances);
    let s = robot.snapshot();
    assert!((0.25..=0.31).contains(&s.base.pos[2]) && s.fault.is_none(), "{:?}", s.base);
}
