//! Rotation helpers for the whole robot crate and its users, on glam's `DQuat` and `DVec3`
//! (quaternions here are arrays in w, x, y, z order, as MuJoCo and the protocol carry them).

use glam::{DQuat, DVec3, EulerRot};

/// The glam quaternion of a (w, x, y, z) array.
fn to_glam(q: [f64; 4]) -> DQuat {
    DQuat::from_xyzw(q[1], q[2], q[3], q[0])
}

/// The (w, x, y, z) array of a glam quaternion.
fn from_glam(q: DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// Euclidean norm.
pub fn norm(a: [f64; 3]) -> f64 {
    DVec3::from(a).length()
}

/// Roll, pitch, yaw (rotation R = Rz(yaw)·Ry(pitch)·Rx(roll), as URDF's `rpy`) of a unit quaternion.
/// Written out rather than glam's `to_euler`, which at a pitch of ±π/2 picks another of the
/// equivalent triples than URDF files conventionally carry.
pub fn quat_to_rpy(q: [f64; 4]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    [roll, pitch, yaw]
}

/// The unit quaternion of roll, pitch, yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll)); the inverse of
/// [`quat_to_rpy`].
pub fn rpy_to_quat(rpy: [f64; 3]) -> [f64; 4] {
    from_glam(DQuat::from_euler(EulerRot::ZYX, rpy[2], rpy[1], rpy[0]))
}

/// The shortest rotation that turns the z axis onto the direction `d` (need not be unit); a
/// half turn about x for −z.
pub fn quat_z_to(d: [f64; 3]) -> [f64; 4] {
    let d = DVec3::from(d);
    let u = d / d.length();
    let axis = DVec3::Z.cross(u);
    let s = axis.length();
    if s < 1e-12 {
        return if u.z > 0.0 { [1.0, 0.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0, 0.0] };
    }
    let (sh, ch) = (s.atan2(u.z) / 2.0).sin_cos();
    [ch, sh * axis.x / s, sh * axis.y / s, sh * axis.z / s]
}

/// Rotate a vector by a unit quaternion (body frame → world frame for the base's orientation).
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    (to_glam(q) * DVec3::from(v)).into()
}

/// Rotate a vector by the inverse of a unit quaternion (world frame → body frame).
pub fn rotate_inverse(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    (to_glam(q).conjugate() * DVec3::from(v)).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-9)
    }

    #[test]
    fn z_to_direction_rotates_z_onto_it() {
        for d in [[1.0, 0.0, 0.0], [0.0, -2.0, 0.0], [0.3, -0.2, -0.9], [0.0, 0.0, -1.0], [0.0, 0.0, 3.0]] {
            let q = quat_z_to(d);
            let n = norm(d);
            assert!(close(rotate(q, [0.0, 0.0, 1.0]), [d[0] / n, d[1] / n, d[2] / n]), "{d:?}");
        }
    }

    #[test]
    fn rpy_and_quaternions_convert_both_ways() {
        for rpy in [[0.3, -0.2, 0.5], [-0.7, 0.4, -0.6], [0.0, 0.0, 0.0]] {
            let q = rpy_to_quat(rpy);
            assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(close(quat_to_rpy(q), rpy), "{rpy:?}");
        }
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close4(rpy_to_quat([0.0, 0.0, std::f64::consts::FRAC_PI_2]), [h, 0.0, 0.0, h]));
    }

    fn close4(a: [f64; 4], b: [f64; 4]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
    }

    #[test]
    fn rotating_back_undoes_a_rotation() {
        let q = rpy_to_quat([0.4, -0.3, 1.2]);
        let v = [0.3, -1.1, 0.7];
        assert!(close(rotate_inverse(q, rotate(q, v)), v));
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(rotate([h, 0.0, 0.0, h], [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]), "a quarter turn about z");
        assert!(close(rotate_inverse([h, 0.0, 0.0, h], [0.0, 1.0, 0.0]), [1.0, 0.0, 0.0]));
    }

    #[test]
    fn rpy_of_a_quarter_turn_about_each_axis() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(quat_to_rpy([h, h, 0.0, 0.0]), [std::f64::consts::FRAC_PI_2, 0.0, 0.0]));
        assert!(close(quat_to_rpy([h, 0.0, 0.0, h]), [0.0, 0.0, std::f64::consts::FRAC_PI_2]));
        assert!(close(quat_to_rpy([1.0, 0.0, 0.0, 0.0]), [0.0; 3]));
    }
}
