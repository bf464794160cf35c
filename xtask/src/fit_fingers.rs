//! `cargo xtask fit-fingers [--cv]`: fit the finger-extension network of the hand rules
//! (`web/gestures/src/fingers.rs`) on the labelled real landmarks of the shipped set
//! ([`SHIPPED_SET`] in `../shared/data`) and write its weights to
//! `web/gestures/src/finger_model.rs`. [`load`] reads every labelled set: the others judge the
//! shipped network, and `cargo xtask gesture-report` judges the same recipe fitted on all the
//! sets but one, for each source in turn. (Fitted on all the sets, the network reads the new
//! negative shapes far better but drops the first set's fists to 96.6 % and fails the thumbs
//! made from them: the rules around it need work first; see docs/gesture-accuracy.md.)
//!
//! Each labelled hand implies its fingers' states: an open palm or a "four" has all four
//! extended, a fist or a thumb none, a pointer (up, sideways or down) or an L only the index,
//! an OK sign all but the index, a victory sign the index and middle, and so on
//! ([`implied_fingers`]). Hands are
//! also seen squeezed to 0.56 and 0.75 and stretched to 1.33 and 1.78 of their width (landmarks
//! normalised by a 16:9 or 4:3 frame whose size is not known). The network is
//! trained full-batch with Adam on the masked logistic loss, from a fixed seed, so the same data
//! gives the same weights. `--cv` first reports a five-fold cross-validation in which frames are
//! held out in runs of 40 consecutive ones (neighbouring frames of one recording are nearly
//! identical, so holding out single frames would flatter the figure).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::fingers::{FingerNet, HIDDEN, INPUTS, features};
use pawlink_gestures::input::parse_line;
use pawlink_gestures::{Hand, P};

/// The labelled sets, relative to the repository (`../shared`; see its README).
pub const DATA_DIR: &str = "../shared/data/hand_landmarks";
/// The set the shipped network is fitted on (the others judge it).
pub const SHIPPED_SET: &str = "real_hands_dev.jsonl";
/// Every labelled set (see their README), the shipped one first.
pub const SETS: [&str; 4] = [
    SHIPPED_SET,
    "baron105_hand-gestures-on-raspberry-pi.jsonl",
    "abhiramvad_hand-gesture-recognition-mediapipe.jsonl",
    "adiossora_focus.jsonl",
];
const OUTPUT: &str = "web/gestures/src/finger_model.rs";
const SQUEEZES: [f64; 5] = [0.5625, 0.75, 1.0, 1.333, 1.778];
const EPOCHS: usize = 1000;
const LEARNING_RATE: f64 = 0.01;
const WEIGHT_DECAY: f64 = 1e-4;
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
    /// Whether it is in the set the shipped network is fitted on.
    pub shipped_set: bool,
    /// Its recording session: a run of consecutive rows of one class in its source's file
    /// (neighbouring rows are near-copies, so sessions, not rows, are the independent samples).
    pub session: usize,
    /// Finger states implied by the shape: 1 extended, 0 flexed, `None` unknown.
    fingers: [Option<f64>; 4],
}

/// Fit, optionally cross-validate, and write the weights.
pub fn fit(root: &Path, args: &[String]) -> Result<(), String> {
    let cv = match args {
        [] => false,
        [flag] if flag == "--cv" => true,
        _ => return Err("usage: cargo xtask fit-fingers [--cv]".into()),
    };
    let rows: Vec<Row> = load(root)?.into_iter().filter(|r| r.shipped_set).collect();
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
            let fingers = implied_fingers(&shape, &source);
            rows.push(Row { hand, label, source, shape, session, shipped_set: set == SHIPPED_SET, fingers });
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

/// Finger states (index, middle, ring, little) a shape implies, where its source says.
fn implied_fingers(shape: &str, source: &str) -> [Option<f64>; 4] {
    let (e, f) = (Some(1.0), Some(0.0));
    match (shape, source) {
        ("OPEN_PALM" | "four", _) => [e; 4],
        ("FIST" | "THUMB_UP" | "THUMB_DOWN", _) => [f; 4],
        ("POINTING_UP" | "pointing sideways or down" | "L-shape", _) => [e, f, f, f],
        // The index curled onto the thumb, the other three extended.
        ("OK", _) => [f, e, e, e],
        ("victory", _) => [e, e, f, f],
        ("yo" | "horns" | "rock", _) => [e, f, f, e],
        ("call me", _) => [f, f, f, e],
        // adiossora's Three is index, middle and ring; abhiramvad does not say which three.
        ("three", "adiossora") => [e, e, e, f],
        _ => [None; 4],
    }
}

fn squeezed(hand: &Hand, s: f64) -> Option<Hand> {
    Hand::new(hand.points().iter().map(|p| P { x: p.x * s, y: p.y }).collect()).ok()
}

/// Train on the rows `subset` (each also squeezed).
pub fn train(rows: &[Row], subset: &[usize]) -> FingerNet {
    let mut x: Vec<[f64; INPUTS]> = Vec::new();
    let mut y: Vec<[Option<f64>; 4]> = Vec::new();
    for &i in subset {
        for s in SQUEEZES {
            if let Some(h) = squeezed(&rows[i].hand, s) {
                x.push(features(&h));
                y.push(rows[i].fingers);
            }
        }
    }
    let n = x.len() as f64;
    let mean: [f64; INPUTS] = std::array::from_fn(|k| x.iter().map(|r| r[k]).sum::<f64>() / n);
    let scale: [f64; INPUTS] =
        std::array::from_fn(|k| (x.iter().map(|r| (r[k] - mean[k]).powi(2)).sum::<f64>() / n).sqrt().max(1e-6));
    let mut rng = SEED;
    let mut uniform = |bound: f64| {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng as f64 / u64::MAX as f64 * 2.0 - 1.0) * bound
    };
    let b1_bound = 1.0 / (INPUTS as f64).sqrt();
    let b2_bound = 1.0 / (HIDDEN as f64).sqrt();
    let mut net = FingerNet {
        mean,
        scale,
        w1: std::array::from_fn(|_| std::array::from_fn(|_| uniform(b1_bound))),
        b1: std::array::from_fn(|_| uniform(b1_bound)),
        w2: std::array::from_fn(|_| std::array::from_fn(|_| uniform(b2_bound))),
        b2: std::array::from_fn(|_| uniform(b2_bound)),
    };
    let labelled = y.iter().flatten().flatten().count() as f64;
    let mut adam = Adam::new(parameter_count());
    for _ in 0..EPOCHS {
        let mut grad = vec![0.0; parameter_count()];
        for (xi, yi) in x.iter().zip(&y) {
            let (h, out) = net.forward(xi);
            let z: [f64; INPUTS] = std::array::from_fn(|i| (xi[i] - net.mean[i]) / net.scale[i]);
            let mut dh = [0.0; HIDDEN];
            for k in 0..4 {
                let Some(target) = yi[k] else { continue };
                let d_out = (1.0 / (1.0 + (-out[k]).exp()) - target) / labelled;
                for j in 0..HIDDEN {
                    grad[w2_index(k, j)] += d_out * h[j];
                    dh[j] += d_out * net.w2[k][j];
                }
                grad[b2_index(k)] += d_out;
            }
            for j in 0..HIDDEN {
                let da = dh[j] * (1.0 - h[j] * h[j]);
                if da == 0.0 {
                    continue;
                }
                for i in 0..INPUTS {
                    grad[w1_index(j, i)] += da * z[i];
                }
                grad[b1_index(j)] += da;
            }
        }
        let mut params = flatten(&net);
        for (g, p) in grad.iter_mut().zip(&params) {
            *g += WEIGHT_DECAY * p;
        }
        adam.step(&mut params, &grad);
        unflatten(&mut net, &params);
    }
    net
}

