//! `cargo xtask fit-fingers [--cv]`: fit the digit networks of the hand rules
//! (`web/gestures/src/fingers.rs`) on every labelled set of real landmarks in `../shared/data`
//! ([`SETS`]) and write their weights to `web/gestures/src/finger_model.rs`.
//! `cargo xtask gesture-report` judges the same recipe fitted on all the sources but one, for
//! each source in turn.
//!
//! Each labelled hand implies its digits' states ([`implied_digits`]): an open palm has all five
//! extended, a "four" all but the thumb, a fist none, a thumb up or down only the thumb, a pointer
//! (up, sideways or down) the index (its thumb is not known), an L the index and the thumb, a
//! victory sign the index and middle, and so on; the index and thumb of an OK sign or a pinch
//! touch, neither extended nor flexed, and are fitted to the middle of the scale, so that the
//! rules read them as unsure. Every hand is also seen [`AUGMENTED`] more times, each squeezed or
//! stretched to a random 0.5–2 of its width (landmarks normalised by a frame whose aspect is not
//! known) and with landmark jitter of up to 2 % of its palm size. The networks are fitted
//! with minibatch Adam on the masked logistic loss ([`crate::mlp_fit`]) from fixed seeds, so the
//! same data gives the same weights. `--cv` first reports a five-fold cross-validation in which
//! frames are held out in runs of 40 consecutive ones.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::fingers::{DIGITS, FINGER_INPUTS, FingerNet, INPUTS, Mlp, THUMB_FEATURES, features};
use pawlink_gestures::input::parse_line;
use pawlink_gestures::{Hand, P};

use crate::mlp_fit::{self, Rng};

/// The labelled sets, relative to the repository (`../shared`; see its README).
pub const DATA_DIR: &str = "../shared/data/hand_landmarks";
/// Every labelled set (see their README).
pub const SETS: [&str; 4] = [
    "real_hands_dev.jsonl",
    "baron105_hand-gestures-on-raspberry-pi.jsonl",
    "abhiramvad_hand-gesture-recognition-mediapipe.jsonl",
    "adiossora_focus.jsonl",
];
const OUTPUT: &str = "web/gestures/src/finger_model.rs";
/// Augmented copies of every hand in a fit.
pub const AUGMENTED: usize = 4;
/// The widest squeeze or stretch of a copy's width.
const MAX_SQUEEZE: f64 = 2.0;
/// The largest landmark jitter of a copy, in palm sizes (standard deviation per coordinate).
const MAX_JITTER: f64 = 0.02;
const SEED: u64 = 0x5eed_f1a9;
/// Cross-validation folds.
pub const FOLDS: usize = 5;
/// Consecutive frames held out together.
pub const RUN: usize = 40;

/// One labelled hand.
pub struct Row {
    /// The hand.
    pub hand: Hand,
    /// Its label (`None`: none of the five gestures).
    pub label: Option<String>,
    /// Where it was recorded (the `source` field: one project, its people and camera).
    pub source: String,
    /// What the hand shows: the label, or for the others the shape (`victory`, `OK`, …).
    pub shape: String,
    /// Its recording session: a run of consecutive rows of one class in its source's file
    /// (neighbouring rows are near-copies, so sessions, not rows, are the independent samples).
    pub session: usize,
    /// Digit states implied by the shape: 1 extended, 0 flexed, 0.5 neither, `None` unknown.
    digits: [Option<f64>; DIGITS],
}

/// Fit, optionally cross-validate, and write the weights.
pub fn fit(root: &Path, args: &[String]) -> Result<(), String> {
    let cv = match args {
        [] => false,
        [flag] if flag == "--cv" => true,
        _ => return Err("usage: cargo xtask fit-fingers [--cv]".into()),
    };
    let rows = load(root)?;
    if cv {
        println!("{FOLDS}-fold cross-validation (runs of {RUN} frames held out):");
        print_table(&rows, &(0..rows.len()).collect::<Vec<_>>(), &cross_validated(&rows));
    }
    let all: Vec<usize> = (0..rows.len()).collect();
    let net = train(&rows, &all);
    println!("fitted on all {} hands:", rows.len());
    print_confusion(&rows, &all, &net);
    let path = root.join(OUTPUT);
    std::fs::write(&path, render(&net)).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("wrote {OUTPUT}; run `cargo xtask gesture-report` to refresh docs/gesture-accuracy.md");
    Ok(())
}

