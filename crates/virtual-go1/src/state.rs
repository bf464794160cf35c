//! HighState and LowState from the simulation.

use pawlink_go1::{HighState, LowState};
use pawlink_robot::geometry::rotate;
use pawlink_robot::kinematics::{feet_in_body, foot_velocity};
use pawlink_robot::{Leg, RobotSnapshot};

/// Gravity as the IMU's accelerometer reads it at rest, m/s².
const GRAVITY: f64 = 9.81;

/// The HighState the robot would send in `mode`.
pub fn high_state(s: &RobotSnapshot, mode: u8) -> HighState {
    let q = s.base.quat;
    let to_body = |v: [f64; 3]| rotate([q[0], -q[1], -q[2], -q[3]], v);
    let f = |v: [f64; 3]| v.map(|x| x as f32);
    let mut state = HighState { mode, ..HighState::default() };
    state.imu.quaternion = q.map(|x| x as f32);
    state.imu.rpy = f(s.base.rpy);
    state.imu.gyroscope = f(s.base.gyro);
    state.imu.accelerometer = f(to_body([0.0, 0.0, GRAVITY]));
    state.imu.temperature = 40;
    for (i, motor) in state.motors.iter_mut().take(12).enumerate() {
        motor.mode = 0x0A;
        motor.q = s.joints.q[i] as f32;
        motor.dq = s.joints.dq[i] as f32;
        motor.tau_est = s.joints.tau[i] as f32;
        motor.q_raw = motor.q;
        motor.dq_raw = motor.dq;
        motor.temperature = 35;
    }
    state.foot_force = s.foot_force.map(|n| n.round().clamp(0.0, f64::from(i16::MAX)) as i16);
    state.foot_force_est = state.foot_force;
    state.position = f(s.base.pos);
    state.body_height = s.base.pos[2] as f32;
    state.velocity = f(to_body(s.base.vel));
    state.yaw_speed = s.base.gyro[2] as f32;
    state.range_obstacle = [2.0; 4];
    let (angles, speeds) = (&s.joints.q, &s.joints.dq);
    state.foot_position = feet_in_body(angles).map(f);
    state.foot_speed = Leg::ALL.map(|leg| {
        let i = 3 * leg.index();
        f(foot_velocity(leg, [angles[i], angles[i + 1], angles[i + 2]], [speeds[i], speeds[i + 1], speeds[i + 2]]))
    });
    let percent = s.health.battery_percent.unwrap_or(100.0);
    let cell_mv = s.health.battery_voltage.map_or(4000.0, |v| v / 6.0 * 1000.0);
    state.bms.soc = percent.round().clamp(0.0, 100.0) as u8;
    state.bms.cell_vol_mv = std::array::from_fn(|i| if i < 6 { cell_mv.round() as u16 } else { 0 });
    state.bms.bq_ntc = [30, 30];
    state
}

/// The LowState the robot would send.
pub fn low_state(s: &RobotSnapshot) -> LowState {
    let high = high_state(s, 0);
    let mut state = LowState { imu: high.imu, bms: high.bms, foot_force: high.foot_force, ..LowState::default() };
    state.foot_force_est = state.foot_force;
    state.motors = high.motors;
    state.tick = (s.t * 1000.0) as u32;
    state
}
