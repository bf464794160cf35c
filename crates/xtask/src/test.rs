//! `cargo xtask test`: set up, then every check the project has: formatting, lints, the Rust
//! tests, the release binary started with an empty environment, and the browser tests in
//! headless Chromium. Ends with one `N passed, N failed` line.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::shell::run;

/// Passed and failed counts.
#[derive(Debug, Default, Clone, Copy)]
struct Tally {
    passed: u64,
    failed: u64,
}

/// Run a test command, passing its output through and counting its results with `count`.
fn run_counted(
    dir: &Path,
    program: &str,
    args: &[&str],
    envs: &[(&str, &str)],
    count: fn(&str, &mut Tally),
) -> Result<Tally, String> {
    println!("$ {program} {}", args.join(" "));
    let mut child = Command::new(program)
        .args(args)
        .envs(envs.iter().copied())
        .current_dir(dir)
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {program}: {e}"))?;
    let mut tally = Tally::default();
    for line in BufReader::new(child.stdout.take().expect("piped")).lines() {
        let line = line.map_err(|e| e.to_string())?;
        println!("{line}");
        count(&line, &mut tally);
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    if !status.success() && tally.failed == 0 {
        tally.failed += 1;
    }
    Ok(tally)
}

/// `test result: ok. 12 passed; 0 failed; …` lines of libtest.
fn count_cargo(line: &str, tally: &mut Tally) {
    let Some(rest) = line.trim().strip_prefix("test result: ") else { return };
    for part in rest.split([';', '.']) {
        let words: Vec<&str> = part.split_whitespace().collect();
        if let [n, what] = words[..]
            && let Ok(n) = n.parse::<u64>()
        {
            match what {
                "passed" => tally.passed += n,
                "failed" => tally.failed += n,
                _ => {}
            }
        }
    }
}

/// `18 passed, 1 failed in 0.52s` summaries of pytest (`-q`).
fn count_pytest(line: &str, tally: &mut Tally) {
    let line = line.trim().trim_matches('=').trim();
    if !line.contains(" in ") || !(line.contains("passed") || line.contains("failed")) {
        return;
    }
    for part in line.split(" in ").next().unwrap_or("").split(',') {
        match part.split_whitespace().collect::<Vec<_>>()[..] {
            [n, "passed"] => tally.passed += n.parse::<u64>().unwrap_or(0),
            [n, "failed" | "error" | "errors"] => tally.failed += n.parse::<u64>().unwrap_or(0),
            _ => {}
        }
    }
}

/// The Python side: unit tests of rewards, observations and the environment; a smoke training
/// of every stage with export; and the Rust runtime loading and running what was exported.
fn policy_pipeline(root: &Path) -> Result<Tally, String> {
    let mut python = crate::train::python(root)?;
    let mut tally = Tally::default();
    let pytest = python.args(["-m", "pytest", "-q", "policies/train/tests"]);
    tally_of(pytest, count_pytest, &mut tally)?;
    let smoke_dir = root.join("target/policy-smoke");
    let mut smoke = crate::train::python(root)?;
    smoke.args(["-m", "pawlink_train.smoke", "--out"]).arg(&smoke_dir);
    let ok = smoke.status().map_err(|e| format!("cannot run the smoke training: {e}"))?.success();
    count_one("smoke training of every stage, ONNX export", ok, &mut tally);
    let binary = root.join("target/release/pawlink");
    let runs = |models: &str| -> Result<bool, String> {
        Ok(Command::new(&binary)
            .args(["eval", "--gesture", "G1", "--episodes", "1", "--seconds", "2", "--json", "--policies"])
            .arg(smoke_dir.join(models))
            .status()
            .map_err(|e| format!("cannot run {}: {e}", binary.display()))?
            .success())
    };
    let loaded = runs("models_stage2")?;
    count_one("the Rust runtime loads and runs the freshly exported policy", ok && loaded, &mut tally);
    let loaded = runs("models_20hz")?;
    count_one("the Rust runtime runs a policy exported for 20 Hz at its period", ok && loaded, &mut tally);
    Ok(tally)
}

fn tally_of(command: &mut Command, count: fn(&str, &mut Tally), tally: &mut Tally) -> Result<(), String> {
    let output = command.stderr(Stdio::inherit()).output().map_err(|e| format!("cannot run {command:?}: {e}"))?;
    let mut mine = Tally::default();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        println!("{line}");
        count(line, &mut mine);
    }
    if !output.status.success() && mine.failed == 0 {
        mine.failed = 1;
    }
    tally.passed += mine.passed;
    tally.failed += mine.failed;
    Ok(())
}

fn count_one(what: &str, ok: bool, tally: &mut Tally) {
    println!("{}: {what}", if ok { "ok" } else { "FAILED" });
    if ok {
        tally.passed += 1;
    } else {
        tally.failed += 1;
    }
}

