//! The gesture rules per frame, natively: the per-frame hand rules and the whole temporal
//! pipeline, on the real landmarks of `../shared/data` (the row says so when they are absent),
//! and the head rules on the generated head sequences (`pawlink_gestures::head_sim`, from the
//! face mesh that `cargo xtask setup --tests` writes).

use std::time::Instant;

use pawlink_gestures::head_sim::{FaceMesh, HELD_BACK_SEEDS, Kind, Scenario, Source, frames};
use pawlink_gestures::input::parse_line;
use pawlink_gestures::temporal::Frame;
use pawlink_gestures::{GestureConfig, Recognizer};

use crate::Row;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/hand_landmarks/real_hands_dev.jsonl");
const ROUNDS: usize = 20;
const FACE_MESH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.cache/media/head/face_mesh.json");
/// Head sequences per kind and landmark source.
const HEAD_SEEDS: u64 = 10;

/// Measure µs per frame.
pub fn measure() -> Result<Vec<Row>, String> {
    let mut rows = hand_rows();
    rows.push(head_row()?);
    Ok(rows)
}

fn hand_rows() -> Vec<Row> {
    let Ok(text) = std::fs::read_to_string(DATA) else {
        return vec![Row {
            name: "gesture rules per frame".into(),
            figure: "not measured".into(),
            notes: "../shared/data is absent".into(),
        }];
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
    vec![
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
    ]
}

/// The whole pipeline on faces only: nods, shakes and look-alikes, keypoints and mesh points.
fn head_row() -> Result<Row, String> {
    let name = "head rules per frame (native: smoothing, jitter, reversals, hold, cooldown)".to_owned();
    let Ok(text) = std::fs::read_to_string(FACE_MESH) else {
        return Ok(Row { name, figure: "not measured".into(), notes: format!("{FACE_MESH} is absent") });
    };
    let mesh = FaceMesh::from_json(&text)?;
    let mut sequences = Vec::new();
    for kind in Kind::ALL {
        for source in [Source::Keypoints, Source::Mesh] {
            for seed in HELD_BACK_SEEDS.start..HELD_BACK_SEEDS.start + HEAD_SEEDS {
                sequences.push(frames(&mesh, &Scenario::draw(kind, source, true, seed)));
            }
        }
    }
    let count: usize = sequences.iter().map(Vec::len).sum();
    let config = GestureConfig::default();
    let mut commands = 0usize;
    let start = Instant::now();
    for _ in 0..ROUNDS {
        for sequence in &sequences {
            let mut recognizer = Recognizer::new(config.clone());
            commands += sequence.iter().map(|frame| recognizer.push(frame).len()).sum::<usize>();
        }
    }
    let per_frame = start.elapsed().as_secs_f64() * 1e6 / (ROUNDS * count) as f64;
    Ok(Row {
        name,
        figure: format!("{per_frame:.2} µs"),
        notes: format!(
            "{} generated sequences ({count} faces: nods, shakes, look-alikes; keypoints and mesh points), {} commands",
            sequences.len(),
            commands / ROUNDS
        ),
    })
}
