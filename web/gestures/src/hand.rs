//! Per-frame hand rules on MediaPipe's 21 hand landmarks.
//!
//! The paper's rules keep their structure — which fingers are extended or flexed, where the thumb
//! points, which fingertip is highest — with scale-free geometry: every distance is divided by
//! the palm size, and no test depends on the hand's position, size, left/right or mirroring.
//! Which fingers are extended comes from [`crate::fingers`] (a small network over finger
//! geometry, because the paper's angle test fails on fingers seen edge-on); the thumb, spacing
//! and direction tests are explicit rules with thresholds in [`HandConfig`].

use crate::config::HandConfig;
use crate::finger_model::NET;
use crate::fingers::FingerNet;
use crate::gesture::Gesture;
use crate::points::{FrameError, P};

/// Landmark indices (MediaPipe Hands).
pub(crate) const WRIST: usize = 0;
/// CMC, MCP, IP, TIP of the thumb.
const THUMB: [usize; 4] = [1, 2, 3, 4];
/// MCP, PIP, DIP, TIP of index, middle, ring and pinky.
pub(crate) const FINGERS: [[usize; 4]; 4] = [[5, 6, 7, 8], [9, 10, 11, 12], [13, 14, 15, 16], [17, 18, 19, 20]];
/// Number of hand landmarks.
pub const HAND_POINTS: usize = 21;

/// A hand's landmarks, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    points: Vec<P>,
    palm: f64,
}

impl Hand {
    /// A hand from 21 points.
    pub fn new(points: Vec<P>) -> Result<Hand, FrameError> {
        if points.len() != HAND_POINTS {
            return Err(FrameError::WrongCount { expected: "21 hand", got: points.len() });
        }
        let p = |i: usize| points[i];
        let palm = (p(WRIST).dist(p(5)) + p(WRIST).dist(p(17)) + p(5).dist(p(17))) / 3.0;
        if palm.is_nan() || palm <= 1e-6 {
            return Err(FrameError::Degenerate);
        }
        Ok(Hand { points, palm })
    }

    /// The points.
    pub fn points(&self) -> &[P] {
        &self.points
    }

    fn p(&self, i: usize) -> P {
        self.points[i]
    }

    /// Landmark `i`.
    pub fn point(&self, i: usize) -> P {
        self.points[i]
    }

    /// The palm size: the mean side of the wrist – index MCP – pinky MCP triangle.
    pub fn palm(&self) -> f64 {
        self.palm
    }

    /// The centre of the palm: the mean of the wrist and the four finger MCPs.
    pub fn palm_centre(&self) -> P {
        let sum = [WRIST, 5, 9, 13, 17]
            .iter()
            .fold(P::default(), |acc, &i| P { x: acc.x + self.p(i).x, y: acc.y + self.p(i).y });
        P { x: sum.x / 5.0, y: sum.y / 5.0 }
    }

    /// Distance between landmarks `a` and `b`, in palm sizes.
    pub fn dist(&self, a: usize, b: usize) -> f64 {
        self.p(a).dist(self.p(b)) / self.palm
    }

    /// Distance from the thumb tip to the nearest joint of the other fingers, palm sizes.
    fn thumb_out(&self) -> f64 {
        (5..HAND_POINTS).map(|i| self.dist(THUMB[3], i)).fold(f64::INFINITY, f64::min)
    }

    fn thumb_straightness(&self) -> f64 {
        self.dist(THUMB[1], THUMB[3]) / (self.dist(THUMB[1], THUMB[2]) + self.dist(THUMB[2], THUMB[3])).max(1e-12)
    }

    fn highest(&self, i: usize) -> bool {
        self.points.iter().all(|q| self.p(i).y <= q.y)
    }

    fn lowest(&self, i: usize) -> bool {
        self.points.iter().all(|q| self.p(i).y >= q.y)
    }

    /// The extension scores of index, middle, ring and pinky (positive: extended).
    pub fn extension(&self) -> [f64; 4] {
        NET.scores(self)
    }

    /// The hand gesture in this frame, if any.
    pub fn classify(&self, config: &HandConfig) -> Option<Gesture> {
        self.classify_with(config, &NET)
    }

    /// The hand gesture in this frame with another finger network (used when fitting one).
    pub fn classify_with(&self, config: &HandConfig, net: &FingerNet) -> Option<Gesture> {
        let score = net.scores(self);
        let extended = score.map(|s| s > config.extended_above);
        let flexed = score.map(|s| s < config.flexed_below);
        let others_flexed = flexed[1..].iter().all(|&f| f);
        let thumb_straight = self.thumb_straightness() > config.thumb_straight;
        if extended.iter().all(|&e| e) {
            let thumb_clear = self.dist(THUMB[3], 13) > config.open_thumb_clear;
            let tips = FINGERS.map(|f| f[3]);
            let spread = tips.windows(2).map(|w| self.dist(w[0], w[1])).fold(f64::INFINITY, f64::min);
            return (thumb_clear && thumb_straight && spread > config.open_spread).then_some(Gesture::OpenPalm);
        }
        if extended[0] && others_flexed {
            let [mcp, .., tip] = FINGERS[0];
            let dir = self.p(mcp).to(self.p(tip));
            let up = -dir.y / dir.norm().max(1e-12);
            let in_cone = up > config.pointing_cone_deg.to_radians().cos();
            return (in_cone && self.highest(tip)).then_some(Gesture::PointingUp);
        }
        if !(flexed[0] && others_flexed) {
            return None;
        }
        let rise = (self.p(THUMB[1]).y - self.p(THUMB[3]).y) / self.palm;
        let sticks_out = self.thumb_out() > config.thumb_sticks_out && thumb_straight;
        if sticks_out && rise > config.thumb_vertical && self.highest(THUMB[3]) {
            return Some(Gesture::ThumbUp);
        }
        if sticks_out && -rise > config.thumb_vertical && self.lowest(THUMB[3]) {
            return Some(Gesture::ThumbDown);
        }
        (self.thumb_out() < config.fist_thumb_tucked).then_some(Gesture::Fist)
    }
}
