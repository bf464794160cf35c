//! A model-based trot for the simulated Go1's high-level walking, as the real Go1's firmware
//! walks on a velocity command. Diagonal legs move together on a phase clock (FR+RL, then
//! FL+RR); stance feet sweep backwards (and sideways, for a side step) in the body frame at the commanded speed (plus an
//! integral of the velocity error, since stance feet slip a little), swing feet land where a
//! Raibert rule places them; joint targets come from the leg inverse kinematics with their
//! velocities fed forward. The controller turns the targets into torques.
//!
//! Figures (2.5 Hz, duty 0.5, 7 cm swing height, gains) follow a prototype recorded in the
//! project's stack notes. The gait uses the simulator's true base velocity and orientation,
//! standing in for the estimator of the real robot's firmware.

use crate::kinematics::{foot_position, inverse};
use crate::{Leg, NUM_JOINTS};

use crate::behaviour::{Measured, STAND_LEG_HEIGHT};

/// Step frequency, Hz.
pub const STEP_FREQUENCY: f64 = 2.5;
/// Swing apex above the stance height, m (the default: [`Trot::set_swing_height`] changes it).
pub const SWING_HEIGHT: f64 = 0.07;
/// The lowest and highest swing apex a trot takes, m: lower, the simulated feet scuff and trip;
/// higher, the legs leave their workspace at speed.
pub const SWING_HEIGHT_RANGE: (f64, f64) = (0.03, 0.10);
/// Forward acceleration of the commanded speed, m/s².
const ACCELERATION: f64 = 0.5;
/// Angular acceleration of the commanded yaw rate, rad/s².
const YAW_ACCELERATION: f64 = 1.0;
/// Deceleration of a stop, m/s² and rad/s²: the Go1 stops a walk within 0.3 s.
const STOP_DECELERATION: f64 = 4.0;
const STOP_YAW_DECELERATION: f64 = 8.0;
/// How fast a stop draws the stance feet in under the hips, 1/s.
const STOP_DRAW_IN: f64 = 5.0;
/// A stop keeps stepping until the trunk moves slower than this, m/s (planted feet would rock
/// a faster one to a halt).
const STOPPED_SPEED: f64 = 0.15;
/// A stop sets the swinging feet down once their swing is this little under way, or this far
/// through: they are then within 2.5 cm of the ground (the swing's apex is 7 cm).
const LOW_SWING: (f64, f64) = (0.2, 0.7);
/// Gain of the integral of the forward velocity error, 1/s, and its bound, m/s.
const VELOCITY_INTEGRAL_GAIN: f64 = 1.0;
const VELOCITY_INTEGRAL_LIMIT: f64 = 0.15;
/// Raibert feedback on the touchdown point, s.
const TOUCHDOWN_FEEDBACK: f64 = 0.08;
/// Heading hold gain, 1/s.
const HEADING_GAIN: f64 = 1.0;
/// Largest fore-aft foot excursion from under the hip, m.
const MAX_FOOT_X: f64 = 0.16;
/// Largest sideways foot excursion from its place under the thigh, m.
const MAX_FOOT_Y: f64 = 0.08;

/// Phase offset of each leg (SDK order): FR and RL together, FL and RR half a cycle later.
const PHASE_OFFSET: [f64; 4] = [0.0, 0.5, 0.5, 0.0];

fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

fn approach(value: f64, target: f64, max_step: f64) -> f64 {
    value + (target - value).clamp(-max_step, max_step)
}

fn wrap_angle(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// Nominal stance foot position of a leg (hip frame).
fn nominal(leg: Leg) -> [f64; 3] {
    [0.0, leg.side_sign() * crate::description::THIGH_OFFSET_Y, -STAND_LEG_HEIGHT]
}

/// Hip position in the trunk frame.
fn hip(leg: Leg) -> [f64; 2] {
    let [x, y] = crate::description::HIP_OFFSET;
    [leg.fore_aft_sign() * x, leg.side_sign() * y]
}

/// Joint targets of one gait step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitTargets {
    /// Joint positions.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities.
    pub dq: [f64; NUM_JOINTS],
    /// Which feet are in stance.
    pub stance: [bool; 4],
}

