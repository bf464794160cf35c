//! The hub's HTTP routes: the staff page, and the fleet as JSON with the same E-STOPs the page
//! uses. Every fleet route wants the staff token — or, in LAN mode, a paired browser's — as
//! `Authorization: Bearer …` (never in the URL); a page from another origin cannot send that
//! header without a CORS grant, which the hub never gives. `Host` must name the hub as `serve`'s
//! must ([`crate::limits::host_allowed`]: DNS rebinding). Every answer carries `serve`'s
//! security headers (a Content-Security-Policy of the hub's own origin only, `nosniff`,
//! `no-referrer`, no framing).

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;

use axum::Router;
use axum::extract::{ConnectInfo, Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use pawlink_fleet::roster::EstopFailure;
use serde_json::json;

use super::HubState;

const PAGE: &[u8] = include_bytes!("../../../web/hub.html");
const SCRIPT: &[u8] = include_bytes!("../../../web/hub.js");
const STYLE: &[u8] = include_bytes!("../../../web/hub.css");

/// The longest request body the hub reads (an E-STOP's `{"user": …}`), bytes.
const MAX_BODY: usize = 1024;

/// The hub's router.
pub fn router(state: Arc<HubState>, port: u16) -> Router {
    Router::new()
        .route("/", get(|| async { page("text/html; charset=utf-8", PAGE) }))
        .route("/hub.js", get(|| async { page("text/javascript; charset=utf-8", SCRIPT) }))
        .route("/hub.css", get(|| async { page("text/css; charset=utf-8", STYLE) }))
        .route("/fleet.json", get(fleet))
        .route("/fleet/estop", post(estop_all))
        .route("/fleet/{name}/estop", post(estop_one))
        .route("/fleet/pairing", get(pairing_code))
        .route("/pair", post(pair))
        .layer(axum::extract::DefaultBodyLimit::max(MAX_BODY))
        .layer(axum::middleware::from_fn_with_state(port, check_host))
        .layer(axum::middleware::map_response(crate::app::security_headers))
        .with_state(state)
}

fn page(content_type: &'static str, body: &'static [u8]) -> Response {
    ([(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "no-cache")], body).into_response()
}

/// Refuse (421) a request whose `Host` is not a name of this hub (DNS rebinding).
async fn check_host(
    State(port): State<u16>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let host = request.headers().get(header::HOST).and_then(|h| h.to_str().ok());
    if crate::limits::host_allowed(host, port) {
        return next.run(request).await;
    }
    (StatusCode::MISDIRECTED_REQUEST, "the hub answers to localhost and to its IP addresses only").into_response()
}

fn bearer(headers: &HeaderMap) -> Option<&str> {
    headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(|v| v.strip_prefix("Bearer "))
}

/// `Ok` when the request carries the staff token.
fn authorise_staff(state: &HubState, headers: &HeaderMap, peer: SocketAddr) -> Result<(), Response> {
    if bearer(headers).is_some_and(|t| crate::auth::tokens_match(t, &state.token)) {
        return Ok(());
    }
    tracing::warn!(%peer, "hub: a request without the staff token refused");
    Err((StatusCode::UNAUTHORIZED, "the staff token is needed (Authorization: Bearer …, from the hub's link)")
        .into_response())
}

/// `Ok` when the request carries the staff token or, in LAN mode, a paired browser's token.
fn authorise(state: &HubState, headers: &HeaderMap, peer: SocketAddr) -> Result<(), Response> {
    let paired = |t: &str| state.pairing.as_ref().is_some_and(|p| p.is_paired(t));
    if bearer(headers).is_some_and(paired) {
        return Ok(());
    }
    authorise_staff(state, headers, peer).map_err(|_| {
        let why = if state.pairing.is_some() {
            "pair this browser first (the code is on the staff page opened with the hub's link)"
        } else {
            "the staff token is needed (Authorization: Bearer …, from the hub's link)"
        };
        (StatusCode::UNAUTHORIZED, why).into_response()
    })
}

/// `GET /fleet/pairing` (staff token only): the code other browsers pair with, in LAN mode.
async fn pairing_code(
    State(state): State<Arc<HubState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
) -> Response {
    if let Err(refused) = authorise_staff(&state, &headers, peer) {
        return refused;
    }
    let Some(pairing) = &state.pairing else {
        return (StatusCode::NOT_FOUND, "this hub needs no pairing (it is not in LAN mode)").into_response();
    };
    let (code, left) = pairing.current(std::time::Instant::now());
    let body = json!({ "code": code, "expires_in_s": left.as_secs(), "guessed": pairing.guessed() });
    ([(header::CACHE_CONTROL, "no-store")], axum::Json(body)).into_response()
}

/// `POST /pair` with `{"code": "123456"}` (JSON from the hub's own page only): a pairing token,
/// 403 for a wrong code, 429 with `Retry-After` while backing off (`serve --lan`'s rules).
async fn pair(
    State(state): State<Arc<HubState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
    body: axum::body::Bytes,
) -> Response {
    let Some(pairing) = &state.pairing else {
        return (StatusCode::NOT_FOUND, "this hub needs no pairing (it is not in LAN mode)").into_response();
    };
    let json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if !json || !crate::limits::origin_allowed(&headers) {
        return (StatusCode::BAD_REQUEST, "send {\"code\": \"…\"} as application/json from the hub's page")
            .into_response();
    }
    let code = serde_json::from_slice::<serde_json::Value>(&body)
        .ok()
        .and_then(|v| v.get("code").and_then(|c| c.as_str()).map(|c| c.chars().take(32).collect::<String>()))
        .unwrap_or_default();
    match pairing.pair(peer.ip(), &code, std::time::Instant::now()) {
        Ok(token) => {
            tracing::info!(%peer, "hub: a browser paired");
            axum::Json(json!({ "token": token })).into_response()
        }
        Err(crate::pairing::PairError::WrongCode) => {
            tracing::warn!(%peer, "hub: a wrong pairing code");
            (StatusCode::FORBIDDEN, "wrong or expired pairing code").into_response()
        }
        Err(crate::pairing::PairError::BackOff(wait)) => {
            let seconds = wait.as_secs().max(1).to_string();
            (
                StatusCode::TOO_MANY_REQUESTS,
                [(header::RETRY_AFTER, seconds.clone())],
                format!("too many wrong codes: wait {seconds} s"),
            )
                .into_response()
        }
    }
}

/// Who pressed E-STOP: the body's `{"user": …}` (at most 64 characters, no control
/// characters), or `api` for an empty body.
fn user_of(body: &[u8]) -> Result<String, Response> {
    if body.iter().all(u8::is_ascii_whitespace) {
        return Ok("api".into());
    }
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Body {
        user: String,
    }
    let bad = |why: &str| (StatusCode::BAD_REQUEST, why.to_owned()).into_response();
    let body: Body = serde_json::from_slice(body).map_err(|e| bad(&format!("the body is not {{\"user\": …}}: {e}")))?;
    let user = body.user.trim();
    if user.is_empty() || user.len() > pawlink_fleet::wire::MAX_WHO || user.chars().any(char::is_control) {
        return Err(bad("user: 1 to 64 characters, no control characters"));
    }
    Ok(user.to_owned())
}

/// `GET /fleet.json`: every dog heard of, by name, with `live` or `lost`, mode and state time.
async fn fleet(
    State(state): State<Arc<HubState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
) -> Response {
    if let Err(refused) = authorise(&state, &headers, peer) {
        return refused;
    }
    let body = json!({ "dogs": state.roster.dogs() });
    ([(header::CACHE_CONTROL, "no-store")], axum::Json(body)).into_response()
}

/// `POST /fleet/NAME/estop`: stop one dog; 200 with its answer, 504 if it did not answer.
async fn estop_one(
    State(state): State<Arc<HubState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    Path(name): Path<String>,
    headers: HeaderMap,
    body: axum::body::Bytes,
) -> Response {
    if let Err(refused) = authorise(&state, &headers, peer) {
        return refused;
    }
    let user = match user_of(&body) {
        Ok(user) => user,
        Err(refused) => return refused,
    };
    tracing::warn!(dog = %name, %user, "hub: E-STOP");
    match state.roster.estop(&name, &user).await {
        Ok(answer) => axum::Json(answer).into_response(),
        Err(failure) => (failure_status(&failure), failure.to_string()).into_response(),
    }
}

/// `POST /fleet/estop`: ALL-STOP; 200 when every dog confirmed, 504 when any did not, with
/// each dog's answer or failure.
async fn estop_all(
    State(state): State<Arc<HubState>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
    body: axum::body::Bytes,
) -> Response {
    if let Err(refused) = authorise(&state, &headers, peer) {
        return refused;
    }
    let user = match user_of(&body) {
        Ok(user) => user,
        Err(refused) => return refused,
    };
    tracing::warn!(%user, "hub: ALL-STOP");
    let answers = state.roster.estop_all(&user).await;
    let all_confirmed = answers.values().all(|a| a.as_ref().is_ok_and(|a| a.accepted));
    let answers: BTreeMap<_, _> = answers
        .into_iter()
        .map(|(dog, answer)| {
            let value = match answer {
                Ok(answer) => json!({ "answer": answer }),
                Err(failure) => json!({ "failure": failure.to_string() }),
            };
            (dog, value)
        })
        .collect();
    let status = if all_confirmed { StatusCode::OK } else { StatusCode::GATEWAY_TIMEOUT };
    (status, axum::Json(json!({ "answers": answers }))).into_response()
}

fn failure_status(failure: &EstopFailure) -> StatusCode {
    match failure {
        EstopFailure::BadName(_) => StatusCode::BAD_REQUEST,
        EstopFailure::NoAnswer(..) => StatusCode::GATEWAY_TIMEOUT,
        EstopFailure::Refused(..) | EstopFailure::Network(_) => StatusCode::BAD_GATEWAY,
    }
}
