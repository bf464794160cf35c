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

#[cfg(test)]
mod tests {
    use super::*;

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