/// `# pass 3` / `# fail 0` lines of node's test runner.
fn count_node(line: &str, tally: &mut Tally) {
    if let Some(n) = line.strip_prefix("# pass ").and_then(|n| n.trim().parse::<u64>().ok()) {
        tally.passed += n;
    }
    if let Some(n) = line.strip_prefix("# fail ").and_then(|n| n.trim().parse::<u64>().ok()) {
        tally.failed += n;
    }
}

/// Start the release binary with an empty environment and ask it for `/healthz`.
fn release_binary_runs_bare(root: &Path) -> Result<(), String> {
    let binary = root.join("target/release/pawlink");
    println!("$ env -i {} serve --bind 127.0.0.1:0", binary.display());
    let mut child = Command::new(&binary)
        .args(["serve", "--bind", "127.0.0.1:0"])
        .env_clear()
        .current_dir("/")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", binary.display()))?;
    let first = BufReader::new(child.stdout.take().expect("piped")).lines().next();
    let result = (|| {
        let line = first.ok_or("the binary printed nothing")?.map_err(|e| e.to_string())?;
        let addr = line.strip_prefix("pawlink listening on http://").ok_or(format!("unexpected first line: {line}"))?;
        let mut stream = std::net::TcpStream::connect(addr).map_err(|e| e.to_string())?;
        stream.set_read_timeout(Some(Duration::from_secs(10))).map_err(|e| e.to_string())?;
        write!(stream, "GET /healthz HTTP/1.0\r\nHost: {addr}\r\n\r\n").map_err(|e| e.to_string())?;
        let mut answer = String::new();
        stream.read_to_string(&mut answer).map_err(|e| e.to_string())?;
        if answer.contains(" 200 ") && answer.contains(r#""status":"ok""#) {
            println!("release binary answered /healthz with an empty environment");
            Ok(())
        } else {
            Err(format!("unexpected /healthz answer: {answer}"))
        }
    })();
    let _ = child.kill();
    let _ = child.wait();
    result
}

/// `pawlink virtual-go1` on free loopback ports, killed on drop.
struct VirtualGo1Process {
    child: std::process::Child,
    addr: String,
    low: String,
    /// A consumer model's MQTT broker.
    mqtt: Option<String>,
}

impl VirtualGo1Process {
    /// A virtual Go1 in `level` ("high" or "low"), with `extra` arguments (`--model pro`).
    fn start(binary: &Path, level: &str, extra: &[&str]) -> Result<Self, String> {
        let consumer = extra.contains(&"--model");
        let mut child = Command::new(binary)
            // Lying: every browser file starts by standing the dog up.
            .args(["virtual-go1", "--high", "127.0.0.1:0", "--low", "127.0.0.1:0", "--level", level])
            .args(["--start", "lying"])
            .args(if consumer { &["--mqtt", "127.0.0.1:0"][..] } else { &[] })
            .args(extra)
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start the virtual Go1: {e}"))?;
        let mut lines = BufReader::new(child.stdout.take().expect("piped")).lines();
        let mut next_line = || -> Result<String, String> {
            lines.next().ok_or("the virtual Go1 stopped printing")?.map_err(|e| e.to_string())
        };
        let line = next_line()?;
        let mut mqtt = None;
        while consumer && mqtt.is_none() {
            mqtt = next_line()?.split("tcp://").nth(1).map(str::to_owned);
        }
        std::thread::spawn(move || lines.for_each(drop));
        let addr = line
            .strip_prefix("virtual Go1 listening on udp://")
            .and_then(|rest| rest.split_whitespace().next())
            .ok_or(format!("unexpected: {line}"))?
            .to_owned();
        let low = line
            .split("udp://")
            .nth(2)
            .and_then(|rest| rest.split_whitespace().next())
            .ok_or(format!("unexpected: {line}"))?
            .to_owned();
        Ok(VirtualGo1Process { child, addr, low, mqtt })
    }
}

