//! The Python side of the policies (`policies/train`): a virtual environment with PyTorch,
//! MuJoCo and rsl_rl, cached under `~/.cache/pawlink` (keyed by the requirements file, so
//! that CI runs and later sessions reuse the ≈ 5 GB install), and the commands that use it.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::shell::{fingerprint, machine_cache, run};

/// The requirements file, relative to the repository root.
const REQUIREMENTS: &str = "policies/train/requirements.txt";

/// The cached training environment, created when missing.
pub fn venv(root: &Path) -> Result<PathBuf, String> {
    let requirements = std::fs::read_to_string(root.join(REQUIREMENTS)).map_err(|e| format!("{REQUIREMENTS}: {e}"))?;
    let dir = machine_cache(&format!("train-venv-{}", &fingerprint(&requirements)[..12]))?;
    let ready = dir.join("pawlink-ready");
    if ready.exists() {
        return Ok(dir);
    }
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.parent().expect("a parent")).map_err(|e| e.to_string())?;
    run(root, "python3", &["-m", "venv", &dir.to_string_lossy()])?;
    let pip = dir.join("bin/pip");
    run(root, &pip.to_string_lossy(), &["install", "--quiet", "--no-cache-dir", "--requirement", REQUIREMENTS])?;
    std::fs::write(&ready, requirements).map_err(|e| e.to_string())?;
    Ok(dir)
}

/// `python ARGS…` of the training environment, with `policies/train` importable and one torch
/// thread (more threads are slower on a small, busy machine).
pub fn python(root: &Path) -> Result<Command, String> {
    let venv = venv(root)?;
    let mut command = Command::new(venv.join("bin/python"));
    command
        .current_dir(root)
        .env("PYTHONPATH", root.join("policies/train"))
        .env("OMP_NUM_THREADS", "1")
        .env("MPLBACKEND", "Agg");
    Ok(command)
}

/// Run a module of `pawlink_train` with `args`.
pub fn module(root: &Path, name: &str, args: &[String]) -> Result<(), String> {
    let mut command = python(root)?;
    command.arg("-m").arg(format!("pawlink_train.{name}")).args(args);
    println!("$ python -m pawlink_train.{name} {}", args.join(" "));
    let status = command.status().map_err(|e| format!("cannot run the training python: {e}"))?;
    if status.success() { Ok(()) } else { Err(format!("pawlink_train.{name} failed ({status})")) }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_fingerprint_follows_the_requirements() {
        assert_eq!(super::fingerprint("torch==1"), super::fingerprint("torch==1"));
        assert_ne!(super::fingerprint("torch==1"), super::fingerprint("torch==2"));
    }
}
