//! Reference joint poses shared by every controller: the behaviour controller of the simulated
//! Go1 stands in it, and learned policies act about it (their "default pose").

use crate::joints::{Leg, NUM_JOINTS};
use crate::kinematics::inverse;

/// Hip-to-foot height of the balanced stand, m (the base then stands ≈ 0.29–0.30 m high).
pub const STAND_LEG_HEIGHT: f64 = 0.28;

/// The joint pose of the balanced stand: feet straight under the thigh joints, SDK order.
pub fn stand_pose() -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        let foot = [0.0, leg.side_sign() * crate::description::THIGH_OFFSET_Y, -STAND_LEG_HEIGHT];
        let angles = inverse(leg, foot).expect("the stand pose is reachable");
        q[3 * leg.index()..3 * leg.index() + 3].copy_from_slice(&angles);
    }
    q
}

/// How far the body may be raised (+) or lowered (−) from the stand, m: the Go1's sport-mode
/// range for HighCmd's `bodyHeight`.
pub const BODY_HEIGHT_RANGE: [f64; 2] = [-0.13, 0.03];
/// Largest roll and pitch of the body pose, rad (the Go1's sport-mode range).
pub const BODY_TILT_LIMIT: f64 = 0.75;
/// Largest yaw of the body pose, rad (the Go1's sport-mode range).
pub const BODY_YAW_LIMIT: f64 = 0.6;

/// The joint pose that holds the trunk `height` m above the stand's (negative: below) and turned
/// by `rpy` (roll, pitch, yaw), with every foot where the stand puts it: the pose the Go1's
/// sport mode 1 takes for `bodyHeight` and `euler`. Values beyond the ranges above are clamped;
/// a pose no leg can reach is scaled back towards the stand until every leg reaches. Also gives
/// the fraction of the asked pose that was kept (1: all of it).
pub fn body_pose(height: f64, rpy: [f64; 3]) -> ([f64; NUM_JOINTS], f64) {
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let height = finite(height).clamp(BODY_HEIGHT_RANGE[0], BODY_HEIGHT_RANGE[1]);
    let limits = [BODY_TILT_LIMIT, BODY_TILT_LIMIT, BODY_YAW_LIMIT];
    let rpy = [0, 1, 2].map(|i| finite(rpy[i]).clamp(-limits[i], limits[i]));
    for step in (0..=20).rev() {
        let kept = f64::from(step) / 20.0;
        if let Some(q) = reach(kept * height, rpy.map(|a| kept * a)) {
            return (q, kept);
        }
    }
    (stand_pose(), 0.0)
}

/// Joint angles for the trunk at `height` and `rpy` over the stand's feet, if every leg reaches.
fn reach(height: f64, rpy: [f64; 3]) -> Option<[f64; NUM_JOINTS]> {
    let inverse_turn = {
        let [w, x, y, z] = crate::geometry::rpy_to_quat(rpy);
        [w, -x, -y, -z]
    };
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        let hip = [
            leg.fore_aft_sign() * crate::description::HIP_OFFSET[0],
            leg.side_sign() * crate::description::HIP_OFFSET[1],
            0.0,
        ];
        // The stand's foot, in the stand's trunk frame, seen from the moved trunk.
        let foot = [hip[0], hip[1] + leg.side_sign() * crate::description::THIGH_OFFSET_Y, -STAND_LEG_HEIGHT - height];
        let seen = crate::geometry::rotate(inverse_turn, foot);
        let angles = inverse(leg, [seen[0] - hip[0], seen[1] - hip[1], seen[2] - hip[2]]).ok()?;
        q[3 * leg.index()..3 * leg.index() + 3].copy_from_slice(&angles);
    }
    Some(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_pose_keeps_the_feet_where_the_stand_puts_them() {
        let stand_feet = crate::kinematics::feet_in_body(&stand_pose());
        let (same, kept) = body_pose(0.0, [0.0; 3]);
        assert_eq!(kept, 1.0);
        assert!(same.iter().zip(stand_pose()).all(|(a, b)| (a - b).abs() < 1e-9), "zero pose is the stand");
        for (height, rpy) in [(-0.08, [0.0, 0.0, 0.0]), (0.02, [0.2, -0.3, 0.0]), (-0.05, [-0.3, 0.25, 0.4])] {
            let (q, kept) = body_pose(height, rpy);
            assert_eq!(kept, 1.0, "{height} {rpy:?} is reachable");
            let turn = crate::geometry::rpy_to_quat(rpy);
            for (leg, foot) in Leg::ALL.iter().zip(crate::kinematics::feet_in_body(&q)) {
                // Back in the stand's frame: turned, then raised by `height`.
                let world = crate::geometry::rotate(turn, foot);
                let stand = stand_feet[leg.index()];
                let err = [world[0] - stand[0], world[1] - stand[1], world[2] + height - stand[2]];
                assert!(err.iter().all(|e| e.abs() < 1e-6), "{leg:?} at {height} {rpy:?}: {err:?}");
            }
        }
    }

    #[test]
    fn body_poses_beyond_the_range_are_clamped_or_scaled_back() {
        let (clamped, _) = body_pose(0.5, [0.0; 3]);
        let (top, _) = body_pose(BODY_HEIGHT_RANGE[1], [0.0; 3]);
        assert_eq!(clamped, top, "height clamps to the sport-mode range");
        let (_, kept) = body_pose(BODY_HEIGHT_RANGE[1], [0.0, BODY_TILT_LIMIT, 0.0]);
        assert!(kept < 1.0 && kept > 0.5, "a raised body pitched to the limit is scaled back: {kept}");
        let (q, kept) = body_pose(f64::NAN, [f64::INFINITY, 0.0, 0.0]);
        assert!(q.iter().all(|v| v.is_finite()) && kept == 1.0);
    }

    #[test]
    fn stand_pose_puts_every_foot_under_its_thigh_joint() {
        let q = stand_pose();
        for leg in Leg::ALL {
            let i = 3 * leg.index();
            let p = crate::kinematics::foot_position(leg, [q[i], q[i + 1], q[i + 2]]);
            assert!(p[0].abs() < 1e-9 && (p[2] + STAND_LEG_HEIGHT).abs() < 1e-9, "{leg:?}: {p:?}");
        }
    }
}
