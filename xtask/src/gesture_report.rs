//! `cargo xtask gesture-report`: per-class precision, recall and confusion of the per-frame hand
//! rules on the real labelled landmarks in `../shared/data`, written to docs/gesture-accuracy.md:
//! once with the shipped finger network (fitted on this very set) and once cross-validated
//! (see [`crate::fit_fingers`]), which is the fairer guess of accuracy on new people.

use std::collections::BTreeMap;
use std::path::Path;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::{GestureConfig, Recognizer};

use crate::fit_fingers::{self, Row};

const OUTPUT: &str = "docs/gesture-accuracy.md";
const NONE: &str = "none";

/// confusion[truth][predicted] = count
type Confusion = BTreeMap<String, BTreeMap<String, u64>>;

/// Write the report.
pub fn report(root: &Path) -> Result<(), String> {
    let rows = fit_fingers::load(root)?;
    let config = HandConfig::default();
    let shipped: Vec<Option<&str>> = rows.iter().map(|r| r.hand.classify(&config).map(|g| g.name())).collect();
    println!("cross-validating (five fits of the finger network, a minute or two)…");
    let held_out = fit_fingers::cross_validated(&rows);
    let mut doc = format!(
        "# Gesture accuracy\n\nMade by `cargo xtask gesture-report` from the per-frame hand rules \
         (`web/gestures/src/hand.rs`, default thresholds) on the real MediaPipe landmarks of the \
         development set `{}` ({} hands). `none` is \"no gesture\"; the set's unlabelled hands \
         (pointing sideways or down, OK signs) should be `none`. The set has no thumb-up or \
         thumb-down hands.\n\n\
         ## Shipped rules\n\nThe finger network in `web/gestures/src/finger_model.rs` was fitted \
         on this set (`cargo xtask fit-fingers`), so these are in-sample figures.\n\n",
        fit_fingers::DATA,
        rows.len()
    );
    doc.push_str(&render(&confusion(&rows, &shipped)));
    doc.push_str(&format!(
        "\n## Cross-validated\n\nThe same rules with the finger network refitted {} times, each \
         time without one fifth of the set, and judged on that fifth. Frames are held out in runs \
         of {} consecutive ones: neighbouring frames of a recording are nearly the same hand, so \
         this comes closer to a new person than holding out single frames would.\n\n",
        fit_fingers::FOLDS,
        fit_fingers::RUN
    ));
    doc.push_str(&render(&confusion(&rows, &held_out)));
    doc.push_str(&head_section(root)?);
    doc.push_str(
        "\n## Real images through the page\n\nThe browser tests play real pictures through the page's \
         own pipeline (MediaPipe tasks-vision in headless Chromium, the rules as wasm) with a fake \
         camera: Debian opencv-doc's photo of an open palm sends MOVE_FWD and the simulated dog \
         walks (`tests/browser/gestures.test.mjs`); the nod video stands it up, the shake video \
         sits it down, and the look-aside, look-down, lean and drift videos send nothing \
         (`tests/browser/head.test.mjs`).\n",
    );
    std::fs::write(root.join(OUTPUT), &doc).map_err(|e| format!("cannot write {OUTPUT}: {e}"))?;
    print!("{doc}");
    println!("wrote {OUTPUT}");
    Ok(())
}

