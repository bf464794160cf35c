//! Joint and foot ordering, limits and reference poses of the Go1, in the Unitree SDK order.

/// Number of actuated joints.
pub const NUM_JOINTS: usize = 12;
/// Number of legs (and feet).
pub const NUM_LEGS: usize = 4;

/// A leg, in SDK order: FR, FL, RR, RL.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leg {
    /// Front right.
    FrontRight,
    /// Front left.
    FrontLeft,
    /// Rear right.
    RearRight,
    /// Rear left.
    RearLeft,
}

impl Leg {
    /// All legs in SDK order.
    pub const ALL: [Leg; NUM_LEGS] = [Leg::FrontRight, Leg::FrontLeft, Leg::RearRight, Leg::RearLeft];

    /// SDK index of the leg (0..4).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short name used in link and joint names: `FR`, `FL`, `RR`, `RL`.
    pub fn prefix(self) -> &'static str {
        match self {
            Leg::FrontRight => "FR",
            Leg::FrontLeft => "FL",
            Leg::RearRight => "RR",
            Leg::RearLeft => "RL",
        }
    }

    /// +1 for front legs, −1 for rear legs (sign of the hip's x offset).
    pub fn fore_aft_sign(self) -> f64 {
        match self {
            Leg::FrontRight | Leg::FrontLeft => 1.0,
            Leg::RearRight | Leg::RearLeft => -1.0,
        }
    }

    /// +1 for left legs, −1 for right legs (sign of the hip's y offset).
    pub fn side_sign(self) -> f64 {
        match self {
            Leg::FrontLeft | Leg::RearLeft => 1.0,
            Leg::FrontRight | Leg::RearRight => -1.0,
        }
    }
}

/// The three joints of a leg, from the body outwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Hip abduction/adduction, about the body's x axis.
    Hip,
    /// Thigh flexion, about the y axis.
    Thigh,
    /// Knee (calf) flexion, about the y axis.
    Calf,
}

impl JointKind {
    /// The three kinds in SDK order within a leg.
    pub const ALL: [JointKind; 3] = [JointKind::Hip, JointKind::Thigh, JointKind::Calf];

    /// Suffix used in link and joint names.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Hip => "hip",
            JointKind::Thigh => "thigh",
            JointKind::Calf => "calf",
        }
    }

    /// Position limits (rad) enforced by the project: the intersection of the URDF's range and
    /// the vendor SDK's `Safety::PositionLimit`.
    pub fn position_limits(self) -> (f64, f64) {
        match self {
            JointKind::Hip => (-0.863, 0.863),
            JointKind::Thigh => (-0.663, 2.966),
            JointKind::Calf => (-2.721, -0.888),
        }
    }

    /// Position range as modelled (URDF and MJCF): the mechanical stops.
    pub fn model_range(self) -> (f64, f64) {
        match self {
            JointKind::Hip => (-0.863, 0.863),
            JointKind::Thigh => (-0.686, 4.501),
            JointKind::Calf => (-2.818, -0.888),
        }
    }

    /// Peak motor torque (N·m).
    pub fn torque_limit(self) -> f64 {
        match self {
            JointKind::Hip | JointKind::Thigh => 23.7,
            JointKind::Calf => 35.55,
        }
    }

    /// Maximum joint speed (rad/s).
    pub fn velocity_limit(self) -> f64 {
        match self {
            JointKind::Hip | JointKind::Thigh => 30.1,
            JointKind::Calf => 20.06,
        }
    }

    /// Viscous joint damping of the model (N·m·s/rad).
    pub fn damping(self) -> f64 {
        match self {
            JointKind::Hip => 1.0,
            JointKind::Thigh | JointKind::Calf => 2.0,
        }
    }
}

/// SDK index of a joint: `3 · leg + joint`.
pub fn joint_index(leg: Leg, kind: JointKind) -> usize {
    3 * leg.index() + kind as usize
}

/// Joint name as used by the URDF and the MJCF, e.g. `FL_thigh_joint`.
pub fn joint_name(leg: Leg, kind: JointKind) -> String {
    format!("{}_{}_joint", leg.prefix(), kind.name())
}

/// All joint names in SDK order.
pub fn joint_names() -> Vec<String> {
    Leg::ALL.iter().flat_map(|&leg| JointKind::ALL.iter().map(move |&kind| joint_name(leg, kind))).collect()
}

/// Clamp a vector of joint targets (SDK order) to the project's position limits.
pub fn clamp_to_limits(q: &mut [f64; NUM_JOINTS]) {
    for (i, value) in q.iter_mut().enumerate() {
        let (lo, hi) = JointKind::ALL[i % 3].position_limits();
        *value = value.clamp(lo, hi);
    }
}

/// A pose of one leg, (hip, thigh, calf) in radians, applied to all four legs.
pub fn uniform_pose(hip: f64, thigh: f64, calf: f64) -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in 0..NUM_LEGS {
        q[3 * leg] = hip;
        q[3 * leg + 1] = thigh;
        q[3 * leg + 2] = calf;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sdk_order_is_fr_fl_rr_rl_by_hip_thigh_calf() {
        let names = joint_names();
        assert_eq!(names.len(), NUM_JOINTS);
        assert_eq!(names[0], "FR_hip_joint");
        assert_eq!(names[4], "FL_thigh_joint");
        assert_eq!(names[8], "RR_calf_joint");
        assert_eq!(names[9], "RL_hip_joint");
        assert_eq!(joint_index(Leg::RearLeft, JointKind::Calf), 11);
    }

    #[test]
    fn limits_are_within_the_model_range_and_sdk_limits() {
        for kind in JointKind::ALL {
            let (lo, hi) = kind.position_limits();
            let (mlo, mhi) = kind.model_range();
            assert!(lo >= mlo && hi <= mhi, "{kind:?}");
        }
    }

    #[test]
    fn clamping_respects_each_joint_kind() {
        let mut q = [10.0; NUM_JOINTS];
        clamp_to_limits(&mut q);
        assert_eq!(q[0], 0.863);
        assert_eq!(q[1], 2.966);
        assert_eq!(q[2], -0.888);
        let mut q = [-10.0; NUM_JOINTS];
        clamp_to_limits(&mut q);
        assert_eq!(q[5], -2.721);
    }
}
