//! Which digits are extended: two small networks over scale-free digit geometry.
//!
//! The paper judges a finger by its PIP/MCP angles. On real 2-D landmarks that fails for fingers
//! seen edge-on or foreshortened (a fist seen from the back projects its curled fingers as
//! straight lines, a finger pointing down across the palm looks like a curled one). Here each
//! digit is described by a handful of features, every one invariant to position, size, in-plane
//! rotation and mirroring, and a one-hidden-layer network turns them into an extension score
//! (positive: extended; near zero: unsure).
//!
//! The four fingers share one network, which sees one finger at a time (its thirteen features and
//! which finger it is), so a finger is judged by its own shape and not by the company it keeps:
//! fitted on open palms, fists and pointers, it still reads the pinky of a "horns" or a "call me"
//! as extended, a combination it may never have seen. The thumb has its own network over fourteen
//! features (how straight it is, how far its tip stands clear of the fingers and beyond them),
//! so that the rules can tell a thumb tucked over a fist from one held out.
//!
//! The weights live in [`crate::finger_model`], written by `cargo xtask fit-fingers` from the
//! labelled sets in `../shared/data` (see `docs/gestures.md`).

use crate::hand::{FINGERS, Hand, WRIST};
use crate::points::P;

/// Features per finger.
pub const PER_FINGER: usize = 13;
/// Features of the thumb.
pub const THUMB_FEATURES: usize = 14;
/// Inputs of the shared finger network: one finger's features, then which finger it is (one-hot).
pub const FINGER_INPUTS: usize = PER_FINGER + 4;
/// All features of a hand: the four fingers', index first, then the thumb's.
pub const INPUTS: usize = 4 * PER_FINGER + THUMB_FEATURES;
/// Hidden units of each network.
pub const HIDDEN: usize = 16;
/// The digits scored: index, middle, ring, little, thumb.
pub const DIGITS: usize = 5;

/// Largest magnitude a feature may take (ratios of near-zero lengths are clipped to it).
const FEATURE_LIMIT: f64 = 10.0;

/// A one-hidden-layer network with `I` inputs, tanh hidden units and one linear output.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp<const I: usize> {
    /// Hidden layer weights, one row per hidden unit.
    pub w1: [[f64; I]; HIDDEN],
    /// Hidden layer biases.
    pub b1: [f64; HIDDEN],
    /// Output weights.
    pub w2: [f64; HIDDEN],
    /// Output bias.
    pub b2: f64,
}

impl<const I: usize> Mlp<I> {
    /// The hidden activations and the output for inputs `z`.
    pub fn forward(&self, z: &[f64; I]) -> ([f64; HIDDEN], f64) {
        let h: [f64; HIDDEN] =
            std::array::from_fn(|j| squash(self.w1[j].iter().zip(z).map(|(w, v)| w * v).sum::<f64>() + self.b1[j]));
        let out = self.w2.iter().zip(&h).map(|(w, v)| w * v).sum::<f64>() + self.b2;
        (h, out)
    }
}

/// The hidden units' activation: tanh, computed as 1 − 2 / (e^{2a} + 1), which is several times
/// faster than the library's `tanh` and agrees with it to ~1e-15.
fn squash(a: f64) -> f64 {
    1.0 - 2.0 / ((2.0 * a.clamp(-20.0, 20.0)).exp() + 1.0)
}

/// The digit networks' parameters; features are standardised with `mean` and `scale` first.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerNet {
    /// Mean of each feature over the training set.
    pub mean: [f64; INPUTS],
    /// Standard deviation of each feature over the training set.
    pub scale: [f64; INPUTS],
    /// The network shared by the four fingers.
    pub finger: Mlp<FINGER_INPUTS>,
    /// The thumb's network.
    pub thumb: Mlp<THUMB_FEATURES>,
}

/// A hand's standardised network inputs: one row per finger, and the thumb's.
pub struct Inputs {
    /// Each finger's standardised features and its one-hot finger code.
    pub fingers: [[f64; FINGER_INPUTS]; 4],
    /// The thumb's standardised features.
    pub thumb: [f64; THUMB_FEATURES],
}