/// Every labelled set, each hand with its shape, session and the finger states its shape
/// implies.
pub fn load(root: &Path) -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    let mut session = 0;
    for set in SETS {
        let path = root.join(DATA_DIR).join(set);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e} (it lives in ../shared)", path.display()))?;
        let mut previous: Option<(String, String, u64)> = None;
        for line in text.lines() {
            let value: serde_json::Value = serde_json::from_str(line).map_err(|e| e.to_string())?;
            let frame = parse_line(line).map_err(|e| format!("unusable line in {set}: {e}"))?;
            let hand = frame.hand.ok_or_else(|| format!("a line of {set} has no hand"))?;
            let label = value["label"].as_str().map(str::to_owned);
            let source = value["source"].as_str().unwrap_or("").to_owned();
            let shape = shape_of(&value);
            let row_number = value["row"].as_u64().unwrap_or(0);
            let class = value["class"].as_str().unwrap_or(&shape).to_owned();
            let continues =
                previous.as_ref().is_some_and(|(s, c, r)| *s == source && *c == class && row_number == r + 1);
            if !continues {
                session += 1;
            }
            previous = Some((source.clone(), class, row_number));
            let digits = implied_digits(&shape, &source);
            rows.push(Row { hand, label, source, shape, session, digits });
        }
    }
    Ok(rows)
}

/// What a labelled line shows: its label, or the shape its source's class names (see the sets'
/// README), under one name across sources.
fn shape_of(value: &serde_json::Value) -> String {
    if let Some(label) = value["label"].as_str() {
        return label.to_owned();
    }
    let source = value["source"].as_str().unwrap_or("");
    let class = value["class"].as_str().unwrap_or("");
    let shape = match (source, class) {
        ("kinivi", _) | (_, "ok") => "OK",
        ("kazuhito00", _) | (_, "pointing" | "One" | "Left" | "Right") => "pointing sideways or down",
        (_, "victory" | "Peace") => "victory",
        (_, "yo") => "yo",
        (_, "call_me") => "call me",
        (_, "pinch") => "pinch",
        (_, "horns") => "horns",
        (_, "Four") => "four",
        (_, "Three") => "three",
        (_, "Gun") => "L-shape",
        (_, "Rock") => "rock",
        _ => class,
    };
    shape.to_owned()
}

/// Digit states (index, middle, ring, little, thumb) a shape implies, where its source says:
/// 1 extended, 0 flexed, 0.5 touching another digit (neither).
fn implied_digits(shape: &str, source: &str) -> [Option<f64>; DIGITS] {
    let (e, f, half, unknown) = (Some(1.0), Some(0.0), Some(0.5), None);
    match (shape, source) {
        ("OPEN_PALM", _) => [e; DIGITS],
        ("four", _) => [e, e, e, e, f],
        ("FIST", _) => [f; DIGITS],
        ("THUMB_UP" | "THUMB_DOWN", _) => [f, f, f, f, e],
        ("POINTING_UP" | "pointing sideways or down", _) => [e, f, f, f, unknown],
        ("L-shape", _) => [e, f, f, f, e],
        // The index curled onto the thumb, the other three extended.
        ("OK", _) => [half, e, e, e, half],
        // Thumb and index tips together; the other fingers as the person holds them.
        ("pinch", _) => [half, unknown, unknown, unknown, half],
        ("victory", _) => [e, e, f, f, unknown],
        ("yo" | "rock", _) => [e, f, f, e, e],
        ("horns", _) => [e, f, f, e, f],
        ("call me", _) => [f, f, f, e, e],
        // adiossora's Three is index, middle and ring; abhiramvad does not say which three.
        ("three", "adiossora") => [e, e, e, f, f],
        _ => [unknown; DIGITS],
    }
}

/// A copy of `hand` with its width scaled by `squeeze` and every coordinate jittered by
/// `jitter` palm sizes (standard deviation).
fn augmented(hand: &Hand, squeeze: f64, jitter: f64, rng: &mut Rng) -> Option<Hand> {
    let sigma = jitter * hand.palm();
    let points =
        hand.points().iter().map(|p| P { x: p.x * squeeze + sigma * rng.normal(), y: p.y + sigma * rng.normal() });
    Hand::new(points.collect()).ok()
}

/// The features and digit targets of the rows `subset`, each with its augmented copies.
fn samples(rows: &[Row], subset: &[usize]) -> Vec<([f64; INPUTS], [Option<f64>; DIGITS])> {
    let mut rng = Rng::new(SEED);
    let mut out = Vec::with_capacity(subset.len() * (AUGMENTED + 1));
    for &i in subset {
        out.push((features(&rows[i].hand), rows[i].digits));
        for _ in 0..AUGMENTED {
            let squeeze = MAX_SQUEEZE.powf(rng.symmetric(1.0));
            let jitter = MAX_JITTER * rng.unit();
            if let Some(h) = augmented(&rows[i].hand, squeeze, jitter, &mut rng) {
                out.push((features(&h), rows[i].digits));
            }
        }
    }
    out
}

