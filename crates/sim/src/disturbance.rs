//! What a real Go1 differs in from the nominal simulation, beyond its physical parameters
//! ([`crate::PhysicsParams`]): motor gains that are off, sensors that reach the controller late
//! and noisy, motor commands that reach the motors late, and pushes on the trunk.
//! [`Disturbances`] describes them; [`crate::SimulatedGo1::with_disturbances`] applies them at
//! every physics step. The robustness evaluation (`pawlink eval --perturb`) draws them per
//! episode.

use std::collections::VecDeque;

use pawlink_robot::JointSensors;
use pawlink_robot::behaviour::MotorTargets;

use crate::rng::SplitMix;

/// Standard deviations of the noise on what a joint-level controller reads (each reading and
/// axis independent, fresh every physics step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorNoise {
    /// Gyro, rad/s.
    pub gyro: f64,
    /// Accelerometer, m/s².
    pub accel: f64,
    /// Joint positions, rad.
    pub q: f64,
    /// Joint velocities, rad/s.
    pub dq: f64,
    /// Foot force sensors, N.
    pub foot_force: f64,
}

/// A push on the trunk: a constant force through its centre of mass for a while.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// When it starts, simulation time, s.
    pub start: f64,
    /// How long it lasts, s.
    pub duration: f64,
    /// The force, world frame, N.
    pub force: [f64; 3],
}

/// Disturbances of the joint-level control loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbances {
    /// Factor on every position gain the motors are given.
    pub kp_scale: f64,
    /// Factor on every velocity gain.
    pub kd_scale: f64,
    /// How many physics steps old the sensors are that a gesture's controller reads.
    pub sensor_delay_steps: usize,
    /// How many physics steps the motors' targets take to reach them.
    pub action_delay_steps: usize,
    /// Noise on what a gesture's controller reads.
    pub noise: SensorNoise,
    /// Pushes on the trunk.
    pub pushes: Vec<Push>,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for Disturbances {
    /// None at all: the nominal loop.
    fn default() -> Self {
        Disturbances {
            kp_scale: 1.0,
            kd_scale: 1.0,
            sensor_delay_steps: 0,
            action_delay_steps: 0,
            noise: SensorNoise::default(),
            pushes: Vec::new(),
            seed: 0,
        }
    }
}

/// [`Disturbances`] applied step by step: the recent sensors and targets, and the noise.
pub(crate) struct Disturber {
    spec: Disturbances,
    sensors: VecDeque<JointSensors>,
    targets: VecDeque<MotorTargets>,
    noise: Gaussian,
}

impl Disturber {
    pub(crate) fn new(spec: Disturbances) -> Self {
        let noise = Gaussian::new(spec.seed);
        Disturber { spec, sensors: VecDeque::new(), targets: VecDeque::new(), noise }
    }

    /// Record this step's true sensors and give what the controller reads: the sensors of
    /// `sensor_delay_steps` ago (the oldest kept, at the start), with noise, stamped now.
    pub(crate) fn sensed(&mut self, now: JointSensors) -> JointSensors {
        let n = self.spec.noise;
        let mut noisy = now;
        self.noise.add(&mut noisy.gyro, n.gyro);
        self.noise.add(&mut noisy.accel, n.accel);
        self.noise.add(&mut noisy.q, n.q);
        self.noise.add(&mut noisy.dq, n.dq);
        self.noise.add(&mut noisy.foot_force, n.foot_force);
        for f in &mut noisy.foot_force {
            *f = f.max(0.0);
        }
        let seen = delayed(&mut self.sensors, noisy, self.spec.sensor_delay_steps);
        JointSensors { t: now.t, ..seen }
    }

    /// The targets the motors act on this step: those planned `action_delay_steps` ago (the
    /// oldest kept, at the start), with their gains scaled.
    pub(crate) fn actuated(&mut self, planned: MotorTargets) -> MotorTargets {
        let mut acting = delayed(&mut self.targets, planned, self.spec.action_delay_steps);
        for kp in &mut acting.kp {
            *kp *= self.spec.kp_scale;
        }
        for kd in &mut acting.kd {
            *kd *= self.spec.kd_scale;
        }
        acting
    }

