//! The head rules on the generated sequences of chosen seeds, for tuning them: per kind and
//! landmark source, the share right of all sequences and of the clear ones, and the commands
//! that were not the kind's, each listed with its scenario.
//!
//! ```sh
//! cargo run --release -p pawlink-gestures --example head_tuning -- [FIRST..END] [HEAD_CONFIG_JSON]
//! ```
//!
//! Seeds default to the tuning seeds (`head_sim::TUNING_SEEDS`); judge on the held-back ones
//! (`head_sim::HELD_BACK_SEEDS`, as `cargo xtask gesture-report` does) only once the thresholds
//! are chosen. The JSON overrides fields of the default head config, e.g. `{"smoothing_ms": 100}`.
//! The face mesh is the one `cargo xtask setup --tests` writes beside the head media.

use std::ops::Range;

use pawlink_gestures::GestureConfig;
use pawlink_gestures::head_sim::{FaceMesh, Kind, TUNING_SEEDS, VARIANTS, tally};

const MESH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.cache/media/head/face_mesh.json");

fn seeds(arg: &str) -> Result<Range<u64>, String> {
    let (first, end) = arg.split_once("..").ok_or("seeds are FIRST..END")?;
    let parse = |s: &str| s.parse::<u64>().map_err(|e| format!("seed {s:?}: {e}"));
    Ok(parse(first)?..parse(end)?)
}

fn config(arg: Option<&str>) -> Result<GestureConfig, String> {
    let mut config = GestureConfig::default();
    if let Some(json) = arg {
        let mut head = serde_json::to_value(&config.head).map_err(|e| e.to_string())?;
        let changes: serde_json::Value = serde_json::from_str(json).map_err(|e| format!("head config: {e}"))?;
        let fields = changes.as_object().ok_or("the head config must be a JSON object")?;
        for (key, value) in fields {
            if head.get(key).is_none() {
                return Err(format!("the head config has no field {key:?}"));
            }
            head[key] = value.clone();
        }
        config.head = serde_json::from_value(head).map_err(|e| format!("head config: {e}"))?;
    }
    Ok(config)
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds = args.first().map_or(Ok(TUNING_SEEDS), |a| seeds(a))?;
    let config = config(args.get(1).map(String::as_str))?;
    let text = std::fs::read_to_string(MESH).map_err(|e| format!("{MESH}: {e} (run `cargo xtask setup --tests`)"))?;
    let mesh = FaceMesh::from_json(&text)?;
    println!(
        "seeds {}..{}; per variant: % right of all, % right of the clear ones / how many are clear",
        seeds.start, seeds.end
    );
    println!("{:>22} | keypoints, size | keypoints       | mesh, size      | mesh", "kind");
    for kind in Kind::ALL {
        let mut line = format!("{:>22}", kind.name());
        let mut wrong = Vec::new();
        for variant in VARIANTS {
            let t = tally(&mesh, kind, variant, seeds.clone(), &config);
            let pct = |a: u32, b: u32| 100.0 * f64::from(a) / f64::from(b.max(1));
            line += &format!(" | {:5.1} {:5.1}/{:<3}", pct(t.right, t.all), pct(t.clear_right, t.clear), t.clear);
            wrong.extend(t.wrong);
        }
        println!("{line} | {} wrong", wrong.len());
        for (scenario, commands) in wrong {
            println!("    {commands:?} from {scenario:?}");
        }
    }
    Ok(())
}
