//! The gesture rules per frame, natively: the per-frame hand rules and the whole temporal
//! pipeline, on the real landmarks of `../shared/data` (the row says so when they are absent).

use std::time::Instant;

use pawlink_gestures::input::parse_line;
use pawlink_gestures::temporal::Frame;
use pawlink_gestures::{GestureConfig, Recognizer};

use crate::Row;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/hand_landmarks/real_hands_dev.jsonl");
const ROUNDS: usize = 20;

/// Measure µs per frame.
pub fn measure() -> Result<Vec<Row>, String> {
    let Ok(text) = std::fs::read_to_string(DATA) else {
        return Ok(vec![Row {
            name: "gesture rules per frame".into(),
            figure: "not measured".into(),
            notes: "../shared/data is absent".into(),
        }]);
    };
    let frames: Vec<Frame> = text.lines().filter_map(|l| parse_line(l).ok()).collect();
    let config = GestureConfig::default();
    let start = Instant::now();
    let mut found = 0usize;
    for _ in 0..ROUNDS {
        for frame in &frames {
            found += usize::from(frame.hand.as_ref().and_then(|h| h.classify(&config.hand)).is_some());
        }
    }
    let per_frame = start.elapsed().as_secs_f64() * 1e6 / (ROUNDS * frames.len()) as f64;
    let mut recognizer = Recognizer::new(config);
    let start = Instant::now();
    for round in 0..ROUNDS {
        for (k, frame) in frames.iter().enumerate() {
            let t_ms = ((round * frames.len() + k) as f64) * 33.3;
            let _ = recognizer.push(&Frame { t_ms, ..frame.clone() });
        }
    }
    let pipeline = start.elapsed().as_secs_f64() * 1e6 / (ROUNDS * frames.len()) as f64;
    Ok(vec![
        Row {
            name: "hand rules per frame (native)".into(),
            figure: format!("{per_frame:.2} µs"),
            notes: format!("{} real hands × {ROUNDS}, {} classified as a gesture", frames.len(), found / ROUNDS),
        },
        Row {
            name: "gesture pipeline per frame (native: smoothing, rules, hold, cooldown)".into(),
            figure: format!("{pipeline:.2} µs"),
            notes: "the same frames as one stream at 30 fps".into(),
        },
    ])
}
