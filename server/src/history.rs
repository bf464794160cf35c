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

fn no_log() -> Response {
    (StatusCode::NOT_FOUND, "this server keeps no event log (started with --no-event-log)").into_response()
}

/// `GET /history/events.json?session=&category=&kind=&client=&since_ms=&until_ms=&limit=`:
/// rows, newest first.
pub async fn events_json(State(app): State<std::sync::Arc<AppState>>, Query(params): Query<Params>) -> Response {
    let Some(log) = app.event_log.as_ref() else { return no_log() };
    match log.query(params.filter()).await {
        Ok(rows) => axum::Json(serde_json::json!({ "session": log.session(), "rows": rows })).into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}

/// `GET /history/events.csv?…`: the same rows as a CSV download, oldest first.
pub async fn events_csv(State(app): State<std::sync::Arc<AppState>>, Query(params): Query<Params>) -> Response {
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
pub async fn sessions(State(app): State<std::sync::Arc<AppState>>) -> Response {
    let Some(log) = app.event_log.as_ref() else { return no_log() };
    match log.sessions().await {
        Ok(sessions) => {
            axum::Json(serde_json::json!({ "current": log.session(), "sessions": sessions })).into_response()
        }
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e).into_response(),
    }
}
