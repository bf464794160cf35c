//! pawlink's project automation:
//!
//! - `cargo xtask demo [ARGS…]`: set up, build the release server, and run it (simulated Go1,
//!   page on http://127.0.0.1:8080); ARGS go to `pawlink serve`;
//! - `cargo xtask test`: set up and run every test;
//! - `cargo xtask bench`: run the benchmarks and rewrite BENCHMARKS.md;
//! - `cargo xtask setup [--tests]`: only the set-up;
//! - `cargo xtask gen-models`: render the MJCF and URDF from the robot description;
//! - `cargo xtask gesture-report`: the hand rules' accuracy on ../shared/data, into
//!   docs/gesture-accuracy.md; `cargo xtask fit-fingers [--cv]` refits the digit networks of
//!   those rules;
//! - `cargo xtask train [ARGS…]`: train policies (`python -m pawlink_train.train ARGS`) in the
//!   cached training environment; `cargo xtask export-policy [ARGS…]` exports one to ONNX;
//! - `cargo xtask ablation`, `cargo xtask seeds [N]`: the curriculum ablation and the seed
//!   study of policies/RESULTS.md, each end to end (train what is missing, export, evaluate,
//!   plot, print the table).

mod bench;
mod fit_fingers;
mod gesture_report;
mod gesture_sessions;
mod head_media;
mod mlp_fit;
mod models;
mod setup;
mod shell;
mod studies;
mod test;
mod train;
mod web_assets;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("xtask lives in the repository's crates/")
}

fn demo(root: &Path, args: &[String]) -> Result<(), String> {
    setup::setup(root, setup::Scope::Runtime)?;
    shell::run(root, "cargo", &["build", "--release", "-p", "pawlink"])?;
    let mut serve = vec!["serve".to_owned()];
    serve.extend_from_slice(args);
    let serve: Vec<&str> = serve.iter().map(String::as_str).collect();
    shell::run(root, &root.join("target/release/pawlink").to_string_lossy(), &serve)
}

const USAGE: &str = "usage: cargo xtask <demo [ARGS…] | test | bench | setup [--tests] | gen-models | gesture-report [--why] | fit-fingers [--cv] | train [ARGS…] | export-policy [ARGS…] | ablation | seeds [N]>";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = repo_root();
    let result = match args.first().map(String::as_str) {
        Some("demo") => demo(&root, &args[1..]),
        Some("test") => test::test(&root),
        Some("bench") => bench::bench(&root),
        Some("gesture-report") => gesture_report::report(&root, &args[1..]),
        Some("fit-fingers") => fit_fingers::fit(&root, &args[1..]),
        Some("setup") => {
            let scope = if args.iter().any(|a| a == "--tests") { setup::Scope::Tests } else { setup::Scope::Runtime };
            setup::setup(&root, scope)
        }
        Some("gen-models") => models::write_all(&root).map_err(|e| e.to_string()),
        Some("train") => train::module(&root, "train", &args[1..]),
        Some("export-policy") => train::module(&root, "export", &args[1..]),
        Some("ablation") => studies::ablation(&root),
        Some("seeds") => studies::seeds(&root, &args[1..]),
        _ => Err(USAGE.to_owned()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}
