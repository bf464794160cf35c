//! The files the server sends as they are: the web page, embedded in the binary so that it runs
//! from anywhere, and the generated files of `static/` (and, in [`crate::robot_files`], the
//! robot description's folder) from disk.
//!
//! Libraries do the serving: `rust-embed` embeds the page (its MIME types, and a SHA-256 of each
//! file as the `ETag`, so a reload costs a `304`), tower-http's `ServeFile` sends files from disk
//! (MIME types, `Last-Modified`, ranges, and a `.gz` beside a file sent precompressed to a
//! browser that accepts gzip: the set-up writes one for every `.wasm`). This module keeps only
//! the policy: plain relative names ([`safe_relative`], anything else refused and logged as
//! `bad_path`), nothing outside the folder once links are followed, `no-cache` (the browser
//! asks again each load and gets a `304` while the file is unchanged).

use std::convert::Infallible;
use std::path::{Path, PathBuf};

use axum::body::Body;
use axum::extract::{Path as UrlPath, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use tower::ServiceExt as _;
use tower_http::services::ServeFile;

/// The project's own Go1 description (primitive visuals), served when no other is given.
pub const BUILT_IN_URDF: &[u8] = include_bytes!("../../static/robots/go1/go1.urdf");

/// The robot page's files: every HTML, script and style sheet at the top of `web/` but the
/// hub's (see [`HubPage`]).
#[derive(rust_embed::Embed)]
#[folder = "../web/"]
#[include = "*.html"]
#[include = "*.js"]
#[include = "*.css"]
#[exclude = "*/*"]
#[exclude = "hub.*"]
struct Page;

/// The hub's staff page, its script and style sheet.
#[derive(rust_embed::Embed)]
#[folder = "../web/"]
#[include = "hub.*"]
#[exclude = "*/*"]
pub(crate) struct HubPage;

/// The embedded file `path` of `E` for a request with `headers`: the file with its MIME type,
/// `no-cache` and its `ETag`, or `304 Not Modified` when the request already holds that
/// version; `None` when `E` has no such file.
fn embedded<E: rust_embed::RustEmbed>(path: &str, headers: &HeaderMap) -> Option<Response> {
    let file = E::get(path)?;
    let hash: String = file.metadata.sha256_hash().iter().map(|b| format!("{b:02x}")).collect();
    let etag = HeaderValue::try_from(format!("\"{hash}\"")).expect("a hex digest is a header value");
    let cached = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|tags| tags.split(',').any(|t| t.trim() == etag || t.trim() == "*"));
    let common = [(header::CACHE_CONTROL, HeaderValue::from_static("no-cache")), (header::ETAG, etag)];
    if cached {
        return Some((StatusCode::NOT_MODIFIED, common).into_response());
    }
    let mime = file.metadata.mimetype();
    let content_type = if mime.starts_with("text/") { format!("{mime}; charset=utf-8") } else { mime.to_owned() };
    let content_type = HeaderValue::try_from(content_type).expect("a MIME type is a header value");
    Some(([(header::CONTENT_TYPE, content_type)], common, file.data).into_response())
}

/// The embedded page file `path`, or 404 (a file the binary was built without).
fn page_file(path: &str, headers: &HeaderMap) -> Response {
    embedded::<Page>(path, headers).unwrap_or_else(not_found)
}

/// The hub's embedded file `path`, or 404.
pub(crate) fn hub_file(path: &str, headers: &HeaderMap) -> Response {
    embedded::<HubPage>(path, headers).unwrap_or_else(not_found)
}

fn not_found() -> Response {
    (StatusCode::NOT_FOUND, "not found").into_response()
}

/// The Face Mesh frame's security policy: the page's, except that this one document may
/// evaluate strings as code (the legacy solution's embind glue does) and be framed by the page.
const FACE_MESH_FRAME_CSP: &str = "default-src 'self'; connect-src 'self'; img-src 'self' data: blob:; style-src 'self'; script-src 'self' 'unsafe-eval' 'wasm-unsafe-eval'; worker-src 'self' blob:; frame-ancestors 'self'";

/// `GET /face-mesh-frame.html`: the hidden frame the optional Face Mesh head source runs in.
pub async fn face_mesh_frame(headers: HeaderMap) -> Response {
    let mut response = page_file("face-mesh-frame.html", &headers);
    let policy = response.headers_mut();
    policy.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(FACE_MESH_FRAME_CSP));
    policy.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("SAMEORIGIN"));
    response
}

/// `GET /`: the page (operator with a token in the URL fragment, viewer without).
pub async fn index(headers: HeaderMap) -> Response {
    page_file("index.html", &headers)
}

/// `GET /history`: the event log's page (filters, CSV export).
pub async fn history(headers: HeaderMap) -> Response {
    page_file("history.html", &headers)
}

