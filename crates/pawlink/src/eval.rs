//! `pawlink eval`: run a deployed gesture policy in the Rust simulation (the same code path as
//! `pawlink serve`: physics, gesture schedule, ONNX runtime) and measure it with the paper's
//! metrics. Episodes start from randomised stands; nothing runs against the wall clock.

use std::sync::Arc;

use pawlink_robot::{Gesture, GestureLibrary, GestureTiming, RobotCommand};
use pawlink_sim::{PhysicsParams, SimulatedGo1};
use serde::Serialize;

use crate::perturb::{self, EpisodeClock};
use crate::touchdown::{RestSegments, TOUCHDOWN_FORCE, TOUCHDOWN_TIME};
use pawlink_sim::rng::SplitMix;

/// How to evaluate.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// The gesture.
    pub gesture: Gesture,
    /// Number of episodes.
    pub episodes: usize,
    /// Active time of each episode's gesture, s (the episode length).
    pub seconds: f64,
    /// Seed of the initial-state randomisation.
    pub seed: u64,
    /// Base height the policy holds, m (from its manifest).
    pub target_height: f64,
    /// Also randomise the trunk's mass (×0.9–1.15) and the friction (0.5–1.0) per episode.
    pub randomise_physics: bool,
    /// Perturb every episode as a real robot differs, in these kinds ([`crate::perturb`]; any
    /// overrides `randomise_physics`). Episodes start from the same stands as unperturbed ones.
    pub perturb: perturb::Factors,
    /// The gesture's control period, s (from its manifest): the unit of the action latency.
    pub control_period: f64,
    /// The leg the gesture lifts (SDK index: FL for G1, G2, G4, G5; FR for G3).
    pub lifted_leg: usize,
    /// Whether the gesture sends the paw to a target (G2, G3, G5): each state is then judged
    /// against the target its running policy reports (a state without one is off target).
    pub measures_target: bool,
    /// States run by this policy are rest phases (G4's four-leg stance): not counted as lifts.
    pub rest_policy: Option<String>,
}

/// A foot this close to its target counts as on target, m.
pub const TARGET_TOLERANCE: f64 = 0.03;

/// Lift success is counted from this long after the command, s (the paper's rule).
pub const LIFT_GRACE: f64 = 1.5;
/// The lifted foot carries less than this, N.
pub const LIFTED_FORCE: f64 = 5.0;
/// Each support foot carries more than this, N.
pub const SUPPORT_FORCE: f64 = 10.0;
/// A paw this high (sole above the ground, m) counts as visibly raised.
pub const RAISED_HEIGHT: f64 = 0.03;
/// A foot is in contact above this force, N.
pub const CONTACT_FORCE: f64 = 5.0;
/// The stand the return is judged against: the last this long of the stand before the command, s.
pub const STAND_WINDOW: f64 = 0.3;
/// The return is watched until this long after the gesture hands back, s (the stand settling).
pub const AFTER_RETURN: f64 = 1.5;
/// Longest a return may take before the episode is judged without the rest of it, s.
const RETURN_LIMIT: f64 = 10.0;
/// A smooth return keeps roll and pitch within this of the stand's, degrees.
pub const RETURN_TILT_DEG: f64 = 3.0;
/// A smooth return loads no foot above this multiple of the stand's load per foot (its
/// weight on four feet; [`ReturnMetrics::load_ratio`]).
pub const RETURN_LOAD_RATIO: f64 = 1.5;

