//! Per-frame hand rules on MediaPipe's 21 hand landmarks.
//!
//! The paper's rules keep their structure — which fingers are extended or flexed, where the thumb
//! points, which fingertip is highest — with scale-free geometry: every distance is divided by
//! the palm size, and no test depends on the hand's position, size, left/right or mirroring.
//! Which digits are extended comes from [`crate::fingers`] (small networks over digit geometry,
//! because the paper's angle test fails on fingers seen edge-on); the spacing and direction tests
//! are explicit rules with thresholds in [`HandConfig`]. [`Hand::read`] gives the whole reading,
//! so that the page can show why a gesture was (or was not) seen.

use crate::config::HandConfig;
use crate::finger_model::NET;
use crate::fingers::{DIGITS, FingerNet, thumb_beyond, thumb_straightness};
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
    pub(crate) fn thumb_out(&self) -> f64 {
        (5..HAND_POINTS).map(|i| self.dist(THUMB[3], i)).fold(f64::INFINITY, f64::min)
    }

    /// Thumb and index tips together, the index tip away from the palm: a pinch or an OK
    /// sign's ring (see [`HandConfig::ring_touch`]), never a fist or a pointer.
    fn ring(&self, config: &HandConfig) -> bool {
        let tip = FINGERS[0][3];
        let reach = self.p(tip).dist(self.palm_centre()) / self.palm;
        self.dist(THUMB[3], tip) < config.ring_touch && reach > config.ring_reach
    }

    /// The thumb pointing up with its tip [`HandConfig::thumb_on_top`] above every other
    /// landmark: the shape of a thumb up. (Not mirrored downwards: a fist hanging from the
    /// wrist can curl its thumb lowest of all.)
    fn thumb_on_top(&self, thumb: ThumbPoints, config: &HandConfig) -> bool {
        if thumb != ThumbPoints::Up {
            return false;
        }
        let tip = self.p(THUMB[3]);
        let others = self.points.iter().enumerate().filter(|&(i, _)| i != THUMB[3]).map(|(_, q)| q.y);
        let clearance = others.fold(f64::INFINITY, f64::min) - tip.y;
        clearance / self.palm > config.thumb_on_top
    }

    /// The thumb (MCP → tip) within [`HandConfig::thumb_knuckles_deg`] of the knuckle line
    /// (little-finger MCP → index MCP): how a thumb up or down stands out of the fist.
    fn thumb_along_knuckles(&self, config: &HandConfig) -> bool {
        let thumb = self.p(THUMB[1]).to(self.p(THUMB[3]));
        let knuckles = self.p(FINGERS[3][0]).to(self.p(FINGERS[0][0]));
        let cos = thumb.dot(knuckles) / (thumb.norm() * knuckles.norm()).max(1e-12);
        cos > config.thumb_knuckles_deg.to_radians().cos()
    }

    fn highest(&self, i: usize) -> bool {
        self.points.iter().all(|q| self.p(i).y <= q.y)
    }

    fn lowest(&self, i: usize) -> bool {
        self.points.iter().all(|q| self.p(i).y >= q.y)
    }

    /// The extension scores of index, middle, ring, little and thumb (positive: extended).
    pub fn extension(&self) -> [f64; DIGITS] {
        NET.scores(self)
    }

    /// The hand gesture in this frame, if any.
    pub fn classify(&self, config: &HandConfig) -> Option<Gesture> {
        self.read(config).gesture
    }

    /// What the rules see in this frame: each digit's state, where the thumb points, and the
    /// gesture, if any.
    pub fn read(&self, config: &HandConfig) -> Reading {
        self.read_with(config, &NET)
    }

    /// The hand gesture in this frame with another digit network (used when fitting one).
    pub fn classify_with(&self, config: &HandConfig, net: &FingerNet) -> Option<Gesture> {
        self.read_with(config, net).gesture
    }

    /// What the rules see with another digit network.
    pub fn read_with(&self, config: &HandConfig, net: &FingerNet) -> Reading {
        let scores = net.scores(self);
        let mut digits = scores.map(|s| Digit::from_score(s, config));
        let held_out = thumb_straightness(self) > config.thumb_straight && thumb_beyond(self) > config.thumb_beyond;
        let thumb = self.thumb_direction(config);
        if held_out || self.thumb_on_top(thumb, config) {
            digits[4] = Digit::Extended;
        }
        Reading { digits, thumb, gesture: self.gesture(&digits, thumb, config) }
    }

    /// Where the thumb (MCP → tip) points: up or down within the thumb cone, else sideways.
    fn thumb_direction(&self, config: &HandConfig) -> ThumbPoints {
        let dir = self.p(THUMB[1]).to(self.p(THUMB[3]));
        let up = -dir.y / dir.norm().max(1e-12);
        let cone = config.thumb_cone_deg.to_radians().cos();
        if up > cone {
            ThumbPoints::Up
        } else if -up > cone {
            ThumbPoints::Down
        } else {
            ThumbPoints::Sideways
        }
    }

    /// The paper's rules on the digits' states: which fingers are extended, where the thumb
    /// points, which tip is highest. Any digit the network is unsure of, where the gesture
    /// needs it, gives no gesture.
    fn gesture(&self, digits: &[Digit; DIGITS], thumb: ThumbPoints, config: &HandConfig) -> Option<Gesture> {
        use Digit::{Extended, Flexed};
        let [index, middle, ring, little, thumb_digit] = *digits;
        let others_flexed = [middle, ring, little].iter().all(|&d| d == Flexed);
        if [index, middle, ring, little].iter().all(|&d| d == Extended) {
            let thumb_clear = self.dist(THUMB[3], 9).min(self.dist(THUMB[3], 13)) > config.open_thumb_clear
                && self.dist(THUMB[3], FINGERS[0][3]) > config.open_thumb_index_apart;
            let tips = FINGERS.map(|f| f[3]);
            let spread = tips.windows(2).map(|w| self.dist(w[0], w[1])).fold(f64::INFINITY, f64::min);
            let open = thumb_digit == Extended && thumb_clear && spread > config.open_spread;
            return open.then_some(Gesture::OpenPalm);
        }
        if index == Extended && others_flexed {
            let [mcp, .., tip] = FINGERS[0];
            let dir = self.p(mcp).to(self.p(tip));
            let up = -dir.y / dir.norm().max(1e-12);
            let in_cone = up > config.pointing_cone_deg.to_radians().cos();
            let thumb_near = self.thumb_out() < config.pointing_thumb_near;
            let pointing = thumb_near && in_cone && self.highest(tip) && !self.ring(config);
            return pointing.then_some(Gesture::PointingUp);
        }
        if !(index == Flexed && others_flexed) {
            return None;
        }
        let along = self.thumb_along_knuckles(config);
        let little = FINGERS[3];
        let little_curled = self.dist(little[0], little[3]) < config.thumb_little_reach;
        match (thumb_digit, thumb) {
            (Extended, ThumbPoints::Up) if along => {
                (little_curled && self.highest(THUMB[3])).then_some(Gesture::ThumbUp)
            }
            (Extended, ThumbPoints::Down) if along => {
                (little_curled && self.lowest(THUMB[3])).then_some(Gesture::ThumbDown)
            }
            (Extended, ThumbPoints::Sideways) => None,
            _ => {
                let over = self.dist(THUMB[3], FINGERS[0][1]) < config.fist_thumb_over;
                (over && !self.ring(config)).then_some(Gesture::Fist)
            }
        }
    }
}

