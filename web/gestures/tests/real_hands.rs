//! The shipped hand rules on the real MediaPipe landmarks of `../shared/data/hand_landmarks`,
//! as recorded and as real cameras would change them.
//!
//! The digit networks are fitted on these very sets (`cargo xtask fit-fingers`), so the first
//! test is in-sample: a guard that a change to the rules or a refit does not lose what the
//! recorded figures in docs/gesture-accuracy.md say; how the rules do for new people is the
//! leave-one-source-out table there (`cargo xtask gesture-report`). The second test asks that
//! what cameras do to landmarks — the other hand, a tilted hand, a frame of unknown aspect,
//! jitter, no z — changes the reading little.

use std::collections::BTreeMap;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::input::parse_line;
use pawlink_gestures::{Hand, P};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/hand_landmarks");
const SETS: [&str; 4] = [
    "real_hands_dev.jsonl",
    "baron105_hand-gestures-on-raspberry-pi.jsonl",
    "abhiramvad_hand-gesture-recognition-mediapipe.jsonl",
    "adiossora_focus.jsonl",
];
/// Gestures whose meaning depends on which way is up (not turned in the augmentation), and the
/// shapes that differ from one only by direction.
const DIRECTIONAL: [&str; 3] = ["POINTING_UP", "THUMB_UP", "THUMB_DOWN"];

/// One labelled hand: its landmarks, its label (`None`: no gesture), and whether its shape is
/// defined by a direction (a pointer or a thumb, whichever way it points).
struct Row {
    points: Vec<P>,
    label: Option<String>,
    directional: bool,
}

fn rows() -> Option<Vec<Row>> {
    let mut rows = Vec::new();
    for set in SETS {
        let path = format!("{DIR}/{set}");
        let Ok(text) = std::fs::read_to_string(&path) else {
            eprintln!("skipped: {path} is absent (test data lives in ../shared)");
            return None;
        };
        for line in text.lines() {
            let value: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
            let hand = parse_line(line).expect("the labelled sets are well formed").hand.expect("a hand");
            let label = value["label"].as_str().map(str::to_owned);
            let pointer = value["note"].is_string() || value["source"] == "kazuhito00";
            let directional =
                label.as_deref().is_some_and(|l| DIRECTIONAL.contains(&l)) || (label.is_none() && pointer);
            rows.push(Row { points: hand.points().to_vec(), label, directional });
        }
    }
    Some(rows)
}

/// Per label (or "other shapes"): frames, and frames read right (its gesture, or none).
fn score(rows: &[Row], mut read: impl FnMut(&Row) -> Option<String>) -> BTreeMap<String, (u32, u32)> {
    let mut seen: BTreeMap<String, (u32, u32)> = BTreeMap::new();
    for row in rows {
        let got = read(row);
        let entry = seen.entry(row.label.clone().unwrap_or_else(|| "other shapes".into())).or_default();
        entry.0 += 1;
        entry.1 += u32::from(got == row.label);
    }
    seen
}

fn rate((n, right): (u32, u32)) -> f64 {
    f64::from(right) / f64::from(n.max(1))
}

fn classify(points: Vec<P>) -> Option<String> {
    Hand::new(points).ok().and_then(|h| h.classify(&HandConfig::default())).map(|g| g.name().to_owned())
}

#[test]
fn a_gesture_is_seldom_read_as_another_gesture() {
    let Some(rows) = rows() else { return };
    // Worse than a miss: the dog does something else. In sample, fists read as another gesture
    // were 5.6 % before the knuckle-line rule (mostly a thumb up: a thumb laid beside an upright
    // fist), 1.9 % after; every other gesture is under 1 %.
    let mut other: BTreeMap<&str, (u32, u32)> = BTreeMap::new();
    for row in &rows {
        let Some(label) = row.label.as_deref() else { continue };
        let got = classify(row.points.clone());
        let entry = other.entry(label).or_default();
        entry.0 += 1;
        entry.1 += u32::from(got.is_some_and(|g| g != label));
    }
    for (class, counts) in other {
        eprintln!("{class}: {:.1} % read as another gesture", 100.0 * rate(counts));
        assert!(rate(counts) <= 0.025, "{class}: {:.1} % read as another gesture", 100.0 * rate(counts));
    }
}

