//! What the dog would do for new people: `cargo xtask gesture-report`'s table of whole recording
//! sessions, each played through the page's temporal pipeline (as `pawlink-classify --mode
//! stream`: landmark smoothing, hold time, emission on change, cooldown) with the digit networks
//! fitted without the session's source.
//!
//! The per-frame tables say how often a single frame is misread; this one says what a caregiver
//! sees: whether a gesture held for its session sends its command, and how many commands a
//! shape that should send none sends.

use std::collections::BTreeMap;
use std::sync::Arc;

use pawlink_gestures::fingers::FingerNet;
use pawlink_gestures::{Frame, GestureConfig, Recognizer};

use crate::fit_fingers::Row;

/// Time between two rows of a session, ms. The sources do not record their frame rate (their
/// loggers wrote one row per camera frame); 30 frames a second is a webcam's usual rate.
pub const FRAME_MS: f64 = 1000.0 / 30.0;
/// Sessions shorter than this many frames (1 s) are left out of the table: too short to hold a
/// gesture for its command (the pointers' sessions are cut where the index turns past 45°, and
/// some are a few frames long).
pub const MIN_FRAMES: usize = 30;

/// One recording session played through the temporal pipeline.
pub struct Session {
    /// What the hand shows (the label, or the other shape's name).
    pub shape: String,
    /// The gesture it shows, if it is one of the five.
    pub label: Option<String>,
    /// Its frames.
    pub frames: usize,
    /// The commands it sent: the gesture's name and the time into the session, ms.
    pub sent: Vec<(&'static str, f64)>,
}

impl Session {
    /// A gesture's session is right when it sent its command and no other; another shape's
    /// when it sent nothing.
    pub fn right(&self) -> bool {
        match &self.label {
            Some(label) => !self.sent.is_empty() && self.sent.iter().all(|(g, _)| g == label),
            None => self.sent.is_empty(),
        }
    }

    /// The commands that are not the session's own gesture's.
    fn wrong(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.sent.iter().map(|(g, _)| *g).filter(|g| self.label.as_deref() != Some(*g))
    }