impl Drop for VirtualGo1Process {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Print the free space where the build goes: a full disk fails a run far from its cause.
fn report_free_disk(root: &Path) {
    if let Err(e) = run(root, "df", &["-h", "--output=avail,target", "."]) {
        eprintln!("cannot tell the free disk: {e}");
    }
}

/// Run everything; `Err` when anything failed.
pub fn test(root: &Path) -> Result<(), String> {
    let started = Instant::now();
    report_free_disk(root);
    crate::setup::setup(root, crate::setup::Scope::Tests)?;
    run(root, "cargo", &["fmt", "--all", "--", "--check"])?;
    run(root, "cargo", &["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"])?;
    // The viewer's browser half (wgpu, wasm-bindgen) only compiles for wasm32.
    run(
        root,
        "cargo",
        &["clippy", "-p", "pawlink-viz", "--lib", "--target", "wasm32-unknown-unknown", "--", "-D", "warnings"],
    )?;
    // --no-fail-fast: one failing test binary must not hide the results of the others.
    let mut total = run_counted(root, "cargo", &["test", "--workspace", "--no-fail-fast"], &[], count_cargo)?;
    // What follows uses only release builds. On CI (a fresh clone that nobody develops in), the
    // debug build (≈ 1.5 GB) makes room for them and the ≈ 5 GB training environment.
    if std::env::var_os("CI").is_some() {
        run(root, "cargo", &["clean", "--profile", "dev"])?;
    }
    report_free_disk(root);
    run(root, "cargo", &["build", "--release", "-p", "pawlink"])?;
    let policies = policy_pipeline(root)?;
    total.passed += policies.passed;
    total.failed += policies.failed;
    let bare = release_binary_runs_bare(root);
    total.passed += u64::from(bare.is_ok());
    total.failed += u64::from(bare.is_err());
    if let Err(e) = &bare {
        eprintln!("release binary: {e}");
    }
    // The soak, shortened: 1 operator and 50 viewers for 30 s (the full 10 minutes: BENCHMARKS.md).
    let soak =
        run(root, "cargo", &["build", "--release", "-p", "pawlink-bench", "--bin", "pawlink-soak"]).and_then(|()| {
            run(
                root,
                "target/release/pawlink-soak",
                &["--pawlink", "target/release/pawlink", "--minutes", "0.5", "--viewers", "50"],
            )
        });
    total.passed += u64::from(soak.is_ok());
    total.failed += u64::from(soak.is_err());
    if let Err(e) = &soak {
        eprintln!("soak: {e}");
    }
    let binary = root.join("target/release/pawlink");
    // `files`: the test files to run (all when empty).
    let browser = |serve_args: &str, files: &[&str]| {
        let mut args = vec!["--test", "--test-concurrency=1", "--test-reporter=tap"];
        args.extend_from_slice(files);
        run_counted(
            &root.join("tests/browser"),
            "node",
            // One file at a time: with a virtual Go1, all files drive the same robot.
            &args,
            &[
                ("PAWLINK_BIN", &binary.to_string_lossy()),
                ("PAWLINK_SERVE_ARGS", serve_args),
                ("PAWLINK_PALM_CAMERA", &root.join(crate::setup::PALM_CAMERA).to_string_lossy()),
                ("PAWLINK_DARK_CAMERA", &root.join(crate::setup::DARK_CAMERA).to_string_lossy()),
                ("PAWLINK_HEAD_MEDIA", &root.join(crate::head_media::HEAD_MEDIA).to_string_lossy()),
            ],
            count_node,
        )
    };
    println!("browser tests against the simulated Go1:");
    let sim = browser("", &[])?;
    println!("browser tests against a virtual Go1 over UDP:");
    let robot = VirtualGo1Process::start(&binary, "high", &[])?;
    let go1 = browser(&format!("--robot go1 --go1-high {} --go1-local 127.0.0.1:0", robot.addr), &[])?;
    drop(robot);
    println!("the operator page against a virtual Go1 Pro (motions over MQTT, state over UDP):");
    let robot = VirtualGo1Process::start(&binary, "high", &["--model", "pro"])?;
    let go1_pro = browser(
        &format!(
            "--robot go1 --go1-model pro --go1-mqtt {} --go1-high {} --go1-local 127.0.0.1:0",
            robot.mqtt.as_deref().unwrap_or_default(),
            robot.addr
        ),
        &["page.test.mjs"],
    )?;
    drop(robot);
    println!("the social gestures against a virtual Go1 in joint mode (LowCmd over UDP):");
    let robot = VirtualGo1Process::start(&binary, "low", &[])?;
    let go1_low = browser(
        &format!("--robot go1 --go1-level low --go1-low {} --go1-local 127.0.0.1:0", robot.low),
        &["social.test.mjs"],
    )?;
    drop(robot);
    for tally in [sim, go1, go1_pro, go1_low] {
        total.passed += tally.passed;
        total.failed += tally.failed;
    }
    println!("xtask test finished in {:.0} s", started.elapsed().as_secs_f64());
    println!("{} passed, {} failed", total.passed, total.failed);
    if total.failed == 0 { Ok(()) } else { Err(format!("{} failed", total.failed)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_libtest_and_node_summaries() {
        let mut t = Tally::default();
        count_cargo(
            "test result: ok. 12 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out; finished in 0.01s",
            &mut t,
        );
        count_cargo("test result: FAILED. 2 passed; 1 failed; 0 ignored", &mut t);
        count_cargo("running 3 tests", &mut t);
        count_node("# pass 3", &mut t);
        count_pytest("18 passed, 1 failed in 0.52s", &mut t);
        count_pytest("======== 4 passed in 1.0s ========", &mut t);
        count_node("# fail 1", &mut t);
        assert_eq!((t.passed, t.failed), (39, 3));
    }
}
