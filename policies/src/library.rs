//! The gestures a robot can perform: the policies found in a models folder, each checked
//! against the robot when loaded. A manifest names the gesture its policy performs (`G1` …) or
//! `none` for a primitive that only composite gestures use. Composite gestures are built from
//! the policies present:
//!
//! - **G4 waiting**: the paw-lift policy (G1) and the `rest` policy in turn, 0.75 s each (a
//!   lift–rest cycle of 1.5 s: the rest sets the paw down and lets it carry a light load),
//!   active 8 s by default;
//! - **G2 / G3 pointing**: the paw-lift policy for [`EXTENSION_LEAD_IN`] (mirrored for G3), then
//!   the extension policy: the lift raises the paw with its learned three-leg balance and the
//!   extension takes over from there (started from a four-leg stand, the extension policy lifts
//!   and reaches at once and in 14 of 100 deployed 30 s episodes rolled over the diagonal);
//! - **G5 waving**: the paw-lift policy (G1) and the extension policy (G2) in turn, 0.4 s each,
//!   starting with the lift: the raised paw swings between held up and reaching forward.
//!
//! Every gesture's return sets the paw down before the stand controller takes over, instead of a
//! blend lowering it while the weight shifts open-loop: G1, G2, G3 and G5 place the raised paw
//! ([`crate::placement`]), G5 after [`WAVE_STILL`] of the policy it was in, to place it from a
//! still hold; G4, which rests in its active phase, runs its rest for [`SET_DOWN_TIME`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use pawlink_robot::{Gesture, GestureController, GestureLibrary, GestureTiming, JointSensors, Leg};

use crate::manifest::RobotSpec;
use crate::player::{GesturePlayer, Program, Segment, SetDown};
use crate::policy::{Policy, PolicyError};

/// Name of the primitive that rests between two lifts of G4 (stage 4 of the curriculum: the paw
/// set down and lightly loaded).
pub const REST: &str = "rest";
/// Lift and rest times of G4, s.
pub const WAITING_SEGMENT: f64 = 0.75;
/// Active time of G4 unless the caller asks otherwise, s.
pub const WAITING_ACTIVE: f64 = 8.0;
/// How long G4's return runs its rest before handing back to the stand, s.
pub const SET_DOWN_TIME: f64 = 0.75;
/// Extend and hold times of G5, s.
pub const WAVING_SEGMENT: f64 = 0.4;
/// How long the pointing gestures (G2, G3) run the paw lift before the extension, s.
pub const EXTENSION_LEAD_IN: f64 = 1.0;
/// How long G5's return runs alone the policy of the wave's segment it began in (the paw held
/// up, or reaching forward), ending the wave in that policy's still hold before the paw is
/// placed, s.
pub const WAVE_STILL: f64 = 0.6;

/// The folder of shipped policies in this checkout (`policies/models`).
pub fn shipped_models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models")
}

/// Policies by name, and the program of every gesture they make possible.
pub struct PolicyLibrary {
    primitives: BTreeMap<String, Arc<Mutex<Policy>>>,
    programs: BTreeMap<&'static str, (Gesture, Program)>,
    warnings: Vec<String>,
}

fn policy_mirror(policy: &Arc<Mutex<Policy>>) -> bool {
    policy.lock().unwrap_or_else(|e| e.into_inner()).manifest().mirror
}

/// The policy of the manifest at `path`, run on the robot's mirror image (a right-leg gesture
/// from a left-leg policy).
fn load_mirrored(path: &Path, robot: &RobotSpec) -> Result<Arc<Mutex<Policy>>, PolicyError> {
    Ok(Arc::new(Mutex::new(Policy::load(path, robot)?.mirrored())))
}

/// Whether two policies can share one action filter (one program).
fn compatible(a: &Policy, b: &Policy) -> bool {
    let (a, b) = (a.manifest(), b.manifest());
    a.kp == b.kp
        && a.kd == b.kd
        && a.control_period == b.control_period
        && a.default_pose == b.default_pose
        && a.action == b.action
        && a.position_limits == b.position_limits
}