/// `GET /{*path}`: an embedded page file, or 404. Only the embedded names match: no file
/// system access.
pub async fn file(
    State(app): State<std::sync::Arc<crate::AppState>>,
    UrlPath(path): UrlPath<String>,
    headers: HeaderMap,
) -> Response {
    if !safe_relative(&path) {
        refuse_path(&app, "/", &path);
    }
    page_file(&path, &headers)
}

/// Log the refusal of the request path `path` under `route` (its first 200 characters).
fn refuse_path(app: &crate::AppState, route: &str, path: &str) {
    app.refusal("bad_path", None, None, format!("{route}{}", path.chars().take(200).collect::<String>()));
}

/// The folder of generated assets (`static/`: the gesture wasm, MediaPipe's runtime and models),
/// searched beside the binary, two levels up from it (`target/release/` in a checkout), and in
/// the checkout it was built from.
pub fn find_static_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?;
    let candidates = [
        dir.join("static"),
        dir.join("../../static"),
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../static")),
    ];
    candidates.into_iter().find(|c| c.is_dir()).and_then(|c| c.canonicalize().ok())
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

/// Where a requested name leads in a folder.
#[derive(Debug, PartialEq)]
pub(crate) enum Lookup {
    /// A file inside the folder, links followed.
    File(PathBuf),
    /// Not a plain relative name: refused, and worth a log line.
    Unsafe,
    /// No such file inside the folder (absent, a folder, or a link that leads out).
    Missing,
}

impl Lookup {
    /// The file found, if one was.
    pub(crate) fn file(self) -> Option<PathBuf> {
        match self {
            Lookup::File(real) => Some(real),
            Lookup::Unsafe | Lookup::Missing => None,
        }
    }
}

/// Find the plain relative name `path` in the folder `root` (canonical): a file there once
/// links are followed, or why not.
pub(crate) fn locate(root: &Path, path: &str) -> Lookup {
    if !safe_relative(path) {
        return Lookup::Unsafe;
    }
    match root.join(path).canonicalize() {
        Ok(real) if real.starts_with(root) && real.is_file() => Lookup::File(real),
        _ => Lookup::Missing,
    }
}

/// Send the file `real` (found by [`locate`]) with tower-http's `ServeFile` as an answer to
/// `request`: MIME type by extension unless `mime` is given, a current precompressed `.gz`
/// beside it ([`gzip_is_current`]) when the request accepts gzip, conditional and range
/// requests, and `no-cache`.
pub(crate) async fn send_file(real: &Path, mime: Option<&'static str>, request: Request) -> Response {
    let packed = gzip_is_current(real);
    let service = if packed { ServeFile::new(real).precompressed_gzip() } else { ServeFile::new(real) };
    let result: Result<_, Infallible> = service.oneshot(request).await;
    let Ok(response) = result;
    let mut response = response.map(Body::new);
    let headers = response.headers_mut();
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    if packed {
        headers.insert(header::VARY, HeaderValue::from_static("accept-encoding"));
    }
    if let Some(mime) = mime
        && headers.contains_key(header::CONTENT_TYPE)
    {
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
    }
    response
}

/// Whether `real` has a gzip copy beside it (`NAME.gz`) at least as new as itself: a copy
/// older than its file (the file rebuilt since) is never sent.
fn gzip_is_current(real: &Path) -> bool {
    let mut packed = real.as_os_str().to_owned();
    packed.push(".gz");
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (modified(Path::new(&packed)), modified(real)) {
        (Some(gz), Some(file)) => gz >= file,
        _ => false,
    }
}

/// The type of a script file whose extension the MIME table does not read as a script
/// (`.cjs`, the bundle the landmark worker loads, would be `application/octet-stream`, which a
/// browser refuses to run under `nosniff`).
fn script_type(path: &str) -> Option<&'static str> {
    matches!(path.rsplit('.').next(), Some("js" | "mjs" | "cjs")).then_some("text/javascript; charset=utf-8")
}

/// Answer `request` for `path` under `route` with the file of that name in `root`
/// ([`locate`], [`send_file`] with `mime`), or 404; a name that is not plain is logged as
/// `bad_path`.
pub(crate) async fn serve_from(
    app: &crate::AppState,
    root: &Path,
    route: &str,
    path: &str,
    mime: Option<&'static str>,
    request: Request,
) -> Response {
    match locate(root, path) {
        Lookup::File(real) => send_file(&real, mime, request).await,
        Lookup::Unsafe => {
            refuse_path(app, route, path);
            not_found()
        }
        Lookup::Missing => not_found(),
    }
}

