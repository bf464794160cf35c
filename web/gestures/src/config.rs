//! Every threshold of the gesture rules, in one place, with its default.
//!
//! Distances are in units of the hand's palm size (the mean side of the wrist–index-MCP–pinky-MCP
//! triangle), or of the face's size (the distance between the eyes), so that they do not depend on
//! how far the person sits from the camera. The paper's thresholds were in raw image units; the
//! defaults here are their scale-free counterparts, tuned on the development set in
//! `../shared/data` (see `docs/gestures.md`).

use serde::{Deserialize, Serialize};

/// Thresholds of the per-frame hand rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HandConfig {
    /// A digit counts as extended above this extension score (see [`crate::fingers`]).
    pub extended_above: f64,
    /// A digit counts as flexed below this extension score; between the two it is unsure, and
    /// no gesture that needs it is recognised.
    pub flexed_below: f64,
    /// Open palm: the thumb tip at least this far from the middle and ring fingers' MCPs (a
    /// thumb folded across the palm, as in "four", is nearer).
    pub open_thumb_clear: f64,
    /// Open palm: neighbouring fingertips at least this far apart.
    pub open_spread: f64,
    /// Open palm: the thumb tip at least this far from the index tip (an OK sign's ring, with
    /// the other three fingers up, is nearer).
    pub open_thumb_index_apart: f64,
    /// The thumb counts as extended, whatever its network says, when it is this straight
    /// (MCP → tip chord over path) and its tip lies [`HandConfig::thumb_beyond`] beyond the
    /// fingers: a thumb held up in front of the curled fingers (knuckles to the camera) looks
    /// tucked to the network's other features.
    pub thumb_straight: f64,
    /// See [`HandConfig::thumb_straight`]: how far beyond every finger joint, along the thumb,
    /// its tip must lie, palm sizes.
    pub thumb_beyond: f64,
    /// The thumb counts as extended, whatever its network says, when it points up and its tip
    /// stands this far above every other landmark, palm sizes: a thumb raised above a fist held
    /// sideways, even bent at its joints, is a thumb up, never a fist.
    pub thumb_on_top: f64,
    /// Thumb up/down: the thumb's MCP → tip direction within this angle of straight up/down,
    /// degrees.
    pub thumb_cone_deg: f64,
    /// Thumb up/down: the thumb's MCP → tip direction within this angle of the knuckle line
    /// (little-finger MCP → index MCP), degrees. A thumb held up or down stands out from the
    /// index side of the fist, along that line; a fist's thumb, laid beside or over the curled
    /// fingers of an upright fist, runs across it.
    pub thumb_knuckles_deg: f64,
    /// Thumb up/down: the little finger's tip within this distance of its MCP, palm sizes. A
    /// curled little finger's tip stays near its knuckle; a "call me" holds it out (about a
    /// palm from it), however the network reads it.
    pub thumb_little_reach: f64,
    /// Fist: the thumb tip within this distance of the index's PIP (a fist's thumb lies over
    /// the curled fingers; a pinch's touches the index tip, a pointer's lies elsewhere).
    pub fist_thumb_over: f64,
    /// Fist and pointing up: no ring of thumb and index — their tips within this distance of
    /// each other while the index tip stands [`HandConfig::ring_reach`] from the palm centre.
    /// That ring is a pinch or an OK sign; a fist's index tip is curled into the palm, under
    /// the thumb, and a pointer's stands clear of it.
    pub ring_touch: f64,
    /// See [`HandConfig::ring_touch`]: how far from the palm centre the index tip of a ring
    /// stands, palm sizes.
    pub ring_reach: f64,
    /// Pointing up: the index's MCP → tip direction within this angle of straight up, degrees.
    pub pointing_cone_deg: f64,
    /// Pointing up: the thumb tip within this distance of a finger joint (a thumb held out
    /// from the index, as in an L, is farther; a pointer's thumb lies tucked or along the
    /// index).
    pub pointing_thumb_near: f64,
}

impl Default for HandConfig {
    fn default() -> Self {
        HandConfig {
            extended_above: 0.25,
            flexed_below: -0.25,
            open_thumb_clear: 0.5,
            open_spread: 0.1,
            open_thumb_index_apart: 0.5,
            thumb_straight: 0.85,
            thumb_beyond: 0.3,
            thumb_on_top: 0.15,
            thumb_cone_deg: 50.0,
            thumb_knuckles_deg: 50.0,
            thumb_little_reach: 0.85,
            fist_thumb_over: 0.85,
            ring_touch: 0.35,
            ring_reach: 0.8,
            pointing_cone_deg: 45.0,
            pointing_thumb_near: 0.8,
        }
    }
}

