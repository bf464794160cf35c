//! Recordings: each server run in an MCAP file, one file per run, on the same channels with the
//! same schemas as the live Foxglove server ([`crate::foxglove::channels`]: states, events,
//! gestures seen, the robot description, frames, foot forces, support polygon), so that Foxglove
//! and Lichtblick show a recording as they show the live robot; and the way back out as JSON
//! lines for the 3D viewer's replay.
//!
//! Messages are written in zstd-compressed chunks of [`CHUNK_BYTES`] (a few seconds of states;
//! Foxglove, Lichtblick and the `mcap` tools read them; a 50 Hz state stream shrinks about
//! tenfold, so a day of use is a few hundred megabytes rather than gigabytes); the file is
//! finished (summary and footer) when the server stops. A killed server leaves a file without
//! its summary, whose complete chunks still read (here, and with `mcap recover`).

use std::collections::BTreeMap;
use std::io::Seek;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use tokio::sync::broadcast;
use tokio::sync::broadcast::error::RecvError;

use crate::control::Update;
use crate::foxglove::channels::{Channels, Message, STATE_TOPIC, channel_specs};

/// Bytes per chunk: about three seconds of the 50 Hz state stream.
pub const CHUNK_BYTES: u64 = 256 * 1024;
/// Why a recording cannot be made or read.
#[derive(Debug, thiserror::Error)]
#[error("recording {path}: {reason}")]
pub struct RecordingError {
    path: PathBuf,
    reason: String,
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// A file that refuses writes past a size, as a full disk does (`StorageFull`).
struct Capped {
    file: std::fs::File,
    ceiling: u64,
}

impl std::io::Write for Capped {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let at = self.file.stream_position()?;
        if at + bytes.len() as u64 > self.ceiling {
            let why = format!("the recording reached its size limit ({} bytes)", self.ceiling);
            return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, why));
        }
        self.file.write(bytes)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl std::io::Seek for Capped {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(to)
    }
}

/// A new file at `path` with every channel of [`channel_specs`]; the channel ids, by
/// [`crate::foxglove::channels::Topic::index`].
fn open(path: &Path, ceiling: Option<u64>) -> Result<(mcap::Writer<Capped>, Vec<u16>), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let file = Capped { file, ceiling: ceiling.unwrap_or(u64::MAX) };
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(Some(CHUNK_BYTES))
        .profile("")
        // Unbuffered: the writer holds a chunk in memory and writes it whole, so a complete
        // chunk is on disk as soon as it is written.
        .create(file)
        .map_err(|e| e.to_string())?;
    let meta = BTreeMap::new();
    let mut ids = Vec::new();
    for spec in channel_specs() {
        let schema =
            writer.add_schema(spec.schema_name, "jsonschema", spec.schema.as_bytes()).map_err(|e| e.to_string())?;
        ids.push(writer.add_channel(schema, spec.topic, "json", &meta).map_err(|e| e.to_string())?);
    }
    Ok((writer, ids))
}

/// Record everything `updates` carries (the control actor's states, events and gestures seen),
/// with the robot description of `channels` first, into a new file at `path`, until the stream
/// ends. The file is created before this returns; the thread
/// returned finishes the file once the stream has ended (join it before the process exits).
/// Should a write fail later (a full disk, or the file reaching `ceiling` bytes), the recording
/// stops there and `failed` is told why, once; the robot is driven on.
pub fn start(
    path: PathBuf,
    mut updates: broadcast::Receiver<Update>,
    channels: std::sync::Arc<Channels>,
    ceiling: Option<u64>,
    failed: impl FnOnce(String) + Send + 'static,
) -> Result<std::thread::JoinHandle<()>, RecordingError> {
    let fail = |reason: String| RecordingError { path: path.clone(), reason };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    }
    let (mut writer, ids) = open(&path, ceiling).map_err(fail)?;
    let (tx, rx) = std::sync::mpsc::channel::<Update>();
    // Reading the broadcast is async; writing the file is blocking: one task, one thread.
    tokio::spawn(async move {
        loop {
            match updates.recv().await {
                Ok(text) => {
                    if tx.send(text).is_err() {
                        return;
                    }
                }
                Err(RecvError::Lagged(n)) => tracing::warn!("recording: {n} messages skipped (the disk is slow)"),
                Err(RecvError::Closed) => return,
            }
        }
    });
    let name = path.display().to_string();
    let thread = std::thread::Builder::new()
        .name("recorder".into())
        .spawn(move || {
            let mut sequence = 0u32;
            let mut write = |message: Message, publish_ns: u64, log_ns: u64| {
                sequence = sequence.wrapping_add(1);
                let header = mcap::records::MessageHeader {
                    channel_id: ids[message.topic.index()],
                    sequence,
                    log_time: log_ns,
                    publish_time: publish_ns,
                };
                writer.write_to_known_channel(&header, &message.payload).map_err(|e| with_sources(&e))
            };
            if let Err(why) = record(&mut write, &channels, rx) {
                tracing::error!("recording {name}: {why}");
                failed(format!("the recording {name} could not be written ({why}) and stopped"));
                return;
            }
            if let Err(e) = writer.finish() {
                tracing::error!("recording {name}: cannot finish: {e}");
            }
        })
        .map_err(|e| fail(e.to_string()))?;
    Ok(thread)
}

