//! The temporal layer: smoothing, hold time, emission on change and cooldown, for the hand and
//! the head channels independently (a nod while a hand is visible is still a nod).

use std::sync::Arc;

use crate::config::GestureConfig;
use crate::finger_model::NET;
use crate::fingers::FingerNet;
use crate::gesture::Gesture;
use crate::hand::{Hand, Reading};
use crate::head::{Face, HeadDetector};
use crate::points::P;

/// What one camera frame showed.
#[derive(Debug, Clone, Default)]
pub struct Frame {
    /// Capture time, ms.
    pub t_ms: f64,
    /// The hand, if one was found.
    pub hand: Option<Hand>,
    /// The face, if one was found.
    pub face: Option<Face>,
}

/// A command to send.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Emission {
    /// Frame time, ms.
    pub t_ms: f64,
    /// The gesture.
    pub gesture: Gesture,
    /// Its command.
    pub command: &'static str,
}

/// The hand channel's progress, for the page's display.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandProgress {
    /// The gesture the (smoothed) hand shows now.
    pub candidate: Option<Gesture>,
    /// What the rules read in the (smoothed) hand now: the "why" of `candidate`.
    pub reading: Option<Reading>,
    /// How much of the hold time it has been shown, 0–1.
    pub hold: f64,
    /// Time left of the cooldown, ms.
    pub cooldown_ms: f64,
}

#[derive(Debug, Clone, Default)]
struct HandChannel {
    smoothed: Option<Vec<P>>,
    last_seen: Option<f64>,
    candidate: Option<(Gesture, f64)>,
    emitted: Option<Gesture>,
    last_emission: Option<f64>,
}

/// The whole pipeline after the landmark detector.
#[derive(Debug, Clone, Default)]
pub struct Recognizer {
    config: GestureConfig,
    /// Another digit network than the shipped one, if one is given.
    net: Option<Arc<FingerNet>>,
    hand: HandChannel,
    head: HeadDetector,
    head_seen: Option<f64>,
    head_emission: Option<f64>,
    progress: HandProgress,
}

impl Recognizer {
    /// A recognizer with these thresholds.
    pub fn new(config: GestureConfig) -> Self {
        Recognizer { config, ..Recognizer::default() }
    }

    /// A recognizer with these thresholds and another digit network than the shipped one (for
    /// judging a network fitted without some of the data).
    pub fn with_net(config: GestureConfig, net: Arc<FingerNet>) -> Self {
        Recognizer { config, net: Some(net), ..Recognizer::default() }
    }

    /// The thresholds.
    pub fn config(&self) -> &GestureConfig {
        &self.config
    }

    /// The hand channel's progress after the last frame.
    pub fn progress(&self) -> HandProgress {
        self.progress
    }

    /// Run JSON lines in `pawlink-classify`'s input format through the pipeline, skipping lines
    /// that are not usable frames; every command they trigger.
    pub fn push_lines(&mut self, text: &str) -> Vec<Emission> {
        text.lines()
            .filter_map(|line| crate::input::parse_line(line).ok())
            .flat_map(|frame| self.push(&frame))
            .collect()
    }

    /// Take a frame; returns the commands it triggers (at most one per channel).
    pub fn push(&mut self, frame: &Frame) -> Vec<Emission> {
        let mut out = Vec::new();
        if let Some(e) = self.push_hand(frame.t_ms, frame.hand.as_ref()) {
            out.push(e);
        }
        if let Some(e) = self.push_head(frame.t_ms, frame.face.as_ref()) {
            out.push(e);
        }
        out
    }

    fn push_hand(&mut self, t: f64, hand: Option<&Hand>) -> Option<Emission> {
        let tc = self.config.temporal.clone();
        let ch = &mut self.hand;
        let cooldown_left = ch.last_emission.map_or(0.0, |last| (tc.cooldown_ms - (t - last)).max(0.0));
        let Some(hand) = hand else {
            if ch.last_seen.is_none_or(|seen| t - seen > tc.lost_after_ms) {
                let last_emission = ch.last_emission;
                *ch = HandChannel { last_emission, ..HandChannel::default() };
            }
            self.progress = HandProgress { candidate: None, reading: None, hold: 0.0, cooldown_ms: cooldown_left };
            return None;
        };
        ch.last_seen = Some(t);
        let points = match ch.smoothed.take() {
            Some(previous) => previous
                .iter()
                .zip(hand.points())
                .map(|(old, new)| P { x: old.x + tc.alpha * (new.x - old.x), y: old.y + tc.alpha * (new.y - old.y) })
                .collect(),
            None => hand.points().to_vec(),
        };
        let smoothed = Hand::new(points.clone()).ok();
        ch.smoothed = Some(points);
        let net = self.net.as_deref().unwrap_or(&NET);
        let reading = smoothed.map(|h| h.read_with(&self.config.hand, net));
        let gesture = reading.and_then(|r| r.gesture);
        match (gesture, ch.candidate) {
            (Some(g), Some((c, _))) if g == c => {}
            (Some(g), _) => ch.candidate = Some((g, t)),
            (None, _) => {
                ch.candidate = None;
                ch.emitted = None;
            }
        }
        let hold = ch.candidate.map_or(0.0, |(_, since)| ((t - since) / tc.hold_ms.max(1e-9)).min(1.0));
        self.progress = HandProgress { candidate: gesture, reading, hold, cooldown_ms: cooldown_left };
        let (g, since) = ch.candidate?;
        if t - since < tc.hold_ms || ch.emitted == Some(g) || cooldown_left > 0.0 {
            return None;
        }
        ch.emitted = Some(g);
        ch.last_emission = Some(t);
        Some(Emission { t_ms: t, gesture: g, command: g.command() })
    }

    fn push_head(&mut self, t: f64, face: Option<&Face>) -> Option<Emission> {
        let Some(face) = face else {
            if self.head_seen.is_none_or(|seen| t - seen > self.config.temporal.lost_after_ms) {
                self.head.reset();
            }
            return None;
        };
        self.head_seen = Some(t);
        let gesture = self.head.push(t, face, &self.config.head)?;
        if self.head_emission.is_some_and(|last| t - last < self.config.temporal.cooldown_ms) {
            return None;
        }
        self.head_emission = Some(t);
        Some(Emission { t_ms: t, gesture, command: gesture.command() })
    }
}