/// A network with every weight zero (a placeholder until it is fitted).
fn blank<const I: usize>() -> Mlp<I> {
    Mlp { w1: [[0.0; I]; _], b1: [0.0; _], w2: [0.0; _], b2: 0.0 }
}

/// Fit both digit networks on the rows `subset` (each also augmented).
pub fn train(rows: &[Row], subset: &[usize]) -> FingerNet {
    let data = samples(rows, subset);
    let n = data.len() as f64;
    let mean: [f64; INPUTS] = std::array::from_fn(|k| data.iter().map(|(x, _)| x[k]).sum::<f64>() / n);
    let scale: [f64; INPUTS] =
        std::array::from_fn(|k| (data.iter().map(|(x, _)| (x[k] - mean[k]).powi(2)).sum::<f64>() / n).sqrt().max(1e-6));
    let mut net = FingerNet { mean, scale, finger: blank(), thumb: blank() };
    let mut fingers: Vec<([f64; FINGER_INPUTS], f64)> = Vec::new();
    let mut thumbs: Vec<([f64; THUMB_FEATURES], f64)> = Vec::new();
    for (x, digits) in &data {
        let inputs = net.inputs(x);
        for (f, target) in digits[..4].iter().enumerate() {
            if let Some(t) = target {
                fingers.push((inputs.fingers[f], *t));
            }
        }
        if let Some(t) = digits[4] {
            thumbs.push((inputs.thumb, t));
        }
    }
    net.finger = mlp_fit::fit(&fingers, SEED);
    net.thumb = mlp_fit::fit(&thumbs, SEED + 1);
    net
}

/// Each hand's gesture according to a network fitted without its fold.
pub fn cross_validated(rows: &[Row]) -> Vec<Option<&'static str>> {
    let fold = |i: usize| (i / RUN) % FOLDS;
    let config = HandConfig::default();
    let mut predicted = vec![None; rows.len()];
    for k in 0..FOLDS {
        let train_rows: Vec<usize> = (0..rows.len()).filter(|&i| fold(i) != k).collect();
        let net = train(rows, &train_rows);
        for i in (0..rows.len()).filter(|&i| fold(i) == k) {
            predicted[i] = rows[i].hand.classify_with(&config, &net).map(|g| g.name());
        }
    }
    predicted
}

fn print_confusion(rows: &[Row], subset: &[usize], net: &FingerNet) {
    let config = HandConfig::default();
    let predicted: Vec<Option<&'static str>> =
        rows.iter().map(|r| r.hand.classify_with(&config, net).map(|g| g.name())).collect();
    print_table(rows, subset, &predicted);
}

fn print_table(rows: &[Row], subset: &[usize], predicted: &[Option<&'static str>]) {
    let mut table: BTreeMap<&str, BTreeMap<&str, u32>> = BTreeMap::new();
    for &i in subset {
        let truth = rows[i].label.as_deref().unwrap_or("none");
        *table.entry(truth).or_default().entry(predicted[i].unwrap_or("none")).or_default() += 1;
    }
    for (truth, row) in &table {
        let n: u32 = row.values().sum();
        let right = row.get(truth).copied().unwrap_or(0);
        println!("  {truth:12} {:5.1} % of {n:5}  {row:?}", 100.0 * f64::from(right) / f64::from(n));
    }
}

/// A row of numbers as Rust literals.
fn render_row(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ")
}

/// One network as the `name: Mlp { … },` field of `finger_model.rs`.
fn render_mlp<const I: usize>(name: &str, net: &Mlp<I>) -> String {
    let mut s = format!("    {name}: Mlp {{\n        w1: [\n");
    for r in &net.w1 {
        let _ = writeln!(s, "            [{}],", render_row(r));
    }
    let _ = writeln!(
        s,
        "        ],\n        b1: [{}],\n        w2: [{}],\n        b2: {:e},\n    }},",
        render_row(&net.b1),
        render_row(&net.w2),
        net.b2
    );
    s
}

fn render(net: &FingerNet) -> String {
    let mut s = String::from(
        "//! Weights of the digit networks ([`crate::fingers`]), written by `cargo xtask fit-fingers`\n\
         //! from the labelled sets in `../shared/data/hand_landmarks`. Do not edit by hand: refit\n\
         //! instead.\n\n\
         use crate::fingers::{FingerNet, Mlp};\n\n\
         /// The fitted networks.\n\
         pub(crate) const NET: FingerNet = FingerNet {\n",
    );
    let _ = writeln!(s, "    mean: [{}],", render_row(&net.mean));
    let _ = writeln!(s, "    scale: [{}],", render_row(&net.scale));
    s.push_str(&render_mlp("finger", &net.finger));
    s.push_str(&render_mlp("thumb", &net.thumb));
    s.push_str("};\n");
    s
}
