//! `cargo xtask gesture-report`: how the per-frame hand rules do on real labelled landmarks of
//! people they were not fitted on, written to docs/gesture-accuracy.md.
//!
//! The headline judges the recipe across sources: the digit networks are refitted on every
//! source but one (the same recipe as `cargo xtask fit-fingers`, on all labelled sets) and the
//! rules are judged on the source left out, for each source in turn. A gesture that only one
//! source has (thumb down) cannot be judged that way with any of it in the fit, so it is also
//! judged on its recording sessions, each held out in turn within that source. The same folds
//! also play every session through the temporal pipeline ([`crate::gesture_sessions`]: what the
//! dog would do). Then the shipped
//! networks (fitted on every set) on every source, marked in-sample, and the head sequences.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::Arc;

use pawlink_gestures::config::HandConfig;
use pawlink_gestures::fingers::FingerNet;
use pawlink_gestures::{GestureConfig, Recognizer};

use crate::fit_fingers::{self, Row};
use crate::gesture_sessions;

const OUTPUT: &str = "docs/gesture-accuracy.md";
const NONE: &str = "none";
/// The five hand gestures, in the order of the tables.
const GESTURES: [&str; 5] = ["OPEN_PALM", "FIST", "POINTING_UP", "THUMB_UP", "THUMB_DOWN"];
/// The targets: recall of each gesture, and the most of any other shape read as a gesture.
const RECALL_GOAL: f64 = 0.97;
const FALSE_GOAL: f64 = 0.01;
/// The target for the generated head sequences: right per kind.
const HEAD_GOAL: f64 = 0.98;

