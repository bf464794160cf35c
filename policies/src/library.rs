//! The gestures a robot can perform: the policies found in a models folder, one per gesture,
//! each checked against the robot when loaded.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use pawlink_robot::{Gesture, GestureController, GestureLibrary, GestureTiming, JointSensors};

use crate::manifest::RobotSpec;
use crate::player::GesturePlayer;
use crate::policy::{Policy, PolicyError};

/// The folder of shipped policies in this checkout (`policies/models`).
pub fn shipped_models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models")
}

/// Policies by gesture.
pub struct PolicyLibrary {
    policies: BTreeMap<&'static str, (Gesture, Arc<Mutex<Policy>>)>,
    warnings: Vec<String>,
}

impl PolicyLibrary {
    /// Load every `*.json` manifest in `dir` whose policy performs a gesture. A manifest that is
    /// broken or does not fit the robot is an error: a robot must not run half a library.
    pub fn load_dir(dir: &Path, robot: &RobotSpec) -> Result<PolicyLibrary, PolicyError> {
        let mut policies = BTreeMap::new();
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
            let Some(gesture) = Gesture::from_name(&policy.manifest().gesture) else {
                warnings.push(format!(
                    "{}: gesture {:?} is unknown; skipped",
                    path.display(),
                    policy.manifest().gesture
                ));
                continue;
            };
            warnings.extend(policy.warnings().iter().cloned());
            policies.insert(gesture.name(), (gesture, Arc::new(Mutex::new(policy))));
        }
        Ok(PolicyLibrary { policies, warnings })
    }

    /// Warnings raised while loading (to be logged).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The policy for `gesture`.
    pub fn policy(&self, gesture: Gesture) -> Option<Arc<Mutex<Policy>>> {
        self.policies.get(gesture.name()).map(|(_, p)| p.clone())
    }
}

impl GestureLibrary for PolicyLibrary {
    fn available(&self) -> Vec<Gesture> {
        self.policies.values().map(|(g, _)| *g).collect()
    }

    fn start(
        &self,
        gesture: Gesture,
        timing: GestureTiming,
        sensors: &JointSensors,
    ) -> Result<Box<dyn GestureController>, String> {
        let policy = self.policy(gesture).ok_or_else(|| format!("no policy for {gesture}"))?;
        Ok(Box::new(GesturePlayer::new(gesture, policy, timing, sensors)))
    }
}
