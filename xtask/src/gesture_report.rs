//! `cargo xtask gesture-report`: per-class precision, recall and confusion of the per-frame hand
//! rules on the real labelled landmarks in `../shared/data`, written to docs/gesture-accuracy.md.

use std::collections::BTreeMap;
use std::path::Path;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::input::parse_line;

const DATA: &str = "../shared/data/hand_landmarks/real_hands_dev.jsonl";
const OUTPUT: &str = "docs/gesture-accuracy.md";
const NONE: &str = "none";

/// Write the report.
pub fn report(root: &Path) -> Result<(), String> {
    let path = root.join(DATA);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e} (it lives in ../shared)", path.display()))?;
    let config = HandConfig::default();
    // confusion[truth][predicted] = count
    let mut confusion: BTreeMap<String, BTreeMap<String, u64>> = BTreeMap::new();
    for line in text.lines() {
        let row: serde_json::Value = serde_json::from_str(line).map_err(|e| e.to_string())?;
        let frame = parse_line(line).map_err(|e| format!("unusable line in {DATA}: {e}"))?;
        let predicted = frame.hand.and_then(|h| h.classify(&config)).map_or(NONE, |g| g.name());
        let truth = row["label"].as_str().unwrap_or(NONE).to_owned();
        *confusion.entry(truth).or_default().entry(predicted.to_owned()).or_default() += 1;
    }
    let mut columns: Vec<String> = confusion.values().flat_map(|m| m.keys().cloned()).collect();
    columns.sort();
    columns.dedup();
    let mut doc = String::from(
        "# Gesture accuracy\n\nMade by `cargo xtask gesture-report` from the per-frame hand rules \
         (`web/gestures/src/hand.rs`, default thresholds) on the real MediaPipe landmarks of the \
         development set `../shared/data/hand_landmarks/real_hands_dev.jsonl`. `none` is \"no \
         gesture\"; the set's unlabelled hands (pointing sideways or down, OK signs) should be \
         `none`. The set has no thumb-up or thumb-down hands.\n\n## Per class\n\n\
         | class | frames | recall | precision |\n|---|---|---|---|\n",
    );
    for (truth, row) in &confusion {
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
    doc.push_str("\n## Confusion (rows: label, columns: rules' answer)\n\n| label |");
    for c in &columns {
        doc.push_str(&format!(" {c} |"));
    }
    doc.push_str(&format!("\n|---|{}\n", "---|".repeat(columns.len())));
    for (truth, row) in &confusion {
        doc.push_str(&format!("| {truth} |"));
        for c in &columns {
            doc.push_str(&format!(" {} |", row.get(c).copied().unwrap_or(0)));
        }
        doc.push('\n');
    }
    std::fs::write(root.join(OUTPUT), &doc).map_err(|e| format!("cannot write {OUTPUT}: {e}"))?;
    print!("{doc}");
    println!("wrote {OUTPUT}");
    Ok(())
}
