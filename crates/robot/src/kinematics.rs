//! Leg kinematics of the Go1: foot position relative to the hip joint, its Jacobian, and the
//! inverse. Frames are trunk-aligned with the origin at the leg's hip (abduction) joint.

use crate::description::{LEG_SEGMENT_LENGTH, THIGH_OFFSET_Y};
use crate::joints::Leg;

/// Foot position (trunk-aligned, relative to the hip joint) for joint angles (hip, thigh, calf).
pub fn foot_position(leg: Leg, q: [f64; 3]) -> [f64; 3] {
    let l = LEG_SEGMENT_LENGTH;
    let y = leg.side_sign() * THIGH_OFFSET_Y;
    let x = -l * q[1].sin() - l * (q[1] + q[2]).sin();
    let z = -l * q[1].cos() - l * (q[1] + q[2]).cos();
    let (s0, c0) = q[0].sin_cos();
    [x, y * c0 - z * s0, y * s0 + z * c0]
}

/// Jacobian d(foot position)/d(q), row-major: `j[row][column]`.
pub fn foot_jacobian(leg: Leg, q: [f64; 3]) -> [[f64; 3]; 3] {
    let l = LEG_SEGMENT_LENGTH;
    let y = leg.side_sign() * THIGH_OFFSET_Y;
    let z = -l * q[1].cos() - l * (q[1] + q[2]).cos();
    let (s0, c0) = q[0].sin_cos();
    let (s12, c12) = (q[1] + q[2]).sin_cos();
    let (s1, c1) = q[1].sin_cos();
    // Planar derivatives of (x, z) before the abduction rotation.
    let dx1 = -l * c1 - l * c12;
    let dz1 = l * s1 + l * s12;
    let dx2 = -l * c12;
    let dz2 = l * s12;
    [[0.0, dx1, dx2], [-y * s0 - z * c0, -dz1 * s0, -dz2 * s0], [y * c0 - z * s0, dz1 * c0, dz2 * c0]]
}

/// Joint torques that make the foot push on the ground with `force` (trunk-aligned, N):
/// τ = Jᵀ·F.
pub fn torques_for_foot_force(leg: Leg, q: [f64; 3], force: [f64; 3]) -> [f64; 3] {
    let j = foot_jacobian(leg, q);
    [0, 1, 2].map(|c| j[0][c] * force[0] + j[1][c] * force[1] + j[2][c] * force[2])
}

/// The foot's velocity in the hip frame for joint angles `q` and joint speeds `dq`: J·dq.
pub fn foot_velocity(leg: Leg, q: [f64; 3], dq: [f64; 3]) -> [f64; 3] {
    let j = foot_jacobian(leg, q);
    j.map(|row| row[0] * dq[0] + row[1] * dq[1] + row[2] * dq[2])
}

/// The foot target is out of the leg's reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable;

