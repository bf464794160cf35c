//! Policy inference in Rust (ONNX Runtime through `ort`) per observation, and a whole control
//! period (observation + inference + post-processing), on observations from a real rollout of
//! the shipped G1 policy in the simulation.

use std::time::Instant;

use pawlink_policies::library::shipped_models_dir;
use pawlink_policies::{Policy, RobotSpec};
use pawlink_robot::{Gesture, GestureTiming, JointSensors, RobotCommand};
use pawlink_sim::{PhysicsParams, SimulatedGo1};

use crate::Row;

const SAMPLES: usize = 20_000;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Sensors along a G1 run, to feed the timing loops with realistic inputs.
fn recorded_sensors() -> Result<Vec<JointSensors>, String> {
    let robot_spec = RobotSpec::go1(Some(pawlink_sim::GO1_MJCF));
    let library =
        pawlink_policies::PolicyLibrary::load_dir(&shipped_models_dir(), &robot_spec).map_err(|e| e.to_string())?;
    let mut robot = SimulatedGo1::new(PhysicsParams::default())
        .map_err(|e| e.to_string())?
        .with_gestures(std::sync::Arc::new(library), GestureTiming::default());
    robot.place_standing(0.31, &pawlink_robot::poses::stand_pose());
    robot.apply(RobotCommand::BalanceStand);
    let mut out = Vec::new();
    for step in 0..3_000u32 {
        if step == 500 {
            robot.apply(RobotCommand::Gesture(Gesture::G1));
        }
        robot.step();
        if step.is_multiple_of(10) {
            out.push(robot.physics().joint_sensors());
        }
    }
    Ok(out)
}

/// p50 / p99 of inference alone and of a whole control period.
pub fn measure() -> Result<Vec<Row>, String> {
    let path = shipped_models_dir().join("g1.json");
    let mut policy = Policy::load(&path, &RobotSpec::go1(None)).map_err(|e| e.to_string())?;
    let sensors = recorded_sensors()?;
    let mut filter = policy.filter(sensors[0].q);
    let observations: Vec<Vec<f32>> = sensors.iter().map(|s| policy.observe(s, &filter)).collect();
    let mut infer = Vec::with_capacity(SAMPLES);
    let mut period = Vec::with_capacity(SAMPLES);
    for i in 0..SAMPLES {
        let obs = &observations[i % observations.len()];
        let start = Instant::now();
        let out = policy.infer(obs).map_err(|e| e.to_string())?;
        infer.push(start.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box(out);
        let s = &sensors[i % sensors.len()];
        let start = Instant::now();
        let targets = policy.act(s, &mut filter)?;
        period.push(start.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box(targets);
    }
    infer.sort_by(f64::total_cmp);
    period.sort_by(f64::total_cmp);
    let notes = format!(
        "shipped G1 policy (49 → 256 → 128 → 64 → 12, ELU), ONNX Runtime 1.32 on one CPU thread, {SAMPLES} observations from a simulated G1 run; the paper measured 26.97 ms mean on the Go1's computer"
    );
    Ok(vec![
        Row {
            name: "policy inference per observation (p50 / p99)".into(),
            figure: format!("{:.1} µs / {:.1} µs", percentile(&infer, 0.5), percentile(&infer, 0.99)),
            notes: notes.clone(),
        },
        Row {
            name: "policy control period: observation + inference + post-processing (p50 / p99)".into(),
            figure: format!("{:.1} µs / {:.1} µs", percentile(&period, 0.5), percentile(&period, 0.99)),
            notes,
        },
    ])
}
