//! The policy's observation from the robot's sensors, exactly as `policies/train` builds it
//! (`pawlink_train/observation.py`): computed in f64, handed to the network as f32.

use pawlink_robot::{JointSensors, NUM_JOINTS};

use crate::manifest::ObservationSpec;

/// The blocks this runtime can build, with their sizes, in the only order it accepts.
pub const LAYOUT: [(&str, usize); 7] = [
    ("projected_gravity", 3),
    ("gyro", 3),
    ("accelerometer", 3),
    ("joint_pos_rel", NUM_JOINTS),
    ("joint_vel", NUM_JOINTS),
    ("foot_force", 4),
    ("last_action", NUM_JOINTS),
];

/// Check that a manifest's layout is the one this runtime builds.
pub fn check_layout(spec: &ObservationSpec) -> Result<(), &'static str> {
    let same = spec.layout.len() == LAYOUT.len()
        && spec.layout.iter().zip(LAYOUT).all(|(b, (name, size))| b.name == name && b.size == size);
    if same { Ok(()) } else { Err("observation layout differs from the runtime's") }
}

/// Gravity's direction in the body frame ((0, 0, −1) when level).
pub fn projected_gravity(quat: [f64; 4]) -> [f64; 3] {
    pawlink_robot::geometry::rotate_inverse(quat, [0.0, 0.0, -1.0])
}

/// The observation vector for `sensors`, the default pose and the last clipped action.
pub fn build(
    spec: &ObservationSpec,
    sensors: &JointSensors,
    default_pose: &[f64],
    last_action: &[f64; NUM_JOINTS],
) -> Vec<f32> {
    let mut obs: Vec<f64> = Vec::with_capacity(spec.size());
    obs.extend(projected_gravity(sensors.quat));
    obs.extend(sensors.gyro.map(|x| x * spec.gyro_scale));
    obs.extend(sensors.accel.map(|x| x * spec.accel_scale));
    obs.extend(sensors.q.iter().zip(default_pose).map(|(q, q0)| (q - q0) * spec.joint_pos_scale));
    obs.extend(sensors.dq.map(|x| x * spec.joint_vel_scale));
    obs.extend(sensors.foot_force.map(|x| x * spec.foot_force_scale));
    obs.extend(last_action);
    obs.into_iter().map(|x| x as f32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_body_sees_gravity_straight_down() {
        assert_eq!(projected_gravity([1.0, 0.0, 0.0, 0.0]), [0.0, 0.0, -1.0]);
    }

    #[test]
    fn pitching_nose_down_tilts_gravity_forward() {
        // 0.3 rad about +y (nose down): gravity gains a +x component in the body frame.
        let (s, c) = (0.15f64.sin(), 0.15f64.cos());
        let g = projected_gravity([c, 0.0, s, 0.0]);
        assert!((g[0] - 0.3f64.sin()).abs() < 1e-12 && (g[2] + 0.3f64.cos()).abs() < 1e-12, "{g:?}");
    }
}