/// Joint angles (knee bent backwards, foot below the hip: |thigh + calf/2| < π/2) that put the
/// foot at `p`.
pub fn inverse(leg: Leg, p: [f64; 3]) -> Result<[f64; 3], Unreachable> {
    let l = LEG_SEGMENT_LENGTH;
    let y = leg.side_sign() * THIGH_OFFSET_Y;
    let yz2 = p[1] * p[1] + p[2] * p[2];
    if yz2 <= y * y {
        return Err(Unreachable);
    }
    let z = -(yz2 - y * y).sqrt();
    let q0 = p[2].atan2(p[1]) - z.atan2(y);
    let q0 = (q0 + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    let x = p[0];
    let r = (x * x + z * z).sqrt();
    let cos_half = r / (2.0 * l);
    if !(1e-6..=1.0).contains(&cos_half) {
        return Err(Unreachable);
    }
    let q2 = -2.0 * cos_half.acos();
    let q1 = (-x).atan2(-z) - q2 / 2.0;
    Ok([q0, q1, q2])
}

/// Centre of each foot in the body (trunk) frame for joint angles `q` (SDK order).
pub fn feet_in_body(q: &[f64; crate::NUM_JOINTS]) -> [[f64; 3]; 4] {
    Leg::ALL.map(|leg| {
        let i = 3 * leg.index();
        let p = foot_position(leg, [q[i], q[i + 1], q[i + 2]]);
        let hip = crate::description::HIP_OFFSET;
        [p[0] + leg.fore_aft_sign() * hip[0], p[1] + leg.side_sign() * hip[1], p[2]]
    })
}

/// Height of each foot's sole above the ground plane z = 0, for the base at `pos` with
/// orientation `quat` (w, x, y, z) and joint angles `q`.
pub fn foot_heights(pos: [f64; 3], quat: [f64; 4], q: &[f64; crate::NUM_JOINTS]) -> [f64; 4] {
    let [w, x, y, z] = quat;
    // Third row of the rotation matrix: the world z of a body-frame vector.
    let row = [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)];
    feet_in_body(q).map(|p| pos[2] + row[0] * p[0] + row[1] * p[1] + row[2] * p[2] - crate::description::FOOT_RADIUS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn home_pose_puts_the_foot_under_the_thigh_joint() {
        let p = foot_position(Leg::FrontLeft, [0.0, 0.9, -1.8]);
        assert!(p[0].abs() < 1e-12);
        assert!((p[1] - 0.08).abs() < 1e-12);
        assert!((p[2] + 2.0 * 0.213 * 0.9f64.cos()).abs() < 1e-12);
    }

    #[test]
    fn inverse_undoes_forward_across_the_workspace() {
        for leg in Leg::ALL {
            for &q0 in &[-0.5, 0.0, 0.3] {
                for &q1 in &[-0.3, 0.4, 0.9, 1.5] {
                    for &q2 in &[-2.6, -1.8, -1.0] {
                        let q = [q0, q1, q2];
                        if (q1 + q2 / 2.0f64).cos() <= 0.0 {
                            continue; // foot above the hip: outside the solver's branch
                        }
                        let back = inverse(leg, foot_position(leg, q)).unwrap();
                        for i in 0..3 {
                            assert!((back[i] - q[i]).abs() < 1e-9, "{leg:?} {q:?} -> {back:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn foot_velocity_is_the_foot_positions_rate_of_change() {
        let (q, dq, dt) = ([0.1, 0.8, -1.6], [0.5, -1.0, 2.0], 1e-6);
        let later: [f64; 3] = std::array::from_fn(|k| q[k] + dq[k] * dt);
        let (a, b) = (foot_position(Leg::FrontLeft, later), foot_position(Leg::FrontLeft, q));
        let v = foot_velocity(Leg::FrontLeft, q, dq);
        for r in 0..3 {
            assert!(((a[r] - b[r]) / dt - v[r]).abs() < 1e-4, "axis {r}: {v:?}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let q = [0.2, 0.7, -1.5];
        let j = foot_jacobian(Leg::RearRight, q);
        let h = 1e-6;
        for c in 0..3 {
            let mut qp = q;
            qp[c] += h;
            let (a, b) = (foot_position(Leg::RearRight, qp), foot_position(Leg::RearRight, q));
            for r in 0..3 {
                assert!(((a[r] - b[r]) / h - j[r][c]).abs() < 1e-5, "J[{r}][{c}]");
            }
        }
    }

    #[test]
    fn out_of_reach_targets_are_refused() {
        assert_eq!(inverse(Leg::FrontRight, [0.0, -0.08, -0.5]), Err(Unreachable));
        assert_eq!(inverse(Leg::FrontRight, [0.0, -0.0, 0.0]), Err(Unreachable));
    }

    #[test]
    fn standing_feet_lie_under_the_thigh_joints_on_the_ground() {
        let q = crate::poses::stand_pose();
        let feet = feet_in_body(&q);
        assert!((feet[0][0] - 0.1881).abs() < 1e-9 && (feet[0][1] + 0.12675).abs() < 1e-9, "{:?}", feet[0]);
        assert!((feet[3][0] + 0.1881).abs() < 1e-9 && (feet[3][1] - 0.12675).abs() < 1e-9, "{:?}", feet[3]);
        let base = crate::poses::STAND_LEG_HEIGHT + crate::description::FOOT_RADIUS;
        for h in foot_heights([0.0, 0.0, base], [1.0, 0.0, 0.0, 0.0], &q) {
            assert!(h.abs() < 1e-9, "{h}");
        }
        // Rolled 0.1 rad to the left: the left feet rise, the right ones sink.
        let (s, c) = (0.05f64.sin(), 0.05f64.cos());
        let h = foot_heights([0.0, 0.0, base], [c, s, 0.0, 0.0], &q);
        assert!(h[1] > 0.01 && h[0] < -0.01, "{h:?}");
    }
}
