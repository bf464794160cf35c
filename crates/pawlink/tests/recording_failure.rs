//! A recording that cannot be written on, mid-run (a full disk; here the file reaching
//! `--recording-max-mb`, which fails the same way): the recording stops, every page is told (an
//! event, and every state from then on), and the robot is driven on.

mod common;

use common::{Client, server_with};
use pawlink_server::ServerConfig;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_recording_that_fails_mid_run_is_reported_and_the_robot_is_driven_on() {
    let dir = std::env::temp_dir().join(format!("pawlink-recording-failure-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let recordings = dir.join("recordings");
    let config = ServerConfig {
        event_log: Some(dir.join("events.sqlite")),
        recordings: Some(recordings.clone()),
        // The file's start and its first compressed chunk (≈ 5 s of states) fit; the next does not.
        recording_max_bytes: Some(40_000),
        ..ServerConfig::default()
    };
    let server = server_with(config).await;
    let mut op = Client::operator(&server).await;
    let (state, failed) = op.until(40.0, |s| s.get("recording_failure").is_some()).await;
    assert!(failed, "every state says the recording failed: {state}");
    let why = state["recording_failure"].as_str().unwrap();
    assert!(why.contains("session-1.mcap") && why.contains("size limit") && why.contains("stopped"), "{why}");
    assert!(op.events.iter().any(|e| e["event"] == "recording_failed"), "an event told the pages: {:?}", op.events);
    let written = std::fs::metadata(recordings.join("session-1.mcap")).unwrap().len();
    assert!(written > 0 && written <= 40_000, "the file kept what fit: {written} bytes");
    // The robot is driven on.
    op.accepted("STAND").await;
    let (state, stood) = op.until(4.0, |s| s["mode"] == "standing" && s["motion"].is_null()).await;
    assert!(stood, "stands after the recording failed: {state}");
    assert!(state.get("recording_failure").is_some(), "still said");
    drop(server);
    std::fs::remove_dir_all(&dir).unwrap();
}