/// The figures of one episode.
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct EpisodeMetrics {
    /// Fraction of states (from 1.5 s after the command to the end of the active phase) with
    /// the FL foot < 5 N, every other foot > 10 N, base height 0.20–0.36 m, |roll|, |pitch| < 0.5.
    pub lift_success: f64,
    /// Mean base height over those states, m.
    pub mean_height: f64,
    /// Mean absolute deviation of the base height from the target, m.
    pub height_mae: f64,
    /// Mean number of feet in contact (> 5 N).
    pub mean_contacts: f64,
    /// Mean force on the lifted foot, N.
    pub paw_force: f64,
    /// Mean height of the lifted foot's sole above the ground, m.
    pub paw_height: f64,
    /// Root mean square of roll, degrees.
    pub roll_rms_deg: f64,
    /// Time until the first state with the paw lifted (FL < 5 N), s after the command.
    pub first_lift: Option<f64>,
    /// Time until the paw's sole is first 3 cm above the ground, s after the command.
    pub first_raise: Option<f64>,
    /// Fraction of the counted states with the lifted foot within 3 cm of its body-frame target
    /// (gestures with a target only).
    pub on_target: Option<f64>,
    /// Counted states that were rest phases (G4).
    pub rest_states: usize,
    /// Rest segments judged (G4; [`crate::touchdown`]).
    pub rest_segments: usize,
    /// Of those, the segments in which the paw was set down and took load.
    pub touchdowns: usize,
    /// Whether the robot fell (in the gesture or on its way back).
    pub fell: bool,
    /// Seconds from the command to the end of the active phase or the fall.
    pub duration: f64,
    /// The way back to the stand, from the end of the active phase to [`AFTER_RETURN`] after
    /// the gesture handed the robot back (none after a fall).
    pub ret: Option<ReturnMetrics>,
    /// The same figures in the first state of the return: what it inherits from the gesture.
    pub ret_start: Option<ReturnMetrics>,
}

/// How smoothly an episode came back to the four-leg stand, against the stand it started from
/// (the [`STAND_WINDOW`] before the command).
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct ReturnMetrics {
    /// Largest |roll − the stand's roll|, degrees.
    pub roll_dev_deg: f64,
    /// Largest |pitch − the stand's pitch|, degrees.
    pub pitch_dev_deg: f64,
    /// Largest force on any foot over the stand's load per foot: the weight the four feet
    /// carried in the stand, shared by four. (The stand is statically indeterminate: how that
    /// weight splits between the feet falls as the stand's joint offsets happen to, so one foot
    /// carried 22–41 N across the evaluation's stands; policies/RESULTS.md, "Returns".)
    pub load_ratio: f64,
    /// Largest force on any foot over that foot's own load in the stand.
    pub own_load_ratio: f64,
}

impl ReturnMetrics {
    /// Each figure's larger of `self` and `other`.
    pub fn max(self, other: ReturnMetrics) -> ReturnMetrics {
        ReturnMetrics {
            roll_dev_deg: self.roll_dev_deg.max(other.roll_dev_deg),
            pitch_dev_deg: self.pitch_dev_deg.max(other.pitch_dev_deg),
            load_ratio: self.load_ratio.max(other.load_ratio),
            own_load_ratio: self.own_load_ratio.max(other.own_load_ratio),
        }
    }

    /// Each figure's mean over `all` (`None` when empty).
    pub fn mean(all: &[ReturnMetrics]) -> Option<ReturnMetrics> {
        let average = |f: fn(&ReturnMetrics) -> f64| all.iter().map(f).sum::<f64>() / all.len() as f64;
        (!all.is_empty()).then(|| ReturnMetrics {
            roll_dev_deg: average(|r| r.roll_dev_deg),
            pitch_dev_deg: average(|r| r.pitch_dev_deg),
            load_ratio: average(|r| r.load_ratio),
            own_load_ratio: average(|r| r.own_load_ratio),
        })
    }

    /// Whether roll and pitch stayed within [`RETURN_TILT_DEG`] and no foot passed
    /// [`RETURN_LOAD_RATIO`] of the stand's load per foot.
    pub fn smooth(&self) -> bool {
        self.roll_dev_deg <= RETURN_TILT_DEG
            && self.pitch_dev_deg <= RETURN_TILT_DEG
            && self.load_ratio <= RETURN_LOAD_RATIO
    }
}