#[test]
fn every_class_holds_its_recorded_in_sample_figure() {
    let Some(rows) = rows() else { return };
    let seen = score(&rows, |r| classify(r.points.clone()));
    // In-sample guards, a little under the figures of docs/gesture-accuracy.md (not the targets:
    // those are judged leave-one-source-out).
    let floors = [
        ("OPEN_PALM", 0.93),
        ("FIST", 0.85),
        ("POINTING_UP", 0.95),
        ("THUMB_UP", 0.94),
        ("THUMB_DOWN", 0.92),
        ("other shapes", 0.95),
    ];
    for (class, floor) in floors {
        eprintln!("{class}: {:.1} % right of {}", 100.0 * rate(seen[class]), seen[class].0);
        assert!(rate(seen[class]) >= floor, "{class}: {:.3} under its floor {floor}", rate(seen[class]));
    }
}

/// A small deterministic generator (xorshift64), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// `points` as another camera could give them: mirrored (the other hand), turned by `turn_deg`
/// about the hand's centre, the width scaled by `squeeze`, and every coordinate moved by up to
/// `jitter` of the hand's size.
fn as_seen(points: &[P], turn_deg: f64, squeeze: f64, jitter: f64, rng: &mut Rng) -> Vec<P> {
    let n = points.len() as f64;
    let centre = P { x: points.iter().map(|p| p.x).sum::<f64>() / n, y: points.iter().map(|p| p.y).sum::<f64>() / n };
    let size = points.iter().map(|p| p.dist(centre)).fold(0.0, f64::max);
    let (s, c) = turn_deg.to_radians().sin_cos();
    points
        .iter()
        .map(|p| {
            let (x, y) = (centre.x - p.x, p.y - centre.y);
            let (x, y) = (c * x - s * y, s * x + c * y);
            let mut wobble = || jitter * size * rng.between(-1.0, 1.0);
            P { x: 0.5 + squeeze * x + wobble(), y: 0.5 + y + wobble() }
        })
        .collect()
}

#[test]
fn other_hands_tilts_aspects_jitter_and_no_z_change_the_reading_little() {
    let Some(rows) = rows() else { return };
    let recorded = score(&rows, |r| classify(r.points.clone()));
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let augmented = score(&rows, |r| {
        // A tilt changes the meaning of a pointer or a thumb, and so does a strong squeeze (a
        // pointer 40° from vertical squeezed to half its width is 23°, stretched to twice 59°):
        // those are not turned, and squeezed only as a 4:3 frame read as square would be (the
        // page gives the rules the frame's aspect).
        let turn = if r.directional { 0.0 } else { rng.between(-30.0, 30.0) };
        let widest: f64 = if r.directional { 4.0 / 3.0 } else { 2.0 };
        let squeeze = widest.powf(rng.between(-1.0, 1.0));
        let jitter = rng.between(0.01, 0.02);
        let points = as_seen(&r.points, turn, squeeze, jitter, &mut rng);
        // Without z, through the input format the page and pawlink-classify use.
        let hand: Vec<String> = points.iter().map(|p| format!("[{},{}]", p.x, p.y)).collect();
        let line = format!(r#"{{"t_ms":0,"hand":[{}]}}"#, hand.join(","));
        let hand = parse_line(&line).expect("a well-formed line").hand.expect("a hand");
        hand.classify(&HandConfig::default()).map(|g| g.name().to_owned())
    });
    for (class, counts) in &recorded {
        let (before, after) = (rate(*counts), rate(augmented[class]));
        eprintln!(
            "{class}: {:.1} % right as recorded, {:.1} % as another camera sees it",
            100.0 * before,
            100.0 * after
        );
        assert!(after >= before - 0.03, "{class}: {:.1} % → {:.1} %", 100.0 * before, 100.0 * after);
    }
}
