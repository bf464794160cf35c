//! From the network's output to safe joint targets, exactly as `policies/train` does it: clip,
//! scale about the default pose, low-pass, limit the change per period, clamp to the joints'
//! limits.

use pawlink_robot::NUM_JOINTS;

use crate::manifest::Manifest;

/// The post-processing state of one running policy.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionFilter {
    clip: f64,
    scale: f64,
    smoothing: f64,
    max_step: f64,
    default_pose: [f64; NUM_JOINTS],
    limits: [[f64; 2]; NUM_JOINTS],
    targets: [f64; NUM_JOINTS],
    last_action: [f64; NUM_JOINTS],
}

impl ActionFilter {
    /// A filter for `manifest`'s policy whose previous targets are `start` (the joints' present
    /// positions when the policy takes over).
    pub fn new(manifest: &Manifest, start: [f64; NUM_JOINTS]) -> Self {
        let a = manifest.action;
        ActionFilter {
            clip: a.clip,
            scale: a.scale,
            smoothing: a.smoothing,
            max_step: a.max_target_step,
            default_pose: std::array::from_fn(|i| manifest.default_pose[i]),
            limits: std::array::from_fn(|i| manifest.position_limits[i]),
            targets: start,
            last_action: [0.0; NUM_JOINTS],
        }
    }

    /// The last clipped action (what the next observation includes).
    pub fn last_action(&self) -> &[f64; NUM_JOINTS] {
        &self.last_action
    }

    /// The targets of the last period.
    pub fn targets(&self) -> &[f64; NUM_JOINTS] {
        &self.targets
    }

    /// Take in the network's raw output; returns the new joint targets. Non-finite outputs are
    /// refused and leave the filter unchanged.
    pub fn apply(&mut self, raw: &[f32]) -> Result<[f64; NUM_JOINTS], String> {
        if raw.len() != NUM_JOINTS || raw.iter().any(|x| !x.is_finite()) {
            return Err(format!("the policy produced an invalid action {raw:?}"));
        }
        for (i, &out) in raw.iter().enumerate() {
            let a = f64::from(out).clamp(-self.clip, self.clip);
            let wanted = self.default_pose[i] + self.scale * a;
            let previous = self.targets[i];
            let smoothed = self.smoothing * wanted + (1.0 - self.smoothing) * previous;
            let stepped = previous + (smoothed - previous).clamp(-self.max_step, self.max_step);
            self.targets[i] = stepped.clamp(self.limits[i][0], self.limits[i][1]);
            self.last_action[i] = a;
        }
        Ok(self.targets)
    }
}