/// The stand an episode starts from: mean roll, pitch and foot loads over [`STAND_WINDOW`].
#[derive(Debug, Default)]
struct StandReference {
    samples: usize,
    roll: f64,
    pitch: f64,
    load: [f64; 4],
}

impl StandReference {
    fn add(&mut self, s: &pawlink_robot::RobotSnapshot) {
        self.samples += 1;
        self.roll += s.base.rpy[0];
        self.pitch += s.base.rpy[1];
        for (sum, f) in self.load.iter_mut().zip(s.foot_force) {
            *sum += f;
        }
    }

    /// How far `s` is from the mean stand: the return's figures for one state.
    fn judge(&self, s: &pawlink_robot::RobotSnapshot) -> ReturnMetrics {
        let n = self.samples.max(1) as f64;
        let per_foot = (self.load.iter().sum::<f64>() / (4.0 * n)).max(1.0);
        let peak = s.foot_force.iter().copied().fold(0.0, f64::max);
        let own = (0..4).map(|i| s.foot_force[i] / (self.load[i] / n).max(1.0)).fold(0.0, f64::max);
        ReturnMetrics {
            roll_dev_deg: (s.base.rpy[0] - self.roll / n).abs().to_degrees(),
            pitch_dev_deg: (s.base.rpy[1] - self.pitch / n).abs().to_degrees(),
            load_ratio: peak / per_foot,
            own_load_ratio: own,
        }
    }
}

/// The figures over all episodes.
#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    /// The gesture.
    pub gesture: String,
    /// Episodes run.
    pub episodes: usize,
    /// Active seconds per episode.
    pub seconds: f64,
    /// The seed.
    pub seed: u64,
    /// Whether mass and friction were randomised too.
    pub randomised_physics: bool,
    /// The kinds of perturbation every episode had ([`crate::perturb`]; none: nominal).
    pub perturbed: Vec<&'static str>,
    /// Mean lift success.
    pub lift_success: f64,
    /// Lowest lift success of an episode.
    pub lift_success_min: f64,
    /// Mean base height, m.
    pub mean_height: f64,
    /// The policy's target height, m.
    pub target_height: f64,
    /// |mean height − target|, m.
    pub height_error: f64,
    /// Mean |height − target| over all counted states, m (the paper's ablation "height MAE").
    pub height_mae: f64,
    /// Mean feet in contact.
    pub mean_contacts: f64,
    /// Mean force on the lifted foot, N.
    pub paw_force: f64,
    /// Mean height of the lifted foot, m.
    pub paw_height: f64,
    /// Roll RMS, degrees.
    pub roll_rms_deg: f64,
    /// Mean time to the first lift, s.
    pub first_lift_mean: Option<f64>,
    /// Slowest first lift, s.
    pub first_lift_max: Option<f64>,
    /// Mean time to raise the paw 3 cm, s.
    pub first_raise_mean: Option<f64>,
    /// Slowest raise to 3 cm, s.
    pub first_raise_max: Option<f64>,
    /// Mean fraction of states with the lifted foot on its target (gestures with a target).
    pub on_target: Option<f64>,
    /// Rest segments judged over all episodes (gestures with a rest policy).
    pub rest_segments: usize,
    /// Share of them with a touchdown ([`crate::touchdown`]; gestures with a rest policy).
    pub touchdown_success: Option<f64>,
    /// Episodes that fell.
    pub falls: usize,
    /// Which: their numbers, from 0 (`pawlink eval --trace FILE --trace-episode K` replays one).
    pub fallen_episodes: Vec<usize>,
    /// Mean episode duration, s.
    pub episode_duration: f64,
    /// Episodes whose return was smooth ([`ReturnMetrics::smooth`]), of those that returned.
    pub smooth_returns: usize,
    /// Which returns were not: their episodes' numbers, from 0 (for `--trace-episode`).
    pub rough_returns: Vec<usize>,
    /// Episodes that came back (did not fall).
    pub returns: usize,
    /// The worst return over all episodes: each figure's largest.
    pub return_worst: Option<ReturnMetrics>,
    /// Each return figure's mean over the episodes that came back.
    pub return_mean: Option<ReturnMetrics>,
    /// Mean figures of the returns' first states (what the returns inherit from the gesture).
    pub return_start_mean: Option<ReturnMetrics>,
}

