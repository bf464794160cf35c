//! Head gestures from face landmarks: a nod is the pitch signal turning back and forth, a shake
//! the yaw signal, each measured relative to the face itself so that moving, leaning or drifting
//! in the frame changes nothing.
//!
//! Two landmark sets feed the same rules: MediaPipe FaceDetector's 6 keypoints (right eye, left
//! eye, nose tip, mouth, right ear tragion, left ear tragion) and the 468/478-point Face Mesh
//! (nose tip 1, the eyes' centres between their corners 33–133 and 362–263, face sides 234 and
//! 454), the same points as the keypoints name.
//!
//! - pitch signal: the nose tip's offset from the face sides' midpoint, across the eye line,
//!   in inter-eye distances (it grows as the head tips forward). The sides lie far behind the
//!   nose (in the real face's mesh the nose tip stands 0.28 face widths in front of the eyes and
//!   0.70 in front of the sides), so a nod moves the nose 2.5 times as far against them as
//!   against the eyes, for the same jitter where every point jitters alike (two points
//!   averaged either way; the real FaceDetector's ear points jitter more: docs/gestures.md);
//! - yaw signal: the nose tip's offset from the ears' (face sides') midpoint, along the eye
//!   line, in inter-eye distances (it follows the head turning).
//!
//! A gesture is a run of reversals, each within `max_swing_ms` of the one before, so that a
//! lean or two slow looks aside, which also reverse the signals, do not count; and a swing of
//! one signal counts only when neither the other signal (in units of their amplitudes) nor the
//! face's place in the image (in `travel_per_amplitude`) changed more meanwhile, so that a look
//! down, which jolts the detector's ear points, is not a shake, and a person swaying across the
//! frame, whose detector points jitter, is not nodding.
//!
//! Both signals are smoothed over time (a time constant, so the frame rate does not matter)
//! before their reversals are counted: landmark jitter of a pixel is a sizeable part of a small
//! nod's signal, and unsmoothed it adds reversals of its own. And a swing must stand clear of
//! the jitter measured on the face in view ([`crate::jitter`]): it grows with the distance to
//! the camera and falls with light, and nothing counts before it has been measured (the first
//! `jitter_window_ms` a face is in view).

use crate::config::HeadConfig;
use crate::gesture::Gesture;
use crate::jitter::Jitter;
use crate::points::{FrameError, P};

/// The points a head pose is read from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Face {
    right_eye: P,
    left_eye: P,
    nose: P,
    right_side: P,
    left_side: P,
}

impl Face {
    /// A face from FaceDetector's 6 keypoints or Face Mesh's 468 or 478 points.
    pub fn new(points: &[P]) -> Result<Face, FrameError> {
        let face = match points.len() {
            6 => Face {
                right_eye: points[0],
                left_eye: points[1],
                nose: points[2],
                right_side: points[4],
                left_side: points[5],
            },
            468 | 478 => Face {
                right_eye: midpoint(points[33], points[133]),
                left_eye: midpoint(points[362], points[263]),
                nose: points[1],
                right_side: points[234],
                left_side: points[454],
            },
            got => return Err(FrameError::WrongCount { expected: "6, 468 or 478 face", got }),
        };
        if face.right_eye.dist(face.left_eye) < 1e-6 {
            return Err(FrameError::Degenerate);
        }
        Ok(face)
    }

    /// Where the face is: the eyes' midpoint, in inter-eye distances from the image origin.
    pub fn position(&self) -> P {
        let size = self.right_eye.dist(self.left_eye);
        P { x: (self.right_eye.x + self.left_eye.x) / 2.0 / size, y: (self.right_eye.y + self.left_eye.y) / 2.0 / size }
    }

    /// The eye line: right eye → left eye, in image units (its length is the inter-eye
    /// distance).
    pub fn eye_line(&self) -> P {
        self.right_eye.to(self.left_eye)
    }

    /// (pitch, yaw) signals in inter-eye distances, measured along and across this frame's
    /// own eye line.
    pub fn signals(&self) -> (f64, f64) {
        let line = self.eye_line();
        let size = line.norm();
        let (pitch, yaw) = self.offsets_along(P { x: line.x / size, y: line.y / size });
        (pitch / size, yaw / size)
    }

    /// The nose's (pitch, yaw) offsets in image units from the face sides' midpoint, across and
    /// along `along` (a unit vector near the eye line: the detector smooths it over time, see
    /// [`crate::config::HeadConfig::axis_smoothing_ms`]).
    pub fn offsets_along(&self, along: P) -> (f64, f64) {
        // Perpendicular to the eye line, pointing down the face (y grows downwards).
        let across = P { x: -along.y, y: along.x };
        let across = if across.y < 0.0 { P { x: -across.x, y: -across.y } } else { across };
        let offset = midpoint(self.right_side, self.left_side).to(self.nose);
        (offset.dot(across), offset.dot(along))
    }
}

fn midpoint(a: P, b: P) -> P {
    P { x: (a.x + b.x) / 2.0, y: (a.y + b.y) / 2.0 }
}

