//! The randomisation of `pawlink eval --perturb`: what a real Go1 differs in from the nominal
//! simulation (the paper's real-robot section names compliance, friction and latency), drawn
//! per episode from a fixed seed. Every range is a constant here and in policies/RESULTS.md.
//!
//! Physical: trunk mass and foot friction (as `--randomise-physics`), motor strength, the
//! joints' damping and dry friction, the feet's contact softness. Control loop: PD gains off,
//! the policy reading sensors up to 40 ms old with IMU and joint noise, the motors receiving
//! targets up to two control periods late, and nudges on the trunk while the gesture runs.

use pawlink_sim::{Disturbances, NOMINAL_CONTACT_TIMECONST, PhysicsParams, Push, SensorNoise};

use pawlink_sim::rng::SplitMix;

/// Factor on the trunk's mass and inertia.
pub const TRUNK_MASS_SCALE: (f64, f64) = (0.9, 1.15);
/// Foot (and floor) sliding friction.
pub const FOOT_FRICTION: (f64, f64) = (0.5, 1.0);
/// Factor on every motor's torque (±20 %).
pub const MOTOR_STRENGTH: (f64, f64) = (0.8, 1.2);
/// Factor on the position and on the velocity gains, drawn apart (±20 %).
pub const GAIN_SCALE: (f64, f64) = (0.8, 1.2);
/// Factor on the joints' viscous damping.
pub const JOINT_DAMPING_SCALE: (f64, f64) = (0.5, 2.0);
/// Factor on the joints' dry friction.
pub const JOINT_FRICTION_SCALE: (f64, f64) = (0.5, 2.0);
/// The feet's contact time constant, s: nominal up to twice as soft.
pub const CONTACT_TIMECONST: (f64, f64) = (NOMINAL_CONTACT_TIMECONST, 2.0 * NOMINAL_CONTACT_TIMECONST);
/// Oldest the sensors a policy reads may be, s.
pub const SENSOR_LATENCY_MAX: f64 = 0.04;
/// Latest the motors may receive their targets, in the policy's control periods.
pub const ACTION_LATENCY_MAX_PERIODS: f64 = 2.0;
/// Noise on what the policy reads (standard deviations).
pub const NOISE: SensorNoise = SensorNoise { gyro: 0.05, accel: 0.2, q: 0.005, dq: 0.1, foot_force: 2.0 };
/// Time between nudges while the gesture is active, s.
pub const PUSH_INTERVAL: (f64, f64) = (3.0, 6.0);
/// How long a nudge lasts, s.
pub const PUSH_DURATION: f64 = 0.15;
/// A nudge's horizontal force, N (in a random direction): up to ≈ 0.35 m/s of the trunk's speed.
pub const PUSH_FORCE: (f64, f64) = (10.0, 30.0);

/// Which kinds of difference a perturbation applies (the others stay nominal). Every kind is
/// drawn either way, so that an episode's, say, latency is the same alone and with the rest:
/// what each kind costs can be read apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Factors {
    /// Trunk mass, foot friction, motor strength, joint damping and friction, contact softness.
    pub physics: bool,
    /// The motors' position and velocity gains.
    pub gains: bool,
    /// Sensor and action latency.
    pub latency: bool,
    /// IMU and joint noise.
    pub noise: bool,
    /// Nudges on the trunk.
    pub pushes: bool,
}

impl Factors {
    /// Every kind.
    pub const ALL: Factors = Factors { physics: true, gains: true, latency: true, noise: true, pushes: true };

    /// Whether any kind is applied.
    pub fn any(self) -> bool {
        self != Factors::default()
    }

    /// The kinds applied, named as the command line names them.
    pub fn names(self) -> Vec<&'static str> {
        [
            (self.physics, "physics"),
            (self.gains, "gains"),
            (self.latency, "latency"),
            (self.noise, "noise"),
            (self.pushes, "pushes"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect()
    }
}

/// One episode's physical parameters and control-loop disturbances.
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// The physics.
    pub physics: PhysicsParams,
    /// The control loop.
    pub disturbances: Disturbances,
}

/// The physical and control-loop facts an episode is drawn for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeClock {
    /// The physics step, s.
    pub physics_step: f64,
    /// The policy's control period, s.
    pub control_period: f64,
    /// Nudges come from this simulation time…
    pub pushes_from: f64,
    /// …until this one, s.
    pub pushes_until: f64,
}

/// Draw one episode's perturbation, applying the kinds in `factors`.
pub fn draw(rng: &mut SplitMix, clock: EpisodeClock, factors: Factors) -> Perturbation {
    let all = draw_all(rng, clock);
    let nominal = Disturbances::default();
    let d = all.disturbances;
    Perturbation {
        physics: if factors.physics { all.physics } else { PhysicsParams::default() },
        disturbances: Disturbances {
            kp_scale: if factors.gains { d.kp_scale } else { nominal.kp_scale },
            kd_scale: if factors.gains { d.kd_scale } else { nominal.kd_scale },
            sensor_delay_steps: if factors.latency { d.sensor_delay_steps } else { 0 },
            action_delay_steps: if factors.latency { d.action_delay_steps } else { 0 },
            noise: if factors.noise { d.noise } else { SensorNoise::default() },
            pushes: if factors.pushes { d.pushes } else { Vec::new() },
            seed: d.seed,
        },
    }
}

