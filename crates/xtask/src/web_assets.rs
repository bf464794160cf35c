//! The page's generated assets under `static/` (not committed), built offline from the
//! registries: the gesture rules as wasm (`static/pkg/`), the 3D viewer as wasm (`static/viz/`), MediaPipe's tasks-vision runtime
//! (`static/mediapipe/`, from the npm package pinned in `web/package.json`), the legacy Face Mesh
//! solution (`static/face_mesh/`, likewise), uPlot (`static/uplot/`, likewise), and the models
//! (`static/models/`), assembled from the PyPI wheel `mediapipe==0.10.21`, which carries them.

use std::path::Path;

use crate::shell::{capture, run};

const WASM_BINDGEN_VERSION: &str = "0.2.130";
const MEDIAPIPE_WHEEL: &str = "mediapipe==0.10.21";

/// Build or copy everything that is missing.
pub fn ensure(root: &Path) -> Result<(), String> {
    wasm_bindgen_cli(root)?;
    gestures_wasm(root)?;
    viewer_wasm(root)?;
    tasks_vision(root)?;
    face_mesh(root)?;
    uplot(root)?;
    models(root)?;
    precompress(&root.join("static"))
}

/// A gzip copy (`NAME.wasm.gz`) beside every `.wasm` under `dir` that lacks a current one: the
/// server sends it to browsers that accept gzip (MediaPipe's runtime shrinks from 10 MB to 3).
fn precompress(dir: &Path) -> Result<(), String> {
    for entry in std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))? {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.is_dir() {
            precompress(&path)?;
            continue;
        }
        if path.extension().is_none_or(|e| e != "wasm") {
            continue;
        }
        let packed = path.with_extension("wasm.gz");
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        if modified(&packed).is_some_and(|g| modified(&path).is_some_and(|w| g >= w)) {
            continue;
        }
        let body = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        std::io::Write::write_all(&mut encoder, &body).map_err(|e| e.to_string())?;
        let gz = encoder.finish().map_err(|e| e.to_string())?;
        std::fs::write(&packed, &gz).map_err(|e| format!("{}: {e}", packed.display()))?;
        println!("{}: {:.2} MB, gzipped {:.2} MB", path.display(), body.len() as f64 / 1e6, gz.len() as f64 / 1e6);
    }
    Ok(())
}

fn wasm_bindgen_cli(root: &Path) -> Result<(), String> {
    let found = capture(root, "wasm-bindgen", &["--version"]).map(|(out, ok)| ok && out.contains(WASM_BINDGEN_VERSION));
    if found.unwrap_or(false) {
        return Ok(());
    }
    // Without --locked: one locked dependency version is not in the registry.
    println!("building wasm-bindgen-cli {WASM_BINDGEN_VERSION} (once per machine, about 15 minutes)");
    run(root, "cargo", &["install", "wasm-bindgen-cli", "--version", WASM_BINDGEN_VERSION])
}

/// The most the page's gesture module may weigh (the project's budget: it loads on every visit).
const GESTURES_WASM_BUDGET: u64 = 100 * 1024;

/// The gesture crate for the browser: rebuilt every time (cargo makes it quick when unchanged),
/// and held to its size budget.
fn gestures_wasm(root: &Path) -> Result<(), String> {
    run(
        root,
        "cargo",
        &["build", "-p", "pawlink-gestures", "--lib", "--target", "wasm32-unknown-unknown", "--release"],
    )?;
    run(
        root,
        "wasm-bindgen",
        &[
            "--target",
            "web",
            "--no-typescript",
            // Function names are for debuggers; the page does not need them.
            "--remove-name-section",
            "--remove-producers-section",
            "--out-dir",
            "static/pkg",
            "target/wasm32-unknown-unknown/release/pawlink_gestures.wasm",
        ],
    )?;
    let module = root.join("static/pkg/pawlink_gestures_bg.wasm");
    let size = std::fs::metadata(&module).map_err(|e| format!("{}: {e}", module.display()))?.len();
    if size > GESTURES_WASM_BUDGET {
        return Err(format!("the gesture module is {size} bytes, over its budget of {GESTURES_WASM_BUDGET}"));
    }
    println!("gesture module: {:.1} KB (budget {} KB)", size as f64 / 1024.0, GESTURES_WASM_BUDGET / 1024);
    Ok(())
}

/// The 3D viewer (wgpu) for the browser, built small (`wasm-viewer` profile) into `static/viz/`;
/// its size is reported (BENCHMARKS.md keeps the figure; the aim is under 1 MB gzipped).
fn viewer_wasm(root: &Path) -> Result<(), String> {
    run(
        root,
        "cargo",
        &["build", "-p", "pawlink-viz", "--lib", "--target", "wasm32-unknown-unknown", "--profile", "wasm-viewer"],
    )?;
    run(
        root,
        "wasm-bindgen",
        &[
            "--target",
            "web",
            "--no-typescript",
            "--remove-name-section",
            "--remove-producers-section",
            "--out-dir",
            "static/viz",
            "target/wasm32-unknown-unknown/wasm-viewer/pawlink_viz.wasm",
        ],
    )?;
    let module = root.join("static/viz/pawlink_viz_bg.wasm");
    let size = std::fs::metadata(&module).map_err(|e| format!("{}: {e}", module.display()))?.len();
    println!("viewer module: {:.2} MB", size as f64 / 1e6);
    Ok(())
}

