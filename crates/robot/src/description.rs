//! The Go1's single description: kinematic tree, inertia, joint axes and limits, and primitive
//! shapes. The MJCF (simulation) and the URDF (viewer) are both rendered from it.
//!
//! Figures come from Unitree's Go1 URDF (links, joints, limits) merged as MuJoCo Menagerie does:
//! each thigh carries its own rotor, each thigh link carries the knee rotor, each calf carries its
//! foot; the trunk's hip rotors are left out (12.74 kg in all). The shapes are our own primitives.

use crate::joints::{JointKind, Leg, joint_name};

/// Length of the thigh and of the calf (hip-to-knee, knee-to-foot), metres.
pub const LEG_SEGMENT_LENGTH: f64 = 0.213;
/// Hip joint positions in the trunk frame: x = ±0.1881, y = ±0.04675.
pub const HIP_OFFSET: [f64; 2] = [0.1881, 0.04675];
/// Lateral offset from hip joint to thigh joint, metres.
pub const THIGH_OFFSET_Y: f64 = 0.08;
/// Radius of the spherical foot, metres.
pub const FOOT_RADIUS: f64 = 0.022;

/// Mass, centre of mass and inertia tensor about the centre of mass, in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: [f64; 3],
    /// ixx, iyy, izz, ixy, ixz, iyz about the centre of mass, kg·m².
    pub inertia: [f64; 6],
}

/// A primitive shape in its geom frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Box with half extents.
    Box {
        /// Half extents along x, y, z.
        half: [f64; 3],
    },
    /// Sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// Cylinder along the geom's z axis.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Half of the length.
        half_length: f64,
    },
    /// Capsule between two points of the link frame (the geom pose is ignored).
    Capsule {
        /// Radius.
        radius: f64,
        /// One end of the axis, link frame.
        from: [f64; 3],
        /// The other end of the axis, link frame.
        to: [f64; 3],
    },
}

/// Whether a geom takes part in contacts or is only drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomRole {
    /// Collides with the ground and is drawn.
    Collision,
    /// Collides with the ground as a foot (higher friction, its own contact sensor) and is drawn.
    Foot,
    /// Drawn only.
    Visual,
}

/// A shape attached to a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    /// Unique name.
    pub name: String,
    /// The shape.
    pub shape: Shape,
    /// Position in the link frame.
    pub pos: [f64; 3],
    /// Orientation in the link frame, quaternion w, x, y, z.
    pub quat: [f64; 4],
    /// Colour, linear RGBA.
    pub rgba: [f64; 4],
    /// Role in the physics.
    pub role: GeomRole,
}

/// A named point of a link (IMU, feet).
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// Unique name.
    pub name: String,
    /// Position in the link frame.
    pub pos: [f64; 3],
    /// Radius of the site's sphere: the volume a foot's contact sensor covers.
    pub radius: f64,
}

/// A revolute joint between a link and its parent.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name, e.g. `FR_hip_joint`.
    pub name: String,
    /// Which leg.
    pub leg: Leg,
    /// Which joint of the leg.
    pub kind: JointKind,
    /// Rotation axis in the child's frame.
    pub axis: [f64; 3],
}

/// A rigid link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name, e.g. `FR_thigh`.
    pub name: String,
    /// Index of the parent link in [`RobotDescription::links`]; `None` for the floating base.
    pub parent: Option<usize>,
    /// Position of this link's frame in the parent's frame (no rotation on the Go1).
    pub origin: [f64; 3],
    /// The joint to the parent; `None` for the floating base.
    pub joint: Option<Joint>,
    /// Mass properties.
    pub inertial: Inertial,
    /// Shapes.
    pub geoms: Vec<Geom>,
    /// Named points.
    pub sites: Vec<Site>,
}

/// The robot: links in tree order (parents before children).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// Robot name.
    pub name: String,
    /// Links, the floating base first.
    pub links: Vec<Link>,
}

impl RobotDescription {
    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertial.mass).sum()
    }

    /// The link with this name.
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.links.iter().find(|l| l.name == name)
    }
}

const TRUNK_RGBA: [f64; 4] = [0.16, 0.17, 0.19, 1.0];
const HEAD_RGBA: [f64; 4] = [0.85, 0.55, 0.15, 1.0];
const HIP_RGBA: [f64; 4] = [0.35, 0.36, 0.40, 1.0];
const THIGH_RGBA: [f64; 4] = [0.80, 0.80, 0.82, 1.0];
const CALF_RGBA: [f64; 4] = [0.25, 0.26, 0.29, 1.0];
const FOOT_RGBA: [f64; 4] = [0.08, 0.08, 0.08, 1.0];
/// Quaternion that turns a geom's z axis onto the link's y axis.
const Z_TO_Y: [f64; 4] = [std::f64::consts::FRAC_1_SQRT_2, -std::f64::consts::FRAC_1_SQRT_2, 0.0, 0.0];
/// Quaternion that turns a geom's z axis onto the link's x axis.
const Z_TO_X: [f64; 4] = [std::f64::consts::FRAC_1_SQRT_2, 0.0, std::f64::consts::FRAC_1_SQRT_2, 0.0];
const IDENTITY: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