/// Write the report; with `--why`, print only the leave-one-source-out table and what the
/// rules read in the hands they got wrong (for working on the rules), and write nothing.
pub fn report(root: &Path, args: &[String]) -> Result<(), String> {
    let why = match args {
        [] => false,
        [flag] if flag == "--why" => true,
        _ => return Err("usage: cargo xtask gesture-report [--why]".into()),
    };
    let rows = fit_fingers::load(root)?;
    let sources: Vec<String> = rows.iter().fold(Vec::new(), |mut seen, r| {
        if !seen.contains(&r.source) {
            seen.push(r.source.clone());
        }
        seen
    });
    if why {
        return print_why(&rows, &sources);
    }
    println!("fitting the digit networks without each of {} sources (a few minutes)…", sources.len());
    let folds = source_folds(&rows, &sources);
    let nets: Vec<Arc<FingerNet>> = fit_folds(&rows, &folds).into_iter().map(Arc::new).collect();
    let held_out = judge_with(&rows, &folds, &nets);
    let sessions: Vec<gesture_sessions::Session> = folds
        .iter()
        .zip(&nets)
        .flat_map(|((_, judged), net)| gesture_sessions::play(&rows, judged, &|| gesture_sessions::pipeline(net)))
        .collect();
    let lone = lone_classes(&rows);
    let mut within = Vec::new();
    for (class, source) in &lone {
        println!("fitting without each {class} session of {source}…");
        within.push((class.clone(), source.clone(), leave_one_session_out(&rows, class)));
    }
    let config = HandConfig::default();
    let shipped: Vec<Option<&'static str>> = rows.iter().map(|r| r.hand.classify(&config).map(|g| g.name())).collect();

    let mut doc = format!(
        "# Gesture accuracy\n\nMade by `cargo xtask gesture-report` from the per-frame hand rules \
         (`web/gestures/src/hand.rs`, default thresholds) on the real MediaPipe landmarks in \
         `{dir}` ({n} hands from {s} sources, {sessions} recording sessions; its README names them). \
         A gesture's cell is its recall: the share of its frames read as that gesture, then the \
         share read as another gesture (worse than a miss: the dog does something else). Another \
         shape's cell is the share of its frames read as **any** gesture (it should give none), with \
         the commonest wrong answer. Cells give frames and sessions (runs of consecutive rows of one \
         class: neighbouring rows are near-copies, so sessions are what count). Targets: ≥ {rg:.0} % \
         recall per gesture, ≤ {fg:.0} % of every other shape read as a gesture; ✗ marks a miss.\n\n\
         ## New people: each source left out\n\nThe digit networks refitted ({fits} times) on every \
         source but one, with the recipe of `cargo xtask fit-fingers` on all the labelled sets, and \
         the rules judged on the source left out. This is the headline: the people, cameras and \
         labelling of the judged source were never seen by the fit.\n\n",
        dir = fit_fingers::DATA_DIR,
        n = rows.len(),
        s = sources.len(),
        sessions = rows.iter().map(|r| r.session).collect::<BTreeSet<_>>().len(),
        rg = 100.0 * RECALL_GOAL,
        fg = 100.0 * FALSE_GOAL,
        fits = sources.len(),
    );
    doc.push_str(&table(&rows, &held_out, &sources));
    for (class, source, predicted) in &within {
        let judged: Vec<usize> =
            (0..rows.len()).filter(|&i| rows[i].label.as_deref() == Some(class.as_str())).collect();
        let sessions = judged.iter().map(|&i| rows[i].session).collect::<BTreeSet<_>>().len();
        let right = judged.iter().filter(|&&i| predicted[i] == Some(class.as_str())).count();
        let recall = right as f64 / judged.len().max(1) as f64;
        doc.push_str(&format!(
            "\n{class} is only in {source}: left out with it above. Judged instead on each of its {sessions} \
             recording sessions held out in turn (the networks refitted on everything else, the rest of \
             {source} included): **{:.1} %** of {} frames{}.\n",
            100.0 * recall,
            judged.len(),
            if recall < RECALL_GOAL { " ✗" } else { "" }
        ));
    }
    doc.push_str(&gesture_sessions::section(&sessions, &GESTURES));
    doc.push_str(
        "\n## In-sample: the shipped networks\n\nThe networks in `web/gestures/src/finger_model.rs` \
         are fitted on every labelled set (`cargo xtask fit-fingers`), so every column below is \
         in-sample: it says how well the rules fit what they were fitted on, not how they do for \
         new people (the table above says that).\n\n",
    );
    doc.push_str(&table(&rows, &shipped, &sources));
    doc.push_str(&head_section(root)?);
    doc.push_str(&generated_heads_section(root)?);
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

/// The leave-one-source-out table, then for every shape the commonest readings of the hands
/// the rules got wrong: digit states (index, middle, ring, little, thumb: extended, flexed,
/// unsure), where the thumb points, and the answer.
fn print_why(rows: &[Row], sources: &[String]) -> Result<(), String> {
    let config = HandConfig::default();
    let folds = source_folds(rows, sources);
    let nets = fit_folds(rows, &folds);
    let mut predicted = vec![None; rows.len()];
    let mut misses: BTreeMap<String, BTreeMap<String, u32>> = BTreeMap::new();
    for ((_, judged), net) in folds.iter().zip(&nets) {
        for &i in judged {
            let reading = rows[i].hand.read_with(&config, net);
            let got = reading.gesture.map(|g| g.name());
            predicted[i] = got;
            let right = got == rows[i].label.as_deref();
            if !right {
                let digits: String = reading.digits.iter().map(|d| d.name().chars().next().unwrap_or('?')).collect();
                let key = format!("{digits} thumb {:8} → {}", reading.thumb.name(), got.unwrap_or(NONE));
                let shape = format!("{} ({})", rows[i].shape, rows[i].source);
                *misses.entry(shape).or_default().entry(key).or_default() += 1;
            }
        }
    }
    print!("{}", table(rows, &predicted, sources));
    for (shape, readings) in misses {
        let mut readings: Vec<_> = readings.into_iter().collect();
        readings.sort_by_key(|r| std::cmp::Reverse(r.1));
        println!("\n{shape}: missed {}", readings.iter().map(|(_, n)| n).sum::<u32>());
        for (reading, n) in readings.iter().take(6) {
            println!("  {n:5}  {reading}");
        }
    }
    Ok(())
}

/// Fit the networks of `folds` (each: the rows to fit on, the rows to judge), two at a time.
fn fit_folds(rows: &[Row], folds: &[(Vec<usize>, Vec<usize>)]) -> Vec<FingerNet> {
    std::thread::scope(|scope| {
        let half = folds.len().div_ceil(2);
        let (first, second) = folds.split_at(half);
        let other = scope.spawn(|| second.iter().map(|(fit, _)| fit_fingers::train(rows, fit)).collect::<Vec<_>>());
        let mut nets: Vec<FingerNet> = first.iter().map(|(fit, _)| fit_fingers::train(rows, fit)).collect();
        nets.extend(other.join().expect("a fit does not panic"));
        nets
    })
}

/// Fit `folds` (each: the rows to fit on, the rows to judge) two at a time, and give every
/// judged row the rules' answer with its fold's network.
fn judge_folds(rows: &[Row], folds: Vec<(Vec<usize>, Vec<usize>)>) -> Vec<Option<&'static str>> {
    let nets: Vec<Arc<FingerNet>> = fit_folds(rows, &folds).into_iter().map(Arc::new).collect();
    judge_with(rows, &folds, &nets)
}

