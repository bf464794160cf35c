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