/// Exponential smoothing with time constant `tau_ms` (0: none), a time constant so that the
/// frame rate does not matter: `state` holds the last sample's time and the smoothed values.
fn follow<const N: usize>(state: &mut Option<(f64, [f64; N])>, t_ms: f64, now: [f64; N], tau_ms: f64) -> [f64; N] {
    let out = match *state {
        Some((t0, old)) if tau_ms > 0.0 => {
            let a = 1.0 - (-(t_ms - t0).max(0.0) / tau_ms).exp();
            std::array::from_fn(|k| old[k] + a * (now[k] - old[k]))
        }
        _ => now,
    };
    *state = Some((t_ms, out));
    out
}

/// Counts direction reversals of one signal, with hysteresis.
#[derive(Debug, Clone, Default)]
pub struct Reversals {
    /// Lowest and highest values before a first swing of at least the amplitude.
    range: Option<(f64, f64)>,
    /// Direction of the current swing (+1 up, −1 down), once one is established.
    direction: Option<f64>,
    /// The value the current swing started from (the previous swing's extreme).
    origin: f64,
    /// The extreme value of the current swing.
    extreme: f64,
    /// When the current swing began, ms.
    swing_start: f64,
    /// Times of the reversals that count, ms.
    times: Vec<f64>,
}

impl Reversals {
    /// Take a sample. A first swing begins once the signal has spanned `amplitude`; after it a
    /// reversal happens each time the signal comes back from the swing's extreme by more than
    /// `amplitude` and by more than `share` of the swing itself (origin to extreme): a head
    /// that swings back and forth comes back by much of each swing, while one that turned far
    /// and holds there only flickers by its jitter. Returns the start time of the swing that
    /// just ended in a reversal; the caller decides whether it counts ([`Reversals::count`]).
    pub fn push(&mut self, t_ms: f64, value: f64, amplitude: f64, share: f64) -> Option<f64> {
        let Some(dir) = self.direction else {
            let (low, high) = self.range.map_or((value, value), |(l, h)| (l.min(value), h.max(value)));
            self.range = Some((low, high));
            if high - low > amplitude {
                let up = value >= high;
                self.direction = Some(if up { 1.0 } else { -1.0 });
                self.origin = if up { low } else { high };
                self.extreme = value;
                self.swing_start = t_ms;
            }
            return None;
        };
        let back = (self.extreme - value) * dir;
        if (value - self.extreme) * dir > 0.0 {
            self.extreme = value;
            None
        } else if back > amplitude && back > share * (self.extreme - self.origin).abs() {
            let started = self.swing_start;
            self.direction = Some(-dir);
            self.origin = self.extreme;
            self.extreme = value;
            self.swing_start = t_ms;
            Some(started)
        } else {
            None
        }
    }

    /// Count a reversal at `t_ms`. One more than `max_swing_ms` after the previous one starts a
    /// new run: a nod or shake swings back and forth briskly, a lean or a slow look around does
    /// not.
    pub fn count(&mut self, t_ms: f64, max_swing_ms: f64) {
        if self.times.last().is_some_and(|&last| t_ms - last > max_swing_ms) {
            self.times.clear();
        }
        self.times.push(t_ms);
    }

    /// Reversals counted within the last `window_ms` before `now_ms`.
    pub fn within(&mut self, now_ms: f64, window_ms: f64) -> usize {
        self.times.retain(|&t| now_ms - t <= window_ms);
        self.times.len()
    }

    /// Forget everything.
    pub fn reset(&mut self) {
        *self = Reversals::default();
    }
}

/// The head channel: nods and shakes.
#[derive(Debug, Clone, Default)]
pub struct HeadDetector {
    pitch: Reversals,
    yaw: Reversals,
    /// The two smoothing stages' last sample time, ms, and signals: pitch, yaw, face x, face y.
    smoothed: [Option<(f64, [f64; 4])>; 2],
    /// Recent smoothed signals, each in its own unit (pitch and yaw in their amplitudes, the
    /// face's position in `travel_per_amplitude`), with their time.
    history: std::collections::VecDeque<(f64, [f64; 4])>,
    /// The time of the last sample, ms, and the smoothed eye line (right eye → left eye, x and
    /// y in image units).
    eyes: Option<(f64, [f64; 2])>,
    /// The pitch signal's landmark jitter, in image units (not eye distances: see
    /// [`HeadDetector::push`]).
    pitch_jitter: Jitter,
    /// The yaw signal's landmark jitter, in image units.
    yaw_jitter: Jitter,
}

/// Which signal: the pitch, the yaw, the face's position across and down the image.
const PITCH: usize = 0;
const YAW: usize = 1;
const ACROSS: usize = 2;
const DOWN: usize = 3;