/// `GET /assets/{*path}`: a generated file from the static folder, or 404.
pub async fn generated(
    State(app): State<std::sync::Arc<crate::AppState>>,
    UrlPath(path): UrlPath<String>,
    request: Request,
) -> Response {
    let Some(root) = app.static_dir.as_ref() else { return not_found() };
    serve_from(&app, root, "/assets/", &path, script_type(&path), request).await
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

    #[test]
    fn the_page_is_embedded_without_the_hub_or_the_folders() {
        for name in ["index.html", "app.js", "viewer.js", "style.css", "history.html", "face-mesh-frame.html"] {
            assert!(Page::get(name).is_some(), "{name} is not embedded");
        }
        assert!(Page::iter().all(|name| !name.contains('/') && !name.starts_with("hub.")));
        assert!(HubPage::get("hub.html").is_some() && HubPage::get("hub.js").is_some());
        assert!(HubPage::get("index.html").is_none());
    }

    #[test]
    fn a_page_file_carries_its_type_and_etag_and_an_unchanged_one_is_not_sent_again() {
        let first = page_file("app.js", &HeaderMap::new());
        assert_eq!(first.status(), StatusCode::OK);
        assert_eq!(first.headers()[header::CONTENT_TYPE], "text/javascript; charset=utf-8");
        let etag = first.headers()[header::ETAG].clone();
        let mut again = HeaderMap::new();
        again.insert(header::IF_NONE_MATCH, etag.clone());
        assert_eq!(page_file("app.js", &again).status(), StatusCode::NOT_MODIFIED);
        let mut other = HeaderMap::new();
        other.insert(header::IF_NONE_MATCH, HeaderValue::from_static("\"0\""));
        assert_eq!(page_file("app.js", &other).status(), StatusCode::OK);
        assert_eq!(page_file("absent.js", &HeaderMap::new()).status(), StatusCode::NOT_FOUND);
    }

    #[test]
    fn every_script_is_sent_as_javascript() {
        for name in ["mediapipe/vision_bundle.cjs", "m.mjs", "pkg/pawlink_gestures.js"] {
            assert_eq!(script_type(name), Some("text/javascript; charset=utf-8"), "{name}");
        }
        assert_eq!(script_type("pkg/pawlink_gestures_bg.wasm"), None);
    }

    #[test]
    fn a_link_that_leads_out_of_the_folder_is_missing() {
        let base = std::env::temp_dir().join(format!("pawlink-locate-{}", std::process::id()));
        let root = base.join("root");
        std::fs::create_dir_all(root.join("pkg")).unwrap();
        std::fs::write(root.join("pkg/a.wasm"), b"\0asm").unwrap();
        std::fs::write(base.join("secret.txt"), b"no").unwrap();
        std::os::unix::fs::symlink(base.join("secret.txt"), root.join("out.txt")).unwrap();
        let root = root.canonicalize().unwrap();
        assert_eq!(locate(&root, "pkg/a.wasm"), Lookup::File(root.join("pkg/a.wasm")));
        assert_eq!(locate(&root, "out.txt"), Lookup::Missing);
        assert_eq!(locate(&root, "pkg"), Lookup::Missing);
        assert_eq!(locate(&root, "../secret.txt"), Lookup::Unsafe);
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[tokio::test]
    async fn a_current_gzip_copy_is_sent_to_a_browser_that_accepts_it_and_a_stale_one_never() {
        let root = std::env::temp_dir().join(format!("pawlink-gzip-{}", std::process::id()));
        std::fs::create_dir_all(&root).unwrap();
        let module = root.join("m.wasm");
        std::fs::write(&module, b"\0asm-plain").unwrap();
        std::fs::write(root.join("m.wasm.gz"), b"gzip bytes").unwrap();
        let get = |gzip: bool| {
            let request = Request::builder().uri("/m.wasm");
            let request = if gzip { request.header(header::ACCEPT_ENCODING, "gzip") } else { request };
            request.body(Body::empty()).unwrap()
        };
        let packed = send_file(&module, None, get(true)).await;
        assert_eq!(packed.headers()[header::CONTENT_ENCODING], "gzip");
        assert_eq!(packed.headers()[header::CONTENT_TYPE], "application/wasm");
        assert_eq!(packed.headers()[header::CACHE_CONTROL], "no-cache");
        assert_eq!(packed.headers()[header::VARY], "accept-encoding");
        let plain = send_file(&module, None, get(false)).await;
        assert!(!plain.headers().contains_key(header::CONTENT_ENCODING));
        let body = axum::body::to_bytes(plain.into_body(), 1 << 20).await.unwrap();
        assert_eq!(&body[..], b"\0asm-plain");
        // The module rebuilt after its copy was made: the copy is stale.
        let later = std::time::SystemTime::now() + std::time::Duration::from_secs(5);
        std::fs::File::options().write(true).open(&module).unwrap().set_modified(later).unwrap();
        let rebuilt = send_file(&module, Some("application/wasm"), get(true)).await;
        assert!(!rebuilt.headers().contains_key(header::CONTENT_ENCODING));
        std::fs::remove_dir_all(&root).unwrap();
    }
}
