//! The URDF model: the project's own Go1 and Unitree's mesh description, bad documents, and
//! the joint names' SDK order.

use std::path::PathBuf;

use pawlink_viz::joint_map::{SdkJointMap, sdk_joint_name};
use pawlink_viz::model::{JointKind, ModelError, RobotModel, Shape};

fn shared() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/go1/reference/unitree_ros_go1_description");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: ../shared (Unitree's Go1 description) is not here");
        None
    }
}

#[test]
fn the_projects_go1_reads_as_a_tree_with_the_twelve_sdk_joints() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    assert_eq!(model.links[model.root].name, "trunk");
    let revolute = model.joints.iter().filter(|j| j.kind == JointKind::Revolute).count();
    assert_eq!(revolute, 12);
    // Parents come before children.
    for (i, joint) in model.joints.iter().enumerate() {
        let parent_joint = model.joints.iter().position(|j| j.child == joint.parent);
        assert!(parent_joint.is_none_or(|p| p < i), "{} comes before its parent", joint.name);
    }
    let map = SdkJointMap::new(&model);
    assert!(map.missing().is_empty());
    for i in 0..12 {
        assert_eq!(model.joints[map.model_index(i).unwrap()].name, sdk_joint_name(i));
    }
    assert!(model.mesh_files().is_empty(), "the project's model is primitives only");
    // Limits come through (the Go1's hip range).
    let hip = &model.joints[model.joint("FL_hip_joint").unwrap()];
    let (lo, hi) = hip.limits.unwrap();
    assert!((lo + 0.863).abs() < 1e-3 && (hi - 0.863).abs() < 1e-3, "{lo} {hi}");
    // Colours come from the materials: the head is orange.
    let trunk = &model.links[model.root];
    assert!(trunk.visuals.iter().any(|v| v.colour == [0.85, 0.55, 0.15, 1.0]));
}

#[test]
fn sdk_order_is_fr_fl_rr_rl_times_hip_thigh_calf() {
    let names: Vec<String> = (0..12).map(sdk_joint_name).collect();
    assert_eq!(&names[..4], ["FR_hip_joint", "FR_thigh_joint", "FR_calf_joint", "FL_hip_joint"]);
    assert_eq!(names[11], "RL_calf_joint");
    // The same order as the robot crate's, which the state stream uses.
    for (i, name) in names.iter().enumerate() {
        assert_eq!(name, &pawlink_robot::joints::joint_names()[i]);
    }
}

#[test]
fn joints_map_by_name_whatever_order_the_urdf_lists_them_in() {
    // Joints listed RL first and without the `_joint` suffix; one leg missing.
    let mut urdf = String::from(r#"<robot name="shuffled"><link name="trunk"/>"#);
    let legs = ["RL", "FL", "FR"];
    for leg in legs {
        for (part, parent) in
            [("hip", "trunk".to_owned()), ("thigh", format!("{leg}_hip")), ("calf", format!("{leg}_thigh"))]
        {
            urdf += &format!(
                r#"<link name="{leg}_{part}"/><joint name="{leg}_{part}" type="revolute"><parent link="{parent}"/><child link="{leg}_{part}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
            );
        }
    }
    urdf += "</robot>";
    let model = RobotModel::from_urdf(&urdf).unwrap();
    let map = SdkJointMap::new(&model);
    assert_eq!(map.missing(), ["RR_hip_joint", "RR_thigh_joint", "RR_calf_joint"]);
    let mut sdk = [0.0f32; 12];
    sdk[4] = 0.7; // FL thigh
    sdk[9] = -0.3; // RL hip
    let q = map.to_model(&sdk, model.joints.len());
    assert_eq!(q[model.joint("FL_thigh").unwrap()], 0.7);
    assert_eq!(q[model.joint("RL_hip").unwrap()], -0.3);
    assert_eq!(q.iter().filter(|v| **v != 0.0).count(), 2);
}

#[test]
fn bad_documents_are_refused_with_the_reason() {
    assert!(matches!(RobotModel::from_urdf("not xml at all <<<"), Err(ModelError::Parse(_))));
    assert!(matches!(RobotModel::from_urdf(r#"<robot name="empty"></robot>"#), Err(ModelError::NoLinks)));
    let unknown = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>"#;
    assert_eq!(
        RobotModel::from_urdf(unknown),
        Err(ModelError::UnknownLink { joint: "j".into(), link: "ghost".into() })
    );
    let two_roots = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
    assert!(matches!(RobotModel::from_urdf(two_roots), Err(ModelError::NotOneTree(_))));
    let error = RobotModel::from_urdf(two_roots).unwrap_err().to_string();
    assert!(error.contains("a, b"), "{error}");
}

#[test]
fn unitrees_mesh_description_names_its_collada_meshes() {
    let Some(dir) = shared() else { return };
    let text = std::fs::read_to_string(dir.join("urdf/go1.urdf")).unwrap();
    let model = RobotModel::from_urdf(&text).unwrap();
    assert_eq!(model.links[model.root].name, "base");
    let files = model.mesh_files();
    for name in ["trunk.dae", "hip.dae", "thigh.dae", "thigh_mirror.dae", "calf.dae"] {
        assert!(files.iter().any(|f| f == &format!("package://go1_description/meshes/{name}")), "{files:?}");
    }
    assert!(SdkJointMap::new(&model).missing().is_empty());
    // Its trunk also has a primitive collision box: the fallback while the mesh is missing.
    let trunk = &model.links[model.link("trunk").unwrap()];
    assert!(trunk.collision_primitives.iter().any(|(_, s)| matches!(s, Shape::Box { .. })));
}