    /// The force on the trunk at time `t`: the sum of the pushes under way.
    pub(crate) fn push_at(&self, t: f64) -> [f64; 3] {
        self.spec
            .pushes
            .iter()
            .filter(|p| t >= p.start && t < p.start + p.duration)
            .fold([0.0; 3], |sum, p| [sum[0] + p.force[0], sum[1] + p.force[1], sum[2] + p.force[2]])
    }
}

/// Append `latest` to `history`, keep the last `delay + 1`, and give the oldest.
fn delayed<T: Copy>(history: &mut VecDeque<T>, latest: T, delay: usize) -> T {
    history.push_back(latest);
    while history.len() > delay + 1 {
        history.pop_front();
    }
    history[0]
}

/// Normal noise from a fixed seed.
struct Gaussian(SplitMix);

impl Gaussian {
    fn new(seed: u64) -> Self {
        Gaussian(SplitMix(seed))
    }

    /// Add noise of standard deviation `sigma` to each of `values` (nothing when it is 0).
    fn add<const N: usize>(&mut self, values: &mut [f64; N], sigma: f64) {
        if sigma > 0.0 {
            for v in values {
                *v += sigma * self.0.normal();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensors_at(t: f64) -> JointSensors {
        JointSensors { t, q: [t; 12], ..JointSensors::default() }
    }

    #[test]
    fn a_delayed_reading_is_the_one_from_that_many_steps_ago_stamped_now() {
        let mut d = Disturber::new(Disturbances { sensor_delay_steps: 3, ..Disturbances::default() });
        let seen: Vec<JointSensors> = (0..6).map(|k| d.sensed(sensors_at(k as f64))).collect();
        assert_eq!(seen[0].q[0], 0.0, "the oldest kept at the start");
        assert_eq!(seen[2].q[0], 0.0);
        assert_eq!(seen[5].q[0], 2.0, "three steps old");
        assert_eq!(seen[5].t, 5.0, "stamped with the present time");
    }

    #[test]
    fn targets_arrive_late_with_their_gains_scaled() {
        let spec = Disturbances { action_delay_steps: 2, kp_scale: 0.8, kd_scale: 1.2, ..Disturbances::default() };
        let mut d = Disturber::new(spec);
        let acting: Vec<MotorTargets> =
            (0..4).map(|k| d.actuated(MotorTargets::hold([k as f64; 12], 40.0, 1.0))).collect();
        assert_eq!(acting[3].q[0], 1.0, "two steps late");
        assert!((acting[3].kp[0] - 32.0).abs() < 1e-12 && (acting[3].kd[0] - 1.2).abs() < 1e-12);
    }

    #[test]
    fn noise_has_the_asked_spread_and_forces_stay_positive() {
        let noise = SensorNoise { q: 0.01, foot_force: 5.0, ..SensorNoise::default() };
        let mut d = Disturber::new(Disturbances { noise, seed: 7, ..Disturbances::default() });
        let errors: Vec<f64> = (0..2000).flat_map(|_| d.sensed(JointSensors::default()).q).collect();
        let sd = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
        assert!((sd - 0.01).abs() < 0.001, "spread {sd}");
        assert!(d.sensed(JointSensors::default()).foot_force.iter().all(|&f| f >= 0.0));
        let quiet = Disturber::new(Disturbances::default()).sensed(sensors_at(1.0));
        assert_eq!(quiet, sensors_at(1.0), "no noise asked, none added");
    }

    #[test]
    fn pushes_act_only_while_under_way() {
        let push = Push { start: 1.0, duration: 0.1, force: [30.0, 0.0, 0.0] };
        let d = Disturber::new(Disturbances { pushes: vec![push], ..Disturbances::default() });
        assert_eq!(d.push_at(0.99), [0.0; 3]);
        assert_eq!(d.push_at(1.05), [30.0, 0.0, 0.0]);
        assert_eq!(d.push_at(1.1), [0.0; 3]);
    }
}
