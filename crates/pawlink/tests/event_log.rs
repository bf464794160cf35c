//! The event log with real clients against the real server: commands with their source and
//! verdict, connections, robot events, and every kind of hostile request — refused, counted and
//! logged — read back through /history and /healthz; and a server killed with SIGKILL loses no
//! command it had acknowledged.

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::SocketAddr;
use std::process::{Command, Stdio};

use common::{Client, server_with};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

fn temp_log(name: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("pawlink-{name}-{}.sqlite", std::process::id()));
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
    }
    path
}

/// `GET path` over HTTP/1.0: the whole answer.
fn http_get(addr: SocketAddr, path: &str) -> String {
    let mut stream = std::net::TcpStream::connect(addr).unwrap();
    write!(stream, "GET {path} HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).unwrap();
    answer
}

fn body(answer: &str) -> &str {
    answer.split_once("\r\n\r\n").map_or("", |(_, b)| b)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn commands_sources_connections_and_refusals_are_logged_and_counted() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let path = temp_log("history");
    let config = pawlink_server::ServerConfig { event_log: Some(path.clone()), ..Default::default() };
    let server = server_with(config).await;
    let addr = server.addr;

    let mut op = Client::operator(&server).await;
    op.send_json(&json!({"type": "command", "id": 1, "command": "STAND", "source": {"kind": "gesture", "gesture": "NOD", "latency_ms": 42.5}})).await;
    op.send_json(&json!({"type": "command", "id": 2, "command": "SPEED_UP", "source": {"kind": "button"}})).await;
    let mut acks = 0;
    while acks < 2 {
        if op.next_non_state().await.expect("answers")["type"] == "ack" {
            acks += 1;
        }
    }
    assert!(op.until(3.0, |s| s["mode"] == "standing").await.1);
    let mut viewer = Client::viewer(&server).await;
    let (ack, _) = viewer.command("MOVE_FWD").await;
    assert_eq!(ack["status"], "rejected");

    // Hostile requests, each of its own kind.
    let (_, answer) = Client::hello(&server, "operator", Some("guess")).await;
    assert_eq!(answer["code"], "unauthorized");
    let mut foreign = format!("ws://{addr}/ws").into_client_request().unwrap();
    foreign.headers_mut().insert("Origin", "http://evil.example".parse().unwrap());
    assert!(tokio_tungstenite::connect_async(foreign).await.is_err());
    let mut flooder = Client::viewer(&server).await;
    for id in 1..=100u64 {
        flooder.send_json(&json!({"type": "command", "id": id, "command": "TURN_LEFT"})).await;
    }
    let mut limited = 0;
    while limited == 0 {
        let m = flooder.next_non_state().await.expect("answers");
        limited += usize::from(m["code"] == "rate_limited");
    }
    let mut big = Client::viewer(&server).await;
    big.send_frame(Message::Text("x".repeat(100_000).into()));
    while big.next().await.is_some() {}
    let traversal = tokio::task::spawn_blocking(move || http_get(addr, "/assets/..%2f..%2fCargo.toml")).await.unwrap();
    assert!(traversal.contains(" 404 "));
    op.send_json(&json!({"type": "command", "id": 3, "command": "DANCE"})).await;

    // Everything reaches the log; read it back through the history API.
    let mut rows: Vec<Value> = Vec::new();
    for _ in 0..50 {
        let answer =
            tokio::task::spawn_blocking(move || http_get(addr, "/history/events.json?limit=10000")).await.unwrap();
        rows = serde_json::from_str::<Value>(body(&answer)).unwrap()["rows"].as_array().unwrap().clone();
        let kinds: Vec<&str> = rows.iter().filter_map(|r| r["kind"].as_str()).collect();
        if ["unauthorized", "foreign_origin", "rate_limited", "frame_too_large", "bad_path", "unknown_command"]
            .iter()
            .all(|k| kinds.contains(k))
        {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    let find =
        |category: &str, kind: &str| rows.iter().find(|r| r["category"] == category && r["kind"] == kind).cloned();
    let stand = find("command", "STAND").expect("the STAND command is logged");
    assert_eq!(
        (stand["status"].as_str(), stand["source"].as_str(), stand["gesture"].as_str()),
        (Some("accepted"), Some("gesture"), Some("NOD"))
    );
    assert_eq!(stand["latency_ms"], 42.5);
    assert_eq!(stand["role"], "operator");
    assert!(stand["robot_t"].as_f64().is_some());
    assert_eq!(find("command", "SPEED_UP").unwrap()["source"], "button");
    let walk = find("command", "MOVE_FWD").expect("the viewer's refused command is logged");
    assert_eq!((walk["status"].as_str(), walk["role"].as_str()), (Some("rejected"), Some("viewer")));
    assert!(find("client", "connected").is_some() && find("client", "disconnected").is_some());
    assert!(find("event", "motion_started").is_some_and(|r| r["detail"].as_str().unwrap_or("").contains("stand_up")));
    for kind in ["unauthorized", "foreign_origin", "rate_limited", "frame_too_large", "bad_path", "unknown_command"] {
        assert!(find("refusal", kind).is_some(), "refusal {kind} logged: {rows:#?}");
    }
    assert!(
        rows.iter().all(|r| !r.to_string().contains("operator-secret-of-the-server-tests") && !r.to_string().contains("guess")),
        "no token in the log"
    );

    // Counted by kind in /healthz; filters and CSV.
    let health = tokio::task::spawn_blocking(move || http_get(addr, "/healthz")).await.unwrap();
    let health: Value = serde_json::from_str(body(&health)).unwrap();
    assert!(health["refused"]["rate_limited"].as_u64().unwrap() >= 1);
    assert_eq!(health["refused"]["foreign_origin"], 1);
    let commands =
        tokio::task::spawn_blocking(move || http_get(addr, "/history/events.json?category=command")).await.unwrap();
    let commands: Value = serde_json::from_str(body(&commands)).unwrap();
    assert!(commands["rows"].as_array().unwrap().iter().all(|r| r["category"] == "command"));
    let csv = tokio::task::spawn_blocking(move || http_get(addr, "/history/events.csv?category=command&kind=STAND"))
        .await
        .unwrap();
    assert!(csv.contains("text/csv"));
    let lines: Vec<&str> = body(&csv).lines().collect();
    assert!(lines[0].starts_with("id,session,time_utc,robot_t,category,kind"));
    assert_eq!(lines.len(), 2, "{csv}");
    assert!(lines[1].contains(",command,STAND,") && lines[1].contains(",gesture,NOD,42.5,accepted"));
    let page = tokio::task::spawn_blocking(move || http_get(addr, "/history")).await.unwrap();
    assert!(page.contains(" 200 ") && page.contains("pawlink history"));
}

/// Start `pawlink serve` with `log`; its address.
fn start_binary(log: &std::path::Path) -> (std::process::Child, SocketAddr) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pawlink"))
        .args([
            "serve",
            "--bind",
            "127.0.0.1:0",
            "--operator-token",
            "operator-secret-of-the-server-tests",
            "--event-log",
        ])
        .arg(log)
        .arg("--recordings")
        .arg(log.with_extension("recordings"))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("pawlink starts");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    std::thread::spawn(move || lines.for_each(drop));
    let addr = first.strip_prefix("pawlink listening on http://").expect("the address line").parse().unwrap();
    (child, addr)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_killed_with_sigkill_keeps_every_acknowledged_command() {
    use futures_util::{SinkExt, StreamExt};
    let log = temp_log("sigkill");
    let (mut child, addr) = start_binary(&log);
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.unwrap();
    let hello = json!({"type": "hello", "role": "operator", "token": "operator-secret-of-the-server-tests"});
    ws.send(Message::Text(hello.to_string().into())).await.unwrap();
    let commands = ["STAND", "SPEED_UP", "SPEED_UP", "SPEED_DOWN"];
    for (i, c) in commands.iter().enumerate() {
        ws.send(Message::Text(json!({"type": "command", "id": i + 1, "command": c}).to_string().into())).await.unwrap();
    }
    let mut acked = 0;
    while acked < commands.len() {
        let frame = tokio::time::timeout(common::PATIENCE, ws.next()).await.unwrap().unwrap().unwrap();
        if let Message::Text(text) = frame
            && serde_json::from_str::<Value>(text.as_str()).unwrap()["type"] == "ack"
        {
            acked += 1;
        }
    }
    // The last ack is in: kill at once, with no chance to flush or close anything.
    child.kill().unwrap();
    child.wait().unwrap();
    let db = rusqlite::Connection::open(&log).unwrap();
    let logged: Vec<String> = db
        .prepare("SELECT kind FROM events WHERE category = 'command' ORDER BY id")
        .unwrap()
        .query_map([], |r| r.get(0))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(logged, commands, "every acknowledged command survived the kill");
    drop(db);
    // The recording of the killed run exists (its last, incomplete chunk is lost).
    assert!(log.with_extension("recordings").join("session-1.mcap").is_file());
    // A restarted server opens the same log as a new session and keeps the old rows.
    let (mut again, addr) = start_binary(&log);
    let answer = tokio::task::spawn_blocking(move || http_get(addr, "/history/sessions.json")).await.unwrap();
    let sessions: Value = serde_json::from_str(body(&answer)).unwrap();
    assert_eq!(sessions["current"], 2);
    assert_eq!(sessions["sessions"].as_array().unwrap().len(), 2);
    assert!(sessions["sessions"][1]["rows"].as_i64().unwrap() >= 4);
    // Stopped with SIGTERM, a run's recording is finished and replays whole.
    tokio::time::sleep(std::time::Duration::from_secs(4)).await;
    let answer = tokio::task::spawn_blocking(move || http_get(addr, "/history/recordings.json")).await.unwrap();
    let listed: Value = serde_json::from_str(body(&answer)).unwrap();
    let names: Vec<&str> = listed["recordings"].as_array().unwrap().iter().filter_map(|r| r["name"].as_str()).collect();
    assert!(names.contains(&"session-1.mcap") && names.contains(&"session-2.mcap"), "{names:?}");
    // A link placed in the recordings folder is neither listed nor served (links are not followed).
    let outside = log.with_extension("outside.mcap");
    std::fs::write(&outside, "not a recording of this folder").unwrap();
    std::os::unix::fs::symlink(&outside, log.with_extension("recordings").join("linked.mcap")).unwrap();
    let answer = tokio::task::spawn_blocking(move || http_get(addr, "/history/recordings.json")).await.unwrap();
    assert!(!body(&answer).contains("linked.mcap"), "{answer}");
    let answer = tokio::task::spawn_blocking(move || http_get(addr, "/history/recordings/linked.mcap")).await.unwrap();
    assert!(answer.contains(" 404 "), "{answer}");
    let status = Command::new("kill").args(["-TERM", &again.id().to_string()]).status().unwrap();
    assert!(status.success());
    assert!(again.wait().unwrap().success(), "a clean exit on SIGTERM");
    let states =
        pawlink_server::recorder::states_as_json_lines(&log.with_extension("recordings").join("session-2.mcap"))
            .unwrap();
    let count = states.lines().count();
    assert!(count >= 150, "{count} states of the ≈ 4 s run");
    let first: Value = serde_json::from_str(states.lines().next().unwrap()).unwrap();
    assert_eq!(first["type"], "state");
}

/// The event log's files (database and write-ahead log), in bytes.
fn log_bytes(path: &std::path::Path) -> u64 {
    ["", "-wal"].iter().filter_map(|s| std::fs::metadata(format!("{}{s}", path.display())).ok()).map(|m| m.len()).sum()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flood_of_huge_refused_hellos_grows_the_log_by_little_and_every_one_is_counted() {
    let path = temp_log("flood");
    let config = pawlink_server::ServerConfig { event_log: Some(path.clone()), ..Default::default() };
    let server = server_with(config).await;
    let addr = server.addr;
    tokio::time::sleep(std::time::Duration::from_millis(500)).await;
    let before = log_bytes(&path);
    let huge = json!({"type": "x".repeat(65_000)}).to_string();
    for _ in 0..200 {
        let mut client = Client::raw(&server).await;
        client.send_text(&huge).await;
        while client.next().await.is_some() {}
    }
    let mut counted = 0;
    for _ in 0..50 {
        let health = tokio::task::spawn_blocking(move || http_get(addr, "/healthz")).await.unwrap();
        let health: Value = serde_json::from_str(body(&health)).unwrap();
        counted = health["refused"].as_object().unwrap().values().filter_map(Value::as_u64).sum::<u64>();
        if counted >= 200 {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    assert_eq!(counted, 200, "every refusal is counted");
    tokio::time::sleep(std::time::Duration::from_millis(500)).await;
    let grown = log_bytes(&path).saturating_sub(before);
    println!("200 refused 65 KB hellos grew the log by {grown} bytes");
    assert!(grown < 1_000_000, "200 refused 65 KB hellos grew the log by {grown} bytes");
    let rows = tokio::task::spawn_blocking(move || http_get(addr, "/history/events.json?category=refusal&limit=10000"))
        .await
        .unwrap();
    let rows: Value = serde_json::from_str(body(&rows)).unwrap();
    let rows = rows["rows"].as_array().unwrap();
    assert!(!rows.is_empty() && rows.len() < 200, "rows written for some, counted for all: {}", rows.len());
    assert!(rows.iter().all(|r| r.to_string().len() < 1000), "each row's detail is cut short");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_log_that_cannot_be_written_refuses_motion_and_still_stops_the_robot() {
    // A ceiling of five 4 KiB pages: the log is full after a few dozen rows, as on a full disk
    // (SQLite answers both with SQLITE_FULL).
    let path = temp_log("full");
    let config = pawlink_server::ServerConfig {
        event_log: Some(path.clone()),
        event_log_max_bytes: Some(5 * 4096),
        ..Default::default()
    };
    let server = server_with(config).await;
    let addr = server.addr;
    let mut op = Client::operator(&server).await;
    let mut failed = None;
    for i in 0..40 {
        let (ack, _) = op.command(if i % 2 == 0 { "SPEED_UP" } else { "SPEED_DOWN" }).await;
        if ack["status"] == "rejected" {
            failed = Some(ack["reason"].as_str().unwrap_or("").to_owned());
            break;
        }
    }
    let failed = failed.expect("the log filled up within 40 commands");
    assert!(failed.contains("event log cannot be written"), "{failed}");
    let health = tokio::task::spawn_blocking(move || http_get(addr, "/healthz")).await.unwrap();
    let health: Value = serde_json::from_str(body(&health)).unwrap();
    assert_eq!(health["status"], "degraded", "{health}");
    assert!(health["event_log_failure"].as_str().is_some_and(|f| !f.is_empty()), "{health}");
    let (stand, _) = op.command("STAND").await;
    assert_eq!(stand["status"], "rejected", "no motion that could not be recorded");
    assert!(stand["reason"].as_str().unwrap().contains("only STOP and E-STOP"), "{stand}");
    assert_eq!(op.state().await["mode"], "damped", "the robot did not move");
    let (estop, _) = op.command("ESTOP").await;
    assert_eq!(estop["status"], "accepted", "E-STOP still works");
    assert!(op.until(1.0, |s| s["mode"] == "estop").await.1);
}
