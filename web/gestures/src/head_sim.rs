//! Head-gesture sequences made from a real face mesh, for judging the head rules on many
//! people-like cases: nods and shakes, and the look-alikes that must give nothing.
//!
//! The mesh is one real face: MediaPipe Face Mesh's 478 points, with their relative depth, found
//! on a portrait by `tests/browser/tools/make_head_media.py` (`face_mesh.json` beside the head
//! media). A sequence turns that mesh in 3-D about the top of the neck (below the ears, at
//! their depth), projects it onto a 640 × 480 frame with the face 60–200 px wide (a person
//! 1.2–0.4 m from a laptop camera), adds the landmark jitter a detector shows (Gaussian, 0.3–2 px
//! per coordinate, independent per point and frame), and samples it at 15–30 frames a second
//! with a few ms of timing jitter. Every sequence also has a slow sway of a degree or two and a
//! small drift of the head, as a seated person has. The landmarks go to the rules either as the
//! 478 mesh points or as FaceDetector's 6 keypoints taken from them (iris centres, nose tip,
//! mouth centre, face sides), with or without the frame's size (without it x is divided by the
//! width, y by the height, as MediaPipe normalises them, so the face is squeezed to 3:4).
//!
//! Motions ([`Kind`]): a nod (pitch) or shake (yaw) of 8–30° peak to peak at 0.8–2.5 Hz for 2–3
//! cycles; and holding still, one look aside (15–40°) or down (15–35°), a lean of the body
//! (the picture rolls 5–15° and shifts), a drift across the frame (0.1–0.4 of its width at
//! 0.3–0.8 Hz), talking (fast small pitch jitter: three sines of 3–6 Hz, 0.4–1.2° each), and
//! glancing between the screen and the dog (two or three looks of 20–45° to the same side, held
//! 0.5–1.2 s, 0.8–2 s apart). Every draw comes from the scenario's seed, so a seed always makes
//! the same sequence: the rules were tuned on [`TUNING_SEEDS`] and are judged on
//! [`HELD_BACK_SEEDS`].

use std::ops::Range;

use crate::config::GestureConfig;
use crate::head::Face;
use crate::points::P;
use crate::rng::Rng;
use crate::temporal::{Frame, Recognizer};

/// The seeds the head rules' thresholds were tuned on.
pub const TUNING_SEEDS: Range<u64> = 0..400;
/// Seeds never looked at while tuning: the figures reported and tested are on these.
pub const HELD_BACK_SEEDS: Range<u64> = 1000..1100;
/// A nod or shake is *clear* when its swing is at least this many times the jitter its signal
/// gets in a frame ([`clarity`]); fainter ones may be missed (never mistaken).
pub const CLEAR: f64 = 8.0;

/// Points of the refined Face Mesh.
const MESH_POINTS: usize = 478;
/// FaceDetector's 6 keypoints from mesh points, each the midpoint of a pair: the iris centres,
/// the nose tip, the mouth's centre between the lips, and the face sides by the ears.
const KEYPOINTS_FROM_MESH: [(usize, usize); 6] = [(468, 468), (473, 473), (1, 1), (13, 14), (234, 234), (454, 454)];

/// Frame size the sequences are projected onto, pixels.
pub const FRAME: (f64, f64) = (640.0, 480.0);

/// A real face's mesh: 478 points in pixels, z with the scale of x.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceMesh {
    points: Vec<[f64; 3]>,
}

impl FaceMesh {
    /// The mesh from `face_mesh.json` (`{"points": [[x, y, z] × 478], …}`).
    pub fn from_json(text: &str) -> Result<FaceMesh, String> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        let points = value["points"].as_array().ok_or("no \"points\" array")?;
        let points: Vec<[f64; 3]> = points
            .iter()
            .map(|p| {
                let c = p.as_array().filter(|c| c.len() == 3).ok_or("a point must be [x, y, z]")?;
                let v: Vec<f64> = c.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
                if v.iter().all(|x| x.is_finite()) {
                    Ok([v[0], v[1], v[2]])
                } else {
                    Err("a coordinate is not a number")
                }
            })
            .collect::<Result<_, _>>()?;
        if points.len() != MESH_POINTS {
            return Err(format!("expected {MESH_POINTS} points, got {}", points.len()));
        }
        Ok(FaceMesh { points })
    }
}

