//! The gestures a robot can perform: the policies found in a models folder, each checked
//! against the robot when loaded. A manifest names the gesture its policy performs (`G1` …) or
//! `none` for a primitive that only composite gestures use. Composite gestures are built from
//! the policies present:
//!
//! - **G4 waiting**: the paw-lift policy (G1) and the four-leg `stance` policy in turn,
//!   0.75 s each (a lift–rest cycle of 1.5 s), active 8 s by default;
//! - **G5 waving**: the extension policy (G2) and the paw-lift policy (G1) in turn, 0.4 s each:
//!   the raised paw swings between reaching forward and held up.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use pawlink_robot::{Gesture, GestureController, GestureLibrary, GestureTiming, JointSensors};

use crate::manifest::RobotSpec;
use crate::player::{GesturePlayer, Program, Segment};
use crate::policy::{Policy, PolicyError};

/// Name of the four-leg stance primitive (stage 1 of the curriculum).
pub const STANCE: &str = "stance";
/// Lift and rest times of G4, s.
pub const WAITING_SEGMENT: f64 = 0.75;
/// Active time of G4 unless the caller asks otherwise, s.
pub const WAITING_ACTIVE: f64 = 8.0;
/// Extend and hold times of G5, s.
pub const WAVING_SEGMENT: f64 = 0.4;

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
        for path in paths {
            let policy = Policy::load(&path, robot)?;
            warnings.extend(policy.warnings().iter().cloned());
            let (name, gesture_name) = (policy.manifest().name.clone(), policy.manifest().gesture.clone());
            let policy = Arc::new(Mutex::new(policy));
            match Gesture::from_name(&gesture_name) {
                Some(gesture) => {
                    programs.insert(gesture.name(), (gesture, Program::single(policy.clone())));
                }
                None if gesture_name == "none" => {}
                None => warnings.push(format!("{}: gesture {gesture_name:?} is unknown", path.display())),
            }
            primitives.insert(name, policy);
        }
        let mut library = PolicyLibrary { primitives, programs, warnings };
        library.compose();
        Ok(library)
    }

    /// Add the composite gestures whose parts are present.
    fn compose(&mut self) {
        let single = |g: Gesture| self.programs.get(g.name()).map(|(_, p)| p.segments[0].policy.clone());
        let (lift, extend) = (single(Gesture::G1), single(Gesture::G2));
        let stance = self.primitives.get(STANCE).cloned();
        if let (Some(lift), Some(stance)) = (&lift, &stance) {
            let parts = vec![(lift.clone(), WAITING_SEGMENT), (stance.clone(), WAITING_SEGMENT)];
            self.add_composite(Gesture::G4, parts, Some(WAITING_ACTIVE));
        }
        if let (Some(extend), Some(lift)) = (&extend, &lift) {
            let parts = vec![(extend.clone(), WAVING_SEGMENT), (lift.clone(), WAVING_SEGMENT)];
            self.add_composite(Gesture::G5, parts, None);
        }
    }

    fn add_composite(&mut self, gesture: Gesture, parts: Vec<(Arc<Mutex<Policy>>, f64)>, default_active: Option<f64>) {
        if self.programs.contains_key(gesture.name()) {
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
        self.programs.insert(gesture.name(), (gesture, Program { segments, default_active }));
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
