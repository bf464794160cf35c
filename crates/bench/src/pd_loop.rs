//! The same Go1 PD loop (hold the stand pose, Kp 100, Kd 3, 2 ms steps) in Rust through
//! `mujoco-rs` and in Python through the `mujoco` package, on the same MJCF.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use pawlink_robot::NUM_JOINTS;
use pawlink_robot::behaviour::{KD, KP, stand_pose};
use pawlink_sim::{Physics, PhysicsParams};

use crate::Row;

/// Steps per run; the best of three runs counts.
pub const STEPS: usize = 20_000;

fn rust_steps_per_second() -> Result<f64, String> {
    let target = stand_pose();
    let mut best: f64 = 0.0;
    for _ in 0..3 {
        let mut physics = Physics::new(PhysicsParams::default()).map_err(|e| e.to_string())?;
        physics.place(0.31, &target);
        let start = Instant::now();
        for _ in 0..STEPS {
            let (q, dq) = (physics.joint_positions(), physics.joint_velocities());
            let tau: [f64; NUM_JOINTS] = std::array::from_fn(|i| KP * (target[i] - q[i]) - KD * dq[i]);
            physics.step(&tau);
        }
        best = best.max(STEPS as f64 / start.elapsed().as_secs_f64());
    }
    Ok(best)
}

fn python_steps_per_second(python: &Path) -> Result<f64, String> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let target: Vec<String> = stand_pose().iter().map(f64::to_string).collect();
    let output = Command::new(python)
        .arg(format!("{root}/crates/bench/pd_loop.py"))
        .arg(format!("{root}/{}", pawlink_robot::MJCF_PATH))
        .arg(STEPS.to_string())
        .arg(target.join(","))
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !output.status.success() {
        return Err(format!("pd_loop.py failed: {}", String::from_utf8_lossy(&output.stderr)));
    }
    String::from_utf8_lossy(&output.stdout).trim().parse().map_err(|e| format!("pd_loop.py printed no number: {e}"))
}

/// Measure both and their ratio.
pub fn measure(python: &Path) -> Result<Vec<Row>, String> {
    let rust = rust_steps_per_second()?;
    let py = python_steps_per_second(python)?;
    Ok(vec![
        Row {
            name: "Go1 PD loop, Rust (mujoco-rs)".into(),
            figure: format!("{rust:.0} steps/s ({:.0}× real time)", rust * 0.002),
            notes: format!("hold the stand pose, Kp {KP}, Kd {KD}; best of 3 × {STEPS} steps"),
        },
        Row {
            name: "Go1 PD loop, Python (mujoco 3.17.0)".into(),
            figure: format!("{py:.0} steps/s ({:.0}× real time)", py * 0.002),
            notes: "the same loop and MJCF in crates/bench/pd_loop.py; best of 3".into(),
        },
        Row { name: "Go1 PD loop, Rust / Python".into(), figure: format!("{:.2}×", rust / py), notes: String::new() },
    ])
}