fn geom(name: String, shape: Shape, pos: [f64; 3], quat: [f64; 4], rgba: [f64; 4], role: GeomRole) -> Geom {
    Geom { name, shape, pos, quat, rgba, role }
}

/// Mirror an inertial of a right leg to the left (y → −y) and/or of a front leg to the rear
/// (x → −x), as the Go1's symmetric links are.
fn mirrored(base: &Inertial, mirror_x: bool, mirror_y: bool) -> Inertial {
    let [cx, cy, cz] = base.com;
    let [ixx, iyy, izz, mut ixy, mut ixz, mut iyz] = base.inertia;
    let sx = if mirror_x { -1.0 } else { 1.0 };
    let sy = if mirror_y { -1.0 } else { 1.0 };
    ixy *= sx * sy;
    ixz *= sx;
    iyz *= sy;
    Inertial { mass: base.mass, com: [sx * cx, sy * cy, cz], inertia: [ixx, iyy, izz, ixy, ixz, iyz] }
}

fn trunk() -> Link {
    Link {
        name: "trunk".into(),
        parent: None,
        origin: [0.0, 0.0, 0.0],
        joint: None,
        inertial: Inertial {
            mass: 5.204,
            com: [0.0223, 0.002, -0.0005],
            inertia: [0.0168128557, 0.063009565, 0.0716547275, -0.0002296769, -0.0002945293, -4.18731e-05],
        },
        geoms: vec![
            geom(
                "trunk_body".into(),
                Shape::Box { half: [0.1881, 0.04675, 0.057] },
                [0.0; 3],
                IDENTITY,
                TRUNK_RGBA,
                GeomRole::Collision,
            ),
            geom(
                "trunk_side_right".into(),
                Shape::Cylinder { radius: 0.05, half_length: 0.15 },
                [0.0, -0.03, 0.0],
                Z_TO_X,
                TRUNK_RGBA,
                GeomRole::Visual,
            ),
            geom(
                "trunk_side_left".into(),
                Shape::Cylinder { radius: 0.05, half_length: 0.15 },
                [0.0, 0.03, 0.0],
                Z_TO_X,
                TRUNK_RGBA,
                GeomRole::Visual,
            ),
            geom(
                "head".into(),
                Shape::Box { half: [0.025, 0.045, 0.035] },
                [0.2131, 0.0, 0.01],
                IDENTITY,
                HEAD_RGBA,
                GeomRole::Visual,
            ),
            geom(
                "eye_right".into(),
                Shape::Sphere { radius: 0.009 },
                [0.238, -0.022, 0.022],
                IDENTITY,
                [0.9, 0.95, 1.0, 1.0],
                GeomRole::Visual,
            ),
            geom(
                "eye_left".into(),
                Shape::Sphere { radius: 0.009 },
                [0.238, 0.022, 0.022],
                IDENTITY,
                [0.9, 0.95, 1.0, 1.0],
                GeomRole::Visual,
            ),
        ],
        sites: vec![Site { name: "imu".into(), pos: [0.0, 0.0, 0.0], radius: 0.01 }],
    }
}