impl HeadDetector {
    /// Take a face at `t_ms`; returns a nod or shake when one completes.
    pub fn push(&mut self, t_ms: f64, face: &Face, config: &HeadConfig) -> Option<Gesture> {
        let eyes = self.eyes(t_ms, face.eye_line(), config.axis_smoothing_ms);
        let size = eyes.norm().max(1e-12);
        let (pitch_offset, yaw_offset) = face.offsets_along(P { x: eyes.x / size, y: eyes.y / size });
        // The jitter is the detector's, in the image: measured there, and read in eye distances
        // at the face's present size. A face turned aside shows its eyes closer together, so the
        // same pixels of jitter are more of each signal than they were while it faced the camera.
        let floors = (
            self.pitch_jitter.push(
                t_ms,
                pitch_offset,
                config.jitter_average_ms,
                config.jitter_window_ms,
                config.jitter_floor_ms,
            ),
            self.yaw_jitter.push(
                t_ms,
                yaw_offset,
                config.jitter_average_ms,
                config.jitter_window_ms,
                config.jitter_floor_ms,
            ),
        );
        let (pitch, yaw) = (pitch_offset / size, yaw_offset / size);
        let at = face.position();
        let [pitch, yaw, x, y] = self.smooth(t_ms, [pitch, yaw, at.x, at.y], config.smoothing_ms);
        let travel = config.travel_per_amplitude.max(1e-9);
        let scaled =
            [pitch / config.nod_amplitude.max(1e-9), yaw / config.shake_amplitude.max(1e-9), x / travel, y / travel];
        self.history.push_back((t_ms, scaled));
        while self.history.front().is_some_and(|&(t, _)| t_ms - t > config.window_ms) {
            self.history.pop_front();
        }
        // Until the jitter is measured, nothing counts; then a swing must stand clear of it.
        let (Some(pitch_floor), Some(yaw_floor)) = floors else { return None };
        let nod_amplitude = config.nod_amplitude.max(config.jitter_margin * pitch_floor / size);
        let shake_amplitude = config.shake_amplitude.max(config.jitter_margin * yaw_floor / size);
        if let Some(start) = self.pitch.push(t_ms, pitch, nod_amplitude, config.return_share)
            && self.dominant(start) == PITCH
        {
            self.pitch.count(t_ms, config.max_swing_ms);
        }
        if let Some(start) = self.yaw.push(t_ms, yaw, shake_amplitude, config.return_share)
            && self.dominant(start) == YAW
        {
            self.yaw.count(t_ms, config.max_swing_ms);
        }
        let nods = self.pitch.within(t_ms, config.window_ms);
        let shakes = self.yaw.within(t_ms, config.window_ms);
        let gesture = if nods >= config.reversals && nods >= shakes {
            Some(Gesture::Nod)
        } else if shakes >= config.reversals {
            Some(Gesture::Shake)
        } else {
            None
        };
        if gesture.is_some() {
            self.clear_reversals();
        }
        gesture
    }

    /// What changed most since `since_ms`, each signal in its own unit: a swing of the pitch or
    /// the yaw counts only when neither the other one nor the face's place in the image changed
    /// more meanwhile (a look down jolts the detector's ear points sideways; a turn tilts its
    /// eye line; a face moving across the frame makes the detector's points jitter).
    fn dominant(&self, since_ms: f64) -> usize {
        let span = |k: usize| {
            let (lo, hi) = self
                .history
                .iter()
                .filter(|h| h.0 >= since_ms)
                .map(|h| h.1[k])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
            hi - lo
        };
        let spans = [span(PITCH), span(YAW), span(ACROSS), span(DOWN)];
        (0..spans.len()).fold(PITCH, |best, k| if spans[k] > spans[best] { k } else { best })
    }

    /// The eye line smoothed with time constant `tau_ms` (0: this frame's). Its direction is
    /// what the signals are measured along: the face's roll changes slowly, while a pixel of
    /// jitter on the eyes tilts the frame's own eye line enough to leak into the yaw whenever
    /// the nose sits far below the face's sides (a look down) and into the pitch when it sits
    /// far aside (a look aside). Its length is the face's present size.
    fn eyes(&mut self, t_ms: f64, now: P, tau_ms: f64) -> P {
        let [x, y] = follow(&mut self.eyes, t_ms, [now.x, now.y], tau_ms);
        P { x, y }
    }

    /// The signals (pitch, yaw, face x, face y) through two exponential stages of `tau_ms / 2`
    /// each (0: none). It falls off more steeply than one stage of `tau_ms`, letting through the
    /// same share of white landmark jitter: at 115 ms, 0.55 of a 2.5 Hz nod's swing (one stage:
    /// 0.48) and 0.18 of a 6 Hz wobble of the head while talking (one stage: 0.23).
    fn smooth(&mut self, t_ms: f64, now: [f64; 4], tau_ms: f64) -> [f64; 4] {
        let [first, second] = &mut self.smoothed;
        let once = follow(first, t_ms, now, tau_ms / 2.0);
        follow(second, t_ms, once, tau_ms / 2.0)
    }

    /// Forget the reversals seen so far (a gesture was recognised).
    fn clear_reversals(&mut self) {
        self.pitch.reset();
        self.yaw.reset();
    }

    /// Forget the face (it left the frame).
    pub fn reset(&mut self) {
        *self = HeadDetector::default();
    }
}
