//! Policies wrapped into a gesture: settle (blend from the pose the robot was in into the first
//! policy's targets), active (the policies of the gesture's program in turn, cycling, with the
//! learned balance always in the loop), return (the program's set-down — the raised paw placed
//! with the support legs levelled, after the running policy has held a cycling gesture still, or
//! a set-down policy — after which the gesture hands back to the stand controller; else a blend
//! from the last targets to the stand), each phase timed in robot time.

use std::sync::{Arc, Mutex};

use pawlink_robot::{
    Gesture, GestureController, GesturePhase, GestureStatus, GestureTiming, JointCommand, JointSensors, Leg, NUM_JOINTS,
};

use crate::action::ActionFilter;
use crate::placement::{Balance, Placement};
use crate::policy::Policy;

/// Smooth 0 → 1 ramp (zero slope at both ends) of `x` clamped to [0, 1].
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

fn lerp(a: &[f64; NUM_JOINTS], b: &[f64; NUM_JOINTS], w: f64) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| a[i] + w * (b[i] - a[i]))
}

/// A policy's foot target in the robot's body frame: a mirrored policy works on the robot's
/// mirror image, so its target is reflected left ↔ right.
fn robot_frame_target(manifest: &crate::manifest::Manifest) -> Option<[f64; 3]> {
    manifest.foot_target_body.map(|[x, y, z]| if manifest.mirror { [x, -y, z] } else { [x, y, z] })
}

/// One step of a gesture's program: a policy and how long it runs, s.
#[derive(Clone)]
pub struct Segment {
    /// The policy.
    pub policy: Arc<Mutex<Policy>>,
    /// Its share of the cycle, s (`f64::INFINITY` for a gesture of one policy).
    pub seconds: f64,
}

/// How a gesture's return sets the paw down before it hands back to the stand controller, whose
/// take-over ramps targets, gains and weight support to the stand's.
#[derive(Clone)]
pub enum SetDown {
    /// The raised paw of `leg` is placed ([`crate::placement`]), the other three legs levelled
    /// at the hold's foot positions, or, from a hold that is not still, balanced by the policy
    /// that was running when the return began.
    Place {
        /// The lifted leg.
        leg: Leg,
        /// How long the policy running when the return begins is run alone first, s: a gesture
        /// still cycling then (G5's wave) comes to a still hold before the paw is placed.
        still: f64,
    },
    /// A policy sets the paw down, closed-loop, for the segment's time (G4: its rest, which it
    /// runs in its active phase too).
    Policy(Segment),
}

/// What a gesture runs in its active phase: its segments in turn, cycling; and how it begins
/// its return.
#[derive(Clone)]
pub struct Program {
    /// The segments (at least one).
    pub segments: Vec<Segment>,
    /// Active time of this gesture when the caller gives none of its own, s.
    pub default_active: Option<f64>,
    /// How the return sets the paw down. `None`: a blend of the targets to the stand,
    /// [`GestureTiming::ret`] long, then the hand-back.
    pub set_down: Option<SetDown>,
}

impl Program {
    /// A gesture performed by one policy.
    pub fn single(policy: Arc<Mutex<Policy>>) -> Self {
        Program { segments: vec![Segment { policy, seconds: f64::INFINITY }], default_active: None, set_down: None }
    }

    /// The segment running `t` seconds into the active phase.
    fn segment_at(&self, t: f64) -> &Segment {
        let cycle: f64 = self.segments.iter().map(|s| s.seconds).sum();
        let mut t = if cycle.is_finite() && cycle > 0.0 { t.rem_euclid(cycle) } else { t };
        for segment in &self.segments {
            if t < segment.seconds {
                return segment;
            }
            t -= segment.seconds;
        }
        self.segments.last().expect("a program has segments")
    }
}

/// One run of a gesture.
pub struct GesturePlayer {
    gesture: Gesture,
    program: Program,
    name: String,
    /// The running policy's foot target in the robot's body frame, if it has one.
    foot_target_body: Option<[f64; 3]>,
    timing: GestureTiming,
    /// Length of the active phase, s.
    active: f64,
    kp: f64,
    kd: f64,
    period: f64,
    stand: [f64; NUM_JOINTS],
    filter: ActionFilter,
    start_t: f64,
    start_q: [f64; NUM_JOINTS],
    last_q: [f64; NUM_JOINTS],
    /// Once the return has begun: the robot time it began at, and the policy running then (it
    /// holds the gesture still before a placement and balances one by policy).
    returning: Option<(f64, Arc<Mutex<Policy>>)>,
    /// The placement, once it has begun.
    placing: Option<Placement>,
    /// Whether the placement is still to begin (after the set-down's `still` time).
    placement_due: bool,
    /// The joints' limits (the placed leg's targets are clamped to them).
    limits: [[f64; 2]; NUM_JOINTS],
    finish_requested: bool,
    phase: GesturePhase,
}

impl GesturePlayer {
    /// Start `gesture` running `program` from the robot's present state. The program's policies
    /// share one action filter: they must agree on gains, period and default pose (the library
    /// checks it).
    pub fn new(gesture: Gesture, program: Program, timing: GestureTiming, sensors: &JointSensors) -> Self {
        let active = timing.active.or(program.default_active).unwrap_or(pawlink_robot::gesture::DEFAULT_ACTIVE);
        let p = program.segments[0].policy.lock().unwrap_or_else(|e| e.into_inner());
        let m = p.manifest();
        let (name, kp, kd, period) = (m.name.clone(), m.kp, m.kd, m.control_period);
        let foot_target_body = robot_frame_target(m);
        let stand = std::array::from_fn(|i| m.default_pose[i]);
        let limits = std::array::from_fn(|i| m.position_limits[i]);
        let filter = p.filter(sensors.q);
        drop(p);
        GesturePlayer {
            gesture,
            program,
            name,
            foot_target_body,
            timing,
            active,
            kp,
            kd,
            period,
            stand,
            filter,
            start_t: sensors.t,
            start_q: sensors.q,
            last_q: sensors.q,
            returning: None,
            placing: None,
            placement_due: false,
            limits,
            finish_requested: false,
            phase: GesturePhase::Settling,
        }
    }

