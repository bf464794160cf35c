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

/// Median length of the thumb's three segments (CMC–MCP, MCP–IP, IP–tip) in palm sizes, over the
/// real open palms of the set (their thumbs are extended).
fn thumb_segments(hands: &[&pawlink_gestures::Hand]) -> [f64; 3] {
    std::array::from_fn(|k| {
        let mut lengths: Vec<f64> = hands.iter().map(|h| h.dist(1 + k, 2 + k)).collect();
        lengths.sort_by(f64::total_cmp);
        lengths[lengths.len() / 2]
    })
}

/// A thumb-up (or thumb-down) hand made from a real fist: the fist turned on its side (the
/// wrist → middle-MCP axis level, the index side up for a thumb up, down for a thumb down) and
/// its thumb straightened from its own CMC, straight up (down) with real segment lengths.
fn thumb_from_fist(fist: &pawlink_gestures::Hand, segments: [f64; 3], up: bool) -> pawlink_gestures::Hand {
    use pawlink_gestures::P;
    let p = |i: usize| fist.point(i);
    let axis = p(0).to(p(9));
    let turn = |angle: f64| {
        let (s, c) = angle.sin_cos();
        let pts: Vec<P> = fist
            .points()
            .iter()
            .map(|q| {
                let v = p(0).to(*q);
                P { x: c * v.x - s * v.y, y: s * v.x + c * v.y }
            })
            .collect();
        pts
    };
    // Level the axis one way or the other; keep the turn with the index side where it belongs.
    let level = -axis.y.atan2(axis.x);
    let mut pts = turn(level);
    let index_above = pts[5].y < pts[17].y;
    if index_above != up {
        pts = turn(level + std::f64::consts::PI);
    }
    let dir = if up { -1.0 } else { 1.0 };
    let mut at = pts[1];
    for (k, len) in segments.iter().enumerate() {
        at = P { x: at.x, y: at.y + dir * len * fist.palm() };
        pts[2 + k] = at;
    }
    pawlink_gestures::Hand::new(pts).expect("a hand")
}

#[test]
fn thumbs_up_and_down_made_from_real_fists_are_recognised() {
    let Some(rows) = lines() else { return };
    let config = HandConfig::default();
    let hands: Vec<(Option<String>, pawlink_gestures::Hand)> = rows
        .iter()
        .map(|row| {
            let frame = parse_line(&row.to_string()).expect("well formed");
            (row["label"].as_str().map(str::to_owned), frame.hand.expect("a hand"))
        })
        .collect();
    let palms: Vec<_> = hands.iter().filter(|(l, _)| l.as_deref() == Some("OPEN_PALM")).map(|(_, h)| h).collect();
    let segments = thumb_segments(&palms);
    let fists: Vec<_> = hands.iter().filter(|(l, _)| l.as_deref() == Some("FIST")).map(|(_, h)| h).collect();
    for (up, gesture) in [(true, pawlink_gestures::Gesture::ThumbUp), (false, pawlink_gestures::Gesture::ThumbDown)] {
        let right =
            fists.iter().filter(|f| thumb_from_fist(f, segments, up).classify(&config) == Some(gesture)).count();
        let rate = right as f64 / fists.len() as f64;
        eprintln!(
            "{gesture:?} from {} real fists (thumb segments {segments:.2?} palms): {:.1} %",
            fists.len(),
            100.0 * rate
        );
        assert!(rate >= 0.95, "{gesture:?}: {:.1} %", 100.0 * rate);
    }
}