impl PolicyLibrary {
    /// Load every `*.json` manifest in `dir` whose policy performs a gesture. A manifest that is
    /// broken or does not fit the robot is an error: a robot must not run half a library.
    pub fn load_dir(dir: &Path, robot: &RobotSpec) -> Result<PolicyLibrary, PolicyError> {
        let mut primitives = BTreeMap::new();
        let mut programs = BTreeMap::new();
        let mut warnings = Vec::new();
        let entries = std::fs::read_dir(dir).map_err(|source| {
            PolicyError::Manifest(crate::manifest::ManifestError::Read { path: dir.into(), source })
        })?;
        let mut paths: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "json") && !p.to_string_lossy().ends_with(".parity.json"))
            .collect();
        paths.sort();
        let mut lift_path = None;
        for path in paths {
            let policy = Policy::load(&path, robot)?;
            warnings.extend(policy.warnings().iter().cloned());
            let (name, gesture_name) = (policy.manifest().name.clone(), policy.manifest().gesture.clone());
            let policy = Arc::new(Mutex::new(policy));
            match Gesture::from_name(&gesture_name) {
                Some(Gesture::G1) if !policy_mirror(&policy) => {
                    lift_path = Some(path.clone());
                    programs.insert(Gesture::G1.name(), (Gesture::G1, Program::single(policy.clone())));
                }
                Some(gesture) => {
                    programs.insert(gesture.name(), (gesture, Program::single(policy.clone())));
                }
                None if gesture_name == "none" => {}
                None => warnings.push(format!("{}: gesture {gesture_name:?} is unknown", path.display())),
            }
            primitives.insert(name, policy);
        }
        let mut library = PolicyLibrary { primitives, programs, warnings };
        library.compose(robot, lift_path.as_deref());
        library.attach_set_downs();
        Ok(library)
    }

    /// Add the composite gestures whose parts are present. `lift_path`: the paw-lift policy's
    /// manifest, loaded again mirrored for G3's lead-in.
    fn compose(&mut self, robot: &RobotSpec, lift_path: Option<&Path>) {
        let single = |g: Gesture| self.programs.get(g.name()).map(|(_, p)| p.segments[0].policy.clone());
        let (lift, extend, point_right) = (single(Gesture::G1), single(Gesture::G2), single(Gesture::G3));
        let rest = self.primitives.get(REST).cloned();
        if let (Some(lift), Some(rest)) = (&lift, &rest) {
            let parts = vec![(lift.clone(), WAITING_SEGMENT), (rest.clone(), WAITING_SEGMENT)];
            self.add_composite(Gesture::G4, parts, Some(WAITING_ACTIVE), false);
        }
        if let (Some(extend), Some(lift)) = (&extend, &lift) {
            let parts = vec![(lift.clone(), WAVING_SEGMENT), (extend.clone(), WAVING_SEGMENT)];
            self.add_composite(Gesture::G5, parts, None, false);
            let parts = vec![(lift.clone(), EXTENSION_LEAD_IN), (extend.clone(), f64::INFINITY)];
            self.add_composite(Gesture::G2, parts, None, true);
        }
        if let (Some(point_right), Some(path)) = (point_right, lift_path) {
            match load_mirrored(path, robot) {
                Ok(lift_right) => {
                    let parts = vec![(lift_right, EXTENSION_LEAD_IN), (point_right, f64::INFINITY)];
                    self.add_composite(Gesture::G3, parts, None, true);
                }
                Err(e) => self.warnings.push(format!("G3: the mirrored paw lift cannot be loaded: {e}")),
            }
        }
    }

    /// Give every gesture's return its set-down: a gesture that rests in its active phase (G4)
    /// sets the paw down with its own rest (placing the paw from a rest would lift it first);
    /// every other places the raised paw, the front-left one or, for a mirrored policy, the
    /// front-right, with the support legs levelled. A gesture that still cycles when it returns
    /// (G5's wave) first runs the policy it was in alone for [`WAVE_STILL`] (no switch to another
    /// policy's pose), to be placed from that policy's still hold.
    fn attach_set_downs(&mut self) {
        let rest = self.primitives.get(REST).cloned();
        for program in self.programs.values_mut().map(|(_, p)| p) {
            let rests = rest.as_ref().filter(|r| program.segments.iter().any(|s| Arc::ptr_eq(&s.policy, r)));
            let holds = program.segments.last().is_some_and(|s| s.seconds.is_infinite());
            let still = if holds { 0.0 } else { WAVE_STILL };
            let leg = if policy_mirror(&program.segments[0].policy) { Leg::FrontRight } else { Leg::FrontLeft };
            program.set_down = Some(match rests {
                Some(rest) => SetDown::Policy(Segment { policy: rest.clone(), seconds: SET_DOWN_TIME }),
                None => SetDown::Place { leg, still },
            });
        }
    }

    /// Offer `gesture` as `parts` in turn; `replace`: in place of the single policy it has.
    fn add_composite(
        &mut self,
        gesture: Gesture,
        parts: Vec<(Arc<Mutex<Policy>>, f64)>,
        default_active: Option<f64>,
        replace: bool,
    ) {
        if self.programs.contains_key(gesture.name()) && !replace {
            return;
        }
        let first = parts[0].0.lock().unwrap_or_else(|e| e.into_inner());
        let fits = parts[1..].iter().all(|(p, _)| compatible(&first, &p.lock().unwrap_or_else(|e| e.into_inner())));
        drop(first);
        if !fits {
            self.warnings.push(format!("{gesture}: its policies differ in gains, period or pose; not offered"));
            return;
        }
        let segments = parts.into_iter().map(|(policy, seconds)| Segment { policy, seconds }).collect();
        self.programs.insert(gesture.name(), (gesture, Program { segments, default_active, set_down: None }));
    }

    /// Warnings raised while loading (to be logged).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The (first) policy of `gesture`.
    pub fn policy(&self, gesture: Gesture) -> Option<Arc<Mutex<Policy>>> {
        self.programs.get(gesture.name()).map(|(_, p)| p.segments[0].policy.clone())
    }

    /// The program of `gesture`.
    pub fn program(&self, gesture: Gesture) -> Option<&Program> {
        self.programs.get(gesture.name()).map(|(_, p)| p)
    }
}

impl GestureLibrary for PolicyLibrary {
    fn available(&self) -> Vec<Gesture> {
        let mut gestures: Vec<Gesture> = self.programs.values().map(|(g, _)| *g).collect();
        gestures.sort_by_key(|g| g.name());
        gestures
    }

    fn start(
        &self,
        gesture: Gesture,
        timing: GestureTiming,
        sensors: &JointSensors,
    ) -> Result<Box<dyn GestureController>, String> {
        let program = self.program(gesture).ok_or_else(|| format!("no policy for {gesture}"))?.clone();
        Ok(Box::new(GesturePlayer::new(gesture, program, timing, sensors)))
    }
}
