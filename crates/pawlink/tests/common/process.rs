//! The `pawlink` binary run as its own process (a server, a virtual Go1), killed on drop.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

/// A child process, SIGKILLed and reaped when dropped.
pub struct Killed(pub Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Start the binary with `args`; the child and its first stdout line (the rest is drained).
pub fn spawn(args: &[&str]) -> (Killed, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pawlink"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("pawlink starts");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().expect("a line").unwrap();
    std::thread::spawn(move || lines.for_each(drop));
    (Killed(child), first)
}

/// `pawlink serve` on a free loopback port, driving the Go1 in joint mode whose motor
/// controller is at `low`, with the operator token `token` and `extra` arguments; the child and
/// the address it listens on.
pub fn serve_joint_mode(low: &str, token: &str, extra: &[&str]) -> (Killed, String) {
    let mut args = vec![
        "serve",
        "--bind",
        "127.0.0.1:0",
        "--robot",
        "go1",
        "--go1-level",
        "low",
        "--go1-low",
        low,
        "--go1-local",
        "127.0.0.1:0",
        "--operator-token",
        token,
    ];
    args.extend_from_slice(extra);
    let (child, first) = spawn(&args);
    let addr = first.strip_prefix("pawlink listening on http://").expect("the address line").to_owned();
    (child, addr)
}
