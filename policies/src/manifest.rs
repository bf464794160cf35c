//! The manifest written next to every exported policy: what the policy expects of the robot and
//! how its inputs and outputs are laid out. The runtime refuses a policy whose manifest
//! disagrees with the robot on anything that matters.

use std::path::{Path, PathBuf};

use pawlink_robot::joints::joint_names;
use pawlink_robot::{JointKind, NUM_JOINTS};
use serde::{Deserialize, Serialize};

/// The manifest format this runtime reads.
pub const FORMAT_VERSION: u32 = 1;

/// One named block of the observation vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObservationBlock {
    /// Block name (`projected_gravity`, `gyro`, …).
    pub name: String,
    /// Its length.
    pub size: usize,
}

/// How the observation is built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObservationSpec {
    /// Blocks in order.
    pub layout: Vec<ObservationBlock>,
    /// Scale on the gyro (rad/s).
    pub gyro_scale: f64,
    /// Scale on the accelerometer (m/s²).
    pub accel_scale: f64,
    /// Scale on joint positions relative to the default pose.
    pub joint_pos_scale: f64,
    /// Scale on joint velocities.
    pub joint_vel_scale: f64,
    /// Scale on foot forces (N).
    pub foot_force_scale: f64,
}

impl ObservationSpec {
    /// Length of the observation vector.
    pub fn size(&self) -> usize {
        self.layout.iter().map(|b| b.size).sum()
    }
}

/// How actions become joint targets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionSpec {
    /// Number of actions (one per joint).
    pub size: usize,
    /// Raw outputs are clipped to ±clip.
    pub clip: f64,
    /// Target = default pose + scale · clipped action.
    pub scale: f64,
    /// Low-pass: new = smoothing·raw + (1 − smoothing)·previous.
    pub smoothing: f64,
    /// Largest change of a target per control period, rad.
    pub max_target_step: f64,
}

/// The exported policy's description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Manifest format.
    pub format_version: u32,
    /// Policy name.
    pub name: String,
    /// The gesture it performs (`G1` …).
    pub gesture: String,
    /// Curriculum stage it comes from.
    pub stage: u32,
    /// ONNX file, relative to the manifest.
    pub onnx: String,
    /// Name of the ONNX input.
    pub input_name: String,
    /// Name of the ONNX output.
    pub output_name: String,
    /// Joint order of observations and actions.
    pub joint_names: Vec<String>,
    /// Default pose the actions are relative to, rad.
    pub default_pose: Vec<f64>,
    /// Joint target limits (lower, upper), rad.
    pub position_limits: Vec<[f64; 2]>,
    /// Motor torque limits, N·m.
    pub torque_limits: Vec<f64>,
    /// PD gains.
    pub kp: f64,
    /// PD gains.
    pub kd: f64,
    /// Policy period, s.
    pub control_period: f64,
    /// Observation layout and scales.
    pub observation: ObservationSpec,
    /// Action post-processing.
    pub action: ActionSpec,
    /// Base height the policy was trained to hold, m.
    pub target_height: f64,
    /// SHA-256 of the MJCF it was trained on.
    pub mjcf_sha256: String,
    /// Run the network on the robot's mirror image (left ↔ right), e.g. a right-leg gesture
    /// from a left-leg policy.
    #[serde(default)]
    pub mirror: bool,
    /// Where the policy puts the lifted foot, body frame, m (extension policies).
    #[serde(default)]
    pub foot_target_body: Option<[f64; 3]>,
    /// Training figures (free form: steps, seed, success …).
    #[serde(default)]
    pub training: serde_json::Value,
}

/// Why a policy cannot run on this robot.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file could not be read.
    #[error("cannot read the policy manifest {path}: {source}")]
    Read {
        /// Manifest path.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not a valid manifest.
    #[error("the policy manifest {path} is not valid: {source}")]
    Parse {
        /// Manifest path.
        path: PathBuf,
        /// Cause.
        source: serde_json::Error,
    },
    /// It disagrees with the robot.
    #[error("the policy {name} does not fit this robot: {why}")]
    Incompatible {
        /// Policy name.
        name: String,
        /// What disagrees.
        why: String,
    },
}

/// What the runtime knows of the robot, to check a manifest against.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Joint names, SDK order.
    pub joint_names: Vec<String>,
    /// The stand pose (the policies' default pose).
    pub default_pose: [f64; NUM_JOINTS],
    /// Safe position limits.
    pub position_limits: [[f64; 2]; NUM_JOINTS],
    /// Torque limits.
    pub torque_limits: [f64; NUM_JOINTS],
    /// Physics step of the robot's loop, s (the control period must be a multiple).
    pub physics_step: f64,
    /// SHA-256 of the MJCF the robot runs on (the simulation's), if known.
    pub mjcf_sha256: Option<String>,
    /// PD gains the robot's low-level loop accepts (inclusive range).
    pub gain_range: ([f64; 2], [f64; 2]),
}