/// The head sequences made from the astronaut's turned Face Mesh (see `crate::head_media`), each
/// run through the whole temporal pipeline.
fn head_section(root: &Path) -> Result<String, String> {
    let dir = root.join(crate::head_media::HEAD_MEDIA);
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
        return Ok(
            "\n## Head gestures\n\nNot measured: run `cargo xtask setup --tests` to make the head media.\n".into()
        );
    };
    let manifest: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let sequences = manifest["sequences"].as_array().ok_or("the head manifest lists no sequences")?;
    let mut doc = format!(
        "\n## Head gestures\n\n{} sequences made by `tests/browser/tools/make_head_media.py` from a real \
         face (scikit-image's astronaut, its MediaPipe Face Mesh turned in 3-D about the neck): nods \
         and shakes at 1–2.5 Hz and 10–30°, single looks aside and down, leans and drifts, which \
         should give nothing. Each runs through the whole temporal pipeline (as `pawlink-classify \
         --mode stream`); a sequence is right when it gives its command (STAND for a nod, SIT for \
         a shake) and no other, or nothing. `keypoints` and `mesh` are the 6 FaceDetector points \
         and the 478 mesh points of the turned mesh with landmark noise; `detected` is what \
         MediaPipe FaceDetector finds in the rendered frames (real images through the real \
         detector).\n\n| source | nods right | shakes right | look-alikes quiet | wrong |\n|---|---|---|---|---|\n",
        sequences.len()
    );
    for source in ["keypoints", "mesh", "detected"] {
        let mut tally: BTreeMap<&str, (u32, u32)> = BTreeMap::new();
        let mut wrong = Vec::new();
        for s in sequences {
            let name = s["name"].as_str().unwrap_or_default();
            let expected = s["command"].as_str();
            let lines =
                std::fs::read_to_string(dir.join(format!("{name}.{source}.jsonl"))).map_err(|e| e.to_string())?;
            let got: Vec<&str> =
                Recognizer::new(GestureConfig::default()).push_lines(&lines).iter().map(|e| e.command).collect();
            let right = match expected {
                Some(c) => !got.is_empty() && got.iter().all(|g| *g == c),
                None => got.is_empty(),
            };
            let entry = tally.entry(expected.unwrap_or(NONE)).or_default();
            entry.0 += 1;
            entry.1 += u32::from(right);
            if !right {
                wrong.push(format!("{name} → {got:?}"));
            }
        }
        let cell = |k: &str| tally.get(k).map_or("—".into(), |(n, ok)| format!("{ok} / {n}"));
        let wrong = if wrong.is_empty() { "none".to_owned() } else { wrong.join(", ") };
        doc.push_str(&format!("| {source} | {} | {} | {} | {wrong} |\n", cell("STAND"), cell("SIT"), cell(NONE)));
    }
    Ok(doc)
}

fn confusion(rows: &[Row], predicted: &[Option<&str>]) -> Confusion {
    let mut table = Confusion::new();
    for (row, got) in rows.iter().zip(predicted) {
        let truth = row.label.as_deref().unwrap_or(NONE).to_owned();
        *table.entry(truth).or_default().entry(got.unwrap_or(NONE).to_owned()).or_default() += 1;
    }
    table
}

fn render(confusion: &Confusion) -> String {
    let mut columns: Vec<String> = confusion.values().flat_map(|m| m.keys().cloned()).collect();
    columns.sort();
    columns.dedup();
    let mut doc = String::from("| class | frames | recall | precision |\n|---|---|---|---|\n");
    for (truth, row) in confusion {
        let n: u64 = row.values().sum();
        let right = row.get(truth).copied().unwrap_or(0);
        let predicted_as: u64 = confusion.values().map(|r| r.get(truth).copied().unwrap_or(0)).sum();
        let precision = if predicted_as == 0 {
            "—".to_owned()
        } else {
            format!("{:.1} %", 100.0 * right as f64 / predicted_as as f64)
        };
        doc.push_str(&format!("| {truth} | {n} | {:.1} % | {precision} |\n", 100.0 * right as f64 / n as f64));
    }
    doc.push_str("\nConfusion (rows: label, columns: the rules' answer):\n\n| label |");
    for c in &columns {
        doc.push_str(&format!(" {c} |"));
    }
    doc.push_str(&format!("\n|---|{}\n", "---|".repeat(columns.len())));
    for (truth, row) in confusion {
        doc.push_str(&format!("| {truth} |"));
        for c in &columns {
            doc.push_str(&format!(" {} |", row.get(c).copied().unwrap_or(0)));
        }
        doc.push('\n');
    }
    doc
}