/// The trot's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Trot {
    phase: f64,
    /// Forward and leftward speed (m/s) and yaw rate (rad/s) asked for, and as ramped.
    target: [f64; 3],
    command: [f64; 3],
    velocity_integral: f64,
    heading: Option<f64>,
    feet: [[f64; 3]; 4],
    liftoff: [[f64; 3]; 4],
    swinging: [bool; 4],
    /// Each swing's apex, fixed at its lift-off.
    apex: [f64; 4],
    q: Option<[f64; NUM_JOINTS]>,
    swing_height: f64,
    stopping: bool,
    finished: bool,
}

impl Trot {
    /// Start trotting from the measured joint pose with a velocity command: forward `vx` and
    /// leftward `vy` (m/s), `yaw_rate` (rad/s, + left).
    pub fn new(q: &[f64; NUM_JOINTS], vx: f64, vy: f64, yaw_rate: f64) -> Self {
        let feet = std::array::from_fn(|i| {
            let leg = Leg::ALL[i];
            let mut p = foot_position(leg, [q[3 * i], q[3 * i + 1], q[3 * i + 2]]);
            p[2] = -STAND_LEG_HEIGHT;
            p
        });
        Trot {
            phase: 0.0,
            target: [vx, vy, yaw_rate],
            command: [0.0; 3],
            velocity_integral: 0.0,
            heading: None,
            feet,
            liftoff: feet,
            swinging: [false; 4],
            apex: [SWING_HEIGHT; 4],
            q: None,
            swing_height: SWING_HEIGHT,
            stopping: false,
            finished: false,
        }
    }

    /// Lift the swinging feet `height` m at the apex (within [`SWING_HEIGHT_RANGE`]; a value
    /// that is not a number keeps the current one). Takes effect with the next swing.
    pub fn set_swing_height(&mut self, height: f64) {
        if height.is_finite() {
            self.swing_height = height.clamp(SWING_HEIGHT_RANGE.0, SWING_HEIGHT_RANGE.1);
        }
    }

    /// The swing apex, m.
    pub fn swing_height(&self) -> f64 {
        self.swing_height
    }

    /// Change the velocity command (ramped).
    pub fn set_command(&mut self, vx: f64, vy: f64, yaw_rate: f64) {
        self.target = [vx, vy, yaw_rate];
        self.stopping = false;
    }

    /// Ramp down quickly and end with all four feet on the ground as soon as the swinging feet
    /// are near it.
    pub fn stop(&mut self) {
        self.target = [0.0; 3];
        self.stopping = true;
    }

    /// Whether a stop has completed: all feet down, nothing commanded.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// The joint targets of the last step.
    pub fn joint_targets(&self) -> Option<[f64; NUM_JOINTS]> {
        self.q
    }

