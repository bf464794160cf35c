//! `cargo xtask setup`: everything the build, the demo and the tests need, from the package
//! registries only, cached under `.cache/` so that a second run does nothing.
//!
//! - MuJoCo's shared library, taken from its PyPI wheel (the wheel is the registry's only
//!   build of it), into `.cache/native/` with the unversioned name the build script links;
//!   ONNX Runtime's likewise, for the policies (loaded at run time);
//! - the wasm32 target for the browser crates, and the page's generated assets (the gesture
//!   rules as wasm, MediaPipe's runtime and models: see `web_assets`);
//! - for tests: Debian's Chromium and the browser test's npm packages, the fake-camera video of
//!   an open palm, and the head-gesture media (`head_media`).

use std::path::Path;

use crate::shell::{available, run};

/// MuJoCo version the `mujoco-rs` binding is built for.
const MUJOCO_VERSION: &str = "3.17.0";
/// ONNX Runtime version whose C API `ort` is built for (`api-31` and later).
const ONNXRUNTIME_VERSION: &str = "1.32.0";
/// Where the native libraries go (see `.cargo/config.toml`).
pub const NATIVE_DIR: &str = ".cache/native";
/// Where downloaded wheels are kept.
pub const WHEEL_DIR: &str = ".cache/wheels";

/// What to set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// Build and run the server.
    Runtime,
    /// Also the tests' browser and npm packages.
    Tests,
}

/// Set up for `scope`.
pub fn setup(root: &Path, scope: Scope) -> Result<(), String> {
    mujoco_library(root)?;
    onnxruntime_library(root)?;
    wasm_target(root)?;
    crate::web_assets::ensure(root)?;
    if scope == Scope::Tests {
        chromium(root)?;
        npm_packages(root)?;
        palm_camera(root)?;
        crate::head_media::ensure(root)?;
    }
    Ok(())
}

fn mujoco_library(root: &Path) -> Result<(), String> {
    let native = root.join(NATIVE_DIR);
    let versioned = format!("libmujoco.so.{MUJOCO_VERSION}");
    if native.join(&versioned).exists() && native.join("libmujoco.so").exists() {
        return Ok(());
    }
    library_from_wheel(root, "mujoco", MUJOCO_VERSION, &format!("mujoco/{versioned}"))?;
    let link = native.join("libmujoco.so");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&versioned, &link).map_err(|e| format!("cannot link libmujoco.so: {e}"))?;
    println!("MuJoCo {MUJOCO_VERSION} library ready in {NATIVE_DIR}");
    Ok(())
}

/// ONNX Runtime for the policies' inference, loaded at run time by `ort` (`load-dynamic`).
fn onnxruntime_library(root: &Path) -> Result<(), String> {
    let versioned = format!("libonnxruntime.so.{ONNXRUNTIME_VERSION}");
    if root.join(NATIVE_DIR).join(&versioned).exists() {
        return Ok(());
    }
    library_from_wheel(root, "onnxruntime", ONNXRUNTIME_VERSION, &format!("onnxruntime/capi/{versioned}"))?;
    println!("ONNX Runtime {ONNXRUNTIME_VERSION} library ready in {NATIVE_DIR}");
    Ok(())
}

/// Extract `member` of the PyPI wheel `package==version` into `.cache/native` under its own
/// file name (the wheel is the registry's only build of these native libraries).
fn library_from_wheel(root: &Path, package: &str, version: &str, member: &str) -> Result<(), String> {
    let native = root.join(NATIVE_DIR);
    std::fs::create_dir_all(&native).map_err(|e| format!("cannot create {NATIVE_DIR}: {e}"))?;
    let wheels = root.join(WHEEL_DIR);
    download_wheel(root, &format!("{package}=={version}"))?;
    let prefix = format!("{package}-{version}-");
    let wheel = std::fs::read_dir(&wheels)
        .map_err(|e| format!("cannot read {WHEEL_DIR}: {e}"))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(&prefix)))
        .ok_or_else(|| format!("pip left no {package} {version} wheel in {WHEEL_DIR}"))?;
    let file = member.rsplit('/').next().unwrap_or(member);
    // A wheel is a zip file; Python's zipfile module extracts the one member we need.
    let script = "import sys, zipfile; open(sys.argv[2], 'wb').write(zipfile.ZipFile(sys.argv[1]).read(sys.argv[3]))";
    let target = native.join(file);
    run(root, "python3", &["-c", script, &wheel.to_string_lossy(), &target.to_string_lossy(), member])
}

