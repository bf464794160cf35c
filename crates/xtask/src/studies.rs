//! The policy studies of `policies/RESULTS.md`, one command each:
//!
//! - `cargo xtask ablation`: G1 trained with the curriculum (stage 1 → 2) and directly (stage 2
//!   from a random policy), same seed and stage-2 budget;
//! - `cargo xtask seeds [N]`: stage 2 from the same stage-1 policy with seeds 1…N (default 5)
//!   at a smaller budget (0.4 M steps).
//!
//! Each trains what is missing (runs resume from their checkpoints; finished stages are
//! skipped, so a second run only re-measures), exports every policy to ONNX, measures it on the
//! deployed path (`pawlink eval`), draws the figures into `policies/results/` and prints the
//! tables.

use std::path::Path;

use crate::shell::{capture, run};
use crate::train::module;

/// Environment steps of each seed-study run.
const SEED_BUDGET: &str = "400000";

fn train(root: &Path, args: &[&str]) -> Result<(), String> {
    module(root, "train", &args.iter().map(|a| a.to_string()).collect::<Vec<_>>())
}

/// Export `checkpoint` as G1 into `dir` and measure it: `pawlink eval`'s JSON report.
fn export_and_eval(
    root: &Path,
    checkpoint: &str,
    dir: &str,
    episodes: &str,
    seconds: &str,
) -> Result<serde_json::Value, String> {
    let _ = std::fs::remove_dir_all(root.join(dir));
    let args = ["--checkpoint", checkpoint, "--gesture", "G1", "--out", dir];
    module(root, "export", &args.map(str::to_owned))?;
    let (out, ok) = capture(
        root,
        "target/release/pawlink",
        &[
            "eval",
            "--gesture",
            "G1",
            "--episodes",
            episodes,
            "--seconds",
            seconds,
            "--seed",
            "1",
            "--policies",
            dir,
            "--json",
        ],
    )?;
    if !ok {
        return Err(format!("pawlink eval failed for {checkpoint}"));
    }
    let line = out.lines().rev().find(|l| l.starts_with('{')).ok_or("pawlink eval printed no report")?;
    serde_json::from_str(line).map_err(|e| format!("pawlink eval's report: {e}"))
}

fn number(report: &serde_json::Value, key: &str) -> f64 {
    report[key].as_f64().unwrap_or(f64::NAN)
}

/// `cargo xtask ablation`.
pub fn ablation(root: &Path) -> Result<(), String> {
    run(root, "cargo", &["build", "--release", "-p", "pawlink"])?;
    train(root, &["--stage", "all", "--until", "2", "--run-dir", "policies/runs/g1", "--seed", "1"])?;
    train(root, &["--stage", "2", "--from-scratch", "--run-dir", "policies/runs/ablation_direct", "--seed", "1"])?;
    let direct = export_and_eval(
        root,
        "policies/runs/ablation_direct/stage2/final.pt",
        "target/studies/ablation/direct",
        "100",
        "30",
    )?;
    let curriculum =
        export_and_eval(root, "policies/runs/g1/stage2/final.pt", "target/studies/ablation/curriculum", "100", "30")?;
    let compare = [
        "--curriculum",
        "policies/runs/g1",
        "--direct",
        "policies/runs/ablation_direct",
        "--png",
        "policies/results/ablation_curves.png",
    ];
    module(root, "compare", &compare.map(str::to_owned))?;
    println!("\n| metric (100 episodes × 30 s, deployed) | direct | curriculum |\n|---|---|---|");
    let row = |name: &str, f: &dyn Fn(&serde_json::Value) -> String| {
        println!("| {name} | {} | {} |", f(&direct), f(&curriculum));
    };
    row("episode duration", &|r| format!("{:.1} s", number(r, "episode_duration")));
    row("average ground contacts", &|r| format!("{:.2} / 4", number(r, "mean_contacts")));
    row("height MAE", &|r| format!("{:.3} m", number(r, "height_mae")));
    row("roll RMS", &|r| format!("{:.1}°", number(r, "roll_rms_deg")));
    row("lift success", &|r| format!("{:.1} %", 100.0 * number(r, "lift_success")));
    row("falls", &|r| format!("{} / 100", r["falls"]));
    Ok(())
}

/// `cargo xtask seeds [N]`.
pub fn seeds(root: &Path, args: &[String]) -> Result<(), String> {
    let count: u32 = match args.first() {
        Some(n) => n.parse().ok().filter(|n| *n > 0).ok_or(format!("seeds: {n} is not a number of seeds"))?,
        None => 5,
    };
    run(root, "cargo", &["build", "--release", "-p", "pawlink"])?;
    train(root, &["--stage", "all", "--until", "1", "--run-dir", "policies/runs/g1", "--seed", "1"])?;
    let mut rows = Vec::new();
    for k in 1..=count {
        let (run_dir, seed) = (format!("policies/runs/seeds/s{k}"), k.to_string());
        train(
            root,
            &[
                "--stage",
                "2",
                "--run-dir",
                &run_dir,
                "--init-from",
                "policies/runs/g1/stage1/final.pt",
                "--seed",
                &seed,
                "--budget-steps",
                SEED_BUDGET,
            ],
        )?;
        let report = export_and_eval(
            root,
            &format!("{run_dir}/stage2/final.pt"),
            &format!("target/studies/seeds/s{k}"),
            "20",
            "10",
        )?;
        rows.push(format!(
            "| {k} | {:.1} % / {} / {:.3} m / {:.3} m |",
            100.0 * number(&report, "lift_success"),
            report["falls"],
            number(&report, "height_error"),
            number(&report, "paw_height")
        ));
    }
    let plot = ["--runs", "policies/runs/seeds", "--stage", "2", "--png", "policies/results/seeds.png"];
    module(root, "seeds", &plot.map(str::to_owned))?;
    println!("\n| seed | deployed: lift success / falls / height error / paw height (20 × 10 s) |\n|---|---|");
    for row in rows {
        println!("{row}");
    }
    Ok(())
}
