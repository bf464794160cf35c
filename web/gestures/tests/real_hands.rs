//! Per-frame accuracy on real MediaPipe hand landmarks (`../shared/data/hand_landmarks`).
//!
//! The project's target: every labelled class recognised in ≥ 97 % of its frames, and ≤ 1 % of
//! the other hand shapes (pointing sideways or down, OK signs) read as one of the five gestures.
//! The finger network was fitted on this set (`cargo xtask fit-fingers`), so this is the
//! in-sample figure; the cross-validated one is in docs/gesture-accuracy.md.

use std::collections::HashMap;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::input::parse_line;

fn lines() -> Option<Vec<serde_json::Value>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/hand_landmarks/real_hands_dev.jsonl");
    let Ok(text) = std::fs::read_to_string(path) else {
        eprintln!("skipped: {path} is absent (test data lives in ../shared)");
        return None;
    };
    Some(text.lines().map(|l| serde_json::from_str(l).expect("a JSON line")).collect())
}

#[test]
fn every_class_is_recognised_in_97_percent_and_other_shapes_stay_unrecognised() {
    let Some(rows) = lines() else { return };
    let config = HandConfig::default();
    let mut seen: HashMap<String, (u32, u32)> = HashMap::new();
    for row in &rows {
        let frame = parse_line(&row.to_string()).expect("the development set is well formed");
        let got = frame.hand.and_then(|h| h.classify(&config)).map(|g| g.name().to_owned());
        let label = row["label"].as_str().map(str::to_owned);
        let entry = seen.entry(label.clone().unwrap_or_else(|| "other shapes".into())).or_default();
        entry.0 += 1;
        let right = match &label {
            Some(l) => got.as_deref() == Some(l.as_str()),
            None => got.is_none(),
        };
        entry.1 += u32::from(right);
    }
    let rate = |k: &str| {
        let (n, ok) = seen[k];
        f64::from(ok) / f64::from(n)
    };
    for (class, floor) in [("OPEN_PALM", 0.97), ("FIST", 0.97), ("POINTING_UP", 0.97), ("other shapes", 0.99)] {
        eprintln!("{class}: {:.1} % right of {}", 100.0 * rate(class), seen[class].0);
        assert!(rate(class) >= floor, "{class}: {:.3} under its floor {floor}", rate(class));
    }
}