    /// One period of `policy`, closed-loop through the shared action filter: its joint targets.
    fn act(&mut self, policy: &Mutex<Policy>, sensors: &JointSensors) -> Result<[f64; NUM_JOINTS], String> {
        let mut policy = policy.lock().unwrap_or_else(|e| e.into_inner());
        if policy.manifest().name != self.name {
            self.name.clone_from(&policy.manifest().name);
            self.foot_target_body = robot_frame_target(policy.manifest());
        }
        policy.act(sensors, &mut self.filter)
    }

    /// One period of the placement of `leg`'s paw: the other legs' targets from the placement's
    /// levelling or from the balancing `policy`, the placement's for `leg`, all clamped to the
    /// joints' limits; `None` once the paw is down.
    fn place(
        &mut self,
        leg: Leg,
        policy: &Mutex<Policy>,
        sensors: &JointSensors,
    ) -> Result<Option<[f64; NUM_JOINTS]>, String> {
        let Some(mut placement) = self.placing.take() else { return Ok(None) };
        let Some(angles) = placement.step(sensors.t, sensors.foot_force[leg.index()], sensors.quat, self.period) else {
            return Ok(None);
        };
        let mut q = match placement.balance() {
            Balance::Level => placement.support(sensors.t, sensors.quat),
            Balance::Policy => self.act(policy, sensors)?,
        };
        for (i, target) in q.iter_mut().enumerate() {
            *target = target.clamp(self.limits[i][0], self.limits[i][1]);
        }
        for (k, angle) in angles.into_iter().enumerate() {
            let i = 3 * leg.index() + k;
            q[i] = angle.clamp(self.limits[i][0], self.limits[i][1]);
        }
        self.placing = Some(placement);
        self.last_q = q;
        Ok(Some(q))
    }
}

impl GestureController for GesturePlayer {
    fn status(&self) -> GestureStatus {
        GestureStatus {
            gesture: self.gesture,
            policy: self.name.clone(),
            phase: self.phase,
            foot_target_body: self.foot_target_body,
        }
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn step(&mut self, sensors: &JointSensors) -> Result<Option<JointCommand>, String> {
        let elapsed = sensors.t - self.start_t;
        // Half a period of slack so that a phase of N periods lasts exactly N calls.
        let slack = 0.5 * self.period;
        if self.returning.is_none() && (self.finish_requested || elapsed + slack >= self.timing.settle + self.active) {
            let active = (elapsed - self.timing.settle).max(0.0);
            self.returning = Some((sensors.t, self.program.segment_at(active).policy.clone()));
            self.placement_due = matches!(self.program.set_down, Some(SetDown::Place { .. }));
        }
        let q = match self.returning.clone() {
            Some((t0, policy)) => {
                self.phase = GesturePhase::Returning;
                match self.program.set_down.clone() {
                    Some(SetDown::Place { still, .. }) if sensors.t - t0 + slack < still => {
                        self.last_q = self.act(&policy, sensors)?;
                        self.last_q
                    }
                    Some(SetDown::Place { leg, .. }) => {
                        if std::mem::take(&mut self.placement_due) {
                            self.placing = Some(Placement::new(leg, &self.last_q, sensors, &self.stand));
                        }
                        match self.place(leg, &policy, sensors)? {
                            Some(q) => q,
                            // The paw is down: the stand controller takes over from these targets.
                            None => return Ok(None),
                        }
                    }
                    Some(SetDown::Policy(segment)) if sensors.t - t0 + slack < segment.seconds => {
                        self.last_q = self.act(&segment.policy, sensors)?;
                        self.last_q
                    }
                    // The paw is down: the stand controller takes over from these targets. (A
                    // blend of the joints at the policy's gains, without the controller's weight
                    // support, pitched the trunk by 3–4° on its way to the stand.)
                    Some(SetDown::Policy(_)) => return Ok(None),
                    None => {
                        let s = (sensors.t - t0) / self.timing.ret.max(self.period);
                        if s + slack / self.timing.ret.max(self.period) > 1.0 + 1e-9 {
                            return Ok(None);
                        }
                        lerp(&self.last_q, &self.stand, smoothstep(s))
                    }
                }
            }
            None => {
                let policy = self.program.segment_at((elapsed - self.timing.settle).max(0.0)).policy.clone();
                let target = self.act(&policy, sensors)?;
                let q = if elapsed + slack < self.timing.settle {
                    self.phase = GesturePhase::Settling;
                    lerp(&self.start_q, &target, smoothstep(elapsed / self.timing.settle))
                } else {
                    self.phase = GesturePhase::Active;
                    target
                };
                self.last_q = q;
                q
            }
        };
        Ok(Some(JointCommand { q, kp: self.kp, kd: self.kd }))
    }

    fn finish(&mut self) {
        self.finish_requested = true;
    }
}

#[cfg(test)]
mod tests {
    use super::smoothstep;

    #[test]
    fn smoothstep_ramps_from_zero_to_one() {
        assert_eq!(smoothstep(-1.0), 0.0);
        assert_eq!(smoothstep(0.5), 0.5);
        assert_eq!(smoothstep(2.0), 1.0);
    }
}
