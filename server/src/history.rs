//! The history page's data: the event log's rows as JSON (filtered) and as CSV, and the
//! sessions (server runs) it holds.

use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use crate::AppState;
use crate::event_log::{EventLog, Filter, to_csv};

/// Query parameters of `/history/events.*`.
#[derive(Debug, Default, Deserialize)]
pub struct Params {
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

/// Let the request read the history, or answer 401: always on loopback; in LAN mode only a
/// paired browser or the operator (the log says who did what). The token comes as
/// `Authorization: Bearer …` only, never in the request line (which ends up in logs and proxies).
fn authorise(app: &AppState, headers: &axum::http::HeaderMap) -> Result<(), Response> {
    let Some(pairing) = app.pairing.as_ref() else { return Ok(()) };
    let bearer =
        headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(|v| v.strip_prefix("Bearer "));
    let allowed = bearer
        .is_some_and(|t| pairing.is_paired(t) || app.tokens.admit(pawlink_protocol::Role::Operator, Some(t)).is_ok());
    if allowed {
        return Ok(());
    }
    app.refusal("history_unauthorized", None, None, "the history asked for without a pairing");
    Err((StatusCode::UNAUTHORIZED, "pair this browser first (the history is for the operator and paired supervisors)")
        .into_response())
}

/// The event log, or 404 when the server keeps none.
fn event_log(app: &AppState) -> Result<&EventLog, Response> {
    app.event_log.as_deref().ok_or_else(|| {
        (StatusCode::NOT_FOUND, "this server keeps no event log (started with --no-event-log)").into_response()
    })
}

/// A failure reading the log or a recording: 500 with the reason.
fn internal(e: impl std::fmt::Display) -> Response {
    (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response()
}

/// `GET /history/events.json?session=&category=&kind=&client=&since_ms=&until_ms=&limit=`:
/// rows, newest first.
pub async fn events_json(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    Query(params): Query<Params>,
) -> Result<Response, Response> {
    authorise(&app, &headers)?;
    let log = event_log(&app)?;
    let rows = log.query(params.filter()).await.map_err(internal)?;
    Ok(axum::Json(serde_json::json!({ "session": log.session(), "rows": rows })).into_response())
}

/// `GET /history/events.csv?…`: the same rows as a CSV download, oldest first.
pub async fn events_csv(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    Query(params): Query<Params>,
) -> Result<Response, Response> {
    authorise(&app, &headers)?;
    let rows = event_log(&app)?.query(params.filter()).await.map_err(internal)?;
    let disposition = "attachment; filename=\"pawlink-events.csv\"";
    Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8"), (header::CONTENT_DISPOSITION, disposition)], to_csv(&rows))
        .into_response())
}

/// `GET /history/sessions.json`: every server run in the log, newest first.
pub async fn sessions(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
) -> Result<Response, Response> {
    authorise(&app, &headers)?;
    let log = event_log(&app)?;
    let sessions = log.sessions().await.map_err(internal)?;
    Ok(axum::Json(serde_json::json!({ "current": log.session(), "sessions": sessions })).into_response())
}

/// `GET /history/recordings.json`: the recordings (MCAP), newest first.
pub async fn recordings(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
) -> Result<Response, Response> {
    authorise(&app, &headers)?;
    let Some(dir) = app.recordings.clone() else {
        return Err(
            (StatusCode::NOT_FOUND, "this server records nothing (started with --no-recordings)").into_response()
        );
    };
    let list = tokio::task::spawn_blocking(move || crate::recorder::list(&dir)).await.unwrap_or_default();
    Ok(axum::Json(serde_json::json!({ "recordings": list })).into_response())
}

/// The recording called `name`, if the name is a recording's and the file exists; else 404.
fn recording_path(app: &AppState, name: &str) -> Result<std::path::PathBuf, Response> {
    let not_found = || (StatusCode::NOT_FOUND, "no such recording").into_response();
    let dir = app.recordings.as_ref().ok_or_else(not_found)?;
    if !crate::recorder::valid_name(name) {
        app.refusal("bad_path", None, None, format!("recording {}", name.chars().take(100).collect::<String>()));
        return Err(not_found());
    }
    // A plain file only: a link placed in the folder is not followed.
    let path = dir.join(name);
    let plain = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file());
    plain.then_some(path).ok_or_else(not_found)
}

/// `GET /history/recordings/{name}`: the MCAP file, as a download.
pub async fn recording(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    axum::extract::Path(name): axum::extract::Path<String>,
) -> Result<Response, Response> {
    authorise(&app, &headers)?;
    let path = recording_path(&app, &name)?;
    let bytes = tokio::fs::read(&path).await.map_err(internal)?;
    let disposition = format!("attachment; filename=\"{name}\"");
    Ok((
        [(header::CONTENT_TYPE, "application/octet-stream".to_owned()), (header::CONTENT_DISPOSITION, disposition)],
        bytes,
    )
        .into_response())
}

/// `GET /history/recordings/{name}/states.jsonl`: its state messages as JSON lines, for the
/// 3D viewer's replay.
pub async fn recording_states(
    State(app): State<std::sync::Arc<AppState>>,
    headers: axum::http::HeaderMap,
    axum::extract::Path(name): axum::extract::Path<String>,
) -> Result<Response, Response> {
    authorise(&app, &headers)?;
    let path = recording_path(&app, &name)?;
    let read =
        tokio::task::spawn_blocking(move || crate::recorder::states_as_json_lines(&path)).await.map_err(internal)?;
    let lines = read.map_err(|e| (StatusCode::UNPROCESSABLE_ENTITY, e.to_string()).into_response())?;
    Ok(([(header::CONTENT_TYPE, "application/x-ndjson")], lines).into_response())
}