fn leg_links(leg: Leg, trunk_index: usize, first_index: usize) -> [Link; 3] {
    let p = leg.prefix();
    let side = leg.side_sign();
    let mirror_y = side > 0.0;
    let mirror_x = leg.fore_aft_sign() < 0.0;
    // Right-front figures; other legs are their mirror images.
    let hip_inertial = Inertial {
        mass: 0.68,
        com: [-0.0049166, 0.00762615, -8.865e-05],
        inertia: [0.00039938, 0.000733419, 0.000468422, 1.45901e-05, 1.2461e-06, -1.57533e-06],
    };
    let thigh_inertial = Inertial {
        mass: 1.009,
        com: [-0.00304722, 0.019315, -0.03050042],
        inertia: [0.0045988, 0.00468922, 0.000817448, -6.13739e-05, -0.000227529, -0.000610808],
    };
    let calf_inertial = Inertial {
        mass: 0.195862,
        com: [0.00429862, 0.00097668, -0.14619689],
        inertia: [0.00148448, 0.00149764, 3.60683e-05, -6.18827e-07, -1.77209e-05, -3.56626e-06],
    };
    let l = LEG_SEGMENT_LENGTH;
    let hip = Link {
        name: format!("{p}_hip"),
        parent: Some(trunk_index),
        origin: [leg.fore_aft_sign() * HIP_OFFSET[0], side * HIP_OFFSET[1], 0.0],
        joint: Some(Joint { name: joint_name(leg, JointKind::Hip), leg, kind: JointKind::Hip, axis: [1.0, 0.0, 0.0] }),
        inertial: mirrored(&hip_inertial, mirror_x, mirror_y),
        geoms: vec![geom(
            format!("{p}_hip_motor"),
            Shape::Cylinder { radius: 0.046, half_length: 0.02 },
            [0.0, side * 0.045, 0.0],
            Z_TO_Y,
            HIP_RGBA,
            GeomRole::Collision,
        )],
        sites: vec![],
    };
    let thigh = Link {
        name: format!("{p}_thigh"),
        parent: Some(first_index),
        origin: [0.0, side * THIGH_OFFSET_Y, 0.0],
        joint: Some(Joint {
            name: joint_name(leg, JointKind::Thigh),
            leg,
            kind: JointKind::Thigh,
            axis: [0.0, 1.0, 0.0],
        }),
        inertial: mirrored(&thigh_inertial, false, mirror_y),
        geoms: vec![geom(
            format!("{p}_thigh_shank"),
            Shape::Capsule { radius: 0.017, from: [-0.005, 0.0, -0.02], to: [0.0, 0.0, -0.195] },
            [0.0; 3],
            IDENTITY,
            THIGH_RGBA,
            GeomRole::Collision,
        )],
        sites: vec![],
    };
    let calf = Link {
        name: format!("{p}_calf"),
        parent: Some(first_index + 1),
        origin: [0.0, 0.0, -l],
        joint: Some(Joint {
            name: joint_name(leg, JointKind::Calf),
            leg,
            kind: JointKind::Calf,
            axis: [0.0, 1.0, 0.0],
        }),
        inertial: mirrored(&calf_inertial, false, mirror_y),
        geoms: vec![
            geom(
                format!("{p}_calf_shank"),
                Shape::Capsule { radius: 0.011, from: [0.008, 0.0, -0.02], to: [0.0, 0.0, -0.19] },
                [0.0; 3],
                IDENTITY,
                CALF_RGBA,
                GeomRole::Collision,
            ),
            geom(
                format!("{p}_foot"),
                Shape::Sphere { radius: FOOT_RADIUS },
                [0.0, 0.0, -l],
                IDENTITY,
                FOOT_RGBA,
                GeomRole::Foot,
            ),
        ],
        sites: vec![Site { name: format!("{p}_foot"), pos: [0.0, 0.0, -l], radius: FOOT_RADIUS + 0.008 }],
    };
    [hip, thigh, calf]
}

/// The project's Go1.
pub fn go1() -> RobotDescription {
    let mut links = vec![trunk()];
    for leg in Leg::ALL {
        let first = links.len();
        links.extend(leg_links(leg, 0, first));
    }
    RobotDescription { name: "go1".into(), links }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_has_a_trunk_and_three_links_per_leg_in_sdk_order() {
        let robot = go1();
        assert_eq!(robot.links.len(), 13);
        let joints: Vec<_> = robot.links.iter().filter_map(|l| l.joint.as_ref().map(|j| j.name.clone())).collect();
        assert_eq!(joints, crate::joints::joint_names());
        for (i, link) in robot.links.iter().enumerate() {
            if let Some(parent) = link.parent {
                assert!(parent < i, "parents come first");
            }
        }
    }

    #[test]
    fn total_mass_matches_the_merged_reference_model() {
        assert!((go1().total_mass() - 12.743).abs() < 1e-3, "{}", go1().total_mass());
    }

    #[test]
    fn left_legs_mirror_right_legs() {
        let robot = go1();
        let fr = robot.link("FR_thigh").unwrap();
        let fl = robot.link("FL_thigh").unwrap();
        assert_eq!(fr.origin[1], -fl.origin[1]);
        assert_eq!(fr.inertial.com[1], -fl.inertial.com[1]);
        assert_eq!(fr.inertial.inertia[3], -fl.inertial.inertia[3]);
        let rr = robot.link("RR_hip").unwrap();
        let fr_hip = robot.link("FR_hip").unwrap();
        assert_eq!(rr.origin[0], -fr_hip.origin[0]);
        assert_eq!(rr.inertial.com[0], -fr_hip.inertial.com[0]);
    }

    #[test]
    fn inertia_tensors_are_physical() {
        for link in go1().links {
            let [ixx, iyy, izz, ..] = link.inertial.inertia;
            assert!(ixx + iyy >= izz && iyy + izz >= ixx && ixx + izz >= iyy, "{}", link.name);
            assert!(link.inertial.mass > 0.0);
        }
    }
}
