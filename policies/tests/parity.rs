//! The Rust runtime reproduces what `policies/train` computed along real rollouts: observations,
//! network outputs and joint targets within 1e-5 (vectors written by `pawlink_train.export`).

use std::path::{Path, PathBuf};

use pawlink_policies::library::shipped_models_dir;
use pawlink_policies::{Policy, RobotSpec};
use pawlink_robot::JointSensors;
use serde_json::Value;

const TOLERANCE: f64 = 1e-5;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn array<const N: usize>(v: &Value) -> [f64; N] {
    floats(v).try_into().expect("the right length")
}

fn assert_close(what: &str, step: usize, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what} length at step {step}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= TOLERANCE, "{what}[{i}] at step {step}: rust {g}, python {w}");
    }
}

fn parity_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(shipped_models_dir())
        .expect("policies/models exists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".parity.json"))
        .collect();
    files.sort();
    files
}

fn check(parity: &Path) {
    let manifest = PathBuf::from(parity.to_string_lossy().replace(".parity.json", ".json"));
    let mut policy = Policy::load(&manifest, &RobotSpec::go1(Some(pawlink_sim_mjcf()))).expect("the policy loads");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(parity).unwrap()).unwrap();
    let vectors = doc["vectors"].as_array().expect("vectors");
    assert!(vectors.len() >= 10, "{}: too few vectors", parity.display());
    for (step, v) in vectors.iter().enumerate() {
        let s = &v["sensors"];
        let sensors = JointSensors {
            t: 0.0,
            quat: array(&s["quat"]),
            gyro: array(&s["gyro"]),
            accel: array(&s["accel"]),
            q: array(&s["q"]),
            dq: array(&s["dq"]),
            foot_force: array(&s["foot_force"]),
        };
        let mut filter = policy.filter(array(&v["previous_targets"]));
        // The filter's last action is what the previous step clipped.
        let last: [f64; 12] = array(&v["last_action"]);
        let replay: Vec<f32> = last.iter().map(|&x| x as f32).collect();
        let mut seeded = policy.filter(array(&v["previous_targets"]));
        seeded.apply(&replay).unwrap();
        let obs = policy.observe(&sensors, &seeded);
        let obs64: Vec<f64> = obs.iter().map(|&x| f64::from(x)).collect();
        assert_close("observation", step, &obs64, &floats(&v["observation"]));
        let raw = policy.infer(&obs).expect("inference runs");
        let raw64: Vec<f64> = raw.iter().map(|&x| f64::from(x)).collect();
        assert_close("raw action", step, &raw64, &floats(&v["raw_action"]));
        let python_raw: Vec<f32> = floats(&v["raw_action"]).iter().map(|&x| x as f32).collect();
        let targets = filter.apply(&python_raw).unwrap();
        assert_close("targets", step, &targets, &floats(&v["targets"]));
    }
}

fn pawlink_sim_mjcf() -> &'static str {
    include_str!("../../crates/sim/models/go1.xml")
}

#[test]
fn every_shipped_policy_matches_its_python_vectors() {
    let files = parity_files();
    assert!(!files.is_empty(), "no parity vectors in policies/models: the shipped G1 policy is missing");
    for file in files {
        check(&file);
    }
}
