//! Running commands: echo them, fail with a clear message.

use std::path::Path;
use std::process::{Command, Stdio};

/// Run `program args…` in `dir`, inheriting the terminal; an error names the command.
pub fn run(dir: &Path, program: &str, args: &[&str]) -> Result<(), String> {
    println!("$ {program} {}", args.join(" "));
    let status =
        Command::new(program).args(args).current_dir(dir).status().map_err(|e| format!("cannot run {program}: {e}"))?;
    if status.success() { Ok(()) } else { Err(format!("`{program} {}` failed ({status})", args.join(" "))) }
}

/// Run a command and return its standard output and whether it succeeded, its standard error
/// passed through.
pub fn capture(dir: &Path, program: &str, args: &[&str]) -> Result<(String, bool), String> {
    println!("$ {program} {}", args.join(" "));
    let output = Command::new(program)
        .args(args)
        .current_dir(dir)
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run {program}: {e}"))?;
    Ok((String::from_utf8_lossy(&output.stdout).into_owned(), output.status.success()))
}

/// Whether `program` can be started at all.
pub fn available(program: &str) -> bool {
    Command::new(program).arg("--version").stdout(Stdio::null()).stderr(Stdio::null()).status().is_ok()
}

/// A short, stable hash of a text (FNV-1a), naming cached environments and outputs.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// `~/.cache/pawlink/NAME`: what set-up keeps once per machine, across checkouts and CI runs.
pub fn machine_cache(name: &str) -> Result<std::path::PathBuf, String> {
    let home = std::env::var_os("HOME").map(std::path::PathBuf::from).ok_or("HOME is not set")?;
    Ok(home.join(".cache/pawlink").join(name))
}