    /// When its own command was first sent, ms into the session.
    fn first_right(&self) -> Option<f64> {
        self.sent.iter().find(|(g, _)| self.label.as_deref() == Some(*g)).map(|(_, t)| *t)
    }
}

/// A fresh pipeline with the thresholds of the page and the digit network `net`.
pub fn pipeline(net: &Arc<FingerNet>) -> Recognizer {
    Recognizer::with_net(GestureConfig::default(), Arc::clone(net))
}

/// Every session among the rows `judged`, each played from a fresh pipeline made by `make`.
pub fn play(rows: &[Row], judged: &[usize], make: &dyn Fn() -> Recognizer) -> Vec<Session> {
    let mut by_session: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &i in judged {
        by_session.entry(rows[i].session).or_default().push(i);
    }
    by_session
        .into_values()
        .map(|members| {
            let mut recognizer = make();
            let mut sent = Vec::new();
            for (k, &i) in members.iter().enumerate() {
                let t_ms = k as f64 * FRAME_MS;
                let frame = Frame { t_ms, hand: Some(rows[i].hand.clone()), face: None };
                sent.extend(recognizer.push(&frame).iter().map(|e| (e.gesture.name(), t_ms)));
            }
            let first = &rows[members[0]];
            Session { shape: first.shape.clone(), label: first.label.clone(), frames: members.len(), sent }
        })
        .collect()
}

/// The section of docs/gesture-accuracy.md: one row per shape, gestures first.
pub fn section(sessions: &[Session], gestures: &[&str]) -> String {
    let mut by_shape: BTreeMap<(bool, usize, &str), Vec<&Session>> = BTreeMap::new();
    let short = sessions.iter().filter(|s| s.frames < MIN_FRAMES).count();
    for s in sessions.iter().filter(|s| s.frames >= MIN_FRAMES) {
        let order = gestures.iter().position(|g| *g == s.shape).unwrap_or(gestures.len());
        by_shape.entry((s.label.is_none(), order, s.shape.as_str())).or_default().push(s);
    }
    let timing = GestureConfig::default().temporal;
    let mut doc = format!(
        "\n## What the dog would do: whole sessions, each source left out\n\nEvery recording session \
         of the judged source played through the page's whole temporal pipeline (as `pawlink-classify \
         --mode stream`: landmark smoothing, a gesture held {hold:.0} ms before its command is sent, \
         once per showing, {cool:.0} ms apart), with the digit networks fitted without that source \
         (the folds of the first table), its rows taken as frames {FRAME_MS:.1} ms apart (30 a \
         second; the sources do not record their rate). A gesture's session is right when it sends \
         its command and no other; another shape's when it sends nothing. A session is one person \
         holding one shape, from a second to a minute; the {short} sessions shorter than \
         {min_s:.0} s are left out (too short to hold a gesture for its command).\n\n\
         | shape | sessions (minutes of video) | right | wrong commands (per minute), mostly | its command after, median |\n\
         |---|---|---|---|---|\n",
        hold = timing.hold_ms,
        cool = timing.cooldown_ms,
        min_s = MIN_FRAMES as f64 * FRAME_MS / 1000.0,
    );
    for ((_, _, shape), group) in by_shape {
        let minutes = group.iter().map(|s| s.frames).sum::<usize>() as f64 * FRAME_MS / 60_000.0;
        let right = group.iter().filter(|s| s.right()).count();
        let mut wrong: BTreeMap<&str, usize> = BTreeMap::new();
        for w in group.iter().flat_map(|s| s.wrong()) {
            *wrong.entry(w).or_default() += 1;
        }
        let total: usize = wrong.values().sum();
        let mostly = wrong.iter().max_by_key(|(_, n)| **n).map_or(String::new(), |(g, _)| format!(", mostly {g}"));
        let mut firsts: Vec<f64> = group.iter().filter_map(|s| s.first_right()).collect();
        firsts.sort_by(f64::total_cmp);
        let after = match (group[0].label.is_some(), firsts.get(firsts.len() / 2)) {
            (true, Some(t)) => format!("{:.1} s", t / 1000.0),
            (true, None) => "never".into(),
            (false, _) => "—".into(),
        };
        doc.push_str(&format!(
            "| {shape} | {} ({minutes:.1}) | {right} / {}{} | {total} ({:.1}){mostly} | {after} |\n",
            group.len(),
            group.len(),
            if right < group.len() { " ✗" } else { "" },
            total as f64 / minutes.max(1e-9),
        ));
    }
    doc
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session(label: Option<&str>, sent: &[&'static str]) -> Session {
        Session {
            shape: label.unwrap_or("pinch").into(),
            label: label.map(str::to_owned),
            frames: MIN_FRAMES,
            sent: sent.iter().enumerate().map(|(k, g)| (*g, 100.0 * k as f64)).collect(),
        }
    }

    #[test]
    fn a_gesture_session_is_right_only_with_its_own_command_and_no_other() {
        assert!(session(Some("FIST"), &["FIST"]).right());
        assert!(session(Some("FIST"), &["FIST", "FIST"]).right());
        assert!(!session(Some("FIST"), &[]).right(), "nothing sent");
        assert!(!session(Some("FIST"), &["FIST", "THUMB_UP"]).right(), "another command too");
        assert!(session(None, &[]).right());
        assert!(!session(None, &["FIST"]).right());
    }

    #[test]
    fn real_sessions_play_through_the_pipeline() {
        let root = crate::repo_root();
        let Ok(rows) = crate::fit_fingers::load(&root) else {
            eprintln!("skipped: the labelled hands of ../shared/data are not here");
            return;
        };
        let judged: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].source == "baron105").collect();
        let sessions = play(&rows, &judged, &|| Recognizer::new(GestureConfig::default()));
        let fists: Vec<&Session> = sessions.iter().filter(|s| s.shape == "FIST").collect();
        assert!(fists.len() >= 3 && fists.iter().all(|s| s.sent.iter().any(|(g, _)| *g == "FIST")), "fists send FIST");
        let frames: usize = sessions.iter().map(|s| s.frames).sum();
        assert_eq!(frames, judged.len(), "every row is in one session");
    }

    #[test]
    fn the_table_counts_wrong_commands_and_the_time_to_the_right_one() {
        let sessions = [session(Some("FIST"), &["THUMB_UP", "FIST"]), session(None, &["FIST", "FIST"])];
        let doc = section(&sessions, &["FIST"]);
        let fist = doc.lines().find(|l| l.starts_with("| FIST |")).expect("a FIST row");
        assert!(fist.contains("0 / 1 ✗") && fist.contains("| 1 (") && fist.contains("0.1 s"), "{fist}");
        let pinch = doc.lines().find(|l| l.starts_with("| pinch |")).expect("a pinch row");
        assert!(pinch.contains("0 / 1 ✗") && pinch.contains("| 2 (") && pinch.contains("mostly FIST"), "{pinch}");
    }
}
