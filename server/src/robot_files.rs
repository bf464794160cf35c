//! The robot description the 3D viewer draws: the project's own Go1 model (embedded), or a
//! user-supplied description folder (`pawlink serve --robot-description DIR`: a URDF and the
//! mesh files it names), served read-only under `/robot/`.

use std::path::{Path, PathBuf};

use axum::extract::{Path as UrlPath, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

use crate::AppState;

/// A robot description folder.
#[derive(Debug, Clone)]
pub struct RobotDescription {
    /// The folder (canonical): mesh paths resolve inside it.
    root: PathBuf,
    /// The URDF, relative to `root`.
    urdf: PathBuf,
}

/// Why a description folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// The path does not exist or cannot be read.
    #[error("robot description {path}: {source}")]
    Unreadable {
        /// The path given.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// No URDF in the folder or its `urdf/` subfolder.
    #[error("robot description {0}: no .urdf file in it or in its urdf/ folder")]
    NoUrdf(PathBuf),
}

fn urdf_in(dir: &Path) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf")))
        .collect();
    found.sort();
    found.into_iter().next()
}

impl RobotDescription {
    /// Open `path`: a `.urdf` file (its folder holds the meshes), or a folder with a URDF in it
    /// or in its `urdf/` subfolder (a ROS description package).
    pub fn open(path: &Path) -> Result<RobotDescription, DescriptionError> {
        let unreadable = |source| DescriptionError::Unreadable { path: path.to_owned(), source };
        let real = path.canonicalize().map_err(unreadable)?;
        let (root, urdf) = if real.is_file() {
            let root = real.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("/"));
            (root, real.clone())
        } else {
            let urdf = urdf_in(&real)
                .or_else(|| urdf_in(&real.join("urdf")))
                .ok_or_else(|| DescriptionError::NoUrdf(path.to_owned()))?;
            (real, urdf)
        };
        let urdf = urdf.strip_prefix(&root).map(Path::to_path_buf).unwrap_or(urdf);
        Ok(RobotDescription { root, urdf })
    }

    /// The URDF's folder relative to the description's root, with a trailing `/` (empty at the
    /// root): where the URDF's relative mesh paths start.
    pub fn urdf_folder(&self) -> String {
        match self.urdf.parent().map(|p| p.to_string_lossy().into_owned()) {
            Some(folder) if !folder.is_empty() => format!("{folder}/"),
            _ => String::new(),
        }
    }
}

impl RobotDescription {
    /// The URDF, read from the folder.
    pub fn urdf_text(&self) -> std::io::Result<String> {
        std::fs::read_to_string(self.root.join(&self.urdf))
    }

    /// The folder-relative path a mesh name of the URDF resolves to, as the viewer resolves it:
    /// `package://<package>/<path>` → `<path>`, `file://…/<name>` → `<name>`, a relative path →
    /// from the URDF's folder.
    fn mesh_path(&self, filename: &str) -> String {
        if let Some(rest) = filename.strip_prefix("package://") {
            rest.split_once('/').map_or(String::new(), |(_, path)| path.to_owned())
        } else if let Some(rest) = filename.strip_prefix("file://") {
            rest.rsplit('/').next().unwrap_or_default().to_owned()
        } else {
            format!("{}{filename}", self.urdf_folder())
        }
    }

    /// A file of the folder named as the URDF names meshes, if it is inside the folder.
    pub async fn asset(&self, uri: &str) -> Option<Vec<u8>> {
        let real = crate::assets::locate(&self.root, &self.mesh_path(uri)).file()?;
        tokio::fs::read(real).await.ok()
    }
}

