//! The placed set-down that begins the return from a raised paw (G1, G2, G3, G5): the lifted
//! foot is carried by inverse kinematics to just above where it stands in the four-leg stand,
//! then lowered straight down until it carries [`TOUCHDOWN_FORCE`], while the gesture's own
//! policy keeps balancing the trunk on the three support legs. Then the stand controller takes
//! over.
//!
//! Why not a policy: the set-down policies tried (stage 4 started from the gestures' holds)
//! shifted the trunk as they lowered the paw and loaded a support foot to 1.7–1.9× its four-leg
//! share; the support legs held still at the hold's targets (no policy) keep the loads where
//! the hold had them until the touchdown, but nothing then balances the trunk: under the
//! perturbations of `pawlink eval --perturb` it fell in 6–18 of 20 returns. With the gesture's
//! balance in the loop and the paw placed, the heaviest support foot carries 1.6× its share
//! (the hold: 1.47×) and nothing falls (policies/RESULTS.md, "Returns").

use pawlink_robot::kinematics::{feet_in_body, foot_position, inverse};
use pawlink_robot::{Leg, NUM_JOINTS};

use crate::player::smoothstep;

/// Time to carry the foot from the hold to above its stand position, s.
pub const MOVE_TIME: f64 = 0.8;
/// Height above the ground under the hips at which the carry ends and the descent begins, m.
pub const CLEARANCE: f64 = 0.015;
/// Speed of the descent, m/s.
pub const DESCENT_SPEED: f64 = 0.03;
/// Load on the lowered foot at which it counts as down, N (≈ a third of its four-leg share). On
/// a real Go1 this reads the same foot forces the policies observe; a paw that never reads it is
/// handed to the stand once the descent reaches [`MAX_DEPTH`].
pub const TOUCHDOWN_FORCE: f64 = 10.0;
/// How far below the ground estimate the descent goes looking for the floor, m: a paw that has
/// not touched by then (a floor lower than the support feet's) is handed to the stand as it is.
pub const MAX_DEPTH: f64 = 0.04;
/// The longest a placement lasts, s.
pub const LONGEST: f64 = MOVE_TIME + (CLEARANCE + MAX_DEPTH) / DESCENT_SPEED;

fn leg_angles(q: &[f64; NUM_JOINTS], leg: Leg) -> [f64; 3] {
    let i = 3 * leg.index();
    [q[i], q[i + 1], q[i + 2]]
}

/// The height (body frame) at body-frame point `xy` of the ground plane through the feet other
/// than `lifted`'s, for measured joints `q`: the three support feet are on the floor, so the
/// plane through them is the floor, however the trunk is tilted.
fn ground_under(lifted: Leg, q: &[f64; NUM_JOINTS], xy: [f64; 2]) -> f64 {
    let feet = feet_in_body(q);
    let support: Vec<[f64; 3]> = Leg::ALL.into_iter().filter(|&l| l != lifted).map(|l| feet[l.index()]).collect();
    let (a, b, c) = (support[0], support[1], support[2]);
    let (u, v) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    if n[2].abs() < 1e-9 {
        // Feet in a line (no plane): their mean height.
        return (a[2] + b[2] + c[2]) / 3.0;
    }
    a[2] - (n[0] * (xy[0] - a[0]) + n[1] * (xy[1] - a[1])) / n[2]
}

/// One placement of `leg`'s foot (positions in that leg's hip frame, trunk-aligned).
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    leg: Leg,
    start_t: f64,
    /// The foot where the hold's targets put it.
    from: [f64; 3],
    /// The end of the carry: above the stand's foot position, [`CLEARANCE`] over the ground.
    above: [f64; 3],
    /// How far the descent has gone below `above`, m.
    descent: f64,
    /// The lifted leg's last targets (kept where the inverse kinematics has no answer).
    targets: [f64; 3],
    down: bool,
}

impl Placement {
    /// Start placing `leg`'s foot at time `t`: the hold's joint targets `hold`, the measured
    /// joints `q` (the support feet tell where the ground is) and the stand's joint pose `stand`.
    pub fn new(leg: Leg, t: f64, hold: &[f64; NUM_JOINTS], q: &[f64; NUM_JOINTS], stand: &[f64; NUM_JOINTS]) -> Self {
        let stand_foot = foot_position(leg, leg_angles(stand, leg));
        let [x, y, _] = feet_in_body(stand)[leg.index()];
        let ground = ground_under(leg, q, [x, y]);
        Placement {
            leg,
            start_t: t,
            from: foot_position(leg, leg_angles(hold, leg)),
            above: [stand_foot[0], stand_foot[1], ground + CLEARANCE],
            descent: 0.0,
            targets: leg_angles(hold, leg),
            down: false,
        }
    }

