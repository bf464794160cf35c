//! The robot as the viewer draws it: links with their visuals and the joint tree, read from a
//! URDF (`urdf-rs`), in the order forward kinematics needs.

use glam::{Affine3A, EulerRot, Quat, Vec3};

/// Colour of a visual that names no material (a neutral grey).
pub const DEFAULT_COLOUR: [f32; 4] = [0.6, 0.6, 0.62, 1.0];

/// Why a URDF cannot be drawn.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    /// Not a URDF document.
    #[error("the URDF cannot be read: {0}")]
    Parse(String),
    /// A URDF with no links.
    #[error("the URDF has no links")]
    NoLinks,
    /// A joint names a link that is not in the document.
    #[error("joint {joint} names the link {link}, which the URDF does not have")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link {0} is the child of more than one joint")]
    TwoParents(String),
    /// The links do not form one tree.
    #[error("the links do not form one tree (roots: {0})")]
    NotOneTree(String),
}

/// The geometry of one visual, in the visual's own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box centred on the origin, full edge lengths.
    Box {
        /// Edge lengths along x, y, z, m.
        size: Vec3,
    },
    /// A cylinder along z, centred on the origin.
    Cylinder {
        /// Radius, m.
        radius: f32,
        /// Length, m.
        length: f32,
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f32,
    },
    /// A capsule along z: a cylinder of `length` with a hemisphere at each end.
    Capsule {
        /// Radius, m.
        radius: f32,
        /// Length of the cylindrical part, m.
        length: f32,
    },
    /// A mesh file, loaded separately.
    Mesh {
        /// The file name as the URDF gives it (`package://…`, relative, or `file://…`).
        filename: String,
        /// Scale along x, y, z.
        scale: Vec3,
    },
}

/// One visual element of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// Pose of the visual in the link frame.
    pub origin: Affine3A,
    /// Its geometry.
    pub shape: Shape,
    /// RGBA colour, 0–1.
    pub colour: [f32; 4],
}

/// A link: a rigid body with its visuals.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name in the URDF.
    pub name: String,
    /// What to draw.
    pub visuals: Vec<Visual>,
    /// The collision shapes that are primitives: what is drawn when a mesh cannot be loaded.
    pub collision_primitives: Vec<(Affine3A, Shape)>,
}

/// How a joint moves its child.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rigid.
    Fixed,
    /// Rotation about the axis within limits.
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

/// A joint between two links.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name in the URDF.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Pose of the child frame in the parent frame at zero position.
    pub origin: Affine3A,
    /// Unit axis in the joint frame.
    pub axis: Vec3,
    /// Position limits (lower, upper), where the joint has them.
    pub limits: Option<(f32, f32)>,
}

/// A robot ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    /// Robot name.
    pub name: String,
    /// Links; `root` is the one the base pose places.
    pub links: Vec<Link>,
    /// Joints, parents before children (the order forward kinematics walks them).
    pub joints: Vec<Joint>,
    /// Index of the root link.
    pub root: usize,
    /// Notes about what was read but cannot be drawn as written (e.g. a planar joint drawn rigid).
    pub notes: Vec<String>,
}

/// A URDF pose (xyz, roll-pitch-yaw about fixed axes) as a transform.
pub fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Affine3A {
    let rotation = Quat::from_euler(EulerRot::ZYX, rpy[2] as f32, rpy[1] as f32, rpy[0] as f32);
    Affine3A::from_rotation_translation(rotation, Vec3::new(xyz[0] as f32, xyz[1] as f32, xyz[2] as f32))
}

fn shape(geometry: &urdf_rs::Geometry) -> Shape {
    match geometry {
        urdf_rs::Geometry::Box { size } => Shape::Box { size: Vec3::from_array(size.0.map(|v| v as f32)) },
        urdf_rs::Geometry::Cylinder { radius, length } => {
            Shape::Cylinder { radius: *radius as f32, length: *length as f32 }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            Shape::Capsule { radius: *radius as f32, length: *length as f32 }
        }
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius as f32 },
        urdf_rs::Geometry::Mesh { filename, scale } => Shape::Mesh {
            filename: filename.clone(),
            scale: scale.as_ref().map_or(Vec3::ONE, |s| Vec3::from_array(s.0.map(|v| v as f32))),
        },
    }
}

