//! `pawlink-classify --mode frames|stream [--input FILE]`: offline gesture recognition on JSON
//! lines of landmarks (standard input when no file).
//!
//! - `frames`: every line on its own, one output line per input line, in order:
//!   `{"t_ms":T,"gesture":NAME|null}`, with `"error":REASON` for a malformed line;
//! - `stream`: the whole temporal pipeline, as the page runs it; one line per emitted command:
//!   `{"t_ms":T,"command":C,"gesture":NAME}`.
//!
//! Counts (lines, per gesture, errors by reason) go to standard error.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::process::ExitCode;

use pawlink_gestures::input::parse_line;
use pawlink_gestures::{GestureConfig, Recognizer};
use serde_json::json;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let mode = value("--mode").unwrap_or_default();
    if mode != "frames" && mode != "stream" {
        eprintln!("usage: pawlink-classify --mode frames|stream [--input FILE]");
        return ExitCode::FAILURE;
    }
    let reader: Box<dyn BufRead> = match value("--input") {
        Some(path) => match std::fs::File::open(&path) {
            Ok(file) => Box::new(BufReader::new(file)),
            Err(e) => {
                eprintln!("pawlink-classify: cannot open {path}: {e}");
                return ExitCode::FAILURE;
            }
        },
        None => Box::new(BufReader::new(std::io::stdin())),
    };
    let config = GestureConfig::default();
    let mut recognizer = Recognizer::new(config.clone());
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for line in reader.lines() {
        let Ok(line) = line else { break };
        *counts.entry("lines".into()).or_default() += 1;
        let frame = parse_line(&line);
        let printed = match (mode.as_str(), frame) {
            ("frames", Ok(frame)) => {
                let gesture = frame.hand.as_ref().and_then(|h| h.classify(&config.hand));
                *counts.entry(gesture.map_or("none", |g| g.name()).to_owned()).or_default() += 1;
                writeln!(out, "{}", json!({"t_ms": frame.t_ms, "gesture": gesture.map(|g| g.name())}))
            }
            ("frames", Err(e)) => {
                *counts.entry(format!("error: {e}")).or_default() += 1;
                let t = serde_json::from_str::<serde_json::Value>(&line).ok().and_then(|v| v["t_ms"].as_f64());
                writeln!(out, "{}", json!({"t_ms": t, "gesture": null, "error": e.to_string()}))
            }
            (_, Ok(frame)) => {
                let mut result = Ok(());
                for e in recognizer.push(&frame) {
                    *counts.entry(e.gesture.name().to_owned()).or_default() += 1;
                    result =
                        writeln!(out, "{}", json!({"t_ms": e.t_ms, "command": e.command, "gesture": e.gesture.name()}));
                }
                result
            }
            (_, Err(e)) => {
                *counts.entry(format!("skipped: {e}")).or_default() += 1;
                Ok(())
            }
        };
        if printed.is_err() {
            break;
        }
    }
    let _ = out.flush();
    for (what, n) in counts {
        eprintln!("{what}: {n}");
    }
    ExitCode::SUCCESS
}