/// What the head does in a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// A nod: should stand the dog up.
    Nod,
    /// A shake: should sit it down.
    Shake,
    /// Holding still (with the natural sway).
    Still,
    /// One look aside and back.
    LookAside,
    /// One look down and back.
    LookDown,
    /// A lean of the body to one side and back.
    Lean,
    /// Drifting across the frame and back.
    Drift,
    /// Talking: small fast nods of the head.
    Talk,
    /// Glancing between the screen and the dog, two or three times.
    Glance,
}

impl Kind {
    /// Every kind, nods and shakes first.
    pub const ALL: [Kind; 9] = [
        Kind::Nod,
        Kind::Shake,
        Kind::Still,
        Kind::LookAside,
        Kind::LookDown,
        Kind::Lean,
        Kind::Drift,
        Kind::Talk,
        Kind::Glance,
    ];

    /// The kind's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Nod => "nod",
            Kind::Shake => "shake",
            Kind::Still => "holding still",
            Kind::LookAside => "one look aside",
            Kind::LookDown => "one look down",
            Kind::Lean => "lean",
            Kind::Drift => "drift",
            Kind::Talk => "talking",
            Kind::Glance => "glancing screen ↔ dog",
        }
    }

    /// The command the sequence should give (none for a look-alike).
    pub fn command(self) -> Option<&'static str> {
        match self {
            Kind::Nod => Some("STAND"),
            Kind::Shake => Some("SIT"),
            _ => None,
        }
    }
}

/// Which landmarks the rules get.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Source {
    /// FaceDetector's 6 keypoints.
    Keypoints,
    /// Face Mesh's 478 points.
    Mesh,
}

/// One sequence's settings, all drawn from its seed by [`Scenario::draw`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// What the head does.
    pub kind: Kind,
    /// Which landmarks.
    pub source: Source,
    /// Whether the frame's size comes with the landmarks.
    pub with_size: bool,
    /// The seed everything below came from (and the jitter will).
    pub seed: u64,
    /// Face width (side to side), pixels.
    pub face_px: f64,
    /// Landmark jitter, pixels (standard deviation per coordinate).
    pub jitter_px: f64,
    /// Frames a second.
    pub fps: f64,
    /// The motion's size, degrees (peak to peak for a nod or shake, the turn for a look).
    pub amplitude_deg: f64,
    /// The motion's frequency, Hz (nods, shakes, drifts).
    pub freq_hz: f64,
}

impl Scenario {
    /// The scenario of `kind` for `seed`, its settings drawn from the ranges in the module's doc.
    pub fn draw(kind: Kind, source: Source, with_size: bool, seed: u64) -> Scenario {
        let mut rng = Rng(seed ^ 0x005e_ed0f_4ead);
        let (amplitude_deg, freq_hz) = match kind {
            Kind::Nod | Kind::Shake => (rng.between(8.0, 30.0), rng.between(0.8, 2.5)),
            Kind::LookAside => (rng.between(15.0, 40.0), 0.0),
            Kind::LookDown => (rng.between(15.0, 35.0), 0.0),
            Kind::Lean => (rng.between(5.0, 15.0), 0.0),
            Kind::Drift => (rng.between(0.1, 0.4), rng.between(0.3, 0.8)),
            Kind::Talk => (rng.between(0.4, 1.2), rng.between(3.0, 6.0)),
            Kind::Glance => (rng.between(20.0, 45.0), 0.0),
            Kind::Still => (0.0, 0.0),
        };
        Scenario {
            kind,
            source,
            with_size,
            seed,
            face_px: rng.between(60.0, 200.0),
            jitter_px: rng.between(0.3, 2.0),
            fps: rng.between(15.0, 30.0),
            amplitude_deg,
            freq_hz,
        }
    }
}

/// Head pose at one instant: pitch (down positive), yaw, roll in degrees, and the head's shift
/// in the frame in pixels.
#[derive(Debug, Clone, Copy, Default)]
struct Pose {
    pitch: f64,
    yaw: f64,
    roll: f64,
    shift: (f64, f64),
}

