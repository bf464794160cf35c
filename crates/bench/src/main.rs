//! `pawlink-bench`: measures the project and prints one Markdown table row per figure
//! (`| benchmark | figure | notes |`). `cargo xtask bench` runs it and rewrites BENCHMARKS.md.
//!
//! Usage: `pawlink-bench --pawlink PATH --python PATH [--only NAME] [--fleet-dogs N]` (`--only`:
//! the benchmarks whose name contains NAME, e.g. `gesture`; `--fleet-dogs`: the fleet's size, 20).

mod ack;
mod client;
mod fanout;
mod fleet;
mod gestures;
mod go1_link;
mod latency;
mod pd_loop;
mod policy;
mod sim_speed;

use std::path::PathBuf;
use std::process::ExitCode;

/// How many simulated dogs the fleet benchmark runs (the 20).
const FLEET_DOGS: usize = 20;

/// One measured figure.
pub struct Row {
    /// What was measured.
    pub name: String,
    /// The figure with its unit.
    pub figure: String,
    /// How (conditions, sample size).
    pub notes: String,
}

/// One benchmark: its rows, or why it failed.
type Measurement<'a> = dyn Fn() -> Result<Vec<Row>, String> + 'a;

fn arg(args: &[String], name: &str) -> Option<PathBuf> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(PathBuf::from)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (Some(pawlink), Some(python)) = (arg(&args, "--pawlink"), arg(&args, "--python")) else {
        eprintln!("usage: pawlink-bench --pawlink PATH --python PATH [--only NAME]");
        return ExitCode::FAILURE;
    };
    let fleet_dogs = arg(&args, "--fleet-dogs").and_then(|n| n.to_string_lossy().parse().ok()).unwrap_or(FLEET_DOGS);
    let runtime = tokio::runtime::Runtime::new().expect("a tokio runtime");
    let mut rows = Vec::new();
    let steps: [(&str, Box<Measurement<'_>>); 9] = [
        ("simulation speed", Box::new(|| runtime.block_on(sim_speed::measure()))),
        ("command latency", Box::new(|| runtime.block_on(latency::measure()))),
        ("ack round trip", Box::new(|| runtime.block_on(ack::measure()))),
        ("state fan-out", Box::new(|| runtime.block_on(fanout::measure(&pawlink)))),
        ("PD loop", Box::new(|| pd_loop::measure(&python))),
        ("Go1 link", Box::new(go1_link::measure)),
        ("gesture rules", Box::new(gestures::measure)),
        ("policy inference", Box::new(policy::measure)),
        ("fleet", Box::new(|| runtime.block_on(fleet::measure(&pawlink, fleet_dogs)))),
    ];
    let only = arg(&args, "--only").map(|p| p.to_string_lossy().into_owned());
    for (what, step) in steps {
        if only.as_deref().is_some_and(|name| !what.contains(name)) {
            continue;
        }
        eprintln!("bench: {what}…");
        match step() {
            Ok(more) => rows.extend(more),
            Err(e) => {
                eprintln!("bench: {what} failed: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    for row in rows {
        println!("| {} | {} | {} |", row.name, row.figure, row.notes);
    }
    ExitCode::SUCCESS
}
