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

/// Where each part of a packed pose ([`Sample::from_packed`]) starts: robot time, base
/// position, base orientation (w, x, y, z), joint positions, foot forces, foot target.
const TIME: usize = 0;
const POS: usize = TIME + 1;
const QUAT: usize = POS + 3;
const JOINTS: usize = QUAT + 4;
const FORCES: usize = JOINTS + 12;
const TARGET: usize = FORCES + 4;
/// How many numbers a packed pose holds.
pub const PACKED_LEN: usize = TARGET + 3;

/// The discrete part of a pose: the running gesture and its phase, and the control mode.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Labels {
    /// The running social gesture (`G1` … `G5`), if any.
    pub gesture: Option<String>,
    /// Its phase (`settle`, `active`, `return`).
    pub phase: Option<String>,
    /// The control mode's name.
    pub mode: String,
}

impl Sample {
    /// The pose of a state message.
    pub fn from_state(state: &StateMessage) -> Sample {
        let mut packed = [f64::NAN; PACKED_LEN];
        packed[TIME] = state.t;
        packed[POS..QUAT].copy_from_slice(&state.base.pos);
        packed[QUAT..JOINTS].copy_from_slice(&state.base.quat);
        packed[JOINTS..FORCES].copy_from_slice(&state.joints.q);
        packed[FORCES..TARGET].copy_from_slice(&state.foot_force);
        let gesture = state.gesture.as_ref();
        if let Some(target) = gesture.and_then(|g| g.foot_target_body) {
            packed[TARGET..].copy_from_slice(&target);
        }
        let labels = Labels {
            gesture: gesture.map(|g| g.gesture.clone()),
            phase: gesture.map(|g| g.phase.clone()),
            mode: state.mode.as_str().to_owned(),
        };
        Sample::from_packed(&packed, labels).expect("a state message's time is finite")
    }

    /// The pose of a state the page has already parsed, packed as [`PACKED_LEN`] numbers: robot
    /// time; base position (3); base orientation w, x, y, z; the 12 joint positions in SDK
    /// order; the 4 vertical foot forces; the lifted foot's target in the body frame (3, NaN
    /// when the state has none). Refused when the count is wrong or the time is not finite.
    pub fn from_packed(packed: &[f64], labels: Labels) -> Result<Sample, String> {
        if packed.len() != PACKED_LEN {
            return Err(format!("a packed pose has {PACKED_LEN} numbers, not {}", packed.len()));
        }
        if !packed[TIME].is_finite() {
            return Err("a pose needs a finite robot time".into());
        }
        let f = |i: usize| packed[i] as f32;
        let rotation = Quat::from_xyzw(f(QUAT + 1), f(QUAT + 2), f(QUAT + 3), f(QUAT));
        let length = rotation.length();
        let target = Vec3::new(f(TARGET), f(TARGET + 1), f(TARGET + 2));
        let leg = labels.gesture.as_deref().map(lifted_leg);
        Ok(Sample {
            t: packed[TIME],
            base_pos: Vec3::new(f(POS), f(POS + 1), f(POS + 2)),
            base_rot: if length.is_finite() && length > 1e-6 { rotation / length } else { Quat::IDENTITY },
            q: std::array::from_fn(|i| f(JOINTS + i)),
            foot_force: std::array::from_fn(|i| f(FORCES + i)),
            foot_target: leg.filter(|_| target.is_finite()).map(|leg| (leg, target)),
            gesture: labels.gesture.zip(labels.phase),
            mode: labels.mode,
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    fn packed() -> [f64; PACKED_LEN] {
        let mut p = [0.0; PACKED_LEN];
        p[0] = 12.5;
        p[1..4].copy_from_slice(&[0.1, -0.2, 0.3]);
        p[4..8].copy_from_slice(&[2.0, 0.0, 0.0, 0.0]);
        for i in 0..12 {
            p[8 + i] = 0.1 * i as f64;
        }
        p[20..24].copy_from_slice(&[40.0, 41.0, 42.0, 43.0]);
        p[24..27].copy_from_slice(&[f64::NAN; 3]);
        p
    }

    #[test]
    fn a_packed_pose_reads_in_its_documented_order() {
        let labels = Labels { gesture: Some("G3".into()), phase: Some("active".into()), mode: "gesture".into() };
        let mut p = packed();
        let s = Sample::from_packed(&p, labels.clone()).unwrap();
        assert_eq!((s.t, s.base_pos, s.base_rot), (12.5, Vec3::new(0.1, -0.2, 0.3), Quat::IDENTITY));
        assert!((s.q[11] - 1.1).abs() < 1e-6 && s.foot_force == [40.0, 41.0, 42.0, 43.0]);
        assert_eq!(
            (s.foot_target, s.gesture.clone(), s.mode.as_str()),
            (None, Some(("G3".into(), "active".into())), "gesture")
        );
        p[24..27].copy_from_slice(&[0.2, 0.1, -0.1]);
        let lifted = Sample::from_packed(&p, labels).unwrap();
        assert_eq!(lifted.foot_target, Some((0, Vec3::new(0.2, 0.1, -0.1))), "G3 lifts the front right leg");
    }

    #[test]
    fn a_short_pack_or_a_time_that_is_not_a_number_is_refused() {
        assert!(Sample::from_packed(&packed()[..26], Labels::default()).is_err());
        let mut p = packed();
        p[0] = f64::NAN;
        assert!(Sample::from_packed(&p, Labels::default()).is_err());
    }
}
