//! Getting a fallen Go1 back onto its belly before it stands up (the Go1's recovery stand).
//!
//! Three whole-body moves, then the legs folded under the belly; each move ramps the joint
//! targets from where the joints are to the move's pose over 60 % of its time and holds it for
//! the rest (the stand's PD gains, no weight support). The moves are written for the legs on
//! the side nearer the ground ("lower") and the others ("upper"), with the hip angle counted
//! outwards, so that one table serves a dog lying on either side; a dog on its back takes the
//! side its roll leans to. They were found by a random search over three-move sequences in the
//! simulation (`crates/sim/tests/postures.rs` holds the checks) and kept because they right the
//! simulated dog from every roll between 0.9 rad and on its back, on either side, with the
//! trunk 15 % lighter or heavier and the feet's friction 30 % lower or higher.
//!
//! After the fold the trunk must be level (roll and pitch within [`UPRIGHT`]); otherwise the
//! moves start again from the side the dog now lies on, [`ATTEMPTS`] times in all.

use crate::behaviour::Measured;
use crate::geometry::quat_to_rpy;
use crate::joints::{Leg, NUM_JOINTS};

/// Roll or pitch beyond which a dog counts as fallen, rad (the simulation's fall detection).
pub const FALLEN: f64 = 0.9;
/// Roll and pitch within which the dog counts as upright after the fold, rad.
pub const UPRIGHT: f64 = 0.3;
/// Tries before the righting gives up.
pub const ATTEMPTS: u32 = 3;

/// One move: the lower and upper legs' (outward hip, thigh, calf) angles, rad, and its time, s.
struct Move {
    lower: [f64; 3],
    upper: [f64; 3],
    duration: f64,
}

const MOVES: [Move; 3] = [
    Move { lower: [0.20, 2.48, -1.83], upper: [-0.49, -0.17, -2.00], duration: 0.93 },
    Move { lower: [0.86, 1.99, -1.97], upper: [-0.38, 2.78, -1.52], duration: 0.39 },
    Move { lower: [0.78, 2.72, -0.91], upper: [-0.40, 0.71, -2.17], duration: 0.93 },
];
/// The fold that ends each try, s.
const FOLD_TIME: f64 = 1.0;
/// Share of a move's time spent ramping to its pose.
const RAMP_SHARE: f64 = 0.6;

/// Whether a trunk with orientation `quat` (w, x, y, z) has fallen.
pub fn fallen(quat: [f64; 4]) -> bool {
    let [roll, pitch, _] = quat_to_rpy(quat);
    roll.abs() > FALLEN || pitch.abs() > FALLEN
}

fn upright(quat: [f64; 4]) -> bool {
    let [roll, pitch, _] = quat_to_rpy(quat);
    roll.abs() < UPRIGHT && pitch.abs() < UPRIGHT
}

/// What the righting asks for this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RightingStep {
    /// Hold these joint targets.
    Targets([f64; NUM_JOINTS]),
    /// The dog lies on its belly with its legs folded: stand it up.
    Upright,
    /// Every try failed: the dog is still down.
    GaveUp,
}

/// A righting under way.
#[derive(Debug, Clone, PartialEq)]
pub struct Righting {
    right_side_down: bool,
    /// The move running (`MOVES.len()`: the fold).
    stage: usize,
    stage_start: f64,
    /// The joints where the stage began.
    from: [f64; NUM_JOINTS],
    attempt: u32,
}

impl Righting {
    /// Start righting a dog in the measured state.
    pub fn new(m: &Measured) -> Self {
        Righting { right_side_down: right_side_down(m), stage: 0, stage_start: m.t, from: m.q, attempt: 1 }
    }