fn smooth_step(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// One look: turn over `moving` s, hold `hold` s, come back; 0 → 1 → 0.
fn look(t: f64, start: f64, moving: f64, hold: f64) -> f64 {
    smooth_step((t - start) / moving) - smooth_step((t - start - moving - hold) / moving)
}

/// The motion of a scenario: its duration and the pose at each instant.
struct Motion {
    seconds: f64,
    pose: Box<dyn Fn(f64) -> Pose>,
}

fn motion(s: &Scenario, rng: &mut Rng) -> Motion {
    use std::f64::consts::TAU;
    let a = s.amplitude_deg;
    let f = s.freq_hz;
    // The face has been in view a while before it moves (the rules measure its jitter first).
    let lead = rng.between(1.2, 2.5);
    match s.kind {
        Kind::Nod | Kind::Shake => {
            let cycles = rng.between(2.0, 3.0);
            let active = cycles / f;
            let nod = s.kind == Kind::Nod;
            let phase = if rng.unit() < 0.5 { 0.0 } else { std::f64::consts::PI };
            Motion {
                seconds: lead + active + 1.0,
                pose: Box::new(move |t| {
                    let u = t - lead;
                    let v = if (0.0..=active).contains(&u) { a / 2.0 * (TAU * f * u + phase).sin() } else { 0.0 };
                    if nod { Pose { pitch: v, ..Pose::default() } } else { Pose { yaw: v, ..Pose::default() } }
                }),
            }
        }
        Kind::Still => Motion { seconds: 5.0, pose: Box::new(|_| Pose::default()) },
        Kind::LookAside | Kind::LookDown => {
            let (moving, hold, sign) = (rng.between(0.3, 0.6), rng.between(0.5, 1.5), rng.sign());
            let down = s.kind == Kind::LookDown;
            Motion {
                seconds: lead + 2.0 * moving + hold + 1.2,
                pose: Box::new(move |t| {
                    let k = a * look(t, lead, moving, hold);
                    if down { Pose { pitch: k, ..Pose::default() } } else { Pose { yaw: sign * k, ..Pose::default() } }
                }),
            }
        }
        Kind::Lean => {
            let (seconds, sign) = (rng.between(2.5, 4.0), rng.sign());
            let forward = rng.between(0.0, 6.0);
            Motion {
                seconds: seconds + 0.5,
                pose: Box::new(move |t| {
                    let k = (std::f64::consts::PI * (t / seconds).clamp(0.0, 1.0)).sin();
                    Pose {
                        pitch: forward * k,
                        roll: sign * a * k,
                        shift: (sign * 0.06 * FRAME.0 * k, 0.0),
                        ..Pose::default()
                    }
                }),
            }
        }
        Kind::Drift => Motion {
            seconds: 4.0,
            pose: Box::new(move |t| Pose { shift: (a / 2.0 * FRAME.0 * (TAU * f * t).sin(), 0.0), ..Pose::default() }),
        },
        Kind::Talk => {
            let parts: Vec<(f64, f64, f64)> =
                (0..3).map(|_| (rng.between(0.4, 1.2), rng.between(3.0, 6.0), rng.between(0.0, TAU))).collect();
            Motion {
                seconds: 5.0,
                pose: Box::new(move |t| Pose {
                    pitch: parts.iter().map(|(amp, fr, ph)| amp * (TAU * fr * t + ph).sin()).sum(),
                    ..Pose::default()
                }),
            }
        }
        Kind::Glance => {
            let sign = rng.sign();
            let mut looks = Vec::new();
            let mut at = lead;
            for _ in 0..(2 + usize::from(rng.unit() < 0.5)) {
                let (moving, hold) = (rng.between(0.3, 0.5), rng.between(0.5, 1.2));
                looks.push((at, moving, hold));
                at += 2.0 * moving + hold + rng.between(0.8, 2.0);
            }
            Motion {
                seconds: at + 0.5,
                pose: Box::new(move |t| Pose {
                    yaw: sign * a * looks.iter().map(|&(start, m, h)| look(t, start, m, h)).sum::<f64>(),
                    ..Pose::default()
                }),
            }
        }
    }
}

/// Rotation (pitch about x, then yaw about y; y down, z away from the camera) and roll about the
/// camera axis, applied to `v`.
fn turn(v: [f64; 3], pose: &Pose) -> [f64; 3] {
    let (sp, cp) = pose.pitch.to_radians().sin_cos();
    let (sy, cy) = pose.yaw.to_radians().sin_cos();
    let (sr, cr) = pose.roll.to_radians().sin_cos();
    let [x, y, z] = v;
    let (y, z) = (cp * y - sp * z, sp * y + cp * z);
    let (x, z) = (cy * x + sy * z, -sy * x + cy * z);
    [cr * x - sr * y, sr * x + cr * y, z]
}

/// The frames of a scenario: the face's landmarks as the rules receive them (a frame's face is
/// `None` only if its points collapse, which a real mesh's never do).
pub fn frames(mesh: &FaceMesh, s: &Scenario) -> Vec<Frame> {
    let mut rng = Rng(s.seed.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ 0xface);
    let motion = motion(s, &mut rng);
    let sides = [mesh.points[234], mesh.points[454]];
    let width = ((sides[1][0] - sides[0][0]).powi(2) + (sides[1][1] - sides[0][1]).powi(2)).sqrt();
    let pivot = [
        (sides[0][0] + sides[1][0]) / 2.0,
        (sides[0][1] + sides[1][1]) / 2.0 + 0.45 * width,
        (sides[0][2] + sides[1][2]) / 2.0,
    ];
    let scale = s.face_px / width;
    let centre = (FRAME.0 * rng.between(0.35, 0.65), FRAME.1 * rng.between(0.45, 0.65));
    // The natural sway of a seated person: slow sines on pitch and yaw, a slow drift.
    let sway: Vec<(f64, f64)> =
        (0..6).map(|_| (rng.between(0.15, 0.45), rng.between(0.0, std::f64::consts::TAU))).collect();
    let sway_size = rng.between(0.5, 1.5);
    let wave = |t: f64, k: usize| (std::f64::consts::TAU * sway[k].0 * t + sway[k].1).sin();
    let mut frames = Vec::new();
    let mut t = 0.0;
    while t < motion.seconds {
        let mut pose = (motion.pose)(t);
        pose.pitch += sway_size * (0.6 * wave(t, 0) + 0.4 * wave(t, 1));
        pose.yaw += sway_size * (0.6 * wave(t, 2) + 0.4 * wave(t, 3));
        pose.shift.0 += 0.01 * s.face_px * wave(t, 4);
        pose.shift.1 += 0.01 * s.face_px * wave(t, 5);
        let place = |i: usize| {
            let p = mesh.points[i];
            let q = turn([p[0] - pivot[0], p[1] - pivot[1], p[2] - pivot[2]], &pose);
            P { x: centre.0 + pose.shift.0 + scale * q[0], y: centre.1 + pose.shift.1 + scale * (q[1] - 0.45 * width) }
        };
        let clean: Vec<P> = match s.source {
            Source::Mesh => (0..MESH_POINTS).map(place).collect(),
            Source::Keypoints => KEYPOINTS_FROM_MESH
                .iter()
                .map(|&(a, b)| {
                    let (pa, pb) = (place(a), place(b));
                    P { x: (pa.x + pb.x) / 2.0, y: (pa.y + pb.y) / 2.0 }
                })
                .collect(),
        };
        // Every landmark the detector reports jitters on its own.
        let chosen: Vec<P> = clean
            .iter()
            .map(|p| P { x: p.x + s.jitter_px * rng.normal(), y: p.y + s.jitter_px * rng.normal() })
            .collect();
        let width_unit = if s.with_size { FRAME.1 } else { FRAME.0 };
        let normalised: Vec<P> = chosen.iter().map(|p| P { x: p.x / width_unit, y: p.y / FRAME.1 }).collect();
        frames.push(Frame { t_ms: t * 1000.0, hand: None, face: Face::new(&normalised).ok() });
        t += 1.0 / s.fps + rng.between(-0.003, 0.003);
    }
    frames
}

/// How clearly a nod or shake stands out of its landmark jitter: the peak-to-peak swing of its
/// signal (pitch for a nod, yaw for a shake) without jitter, over the standard deviation the
/// jitter adds to that signal in a frame; `noisy` are the scenario's [`frames`]. `None` for the
/// look-alikes.
pub fn clarity(mesh: &FaceMesh, s: &Scenario, noisy: &[Frame]) -> Option<f64> {
    let signal =
        |f: &Frame| f.face.as_ref().map(|face| if s.kind == Kind::Nod { face.signals().0 } else { face.signals().1 });
    s.kind.command()?;
    let clean: Vec<f64> = frames(mesh, &Scenario { jitter_px: 0.0, ..s.clone() }).iter().filter_map(signal).collect();
    let noisy: Vec<f64> = noisy.iter().filter_map(signal).collect();
    let swing =
        clean.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) - clean.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let n = clean.len().min(noisy.len()).max(1) as f64;
    let noise = (clean.iter().zip(&noisy).map(|(c, v)| (v - c).powi(2)).sum::<f64>() / n).sqrt();
    Some(swing / noise.max(1e-12))
}

