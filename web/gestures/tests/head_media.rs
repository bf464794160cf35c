//! Head gestures made from a real face's 3-D mesh (`tests/browser/tools/make_head_media.py`,
//! written to `.cache/media/head` by `cargo xtask setup --tests`): nods and shakes at 1–2.5 Hz and
//! 10–30°, and look-alikes that must do nothing (a single look aside or down, a lean, a drift
//! across the frame), each as FaceDetector keypoints and as the 478-point mesh taken from the
//! turned mesh, and as what MediaPipe's FaceDetector found in the rendered frames. Each sequence
//! runs through the whole temporal pipeline, as `pawlink-classify --mode stream` does; it is
//! right when it produces its command (STAND for a nod, SIT for a shake) and no other, or nothing
//! for a look-alike. The target: ≥ 95 % right for each landmark source.

use std::path::PathBuf;

use pawlink_gestures::{GestureConfig, Recognizer};

fn media() -> Option<(PathBuf, serde_json::Value)> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../.cache/media/head"));
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
        eprintln!("skipped: {} has no head media (made by `cargo xtask setup --tests`)", dir.display());
        return None;
    };
    Some((dir, serde_json::from_str(&text).expect("the manifest is JSON")))
}

/// The commands a sequence file produces.
fn commands(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut recognizer = Recognizer::new(GestureConfig::default());
    recognizer.push_lines(&text).into_iter().map(|e| e.command.to_owned()).collect()
}

fn right(expected: Option<&str>, got: &[String]) -> bool {
    match expected {
        Some(c) => !got.is_empty() && got.iter().all(|g| g == c),
        None => got.is_empty(),
    }
}

#[test]
fn nods_and_shakes_of_a_real_face_are_recognised_and_look_alikes_are_not() {
    let Some((dir, manifest)) = media() else { return };
    let sequences = manifest["sequences"].as_array().expect("a list of sequences");
    assert!(sequences.len() >= 30, "the media set is incomplete");
    for source in ["keypoints", "mesh", "detected"] {
        let mut wrong = Vec::new();
        for s in sequences {
            let name = s["name"].as_str().expect("a name");
            let expected = s["command"].as_str();
            let got = commands(&dir.join(format!("{name}.{source}.jsonl")));
            if !right(expected, &got) {
                wrong.push(format!("{name}: expected {expected:?}, got {got:?}"));
            }
        }
        let rate = 1.0 - wrong.len() as f64 / sequences.len() as f64;
        eprintln!("{source}: {:.1} % of {} right; wrong: {wrong:#?}", 100.0 * rate, sequences.len());
        assert!(rate >= 0.95, "{source}: only {:.1} % right: {wrong:#?}", 100.0 * rate);
    }
}