/// Fetch one wheel (no dependencies) for CPython 3.11 on x86-64 Linux into `.cache/wheels`: the
/// registry's way to the native libraries and models that only wheels carry.
pub fn download_wheel(root: &Path, spec: &str) -> Result<(), String> {
    let args = [
        "-m",
        "pip",
        "download",
        "--quiet",
        "--no-deps",
        "--only-binary=:all:",
        "--python-version",
        "3.11",
        "--platform",
        "manylinux_2_28_x86_64",
        "--dest",
        WHEEL_DIR,
        spec,
    ];
    run(root, "python3", &args)
}

fn wasm_target(root: &Path) -> Result<(), String> {
    let (installed, ok) = crate::shell::capture(root, "rustup", &["target", "list", "--installed"])?;
    if ok && installed.lines().any(|l| l.trim() == "wasm32-unknown-unknown") {
        return Ok(());
    }
    run(root, "rustup", &["target", "add", "wasm32-unknown-unknown"])
}

fn chromium(root: &Path) -> Result<(), String> {
    if Path::new("/usr/bin/chromium").exists() {
        return Ok(());
    }
    if !available("apt-get") {
        return Err("Chromium is missing and there is no apt-get: install Debian's `chromium` package".into());
    }
    run(root, "apt-get", &["update", "-qq"])?;
    run(root, "apt-get", &["install", "-y", "-qq", "--no-install-recommends", "chromium"])
}

/// Where the fake camera video of an open palm goes.
pub const PALM_CAMERA: &str = ".cache/media/palm.y4m";
/// The same palm in a dark room (a tenth of the brightness).
pub const DARK_CAMERA: &str = ".cache/media/dark.y4m";

/// Fake cameras for the gesture tests: Debian's `opencv-doc` ships a photo of an open palm.
fn palm_camera(root: &Path) -> Result<(), String> {
    if root.join(PALM_CAMERA).exists() && root.join(DARK_CAMERA).exists() {
        return Ok(());
    }
    let media = root.join(".cache/media");
    std::fs::create_dir_all(&media).map_err(|e| e.to_string())?;
    if !media.join("handSrc.jpg").exists() {
        run(&media, "apt-get", &["download", "opencv-doc"])?;
        let deb = std::fs::read_dir(&media)
            .map_err(|e| e.to_string())?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|x| x == "deb"))
            .ok_or("apt-get left no opencv-doc package")?;
        let script = "dpkg-deb --fsys-tarfile \"$1\" | tar -xO ./usr/share/doc/opencv-doc/opencv4/html/handSrc.jpg > handSrc.jpg";
        run(&media, "sh", &["-c", script, "sh", &deb.to_string_lossy()])?;
        let _ = std::fs::remove_file(deb);
    }
    let (_, has_pillow) = crate::shell::capture(root, "python3", &["-c", "import PIL"])?;
    if !has_pillow {
        run(root, "python3", &["-m", "pip", "install", "--quiet", "--no-cache-dir", "pillow"])?;
    }
    run(root, "python3", &["tests/browser/tools/make_camera.py", ".cache/media/handSrc.jpg", PALM_CAMERA, "3"])?;
    run(root, "python3", &["tests/browser/tools/make_camera.py", ".cache/media/handSrc.jpg", DARK_CAMERA, "1", "0.1"])
}

fn npm_packages(root: &Path) -> Result<(), String> {
    let dir = root.join("tests/browser");
    if dir.join("node_modules/playwright-core").exists() {
        return Ok(());
    }
    run(&dir, "npm", &["ci", "--no-audit", "--no-fund", "--ignore-scripts"])
}