/// One state of a traced episode, for plots (time from the gesture command).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TracePoint {
    /// Seconds since the command.
    pub t: f64,
    /// Base height, m.
    pub height: f64,
    /// Roll and pitch, rad.
    pub roll_pitch: [f64; 2],
    /// Foot forces, N (FR, FL, RR, RL).
    pub foot_force: [f64; 4],
    /// The lifted foot's sole height above the ground, m.
    pub paw_height: f64,
    /// The lifted foot's centre in the body frame, m.
    pub paw_body: [f64; 3],
    /// 0 settling, 1 active, 2 returning, 3 back in the stand.
    pub phase: u8,
}

/// Mixed into an episode's seed for its perturbation, so that perturbed episodes draw their
/// stands exactly as unperturbed ones do.
const PERTURBATION_STREAM: u64 = 0x7065_7274_7572_6221;

/// Run one episode.
pub fn episode(library: Arc<dyn GestureLibrary>, config: &EvalConfig, rng_seed: u64) -> Result<EpisodeMetrics, String> {
    run_episode(library, config, rng_seed, None)
}

/// The seed of episode `index` of an evaluation seeded `seed`: an episode is replayed alone
/// with the same stand and perturbation it had among all.
pub fn episode_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(index as u64)
}

/// Run episode `index` and record its states (through the return and [`AFTER_RETURN`] of
/// stand after it).
pub fn trace(library: Arc<dyn GestureLibrary>, config: &EvalConfig, index: usize) -> Result<Vec<TracePoint>, String> {
    let mut points = Vec::new();
    run_episode(library, config, episode_seed(config.seed, index), Some(&mut points))?;
    Ok(points)
}

fn trace_point(s: &pawlink_robot::RobotSnapshot, t0: f64, leg: usize) -> TracePoint {
    use pawlink_robot::GesturePhase;
    let phase = match s.gesture.as_ref().map(|g| g.phase) {
        Some(GesturePhase::Settling) => 0,
        Some(GesturePhase::Active) => 1,
        Some(GesturePhase::Returning) => 2,
        None => 3,
    };
    TracePoint {
        t: s.t - t0,
        height: s.base.pos[2],
        roll_pitch: [s.base.rpy[0], s.base.rpy[1]],
        foot_force: s.foot_force,
        paw_height: pawlink_robot::kinematics::foot_heights(s.base.pos, s.base.quat, &s.joints.q)[leg],
        paw_body: pawlink_robot::kinematics::feet_in_body(&s.joints.q)[leg],
        phase,
    }
}