fn draw_all(rng: &mut SplitMix, clock: EpisodeClock) -> Perturbation {
    let within = |rng: &mut SplitMix, (lo, hi): (f64, f64)| rng.uniform(lo, hi);
    let physics = PhysicsParams {
        trunk_mass_scale: within(rng, TRUNK_MASS_SCALE),
        foot_friction: within(rng, FOOT_FRICTION),
        motor_strength: within(rng, MOTOR_STRENGTH),
        joint_damping_scale: within(rng, JOINT_DAMPING_SCALE),
        joint_friction_scale: within(rng, JOINT_FRICTION_SCALE),
        contact_timeconst: within(rng, CONTACT_TIMECONST),
    };
    let steps = |seconds: f64| (seconds / clock.physics_step).round() as usize;
    let kp_scale = within(rng, GAIN_SCALE);
    let kd_scale = within(rng, GAIN_SCALE);
    let sensor_delay_steps = rng.upto(steps(SENSOR_LATENCY_MAX));
    let action_delay_steps = rng.upto(steps(ACTION_LATENCY_MAX_PERIODS * clock.control_period));
    let mut pushes = Vec::new();
    let mut at = clock.pushes_from + within(rng, PUSH_INTERVAL);
    while at + PUSH_DURATION <= clock.pushes_until {
        let force = within(rng, PUSH_FORCE);
        let heading = rng.uniform(0.0, std::f64::consts::TAU);
        pushes.push(Push {
            start: at,
            duration: PUSH_DURATION,
            force: [force * heading.cos(), force * heading.sin(), 0.0],
        });
        at += within(rng, PUSH_INTERVAL);
    }
    let disturbances =
        Disturbances { kp_scale, kd_scale, sensor_delay_steps, action_delay_steps, noise: NOISE, pushes, seed: rng.0 };
    Perturbation { physics, disturbances }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLOCK: EpisodeClock =
        EpisodeClock { physics_step: 0.002, control_period: 0.02, pushes_from: 3.0, pushes_until: 33.0 };

    #[test]
    fn every_draw_is_within_its_range_and_the_same_seed_draws_the_same() {
        for seed in 0..200 {
            let p = draw(&mut SplitMix(seed), CLOCK, Factors::ALL);
            assert_eq!(p, draw(&mut SplitMix(seed), CLOCK, Factors::ALL));
            let inside = |x: f64, (lo, hi): (f64, f64)| (lo..=hi).contains(&x);
            assert!(inside(p.physics.motor_strength, MOTOR_STRENGTH) && inside(p.disturbances.kp_scale, GAIN_SCALE));
            assert!(inside(p.physics.contact_timeconst, CONTACT_TIMECONST));
            assert!(p.disturbances.sensor_delay_steps <= 20 && p.disturbances.action_delay_steps <= 20);
            let d = &p.disturbances;
            assert!(d.pushes.len() >= 4 && d.pushes.len() <= 10, "{} pushes in 30 s", d.pushes.len());
            for push in &d.pushes {
                let f = push.force[0].hypot(push.force[1]);
                assert!(inside(f, PUSH_FORCE) && push.start >= 3.0 && push.start + push.duration <= 33.0);
            }
        }
    }

    #[test]
    fn a_kind_alone_is_drawn_as_it_is_among_all_and_the_rest_stay_nominal() {
        let all = draw(&mut SplitMix(5), CLOCK, Factors::ALL);
        let latency = draw(&mut SplitMix(5), CLOCK, Factors { latency: true, ..Factors::default() });
        assert_eq!(latency.physics, PhysicsParams::default());
        assert_eq!(latency.disturbances.sensor_delay_steps, all.disturbances.sensor_delay_steps);
        assert_eq!(latency.disturbances.action_delay_steps, all.disturbances.action_delay_steps);
        assert_eq!((latency.disturbances.kp_scale, latency.disturbances.noise), (1.0, SensorNoise::default()));
        assert!(latency.disturbances.pushes.is_empty() && !all.disturbances.pushes.is_empty());
        assert_eq!(Factors { gains: true, pushes: true, ..Factors::default() }.names(), ["gains", "pushes"]);
        assert!(!Factors::default().any() && Factors::ALL.any());
    }

    #[test]
    fn latencies_cover_their_whole_range_and_follow_the_control_period() {
        let draws: Vec<Perturbation> = (0..400).map(|seed| draw(&mut SplitMix(seed), CLOCK, Factors::ALL)).collect();
        let delays = |f: fn(&Disturbances) -> usize| {
            let v: Vec<usize> = draws.iter().map(|p| f(&p.disturbances)).collect();
            (*v.iter().min().unwrap(), *v.iter().max().unwrap())
        };
        assert_eq!(delays(|d| d.sensor_delay_steps), (0, 20), "0–40 ms of 2 ms steps");
        assert_eq!(delays(|d| d.action_delay_steps), (0, 20), "0–2 periods of 20 ms");
        let slow = EpisodeClock { control_period: 0.05, ..CLOCK };
        let most =
            (0..400).map(|seed| draw(&mut SplitMix(seed), slow, Factors::ALL).disturbances.action_delay_steps).max();
        assert_eq!(most, Some(50), "two 50 ms periods at 20 Hz");
    }
}