/// What the rules made of one sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The commands the whole pipeline emitted, in order.
    pub commands: Vec<&'static str>,
    /// How clearly a nod or shake stood out of its jitter ([`clarity`]).
    pub clarity: Option<f64>,
}

impl Outcome {
    /// Its command (and no other) for a nod or shake, nothing for a look-alike.
    pub fn right(&self, kind: Kind) -> bool {
        match kind.command() {
            Some(c) => !self.commands.is_empty() && self.commands.iter().all(|g| *g == c),
            None => self.commands.is_empty(),
        }
    }

    /// Whether any command other than the kind's came (STAND from a shake, SIT from a nod, or
    /// anything from a look-alike): the failure that moves the dog wrongly.
    pub fn wrong_command(&self, kind: Kind) -> bool {
        self.commands.iter().any(|g| Some(*g) != kind.command())
    }
}

/// Run a scenario's frames through the whole temporal pipeline (as `pawlink-classify --mode
/// stream` does).
pub fn outcome(mesh: &FaceMesh, s: &Scenario, config: &GestureConfig) -> Outcome {
    let mut recognizer = Recognizer::new(config.clone());
    let noisy = frames(mesh, s);
    let commands = noisy.iter().flat_map(|f| recognizer.push(f)).map(|e| e.command).collect();
    Outcome { commands, clarity: clarity(mesh, s, &noisy) }
}

