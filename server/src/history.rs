//! The history page's data: the event log's rows as JSON (filtered) and as CSV, and the
//! sessions (server runs) it holds.

use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use crate::AppState;
use crate::event_log::{Filter, to_csv};

/// Query parameters of `/history/events.*`.
#[derive(Debug, Default, Deserialize)]
pub struct Params {
    /// In LAN mode: a pairing token or the operator token (for the CSV link, which cannot carry
    /// a header; the page's own requests send `Authorization: Bearer …`).
    token: Option<String>,
    session: Option<i64>,
    category: Option<String>,
    kind: Option<String>,
    client: Option<i64>,
    since_ms: Option<i64>,
    until_ms: Option<i64>,
    limit: Option<usize>,
}

impl Params {
    fn filter(self) -> Filter {
        let text = |v: Option<String>| v.filter(|s| !s.is_empty() && s.len() <= 64);
        Filter {
            session: self.session,
            category: text(self.category),
            kind: text(self.kind),
            client: self.client,
            since_ms: self.since_ms,
            until_ms: self.until_ms,
            limit: self.limit,
        }
    }
}

/// Whether the request may read the log: always on loopback; in LAN mode only a paired browser
/// or the operator (the log says who did what).
fn allowed(app: &AppState, headers: &axum::http::HeaderMap, query_token: Option<&str>) -> bool {
    let Some(pairing) = app.pairing.as_ref() else { return true };
    let bearer =
        headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(|v| v.strip_prefix("Bearer "));
    bearer
        .or(query_token)
        .is_some_and(|t| pairing.is_paired(t) || app.tokens.admit(pawlink_protocol::Role::Operator, Some(t)).is_ok())
}

fn refused(app: &AppState) -> Response {
    app.refusal("history_unauthorized", None, None, "the history asked for without a pairing");
    (StatusCode::UNAUTHORIZED, "pair this browser first (the history is for the operator and paired supervisors)")
        .into_response()
}

fn no_log() -> Response {
    (StatusCode::NOT_FOUND, "this server keeps no event log (started with --no-event-log)").into_response()
}

/// `GET /history/events.json?session=&category=&kind=&client=&since_ms=&until_ms=&limit=`:
/// rows, newest first.
pub async fn events_json(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    Query(params): Query<Params>,
) -> Response {
    if !allowed(&app, &headers, params.token.as_deref()) {
        return refused(&app);
    }
    let Some(log) = app.event_log.as_ref() else { return no_log() };
    match log.query(params.filter()).await {
        Ok(rows) => axum::Json(serde_json::json!({ "session": log.session(), "rows": rows })).into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}

/// `GET /history/events.csv?…`: the same rows as a CSV download, oldest first.
pub async fn events_csv(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    Query(params): Query<Params>,
) -> Response {
    if !allowed(&app, &headers, params.token.as_deref()) {
        return refused(&app);
    }
    let Some(log) = app.event_log.as_ref() else { return no_log() };
    match log.query(params.filter()).await {
        Ok(rows) => (
            [
                (header::CONTENT_TYPE, "text/csv; charset=utf-8"),
                (header::CONTENT_DISPOSITION, "attachment; filename=\"pawlink-events.csv\""),
            ],
            to_csv(&rows),
        )
            .into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}

/// `GET /history/sessions.json`: every server run in the log, newest first.
pub async fn sessions(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    Query(params): Query<Params>,
) -> Response {
    if !allowed(&app, &headers, params.token.as_deref()) {
        return refused(&app);
    }
    let Some(log) = app.event_log.as_ref() else { return no_log() };
    match log.sessions().await {
        Ok(sessions) => {
            axum::Json(serde_json::json!({ "current": log.session(), "sessions": sessions })).into_response()
        }
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}

/// `GET /history/recordings.json`: the recordings (MCAP), newest first.
pub async fn recordings(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    Query(params): Query<Params>,
) -> Response {
    if !allowed(&app, &headers, params.token.as_deref()) {
        return refused(&app);
    }
    let Some(dir) = app.recordings.clone() else {
        return (StatusCode::NOT_FOUND, "this server records nothing (started with --no-recordings)").into_response();
    };
    let list = tokio::task::spawn_blocking(move || crate::recorder::list(&dir)).await.unwrap_or_default();
    axum::Json(serde_json::json!({ "recordings": list })).into_response()
}

/// The recording called `name`, if the name is a recording's and the file exists.
fn recording_path(app: &AppState, name: &str) -> Option<std::path::PathBuf> {
    let dir = app.recordings.as_ref()?;
    if !crate::recorder::valid_name(name) {
        app.refusal("bad_path", None, None, format!("recording {}", name.chars().take(100).collect::<String>()));
        return None;
    }
    Some(dir.join(name)).filter(|p| p.is_file())
}

/// `GET /history/recordings/{name}`: the MCAP file, as a download.
pub async fn recording(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    axum::extract::Path(name): axum::extract::Path<String>,
    Query(params): Query<Params>,
) -> Response {
    if !allowed(&app, &headers, params.token.as_deref()) {
        return refused(&app);
    }
    let Some(path) = recording_path(&app, &name) else {
        return (StatusCode::NOT_FOUND, "no such recording").into_response();
    };
    match tokio::fs::read(&path).await {
        Ok(bytes) => (
            [
                (header::CONTENT_TYPE, "application/octet-stream".to_owned()),
                (header::CONTENT_DISPOSITION, format!("attachment; filename=\"{name}\"")),
            ],
            bytes,
        )
            .into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    }
}

/// `GET /history/recordings/{name}/states.jsonl`: its state messages as JSON lines, for the
/// 3D viewer's replay.
pub async fn recording_states(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    axum::extract::Path(name): axum::extract::Path<String>,
    Query(params): Query<Params>,
) -> Response {
    if !allowed(&app, &headers, params.token.as_deref()) {
        return refused(&app);
    }
    let Some(path) = recording_path(&app, &name) else {
        return (StatusCode::NOT_FOUND, "no such recording").into_response();
    };
    match tokio::task::spawn_blocking(move || crate::recorder::states_as_json_lines(&path)).await {
        Ok(Ok(lines)) => ([(header::CONTENT_TYPE, "application/x-ndjson")], lines).into_response(),
        Ok(Err(e)) => (StatusCode::UNPROCESSABLE_ENTITY, e.to_string()).into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    }
}