impl FingerNet {
    /// Standardise raw features `x` (from [`features`]) into the networks' inputs.
    pub fn inputs(&self, x: &[f64; INPUTS]) -> Inputs {
        let z = |i: usize| (x[i] - self.mean[i]) / self.scale[i];
        Inputs {
            fingers: std::array::from_fn(|f| {
                std::array::from_fn(|k| match k {
                    k if k < PER_FINGER => z(f * PER_FINGER + k),
                    k => f64::from(u8::from(k - PER_FINGER == f)),
                })
            }),
            thumb: std::array::from_fn(|k| z(4 * PER_FINGER + k)),
        }
    }

    /// The extension scores of index, middle, ring, little and thumb for raw features `x`.
    pub fn forward(&self, x: &[f64; INPUTS]) -> [f64; DIGITS] {
        let inputs = self.inputs(x);
        std::array::from_fn(|d| match d {
            4 => self.thumb.forward(&inputs.thumb).1,
            f => self.finger.forward(&inputs.fingers[f]).1,
        })
    }

    /// The extension scores of index, middle, ring, little and thumb.
    pub fn scores(&self, hand: &Hand) -> [f64; DIGITS] {
        self.forward(&features(hand))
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

/// The fourteen features of the thumb (CMC 1, MCP 2, IP 3, tip 4), in palm sizes where they are
/// lengths: straightness (MCP → tip chord over path), the openings at MCP and IP, the tip's
/// distance to the nearest joint of the other fingers, to the index MCP and to the palm centre,
/// reach (wrist–tip over wrist–MCP), how far the tip lies beyond every finger joint along the
/// thumb's own direction, the cosine between that direction and the palm axis, and the tip's
/// distance to the little finger's MCP, to the CMC, and to the index tip, the middle PIP and
/// the index PIP.
pub fn thumb(hand: &Hand) -> [f64; THUMB_FEATURES] {
    let p = |i: usize| hand.point(i);
    let d = |a: usize, b: usize| hand.dist(a, b);
    let direction = unit(p(2).to(p(4)));
    let raw = [
        thumb_straightness(hand),
        opening(p(1), p(2), p(3)),
        opening(p(2), p(3), p(4)),
        hand.thumb_out(),
        d(4, 5),
        p(4).dist(hand.palm_centre()) / hand.palm(),
        d(WRIST, 4) / d(WRIST, 2).max(1e-12),
        thumb_beyond(hand),
        direction.dot(unit(p(WRIST).to(p(9)))),
        d(4, 17),
        d(1, 4),
        d(4, 8),
        d(4, 10),
        d(4, 6),
    ];
    raw.map(|v| v.clamp(-FEATURE_LIMIT, FEATURE_LIMIT))
}

/// The thumb's straightness: its MCP → tip chord over the path through the IP joint (1: straight).
pub fn thumb_straightness(hand: &Hand) -> f64 {
    hand.dist(2, 4) / (hand.dist(2, 3) + hand.dist(3, 4)).max(1e-12)
}

/// How far the thumb tip lies beyond every joint of the other fingers along the thumb's own
/// direction (MCP → tip), in palm sizes: positive for a thumb held out of the fist, negative
/// for one tucked over or beside the fingers.
pub fn thumb_beyond(hand: &Hand) -> f64 {
    let p = |i: usize| hand.point(i);
    let direction = unit(p(2).to(p(4)));
    let reach = p(2).to(p(4)).dot(direction);
    let farthest_finger = (5..21).map(|i| p(2).to(p(i)).dot(direction)).fold(f64::NEG_INFINITY, f64::max);
    (reach - farthest_finger) / hand.palm()
}

/// All features of a hand: the four fingers', index first, then the thumb's.
pub fn features(hand: &Hand) -> [f64; INPUTS] {
    let per: [[f64; PER_FINGER]; 4] = std::array::from_fn(|f| finger(hand, f));
    let thumb = thumb(hand);
    std::array::from_fn(|i| {
        if i < 4 * PER_FINGER { per[i / PER_FINGER][i % PER_FINGER] } else { thumb[i - 4 * PER_FINGER] }
    })
}