/// Every judged row's answer from the rules with its fold's network `nets[k]`.
fn judge_with(rows: &[Row], folds: &[(Vec<usize>, Vec<usize>)], nets: &[Arc<FingerNet>]) -> Vec<Option<&'static str>> {
    let config = HandConfig::default();
    let mut predicted = vec![None; rows.len()];
    for ((_, judged), net) in folds.iter().zip(nets) {
        for &i in judged {
            predicted[i] = rows[i].hand.classify_with(&config, net).map(|g| g.name());
        }
    }
    predicted
}

/// One fold per source: fit on every other source's rows, judge that source's.
fn source_folds(rows: &[Row], sources: &[String]) -> Vec<(Vec<usize>, Vec<usize>)> {
    sources
        .iter()
        .map(|s| {
            let (judged, fit): (Vec<usize>, Vec<usize>) = (0..rows.len()).partition(|&i| rows[i].source == *s);
            (fit, judged)
        })
        .collect()
}

/// The answer for each row of `class` from a network fitted without that row's session.
fn leave_one_session_out(rows: &[Row], class: &str) -> Vec<Option<&'static str>> {
    let sessions: BTreeSet<usize> =
        rows.iter().filter(|r| r.label.as_deref() == Some(class)).map(|r| r.session).collect();
    let folds = sessions
        .iter()
        .map(|&k| {
            let (judged, fit): (Vec<usize>, Vec<usize>) = (0..rows.len()).partition(|&i| rows[i].session == k);
            (fit, judged)
        })
        .collect();
    judge_folds(rows, folds)
}

/// The gestures that only one source has, with that source.
fn lone_classes(rows: &[Row]) -> Vec<(String, String)> {
    let mut sources: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for r in rows {
        if let Some(label) = &r.label {
            sources.entry(label).or_default().insert(&r.source);
        }
    }
    sources
        .into_iter()
        .filter(|(_, s)| s.len() == 1)
        .map(|(class, s)| (class.to_owned(), s.into_iter().next().expect("one source").to_owned()))
        .collect()
}

/// Frames, sessions and right answers of one cell, and the wrong answers.
#[derive(Default)]
struct Cell {
    frames: u32,
    right: u32,
    sessions: BTreeSet<usize>,
    wrong: BTreeMap<&'static str, u32>,
}

impl Cell {
    fn add(&mut self, row: &Row, got: Option<&'static str>) {
        self.frames += 1;
        self.sessions.insert(row.session);
        let right = match &row.label {
            Some(label) => got == Some(label.as_str()),
            None => got.is_none(),
        };
        if right {
            self.right += 1;
        } else {
            *self.wrong.entry(got.unwrap_or(NONE)).or_default() += 1;
        }
    }

    /// Recall for a gesture; for another shape, the share read as a gesture.
    fn figure(&self, gesture: bool) -> f64 {
        let right = f64::from(self.right) / f64::from(self.frames.max(1));
        if gesture { right } else { 1.0 - right }
    }

    fn render(&self, gesture: bool) -> String {
        if self.frames == 0 {
            return "—".into();
        }
        let figure = self.figure(gesture);
        let miss = if gesture { figure < RECALL_GOAL } else { figure > FALSE_GOAL };
        let commonest = |gestures_only: bool| {
            let wrong = self.wrong.iter().filter(|(g, _)| !gestures_only || **g != NONE);
            wrong.max_by_key(|(_, n)| **n).map(|(g, _)| *g)
        };
        let another: u32 = self.wrong.iter().filter(|(g, _)| **g != NONE).map(|(_, n)| n).sum();
        let wrong = match commonest(gesture) {
            Some(g) if !gesture => format!(", mostly {g}"),
            Some(g) => format!(", {:.1} % another, mostly {g}", 100.0 * f64::from(another) / f64::from(self.frames)),
            None => String::new(),
        };
        format!(
            "{:.1} %{}{wrong} ({} / {})",
            100.0 * figure,
            if miss { " ✗" } else { "" },
            self.frames,
            self.sessions.len()
        )
    }
}

