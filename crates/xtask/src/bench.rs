//! `cargo xtask bench`: run pawlink-bench (release build) and rewrite BENCHMARKS.md with its
//! rows, the machine, the command and the date.

use std::path::Path;

use crate::shell::{capture, run};

const VENV: &str = ".cache/bench-venv";

/// A Python with the `mujoco` package the PD-loop comparison needs.
fn python(root: &Path) -> Result<String, String> {
    let python = format!("{VENV}/bin/python");
    if !root.join(&python).exists() {
        run(root, "python3", &["-m", "venv", VENV])?;
    }
    let (_, ok) = capture(root, &python, &["-c", "import mujoco, numpy"])?;
    if !ok {
        run(root, &python, &["-m", "pip", "install", "--quiet", "--no-cache-dir", "mujoco==3.17.0"])?;
    }
    Ok(python)
}

fn first_line_with(text: &str, prefix: &str) -> Option<String> {
    text.lines().find_map(|l| l.strip_prefix(prefix).map(|v| v.trim().to_owned()))
}

/// What machine this is, in one line.
fn machine() -> String {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = first_line_with(&cpuinfo, "model name").map(|m| m.trim_start_matches(':').trim().to_owned());
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0);
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let memory = first_line_with(&meminfo, "MemTotal:")
        .and_then(|m| m.trim_end_matches("kB").trim().parse::<f64>().ok())
        .map(|kb| format!("{:.0} GiB", kb / 1024.0 / 1024.0))
        .unwrap_or_default();
    format!("{}, {cores} cores, {memory}", model.unwrap_or_else(|| "unknown CPU".into()))
}

/// Run the benchmarks and rewrite BENCHMARKS.md.
pub fn bench(root: &Path) -> Result<(), String> {
    crate::setup::setup(root, crate::setup::Scope::Tests)?;
    let python = python(root)?;
    run(root, "cargo", &["build", "--release", "-p", "pawlink", "-p", "pawlink-bench"])?;
    let (mut rows, ok) =
        capture(root, "target/release/pawlink-bench", &["--pawlink", "target/release/pawlink", "--python", &python])?;
    if !ok {
        return Err("pawlink-bench failed".into());
    }
    let nod = format!("{}/nod.y4m", crate::head_media::HEAD_MEDIA);
    let (browser_rows, ok) = capture(
        root,
        "node",
        &["crates/bench/browser_gestures.mjs", "target/release/pawlink", crate::setup::PALM_CAMERA, &nod, "20"],
    )?;
    if !ok {
        return Err("the browser gesture benchmark failed".into());
    }
    rows.push_str(&browser_rows);
    let (viewer_rows, ok) = capture(
        root,
        "node",
        &["crates/bench/browser_viewer.mjs", "target/release/pawlink", "static/viz/pawlink_viz_bg.wasm", "10"],
    )?;
    if !ok {
        return Err("the browser viewer benchmark failed".into());
    }
    rows.push_str(&viewer_rows);
    // The full soak: 1 operator and 50 viewers for 10 minutes (CI runs 30 s of it).
    run(root, "cargo", &["build", "--release", "-p", "pawlink-bench", "--bin", "pawlink-soak"])?;
    let (soak_rows, ok) = capture(
        root,
        "target/release/pawlink-soak",
        &["--pawlink", "target/release/pawlink", "--minutes", "10", "--viewers", "50"],
    )?;
    if !ok {
        return Err("the soak failed a bound".into());
    }
    rows.push_str(&soak_rows);
    let training = crate::train::python(root)?
        .args(["-m", "pawlink_train.throughput"])
        .output()
        .map_err(|e| format!("cannot run the training benchmark: {e}"))?;
    if !training.status.success() {
        return Err("the training throughput benchmark failed".into());
    }
    rows.push_str(&String::from_utf8_lossy(&training.stdout));
    let date = capture(root, "date", &["-u", "+%Y-%m-%d %H:%M UTC"])?.0.trim().to_owned();
    let machine = machine();
    let table: String = rows
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| format!("{l} {machine} | `cargo xtask bench` | {date} |\n"))
        .collect();
    let document = format!(
        "# Benchmarks\n\n\
         Measured by `cargo xtask bench` (release build; `crates/bench/` holds the measurements). Figures are\n\
         from one run on a shared, possibly loaded machine: compare runs on the same machine only.\n\n\
         | benchmark | figure | notes | machine | command | date |\n|---|---|---|---|---|---|\n{table}"
    );
    std::fs::write(root.join("BENCHMARKS.md"), document).map_err(|e| format!("cannot write BENCHMARKS.md: {e}"))?;
    print!("{table}");
    println!("wrote BENCHMARKS.md");
    Ok(())
}