fn run_episode(
    library: Arc<dyn GestureLibrary>,
    config: &EvalConfig,
    rng_seed: u64,
    mut trace: Option<&mut Vec<TracePoint>>,
) -> Result<EpisodeMetrics, String> {
    let mut rng = SplitMix(rng_seed);
    let timing = GestureTiming { active: Some(config.seconds), ..GestureTiming::default() };
    let mut params = PhysicsParams::default();
    if config.randomise_physics {
        params.trunk_mass_scale = rng.uniform(0.9, 1.15);
        params.foot_friction = rng.uniform(0.5, 1.0);
    }
    // A randomised stand: joints off the stand pose, then the stand controller settles it for
    // 1.0–1.5 s from the start of the simulation.
    let mut q = pawlink_robot::poses::stand_pose();
    for x in &mut q {
        *x += rng.uniform(-0.08, 0.08);
    }
    let settle_until = rng.uniform(1.0, 1.5);
    let mut robot = if config.perturb.any() {
        let clock = EpisodeClock {
            physics_step: pawlink_robot::mjcf::TIMESTEP,
            control_period: config.control_period,
            pushes_from: settle_until + LIFT_GRACE,
            pushes_until: settle_until + timing.settle + config.seconds,
        };
        let p = perturb::draw(&mut SplitMix(rng_seed ^ PERTURBATION_STREAM), clock, config.perturb);
        SimulatedGo1::new(p.physics).map_err(|e| e.to_string())?.with_disturbances(p.disturbances)
    } else {
        SimulatedGo1::new(params).map_err(|e| e.to_string())?
    }
    .with_gestures(library, timing);
    robot.place_standing(0.31, &q);
    robot.apply(RobotCommand::BalanceStand);
    let mut stand = StandReference::default();
    while robot.time() < settle_until {
        robot.step();
        if robot.time() > settle_until - STAND_WINDOW {
            stand.add(&robot.snapshot());
        }
    }
    robot.apply(RobotCommand::Gesture(config.gesture));
    let t0 = robot.time();
    let active_end = t0 + timing.settle + config.seconds;
    let steps_per_state = 10;
    let mut m = EpisodeMetrics::default();
    let leg = config.lifted_leg;
    let (mut n, mut successes, mut roll_sq, mut on_target) = (0usize, 0usize, 0.0, 0usize);
    let mut step = 0usize;
    let mut rests = RestSegments::default();
    while robot.time() < active_end - 1e-9 {
        robot.step();
        step += 1;
        let s = robot.snapshot();
        if s.fault.is_some() {
            m.fell = true;
            break;
        }
        if !step.is_multiple_of(steps_per_state) {
            continue;
        }
        if let Some(points) = trace.as_deref_mut() {
            points.push(trace_point(&s, t0, leg));
        }
        let f = s.foot_force;
        let lifted = f[leg] < LIFTED_FORCE;
        if lifted && m.first_lift.is_none() {
            m.first_lift = Some(s.t - t0);
        }
        let paw = pawlink_robot::kinematics::foot_heights(s.base.pos, s.base.quat, &s.joints.q)[leg];
        if paw > RAISED_HEIGHT && m.first_raise.is_none() {
            m.first_raise = Some(s.t - t0);
        }
        let resting =
            config.rest_policy.as_deref().is_some_and(|rest| s.gesture.as_ref().is_some_and(|g| g.policy == rest));
        rests.state(resting, s.t - t0 >= LIFT_GRACE, s.t, f[leg]);
        if s.t - t0 < LIFT_GRACE {
            continue;
        }
        if resting {
            m.rest_states += 1;
            continue;
        }
        if config.measures_target
            && let Some(target) = s.gesture.as_ref().and_then(|g| g.foot_target_body)
        {
            let foot = pawlink_robot::kinematics::feet_in_body(&s.joints.q)[leg];
            let d = (0..3).map(|i| (foot[i] - target[i]).powi(2)).sum::<f64>().sqrt();
            on_target += usize::from(d < TARGET_TOLERANCE);
        }
        let [roll, pitch, _] = s.base.rpy;
        let h = s.base.pos[2];
        let supported = f.iter().enumerate().all(|(i, &x)| i == leg || x > SUPPORT_FORCE);
        if lifted && supported && (0.20..=0.36).contains(&h) && roll.abs() < 0.5 && pitch.abs() < 0.5 {
            successes += 1;
        }
        n += 1;
        m.mean_height += h;
        m.height_mae += (h - config.target_height).abs();
        m.mean_contacts += f.iter().filter(|&&x| x > CONTACT_FORCE).count() as f64;
        m.paw_force += f[leg];
        m.paw_height += paw;
        roll_sq += roll * roll;
    }
    m.duration = robot.time() - t0;
    (m.rest_segments, m.touchdowns) = (rests.segments, rests.touchdowns);
    if !m.fell {
        let mut worst = ReturnMetrics::default();
        let mut first = None;
        // Through the return (a set-down, else a blend), however long the program's is, and
        // AFTER_RETURN of stand after it.
        let mut end = robot.time() + RETURN_LIMIT;
        let mut returned = false;
        while robot.time() < end {
            robot.step();
            step += 1;
            let s = robot.snapshot();
            if s.fault.is_some() {
                m.fell = true;
                break;
            }
            if !returned && s.gesture.is_none() {
                returned = true;
                end = s.t + AFTER_RETURN;
            }
            let judged = stand.judge(&s);
            first.get_or_insert(judged);
            worst = worst.max(judged);
            if let Some(points) = trace.as_deref_mut()
                && step.is_multiple_of(steps_per_state)
            {
                points.push(trace_point(&s, t0, leg));
            }
        }
        if !m.fell {
            (m.ret, m.ret_start) = (Some(worst), first);
        }
    }
    if n > 0 {
        m.on_target = config.measures_target.then(|| on_target as f64 / n as f64);
        let n = n as f64;
        m.lift_success = successes as f64 / n;
        m.mean_height /= n;
        m.height_mae /= n;
        m.mean_contacts /= n;
        m.paw_force /= n;
        m.paw_height /= n;
        m.roll_rms_deg = (roll_sq / n).sqrt().to_degrees();
    }
    if m.fell {
        // States after a fall count as failures.
        let expected = ((active_end - t0 - LIFT_GRACE) / 0.02).max(1.0);
        m.lift_success = successes as f64 / expected;
    }
    Ok(m)
}

