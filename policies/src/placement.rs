//! The placed set-down that begins the return from a raised paw (G1, G2, G3, G5): the lifted
//! foot is carried by inverse kinematics to just above where it stands in the four-leg stand,
//! then lowered straight down until it touches the floor. Then the stand controller takes over.
//!
//! The support legs are held one of two ways ([`Balance`]). From a still hold (G1, G2, G3, and
//! G5 once its return has held the wave still), they keep the hold's foot positions, raised or
//! lowered by the IMU to keep the trunk at the attitude the return began in ([`LEVEL_GAIN`]); at
//! the first touch ([`FIRST_TOUCH`]) the paw is pressed down while the trunk is moved part of
//! the way towards the four feet's centre ([`LOAD_TIME`], [`LOAD_SHIFT`], [`LOAD_PRESS`]), so
//! that the stand controller takes over a dog already on four loaded feet. From a hold that is
//! not still ([`STILL_LOAD`], [`STILL_RATE`]: a push has just swung it), the gesture's own policy
//! keeps balancing until the paw carries [`TOUCHDOWN_FORCE`].
//!
//! Why: under the policy the weight shifts onto one support foot as the paw comes down (1.6× its
//! four-leg share), and pressing a paw onto the floor twists the trunk about the diagonal; the
//! support legs held still without levelling roll over once the paw presses. Levelled and
//! loaded first, G1, G2, G3 and G5 come back within 1.5× and 3° in most returns
//! (policies/RESULTS.md, "Returns").

use pawlink_robot::geometry::quat_to_rpy;
use pawlink_robot::kinematics::{feet_in_body, foot_position, inverse};
use pawlink_robot::{JointSensors, Leg, NUM_JOINTS};

use crate::player::smoothstep;

/// Time to carry the foot from the hold to above its stand position, s.
pub const MOVE_TIME: f64 = 0.8;
/// Height above the ground under the hips at which the carry ends and the descent begins, m.
pub const CLEARANCE: f64 = 0.015;
/// Speed of the descent, m/s.
pub const DESCENT_SPEED: f64 = 0.03;
/// Load on the lowered foot at which it counts as down under [`Balance::Policy`], N (≈ a third
/// of its four-leg share). On a real Go1 this reads the same foot forces the policies observe; a
/// paw that never reads it is handed to the stand once the descent reaches [`MAX_DEPTH`].
pub const TOUCHDOWN_FORCE: f64 = 10.0;
/// Under [`Balance::Level`]: the filtered load on the lowered foot that counts as its first
/// touch, N (above the sensors' noise of ≈ 2 N once filtered by [`TOUCH_FILTER`]).
pub const FIRST_TOUCH: f64 = 3.0;
/// Share of the gap to the latest reading that the filtered load closes each period.
pub const TOUCH_FILTER: f64 = 0.5;
/// [`Balance::Level`] starts only from a still hold: every support foot carrying at least this
/// much, N (a hold that a push has just swung onto two feet is no posture to level)…
pub const STILL_LOAD: f64 = 15.0;
/// …and the trunk turning slower than this, rad/s.
pub const STILL_RATE: f64 = 0.3;
/// How far the support feet move up or down per radian of roll or pitch off the return's start,
/// per metre of their lever arm (1 would undo the tilt kinematically; 2 also leans against it;
/// 3 and more oscillate with the perturbed loop's delays).
pub const LEVEL_GAIN: f64 = 2.0;
/// Time from the first touch to the stand controller's take-over, s: the paw is pressed and the
/// trunk moved meanwhile.
pub const LOAD_TIME: f64 = 1.5;
/// Share of the way from the support feet's centre to the four feet's centre that the trunk is
/// moved while loading (all of it overloads the far support foot; none leaves the paw light).
pub const LOAD_SHIFT: f64 = 0.5;
/// How far below where it touched the paw's target goes while loading, m (the PD's give at kp
/// 40 turns it into load).
pub const LOAD_PRESS: f64 = 0.015;
/// How far below the ground estimate the descent goes looking for the floor, m: a paw that has
/// not touched by then (a floor lower than the support feet's) is handed to the stand as it is.
pub const MAX_DEPTH: f64 = 0.04;
/// The longest a placement lasts, s (a touch at the bottom of the descent, then the loading).
pub const LONGEST: f64 = MOVE_TIME + (CLEARANCE + MAX_DEPTH) / DESCENT_SPEED + LOAD_TIME;