/// The table of `predicted` per shape (rows) and source (columns), with all sources pooled.
fn table(rows: &[Row], predicted: &[Option<&'static str>], sources: &[String]) -> String {
    let mut cells: BTreeMap<(String, String), Cell> = BTreeMap::new();
    for (row, got) in rows.iter().zip(predicted) {
        cells.entry((row.shape.clone(), row.source.clone())).or_default().add(row, *got);
        cells.entry((row.shape.clone(), "all".into())).or_default().add(row, *got);
    }
    let shapes: BTreeSet<&str> = rows.iter().filter(|r| r.label.is_none()).map(|r| r.shape.as_str()).collect();
    let mut doc = format!("| | {} | all |\n|---|{}---|\n", sources.join(" | "), "---|".repeat(sources.len()));
    let line = |doc: &mut String, shape: &str, gesture: bool, title: String| {
        doc.push_str(&format!("| {title} |"));
        for source in sources.iter().map(String::as_str).chain(["all"]) {
            let cell = cells.get(&(shape.to_owned(), source.to_owned()));
            doc.push_str(&format!(" {} |", cell.map_or("—".into(), |c| c.render(gesture))));
        }
        doc.push('\n');
    };
    for gesture in GESTURES {
        line(&mut doc, gesture, true, format!("**{gesture}** recall"));
    }
    for shape in shapes {
        line(&mut doc, shape, false, format!("{shape}: read as a gesture"));
    }
    doc
}

/// The head sequences made from the astronaut's turned Face Mesh (see `crate::head_media`), each
/// run through the whole temporal pipeline.
/// The head rules on the generated sequences of the held-back seeds (`pawlink_gestures::head_sim`).
fn generated_heads_section(root: &Path) -> Result<String, String> {
    use pawlink_gestures::head_sim::{CLEAR, FaceMesh, HELD_BACK_SEEDS, Kind, TUNING_SEEDS, VARIANTS, tally};
    let path = root.join(crate::head_media::HEAD_MEDIA).join("face_mesh.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok("\n## Generated head sequences\n\nNot measured: run `cargo xtask setup --tests` first.\n".into());
    };
    let mesh = FaceMesh::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let config = GestureConfig::default();
    let mut doc = format!(
        "\n## Generated head sequences (held-back seeds)\n\n`pawlink_gestures::head_sim` turns the same \
         real face mesh in 3-D and adds what a webcam does: faces 60–200 px wide in a 640 × 480 frame \
         (0.4–1.2 m away), 0.3–2 px of landmark jitter, 15–30 frames a second, a seated person's sway; \
         nods and shakes of 8–30° at 0.8–2.5 Hz, and seven look-alikes (see its doc). The thresholds were \
         tuned on seeds {t0}–{t1}; the table is on seeds {h0}–{h1}, never looked at while tuning, {n} \
         sequences per cell. A nod or shake is right when it gives its command and no other; a \
         look-alike when it gives nothing. *Clear*: the swing is at least {CLEAR:.0} times the jitter \
         its signal gets in a frame; a fainter one may be missed (the rules want a swing to stand \
         clear of the jitter they measure on the face), never mistaken. *Wrong* counts commands \
         other than the kind's (STAND from a shake, SIT from a nod, anything from a look-alike).\n\n\
         | kind | keypoints, frame size given | keypoints, no size | mesh, size given | mesh, no size | wrong |\n\
         |---|---|---|---|---|---|\n",
        t0 = TUNING_SEEDS.start,
        t1 = TUNING_SEEDS.end - 1,
        h0 = HELD_BACK_SEEDS.start,
        h1 = HELD_BACK_SEEDS.end - 1,
        n = HELD_BACK_SEEDS.end - HELD_BACK_SEEDS.start,
    );
    for kind in Kind::ALL {
        let mut cells = Vec::new();
        let mut wrong = 0;
        for variant in VARIANTS {
            let t = tally(&mesh, kind, variant, HELD_BACK_SEEDS, &config);
            wrong += t.wrong.len();
            let (all, right, clear, clear_right) = (t.all, t.right, t.clear, t.clear_right);
            let pct = |a: u32, b: u32| 100.0 * f64::from(a) / f64::from(b.max(1));
            let mark = |a: u32, b: u32| if pct(a, b) < 100.0 * HEAD_GOAL { " ✗" } else { "" };
            cells.push(if kind.command().is_some() {
                format!(
                    "{:.0} % all, **{:.0} %** of {clear} clear{}",
                    pct(right, all),
                    pct(clear_right, clear),
                    mark(clear_right, clear)
                )
            } else {
                format!("**{:.0} %** quiet{}", pct(right, all), mark(right, all))
            });
        }
        doc.push_str(&format!("| {} | {} | {wrong} |\n", kind.name(), cells.join(" | ")));
    }
    Ok(doc)
}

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
         detector). These sequences were used while the head rules were tuned: they are not \
         held-back data.\n\n| source | nods right | shakes right | look-alikes quiet | wrong |\n|---|---|---|---|---|\n",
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
