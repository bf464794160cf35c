//! The fleet at scale: N simulated dogs (each its own `pawlink serve --fleet` process with its
//! MuJoCo simulation) and one `pawlink hub` on this machine, over Zenoh on loopback. Measured:
//! the hub's CPU and memory, the age of each dog's status at the hub (what the page shows is at
//! most one 200 ms poll older), whether the machine keeps the simulations in real time, and the
//! ALL-STOP: from the hub's request to each dog's arbiter taking it, in that dog's robot time.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::Value;
use tokio_tungstenite::tungstenite::Message;

use crate::Row;
use crate::fanout::{cpu_seconds, ticks_per_second};

const TOKEN: &str = "0123456789abcdef0123456789abcdef";
const WINDOW: Duration = Duration::from_secs(10);

/// A child process killed when dropped.
struct Process(Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Start `pawlink ARGS` and return it with the address in its first line after `prefix`.
fn start(pawlink: &Path, args: &[&str], prefix: &str) -> Result<(Process, String), String> {
    let mut child = Command::new(pawlink)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", pawlink.display()))?;
    let mut lines = BufReader::new(child.stdout.take().ok_or("no stdout")?).lines();
    let process = Process(child);
    let line = lines.next().ok_or("no output")?.map_err(|e| e.to_string())?;
    std::thread::spawn(move || lines.for_each(drop));
    let addr = line.strip_prefix(prefix).ok_or(format!("unexpected: {line}"))?.to_owned();
    Ok((process, addr))
}

fn http(addr: &str, method: &str, path: &str) -> Result<(u16, String), String> {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(addr).map_err(|e| e.to_string())?;
    write!(
        stream,
        "{method} {path} HTTP/1.0\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\nContent-Length: 0\r\n\r\n"
    )
    .map_err(|e| e.to_string())?;
    let mut answer = String::new();
    stream.read_to_string(&mut answer).map_err(|e| e.to_string())?;
    let status = answer.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    Ok((status, answer.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_owned()))
}

fn dogs(hub: &str) -> Result<Vec<Value>, String> {
    let (status, body) = http(hub, "GET", "/fleet.json")?;
    if status != 200 {
        return Err(format!("/fleet.json: {status} {body}"));
    }
    let value: Value = serde_json::from_str(&body).map_err(|e| e.to_string())?;
    Ok(value["dogs"].as_array().cloned().unwrap_or_default())
}

/// The latest robot time a viewer of one dog has seen.
async fn follow(addr: String, latest: Arc<Mutex<f64>>) -> Result<(), String> {
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.map_err(|e| e.to_string())?;
    ws.send(Message::Text(r#"{"type":"hello","role":"viewer"}"#.into())).await.map_err(|e| e.to_string())?;
    tokio::spawn(async move {
        while let Some(Ok(frame)) = ws.next().await {
            if let Message::Text(text) = frame
                && let Ok(state) = serde_json::from_str::<Value>(text.as_str())
                && state["type"] == "state"
                && let Some(t) = state["t"].as_f64()
            {
                *latest.lock().expect("lock") = t;
            }
        }
    });
    Ok(())
}

fn rss_mib(pid: u32) -> Result<f64, String> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).map_err(|e| e.to_string())?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .ok_or("no VmRSS")?;
    Ok(kb / 1024.0)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Measure a fleet of `count` dogs and a hub.
pub async fn measure(pawlink: &Path, count: usize) -> Result<Vec<Row>, String> {
    let port =
        std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map_err(|e| e.to_string())?.port();
    let zenoh = format!("tcp/127.0.0.1:{port}");
    let hub_args = ["hub", "--bind", "127.0.0.1:0", "--operator-token", TOKEN, "--zenoh-listen", &zenoh];
    let (hub, hub_addr) = start(pawlink, &hub_args, "pawlink hub listening on http://")?;
    let mut fleet = Vec::new();
    for i in 0..count {
        let name = format!("dog-{i:02}");
        let args = [
            "serve",
            "--bind",
            "127.0.0.1:0",
            "--no-event-log",
            "--no-recordings",
            "--fleet",
            &name,
            "--zenoh-connect",
            &zenoh,
        ];
        fleet.push(start(pawlink, &args, "pawlink listening on http://")?);
    }
    let started = Instant::now();
    loop {
        let listed = dogs(&hub_addr)?;
        if listed.len() == count && listed.iter().all(|d| d["status"] == "live") {
            break;
        }
        if started.elapsed() > Duration::from_secs(90) {
            return Err(format!("only {} of {count} dogs live after 90 s", listed.len()));
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    tokio::time::sleep(Duration::from_secs(2)).await;

    // The window: the hub's CPU, the ages of the statuses, the dogs' robot time against the wall.
    let ticks = ticks_per_second();
    let first = dogs(&hub_addr)?;
    let (cpu0, wall) = (cpu_seconds(hub.0.id(), ticks)?, Instant::now());
    let mut ages = Vec::new();
    let mut lost = 0;
    while wall.elapsed() < WINDOW {
        for dog in dogs(&hub_addr)? {
            ages.push(dog["silent_s"].as_f64().unwrap_or(f64::INFINITY) * 1e3);
            lost += usize::from(dog["status"] != "live");
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let elapsed = wall.elapsed().as_secs_f64();
    let hub_cpu = (cpu_seconds(hub.0.id(), ticks)? - cpu0) / elapsed;
    let last = dogs(&hub_addr)?;
    let robot_rate = |name: &Value| {
        let t = |list: &[Value]| list.iter().find(|d| &d["name"] == name).and_then(|d| d["t"].as_f64());
        t(&last).zip(t(&first)).map(|(b, a)| (b - a) / elapsed)
    };
    let slowest = first.iter().filter_map(|d| robot_rate(&d["name"])).fold(f64::INFINITY, f64::min);
    let rss = rss_mib(hub.0.id())?;
    ages.sort_by(f64::total_cmp);

    // ALL-STOP: each dog's robot time when it was asked (its viewer's latest state) and when its
    // arbiter took it (the answer's time).
    let mut latest = Vec::new();
    for (_, addr) in &fleet {
        let seen = Arc::new(Mutex::new(f64::NAN));
        follow(addr.clone(), seen.clone()).await?;
        latest.push(seen);
    }
    tokio::time::sleep(Duration::from_secs(1)).await;
    let before: Vec<f64> = latest.iter().map(|s| *s.lock().expect("lock")).collect();
    let asked = Instant::now();
    let (status, body) = tokio::task::spawn_blocking({
        let hub_addr = hub_addr.clone();
        move || http(&hub_addr, "POST", "/fleet/estop")
    })
    .await
    .map_err(|e| e.to_string())??;
    let round_trip = asked.elapsed().as_secs_f64() * 1e3;
    if status != 200 {
        return Err(format!("ALL-STOP: {status} {body}"));
    }
    let answers: Value = serde_json::from_str(&body).map_err(|e| e.to_string())?;
    let mut delays: Vec<f64> = (0..count)
        .filter_map(|i| {
            let t = answers["answers"][format!("dog-{i:02}")]["answer"]["t"].as_f64()?;
            Some((t - before[i]) * 1e3)
        })
        .collect();
    if delays.len() != count {
        return Err(format!("ALL-STOP: {} of {count} dogs answered", delays.len()));
    }
    delays.sort_by(f64::total_cmp);
    drop(fleet);
    drop(hub);
    let n = format!("{count} simulated dogs (a `pawlink serve --fleet` process each) and a hub, Zenoh over loopback");
    Ok(vec![
        Row {
            name: format!("fleet hub CPU, {count} dogs"),
            figure: format!("{:.1} % of one core", 100.0 * hub_cpu),
            notes: format!("{n}; the hub process over {elapsed:.0} s, answering /fleet.json every 100 ms"),
        },
        Row { name: format!("fleet hub memory, {count} dogs"), figure: format!("{rss:.0} MiB"), notes: "resident set size".into() },
        Row {
            name: format!("fleet status age at the hub, {count} dogs"),
            figure: format!(
                "median {:.0} ms, p99 {:.0} ms, max {:.0} ms",
                percentile(&ages, 0.5),
                percentile(&ages, 0.99),
                ages[ages.len() - 1]
            ),
            notes: format!(
                "time since the hub last heard each dog, {} samples; statuses come at 10 Hz; the page polls every 200 ms; {lost} samples lost",
                ages.len()
            ),
        },
        Row {
            name: format!("fleet simulations in real time, {count} dogs"),
            figure: format!("slowest dog: {slowest:.2} s of robot time per second"),
            notes: "robot time over the window; below 1.00 the machine cannot carry that many simulations".into(),
        },
        Row {
            name: format!("fleet ALL-STOP, {count} dogs"),
            figure: format!(
                "robot time to each arbiter: median {:.0} ms, max {:.0} ms; request {round_trip:.0} ms",
                percentile(&delays, 0.5),
                delays[delays.len() - 1]
            ),
            notes: "from each dog's latest state seen before the hub's POST (≤ 20 ms old) to the robot time of its arbiter's decision (damping starts with it); request: the POST's wall time until every answer".into(),
        },
    ])
}
