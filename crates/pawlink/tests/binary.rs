//! The `pawlink` binary itself: it prints an operator link that works.

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};

struct Child(std::process::Child);

impl Drop for Child {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[tokio::test]
async fn the_binary_serves_and_prints_a_working_operator_link() {
    let mut child = Child(
        Command::new(env!("CARGO_BIN_EXE_pawlink"))
            .args(["serve", "--bind", "127.0.0.1:0", "--no-event-log", "--no-recordings"])
            .env_clear()
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("pawlink starts"),
    );
    let mut lines = BufReader::new(child.0.stdout.take().unwrap()).lines();
    let mut link = None;
    for _ in 0..3 {
        let line = lines.next().expect("a line").unwrap();
        if let Some(rest) = line.strip_prefix("operator (control): ") {
            link = Some(rest.to_owned());
        }
    }
    let link = link.expect("an operator link");
    let (base, token) = link.split_once("/#token=").expect("token in the URL fragment");
    assert_eq!(token.len(), 32, "a generated 128-bit token");
    let addr = base.trim_start_matches("http://");

    let mut http = std::net::TcpStream::connect(addr).unwrap();
    write!(http, "GET /healthz HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut body = String::new();
    http.read_to_string(&mut body).unwrap();
    assert!(body.starts_with("HTTP/1.0 200") || body.starts_with("HTTP/1.1 200"), "{body}");
    assert!(body.contains(r#""status":"ok""#));

    // The page may not evaluate strings as code nor be framed; only the Face Mesh frame may do
    // the one, and be framed by the page.
    let policy = |path: &str| {
        let mut http = std::net::TcpStream::connect(addr).unwrap();
        write!(http, "GET {path} HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
        let mut answer = String::new();
        http.read_to_string(&mut answer).unwrap();
        let header = |name: &str| {
            answer
                .lines()
                .find_map(|l| {
                    l.split_once(':').filter(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.trim().to_owned())
                })
                .unwrap_or_default()
        };
        (header("content-security-policy"), header("x-frame-options"))
    };
    let (page_csp, page_frames) = policy("/");
    assert!(!page_csp.contains("'unsafe-eval'") && page_csp.contains("frame-ancestors 'none'"), "{page_csp}");
    assert_eq!(page_frames, "DENY");
    let (frame_csp, frame_frames) = policy("/face-mesh-frame.html");
    assert!(frame_csp.contains("'unsafe-eval'") && frame_csp.contains("frame-ancestors 'self'"), "{frame_csp}");
    assert_eq!(frame_frames, "SAMEORIGIN");

    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.unwrap();
    use futures_util::{SinkExt, StreamExt};
    let hello = serde_json::json!({"type": "hello", "role": "operator", "token": token});
    ws.send(tokio_tungstenite::tungstenite::Message::Text(hello.to_string().into())).await.unwrap();
    let welcome = loop {
        let frame = tokio::time::timeout(common::PATIENCE, ws.next()).await.unwrap().unwrap().unwrap();
        if let tokio_tungstenite::tungstenite::Message::Text(text) = frame {
            break serde_json::from_str::<serde_json::Value>(text.as_str()).unwrap();
        }
    };
    assert_eq!(welcome["type"], "welcome");
    assert_eq!(welcome["role"], "operator");
    assert_eq!(welcome["robot"], "sim");
}

#[test]
fn old_recordings_are_removed_at_start_to_fit_the_budget_and_a_bad_budget_is_refused() {
    let dir = std::env::temp_dir().join(format!("pawlink-keep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let now = std::time::SystemTime::now();
    // Three earlier runs of 1 MB each, an hour apart, and a file that is not a recording.
    for (i, name) in ["session-old1.mcap", "session-old2.mcap", "session-old3.mcap"].iter().enumerate() {
        let file = std::fs::File::create(dir.join(name)).unwrap();
        file.set_len(1_000_000).unwrap();
        file.set_modified(now - std::time::Duration::from_secs(3600 * (3 - i as u64))).unwrap();
    }
    std::fs::write(dir.join("notes.txt"), "kept").unwrap();

    let refused = Command::new(env!("CARGO_BIN_EXE_pawlink"))
        .args(["serve", "--bind", "127.0.0.1:0", "--no-event-log", "--recordings-keep", "5TB"])
        .arg("--recordings")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!refused.status.success(), "an unknown unit is refused");
    assert!(String::from_utf8_lossy(&refused.stderr).contains("MB, GB, d or h"), "and says why");

    let mut child = Child(
        Command::new(env!("CARGO_BIN_EXE_pawlink"))
            .args(["serve", "--bind", "127.0.0.1:0", "--no-event-log", "--recordings-keep", "1.5MB,30d"])
            .arg("--recordings")
            .arg(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("pawlink starts"),
    );
    let mut lines = BufReader::new(child.0.stdout.take().unwrap()).lines();
    assert!(lines.next().unwrap().unwrap().starts_with("pawlink listening"));
    let left = |dir: &std::path::Path| {
        let mut names: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    };
    let deadline = std::time::Instant::now() + common::PATIENCE;
    while dir.join("session-old2.mcap").exists() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let names = left(&dir);
    assert!(!names.contains(&"session-old1.mcap".to_owned()) && !names.contains(&"session-old2.mcap".to_owned()));
    assert!(names.contains(&"session-old3.mcap".to_owned()), "the newest earlier run fits: {names:?}");
    assert!(names.contains(&"notes.txt".to_owned()), "only recordings are removed: {names:?}");
    assert_eq!(names.len(), 3, "the current run's recording is there too: {names:?}");
    drop(child);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_weak_operator_token_is_refused_at_start_and_nothing_runs() {
    let refused = Command::new(env!("CARGO_BIN_EXE_pawlink"))
        .args(["serve", "--bind", "127.0.0.1:0", "--no-event-log", "--no-recordings", "--operator-token", "1234"])
        .output()
        .unwrap();
    assert!(!refused.status.success(), "a 16-bit token is refused");
    let said = String::from_utf8_lossy(&refused.stderr);
    assert!(said.contains("too weak") && said.contains("128"), "and says why: {said}");
    assert!(!String::from_utf8_lossy(&refused.stdout).contains("listening"), "no server started");
}