    /// Advance to the measured state.
    pub fn step(&mut self, m: &Measured) -> RightingStep {
        if m.t - self.stage_start >= self.stage_time() {
            if self.stage == MOVES.len() {
                if upright(m.quat) {
                    return RightingStep::Upright;
                }
                if self.attempt == ATTEMPTS {
                    return RightingStep::GaveUp;
                }
                *self = Righting { attempt: self.attempt + 1, ..Righting::new(m) };
            } else {
                self.stage += 1;
                self.stage_start = m.t;
                self.from = m.q;
            }
        }
        let (to, ramp) = match MOVES.get(self.stage) {
            Some(step) => (self.pose(step), RAMP_SHARE * step.duration),
            None => (crate::behaviour::lying_pose(), FOLD_TIME / 2.0),
        };
        let s = ((m.t - self.stage_start) / ramp).clamp(0.0, 1.0);
        RightingStep::Targets(std::array::from_fn(|k| self.from[k] + s * (to[k] - self.from[k])))
    }

    fn stage_time(&self) -> f64 {
        MOVES.get(self.stage).map_or(FOLD_TIME, |m| m.duration)
    }

    /// A move's joint targets, SDK order, for the side the dog lies on.
    fn pose(&self, step: &Move) -> [f64; NUM_JOINTS] {
        let mut q = [0.0; NUM_JOINTS];
        for leg in Leg::ALL {
            let right = leg.side_sign() < 0.0;
            let [hip_out, thigh, calf] = if right == self.right_side_down { step.lower } else { step.upper };
            // Outwards is +hip on the left legs and −hip on the right ones.
            q[3 * leg.index()..3 * leg.index() + 3].copy_from_slice(&[leg.side_sign() * hip_out, thigh, calf]);
        }
        q
    }
}

/// A positive roll lays the dog on its right side.
fn right_side_down(m: &Measured) -> bool {
    quat_to_rpy(m.quat)[0] > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(t: f64, roll: f64) -> Measured {
        Measured {
            t,
            q: crate::poses::stand_pose(),
            dq: [0.0; NUM_JOINTS],
            quat: crate::geometry::rpy_to_quat([roll, 0.0, 0.0]),
            vel: [0.0; 3],
        }
    }

    #[test]
    fn the_moves_mirror_between_the_sides_and_stay_within_the_joint_limits() {
        let on_right = Righting::new(&measured(0.0, 1.5));
        let on_left = Righting::new(&measured(0.0, -1.5));
        for step in &MOVES {
            let (r, l) = (on_right.pose(step), on_left.pose(step));
            // SDK order FR, FL, RR, RL: a leg's mirror image is its neighbour in the pair.
            for k in 0..4 {
                let (i, j) = (3 * k, 3 * (k ^ 1));
                assert_eq!(r[i], -l[j], "hips mirror");
                assert_eq!(r[i + 1..i + 3], l[j + 1..j + 3]);
            }
            let mut clamped = r;
            crate::joints::clamp_to_limits(&mut clamped);
            assert_eq!(clamped, r, "within the limits");
        }
    }

    #[test]
    fn a_dog_still_down_after_the_fold_tries_again_then_gives_up() {
        let mut righting = Righting::new(&measured(0.0, 1.5));
        let total: f64 = MOVES.iter().map(|m| m.duration).sum::<f64>() + FOLD_TIME;
        let mut t = 0.0;
        let mut tries = 1;
        let mut seen_stage = 0;
        loop {
            t += 0.002;
            match righting.step(&measured(t, 1.5)) {
                RightingStep::Targets(_) => {
                    if righting.stage < seen_stage {
                        tries += 1;
                    }
                    seen_stage = righting.stage;
                }
                RightingStep::GaveUp => break,
                RightingStep::Upright => panic!("never upright at a roll of 1.5 rad"),
            }
            assert!(t < 10.0 * total, "it ends");
        }
        assert_eq!(tries, ATTEMPTS);
        assert!((t - f64::from(ATTEMPTS) * total).abs() < 0.05, "{t} s for {ATTEMPTS} tries of {total} s");
        let mut righting = Righting::new(&measured(0.0, 1.5));
        let mut t = 0.0;
        while righting.stage < MOVES.len() {
            t += 0.002;
            righting.step(&measured(t, 1.5));
        }
        assert_eq!(righting.step(&measured(t + FOLD_TIME, 0.1)), RightingStep::Upright, "level after the fold: done");
    }
}