/// The four ways the rules receive a face: keypoints or mesh points, with and without the
/// frame's size.
pub const VARIANTS: [(Source, bool); 4] =
    [(Source::Keypoints, true), (Source::Keypoints, false), (Source::Mesh, true), (Source::Mesh, false)];

/// What the rules made of the sequences of one kind, source and size setting over some seeds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    /// Sequences run.
    pub all: u32,
    /// Of those, right ([`Outcome::right`]).
    pub right: u32,
    /// Sequences that stand clear of their jitter ([`CLEAR`]; every look-alike does).
    pub clear: u32,
    /// Of the clear ones, right.
    pub clear_right: u32,
    /// The sequences that gave a command other than their kind's, with the commands.
    pub wrong: Vec<(Scenario, Vec<&'static str>)>,
}

/// Run the sequences of `kind` for every seed of `seeds` through the whole pipeline ([`outcome`]).
pub fn tally(
    mesh: &FaceMesh,
    kind: Kind,
    (source, with_size): (Source, bool),
    seeds: Range<u64>,
    config: &GestureConfig,
) -> Tally {
    let mut t = Tally::default();
    for seed in seeds {
        let scenario = Scenario::draw(kind, source, with_size, seed);
        let out = outcome(mesh, &scenario, config);
        let right = u32::from(out.right(kind));
        t.all += 1;
        t.right += right;
        if out.clarity.is_none_or(|c| c >= CLEAR) {
            t.clear += 1;
            t.clear_right += right;
        }
        if out.wrong_command(kind) {
            t.wrong.push((scenario, out.commands));
        }
    }
    t
}
