//! The runtime refuses a policy that does not fit the robot, and says why; a changed MJCF alone
//! is only a warning. Broken or missing files give clear errors.

use std::path::{Path, PathBuf};

use pawlink_policies::library::shipped_models_dir;
use pawlink_policies::policy::PolicyError;
use pawlink_policies::{ManifestError, Policy, PolicyLibrary, RobotSpec};
use serde_json::Value;

fn robot() -> RobotSpec {
    RobotSpec::go1(Some(include_str!("../../crates/sim/models/go1.xml")))
}

fn shipped() -> (PathBuf, Value) {
    let path = shipped_models_dir().join("g1.json");
    let manifest: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    (path, manifest)
}

/// A temporary folder holding the shipped manifest changed by `edit` (the ONNX by absolute path).
fn edited(name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let (path, mut manifest) = shipped();
    let onnx = path.parent().unwrap().join(manifest["onnx"].as_str().unwrap());
    manifest["onnx"] = Value::String(onnx.to_string_lossy().into_owned());
    edit(&mut manifest);
    let dir = std::env::temp_dir().join(format!("pawlink-manifest-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("policy.json");
    std::fs::write(&file, serde_json::to_string(&manifest).unwrap()).unwrap();
    file
}

fn refusal(path: &Path) -> String {
    match Policy::load(path, &robot()) {
        Err(PolicyError::Manifest(ManifestError::Incompatible { why, .. })) => why,
        Err(e) => panic!("expected an incompatibility, got {e}"),
        Ok(_) => panic!("the policy was accepted"),
    }
}

#[test]
fn the_shipped_policy_fits_the_robot_without_warnings() {
    let (path, _) = shipped();
    let policy = Policy::load(&path, &robot()).expect("the shipped policy loads");
    assert!(policy.warnings().is_empty(), "{:?}", policy.warnings());
    assert_eq!(policy.manifest().gesture, "G1");
}

#[test]
fn a_different_joint_order_is_refused() {
    let path = edited("order", |m| m["joint_names"].as_array_mut().unwrap().swap(0, 3));
    assert!(refusal(&path).contains("joint order"));
}

#[test]
fn a_different_default_pose_is_refused() {
    let path = edited("pose", |m| m["default_pose"][1] = Value::from(0.9));
    assert!(refusal(&path).contains("default pose"));
}

#[test]
fn wider_joint_limits_are_refused() {
    let path = edited("limits", |m| m["position_limits"][2][0] = Value::from(-3.0));
    assert!(refusal(&path).contains("position limits"));
}

#[test]
fn gains_out_of_range_and_odd_control_periods_are_refused() {
    let path = edited("gains", |m| m["kp"] = Value::from(500.0));
    assert!(refusal(&path).contains("gains"));
    let path = edited("period", |m| m["control_period"] = Value::from(0.021));
    assert!(refusal(&path).contains("control period"));
}

#[test]
fn another_observation_layout_is_refused() {
    let path = edited("layout", |m| m["observation"]["layout"][0]["size"] = Value::from(4));
    assert!(refusal(&path).contains("observation layout"));
}

#[test]
fn a_changed_mjcf_hash_is_only_a_warning() {
    let path = edited("hash", |m| m["mjcf_sha256"] = Value::from("0".repeat(64)));
    let policy = Policy::load(&path, &robot()).expect("still loads");
    assert_eq!(policy.warnings().len(), 1);
    assert!(policy.warnings()[0].contains("another version of the MJCF"));
}

#[test]
fn missing_and_broken_files_give_clear_errors() {
    let missing = std::env::temp_dir().join("pawlink-no-such-policy.json");
    let e = Policy::load(&missing, &robot()).err().expect("an error").to_string();
    assert!(e.contains("cannot read the policy manifest"), "{e}");
    let broken = edited("broken", |_| {});
    std::fs::write(&broken, "{ not json").unwrap();
    let e = Policy::load(&broken, &robot()).err().expect("an error").to_string();
    assert!(e.contains("not valid"), "{e}");
    let no_onnx = edited("no-onnx", |m| m["onnx"] = Value::from("/nonexistent/policy.onnx"));
    let e = Policy::load(&no_onnx, &robot()).err().expect("an error").to_string();
    assert!(e.contains("cannot load the policy"), "{e}");
    let e = PolicyLibrary::load_dir(Path::new("/nonexistent-folder"), &robot()).err().expect("an error").to_string();
    assert!(e.contains("/nonexistent-folder"), "{e}");
}

#[test]
fn an_observation_of_the_wrong_size_is_refused_by_inference() {
    let (path, _) = shipped();
    let mut policy = Policy::load(&path, &robot()).unwrap();
    assert!(policy.infer(&[0.0; 10]).is_err());
    let mut filter = policy.filter(pawlink_robot::poses::stand_pose());
    assert!(filter.apply(&[f32::NAN; 12]).is_err(), "non-finite actions are refused");
    assert_eq!(filter.targets(), &pawlink_robot::poses::stand_pose(), "and change nothing");
}