    /// Advance by `dt` and return the joint targets.
    pub fn step(&mut self, dt: f64, m: &Measured) -> GaitTargets {
        let (acceleration, yaw_acceleration) =
            if self.stopping { (STOP_DECELERATION, STOP_YAW_DECELERATION) } else { (ACCELERATION, YAW_ACCELERATION) };
        self.command[0] = approach(self.command[0], self.target[0], acceleration * dt);
        self.command[1] = approach(self.command[1], self.target[1], acceleration * dt);
        self.command[2] = approach(self.command[2], self.target[2], yaw_acceleration * dt);
        let rot = |v: [f64; 3]| crate::geometry::rotate_inverse(m.quat, v);
        let v_body = rot(m.vel);
        let yaw = crate::geometry::quat_to_rpy(m.quat)[2];
        let heading = self.heading.get_or_insert(yaw);
        *heading = wrap_angle(*heading + self.command[2] * dt);
        let yaw_rate = self.command[2] + HEADING_GAIN * wrap_angle(*heading - yaw);

        let error = self.command[0] - v_body[0];
        // A stop drops the integral: wound up against the braking trunk, it would walk the dog
        // backwards once the command is zero.
        self.velocity_integral = if self.stopping {
            0.0
        } else {
            (self.velocity_integral + VELOCITY_INTEGRAL_GAIN * error * dt)
                .clamp(-VELOCITY_INTEGRAL_LIMIT, VELOCITY_INTEGRAL_LIMIT)
        };
        let stance_speed = self.command[0] + self.velocity_integral;
        let side_speed = self.command[1];

        self.phase = (self.phase + STEP_FREQUENCY * dt).rem_euclid(1.0);
        // How far the swinging pair is through its swing (the pairs swap every half cycle).
        let swing_progress = 2.0 * self.phase.rem_euclid(0.5);
        let feet_low = swing_progress <= LOW_SWING.0 || swing_progress >= LOW_SWING.1;
        let still = self.command.iter().all(|c| c.abs() < 1e-6);
        let slow = v_body[0].hypot(v_body[1]) < STOPPED_SPEED;
        if self.stopping && still && feet_low && slow {
            self.finished = true;
        }

        let stance_time = 0.5 / STEP_FREQUENCY;
        let mut stance = [true; 4];
        for (i, leg) in Leg::ALL.into_iter().enumerate() {
            let leg_phase = (self.phase + PHASE_OFFSET[i]).rem_euclid(1.0);
            let swing = !self.finished && leg_phase >= 0.5;
            stance[i] = !swing;
            let [hx, hy] = hip(leg);
            let p = &mut self.feet[i];
            // Velocity of the ground under this foot, seen from the body.
            let (rx, ry) = (hx + p[0], hy + p[1]);
            let ground = [stance_speed - yaw_rate * ry, side_speed + yaw_rate * rx];
            if swing {
                if !self.swinging[i] {
                    self.liftoff[i] = *p;
                    self.apex[i] = self.swing_height;
                }
                let s = (leg_phase - 0.5) / 0.5;
                let n = nominal(leg);
                let touchdown = [
                    n[0] + ground[0] * stance_time / 2.0 + TOUCHDOWN_FEEDBACK * (v_body[0] - self.command[0]),
                    n[1] + ground[1] * stance_time / 2.0 + TOUCHDOWN_FEEDBACK * (v_body[1] - self.command[1]),
                ];
                let k = smoothstep(s);
                p[0] = (self.liftoff[i][0] + k * (touchdown[0] - self.liftoff[i][0])).clamp(-MAX_FOOT_X, MAX_FOOT_X);
                p[1] = (self.liftoff[i][1] + k * (touchdown[1] - self.liftoff[i][1]))
                    .clamp(n[1] - MAX_FOOT_Y, n[1] + MAX_FOOT_Y);
                p[2] = -STAND_LEG_HEIGHT + self.apex[i] * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * s).cos());
            } else {
                // Stopping, the stance feet also draw in under the hips, bringing the trunk over
                // its feet instead of leaving it to fall back from feet placed ahead.
                let n = nominal(leg);
                let draw_in =
                    if self.stopping { [STOP_DRAW_IN * (p[0] - n[0]), STOP_DRAW_IN * (p[1] - n[1])] } else { [0.0; 2] };
                p[0] = (p[0] - (ground[0] + draw_in[0]) * dt).clamp(-MAX_FOOT_X, MAX_FOOT_X);
                p[1] = (p[1] - (ground[1] + draw_in[1]) * dt).clamp(n[1] - MAX_FOOT_Y, n[1] + MAX_FOOT_Y);
                p[2] = -STAND_LEG_HEIGHT;
            }
            self.swinging[i] = swing;
        }

        let mut q = self.q.unwrap_or(m.q);
        for (i, leg) in Leg::ALL.into_iter().enumerate() {
            if let Ok(angles) = inverse(leg, self.feet[i]) {
                q[3 * i..3 * i + 3].copy_from_slice(&angles);
            }
        }
        let dq = match self.q {
            Some(previous) => std::array::from_fn(|k| (q[k] - previous[k]) / dt),
            None => [0.0; NUM_JOINTS],
        };
        self.q = Some(q);
        GaitTargets { q, dq, stance }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviour::stand_pose;

    fn standing(t: f64) -> Measured {
        Measured { t, q: stand_pose(), dq: [0.0; NUM_JOINTS], quat: [1.0, 0.0, 0.0, 0.0], vel: [0.0; 3] }
    }

    #[test]
    fn diagonal_pairs_alternate() {
        let mut trot = Trot::new(&stand_pose(), 0.2, 0.0, 0.0);
        let mut seen = std::collections::HashSet::new();
        for k in 0..400 {
            let targets = trot.step(0.002, &standing(k as f64 * 0.002));
            assert_eq!(targets.stance[0], targets.stance[3], "FR and RL together");
            assert_eq!(targets.stance[1], targets.stance[2], "FL and RR together");
            assert_ne!(targets.stance[0], targets.stance[1], "the pairs alternate");
            seen.insert(targets.stance);
        }
        assert_eq!(seen.len(), 2);
    }

    #[test]
    fn stance_feet_sweep_backwards_when_walking_forward() {
        let mut trot = Trot::new(&stand_pose(), 0.3, 0.0, 0.0);
        for k in 0..100 {
            trot.step(0.002, &standing(k as f64 * 0.002));
        }
        let before = trot.feet;
        let targets = trot.step(0.002, &standing(0.2));
        for (i, (after, before)) in trot.feet.iter().zip(before.iter()).enumerate() {
            if targets.stance[i] {
                assert!(after[0] < before[0], "leg {i}");
            }
        }
    }

    /// The highest a foot gets over `cycles` step cycles, above its stance height.
    fn highest_swing(trot: &mut Trot, cycles: f64) -> f64 {
        let steps = (cycles / STEP_FREQUENCY / 0.002) as usize;
        let mut highest = f64::NEG_INFINITY;
        for k in 0..steps {
            trot.step(0.002, &standing(k as f64 * 0.002));
            highest = trot.feet.iter().map(|p| p[2] + STAND_LEG_HEIGHT).fold(highest, f64::max);
        }
        highest
    }

    #[test]
    fn the_swing_height_is_set_within_its_range_from_the_next_swing() {
        let mut trot = Trot::new(&stand_pose(), 0.2, 0.0, 0.0);
        assert!((highest_swing(&mut trot, 2.0) - SWING_HEIGHT).abs() < 1e-3);
        trot.set_swing_height(0.05);
        highest_swing(&mut trot, 0.5);
        assert!((highest_swing(&mut trot, 2.0) - 0.05).abs() < 1e-3, "lower feet once the running swings end");
        trot.set_swing_height(0.5);
        assert_eq!(trot.swing_height(), SWING_HEIGHT_RANGE.1, "clamped to the range");
        trot.set_swing_height(f64::NAN);
        assert_eq!(trot.swing_height(), SWING_HEIGHT_RANGE.1, "not a number: unchanged");
        trot.set_swing_height(0.0);
        highest_swing(&mut trot, 0.5);
        assert!((highest_swing(&mut trot, 2.0) - SWING_HEIGHT_RANGE.0).abs() < 1e-3);
    }

    #[test]
    fn a_stop_ends_with_all_feet_down() {
        let mut trot = Trot::new(&stand_pose(), 0.2, 0.0, 0.0);
        for k in 0..200 {
            trot.step(0.002, &standing(k as f64 * 0.002));
        }
        trot.stop();
        let mut k = 200;
        while !trot.finished() {
            trot.step(0.002, &standing(k as f64 * 0.002));
            k += 1;
            assert!(k < 2000, "the stop completes");
        }
        let targets = trot.step(0.002, &standing(k as f64 * 0.002));
        assert_eq!(targets.stance, [true; 4]);
    }
}
