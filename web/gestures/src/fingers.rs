//! Which fingers are extended: a small network over scale-free finger geometry.
//!
//! The paper judges a finger by its PIP/MCP angles. On real 2-D landmarks that fails for fingers
//! seen edge-on or foreshortened (a fist seen from the back projects its curled fingers as
//! straight lines, a finger pointing down across the palm looks like a curled one). Here each
//! finger is described by thirteen features, every one invariant to position, size, in-plane
//! rotation and mirroring, and the four fingers' features together go through a one-hidden-layer
//! network whose four outputs are the fingers' extension scores (positive: extended). Seeing all
//! fingers at once lets the network judge a finger against its neighbours (a pointer's index is
//! unlike its curled neighbours; a fist's index is like them).
//!
//! The weights live in [`crate::finger_model`], written by `cargo xtask fit-fingers` from the
//! development set in `../shared/data` (see `docs/gestures.md`).

use crate::hand::{FINGERS, Hand, WRIST};
use crate::points::P;

/// Features per finger.
pub const PER_FINGER: usize = 13;
/// Inputs of the network: the four fingers' features, index first.
pub const INPUTS: usize = 4 * PER_FINGER;
/// Hidden units of the network.
pub const HIDDEN: usize = 16;

/// Largest magnitude a feature may take (ratios of near-zero lengths are clipped to it).
const FEATURE_LIMIT: f64 = 10.0;

/// The finger network's parameters; inputs are standardised with `mean` and `scale` first.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerNet {
    /// Mean of each input over the training set.
    pub mean: [f64; INPUTS],
    /// Standard deviation of each input over the training set.
    pub scale: [f64; INPUTS],
    /// Hidden layer weights, one row per hidden unit.
    pub w1: [[f64; INPUTS]; HIDDEN],
    /// Hidden layer biases.
    pub b1: [f64; HIDDEN],
    /// Output weights, one row per finger.
    pub w2: [[f64; HIDDEN]; 4],
    /// Output biases.
    pub b2: [f64; 4],
}

impl FingerNet {
    /// The hidden activations and the four extension scores for standardised-before inputs `x`.
    pub fn forward(&self, x: &[f64; INPUTS]) -> ([f64; HIDDEN], [f64; 4]) {
        let z: [f64; INPUTS] = std::array::from_fn(|i| (x[i] - self.mean[i]) / self.scale[i]);
        let h: [f64; HIDDEN] =
            std::array::from_fn(|j| (self.w1[j].iter().zip(&z).map(|(w, v)| w * v).sum::<f64>() + self.b1[j]).tanh());
        let out = std::array::from_fn(|k| self.w2[k].iter().zip(&h).map(|(w, v)| w * v).sum::<f64>() + self.b2[k]);
        (h, out)
    }

    /// The extension scores of index, middle, ring and pinky.
    pub fn scores(&self, hand: &Hand) -> [f64; 4] {
        self.forward(&features(hand)).1
    }
}

fn unit(v: P) -> P {
    let n = v.norm().max(1e-12);
    P { x: v.x / n, y: v.y / n }
}

/// Minus the cosine of the angle at `b` between `a` and `c`: −1 folded back, +1 straight.
fn opening(a: P, b: P, c: P) -> f64 {
    -unit(b.to(a)).dot(unit(b.to(c)))
}

/// The thirteen features of one finger (0 = index … 3 = pinky), in palm sizes where they are
/// lengths: advance of the tip along the palm axis (wrist → middle MCP), straightness
/// (chord / path), reach (wrist–tip over wrist–MCP), chord, wrist–tip, wrist–PIP, the openings at
/// PIP, DIP and MCP, path length, the DIP–tip and PIP–DIP segments over the MCP–PIP segment, and
/// the tip's distance from the palm centre.
pub fn finger(hand: &Hand, finger: usize) -> [f64; PER_FINGER] {
    let [mcp, pip, dip, tip] = FINGERS[finger];
    let p = |i: usize| hand.point(i);
    let d = |a: usize, b: usize| hand.dist(a, b);
    let axis = p(WRIST).to(p(9));
    let along = p(mcp).to(p(tip)).dot(axis) / axis.norm().max(1e-12) / hand.palm();
    let first = d(mcp, pip).max(1e-12);
    let path = d(mcp, pip) + d(pip, dip) + d(dip, tip);
    let raw = [
        along,
        d(mcp, tip) / path.max(1e-12),
        d(WRIST, tip) / d(WRIST, mcp).max(1e-12),
        d(mcp, tip),
        d(WRIST, tip),
        d(WRIST, pip),
        opening(p(mcp), p(pip), p(dip)),
        opening(p(pip), p(dip), p(tip)),
        opening(p(WRIST), p(mcp), p(pip)),
        path,
        d(dip, tip) / first,
        d(pip, dip) / first,
        p(tip).dist(hand.palm_centre()) / hand.palm(),
    ];
    raw.map(|v| v.clamp(-FEATURE_LIMIT, FEATURE_LIMIT))
}

/// The network's input: the four fingers' features, index first.
pub fn features(hand: &Hand) -> [f64; INPUTS] {
    let per: [[f64; PER_FINGER]; 4] = std::array::from_fn(|f| finger(hand, f));
    std::array::from_fn(|i| per[i / PER_FINGER][i % PER_FINGER])
}
