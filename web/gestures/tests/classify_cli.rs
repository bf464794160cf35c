//! `pawlink-classify` as a program: one line out per line in (frames), commands (stream).

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

fn run(mode: &str, input: &str) -> (String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pawlink-classify"))
        .args(["--mode", mode])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    (String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

fn hand_json(pose: common::Pose) -> String {
    let pts: Vec<String> = common::hand(pose, 0.0).points().iter().map(|p| format!("[{},{},0.0]", p.x, p.y)).collect();
    format!("[{}]", pts.join(","))
}

#[test]
fn frames_mode_answers_every_line_in_order_and_names_errors() {
    let open = hand_json(common::OPEN);
    let input = format!(
        "{{\"t_ms\":0,\"hand\":{open}}}\nnot json\n{{\"t_ms\":66,\"hand\":[[0.1,0.2]]}}\n{{\"t_ms\":99}}\n{{\"t_ms\":133,\"hand\":{}}}\n",
        hand_json(common::FIST)
    );
    let (out, counts) = run("frames", &input);
    let lines: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 5);
    assert_eq!(lines[0]["gesture"], "OPEN_PALM");
    assert!(lines[1]["error"].as_str().unwrap().contains("JSON"));
    assert!(lines[2]["error"].as_str().unwrap().contains("21"));
    assert_eq!(lines[3]["gesture"], serde_json::Value::Null);
    assert!(lines[3].get("error").is_none());
    assert_eq!(lines[4]["gesture"], "FIST");
    assert_eq!(lines[4]["t_ms"], 133.0);
    assert!(counts.contains("lines: 5"), "{counts}");
}

#[test]
fn stream_mode_prints_the_commands_the_page_would_send() {
    let open = hand_json(common::OPEN);
    let input: String = (0..30).map(|k| format!("{{\"t_ms\":{},\"hand\":{open}}}\n", k * 33)).collect();
    let (out, _) = run("stream", &input);
    let lines: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 1, "{out}");
    assert_eq!(lines[0]["command"], "MOVE_FWD");
    assert_eq!(lines[0]["gesture"], "OPEN_PALM");
}
