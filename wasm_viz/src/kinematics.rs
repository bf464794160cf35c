//! Forward kinematics over the URDF joint tree (glam).

use glam::{Affine3A, Quat, Vec3};

use crate::model::{JointKind, RobotModel};

/// The motion a joint at position `q` adds after its origin.
fn joint_motion(kind: JointKind, axis: Vec3, q: f32) -> Affine3A {
    match kind {
        JointKind::Fixed => Affine3A::IDENTITY,
        JointKind::Revolute | JointKind::Continuous => Affine3A::from_quat(Quat::from_axis_angle(axis, q)),
        JointKind::Prismatic => Affine3A::from_translation(axis * q),
    }
}

/// World pose of every link (indexed like `model.links`) with the root at `base` and joint
/// positions `q` indexed like `model.joints` (fixed joints ignore theirs).
pub fn link_poses(model: &RobotModel, q: &[f32], base: Affine3A) -> Vec<Affine3A> {
    let mut poses = vec![Affine3A::IDENTITY; model.links.len()];
    poses[model.root] = base;
    for (i, joint) in model.joints.iter().enumerate() {
        let position = q.get(i).copied().unwrap_or(0.0);
        poses[joint.child] = poses[joint.parent] * joint.origin * joint_motion(joint.kind, joint.axis, position);
    }
    poses
}