/// Thresholds of the head rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HeadConfig {
    /// Smallest excursion of the pitch signal between two turning points that counts (the
    /// paper's `nose_threshold`, here in face-size units).
    pub nod_amplitude: f64,
    /// Smallest excursion of the yaw signal (the paper's `jaw_threshold`).
    pub shake_amplitude: f64,
    /// Direction changes needed within the window.
    pub reversals: usize,
    /// Window for the reversals, ms (the paper's 400 ms is too short for a 1 Hz nod).
    pub window_ms: f64,
    /// Time constant of the signals' smoothing, ms (0: none): two exponential stages of half
    /// this each.
    pub smoothing_ms: f64,
    /// Longest time between two reversals of one gesture, ms: half the period of the slowest
    /// nod or shake recognised (700 ms: 0.7 Hz; people nod at 1–2.5 Hz, a lean, a slow look
    /// around or a detector jittering on a face moving across the frame swings slower).
    pub max_swing_ms: f64,
    /// How far the face may move across the image during a swing, in inter-eye distances per
    /// amplitude the swing's signal moved, for the swing to count (a nod or a shake barely
    /// moves the face; a person swaying or drifting across the frame moves it far while the
    /// detector's points jitter).
    pub travel_per_amplitude: f64,
    /// A swing must exceed this many times the landmark jitter of its signal (see
    /// [`crate::jitter`]), when that is more than its amplitude above.
    pub jitter_margin: f64,
    /// Nothing counts before a face has been seen this long, ms (its jitter is not measured
    /// yet).
    pub jitter_window_ms: f64,
    /// Time constant of the short-term jitter estimate, ms (the floor below is the lowest of
    /// these estimates, and reads lower the fewer frames each averages).
    pub jitter_average_ms: f64,
    /// The jitter used is the lowest short-term estimate over this long, ms.
    pub jitter_floor_ms: f64,
    /// Time constant of the smoothing of the eye line whose direction the signals are measured
    /// along and whose length they are measured in, ms (0: each frame's own).
    pub axis_smoothing_ms: f64,
    /// A reversal counts once the signal has come back by this share of the swing before it
    /// (as well as by the amplitude): a nod or shake swings back and forth, a look aside that
    /// is held only flickers by its jitter at the far end.
    pub return_share: f64,
}

impl Default for HeadConfig {
    fn default() -> Self {
        // Measured on a real face's turned mesh (tests/browser/tools/make_head_media.py): a 10°
        // nod (±5°) moves the nose ≈ 0.26 eye distances across the eye line against the face
        // sides from one turn to the next, a 10° shake ≈ 0.2–0.3 along it; landmark jitter is
        // ≈ 0.01 a frame (0.02–0.03 from the detector on a face moving across the frame). The
        // amplitudes, the smoothing and the jitter margin and average were tuned on the generated
        // sequences' tuning seeds (crate::head_sim::TUNING_SEEDS): no look-alike gives a command
        // there, nor with smoothing of 115–130 ms or a margin of 4.25–5; 120 ms misses the
        // rendered 2.5 Hz 10° shake through the real FaceDetector (docs/gestures.md).
        HeadConfig {
            nod_amplitude: 0.1,
            shake_amplitude: 0.08,
            reversals: 2,
            window_ms: 1500.0,
            smoothing_ms: 115.0,
            max_swing_ms: 700.0,
            travel_per_amplitude: 0.3,
            jitter_margin: 4.5,
            jitter_window_ms: 1000.0,
            jitter_average_ms: 2000.0,
            jitter_floor_ms: 3000.0,
            axis_smoothing_ms: 300.0,
            return_share: 0.6,
        }
    }
}

/// The temporal layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TemporalConfig {
    /// Exponential smoothing factor of the hand landmarks (weight of the new frame).
    pub alpha: f64,
    /// A hand gesture must hold this long before it counts, ms.
    pub hold_ms: f64,
    /// No second command within this time of the last one, ms.
    pub cooldown_ms: f64,
    /// A hand or face unseen for this long is gone, ms (resets the smoothing and the hold).
    pub lost_after_ms: f64,
}

impl Default for TemporalConfig {
    fn default() -> Self {
        TemporalConfig { alpha: 0.6, hold_ms: 300.0, cooldown_ms: 1000.0, lost_after_ms: 300.0 }
    }
}

/// All thresholds.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GestureConfig {
    /// Hand rules.
    pub hand: HandConfig,
    /// Head rules.
    pub head: HeadConfig,
    /// Temporal layer.
    pub temporal: TemporalConfig,
}