fn tasks_vision(root: &Path) -> Result<(), String> {
    let target = root.join("static/mediapipe");
    if target.join("wasm/vision_wasm_internal.wasm").exists() && target.join("vision_bundle.cjs").exists() {
        return Ok(());
    }
    let web = root.join("web");
    if !web.join("node_modules/@mediapipe/tasks-vision").exists() {
        run(&web, "npm", &["ci", "--no-audit", "--no-fund", "--ignore-scripts"])?;
    }
    let package = web.join("node_modules/@mediapipe/tasks-vision");
    std::fs::create_dir_all(target.join("wasm")).map_err(|e| e.to_string())?;
    // The CommonJS bundle is the one the page's landmark worker (a classic worker) loads.
    for file in [
        "vision_bundle.cjs",
        "wasm/vision_wasm_internal.js",
        "wasm/vision_wasm_internal.wasm",
        "wasm/vision_wasm_nosimd_internal.js",
        "wasm/vision_wasm_nosimd_internal.wasm",
    ] {
        std::fs::copy(package.join(file), target.join(file)).map_err(|e| format!("cannot copy {file}: {e}"))?;
    }
    println!("MediaPipe tasks-vision copied to static/mediapipe");
    Ok(())
}

/// uPlot (the supervisor page's live plots), from the npm package pinned in `web/package.json`.
fn uplot(root: &Path) -> Result<(), String> {
    let target = root.join("static/uplot");
    if target.join("uPlot.esm.js").exists() && target.join("uPlot.min.css").exists() {
        return Ok(());
    }
    let web = root.join("web");
    let package = web.join("node_modules/uplot/dist");
    if !package.exists() {
        run(&web, "npm", &["ci", "--no-audit", "--no-fund", "--ignore-scripts"])?;
    }
    std::fs::create_dir_all(&target).map_err(|e| e.to_string())?;
    for file in ["uPlot.esm.js", "uPlot.min.css"] {
        std::fs::copy(package.join(file), target.join(file)).map_err(|e| format!("cannot copy {file}: {e}"))?;
    }
    println!("uPlot copied to static/uplot");
    Ok(())
}

/// The legacy Face Mesh solution (478 points), the page's optional second head source: the npm
/// package is self-contained (graph, wasm and model), copied as it is to `static/face_mesh`.
fn face_mesh(root: &Path) -> Result<(), String> {
    let target = root.join("static/face_mesh");
    if target.join("face_mesh.js").exists() && target.join("face_mesh_solution_packed_assets.data").exists() {
        return Ok(());
    }
    let web = root.join("web");
    let package = web.join("node_modules/@mediapipe/face_mesh");
    if !package.exists() {
        run(&web, "npm", &["ci", "--no-audit", "--no-fund", "--ignore-scripts"])?;
    }
    std::fs::create_dir_all(&target).map_err(|e| e.to_string())?;
    for entry in std::fs::read_dir(&package).map_err(|e| e.to_string())? {
        let path = entry.map_err(|e| e.to_string())?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.starts_with("face_mesh") {
            std::fs::copy(&path, target.join(&name)).map_err(|e| format!("cannot copy {name}: {e}"))?;
        }
    }
    println!("MediaPipe Face Mesh copied to static/face_mesh");
    Ok(())
}

fn models(root: &Path) -> Result<(), String> {
    let target = root.join("static/models");
    let names = ["hand_landmarker.task", "hand_landmarker_lite.task", "face_detection_short_range.tflite"];
    if names.iter().all(|n| target.join(n).exists()) {
        return Ok(());
    }
    std::fs::create_dir_all(&target).map_err(|e| e.to_string())?;
    crate::setup::download_wheel(root, MEDIAPIPE_WHEEL)?;
    // A .task file is an uncompressed zip of the detector and the landmark model; the lite palm
    // detector lacks the metadata the task needs, so the full one goes in both (full and lite
    // differ in the landmark model).
    let script = r#"
import glob, sys, zipfile
wheel = zipfile.ZipFile(sorted(glob.glob(sys.argv[1] + '/mediapipe-0.10.21-*.whl'))[-1])
out = sys.argv[2]
for name, landmarks in (('hand_landmarker', 'full'), ('hand_landmarker_lite', 'lite')):
    with zipfile.ZipFile(out + '/' + name + '.task', 'w', zipfile.ZIP_STORED) as task:
        task.writestr('hand_detector.tflite', wheel.read('mediapipe/modules/palm_detection/palm_detection_full.tflite'))
        task.writestr('hand_landmarks_detector.tflite', wheel.read('mediapipe/modules/hand_landmark/hand_landmark_' + landmarks + '.tflite'))
open(out + '/face_detection_short_range.tflite', 'wb').write(wheel.read('mediapipe/modules/face_detection/face_detection_short_range.tflite'))
"#;
    run(
        root,
        "python3",
        &["-c", script, &root.join(crate::setup::WHEEL_DIR).to_string_lossy(), &target.to_string_lossy()],
    )?;
    println!("MediaPipe models assembled in static/models");
    Ok(())
}
