//! Per-frame hand rules on MediaPipe's 21 hand landmarks.
//!
//! The paper's rules keep their structure — which fingers are extended or flexed, where the thumb
//! points, which fingertip is highest — with scale-free geometry: every distance is divided by
//! the palm size, and no test depends on the hand's position, size, left/right or mirroring.
//! Finger extension is one score per finger, a weighted sum of six features that each separate
//! straight from curled fingers in a different view (along the palm's axis, straightness,
//! reach from the wrist, …), so that a finger seen edge-on or foreshortened is judged by the
//! features that still see it.

use crate::config::HandConfig;
use crate::gesture::Gesture;
use crate::points::{FrameError, P};

/// Landmark indices (MediaPipe Hands).
const WRIST: usize = 0;
const THUMB: [usize; 4] = [1, 2, 3, 4];
/// MCP, PIP, DIP, TIP of index, middle, ring and pinky.
const FINGERS: [[usize; 4]; 4] = [[5, 6, 7, 8], [9, 10, 11, 12], [13, 14, 15, 16], [17, 18, 19, 20]];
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

    /// Distance in palm sizes.
    fn d(&self, a: usize, b: usize) -> f64 {
        self.p(a).dist(self.p(b)) / self.palm
    }

    /// The six extension features of a finger: along the palm axis, straightness, reach from the
    /// wrist, chord, tip distance and PIP distance from the wrist.
    pub fn finger_features(&self, finger: usize) -> [f64; 6] {
        let [mcp, pip, dip, tip] = FINGERS[finger];
        let axis = self.p(WRIST).to(self.p(9));
        let axis_len = axis.norm().max(1e-12);
        let along = self.p(mcp).to(self.p(tip)).dot(axis) / axis_len / self.palm;
        let path = self.d(mcp, pip) + self.d(pip, dip) + self.d(dip, tip);
        let straight = self.d(mcp, tip) / path.max(1e-12);
        let reach = self.d(WRIST, tip) / self.d(WRIST, mcp).max(1e-12);
        [along, straight, reach, self.d(mcp, tip), self.d(WRIST, tip), self.d(WRIST, pip)]
    }

    /// The extension score of a finger (positive: extended).
    pub fn extension(&self, finger: usize, config: &HandConfig) -> f64 {
        let w = config.finger_weights[finger];
        let f = self.finger_features(finger);
        f.iter().zip(w.iter()).map(|(x, w)| x * w).sum::<f64>() + w[6]
    }

    /// Distance from the thumb tip to the nearest joint of the other fingers, palm sizes.
    fn thumb_out(&self) -> f64 {
        (5..HAND_POINTS).map(|i| self.d(THUMB[3], i)).fold(f64::INFINITY, f64::min)
    }

    fn thumb_straightness(&self) -> f64 {
        self.d(THUMB[1], THUMB[3]) / (self.d(THUMB[1], THUMB[2]) + self.d(THUMB[2], THUMB[3])).max(1e-12)
    }

    fn highest(&self, i: usize) -> bool {
        self.points.iter().all(|q| self.p(i).y <= q.y)
    }

    fn lowest(&self, i: usize) -> bool {
        self.points.iter().all(|q| self.p(i).y >= q.y)
    }

    /// The hand gesture in this frame, if any.
    pub fn classify(&self, config: &HandConfig) -> Option<Gesture> {
        let score: [f64; 4] = std::array::from_fn(|f| self.extension(f, config));
        let extended = score.map(|s| s > config.extended_above);
        let flexed = score.map(|s| s < config.flexed_below);
        let others_flexed = flexed[1..].iter().all(|&f| f);
        let thumb_out = self.thumb_out() > config.thumb_out;
        let thumb_straight = self.thumb_straightness() > config.thumb_straight;
        if extended.iter().all(|&e| e) && thumb_out && thumb_straight {
            let tips = FINGERS.map(|f| f[3]);
            let spread = tips.windows(2).map(|w| self.d(w[0], w[1])).fold(f64::INFINITY, f64::min);
            return (spread > config.open_spread).then_some(Gesture::OpenPalm);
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
        let centre = [WRIST, 5, 9, 13, 17]
            .iter()
            .fold(P::default(), |acc, &i| P { x: acc.x + self.p(i).x / 5.0, y: acc.y + self.p(i).y / 5.0 });
        let tips_near = FINGERS.iter().all(|f| self.p(f[3]).dist(centre) / self.palm < config.fist_tips_near_palm);
        let thumb_tucked = self.thumb_out() < config.fist_thumb_tucked;
        (tips_near && thumb_tucked).then_some(Gesture::Fist)
    }
}