fn colour(material: Option<&urdf_rs::Material>, named: &[urdf_rs::Material]) -> [f32; 4] {
    let Some(material) = material else { return DEFAULT_COLOUR };
    let rgba = material
        .color
        .as_ref()
        .or_else(|| named.iter().find(|m| m.name == material.name).and_then(|m| m.color.as_ref()));
    rgba.map_or(DEFAULT_COLOUR, |c| c.rgba.0.map(|v| v as f32))
}

impl RobotModel {
    /// Read a URDF document.
    pub fn from_urdf(text: &str) -> Result<RobotModel, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse(e.to_string()))?;
        if robot.links.is_empty() {
            return Err(ModelError::NoLinks);
        }
        let links: Vec<Link> = robot
            .links
            .iter()
            .map(|link| Link {
                name: link.name.clone(),
                visuals: link
                    .visual
                    .iter()
                    .map(|v| Visual {
                        origin: pose(v.origin.xyz.0, v.origin.rpy.0),
                        shape: shape(&v.geometry),
                        colour: colour(v.material.as_ref(), &robot.materials),
                    })
                    .collect(),
                collision_primitives: link
                    .collision
                    .iter()
                    .map(|c| (pose(c.origin.xyz.0, c.origin.rpy.0), shape(&c.geometry)))
                    .filter(|(_, s)| !matches!(s, Shape::Mesh { .. }))
                    .collect(),
            })
            .collect();
        let index = |joint: &str, name: &str| {
            links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| ModelError::UnknownLink { joint: joint.to_owned(), link: name.to_owned() })
        };
        let mut notes = Vec::new();
        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let kind = match &j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                other => {
                    notes.push(format!("joint {} is {other:?}: drawn rigid", j.name));
                    JointKind::Fixed
                }
            };
            let limited = matches!(kind, JointKind::Revolute | JointKind::Prismatic)
                && j.limit.lower.is_finite()
                && j.limit.upper.is_finite()
                && j.limit.lower < j.limit.upper;
            let axis = Vec3::from_array(j.axis.xyz.0.map(|v| v as f32));
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent: index(&j.name, &j.parent.link)?,
                child: index(&j.name, &j.child.link)?,
                origin: pose(j.origin.xyz.0, j.origin.rpy.0),
                axis: axis.try_normalize().unwrap_or(Vec3::X),
                limits: limited.then_some((j.limit.lower as f32, j.limit.upper as f32)),
            });
        }
        let (root, joints) = tree_order(&links, joints)?;
        Ok(RobotModel { name: robot.name, links, joints, root, notes })
    }

    /// Index of the link called `name`.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index (in `joints`) of the joint called `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The mesh files the visuals name, each once, in order of first use.
    pub fn mesh_files(&self) -> Vec<String> {
        let mut files: Vec<String> = Vec::new();
        for visual in self.links.iter().flat_map(|l| &l.visuals) {
            if let Shape::Mesh { filename, .. } = &visual.shape
                && !files.contains(filename)
            {
                files.push(filename.clone());
            }
        }
        files
    }
}

/// Check that the joints make one tree and sort them parents first.
fn tree_order(links: &[Link], joints: Vec<Joint>) -> Result<(usize, Vec<Joint>), ModelError> {
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    for (i, joint) in joints.iter().enumerate() {
        if parent_of[joint.child].replace(i).is_some() {
            return Err(ModelError::TwoParents(links[joint.child].name.clone()));
        }
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&l| parent_of[l].is_none()).collect();
    let root_names = || roots.iter().map(|&r| links[r].name.as_str()).collect::<Vec<_>>().join(", ");
    let [root] = roots[..] else { return Err(ModelError::NotOneTree(root_names())) };
    let mut ordered = Vec::with_capacity(joints.len());
    let mut frontier = vec![root];
    let mut slots: Vec<Option<Joint>> = joints.into_iter().map(Some).collect();
    while let Some(link) = frontier.pop() {
        for slot in slots.iter_mut() {
            if slot.as_ref().is_some_and(|j| j.parent == link) {
                let joint = slot.take().expect("checked above");
                frontier.push(joint.child);
                ordered.push(joint);
            }
        }
    }
    if slots.iter().any(Option::is_some) {
        return Err(ModelError::NotOneTree(format!("{} (and a cycle)", root_names())));
    }
    Ok((root, ordered))
}