/// How the rules read one digit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Digit {
    /// Its score is above [`HandConfig::extended_above`].
    Extended,
    /// Its score is below [`HandConfig::flexed_below`].
    Flexed,
    /// In between: no gesture that needs this digit is recognised.
    Unsure,
}

impl Digit {
    fn from_score(score: f64, config: &HandConfig) -> Digit {
        if score > config.extended_above {
            Digit::Extended
        } else if score < config.flexed_below {
            Digit::Flexed
        } else {
            Digit::Unsure
        }
    }

    /// The state's name, as the page shows it.
    pub fn name(self) -> &'static str {
        match self {
            Digit::Extended => "extended",
            Digit::Flexed => "flexed",
            Digit::Unsure => "unsure",
        }
    }
}

/// Where the thumb points in the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThumbPoints {
    /// Within [`HandConfig::thumb_cone_deg`] of straight up.
    Up,
    /// Within the cone of straight down.
    Down,
    /// Neither.
    Sideways,
}

impl ThumbPoints {
    /// The direction's name, as the page shows it.
    pub fn name(self) -> &'static str {
        match self {
            ThumbPoints::Up => "up",
            ThumbPoints::Down => "down",
            ThumbPoints::Sideways => "sideways",
        }
    }
}

/// What the rules see in one frame: the "why" behind the gesture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    /// Index, middle, ring, little and thumb.
    pub digits: [Digit; DIGITS],
    /// Where the thumb points.
    pub thumb: ThumbPoints,
    /// The gesture, if the digits and the thumb make one.
    pub gesture: Option<Gesture>,
}
