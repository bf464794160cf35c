//! The web page and robot files, embedded in the binary so that it runs from anywhere.

use axum::extract::Path;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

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
    Asset { path: "style.css", content_type: "text/css; charset=utf-8", body: include_bytes!("../../web/style.css") },
    Asset {
        path: "robots/go1/go1.urdf",
        content_type: "application/xml; charset=utf-8",
        body: include_bytes!("../../static/robots/go1/go1.urdf"),
    },
];

fn respond(asset: &Asset) -> Response {
    ([(header::CONTENT_TYPE, asset.content_type), (header::CACHE_CONTROL, "no-cache")], asset.body).into_response()
}

/// `GET /`: the page (operator with a token in the URL fragment, viewer without).
pub async fn index() -> Response {
    respond(&ASSETS[0])
}

/// `GET /{*path}`: an embedded file, or 404. Only exact names match: no file system access.
pub async fn file(Path(path): Path<String>) -> Response {
    match ASSETS.iter().find(|a| a.path == path) {
        Some(asset) => respond(asset),
        None => (StatusCode::NOT_FOUND, "not found").into_response(),
    }
}