/// Run every episode and summarise.
pub fn evaluate(
    library: Arc<dyn GestureLibrary>,
    config: &EvalConfig,
) -> Result<(EvalReport, Vec<EpisodeMetrics>), String> {
    if config.episodes == 0 || config.seconds.is_nan() || config.seconds <= LIFT_GRACE {
        return Err(format!("need at least one episode and more than {LIFT_GRACE} s"));
    }
    if !library.available().contains(&config.gesture) {
        return Err(format!("no policy for {} is loaded", config.gesture));
    }
    let mut episodes = Vec::with_capacity(config.episodes);
    for i in 0..config.episodes {
        episodes.push(episode(library.clone(), config, episode_seed(config.seed, i))?);
    }
    let n = episodes.len() as f64;
    let mean = |f: fn(&EpisodeMetrics) -> f64| episodes.iter().map(f).sum::<f64>() / n;
    let lifts: Vec<f64> = episodes.iter().filter_map(|e| e.first_lift).collect();
    let raises: Vec<f64> = episodes.iter().filter_map(|e| e.first_raise).collect();
    let mean_of = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let mean_height = mean(|e| e.mean_height);
    let rest_segments = episodes.iter().map(|e| e.rest_segments).sum::<usize>();
    let returns: Vec<ReturnMetrics> = episodes.iter().filter_map(|e| e.ret).collect();
    let fallen_episodes: Vec<usize> = episodes.iter().enumerate().filter(|(_, e)| e.fell).map(|(i, _)| i).collect();
    let starts: Vec<ReturnMetrics> = episodes.iter().filter_map(|e| e.ret_start).collect();
    let report = EvalReport {
        gesture: config.gesture.to_string(),
        episodes: episodes.len(),
        seconds: config.seconds,
        seed: config.seed,
        randomised_physics: config.randomise_physics && !config.perturb.any(),
        perturbed: config.perturb.names(),
        lift_success: mean(|e| e.lift_success),
        lift_success_min: episodes.iter().map(|e| e.lift_success).fold(f64::INFINITY, f64::min),
        mean_height,
        target_height: config.target_height,
        height_error: (mean_height - config.target_height).abs(),
        height_mae: mean(|e| e.height_mae),
        mean_contacts: mean(|e| e.mean_contacts),
        paw_force: mean(|e| e.paw_force),
        paw_height: mean(|e| e.paw_height),
        roll_rms_deg: mean(|e| e.roll_rms_deg),
        first_lift_mean: mean_of(&lifts),
        first_lift_max: lifts.iter().copied().reduce(f64::max),
        first_raise_mean: mean_of(&raises),
        first_raise_max: raises.iter().copied().reduce(f64::max),
        on_target: config.measures_target.then(|| mean(|e| e.on_target.unwrap_or(0.0))),
        rest_segments,
        touchdown_success: (config.rest_policy.is_some() && rest_segments > 0)
            .then(|| episodes.iter().map(|e| e.touchdowns).sum::<usize>() as f64 / rest_segments as f64),
        falls: fallen_episodes.len(),
        fallen_episodes,
        episode_duration: mean(|e| e.duration),
        smooth_returns: returns.iter().filter(|r| r.smooth()).count(),
        rough_returns: episodes
            .iter()
            .enumerate()
            .filter(|(_, e)| e.ret.is_some_and(|r| !r.smooth()))
            .map(|(i, _)| i)
            .collect(),
        returns: returns.len(),
        return_worst: returns.iter().copied().reduce(ReturnMetrics::max),
        return_mean: ReturnMetrics::mean(&returns),
        return_start_mean: ReturnMetrics::mean(&starts),
    };
    Ok((report, episodes))
}

