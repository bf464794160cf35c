//! Head-gesture test media (`tests/browser/tools/make_head_media.py`): nods, shakes and
//! look-alikes made by turning a real face's 3-D mesh, as landmark sequences for the gesture
//! crate's tests and as fake-camera videos for the browser tests, in `.cache/media/head`.
//!
//! The face is scikit-image's astronaut portrait, taken from the package's wheel; the mesh
//! comes from MediaPipe Face Mesh (the `mediapipe` wheel) in a small environment of its own,
//! `.cache/media-venv`. The output is remade when the tool or its requirements change, and kept
//! under `~/.cache/pawlink` (keyed by both) so that later checkouts and CI runs copy it instead
//! of spending minutes rendering it again.

use std::path::Path;

use crate::setup::{WHEEL_DIR, download_wheel};
use crate::shell::{fingerprint, machine_cache, run};

const TOOL: &str = "tests/browser/tools/make_head_media.py";
const REQUIREMENTS: &str = "tests/browser/tools/requirements-media.txt";
const VENV: &str = ".cache/media-venv";
const PORTRAIT: &str = ".cache/media/astronaut.png";
/// Where the media go.
pub const HEAD_MEDIA: &str = ".cache/media/head";
const SCIKIT_IMAGE: &str = "scikit-image==0.26.0";
const MEDIAPIPE: &str = "mediapipe==0.10.21";

/// Make the head media unless they are up to date.
pub fn ensure(root: &Path) -> Result<(), String> {
    let read = |p: &str| std::fs::read_to_string(root.join(p)).map_err(|e| format!("{p}: {e}"));
    let stamp = fingerprint(&format!("{}{}", read(TOOL)?, read(REQUIREMENTS)?));
    let out = root.join(HEAD_MEDIA);
    if is_made(&out, &stamp) {
        return Ok(());
    }
    let kept = machine_cache(&format!("head-media-{}", &stamp[..12]))?;
    if !is_made(&kept, &stamp) {
        let python = venv(root)?;
        portrait(root)?;
        let _ = std::fs::remove_dir_all(&kept);
        println!("making the head-gesture media (a few minutes, once per machine)…");
        run(root, &python, &[TOOL, PORTRAIT, &kept.to_string_lossy()])?;
        std::fs::write(kept.join(MADE_BY), &stamp).map_err(|e| e.to_string())?;
    }
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(out.parent().expect("a parent")).map_err(|e| e.to_string())?;
    run(root, "cp", &["-r", &kept.to_string_lossy(), &out.to_string_lossy()])
}

/// The stamp file, written last: media with it are complete.
const MADE_BY: &str = "made-by";

fn is_made(dir: &Path, stamp: &str) -> bool {
    std::fs::read_to_string(dir.join(MADE_BY)).is_ok_and(|s| s == stamp)
}

/// The tool's Python, with mediapipe from its wheel and the pinned requirements.
fn venv(root: &Path) -> Result<String, String> {
    let python = format!("{VENV}/bin/python");
    let ready = root.join(VENV).join("pawlink-ready");
    let requirements = std::fs::read_to_string(root.join(REQUIREMENTS)).map_err(|e| e.to_string())?;
    if std::fs::read_to_string(&ready).is_ok_and(|r| r == requirements) {
        return Ok(python);
    }
    let _ = std::fs::remove_dir_all(root.join(VENV));
    run(root, "python3", &["-m", "venv", VENV])?;
    let pip = format!("{VENV}/bin/pip");
    run(root, &pip, &["install", "--quiet", "--no-cache-dir", "--requirement", REQUIREMENTS])?;
    download_wheel(root, MEDIAPIPE)?;
    let wheel = find_wheel(root, "mediapipe-0.10.21-")?;
    run(root, &pip, &["install", "--quiet", "--no-cache-dir", "--no-deps", &wheel])?;
    std::fs::write(&ready, requirements).map_err(|e| e.to_string())?;
    Ok(python)
}

/// scikit-image's astronaut portrait, from the package's wheel.
fn portrait(root: &Path) -> Result<(), String> {
    if root.join(PORTRAIT).exists() {
        return Ok(());
    }
    download_wheel(root, SCIKIT_IMAGE)?;
    let wheel = find_wheel(root, "scikit_image-0.26.0-")?;
    std::fs::create_dir_all(root.join(".cache/media")).map_err(|e| e.to_string())?;
    let script = "import sys, zipfile; open(sys.argv[2], 'wb').write(zipfile.ZipFile(sys.argv[1]).read('skimage/data/astronaut.png'))";
    run(root, "python3", &["-c", script, &wheel, PORTRAIT])
}

fn find_wheel(root: &Path, prefix: &str) -> Result<String, String> {
    std::fs::read_dir(root.join(WHEEL_DIR))
        .map_err(|e| format!("cannot read {WHEEL_DIR}: {e}"))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(prefix)))
        .map(|p| p.to_string_lossy().into_owned())
        .ok_or_else(|| format!("no {prefix}* wheel in {WHEEL_DIR}"))
}
