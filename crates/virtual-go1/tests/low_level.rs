//! The low-level path end to end: the Go1 low-level driver sends LowCmd over loopback UDP to the
//! virtual Go1 in joint-control mode, whose motors' PD moves the simulated body.

use std::time::Duration;

use pawlink_go1::low_driver::{DampReason, LowDriverConfig, MotorTargets, spawn};
use pawlink_robot::behaviour::stand_pose;
use pawlink_robot::kinematics::foot_position;
use pawlink_robot::{Leg, NUM_JOINTS};
use pawlink_virtual_go1::{Level, VirtualConfig, VirtualGo1};

fn wait_for(mut done: impl FnMut() -> bool, seconds: f64) -> bool {
    let end = std::time::Instant::now() + Duration::from_secs_f64(seconds);
    while std::time::Instant::now() < end {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    done()
}

#[test]
fn joint_targets_over_udp_stand_the_virtual_robot_up_and_the_other_level_is_ignored() {
    let robot = VirtualGo1::spawn(VirtualConfig { level: Level::Low, ..VirtualConfig::default() }).unwrap();
    let link = spawn(LowDriverConfig {
        robot: robot.low_addr(),
        local: "127.0.0.1:0".parse().unwrap(),
        power_factor: 10,
        max_step: 0.002,
        realtime: false,
    })
    .unwrap();
    assert!(wait_for(|| link.snapshot().state.is_some(), 2.0), "LowState arrives");
    link.set(MotorTargets::hold(stand_pose(), 80.0, 2.5));
    let stood = wait_for(
        || {
            let Some(state) = link.snapshot().state else { return false };
            let q: [f64; NUM_JOINTS] = std::array::from_fn(|i| f64::from(state.motors[i].q));
            let heights: Vec<f64> = Leg::ALL
                .iter()
                .map(|&leg| {
                    -foot_position(leg, [q[3 * leg.index()], q[3 * leg.index() + 1], q[3 * leg.index() + 2]])[2]
                })
                .collect();
            let load: f64 = state.foot_force.iter().map(|&f| f64::from(f)).sum();
            heights.iter().all(|h| (h - 0.28).abs() < 0.02) && load > 100.0
        },
        8.0,
    );
    let snapshot = link.snapshot();
    assert!(stood, "the legs reach the stand pose under load: {:?}", snapshot.state.map(|s| s.foot_force));
    assert_eq!(snapshot.damped, None);
    let rpy = snapshot.state.unwrap().imu.rpy;
    assert!(rpy[0].abs() < 0.1 && rpy[1].abs() < 0.1, "level body: {rpy:?}");

    // The remote's switch to sport mode: low-level frames are ignored, the link goes quiet.
    robot.set_level(Level::High);
    assert!(wait_for(|| link.snapshot().damped == Some(DampReason::LinkLost), 2.0), "the driver notices");
}