/// The report as a table for people.
pub fn table(r: &EvalReport) -> String {
    let opt = |x: Option<f64>| x.map_or("never".to_owned(), |v| format!("{v:.2} s"));
    format!(
        "gesture {g}: {n} episodes of {s} s active, seed {seed}{phys}\n\
         | metric | value |\n|---|---|\n\
         | lift success | {ls:.1} % (worst episode {lmin:.1} %) |\n\
         | base height | {h:.3} m (target {t:.3} m, error {e:.3} m, MAE {mae:.3} m) |\n\
         | feet in contact | {c:.2} / 4 |\n\
         | lifted foot force | {fl:.1} N |\n\
         | lifted foot height | {flh:.3} m |\n\
         | roll RMS | {roll:.1}° |\n\
         | paw unloaded (< 5 N) after | mean {fm}, slowest {fx} |\n\
         | paw raised 3 cm after | mean {rm}, slowest {rx} |\n\
         | lifted foot within 3 cm of its target | {target} |\n\
         | rests with a touchdown (paw > {TOUCHDOWN_FORCE} N for ≥ {TOUCHDOWN_TIME} s) | {touchdown} |\n\
         | falls | {falls} |\n\
         | episode duration | {d:.1} s |\n\
         | return to the stand | {ret} |",
        g = r.gesture,
        n = r.episodes,
        s = r.seconds,
        seed = r.seed,
        phys = if !r.perturbed.is_empty() {
            format!(", perturbed as a real robot differs ({})", r.perturbed.join(", "))
        } else if r.randomised_physics {
            ", trunk mass and friction randomised".to_owned()
        } else {
            String::new()
        },
        ls = 100.0 * r.lift_success,
        lmin = 100.0 * r.lift_success_min,
        h = r.mean_height,
        t = r.target_height,
        e = r.height_error,
        mae = r.height_mae,
        c = r.mean_contacts,
        fl = r.paw_force,
        flh = r.paw_height,
        roll = r.roll_rms_deg,
        fm = opt(r.first_lift_mean),
        fx = opt(r.first_lift_max),
        rm = opt(r.first_raise_mean),
        rx = opt(r.first_raise_max),
        target = r.on_target.map_or("no target".to_owned(), |x| format!("{:.1} % of states", 100.0 * x)),
        touchdown = touchdown_cell(r),
        falls = falls_cell(r),
        d = r.episode_duration,
        ret = return_cell(r),
    )
}

/// The falls row: how many, and which episodes.
fn falls_cell(r: &EvalReport) -> String {
    if r.fallen_episodes.is_empty() {
        return r.falls.to_string();
    }
    let which: Vec<String> = r.fallen_episodes.iter().map(usize::to_string).collect();
    let noun = if which.len() == 1 { "episode" } else { "episodes" };
    format!("{} ({noun} {})", r.falls, which.join(", "))
}