    /// One control period of `period` s at time `t` with the placed foot carrying `force` N:
    /// the leg's joint targets (hip, thigh, calf), or `None` once the paw is down (or the
    /// descent found no floor within [`MAX_DEPTH`]).
    pub fn step(&mut self, t: f64, force: f64, period: f64) -> Option<[f64; 3]> {
        let elapsed = t - self.start_t;
        let foot = if elapsed < MOVE_TIME {
            let w = smoothstep(elapsed / MOVE_TIME);
            std::array::from_fn(|k| self.from[k] + w * (self.above[k] - self.from[k]))
        } else {
            if force > TOUCHDOWN_FORCE {
                self.down = true;
            }
            if self.down || self.descent >= CLEARANCE + MAX_DEPTH {
                return None;
            }
            self.descent = (self.descent + DESCENT_SPEED * period).min(CLEARANCE + MAX_DEPTH);
            [self.above[0], self.above[1], self.above[2] - self.descent]
        };
        if let Ok(angles) = inverse(self.leg, foot) {
            self.targets = angles;
        }
        Some(self.targets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pawlink_robot::poses::stand_pose;

    /// A hold like G1's: FL raised (thigh up, knee bent), the support legs as in the stand.
    fn hold() -> [f64; NUM_JOINTS] {
        let mut q = stand_pose();
        q[4] -= 0.6;
        q[5] -= 0.4;
        q
    }

    #[test]
    fn the_first_targets_are_the_holds_and_the_carry_ends_above_the_stand_foot() {
        let (hold, stand) = (hold(), stand_pose());
        let mut p = Placement::new(Leg::FrontLeft, 1.0, &hold, &stand, &stand);
        let first = p.step(1.0, 0.0, 0.02).unwrap();
        for (a, b) in first.iter().zip(&hold[3..6]) {
            assert!((a - b).abs() < 1e-9, "{first:?} vs the hold {:?}", &hold[3..6]);
        }
        let end = p.step(1.0 + MOVE_TIME - 1e-9, 0.0, 0.02).unwrap();
        let foot = foot_position(Leg::FrontLeft, end);
        let stand_foot = foot_position(Leg::FrontLeft, leg_angles(&stand, Leg::FrontLeft));
        assert!((foot[0] - stand_foot[0]).abs() < 1e-6 && (foot[1] - stand_foot[1]).abs() < 1e-6, "{foot:?}");
        assert!((foot[2] - (stand_foot[2] + CLEARANCE)).abs() < 1e-6, "{foot:?} over the ground {stand_foot:?}");
    }

    #[test]
    fn the_ground_is_the_plane_of_the_support_feet_however_the_trunk_tilts() {
        let stand = stand_pose();
        let level = ground_under(Leg::FrontLeft, &stand, [0.2, 0.1]);
        assert!((level - stand_foot_z(&stand)).abs() < 1e-9, "{level}");
        // Rear legs stretched 2 cm: the trunk pitches nose down and the floor, seen from it,
        // rises towards the front.
        let mut q = stand;
        for leg in [Leg::RearRight, Leg::RearLeft] {
            let i = 3 * leg.index();
            let mut foot = foot_position(leg, leg_angles(&q, leg));
            foot[2] -= 0.02;
            q[i..i + 3].copy_from_slice(&inverse(leg, foot).unwrap());
        }
        let feet = feet_in_body(&q);
        let front = ground_under(Leg::FrontLeft, &q, [feet[1][0], feet[1][1]]);
        assert!((front - feet[0][2]).abs() < 1e-9, "the front-left floor is level with the front-right foot");
        let rear = ground_under(Leg::FrontLeft, &q, [feet[3][0], feet[3][1]]);
        assert!((rear - feet[3][2]).abs() < 1e-9 && rear < front - 0.019, "front {front:.3}, rear {rear:.3}");
    }

    fn stand_foot_z(stand: &[f64; NUM_JOINTS]) -> f64 {
        foot_position(Leg::RearRight, leg_angles(stand, Leg::RearRight))[2]
    }

    #[test]
    fn the_descent_stops_at_the_touchdown_and_gives_up_below_the_ground() {
        let (hold, stand) = (hold(), stand_pose());
        let mut p = Placement::new(Leg::FrontLeft, 0.0, &hold, &stand, &stand);
        let mut t = MOVE_TIME;
        let mut lowest = f64::INFINITY;
        while let Some(angles) = p.step(t, 0.0, 0.02) {
            lowest = lowest.min(foot_position(Leg::FrontLeft, angles)[2]);
            t += 0.02;
            assert!(t < 10.0, "the descent ends");
        }
        assert!(t - MOVE_TIME <= LONGEST - MOVE_TIME + 0.05, "gave up after {:.2} s of descent", t - MOVE_TIME);
        let ground = stand_foot_z(&stand);
        assert!((lowest - (ground - MAX_DEPTH)).abs() < 1e-3, "lowest {lowest:.3}, ground {ground:.3}");

        let mut p = Placement::new(Leg::FrontLeft, 0.0, &hold, &stand, &stand);
        assert!(p.step(MOVE_TIME + 0.1, 3.0, 0.02).is_some(), "a light touch is not a touchdown");
        assert_eq!(p.step(MOVE_TIME + 0.12, TOUCHDOWN_FORCE + 1.0, 0.02), None, "the paw is down");
        assert_eq!(p.step(MOVE_TIME + 0.14, 0.0, 0.02), None, "and stays done");
    }
}