fn parameter_count() -> usize {
    HIDDEN * INPUTS + HIDDEN + 4 * HIDDEN + 4
}
fn w1_index(j: usize, i: usize) -> usize {
    j * INPUTS + i
}
fn b1_index(j: usize) -> usize {
    HIDDEN * INPUTS + j
}
fn w2_index(k: usize, j: usize) -> usize {
    HIDDEN * INPUTS + HIDDEN + k * HIDDEN + j
}
fn b2_index(k: usize) -> usize {
    HIDDEN * INPUTS + HIDDEN + 4 * HIDDEN + k
}

fn flatten(net: &FingerNet) -> Vec<f64> {
    let mut p = vec![0.0; parameter_count()];
    for j in 0..HIDDEN {
        for i in 0..INPUTS {
            p[w1_index(j, i)] = net.w1[j][i];
        }
        p[b1_index(j)] = net.b1[j];
    }
    for k in 0..4 {
        for j in 0..HIDDEN {
            p[w2_index(k, j)] = net.w2[k][j];
        }
        p[b2_index(k)] = net.b2[k];
    }
    p
}

fn unflatten(net: &mut FingerNet, p: &[f64]) {
    for j in 0..HIDDEN {
        for i in 0..INPUTS {
            net.w1[j][i] = p[w1_index(j, i)];
        }
        net.b1[j] = p[b1_index(j)];
    }
    for k in 0..4 {
        for j in 0..HIDDEN {
            net.w2[k][j] = p[w2_index(k, j)];
        }
        net.b2[k] = p[b2_index(k)];
    }
}

/// Adam with the usual constants.
struct Adam {
    m: Vec<f64>,
    v: Vec<f64>,
    t: i32,
}

impl Adam {
    fn new(n: usize) -> Adam {
        Adam { m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }

    fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        self.t += 1;
        for ((p, g), (m, v)) in params.iter_mut().zip(grad).zip(self.m.iter_mut().zip(self.v.iter_mut())) {
            *m = B1 * *m + (1.0 - B1) * g;
            *v = B2 * *v + (1.0 - B2) * g * g;
            let m_hat = *m / (1.0 - B1.powi(self.t));
            let v_hat = *v / (1.0 - B2.powi(self.t));
            *p -= LEARNING_RATE * m_hat / (v_hat.sqrt() + 1e-8);
        }
    }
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

fn render(net: &FingerNet) -> String {
    let row = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
    let mut s = String::from(
        "//! Weights of the finger-extension network ([`crate::fingers`]), written by\n\
         //! `cargo xtask fit-fingers` from `../shared/data/hand_landmarks/real_hands_dev.jsonl`.\n\
         //! Do not edit by hand: refit instead.\n\n\
         use crate::fingers::FingerNet;\n\n\
         /// The fitted network.\n\
         pub(crate) const NET: FingerNet = FingerNet {\n",
    );
    let _ = writeln!(s, "    mean: [{}],", row(&net.mean));
    let _ = writeln!(s, "    scale: [{}],", row(&net.scale));
    s.push_str("    w1: [\n");
    for r in &net.w1 {
        let _ = writeln!(s, "        [{}],", row(r));
    }
    s.push_str("    ],\n");
    let _ = writeln!(s, "    b1: [{}],", row(&net.b1));
    s.push_str("    w2: [\n");
    for r in &net.w2 {
        let _ = writeln!(s, "        [{}],", row(r));
    }
    s.push_str("    ],\n");
    let _ = writeln!(s, "    b2: [{}],", row(&net.b2));
    s.push_str("};\n");
    s
}
