//! The web page and robot files, embedded in the binary so that it runs from anywhere.

use axum::extract::Path;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

/// The project's own Go1 description (primitive visuals), served when no other is given.
pub const BUILT_IN_URDF: &[u8] = include_bytes!("../../static/robots/go1/go1.urdf");

/// An embedded file.
struct Asset {
    path: &'static str,
    content_type: &'static str,
    body: &'static [u8],
}

const ASSETS: &[Asset] = &[
    Asset {
        path: "index.html",
        content_type: "text/html; charset=utf-8",
        body: include_bytes!("../../web/index.html"),
    },
    Asset { path: "app.js", content_type: "text/javascript; charset=utf-8", body: include_bytes!("../../web/app.js") },
    Asset {
        path: "gestures.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/gestures.js"),
    },
    Asset {
        path: "gesture-settings.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/gesture-settings.js"),
    },
    Asset {
        path: "face-mesh.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/face-mesh.js"),
    },
    Asset {
        path: "calibration.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/calibration.js"),
    },
    Asset {
        path: "viewer.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/viewer.js"),
    },
    Asset {
        path: "plots.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/plots.js"),
    },
    Asset {
        path: "pairing.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/pairing.js"),
    },
    Asset {
        path: "history.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/history.js"),
    },
    Asset {
        path: "replay.html",
        content_type: "text/html; charset=utf-8",
        body: include_bytes!("../../web/replay.html"),
    },
    Asset {
        path: "face-mesh-frame.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../web/face-mesh-frame.js"),
    },
    Asset { path: "style.css", content_type: "text/css; charset=utf-8", body: include_bytes!("../../web/style.css") },
    Asset { path: "robots/go1/go1.urdf", content_type: "application/xml; charset=utf-8", body: BUILT_IN_URDF },
];

fn respond(asset: &Asset) -> Response {
    ([(header::CONTENT_TYPE, asset.content_type), (header::CACHE_CONTROL, "no-cache")], asset.body).into_response()
}

/// The Face Mesh frame's security policy: the page's, except that this one document may
/// evaluate strings as code (the legacy solution's embind glue does) and be framed by the page.
const FACE_MESH_FRAME_CSP: &str = "default-src 'self'; connect-src 'self'; img-src 'self' data: blob:; style-src 'self'; script-src 'self' 'unsafe-eval' 'wasm-unsafe-eval'; worker-src 'self' blob:; frame-ancestors 'self'";

/// `GET /face-mesh-frame.html`: the hidden frame the optional Face Mesh head source runs in.
pub async fn face_mesh_frame() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-cache"),
            (header::CONTENT_SECURITY_POLICY, FACE_MESH_FRAME_CSP),
            (header::X_FRAME_OPTIONS, "SAMEORIGIN"),
        ],
        include_bytes!("../../web/face-mesh-frame.html").as_slice(),
    )
        .into_response()
}

/// `GET /`: the page (operator with a token in the URL fragment, viewer without).
pub async fn index() -> Response {
    respond(&ASSETS[0])
}

/// `GET /history`: the event log's page (filters, CSV export).
pub async fn history() -> Response {
    (
        [(header::CONTENT_TYPE, "text/html; charset=utf-8"), (header::CACHE_CONTROL, "no-cache")],
        include_bytes!("../../web/history.html").as_slice(),
    )
        .into_response()
}

/// `GET /{*path}`: an embedded file, or 404. Only exact names match: no file system access.
pub async fn file(
    axum::extract::State(app): axum::extract::State<std::sync::Arc<crate::AppState>>,
    Path(path): Path<String>,
) -> Response {
    match ASSETS.iter().find(|a| a.path == path) {
        Some(asset) => respond(asset),
        None => {
            if !safe_relative(&path) {
                app.refusal("bad_path", None, None, format!("/{}", path.chars().take(200).collect::<String>()));
            }
            (StatusCode::NOT_FOUND, "not found").into_response()
        }
    }
}

/// The folder of generated assets (`static/`: the gesture wasm, MediaPipe's runtime and models),
/// searched beside the binary, two levels up from it (`target/release/` in a checkout), and in
/// the checkout it was built from.
pub fn find_static_dir() -> Option<std::path::PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    let candidates = [
        dir.join("static"),
        dir.join("../../static"),
        std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../static")),
    ];
    candidates.into_iter().find(|c| c.is_dir()).and_then(|c| c.canonicalize().ok())
}

pub(crate) fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next() {
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("urdf" | "xml") => "application/xml; charset=utf-8",
        Some("json") => "application/json",
        Some("css") => "text/css; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// Whether a request path may name a file: plain names only, no `..`, no absolute paths.
pub(crate) fn safe_relative(path: &str) -> bool {
    !path.is_empty()
        && path.split('/').all(|part| {
            !part.is_empty()
                && part != "."
                && part != ".."
                && part.chars().all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
        })
}

/// `GET /assets/{*path}`: a generated file from the static folder, or 404.
pub async fn generated(
    axum::extract::State(app): axum::extract::State<std::sync::Arc<crate::AppState>>,
    Path(path): Path<String>,
) -> Response {
    let not_found = || (StatusCode::NOT_FOUND, "not found").into_response();
    let Some(root) = app.static_dir.as_ref() else { return not_found() };
    if !safe_relative(&path) {
        app.refusal("bad_path", None, None, format!("/assets/{}", path.chars().take(200).collect::<String>()));
        return not_found();
    }
    let file = root.join(&path);
    match file.canonicalize() {
        Ok(real) if real.starts_with(root) => match tokio::fs::read(&real).await {
            Ok(body) => ([(header::CONTENT_TYPE, content_type(&path)), (header::CACHE_CONTROL, "no-cache")], body)
                .into_response(),
            Err(_) => not_found(),
        },
        _ => not_found(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_plain_relative_paths_are_served() {
        assert!(safe_relative("pkg/pawlink_gestures.js"));
        assert!(safe_relative("models/hand_landmarker.task"));
        for bad in ["", "../Cargo.toml", "pkg/../../etc/passwd", "/etc/passwd", "pkg//x", "a\\b", "pkg/./x", "%2e%2e/x"]
        {
            assert!(!safe_relative(bad), "{bad}");
        }
    }
}
