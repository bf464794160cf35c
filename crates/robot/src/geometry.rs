//! Small rotation helpers shared by the model renderers (quaternions are w, x, y, z).

/// Cross product.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Euclidean norm.
pub fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Roll, pitch, yaw (rotation R = Rz(yaw)·Ry(pitch)·Rx(roll), as URDF's `rpy`) of a unit quaternion.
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
    let [(sr, cr), (sp, cp), (sy, cy)] = rpy.map(|a| (a / 2.0).sin_cos());
    [cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy]
}

/// The shortest rotation that turns the z axis onto the direction `d` (need not be unit).
pub fn quat_z_to(d: [f64; 3]) -> [f64; 4] {
    let n = norm(d);
    let u = [d[0] / n, d[1] / n, d[2] / n];
    let axis = cross([0.0, 0.0, 1.0], u);
    let s = norm(axis);
    let c = u[2];
    if s < 1e-12 {
        return if c > 0.0 { [1.0, 0.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0, 0.0] };
    }
    let angle = s.atan2(c);
    let (sh, ch) = (angle / 2.0).sin_cos();
    [ch, sh * axis[0] / s, sh * axis[1] / s, sh * axis[2] / s]
}

/// Rotate a vector by a unit quaternion.
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let u = [x, y, z];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [v[0] + w * t[0] + ut[0], v[1] + w * t[1] + ut[1], v[2] + w * t[2] + ut[2]]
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
    fn rpy_of_a_quarter_turn_about_each_axis() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(quat_to_rpy([h, h, 0.0, 0.0]), [std::f64::consts::FRAC_PI_2, 0.0, 0.0]));
        assert!(close(quat_to_rpy([h, 0.0, 0.0, h]), [0.0, 0.0, std::f64::consts::FRAC_PI_2]));
        assert!(close(quat_to_rpy([1.0, 0.0, 0.0, 0.0]), [0.0; 3]));
    }
}
