//! The head rules on sequences generated from a real face mesh (`pawlink_gestures::head_sim`),
//! on the seeds held back from tuning: 0.4–1.2 m from the camera, 0.3–2 px of landmark jitter,
//! nods and shakes of 8–30° at 0.8–2.5 Hz and seven kinds of look-alike, for both landmark
//! sources, with and without the frame's size. The mesh is written beside the head media by
//! `cargo xtask setup --tests`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use pawlink_gestures::GestureConfig;
use pawlink_gestures::head_sim::{FaceMesh, HELD_BACK_SEEDS, Kind, Scenario, Source, VARIANTS, tally};

fn mesh() -> Option<FaceMesh> {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../.cache/media/head/face_mesh.json"));
    let Ok(text) = std::fs::read_to_string(&path) else {
        eprintln!("skipped: {} is absent (made by `cargo xtask setup --tests`)", path.display());
        return None;
    };
    Some(FaceMesh::from_json(&text).expect("the face mesh is well formed"))
}

#[test]
fn held_back_heads_give_their_command_and_look_alikes_give_nothing() {
    let Some(mesh) = mesh() else { return };
    let config = GestureConfig::default();
    // Per kind: sequences judged, right, and commands that were not the kind's.
    let mut tallies: BTreeMap<Kind, (u32, u32, u32)> = BTreeMap::new();
    // Every nod, the faint ones included: judged and recognised.
    let (mut nods, mut nods_right) = (0u32, 0u32);
    for kind in Kind::ALL {
        for variant in VARIANTS {
            let t = tally(&mesh, kind, variant, HELD_BACK_SEEDS, &config);
            // Nods and shakes are judged where they stand clear of the jitter.
            let entry = tallies.entry(kind).or_default();
            entry.0 += t.clear;
            entry.1 += t.clear_right;
            entry.2 += t.wrong.len() as u32;
            if kind == Kind::Nod {
                nods += t.all;
                nods_right += t.right;
            }
        }
    }
    for (kind, (n, right, wrong)) in &tallies {
        let rate = f64::from(*right) / f64::from((*n).max(1));
        eprintln!("{}: {right} / {n} right ({:.1} %), {wrong} wrong commands", kind.name(), 100.0 * rate);
        assert!(rate >= 0.98, "{}: {:.1} % right", kind.name(), 100.0 * rate);
    }
    // With the pitch read against the eyes (before 2026-12-24) 61-75 % per source were: the
    // faint ones, 8-12° at 1.2 m under 2 px of jitter, are still missed.
    let all_nods = f64::from(nods_right) / f64::from(nods.max(1));
    eprintln!("all nods, the faint ones included: {nods_right} / {nods} ({:.1} %)", 100.0 * all_nods);
    assert!(all_nods >= 0.90, "{:.1} % of all nods recognised", 100.0 * all_nods);
    assert_eq!(tallies[&Kind::Still].2, 0, "a still face never gives a command");
    let look_alikes: u32 =
        tallies.iter().filter(|(k, _)| !matches!(k, Kind::Nod | Kind::Shake)).map(|(_, t)| t.2).sum();
    assert_eq!(look_alikes, 0, "no look-alike gives STAND or SIT");
    assert_eq!(tallies[&Kind::Nod].2, 0, "a nod never gives SIT");
    assert_eq!(tallies[&Kind::Shake].2, 0, "a shake never gives STAND");
}

#[test]
fn a_seed_always_makes_the_same_sequence() {
    let Some(mesh) = mesh() else { return };
    let s = Scenario::draw(Kind::Nod, Source::Keypoints, true, 7);
    assert_eq!(Scenario::draw(Kind::Nod, Source::Keypoints, true, 7), s);
    let a = pawlink_gestures::head_sim::frames(&mesh, &s);
    let b = pawlink_gestures::head_sim::frames(&mesh, &s);
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| x.t_ms == y.t_ms && x.face == y.face));
}

#[test]
fn a_malformed_mesh_is_refused_with_a_reason() {
    assert!(FaceMesh::from_json("{nope").unwrap_err().contains("JSON"));
    assert!(FaceMesh::from_json(r#"{"points":[[1,2,3]]}"#).unwrap_err().contains("478"));
    assert!(FaceMesh::from_json(r#"{"points":[[1,2]]}"#).unwrap_err().contains("[x, y, z]"));
}
