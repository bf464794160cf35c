//! Forward kinematics of the project's Go1 against foot positions computed by hand from the
//! leg's geometry (hip at (±0.1881, ±0.04675, 0), thigh 0.08 m outboard, thigh and calf
//! 0.213 m), and against the robot crate's own leg kinematics.

use glam::{Affine3A, Quat, Vec3};
use pawlink_viz::joint_map::SdkJointMap;
use pawlink_viz::kinematics::link_poses;
use pawlink_viz::model::RobotModel;

const L: f32 = 0.213;

fn fl_foot(model: &RobotModel, hip: f32, thigh: f32, calf: f32, base: Affine3A) -> Vec3 {
    let mut sdk = [0.0; 12];
    sdk[3] = hip;
    sdk[4] = thigh;
    sdk[5] = calf;
    let q = SdkJointMap::new(model).to_model(&sdk, model.joints.len());
    let poses = link_poses(model, &q, base);
    poses[model.link("FL_foot").unwrap()].translation.into()
}

fn close(a: Vec3, b: Vec3) {
    assert!(a.distance(b) < 1e-5, "{a} vs {b}");
}

#[test]
fn straight_leg_hangs_below_the_hip() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    close(fl_foot(&model, 0.0, 0.0, 0.0, Affine3A::IDENTITY), Vec3::new(0.1881, 0.04675 + 0.08, -2.0 * L));
}

#[test]
fn thigh_and_calf_pitch_the_leg_in_the_sagittal_plane() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    // The Go1's stand: thigh 0.9, calf −1.8. A pitch θ about +y turns (0, 0, −l) into
    // (−l sin θ, 0, −l cos θ).
    let (t, c) = (0.9f32, -1.8f32);
    let x = 0.1881 - L * t.sin() - L * (t + c).sin();
    let z = -L * t.cos() - L * (t + c).cos();
    close(fl_foot(&model, 0.0, t, c, Affine3A::IDENTITY), Vec3::new(x, 0.04675 + 0.08, z));
}

#[test]
fn hip_roll_swings_the_whole_leg_about_the_body_axis() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    // Roll a about +x at the hip: (y, z) of the leg below it (0.08, z') turn to
    // (0.08 cos a − z' sin a, 0.08 sin a + z' cos a).
    let (a, t, c) = (0.3f32, 0.5f32, -1.2f32);
    let x = 0.1881 - L * t.sin() - L * (t + c).sin();
    let z_leg = -L * t.cos() - L * (t + c).cos();
    let y = 0.04675 + 0.08 * a.cos() - z_leg * a.sin();
    let z = 0.08 * a.sin() + z_leg * a.cos();
    close(fl_foot(&model, a, t, c, Affine3A::IDENTITY), Vec3::new(x, y, z));
}

#[test]
fn the_base_pose_places_the_whole_robot() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    let base = Affine3A::from_rotation_translation(Quat::from_rotation_z(0.5), Vec3::new(1.0, -2.0, 0.3));
    let local = fl_foot(&model, 0.1, 0.8, -1.6, Affine3A::IDENTITY);
    close(fl_foot(&model, 0.1, 0.8, -1.6, base), base.transform_point3(local));
}

#[test]
fn agrees_with_the_robot_crates_leg_kinematics_from_the_hip() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    for q in [[0.0, 0.9, -1.8], [0.2, 0.4, -2.2], [-0.4, 1.3, -1.0]] {
        let theirs = pawlink_robot::kinematics::foot_position(pawlink_robot::joints::Leg::FrontLeft, q);
        let ours = fl_foot(&model, q[0] as f32, q[1] as f32, q[2] as f32, Affine3A::IDENTITY);
        // Theirs is relative to the hip joint.
        close(ours, Vec3::new(theirs[0] as f32 + 0.1881, theirs[1] as f32 + 0.04675, theirs[2] as f32));
    }
}