impl RobotSpec {
    /// The Go1 as pawlink describes it; `mjcf` is the model text the simulation loads.
    pub fn go1(mjcf: Option<&str>) -> Self {
        let kinds = |f: fn(JointKind) -> f64| std::array::from_fn(|i| f(JointKind::ALL[i % 3]));
        RobotSpec {
            joint_names: joint_names(),
            default_pose: pawlink_robot::poses::stand_pose(),
            position_limits: std::array::from_fn(|i| {
                let (lo, hi) = JointKind::ALL[i % 3].position_limits();
                [lo, hi]
            }),
            torque_limits: kinds(JointKind::torque_limit),
            physics_step: 0.002,
            mjcf_sha256: mjcf.map(sha256_hex),
            gain_range: ([5.0, 120.0], [0.2, 5.0]),
        }
    }
}

/// Hex SHA-256 of `text`.
pub fn sha256_hex(text: &str) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

/// A manifest checked against the robot, with the warnings the check raised.
#[derive(Debug, Clone)]
pub struct CheckedManifest {
    /// The manifest.
    pub manifest: Manifest,
    /// Where it was read from.
    pub dir: PathBuf,
    /// Things that differ but do not stop the policy (a changed MJCF hash).
    pub warnings: Vec<String>,
}

impl CheckedManifest {
    /// The ONNX file's path.
    pub fn onnx_path(&self) -> PathBuf {
        self.dir.join(&self.manifest.onnx)
    }
}

const TOLERANCE: f64 = 1e-4;

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= TOLERANCE)
}

impl Manifest {
    /// Read a manifest file.
    pub fn read(path: &Path) -> Result<Manifest, ManifestError> {
        let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Read { path: path.into(), source })?;
        serde_json::from_str(&text).map_err(|source| ManifestError::Parse { path: path.into(), source })
    }

    /// Check the manifest against the robot: joint order, default pose, limits, gains, control
    /// period and layout must agree; a different MJCF hash is only a warning.
    pub fn check(self, robot: &RobotSpec, dir: PathBuf) -> Result<CheckedManifest, ManifestError> {
        let fail = |why: String| ManifestError::Incompatible { name: self.name.clone(), why };
        if self.format_version != FORMAT_VERSION {
            return Err(fail(format!("manifest format {} (this runtime reads {FORMAT_VERSION})", self.format_version)));
        }
        if self.joint_names != robot.joint_names {
            return Err(fail(format!("joint order {:?} is not the robot's {:?}", self.joint_names, robot.joint_names)));
        }
        if !close(&self.default_pose, &robot.default_pose) {
            return Err(fail(format!(
                "default pose {:?} is not the robot's stand {:?}",
                self.default_pose, robot.default_pose
            )));
        }
        let limits: Vec<f64> = self.position_limits.iter().flatten().copied().collect();
        let robot_limits: Vec<f64> = robot.position_limits.iter().flatten().copied().collect();
        if !close(&limits, &robot_limits) {
            return Err(fail("joint position limits differ from the robot's".into()));
        }
        if !close(&self.torque_limits, &robot.torque_limits) {
            return Err(fail("torque limits differ from the robot's".into()));
        }
        let ([kp_lo, kp_hi], [kd_lo, kd_hi]) = robot.gain_range;
        if !(kp_lo..=kp_hi).contains(&self.kp) || !(kd_lo..=kd_hi).contains(&self.kd) {
            return Err(fail(format!("PD gains kp {} kd {} are outside the robot's range", self.kp, self.kd)));
        }
        let ratio = self.control_period / robot.physics_step;
        if self.control_period <= 0.0 || (ratio - ratio.round()).abs() > 1e-6 {
            return Err(fail(format!(
                "control period {} s is not a multiple of the robot's {} s step",
                self.control_period, robot.physics_step
            )));
        }
        if self.action.size != NUM_JOINTS {
            return Err(fail(format!("{} actions for {NUM_JOINTS} joints", self.action.size)));
        }
        crate::observation::check_layout(&self.observation).map_err(|why| fail(why.to_owned()))?;
        let a = &self.action;
        if !(a.clip > 0.0
            && a.scale > 0.0
            && (0.0..=1.0).contains(&a.smoothing)
            && a.smoothing > 0.0
            && a.max_target_step > 0.0)
        {
            return Err(fail("action post-processing parameters out of range".into()));
        }
        let mut warnings = Vec::new();
        if let Some(hash) = &robot.mjcf_sha256
            && *hash != self.mjcf_sha256
        {
            warnings.push(format!(
                "policy {} was trained on another version of the MJCF (hash {}…, the simulation's is {}…)",
                self.name,
                &self.mjcf_sha256.get(..12).unwrap_or(&self.mjcf_sha256),
                &hash[..12]
            ));
        }
        Ok(CheckedManifest { manifest: self, dir, warnings })
    }
}