/// `urdf` with every mesh file name made a `package://pawlink/…` URI of its file in the
/// description folder (`folder`: the URDF's folder there, as [`RobotDescription::urdf_folder`]
/// gives it), so that a tool which fetches `package://` URIs from the server (Foxglove's
/// `fetchAsset`) finds them. Names that are already URIs keep their path.
pub fn meshes_as_package_uris(urdf: &str, folder: &str) -> String {
    const ATTRIBUTE: &str = "filename=\"";
    let mut out = String::with_capacity(urdf.len());
    let mut rest = urdf;
    while let Some(at) = rest.find(ATTRIBUTE) {
        let (before, after) = rest.split_at(at + ATTRIBUTE.len());
        out.push_str(before);
        let end = after.find('"').unwrap_or(after.len());
        let name = &after[..end];
        if name.contains("://") {
            out.push_str(name);
        } else {
            out.push_str(&format!("package://pawlink/{folder}{}", name.trim_start_matches("./")));
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

fn mesh_content_type(path: &str) -> &'static str {
    match path.rsplit('.').next().map(str::to_ascii_lowercase).as_deref() {
        Some("stl") => "model/stl",
        Some("obj") => "model/obj",
        Some("dae") => "model/vnd.collada+xml",
        Some("urdf" | "xml") => "application/xml; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// `GET /robot/description.urdf`: the URDF the viewer draws; the `x-robot-files-base` header
/// says where its relative mesh paths start under `/robot/files/`.
pub async fn description(State(app): State<std::sync::Arc<AppState>>) -> Response {
    let Some(description) = app.robot_description.as_ref() else {
        return (
            [(header::CONTENT_TYPE, "application/xml; charset=utf-8"), (header::CACHE_CONTROL, "no-cache")],
            crate::assets::BUILT_IN_URDF,
        )
            .into_response();
    };
    match tokio::fs::read(description.root.join(&description.urdf)).await {
        Ok(body) => (
            [
                (header::CONTENT_TYPE, "application/xml; charset=utf-8".to_owned()),
                (header::CACHE_CONTROL, "no-cache".to_owned()),
                (header::HeaderName::from_static("x-robot-files-base"), description.urdf_folder()),
            ],
            body,
        )
            .into_response(),
        Err(e) => {
            tracing::warn!("robot description {}: {e}", description.urdf.display());
            (StatusCode::NOT_FOUND, "the robot description cannot be read").into_response()
        }
    }
}

/// `GET /robot/files/{*path}`: a file of the description folder (a mesh), or 404. Plain
/// relative names only; nothing outside the folder, links followed.
pub async fn file(
    State(app): State<std::sync::Arc<AppState>>,
    UrlPath(path): UrlPath<String>,
    request: axum::extract::Request,
) -> Response {
    let not_found = || (StatusCode::NOT_FOUND, "not found").into_response();
    let Some(description) = app.robot_description.as_ref() else { return not_found() };
    let mime = Some(mesh_content_type(&path));
    crate::assets::serve_from(&app, &description.root, "/robot/files/", &path, mime, request).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_without_a_urdf_is_refused() {
        let dir = std::env::temp_dir().join(format!("pawlink-no-urdf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(matches!(RobotDescription::open(&dir), Err(DescriptionError::NoUrdf(_))));
        assert!(matches!(RobotDescription::open(&dir.join("absent")), Err(DescriptionError::Unreadable { .. })));
        std::fs::write(dir.join("robot.urdf"), "<robot name=\"r\"><link name=\"a\"/></robot>").unwrap();
        let found = RobotDescription::open(&dir).unwrap();
        assert_eq!(found.urdf, PathBuf::from("robot.urdf"));
        assert_eq!(found.urdf_folder(), "");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn mesh_names_become_package_uris_of_the_folder() {
        let urdf =
            r#"<mesh filename="meshes/a.stl"/><mesh filename="package://go1/meshes/b.dae"/><x filename="./c.obj"/>"#;
        assert_eq!(
            meshes_as_package_uris(urdf, "urdf/"),
            r#"<mesh filename="package://pawlink/urdf/meshes/a.stl"/><mesh filename="package://go1/meshes/b.dae"/><x filename="package://pawlink/urdf/c.obj"/>"#
        );
        let description = RobotDescription { root: PathBuf::from("/r"), urdf: PathBuf::from("urdf/go1.urdf") };
        assert_eq!(description.mesh_path("package://pawlink/urdf/meshes/a.stl"), "urdf/meshes/a.stl");
        assert_eq!(description.mesh_path("meshes/a.stl"), "urdf/meshes/a.stl");
        assert_eq!(description.mesh_path("file:///home/x/a.stl"), "a.stl");
    }
}