/// What holds the trunk up on the three support legs while the paw is placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Balance {
    /// The gesture's policy keeps running on them (for a gesture that moves until its return
    /// begins, whose last targets are no posture to hold).
    Policy,
    /// They keep the hold's foot positions, levelled by the IMU, and load the paw before the
    /// take-over (for a gesture that holds still).
    Level,
}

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

/// The first touch under [`Balance::Level`]: when, where the paw was sent (its hip frame) and
/// how far the feet are to move in the body frame while loading.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Touch {
    t: f64,
    foot: [f64; 3],
    shift: [f64; 2],
}

/// One placement of `leg`'s foot (positions in that leg's hip frame, trunk-aligned).
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    leg: Leg,
    balance: Balance,
    /// The hold's joint targets, every leg.
    hold: [f64; NUM_JOINTS],
    /// Roll and pitch when the return began, rad.
    attitude: [f64; 2],
    /// The lowered foot's load, filtered.
    load: f64,
    touch: Option<Touch>,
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
    /// Start placing `leg`'s foot, the support legs levelled, or held by the policy where the
    /// hold is not still (see [`STILL_LOAD`]): the hold's joint targets `hold`, the sensors at
    /// the start (the support feet's joints tell where the ground is, the IMU the attitude to
    /// keep) and the stand's joint pose `stand`.
    pub fn new(leg: Leg, hold: &[f64; NUM_JOINTS], sensors: &JointSensors, stand: &[f64; NUM_JOINTS]) -> Self {
        let stand_foot = foot_position(leg, leg_angles(stand, leg));
        let [x, y, _] = feet_in_body(stand)[leg.index()];
        let ground = ground_under(leg, &sensors.q, [x, y]);
        let [roll, pitch, _] = quat_to_rpy(sensors.quat);
        let loaded = Leg::ALL.into_iter().filter(|&l| l != leg).all(|l| sensors.foot_force[l.index()] >= STILL_LOAD);
        let turning = sensors.gyro.iter().map(|w| w * w).sum::<f64>().sqrt();
        let still = loaded && turning < STILL_RATE;
        let t = sensors.t;
        Placement {
            leg,
            balance: if still { Balance::Level } else { Balance::Policy },
            hold: *hold,
            attitude: [roll, pitch],
            load: 0.0,
            touch: None,
            start_t: t,
            from: foot_position(leg, leg_angles(hold, leg)),
            above: [stand_foot[0], stand_foot[1], ground + CLEARANCE],
            descent: 0.0,
            targets: leg_angles(hold, leg),
            down: false,
        }
    }

    /// How the support legs are held.
    pub fn balance(&self) -> Balance {
        self.balance
    }

    /// One control period of `period` s at time `t` with the placed foot carrying `force` N and
    /// the IMU at `quat`: the leg's joint targets (hip, thigh, calf), or `None` once the paw is
    /// down (or the descent found no floor within [`MAX_DEPTH`]).
    pub fn step(&mut self, t: f64, force: f64, quat: [f64; 4], period: f64) -> Option<[f64; 3]> {
        let elapsed = t - self.start_t;
        self.load += TOUCH_FILTER * (force - self.load);
        let foot = if elapsed < MOVE_TIME {
            let w = smoothstep(elapsed / MOVE_TIME);
            std::array::from_fn(|k| self.from[k] + w * (self.above[k] - self.from[k]))
        } else if let Some(touch) = self.touch {
            if t - touch.t + 0.5 * period >= LOAD_TIME {
                return None;
            }
            let (shift, press) = self.loading(t);
            let level = self.levelling(quat, self.in_body(touch.foot));
            [touch.foot[0] + shift[0], touch.foot[1] + shift[1], touch.foot[2] - press + level]
        } else {
            let lowered = [self.above[0], self.above[1], self.above[2] - self.descent];
            match self.balance {
                Balance::Policy if force > TOUCHDOWN_FORCE => self.down = true,
                Balance::Level if self.load > FIRST_TOUCH => {
                    self.touch = Some(Touch { t, foot: lowered, shift: self.load_shift() });
                    return Some(self.targets);
                }
                _ => {}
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

    /// Under [`Balance::Level`], the support legs' joint targets at time `t` with the IMU at
    /// `quat`: the hold's foot positions, each moved up or down against the roll and pitch the
    /// trunk has taken since the return began, and, once the paw has touched, along the
    /// loading's shift. The placed leg's entries are the hold's ([`Placement::step`] gives its
    /// own).
    pub fn support(&self, t: f64, quat: [f64; 4]) -> [f64; NUM_JOINTS] {
        let (shift, _) = self.loading(t);
        let body = feet_in_body(&self.hold);
        let mut q = self.hold;
        for leg in Leg::ALL.into_iter().filter(|&l| l != self.leg) {
            let [x, y, _] = body[leg.index()];
            let mut foot = foot_position(leg, leg_angles(&self.hold, leg));
            foot[0] += shift[0];
            foot[1] += shift[1];
            foot[2] += self.levelling(quat, [x, y]);
            if let Ok(angles) = inverse(leg, foot) {
                let i = 3 * leg.index();
                q[i..i + 3].copy_from_slice(&angles);
            }
        }
        q
    }

    /// How far a foot at body-frame `xy` moves up (positive) or down to push the trunk back to
    /// the return's first attitude from the one the IMU reads in `quat`: a positive roll lowers
    /// the right side (y < 0), so its feet go down and the left's up; a positive pitch lowers
    /// the nose, so the front feet go down.
    fn levelling(&self, quat: [f64; 4], [x, y]: [f64; 2]) -> f64 {
        let [roll, pitch, _] = quat_to_rpy(quat);
        LEVEL_GAIN * ((roll - self.attitude[0]) * y - (pitch - self.attitude[1]) * x)
    }

    /// The body-frame xy of the placed leg's foot at hip-frame position `foot`.
    fn in_body(&self, foot: [f64; 3]) -> [f64; 2] {
        let i = self.leg.index();
        let body = feet_in_body(&self.hold)[i];
        let own = foot_position(self.leg, leg_angles(&self.hold, self.leg));
        [foot[0] + body[0] - own[0], foot[1] + body[1] - own[1]]
    }

    /// The body-frame shift of every foot and the paw's press at time `t` of the loading (zero
    /// before the first touch).
    fn loading(&self, t: f64) -> ([f64; 2], f64) {
        match self.touch {
            Some(touch) => {
                let s = smoothstep((t - touch.t) / LOAD_TIME);
                ([s * touch.shift[0], s * touch.shift[1]], s * LOAD_PRESS)
            }
            None => ([0.0; 2], 0.0),
        }
    }

    /// How far the feet move (body frame) for the trunk to go [`LOAD_SHIFT`] of the way from
    /// the support feet's centre to the four feet's, with the paw where the carry put it.
    fn load_shift(&self) -> [f64; 2] {
        let body = feet_in_body(&self.hold);
        let paw = self.in_body(self.above);
        let support: Vec<[f64; 3]> = Leg::ALL.into_iter().filter(|&l| l != self.leg).map(|l| body[l.index()]).collect();
        let centre: [f64; 2] = std::array::from_fn(|k| support.iter().map(|f| f[k]).sum::<f64>() / 3.0);
        // The four feet's centre lies a quarter of the way from the three's towards the paw; the
        // trunk moving that way is the feet moving the other way under it.
        std::array::from_fn(|k| -LOAD_SHIFT * (paw[k] - centre[k]) / 4.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pawlink_robot::geometry::rpy_to_quat;
    use pawlink_robot::poses::stand_pose;

    /// The IMU of a level trunk.
    const LEVEL: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

    /// Still, level sensors at time `t` with the joints at `q` and the paw up: the support feet
    /// carry the weight.
    fn standing(t: f64, q: &[f64; NUM_JOINTS]) -> JointSensors {
        JointSensors {
            t,
            quat: LEVEL,
            gyro: [0.0; 3],
            accel: [0.0, 0.0, 9.81],
            q: *q,
            dq: [0.0; NUM_JOINTS],
            foot_force: [40.0, 0.0, 40.0, 40.0],
        }
    }

    /// The same, the trunk turning (a hold swung by a push): placed under the policy.
    fn swaying(t: f64, q: &[f64; NUM_JOINTS]) -> JointSensors {
        JointSensors { gyro: [0.4, 0.0, 0.0], ..standing(t, q) }
    }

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
        let mut p = Placement::new(Leg::FrontLeft, &hold, &standing(1.0, &stand), &stand);
        let first = p.step(1.0, 0.0, LEVEL, 0.02).unwrap();
        for (a, b) in first.iter().zip(&hold[3..6]) {
            assert!((a - b).abs() < 1e-9, "{first:?} vs the hold {:?}", &hold[3..6]);
        }
        let end = p.step(1.0 + MOVE_TIME - 1e-9, 0.0, LEVEL, 0.02).unwrap();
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
        let mut p = Placement::new(Leg::FrontLeft, &hold, &swaying(0.0, &stand), &stand);
        let mut t = MOVE_TIME;
        let mut lowest = f64::INFINITY;
        while let Some(angles) = p.step(t, 0.0, LEVEL, 0.02) {
            lowest = lowest.min(foot_position(Leg::FrontLeft, angles)[2]);
            t += 0.02;
            assert!(t < 10.0, "the descent ends");
        }
        assert!(t - MOVE_TIME <= LONGEST - MOVE_TIME + 0.05, "gave up after {:.2} s of descent", t - MOVE_TIME);
        let ground = stand_foot_z(&stand);
        assert!((lowest - (ground - MAX_DEPTH)).abs() < 1e-3, "lowest {lowest:.3}, ground {ground:.3}");

        let mut p = Placement::new(Leg::FrontLeft, &hold, &swaying(0.0, &stand), &stand);
        assert!(p.step(MOVE_TIME + 0.1, 3.0, LEVEL, 0.02).is_some(), "a light touch is not a touchdown");
        assert_eq!(p.step(MOVE_TIME + 0.12, TOUCHDOWN_FORCE + 1.0, LEVEL, 0.02), None, "the paw is down");
        assert_eq!(p.step(MOVE_TIME + 0.14, 0.0, LEVEL, 0.02), None, "and stays done");
    }

    #[test]
    fn levelled_support_legs_keep_the_hold_and_push_back_against_a_tilt() {
        let (hold, stand) = (hold(), stand_pose());
        let p = Placement::new(Leg::FrontLeft, &hold, &standing(0.0, &stand), &stand);
        let still = p.support(0.5, LEVEL);
        for (a, b) in still.iter().zip(&hold) {
            assert!((a - b).abs() < 1e-9, "a level trunk keeps the hold: {still:?}");
        }
        // Rolled 2° onto the right side: the right feet go down, the left (RL) up, by the gain
        // times the roll times the lever.
        let roll = 2f64.to_radians();
        let tilted = feet_in_body(&p.support(0.5, rpy_to_quat([roll, 0.0, 0.0])));
        let held = feet_in_body(&hold);
        for leg in [Leg::FrontRight, Leg::RearRight, Leg::RearLeft] {
            let i = leg.index();
            let want = LEVEL_GAIN * roll * held[i][1];
            assert!((tilted[i][2] - held[i][2] - want).abs() < 1e-6, "{leg:?}: {:?} vs {:?}", tilted[i], held[i]);
        }
        assert!(tilted[Leg::FrontRight.index()][2] < held[Leg::FrontRight.index()][2]);
        assert!(tilted[Leg::RearLeft.index()][2] > held[Leg::RearLeft.index()][2]);
        // Nose down: the front foot goes down, the rear ones up.
        let nosed = feet_in_body(&p.support(0.5, rpy_to_quat([0.0, roll, 0.0])));
        assert!(nosed[Leg::FrontRight.index()][2] < held[Leg::FrontRight.index()][2]);
        assert!(nosed[Leg::RearRight.index()][2] > held[Leg::RearRight.index()][2]);
    }

    #[test]
    fn a_first_touch_loads_the_paw_and_moves_the_trunk_towards_it_before_the_take_over() {
        let (hold, stand) = (hold(), stand_pose());
        let mut p = Placement::new(Leg::FrontLeft, &hold, &standing(0.0, &stand), &stand);
        let mut t = MOVE_TIME;
        assert!(p.step(t, 2.0, LEVEL, 0.02).is_some(), "sensor noise is no touch");
        t += 0.02;
        assert!(p.step(t, 2.0, LEVEL, 0.02).is_some());
        let before = p.step(t + 0.02, 2.0, LEVEL, 0.02).unwrap();
        t += 0.04;
        let touched = p.step(t, 8.0, LEVEL, 0.02).unwrap();
        assert_eq!(touched, before, "the touch keeps the paw where it was sent");
        let t0 = t;
        let start = feet_in_body(&p.support(t0, LEVEL));
        let paw = foot_position(Leg::FrontLeft, touched);
        let mut last = touched;
        while let Some(angles) = p.step(t + 0.02, 30.0, LEVEL, 0.02) {
            t += 0.02;
            last = angles;
            assert!(t - t0 < LOAD_TIME + 0.05, "the loading ends");
        }
        assert!((t - t0 - LOAD_TIME).abs() < 0.03, "the loading lasts {:.2} s", t - t0);
        let pressed = foot_position(Leg::FrontLeft, last);
        assert!(pressed[2] < paw[2] - 0.9 * LOAD_PRESS, "pressed {pressed:?} from {paw:?}");
        // The feet move under the trunk away from the paw (the trunk goes towards it): back and
        // to the right for the front-left paw, every support foot alike.
        let end = feet_in_body(&p.support(t, LEVEL));
        for leg in [Leg::FrontRight, Leg::RearRight, Leg::RearLeft] {
            let (dx, dy) = (end[leg.index()][0] - start[leg.index()][0], end[leg.index()][1] - start[leg.index()][1]);
            assert!(dx < -0.005 && dy < -0.001, "{leg:?} moved {dx:.3}, {dy:.3}");
        }
    }

    #[test]
    fn a_hold_that_is_not_still_is_placed_under_the_policy() {
        let (hold, stand) = (hold(), stand_pose());
        let still = standing(0.0, &stand);
        assert_eq!(Placement::new(Leg::FrontLeft, &hold, &still, &stand).balance(), Balance::Level);
        let mut on_two = still;
        on_two.foot_force[2] = 8.0;
        assert_eq!(Placement::new(Leg::FrontLeft, &hold, &on_two, &stand).balance(), Balance::Policy);
        let mut swinging = still;
        swinging.gyro = [0.4, 0.0, 0.0];
        assert_eq!(Placement::new(Leg::FrontLeft, &hold, &swinging, &stand).balance(), Balance::Policy);
    }

    #[test]
    fn under_the_policy_a_light_touch_is_no_touchdown() {
        let (hold, stand) = (hold(), stand_pose());
        let mut p = Placement::new(Leg::FrontLeft, &hold, &swaying(0.0, &stand), &stand);
        for k in 0..5 {
            assert!(p.step(MOVE_TIME + 0.02 * k as f64, 8.0, LEVEL, 0.02).is_some(), "8 N is below the touchdown");
        }
        assert_eq!(p.step(MOVE_TIME + 0.2, TOUCHDOWN_FORCE + 1.0, LEVEL, 0.02), None);
    }
}
