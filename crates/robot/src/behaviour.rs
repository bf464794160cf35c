//! The joint-level behaviour controller: it turns high-level behaviours (stand up, righting a
//! fallen dog first, lie down, balance, hold, damp, and trotting) into motor targets, the way the real Go1's firmware does
//! in high-level mode. Every behaviour is joint PD control with a feed-forward of the target
//! velocity and gravity support on the feet; targets are clamped to the joint limits. The
//! simulation applies it at every physics step; the Go1's low-level backend sends its targets
//! to the robot's motors (which close the PD themselves).

use crate::gait::Trot;
use crate::joints::{clamp_to_limits, uniform_pose};
use crate::kinematics::torques_for_foot_force;
pub use crate::poses::{STAND_LEG_HEIGHT, stand_pose};
use crate::righting::{Righting, RightingStep};
use crate::{Activity, JointKind, Leg, NUM_JOINTS, RobotCommand};

/// Proportional gain of the posture PD, N·m/rad.
pub const KP: f64 = 100.0;
/// Derivative gain of the posture PD, N·m·s/rad.
pub const KD: f64 = 3.0;
/// Derivative gain in damping mode, N·m·s/rad.
pub const KD_DAMP: f64 = 3.0;
/// Joint pose of the folded legs (lying), per leg (hip, thigh, calf), rad.
pub const LYING_LEG_POSE: [f64; 3] = [0.0, 1.2, -2.7];
/// Fastest joint speed a posture transition asks for, rad/s.
const TRANSITION_SPEED: f64 = 1.5;
/// The shortest settle from another pose to the stand, s.
const SETTLE_TIME: f64 = 0.3;
/// The shortest hand-back from a gesture to the stand ([`Controller::take_over_to_stand`]), s:
/// the trunk rises 3–5 cm from a gesture's height to the stand's while the weight support
/// ramps in; over 0.8 s that loaded a foot to 1.5–1.6× its four-leg share, over 2.4 s to
/// 1.4× (policies/RESULTS.md, "Returns").
pub const TAKE_OVER_TIME: f64 = 2.4;
/// Shortest move to a new body pose, s: a pose asked for anew every cycle is followed smoothly.
const BODY_POSE_TIME: f64 = 0.3;
const GRAVITY: f64 = 9.81;
/// Every foot in stance.
const ALL_FEET: [bool; 4] = [true; 4];

/// The joint pose of the folded legs.
pub fn lying_pose() -> [f64; NUM_JOINTS] {
    uniform_pose(LYING_LEG_POSE[0], LYING_LEG_POSE[1], LYING_LEG_POSE[2])
}

/// What the controller needs to know about the robot each step.
#[derive(Debug, Clone, Copy)]
pub struct Measured {
    /// Simulation time, s.
    pub t: f64,
    /// Joint positions.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities.
    pub dq: [f64; NUM_JOINTS],
    /// Base orientation, w, x, y, z.
    pub quat: [f64; 4],
    /// Base linear velocity, world frame.
    pub vel: [f64; 3],
}

/// One smooth joint-space move.
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    to: [f64; NUM_JOINTS],
    duration: f64,
    support_to: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Behaviour {
    Damp,
    /// Moving through segments; then holding the last one's pose.
    Posture {
        start_t: f64,
        from: [f64; NUM_JOINTS],
        support_from: f64,
        /// The gains (kp, kd) at the start, ramped to [`KP`], [`KD`] over the first segment.
        gains_from: (f64, f64),
        segments: Vec<Segment>,
    },
    Hold {
        q: [f64; NUM_JOINTS],
        support: f64,
    },
    Walk(Box<Trot>),
    /// A fallen dog getting back onto its belly; then it stands up.
    Righting(Box<Righting>),
}

/// Targets of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Targets {
    q: [f64; NUM_JOINTS],
    dq: [f64; NUM_JOINTS],
    kp: f64,
    kd: f64,
    /// Fraction of the body weight the legs are told to carry (0..1).
    support: f64,
    /// Feet that carry it.
    stance: [bool; 4],
}

/// The behaviour controller.
#[derive(Debug, Clone)]
pub struct Controller {
    behaviour: Behaviour,
    command: Option<RobotCommand>,
    total_mass: f64,
    /// The swing apex walks use, m.
    swing_height: f64,
    /// Whether a stand-up rights a fallen dog first.
    righting: bool,
}

/// Quintic smoothstep and its derivative, for s in 0..1.
fn smoothstep(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    (s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) * (1.0 - s))
}

