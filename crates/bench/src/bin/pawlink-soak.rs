//! The soak test: one operator and many viewers against a real `pawlink serve` (simulated Go1,
//! event log and recording on) for minutes, with bounded memory and no dropped operator commands.
//!
//! `pawlink-soak --pawlink target/release/pawlink [--minutes 10] [--viewers 50]`
//!
//! The operator sends a command every 200 ms (well under the 20/s rate limit) and expects an
//! ack for each; every viewer reads the 50 Hz state stream. Prints Markdown rows
//! (`| benchmark | figure | notes |`) and exits non-zero if a command went unanswered, the
//! operator was dropped, a viewer received under 90 % of the states, or the server's memory
//! grew by more than half (and 30 MB) from its size after the first minute (or the first
//! fifth of a shorter run) to the end.

use std::io::{BufRead, BufReader};
use std::process::{Command, ExitCode, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

const TOKEN: &str = "soak-operator-token-of-the-benchmark";
/// Commands the operator cycles through: postures, speed, walking and stopping.
const CYCLE: [&str; 8] = ["STAND", "SPEED_UP", "MOVE_FWD", "STOP", "SPEED_DOWN", "TURN_LEFT", "STOP", "SIT"];

struct Options {
    pawlink: String,
    minutes: f64,
    viewers: usize,
}

fn options() -> Result<Options, String> {
    let mut options = Options { pawlink: "target/release/pawlink".into(), minutes: 10.0, viewers: 50 };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or(format!("{arg} needs a value"));
        match arg.as_str() {
            "--pawlink" => options.pawlink = value()?,
            "--minutes" => options.minutes = value()?.parse().map_err(|e| format!("--minutes: {e}"))?,
            "--viewers" => options.viewers = value()?.parse().map_err(|e| format!("--viewers: {e}"))?,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if options.minutes.is_nan() || options.minutes <= 0.0 {
        return Err("--minutes must be positive".into());
    }
    Ok(options)
}

/// Resident memory of `pid`, MB.
fn rss_mb(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: f64 =
        status.lines().find_map(|l| l.strip_prefix("VmRSS:"))?.trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb / 1024.0)
}

/// A viewer that counts the states it receives and the longest gap between two.
async fn viewer(addr: String, states: Arc<AtomicU64>, max_gap_us: Arc<AtomicU64>) -> Result<(), String> {
    let (mut ws, _) = tokio_tungstenite::connect_async_with_config(format!("ws://{addr}/ws"), None, true)
        .await
        .map_err(|e| e.to_string())?;
    ws.send(Message::Text(r#"{"type":"hello","role":"viewer"}"#.into())).await.map_err(|e| e.to_string())?;
    tokio::spawn(async move {
        let mut last: Option<Instant> = None;
        while let Some(Ok(frame)) = ws.next().await {
            if let Message::Text(text) = frame
                && text.as_str().starts_with(r#"{"type":"state""#)
            {
                states.fetch_add(1, Ordering::Relaxed);
                let now = Instant::now();
                if let Some(previous) = last {
                    max_gap_us.fetch_max(now.duration_since(previous).as_micros() as u64, Ordering::Relaxed);
                }
                last = Some(now);
            }
        }
    });
    Ok(())
}

struct OperatorFigures {
    sent: u64,
    acked: u64,
    rate_limited: u64,
    dropped: bool,
    worst_ack_ms: f64,
}

/// The operator: a command every 200 ms for `duration`, each answered within 2 s.
async fn operator(addr: &str, duration: Duration) -> Result<OperatorFigures, String> {
    let (mut ws, _) = tokio_tungstenite::connect_async_with_config(format!("ws://{addr}/ws"), None, true)
        .await
        .map_err(|e| e.to_string())?;
    let hello = json!({"type": "hello", "role": "operator", "token": TOKEN});
    ws.send(Message::Text(hello.to_string().into())).await.map_err(|e| e.to_string())?;
    let mut figures = OperatorFigures { sent: 0, acked: 0, rate_limited: 0, dropped: false, worst_ack_ms: 0.0 };
    let start = Instant::now();
    let mut pending: std::collections::HashMap<u64, Instant> = Default::default();
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    loop {
        tokio::select! {
            _ = tick.tick() => {
                if start.elapsed() >= duration {
                    break;
                }
                if pending.values().any(|at| at.elapsed() > Duration::from_secs(2)) {
                    return Err("a command went unanswered for 2 s".into());
                }
                figures.sent += 1;
                let id = figures.sent;
                let command = CYCLE[(id as usize - 1) % CYCLE.len()];
                let message = json!({"type": "command", "id": id, "command": command, "source": {"kind": "button"}});
                pending.insert(id, Instant::now());
                ws.send(Message::Text(message.to_string().into())).await.map_err(|e| format!("send: {e}"))?;
            }
            frame = ws.next() => match frame {
                Some(Ok(Message::Text(text))) => {
                    let value: Value = serde_json::from_str(text.as_str()).map_err(|e| e.to_string())?;
                    if value["type"] == "ack" {
                        let id = value["id"].as_u64().unwrap_or(0);
                        if let Some(at) = pending.remove(&id) {
                            figures.acked += 1;
                            figures.worst_ack_ms = figures.worst_ack_ms.max(at.elapsed().as_secs_f64() * 1e3);
                        }
                        if value["reason"].as_str().is_some_and(|r| r.contains("rate limited")) {
                            figures.rate_limited += 1;
                        }
                    }
                }
                Some(Ok(_)) => {}
                _ => {
                    figures.dropped = true;
                    break;
                }
            }
        }
    }
    // The last commands' acks.
    let deadline = Instant::now() + Duration::from_secs(2);
    while !pending.is_empty() && Instant::now() < deadline {
        if let Ok(Some(Ok(Message::Text(text)))) = tokio::time::timeout(Duration::from_millis(100), ws.next()).await {
            let value: Value = serde_json::from_str(text.as_str()).unwrap_or_default();
            if value["type"] == "ack" && pending.remove(&value["id"].as_u64().unwrap_or(0)).is_some() {
                figures.acked += 1;
            }
        }
    }
    Ok(figures)
}

async fn soak(options: &Options) -> Result<bool, String> {
    let log = std::env::temp_dir().join(format!("pawlink-soak-{}.sqlite", std::process::id()));
    let recordings = std::env::temp_dir().join(format!("pawlink-soak-recordings-{}", std::process::id()));
    let mut child = Command::new(&options.pawlink)
        .args(["serve", "--bind", "127.0.0.1:0", "--operator-token", TOKEN, "--event-log"])
        .arg(&log)
        .arg("--recordings")
        .arg(&recordings)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", options.pawlink))?;
    let mut lines = BufReader::new(child.stdout.take().ok_or("no stdout")?).lines();
    let first = lines.next().ok_or("the server printed nothing")?.map_err(|e| e.to_string())?;
    std::thread::spawn(move || lines.for_each(drop));
    let addr = first.strip_prefix("pawlink listening on http://").ok_or(format!("unexpected: {first}"))?.to_owned();
    let pid = child.id();
    let duration = Duration::from_secs_f64(options.minutes * 60.0);
    let states = Arc::new(AtomicU64::new(0));
    let max_gap = Arc::new(AtomicU64::new(0));
    for _ in 0..options.viewers {
        viewer(addr.clone(), states.clone(), max_gap.clone()).await?;
    }
    let start = Instant::now();
    let reference_after = duration.mul_f64(0.2).min(Duration::from_secs(60));
    let memory = tokio::spawn(async move {
        let (mut samples, mut reference) = (Vec::new(), None);
        let mut tick = tokio::time::interval(Duration::from_secs(1));
        while start.elapsed() < duration {
            tick.tick().await;
            if let Some(mb) = rss_mb(pid) {
                samples.push(mb);
                if reference.is_none() && start.elapsed() >= reference_after {
                    reference = Some(mb);
                }
            }
        }
        (samples, reference)
    });
    let figures = operator(&addr, duration).await;
    let elapsed = start.elapsed().as_secs_f64();
    let (samples, reference) = memory.await.map_err(|e| e.to_string())?;
    let _ = child.kill();
    let _ = child.wait();
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", log.display()));
    }
    let _ = std::fs::remove_dir_all(&recordings);
    let figures = figures?;
    let expected = 50.0 * elapsed * options.viewers as f64;
    let received = states.load(Ordering::Relaxed) as f64;
    let end = samples.last().copied().unwrap_or(f64::NAN);
    let peak = samples.iter().copied().fold(f64::NAN, f64::max);
    let reference = reference.unwrap_or(end);
    let grew = end - reference;
    let memory_ok = grew <= (0.5 * reference).max(30.0);
    let commands_ok = figures.acked == figures.sent && !figures.dropped;
    let states_ok = received >= 0.9 * expected;
    let minutes = options.minutes;
    let n = options.viewers;
    println!(
        "| soak: operator commands answered, 1 operator + {n} viewers, {minutes} min | {} of {} (worst ack {:.1} ms, {} rate-limited) | a command every 200 ms; the operator {} |",
        figures.acked,
        figures.sent,
        figures.worst_ack_ms,
        figures.rate_limited,
        if figures.dropped { "was dropped" } else { "stayed connected" }
    );
    println!(
        "| soak: states delivered to the viewers | {:.1} % of 50 Hz × {n} ({received:.0}) | longest gap a viewer saw {:.0} ms |",
        100.0 * received / expected,
        max_gap.load(Ordering::Relaxed) as f64 / 1e3
    );
    println!(
        "| soak: server memory (RSS) | {reference:.1} MB after {:.0} s → {end:.1} MB at the end (peak {peak:.1} MB) | event log and recording on; bound: growth ≤ max(50 %, 30 MB) |",
        reference_after.as_secs_f64()
    );
    Ok(commands_ok && states_ok && memory_ok)
}

fn main() -> ExitCode {
    let options = match options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("pawlink-soak: {e}");
            return ExitCode::FAILURE;
        }
    };
    let runtime = tokio::runtime::Runtime::new().expect("a tokio runtime");
    match runtime.block_on(soak(&options)) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("pawlink-soak: a bound was not met (see the figures)");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("pawlink-soak: {e}");
            ExitCode::FAILURE
        }
    }
}
