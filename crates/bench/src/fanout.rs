//! State fan-out cost: CPU of the `pawlink` server process (its simulation included) with 0,
//! 1, 10 and 50 viewers connected, each reading the 50 Hz stream.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use crate::Row;

const WINDOW: Duration = Duration::from_secs(5);

/// CPU seconds (user + system) the process has used, from /proc.
pub fn cpu_seconds(pid: u32, ticks_per_second: f64) -> Result<f64, String> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).map_err(|e| e.to_string())?;
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')').ok_or("odd /proc stat")?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11).and_then(|f| f.parse().ok()).ok_or("no utime")?;
    let stime: f64 = fields.get(12).and_then(|f| f.parse().ok()).ok_or("no stime")?;
    Ok((utime + stime) / ticks_per_second)
}

pub fn ticks_per_second() -> f64 {
    Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
        .unwrap_or(100.0)
}

/// A viewer that reads and counts frames without parsing them.
async fn viewer(addr: String, frames: Arc<AtomicU64>) -> Result<(), String> {
    let (mut ws, _) = tokio_tungstenite::connect_async_with_config(format!("ws://{addr}/ws"), None, true)
        .await
        .map_err(|e| e.to_string())?;
    ws.send(Message::Text(r#"{"type":"hello","role":"viewer"}"#.into())).await.map_err(|e| e.to_string())?;
    tokio::spawn(async move {
        while let Some(Ok(frame)) = ws.next().await {
            if matches!(frame, Message::Text(_)) {
                frames.fetch_add(1, Ordering::Relaxed);
            }
        }
    });
    Ok(())
}

/// Measure the server's CPU use for each viewer count.
pub async fn measure(pawlink: &Path) -> Result<Vec<Row>, String> {
    let mut child = Command::new(pawlink)
        .args(["serve", "--bind", "127.0.0.1:0", "--no-event-log", "--no-recordings"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", pawlink.display()))?;
    let mut lines = BufReader::new(child.stdout.take().ok_or("no stdout")?).lines();
    let line = lines.next().ok_or("no output")?.map_err(|e| e.to_string())?;
    // Keep reading what else it prints.
    std::thread::spawn(move || lines.for_each(drop));
    let addr = line.strip_prefix("pawlink listening on http://").ok_or(format!("unexpected: {line}"))?.to_owned();
    let ticks = ticks_per_second();
    let frames = Arc::new(AtomicU64::new(0));
    let mut connected = 0;
    let mut rows = Vec::new();
    for viewers in [0usize, 1, 10, 50] {
        while connected < viewers {
            viewer(addr.clone(), frames.clone()).await?;
            connected += 1;
        }
        tokio::time::sleep(Duration::from_secs(1)).await;
        let (cpu0, frames0, wall) = (cpu_seconds(child.id(), ticks)?, frames.load(Ordering::Relaxed), Instant::now());
        tokio::time::sleep(WINDOW).await;
        let cpu = cpu_seconds(child.id(), ticks)? - cpu0;
        let elapsed = wall.elapsed().as_secs_f64();
        let rate = (frames.load(Ordering::Relaxed) - frames0) as f64 / elapsed;
        rows.push(Row {
            name: format!("server CPU with {viewers} viewer{}", if viewers == 1 { "" } else { "s" }),
            figure: format!("{:.1} % of one core", 100.0 * cpu / elapsed),
            notes: format!(
                "pawlink process incl. its simulation, {:.0} s window, {rate:.0} frames/s delivered in all",
                elapsed
            ),
        });
    }
    let _ = child.kill();
    let _ = child.wait();
    Ok(rows)
}