/// The touchdown row: the share of rests in which the paw took load, of how many.
fn touchdown_cell(r: &EvalReport) -> String {
    match r.touchdown_success {
        Some(x) => format!("{:.1} % of {} rests", 100.0 * x, r.rest_segments),
        None => "no rest phase".to_owned(),
    }
}

/// The return row: how many returns were smooth, and the mean and worst figures.
fn return_cell(r: &EvalReport) -> String {
    let (Some(mean), Some(worst), Some(start)) = (r.return_mean, r.return_worst, r.return_start_mean) else {
        return "no episode came back".to_owned();
    };
    let pair = |a: f64, b: f64, unit: &str| format!("{a:.1}{unit} mean, {b:.1}{unit} worst");
    format!(
        "{} / {} smooth (roll and pitch within {RETURN_TILT_DEG}° of the stand, no foot above \
         {RETURN_LOAD_RATIO}× the stand's load per foot); roll off by {}; pitch {}; peak foot load {} \
         (over the foot's own stand load {}); at the return's start, mean: roll {:.1}°, pitch {:.1}°, \
         load {:.2}×",
        r.smooth_returns,
        r.returns,
        pair(mean.roll_dev_deg, worst.roll_dev_deg, "°"),
        pair(mean.pitch_dev_deg, worst.pitch_dev_deg, "°"),
        pair(mean.load_ratio, worst.load_ratio, "×"),
        pair(mean.own_load_ratio, worst.own_load_ratio, "×"),
        start.roll_dev_deg,
        start.pitch_dev_deg,
        start.load_ratio,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(roll_deg: f64, pitch_deg: f64, foot_force: [f64; 4]) -> pawlink_robot::RobotSnapshot {
        let mut s = pawlink_robot::RobotSnapshot { foot_force, ..Default::default() };
        s.base.rpy = [roll_deg.to_radians(), pitch_deg.to_radians(), 0.0];
        s
    }

    #[test]
    fn a_return_is_judged_against_the_stand_it_started_from() {
        let mut stand = StandReference::default();
        stand.add(&state(1.0, -2.0, [30.0, 30.0, 40.0, 40.0]));
        stand.add(&state(1.0, -2.0, [30.0, 30.0, 40.0, 40.0]));
        // 140 N on four feet: 35 N a foot.
        let calm = stand.judge(&state(2.5, -0.5, [44.0, 20.0, 40.0, 51.0]));
        assert!((calm.roll_dev_deg - 1.5).abs() < 1e-9 && (calm.pitch_dev_deg - 1.5).abs() < 1e-9);
        assert!((calm.load_ratio - 51.0 / 35.0).abs() < 1e-9);
        assert!((calm.own_load_ratio - 44.0 / 30.0).abs() < 1e-9, "44 N on a 30 N foot");
        assert!(calm.smooth());
        let swung = stand.judge(&state(-9.0, -2.0, [30.0, 30.0, 40.0, 40.0]));
        assert!((swung.roll_dev_deg - 10.0).abs() < 1e-9 && !swung.smooth());
        let spike = stand.judge(&state(1.0, -2.0, [30.0, 30.0, 55.0, 40.0]));
        assert!(spike.load_ratio > RETURN_LOAD_RATIO && !spike.smooth(), "55 N against 35 N a foot");
        let worst = calm.max(swung).max(spike);
        assert_eq!(
            (worst.roll_dev_deg, worst.pitch_dev_deg, worst.load_ratio),
            (swung.roll_dev_deg, calm.pitch_dev_deg, spike.load_ratio),
            "each figure's worst"
        );
        let mean = ReturnMetrics::mean(&[calm, spike]).unwrap();
        assert!((mean.load_ratio - (51.0 + 55.0) / 70.0).abs() < 1e-9);
        assert!(ReturnMetrics::mean(&[]).is_none());
    }
}
