//! What the viewer takes from one state message: the pose to draw and the quantities the
//! overlays show.

use glam::{Quat, Vec3};
use pawlink_protocol::StateMessage;

/// One robot pose at robot time `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Robot time, s.
    pub t: f64,
    /// Base position, world frame, m.
    pub base_pos: Vec3,
    /// Base orientation.
    pub base_rot: Quat,
    /// Joint positions in SDK order, rad.
    pub q: [f32; 12],
    /// Vertical foot forces, N, legs in SDK order.
    pub foot_force: [f32; 4],
    /// The running social gesture (`G1` … `G5`) and its phase, if any.
    pub gesture: Option<(String, String)>,
    /// The lifted foot's target in the body frame with its leg (SDK index), while a gesture has one.
    pub foot_target: Option<(usize, Vec3)>,
    /// The control mode's name (`standing`, `estop`, …).
    pub mode: String,
}

/// The leg a social gesture lifts: G3 points with the front right leg, the others use the front left.
pub fn lifted_leg(gesture: &str) -> usize {
    if gesture == "G3" { 0 } else { 1 }
}

impl Sample {
    /// The pose of a state message.
    pub fn from_state(state: &StateMessage) -> Sample {
        let [w, x, y, z] = state.base.quat.map(|v| v as f32);
        let rotation = Quat::from_xyzw(x, y, z, w);
        let length = rotation.length();
        let gesture = state.gesture.as_ref();
        Sample {
            t: state.t,
            base_pos: Vec3::from_array(state.base.pos.map(|v| v as f32)),
            base_rot: if length.is_finite() && length > 1e-6 { rotation / length } else { Quat::IDENTITY },
            q: state.joints.q.map(|v| v as f32),
            foot_force: state.foot_force.map(|v| v as f32),
            gesture: gesture.map(|g| (g.gesture.clone(), g.phase.clone())),
            foot_target: gesture.and_then(|g| {
                g.foot_target_body.map(|p| (lifted_leg(&g.gesture), Vec3::from_array(p.map(|v| v as f32))))
            }),
            mode: serde_json::to_value(state.mode).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default(),
        }
    }

    /// Whether `other` would draw the same picture: every joint within 2e-4 rad, the base
    /// within 0.05 mm and 2e-4 rad, each foot force within 0.5 N (0.2 mm of arrow), the same
    /// gesture, target and mode. The viewer skips redrawing such a frame.
    pub fn looks_like(&self, other: &Sample) -> bool {
        self.q.iter().zip(&other.q).all(|(a, b)| (a - b).abs() < 2e-4)
            && self.base_pos.distance(other.base_pos) < 5e-5
            && self.base_rot.angle_between(other.base_rot) < 2e-4
            && self.foot_force.iter().zip(&other.foot_force).all(|(a, b)| (a - b).abs() < 0.5)
            && self.gesture == other.gesture
            && self.foot_target == other.foot_target
            && self.mode == other.mode
    }

    /// The pose a fraction `s` (0–1) of the way from `self` to `next`; discrete fields
    /// (gesture, mode) come from the nearer one.
    pub fn lerp(&self, next: &Sample, s: f32) -> Sample {
        let s = s.clamp(0.0, 1.0);
        let nearer = if s < 0.5 { self } else { next };
        Sample {
            t: self.t + (next.t - self.t) * f64::from(s),
            base_pos: self.base_pos.lerp(next.base_pos, s),
            base_rot: self.base_rot.slerp(next.base_rot, s),
            q: std::array::from_fn(|i| self.q[i] + (next.q[i] - self.q[i]) * s),
            foot_force: std::array::from_fn(|i| self.foot_force[i] + (next.foot_force[i] - self.foot_force[i]) * s),
            gesture: nearer.gesture.clone(),
            foot_target: nearer.foot_target,
            mode: nearer.mode.clone(),
        }
    }
}
