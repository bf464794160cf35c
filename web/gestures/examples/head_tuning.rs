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
use pawlink_gestures::head_sim::{CLEAR, FaceMesh, Kind, Scenario, Source, TUNING_SEEDS, outcome};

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
    let count = u32::try_from(seeds.end.saturating_sub(seeds.start)).map_err(|_| "too many seeds")?;
    let variants = [(Source::Keypoints, true), (Source::Keypoints, false), (Source::Mesh, true), (Source::Mesh, false)];
    println!(
        "seeds {}..{}; per variant: % right of all, % right of the clear ones / how many are clear",
        seeds.start, seeds.end
    );
    println!("{:>22} | keypoints, size | keypoints       | mesh, size      | mesh", "kind");
    for kind in Kind::ALL {
        let mut line = format!("{:>22}", kind.name());
        let mut wrong = Vec::new();
        for (source, with_size) in variants {
            let (mut right, mut clear, mut clear_right) = (0, 0, 0);
            for seed in seeds.clone() {
                let scenario = Scenario::draw(kind, source, with_size, seed);
                let out = outcome(&mesh, &scenario, &config);
                if out.wrong_command(kind) {
                    wrong.push(format!("    {:?} from {scenario:?}", out.commands));
                }
                right += u32::from(out.right(kind));
                if out.clarity.is_none_or(|c| c >= CLEAR) {
                    clear += 1;
                    clear_right += u32::from(out.right(kind));
                }
            }
            let pct = |a: u32, b: u32| 100.0 * f64::from(a) / f64::from(b.max(1));
            line += &format!(" | {:5.1} {:5.1}/{clear:<3}", pct(right, count), pct(clear_right, clear));
        }
        println!("{line} | {} wrong", wrong.len());
        for w in wrong {
            println!("{w}");
        }
    }
    Ok(())
}
