//! `cargo xtask gen-models`: render the MJCF and the URDF from the robot description.

use std::path::Path;

/// The generated files and their contents, paths relative to the repository root.
pub fn generated() -> Vec<(&'static str, String)> {
    let robot = pawlink_robot::go1();
    vec![
        (pawlink_robot::MJCF_PATH, pawlink_robot::mjcf::to_mjcf(&robot)),
        (pawlink_robot::URDF_PATH, pawlink_robot::urdf::to_urdf(&robot)),
    ]
}

/// Write every generated file under `root`.
pub fn write_all(root: &Path) -> std::io::Result<()> {
    for (path, contents) in generated() {
        let target = root.join(path);
        if let Some(dir) = target.parent() {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(&target, contents)?;
        println!("wrote {path}");
    }
    Ok(())
}
