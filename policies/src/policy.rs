//! A loaded policy: manifest + network + the per-run action filter.

use std::path::Path;

use pawlink_robot::{JointSensors, NUM_JOINTS};

use crate::action::ActionFilter;
use crate::manifest::{CheckedManifest, Manifest, ManifestError, RobotSpec};
use crate::onnx::{OnnxError, OnnxModel};
use crate::{mirror, observation};

/// Loading a policy failed.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// Its manifest.
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    /// Its network.
    #[error(transparent)]
    Onnx(#[from] OnnxError),
}

/// A policy ready to run.
pub struct Policy {
    checked: CheckedManifest,
    model: OnnxModel,
}

impl Policy {
    /// Load the policy described by the manifest at `path`, checked against `robot`.
    pub fn load(path: &Path, robot: &RobotSpec) -> Result<Policy, PolicyError> {
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let checked = Manifest::read(path)?.check(robot, dir)?;
        let m = &checked.manifest;
        let model = OnnxModel::load(&checked.onnx_path(), &m.input_name, &m.output_name, m.observation.size())?;
        Ok(Policy { checked, model })
    }

    /// Its manifest.
    pub fn manifest(&self) -> &Manifest {
        &self.checked.manifest
    }

    /// The same network run on the robot's mirror image (left ↔ right), named `<name>_mirror`:
    /// a front-left policy working the front-right leg.
    pub fn mirrored(mut self) -> Policy {
        let m = &mut self.checked.manifest;
        m.mirror = !m.mirror;
        m.name = format!("{}_mirror", m.name);
        self
    }

    /// Warnings from the compatibility check.
    pub fn warnings(&self) -> &[String] {
        &self.checked.warnings
    }

    /// A fresh action filter for a run starting from joint positions `q`.
    pub fn filter(&self, q: [f64; NUM_JOINTS]) -> ActionFilter {
        ActionFilter::new(self.manifest(), q)
    }

    /// The observation for `sensors` given the filter's last action (of the mirror image, for
    /// a mirrored policy).
    pub fn observe(&self, sensors: &JointSensors, filter: &ActionFilter) -> Vec<f32> {
        let m = self.manifest();
        if m.mirror {
            let last = mirror::joints(filter.last_action());
            observation::build(&m.observation, &mirror::sensors(sensors), &m.default_pose, &last)
        } else {
            observation::build(&m.observation, sensors, &m.default_pose, filter.last_action())
        }
    }

    /// The network's raw output for `obs`.
    pub fn infer(&mut self, obs: &[f32]) -> Result<Vec<f32>, OnnxError> {
        self.model.run(obs)
    }

    /// One control period: observation, inference, post-processing; the new joint targets.
    pub fn act(&mut self, sensors: &JointSensors, filter: &mut ActionFilter) -> Result<[f64; NUM_JOINTS], String> {
        let obs = self.observe(sensors, filter);
        let mut raw = self.infer(&obs).map_err(|e| e.to_string())?;
        if self.manifest().mirror && raw.len() == NUM_JOINTS {
            let back = mirror::joints(&std::array::from_fn(|i| f64::from(raw[i])));
            raw = back.iter().map(|&x| x as f32).collect();
        }
        filter.apply(&raw)
    }
}
