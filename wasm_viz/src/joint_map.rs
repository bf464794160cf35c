//! Joint names ↔ the protocol's Unitree SDK order (FR, FL, RR, RL × hip, thigh, calf).

use crate::model::RobotModel;

/// Legs in SDK order.
pub const LEGS: [&str; 4] = ["FR", "FL", "RR", "RL"];
/// Joints of a leg in SDK order.
pub const LEG_JOINTS: [&str; 3] = ["hip", "thigh", "calf"];

/// The SDK name of joint `i` (0–11), e.g. `FL_thigh_joint` for 4.
pub fn sdk_joint_name(i: usize) -> String {
    format!("{}_{}_joint", LEGS[i / 3], LEG_JOINTS[i % 3])
}

/// Where each of the 12 SDK joints sits in a model's joint list.
#[derive(Debug, Clone, PartialEq)]
pub struct SdkJointMap {
    model_index: [Option<usize>; 12],
}

impl SdkJointMap {
    /// Match by name: `FR_hip_joint`, or `FR_hip` where the URDF leaves off the suffix.
    pub fn new(model: &RobotModel) -> SdkJointMap {
        let model_index = std::array::from_fn(|i| {
            let name = sdk_joint_name(i);
            model.joint(&name).or_else(|| model.joint(name.trim_end_matches("_joint")))
        });
        SdkJointMap { model_index }
    }

    /// The SDK joints the model lacks (they stay at zero in the drawing).
    pub fn missing(&self) -> Vec<String> {
        (0..12).filter(|&i| self.model_index[i].is_none()).map(sdk_joint_name).collect()
    }

    /// Model index of SDK joint `i`.
    pub fn model_index(&self, i: usize) -> Option<usize> {
        self.model_index.get(i).copied().flatten()
    }

    /// Joint positions in model order from positions in SDK order.
    pub fn to_model(&self, sdk_q: &[f32; 12], joint_count: usize) -> Vec<f32> {
        let mut q = vec![0.0; joint_count];
        for (i, value) in sdk_q.iter().enumerate() {
            if let Some(j) = self.model_index[i] {
                q[j] = *value;
            }
        }
        q
    }
}