/// Write the robot description, then every update's messages, until `updates` ends or a
/// write fails.
fn record(
    write: &mut impl FnMut(Message, u64, u64) -> Result<(), String>,
    channels: &Channels,
    updates: std::sync::mpsc::Receiver<Update>,
) -> Result<(), String> {
    write(channels.description(), 0, now_ns())?;
    for update in updates {
        let robot_ns = (update.t.max(0.0) * 1e9) as u64;
        let at = now_ns();
        for message in channels.messages(&update, at) {
            write(message, robot_ns, at)?;
        }
    }
    Ok(())
}

/// An error with the errors that caused it (the MCAP writer's own says only "I/O error").
fn with_sources(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    text
}

/// The state messages of a recording, as JSON lines (what the viewer replays). A file cut short
/// (a killed server) yields the messages of its complete chunks.
pub fn states_as_json_lines(path: &Path) -> Result<String, RecordingError> {
    let fail = |reason: String| RecordingError { path: path.to_owned(), reason };
    let bytes = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| fail(e.to_string()))?;
    let mut out = String::new();
    for message in stream {
        let Ok(message) = message else { break };
        if message.channel.topic == STATE_TOPIC {
            out.push_str(&String::from_utf8_lossy(&message.data));
            out.push('\n');
        }
    }
    if out.is_empty() {
        return Err(fail("no state messages in it (yet)".into()));
    }
    Ok(out)
}

/// A recording on disk.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Recording {
    /// File name (`session-12.mcap`).
    pub name: String,
    /// Size, bytes.
    pub bytes: u64,
    /// Last written, ms since 1970.
    pub modified_ms: i64,
}

/// Whether `name` is a recording's file name (and nothing that could leave the folder).
pub fn valid_name(name: &str) -> bool {
    name.strip_suffix(".mcap")
        .is_some_and(|stem| !stem.is_empty() && stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_'))
}

/// The recordings in `dir` (plain files; links are not followed), newest first.
pub fn list(dir: &Path) -> Vec<Recording> {
    let mut found: Vec<Recording> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name().to_string_lossy().into_owned();
            // Not followed: a link placed here is not a recording of this folder.
            let meta = entry.metadata().ok().filter(|m| m.file_type().is_file())?;
            let modified = meta.modified().ok()?.duration_since(UNIX_EPOCH).ok()?.as_millis() as i64;
            valid_name(&name).then_some(Recording { name, bytes: meta.len(), modified_ms: modified })
        })
        .collect();
    found.sort_by(|a, b| b.modified_ms.cmp(&a.modified_ms).then(b.name.cmp(&a.name)));
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::UpdateKind;

    #[tokio::test]
    async fn a_recording_holds_the_stream_and_reads_back_even_cut_short() {
        let dir = std::env::temp_dir().join(format!("pawlink-rec-{}", std::process::id()));
        let path = dir.join("session-1.mcap");
        let (tx, rx) = broadcast::channel(4096);
        let channels = std::sync::Arc::new(Channels::new(pawlink_viz::BUILT_IN_URDF).unwrap());
        let thread = start(path.clone(), rx, channels, None, |why| panic!("{why}")).unwrap();
        for i in 0..2000 {
            // About the size of a real state message.
            let state = format!(
                r#"{{"type":"state","t":{},"mode":"standing","pad":"{}"}}"#,
                f64::from(i) * 0.02,
                "x".repeat(1200)
            );
            let t = f64::from(i) * 0.02;
            while tx.send(Update { kind: UpdateKind::State, t, text: state.clone().into() }).is_err() {
                tokio::task::yield_now().await;
            }
            if i % 50 == 0 {
                let text = r#"{"type":"event","t":1.0,"event":"motion_started"}"#.into();
                let _ = tx.send(Update { kind: UpdateKind::Event, t: 1.0, text });
            }
            tokio::task::yield_now().await;
        }
        // While it is still open, the complete chunks read.
        tokio::time::sleep(std::time::Duration::from_millis(200)).await;
        let partial = states_as_json_lines(&path).unwrap();
        assert!(partial.lines().count() >= 1000, "{} states in the complete chunks", partial.lines().count());
        drop(tx);
        tokio::task::spawn_blocking(move || thread.join().unwrap()).await.unwrap();
        let full = states_as_json_lines(&path).unwrap();
        assert_eq!(full.lines().count(), 2000, "every state once the file is finished");
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("a finished file has a summary");
        assert!(!summary.chunk_indexes.is_empty());
        assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"), "chunks are zstd-compressed");
        assert!(bytes.len() < full.len() / 4, "{} bytes on disk for {} of states", bytes.len(), full.len());
        assert!(full.lines().next().unwrap().contains(r#""t":0"#));
        assert_eq!(list(&dir).len(), 1);
        assert!(
            valid_name("session-1.mcap") && !valid_name("../x.mcap") && !valid_name("a.txt") && !valid_name(".mcap")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
