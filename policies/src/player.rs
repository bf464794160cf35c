//! A policy wrapped into a gesture: settle (blend from the pose the robot was in into the
//! policy's targets), active (the policy alone), return (blend from the policy's last targets to
//! the stand), each phase timed in robot time.

use std::sync::{Arc, Mutex};

use pawlink_robot::{
    Gesture, GestureController, GesturePhase, GestureStatus, GestureTiming, JointCommand, JointSensors, NUM_JOINTS,
};

use crate::action::ActionFilter;
use crate::policy::Policy;

/// Smooth 0 → 1 ramp (zero slope at both ends) of `x` clamped to [0, 1].
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

fn lerp(a: &[f64; NUM_JOINTS], b: &[f64; NUM_JOINTS], w: f64) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| a[i] + w * (b[i] - a[i]))
}

/// One run of a gesture.
pub struct GesturePlayer {
    gesture: Gesture,
    policy: Arc<Mutex<Policy>>,
    name: String,
    timing: GestureTiming,
    kp: f64,
    kd: f64,
    period: f64,
    stand: [f64; NUM_JOINTS],
    filter: ActionFilter,
    start_t: f64,
    start_q: [f64; NUM_JOINTS],
    last_q: [f64; NUM_JOINTS],
    /// Robot time at which the return began, once it has.
    return_t: Option<f64>,
    finish_requested: bool,
    phase: GesturePhase,
}

impl GesturePlayer {
    /// Start `gesture` with `policy` from the robot's present state.
    pub fn new(gesture: Gesture, policy: Arc<Mutex<Policy>>, timing: GestureTiming, sensors: &JointSensors) -> Self {
        let p = policy.lock().unwrap_or_else(|e| e.into_inner());
        let m = p.manifest();
        let (name, kp, kd, period) = (m.name.clone(), m.kp, m.kd, m.control_period);
        let stand = std::array::from_fn(|i| m.default_pose[i]);
        let filter = p.filter(sensors.q);
        drop(p);
        GesturePlayer {
            gesture,
            policy,
            name,
            timing,
            kp,
            kd,
            period,
            stand,
            filter,
            start_t: sensors.t,
            start_q: sensors.q,
            last_q: sensors.q,
            return_t: None,
            finish_requested: false,
            phase: GesturePhase::Settling,
        }
    }
}

impl GestureController for GesturePlayer {
    fn status(&self) -> GestureStatus {
        GestureStatus { gesture: self.gesture, policy: self.name.clone(), phase: self.phase }
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn step(&mut self, sensors: &JointSensors) -> Result<Option<JointCommand>, String> {
        let elapsed = sensors.t - self.start_t;
        // Half a period of slack so that a phase of N periods lasts exactly N calls.
        let slack = 0.5 * self.period;
        if self.return_t.is_none()
            && (self.finish_requested || elapsed + slack >= self.timing.settle + self.timing.active)
        {
            self.return_t = Some(sensors.t);
        }
        let q = match self.return_t {
            Some(t0) => {
                let s = (sensors.t - t0) / self.timing.ret.max(self.period);
                if s + slack / self.timing.ret.max(self.period) > 1.0 + 1e-9 {
                    return Ok(None);
                }
                self.phase = GesturePhase::Returning;
                lerp(&self.last_q, &self.stand, smoothstep(s))
            }
            None => {
                let target = self.policy.lock().unwrap_or_else(|e| e.into_inner()).act(sensors, &mut self.filter)?;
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
