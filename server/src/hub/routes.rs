//! The hub's HTTP routes: the staff page, and the fleet as JSON with the same E-STOPs the page
//! uses. Every fleet route wants the staff token as `Authorization: Bearer …` (never in the
//! URL); a page from another origin cannot send that header without a CORS grant, which the hub
//! never gives.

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

/// The longest request body the hub reads (an E-STOP's `{"user": …}`), bytes.
const MAX_BODY: usize = 1024;

/// The hub's router.
pub fn router(state: Arc<HubState>) -> Router {
    Router::new()
        .route("/", get(|| async { page("text/html; charset=utf-8", PAGE) }))
        .route("/hub.js", get(|| async { page("text/javascript; charset=utf-8", SCRIPT) }))
        .route("/fleet.json", get(fleet))
        .route("/fleet/estop", post(estop_all))
        .route("/fleet/{name}/estop", post(estop_one))
        .layer(axum::extract::DefaultBodyLimit::max(MAX_BODY))
        .layer(axum::middleware::from_fn(check_host))
        .with_state(state)
}

fn page(content_type: &'static str, body: &'static [u8]) -> Response {
    ([(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "no-cache")], body).into_response()
}

/// Refuse (421) a request whose `Host` is not this machine's loopback name (DNS rebinding).
async fn check_host(request: axum::extract::Request, next: axum::middleware::Next) -> Response {
    let host = request.headers().get(header::HOST).and_then(|h| h.to_str().ok()).unwrap_or("");
    let name = host.rsplit_once(':').map_or(host, |(name, _)| name);
    if matches!(name, "localhost" | "[::1]") || name.parse::<std::net::Ipv4Addr>().is_ok_and(|ip| ip.is_loopback()) {
        return next.run(request).await;
    }
    (StatusCode::MISDIRECTED_REQUEST, "the hub answers to localhost and loopback addresses only").into_response()
}

/// `Ok` when the request carries the staff token.
fn authorise(state: &HubState, headers: &HeaderMap, peer: SocketAddr) -> Result<(), Response> {
    let bearer =
        headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(|v| v.strip_prefix("Bearer "));
    if bearer.is_some_and(|t| crate::auth::tokens_match(t, &state.token)) {
        return Ok(());
    }
    tracing::warn!(%peer, "hub: a request without the staff token refused");
    Err((StatusCode::UNAUTHORIZED, "the staff token is needed (Authorization: Bearer …, from the hub's link)")
        .into_response())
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
