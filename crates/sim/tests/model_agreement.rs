//! The simulation's MJCF and the viewer's URDF describe the same robot: same tree, joint
//! origins, limits, masses, motors and damping. Both are rendered from one description; this
//! test reads the two files as MuJoCo and a URDF parser see them.

use mujoco_rs::prelude::*;
use pawlink_robot::{JointKind, NUM_JOINTS};

fn urdf() -> urdf_rs::Robot {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../static/robots/go1/go1.urdf");
    urdf_rs::read_file(path).expect("the URDF parses")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn mjcf_and_urdf_agree_on_tree_origins_limits_and_masses() {
    let model = MjModel::from_xml_string(pawlink_sim::GO1_MJCF).expect("the MJCF loads");
    let robot = urdf();
    let revolute: Vec<_> =
        robot.joints.iter().filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute)).collect();
    assert_eq!(revolute.len(), NUM_JOINTS);
    for (index, joint) in revolute.iter().enumerate() {
        let id = model.name_to_id(MjtObjBase::mjOBJ_JOINT, &joint.name).unwrap_or_else(|| panic!("{}", joint.name));
        assert_eq!(id, index + 1, "{}: SDK order after the free joint", joint.name);
        let body = model.jnt_bodyid()[id] as usize;
        assert_eq!(model.id_to_name(MjtObjBase::mjOBJ_BODY, body), Some(joint.child.link.as_str()));
        let parent = model.body_parentid()[body] as usize;
        assert_eq!(
            model.id_to_name(MjtObjBase::mjOBJ_BODY, parent),
            Some(joint.parent.link.as_str()),
            "{}",
            joint.name
        );
        for axis in 0..3 {
            assert!(close(model.body_pos()[body][axis], joint.origin.xyz[axis]), "{} origin", joint.name);
        }
        let range = model.jnt_range()[id];
        assert!(close(range[0], joint.limit.lower) && close(range[1], joint.limit.upper), "{} limits", joint.name);
        let ctrl = model.actuator_ctrlrange()[index];
        assert!(close(ctrl[1], joint.limit.effort) && close(ctrl[0], -joint.limit.effort), "{} motor", joint.name);
        let kind = JointKind::ALL[index % 3];
        assert!(close(model.dof_damping()[6 + index], kind.damping()), "{} damping", joint.name);
        assert!(close(joint.dynamics.as_ref().unwrap().damping, kind.damping()));
    }
    for link in &robot.links {
        let Some(body) = model.name_to_id(MjtObjBase::mjOBJ_BODY, &link.name) else {
            assert!(close(link.inertial.mass.value, 0.0), "{} is a massless site frame", link.name);
            continue;
        };
        assert!(close(model.body_mass()[body], link.inertial.mass.value), "{} mass", link.name);
        for axis in 0..3 {
            assert!(close(model.body_ipos()[body][axis], link.inertial.origin.xyz[axis]), "{} CoM", link.name);
        }
    }
    let total: f64 = model.body_mass().iter().sum();
    let urdf_total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!(close(total, urdf_total) && (total - 12.743).abs() < 1e-3, "{total} vs {urdf_total}");
}

#[test]
fn committed_model_files_are_what_the_description_renders() {
    let robot = pawlink_robot::go1();
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    for (path, expected) in [
        (pawlink_robot::MJCF_PATH, pawlink_robot::mjcf::to_mjcf(&robot)),
        (pawlink_robot::URDF_PATH, pawlink_robot::urdf::to_urdf(&robot)),
    ] {
        let committed = std::fs::read_to_string(format!("{root}/{path}")).unwrap();
        assert!(committed == expected, "{path} is stale: run `cargo xtask gen-models`");
    }
}

/// Unitree's own URDF in `../shared` (reference data, not part of the repository).
fn vendor_urdf() -> Option<urdf_rs::Robot> {
    let path =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/go1/reference/unitree_ros_go1_description/urdf/go1.urdf");
    if !std::path::Path::new(path).exists() {
        eprintln!("skipped: {path} is absent (reference data lives in ../shared)");
        return None;
    }
    Some(urdf_rs::read_file(path).expect("the vendor URDF parses"))
}

#[test]
fn description_matches_the_vendor_urdf_kinematics_limits_and_merged_masses() {
    let Some(vendor) = vendor_urdf() else { return };
    let ours = urdf();
    let mass = |robot: &urdf_rs::Robot, name: &str| {
        robot.links.iter().find(|l| l.name == name).map(|l| l.inertial.mass.value).unwrap_or_else(|| panic!("{name}"))
    };
    for joint in ours.joints.iter().filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute)) {
        let theirs = vendor.joints.iter().find(|j| j.name == joint.name).expect("same joint names");
        assert_eq!(theirs.parent.link, joint.parent.link);
        assert_eq!(theirs.child.link, joint.child.link);
        for axis in 0..3 {
            assert!(close(theirs.origin.xyz[axis], joint.origin.xyz[axis]), "{} origin", joint.name);
            assert!(close(theirs.axis.xyz[axis], joint.axis.xyz[axis]), "{} axis", joint.name);
        }
        for (a, b) in [
            (theirs.limit.lower, joint.limit.lower),
            (theirs.limit.upper, joint.limit.upper),
            (theirs.limit.effort, joint.limit.effort),
            (theirs.limit.velocity, joint.limit.velocity),
        ] {
            assert!(close(a, b), "{} limits: vendor {a}, ours {b}", joint.name);
        }
    }
    // Rotors and feet are merged into the links that carry them, as MuJoCo Menagerie does.
    for leg in ["FR", "FL", "RR", "RL"] {
        let merged = [
            (format!("{leg}_hip"), vec![format!("{leg}_hip"), format!("{leg}_thigh_rotor")]),
            (format!("{leg}_thigh"), vec![format!("{leg}_thigh"), format!("{leg}_calf_rotor")]),
            (format!("{leg}_calf"), vec![format!("{leg}_calf"), format!("{leg}_foot")]),
        ];
        for (link, parts) in merged {
            let expected: f64 = parts.iter().map(|p| mass(&vendor, p)).sum();
            assert!((mass(&ours, &link) - expected).abs() < 1e-6, "{link}");
        }
    }
    assert!(close(mass(&ours, "trunk"), mass(&vendor, "trunk")));
}