fn max_distance(a: &[f64; NUM_JOINTS], b: &[f64; NUM_JOINTS]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Mean hip-to-foot height over the four legs for a joint pose.
fn mean_leg_height(q: &[f64; NUM_JOINTS]) -> f64 {
    Leg::ALL
        .iter()
        .map(|&leg| {
            let i = 3 * leg.index();
            -crate::kinematics::foot_position(leg, [q[i], q[i + 1], q[i + 2]])[2]
        })
        .sum::<f64>()
        / 4.0
}

impl Controller {
    /// A controller for a robot of `total_mass` kg, starting damped.
    pub fn new(total_mass: f64) -> Self {
        Controller {
            behaviour: Behaviour::Damp,
            command: None,
            total_mass,
            swing_height: crate::gait::SWING_HEIGHT,
            righting: true,
        }
    }

    /// The same controller without the righting of a fallen dog ([`crate::righting`]): for a
    /// real Go1 in joint mode, where the moves found in the simulation have not been tried.
    pub fn without_righting(mut self) -> Self {
        self.righting = false;
        self
    }

    /// Lift the feet `height` m when walking, from the next swing on (clamped to
    /// [`crate::gait::SWING_HEIGHT_RANGE`]; the Go1's `footRaiseHeight`).
    pub fn set_swing_height(&mut self, height: f64) {
        if height.is_finite() {
            self.swing_height = height.clamp(crate::gait::SWING_HEIGHT_RANGE.0, crate::gait::SWING_HEIGHT_RANGE.1);
        }
        if let Behaviour::Walk(trot) = &mut self.behaviour {
            trot.set_swing_height(self.swing_height);
        }
    }

    /// The command being executed.
    pub fn command(&self) -> Option<RobotCommand> {
        self.command
    }

    /// How far the current behaviour has got at time `t`.
    pub fn activity(&self, t: f64) -> Activity {
        match &self.behaviour {
            Behaviour::Damp => Activity::Damped,
            Behaviour::Posture { start_t, segments, .. } => {
                if t - start_t < segments.iter().map(|s| s.duration).sum::<f64>() {
                    Activity::Transition
                } else {
                    Activity::Holding
                }
            }
            Behaviour::Hold { .. } => Activity::Holding,
            Behaviour::Walk(_) => Activity::Walking,
            Behaviour::Righting(_) => Activity::Transition,
        }
    }

    /// Damp the motors now: the same as applying [`RobotCommand::Damp`], with no measurement
    /// needed (a fault may come before the robot's first state).
    pub fn damp(&mut self) {
        self.command = Some(RobotCommand::Damp);
        self.behaviour = Behaviour::Damp;
    }

    /// Start executing `command` from the measured state.
    pub fn apply(&mut self, command: RobotCommand, m: &Measured) {
        self.command = Some(command);
        if let Behaviour::Walk(trot) = &mut self.behaviour {
            match command {
                RobotCommand::Walk { vx, vy, yaw_rate } => return trot.set_command(vx, vy, yaw_rate),
                RobotCommand::BalanceStand | RobotCommand::BodyPose { .. } => return trot.stop(),
                _ => {}
            }
        }
        let (q_now, support_now) = self.current_targets(m);
        self.behaviour = match command {
            RobotCommand::Damp => Behaviour::Damp,
            // Gestures are run by the caller (the runner); holding is this controller's part.
            RobotCommand::HoldPose | RobotCommand::Gesture(_) => Behaviour::Hold { q: q_now, support: support_now },
            // A fallen dog first rights itself (the Go1's recovery stand).
            RobotCommand::StandUp if self.righting && crate::righting::fallen(m.quat) => {
                Behaviour::Righting(Box::new(Righting::new(m)))
            }
            RobotCommand::StandUp => Self::stand_up(m, m.q, support_now),
            RobotCommand::LieDown => {
                let lying = lying_pose();
                let duration = (max_distance(&m.q, &lying) / TRANSITION_SPEED).max(1.5);
                Behaviour::Posture {
                    start_t: m.t,
                    from: m.q,
                    support_from: support_now,
                    gains_from: (KP, KD),
                    segments: vec![Segment { to: lying, duration, support_to: 1.0 }],
                }
            }
            RobotCommand::BalanceStand => Self::settle_to_stand(m, q_now, support_now),
            RobotCommand::BodyPose { height, rpy } => {
                let (to, _) = crate::poses::body_pose(height, rpy);
                let duration = (max_distance(&q_now, &to) / TRANSITION_SPEED).max(BODY_POSE_TIME);
                Behaviour::Posture {
                    start_t: m.t,
                    from: q_now,
                    support_from: support_now,
                    gains_from: (KP, KD),
                    segments: vec![Segment { to, duration, support_to: 1.0 }],
                }
            }
            RobotCommand::Walk { vx, vy, yaw_rate } => {
                let mut trot = Trot::new(&q_now, vx, vy, yaw_rate);
                trot.set_swing_height(self.swing_height);
                Behaviour::Walk(Box::new(trot))
            }
        };
    }

    /// The stand-up from joint targets `from`: the legs folded under the hips first where they
    /// are not yet, then the rise to the balanced stand.
    fn stand_up(m: &Measured, from: [f64; NUM_JOINTS], support_from: f64) -> Behaviour {
        let mut segments = Vec::new();
        let lying = lying_pose();
        if mean_leg_height(&from) < mean_leg_height(&lying) + 0.04 {
            segments.push(Segment {
                duration: (max_distance(&from, &lying) / TRANSITION_SPEED).max(0.6),
                to: lying,
                support_to: 0.5,
            });
        }
        let rise_from = segments.last().map_or(from, |s| s.to);
        let stand = stand_pose();
        segments.push(Segment {
            duration: (max_distance(&rise_from, &stand) / TRANSITION_SPEED).max(1.5),
            to: stand,
            support_to: 1.0,
        });
        Behaviour::Posture { start_t: m.t, from, support_from, gains_from: (KP, KD), segments }
    }

    /// Whether a fallen dog is righting itself (a fall is expected then, not a fault).
    pub fn is_righting(&self) -> bool {
        matches!(self.behaviour, Behaviour::Righting(_))
    }

    /// A short move from where the joints are told to be now to the balanced stand.
    fn settle_to_stand(m: &Measured, from: [f64; NUM_JOINTS], support: f64) -> Behaviour {
        Self::move_to_stand(m, from, support, (KP, KD), SETTLE_TIME)
    }

    /// A move from joint targets `from`, held with `support` and `gains_from` (kp, kd), to the
    /// balanced stand, ramping both to the stand's; it lasts at least `shortest` s.
    fn move_to_stand(
        m: &Measured,
        from: [f64; NUM_JOINTS],
        support: f64,
        gains_from: (f64, f64),
        shortest: f64,
    ) -> Behaviour {
        let stand = stand_pose();
        let duration = (max_distance(&from, &stand) / TRANSITION_SPEED).max(shortest);
        Behaviour::Posture {
            start_t: m.t,
            from,
            support_from: support,
            gains_from,
            segments: vec![Segment { to: stand, duration, support_to: 1.0 }],
        }
    }

    /// Take the joints over from another controller (a gesture's) that was holding `q` with
    /// gains `kp`, `kd` and no weight support, and bring them to the balanced stand: the move
    /// starts from those targets and ramps the gains and the support up to the stand's over
    /// at least [`TAKE_OVER_TIME`], so the dog does not jump when the gesture hands back.
    pub fn take_over_to_stand(&mut self, m: &Measured, q: [f64; NUM_JOINTS], kp: f64, kd: f64) {
        self.command = Some(RobotCommand::BalanceStand);
        self.behaviour = Self::move_to_stand(m, q, 0.0, (kp, kd), TAKE_OVER_TIME);
    }

    /// The pose and support the controller is commanding now (measured pose when damped).
    fn current_targets(&self, m: &Measured) -> ([f64; NUM_JOINTS], f64) {
        match &self.behaviour {
            Behaviour::Walk(trot) => (trot.joint_targets().unwrap_or(m.q), 1.0),
            _ => match self.posture_targets(m) {
                Some(t) => (t.q, t.support),
                None => (m.q, 0.0),
            },
        }
    }

    /// Targets of a non-walking behaviour at the measured time (`None` when damped).
    fn posture_targets(&self, m: &Measured) -> Option<Targets> {
        match &self.behaviour {
            Behaviour::Damp | Behaviour::Walk(_) | Behaviour::Righting(_) => None,
            Behaviour::Hold { q, support } => {
                Some(Targets { q: *q, dq: [0.0; NUM_JOINTS], kp: KP, kd: KD, support: *support, stance: ALL_FEET })
            }
            Behaviour::Posture { start_t, from, support_from, gains_from, segments } => {
                let mut elapsed = m.t - start_t;
                let mut seg_from = *from;
                let mut support_start = *support_from;
                let mut gains = *gains_from;
                for segment in segments {
                    if elapsed < segment.duration {
                        let (s, ds) = smoothstep(elapsed / segment.duration);
                        let mut q = [0.0; NUM_JOINTS];
                        let mut dq = [0.0; NUM_JOINTS];
                        for i in 0..NUM_JOINTS {
                            q[i] = seg_from[i] + s * (segment.to[i] - seg_from[i]);
                            dq[i] = ds / segment.duration * (segment.to[i] - seg_from[i]);
                        }
                        let support = support_start + s * (segment.support_to - support_start);
                        let kp = gains.0 + s * (KP - gains.0);
                        let kd = gains.1 + s * (KD - gains.1);
                        return Some(Targets { q, dq, kp, kd, support, stance: ALL_FEET });
                    }
                    elapsed -= segment.duration;
                    seg_from = segment.to;
                    support_start = segment.support_to;
                    gains = (KP, KD);
                }
                Some(Targets {
                    q: seg_from,
                    dq: [0.0; NUM_JOINTS],
                    kp: KP,
                    kd: KD,
                    support: support_start,
                    stance: ALL_FEET,
                })
            }
        }
    }

    /// Advance the behaviour by `dt` and return the motor targets for this step.
    pub fn motor_targets(&mut self, m: &Measured, dt: f64) -> MotorTargets {
        let targets = match &mut self.behaviour {
            Behaviour::Walk(trot) => {
                let gait = trot.step(dt, m);
                if trot.finished() {
                    self.behaviour = Self::settle_to_stand(m, gait.q, 1.0);
                }
                Some(Targets { q: gait.q, dq: gait.dq, kp: KP, kd: KD, support: 1.0, stance: gait.stance })
            }
            Behaviour::Righting(righting) => match righting.step(m) {
                RightingStep::Targets(q) => {
                    Some(Targets { q, dq: [0.0; NUM_JOINTS], kp: KP, kd: KD, support: 0.0, stance: ALL_FEET })
                }
                RightingStep::Upright => {
                    self.behaviour = Self::stand_up(m, m.q, 0.0);
                    self.posture_targets(m)
                }
                RightingStep::GaveUp => {
                    self.behaviour = Behaviour::Damp;
                    None
                }
            },
            _ => self.posture_targets(m),
        };
        let Some(mut targets) = targets else {
            return MotorTargets::damping(m.q);
        };
        clamp_to_limits(&mut targets.q);
        // Weight carried by each stance foot, as a force the foot exerts on the ground, in the
        // trunk frame.
        let feet = targets.stance.iter().filter(|&&s| s).count().max(1) as f64;
        let weight = targets.support * self.total_mass * GRAVITY / feet;
        let down = crate::geometry::rotate_inverse(m.quat, [0.0, 0.0, -weight]);
        let mut tau = [0.0; NUM_JOINTS];
        for leg in Leg::ALL {
            let i = 3 * leg.index();
            let force = if targets.stance[leg.index()] { down } else { [0.0; 3] };
            let ff = torques_for_foot_force(leg, [m.q[i], m.q[i + 1], m.q[i + 2]], force);
            for (j, (kind, gravity)) in JointKind::ALL.iter().zip(ff).enumerate() {
                // The model's own joint damping resists the commanded velocity: feed it forward.
                tau[i + j] = gravity + kind.damping() * targets.dq[i + j];
            }
        }
        MotorTargets { q: targets.q, dq: targets.dq, kp: [targets.kp; NUM_JOINTS], kd: [targets.kd; NUM_JOINTS], tau }
    }

    /// Advance the behaviour by `dt` and return the joint torques for this step.
    pub fn torques(&mut self, m: &Measured, dt: f64) -> [f64; NUM_JOINTS] {
        self.motor_targets(m, dt).torques(m)
    }
}

/// What the motors are told for one step: τ = kp (q* − q) + kd (q̇* − q̇) + τff, clamped to
/// the motor's torque limit (the Go1's motor PD, which LowCmd carries).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorTargets {
    /// Position targets, rad.
    pub q: [f64; NUM_JOINTS],
    /// Velocity targets, rad/s.
    pub dq: [f64; NUM_JOINTS],
    /// Position gains, N·m/rad.
    pub kp: [f64; NUM_JOINTS],
    /// Velocity gains, N·m·s/rad.
    pub kd: [f64; NUM_JOINTS],
    /// Feed-forward torques, N·m.
    pub tau: [f64; NUM_JOINTS],
}

