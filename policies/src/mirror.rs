//! The Go1's left/right symmetry: reflecting sensors, joint vectors and actions across the body's
//! sagittal plane (y → −y). A policy trained for a left leg runs for the right one by reflecting
//! its observation in and its action out (G3 "go right" from G2 "go left").
//!
//! Under the reflection the legs swap (FR ↔ FL, RR ↔ RL); hip abduction angles change sign
//! (their axis is x), thigh and knee angles do not (their axis is y); vectors flip their y
//! component (gravity, acceleration) and the angular velocity, a pseudo-vector, flips x and z.

use pawlink_robot::{JointSensors, NUM_JOINTS};

/// The leg that a leg becomes under the reflection, in SDK order (FR, FL, RR, RL).
const MIRROR_LEG: [usize; 4] = [1, 0, 3, 2];

/// Reflect a per-joint vector (angles, velocities, actions relative to a symmetric pose).
pub fn joints(v: &[f64; NUM_JOINTS]) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| {
        let (leg, part) = (i / 3, i % 3);
        let x = v[3 * MIRROR_LEG[leg] + part];
        if part == 0 { -x } else { x }
    })
}

/// Reflect per-foot values.
pub fn feet(v: &[f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| v[MIRROR_LEG[i]])
}

/// Reflect a quaternion (w, x, y, z): the mirrored body's orientation in the mirrored world.
pub fn quaternion(q: [f64; 4]) -> [f64; 4] {
    // A rotation R becomes M R M with M = diag(1, −1, 1): the axis (x, y, z) becomes
    // (−x, y, −z) for the pseudo-vector part.
    [q[0], -q[1], q[2], -q[3]]
}

/// Reflect everything a policy reads.
pub fn sensors(s: &JointSensors) -> JointSensors {
    JointSensors {
        t: s.t,
        quat: quaternion(s.quat),
        gyro: [-s.gyro[0], s.gyro[1], -s.gyro[2]],
        accel: [s.accel[0], -s.accel[1], s.accel[2]],
        q: joints(&s.q),
        dq: joints(&s.dq),
        foot_force: feet(&s.foot_force),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::projected_gravity;

    fn sample() -> JointSensors {
        JointSensors {
            t: 1.0,
            quat: [0.98, 0.1, 0.05, 0.17],
            gyro: [0.3, -0.2, 0.1],
            accel: [0.5, 1.5, 9.7],
            q: std::array::from_fn(|i| 0.1 * i as f64 - 0.4),
            dq: std::array::from_fn(|i| 0.05 * i as f64),
            foot_force: [10.0, 20.0, 30.0, 40.0],
        }
    }

    #[test]
    fn reflecting_twice_changes_nothing() {
        let s = sample();
        assert_eq!(sensors(&sensors(&s)), s);
    }

    #[test]
    fn legs_swap_and_hip_abduction_changes_sign() {
        let q: [f64; 12] = std::array::from_fn(|i| i as f64 + 1.0);
        let m = joints(&q);
        // FR takes FL's angles (4, 5, 6) with the hip negated, RL takes RR's (7, 8, 9).
        assert_eq!(m[0..3], [-4.0, 5.0, 6.0]);
        assert_eq!(m[3..6], [-1.0, 2.0, 3.0]);
        assert_eq!(m[9..12], [-7.0, 8.0, 9.0]);
        assert_eq!(feet(&[1.0, 2.0, 3.0, 4.0]), [2.0, 1.0, 4.0, 3.0]);
    }

    #[test]
    fn a_roll_to_the_left_becomes_a_roll_to_the_right() {
        let (s, c) = (0.1f64.sin(), 0.1f64.cos());
        let left = projected_gravity([c, s, 0.0, 0.0]);
        let right = projected_gravity(quaternion([c, s, 0.0, 0.0]));
        assert!((left[1] + right[1]).abs() < 1e-12 && (left[2] - right[2]).abs() < 1e-12);
        assert!(left[1].abs() > 0.1);
        // A pitch is its own mirror image.
        let (s, c) = (0.1f64.sin(), 0.1f64.cos());
        assert_eq!(projected_gravity(quaternion([c, 0.0, s, 0.0])), projected_gravity([c, 0.0, s, 0.0]));
    }

    #[test]
    fn the_stand_pose_is_symmetric() {
        let stand = pawlink_robot::poses::stand_pose();
        let m = joints(&stand);
        for i in 0..12 {
            assert!((m[i] - stand[i]).abs() < 1e-12, "joint {i}");
        }
    }
}