impl MotorTargets {
    /// Hold `q` with uniform gains.
    pub fn hold(q: [f64; NUM_JOINTS], kp: f64, kd: f64) -> Self {
        MotorTargets { q, dq: [0.0; NUM_JOINTS], kp: [kp; NUM_JOINTS], kd: [kd; NUM_JOINTS], tau: [0.0; NUM_JOINTS] }
    }

    /// Damping: no position gain, only velocity damping (at the measured pose `q`).
    pub fn damping(q: [f64; NUM_JOINTS]) -> Self {
        MotorTargets {
            q,
            dq: [0.0; NUM_JOINTS],
            kp: [0.0; NUM_JOINTS],
            kd: [KD_DAMP; NUM_JOINTS],
            tau: [0.0; NUM_JOINTS],
        }
    }

    /// The torques the motors apply at the measured state.
    pub fn torques(&self, m: &Measured) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|k| {
            let limit = JointKind::ALL[k % 3].torque_limit();
            let pd = self.kp[k] * (self.q[k] - m.q[k]) + self.kd[k] * (self.dq[k] - m.dq[k]);
            (pd + self.tau[k]).clamp(-limit, limit)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_rest(t: f64, q: [f64; NUM_JOINTS]) -> Measured {
        Measured { t, q, dq: [0.0; NUM_JOINTS], quat: [1.0, 0.0, 0.0, 0.0], vel: [0.0; 3] }
    }

    #[test]
    fn stand_pose_is_within_limits_and_at_the_stand_height() {
        let q = stand_pose();
        let mut clamped = q;
        clamp_to_limits(&mut clamped);
        assert_eq!(q, clamped);
        assert!((mean_leg_height(&q) - STAND_LEG_HEIGHT).abs() < 1e-9);
    }

    #[test]
    fn a_take_over_from_a_gesture_starts_where_it_left_and_ramps_gains_and_support() {
        let mut c = Controller::new(12.7);
        let mut left = stand_pose();
        left[4] -= 0.6;
        c.take_over_to_stand(&at_rest(2.0, left), left, 40.0, 1.0);
        let first = c.posture_targets(&at_rest(2.0, left)).unwrap();
        assert_eq!((first.q, first.kp, first.kd, first.support), (left, 40.0, 1.0, 0.0), "no jump at the hand-back");
        let midway = c.posture_targets(&at_rest(2.0 + 0.5 * TAKE_OVER_TIME, left)).unwrap();
        assert!(midway.kp > 40.0 && midway.kp < KP && midway.support > 0.0 && midway.support < 1.0);
        assert_eq!(c.activity(2.0 + 0.5 * TAKE_OVER_TIME), Activity::Transition);
        assert_eq!(c.command(), Some(RobotCommand::BalanceStand));
        let end = c.posture_targets(&at_rest(2.0 + TAKE_OVER_TIME + 0.5, stand_pose())).unwrap();
        assert_eq!((end.q, end.kp, end.kd, end.support), (stand_pose(), KP, KD, 1.0));
    }

    #[test]
    fn damping_opposes_joint_velocity() {
        let mut c = Controller::new(12.7);
        let mut m = at_rest(0.0, lying_pose());
        m.dq[4] = 2.0;
        let tau = c.torques(&m, 0.002);
        assert!(tau[4] < 0.0 && tau[0] == 0.0);
    }

    #[test]
    fn stand_up_from_lying_folds_then_rises_and_holds() {
        let mut c = Controller::new(12.7);
        c.apply(RobotCommand::StandUp, &at_rest(1.0, lying_pose()));
        assert_eq!(c.activity(1.1), Activity::Transition);
        let end = at_rest(10.0, stand_pose());
        assert_eq!(c.activity(10.0), Activity::Holding);
        let targets = c.posture_targets(&end).unwrap();
        assert_eq!(targets.q, stand_pose());
        assert_eq!(targets.support, 1.0);
    }

    #[test]
    fn targets_never_leave_the_joint_limits_and_torques_stay_within_motor_limits() {
        let mut c = Controller::new(12.7);
        let wild = [3.0; NUM_JOINTS];
        c.apply(RobotCommand::HoldPose, &at_rest(0.0, wild));
        let tau = c.torques(&at_rest(0.1, [-3.0; NUM_JOINTS]), 0.002);
        for (i, t) in tau.iter().enumerate() {
            assert!(t.abs() <= JointKind::ALL[i % 3].torque_limit() + 1e-12);
        }
    }

    #[test]
    fn gravity_support_pushes_the_feet_down() {
        let mut c = Controller::new(12.7);
        c.apply(RobotCommand::HoldPose, &at_rest(0.0, stand_pose()));
        // Hold of a damped robot starts without support; a finished stand carries the weight.
        c.apply(RobotCommand::StandUp, &at_rest(0.0, stand_pose()));
        let tau = c.torques(&at_rest(100.0, stand_pose()), 0.002);
        // The knee must extend (positive torque on a negative knee angle pushes the foot down).
        assert!(tau[2] > 1.0, "{tau:?}");
    }
}
