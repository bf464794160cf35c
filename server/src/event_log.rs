//! The event log: every server run (a session), client connections, commands with their source
//! (button, key, or gesture with the recognised gesture and its latency) and the arbiter's
//! answer, motions, faults, and refused requests — in SQLite (bundled, WAL), written by one
//! thread that owns the database.
//!
//! A command's row is committed before its ack is sent, so everything a client was told
//! survives a crash of the server (kill -9): WAL with `synchronous = NORMAL` loses nothing a
//! process crash can take; only a power cut can take the last transactions.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::{SystemTime, UNIX_EPOCH};

use pawlink_protocol::CommandSource;
use rusqlite::{Connection, params, params_from_iter};
use serde::Serialize;
use tokio::sync::oneshot;

/// What kind of entry a row is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// A client connected or disconnected.
    Client,
    /// A command and the arbiter's answer.
    Command,
    /// Something the robot or the arbiter did (motion started or finished, fault, E-stop …).
    Event,
    /// A request that was refused: bad token, foreign origin, oversize frame, flood, bad path.
    Refusal,
}

impl Category {
    /// The name stored and filtered on.
    pub fn name(self) -> &'static str {
        match self {
            Category::Client => "client",
            Category::Command => "command",
            Category::Event => "event",
            Category::Refusal => "refusal",
        }
    }
}

/// One entry to write.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Entry {
    /// Robot time, s, where known.
    pub robot_t: Option<f64>,
    /// Command name, event kind, refusal kind, `connected` / `disconnected`.
    pub kind: String,
    /// The client concerned.
    pub client: Option<u64>,
    /// Its role.
    pub role: Option<String>,
    /// Its address.
    pub peer: Option<String>,
    /// Where a command came from.
    pub source: Option<CommandSource>,
    /// `accepted` / `rejected` for a command.
    pub status: Option<String>,
    /// For people: a reason, a motion, a fault.
    pub detail: Option<String>,
}

/// A row read back.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Row id (increasing).
    pub id: i64,
    /// The server run it belongs to.
    pub session: i64,
    /// Wall time, ms since 1970 (UTC).
    pub at_ms: i64,
    /// Robot time, s.
    pub robot_t: Option<f64>,
    /// `client`, `command`, `event` or `refusal`.
    pub category: String,
    /// See [`Entry::kind`].
    pub kind: String,
    /// The client.
    pub client: Option<i64>,
    /// Its role.
    pub role: Option<String>,
    /// Its address.
    pub peer: Option<String>,
    /// `button`, `key` or `gesture`.
    pub source: Option<String>,
    /// The recognised gesture.
    pub gesture: Option<String>,
    /// Camera frame → command, ms.
    pub latency_ms: Option<f64>,
    /// `accepted` / `rejected`.
    pub status: Option<String>,
    /// Detail.
    pub detail: Option<String>,
}

/// Which rows to read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Filter {
    /// One server run.
    pub session: Option<i64>,
    /// One category.
    pub category: Option<String>,
    /// One kind.
    pub kind: Option<String>,
    /// One client.
    pub client: Option<i64>,
    /// Rows at or after, ms since 1970.
    pub since_ms: Option<i64>,
    /// Rows before, ms since 1970.
    pub until_ms: Option<i64>,
    /// At most this many (newest first), capped at [`MAX_ROWS`].
    pub limit: Option<usize>,
}

/// The most rows one query returns.
pub const MAX_ROWS: usize = 10_000;

/// A server run as the log knows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Session {
    /// Id.
    pub id: i64,
    /// Start, ms since 1970.
    pub started_ms: i64,
    /// The robot backend (`sim`, `go1`).
    pub robot: String,
    /// Rows in it.
    pub rows: i64,
}

enum Job {
    Write(Category, Entry, i64, Option<oneshot::Sender<Result<(), String>>>),
    Query(Filter, oneshot::Sender<Result<Vec<Row>, String>>),
    Sessions(oneshot::Sender<Result<Vec<Session>, String>>),
}

/// Why the log cannot be opened.
#[derive(Debug, thiserror::Error)]
#[error("event log {path}: {reason}")]
pub struct LogError {
    path: PathBuf,
    reason: String,
}

/// The handle every task writes through (cheap to share: a channel).
pub struct EventLog {
    jobs: Mutex<Sender<Job>>,
    session: i64,
    path: PathBuf,
    refusals: Mutex<BTreeMap<String, u64>>,
    /// Why the last write failed (a full disk, the size ceiling); `None` once one succeeds.
    failure: Arc<Mutex<Option<String>>>,
}

fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64)
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY,
    started_ms INTEGER NOT NULL,
    robot TEXT NOT NULL,
    version TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY,
    session INTEGER NOT NULL REFERENCES sessions(id),
    at_ms INTEGER NOT NULL,
    robot_t REAL,
    category TEXT NOT NULL,
    kind TEXT NOT NULL,
    client INTEGER,
    role TEXT,
    peer TEXT,
    source TEXT,
    gesture TEXT,
    latency_ms REAL,
    status TEXT,
    detail TEXT
);
CREATE INDEX IF NOT EXISTS events_by_session ON events(session, id);
";

impl EventLog {
    /// Open (creating if needed) the log at `path` and start a session for `robot`.
    pub fn open(path: &Path, robot: &str) -> Result<EventLog, LogError> {
        EventLog::open_within(path, robot, None)
    }

    /// [`EventLog::open`], the database growing to at most `max_bytes` (rounded down to whole
    /// pages): past it every write fails as on a full disk.
    pub fn open_within(path: &Path, robot: &str, max_bytes: Option<u64>) -> Result<EventLog, LogError> {
        let fail = |reason: String| LogError { path: path.to_owned(), reason };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
        }
        let db = Connection::open(path).map_err(|e| fail(e.to_string()))?;
        db.pragma_update(None, "journal_mode", "WAL").map_err(|e| fail(e.to_string()))?;
        db.pragma_update(None, "synchronous", "NORMAL").map_err(|e| fail(e.to_string()))?;
        db.busy_timeout(std::time::Duration::from_secs(2)).map_err(|e| fail(e.to_string()))?;
        db.execute_batch(SCHEMA).map_err(|e| fail(e.to_string()))?;
        db.execute(
            "INSERT INTO sessions (started_ms, robot, version) VALUES (?1, ?2, ?3)",
            params![now_ms(), robot, env!("CARGO_PKG_VERSION")],
        )
        .map_err(|e| fail(e.to_string()))?;
        let session = db.last_insert_rowid();
        if let Some(max) = max_bytes {
            let page: i64 = db.pragma_query_value(None, "page_size", |r| r.get(0)).map_err(|e| fail(e.to_string()))?;
            let pages = i64::try_from(max).unwrap_or(i64::MAX) / page.max(1);
            db.pragma_update(None, "max_page_count", pages.max(1)).map_err(|e| fail(e.to_string()))?;
        }
        let (jobs, queue) = channel();
        let failure = Arc::new(Mutex::new(None));
        let failing = failure.clone();
        std::thread::Builder::new()
            .name("event-log".into())
            .spawn(move || writer(db, session, queue, &failing))
            .map_err(|e| fail(e.to_string()))?;
        Ok(EventLog { jobs: Mutex::new(jobs), session, path: path.to_owned(), refusals: Mutex::default(), failure })
    }

    /// This run's session id.
    pub fn session(&self) -> i64 {
        self.session
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn submit(&self, job: Job) {
        // The writer only stops when the process does.
        let _ = self.jobs.lock().unwrap_or_else(|e| e.into_inner()).send(job);
    }

    /// Write `entry` without waiting.
    pub fn write(&self, category: Category, entry: Entry) {
        self.submit(Job::Write(category, entry, now_ms(), None));
    }

    /// Write `entry` and wait until it is committed; `Err` with the reason when it could not be.
    pub async fn commit(&self, category: Category, entry: Entry) -> Result<(), String> {
        let (done, committed) = oneshot::channel();
        self.submit(Job::Write(category, entry, now_ms(), Some(done)));
        committed.await.map_err(|_| "the event log stopped".to_owned())?
    }

    /// Why the log cannot be written now (its last write failed), if so.
    pub fn failure(&self) -> Option<String> {
        self.failure.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Count a refused request without writing a row (a flood's later messages).
    pub fn count_refusal(&self, kind: &str) {
        *self.refusals.lock().unwrap_or_else(|e| e.into_inner()).entry(kind.to_owned()).or_default() += 1;
    }

    /// Record a refused request: counted by kind (see [`EventLog::refusal_counts`]) and written.
    pub fn refusal(&self, kind: &str, client: Option<u64>, peer: Option<String>, detail: String) {
        self.count_refusal(kind);
        let entry = Entry { kind: kind.to_owned(), client, peer, detail: Some(detail), ..Entry::default() };
        self.write(Category::Refusal, entry);
    }

    /// Refused requests of this run, by kind.
    pub fn refusal_counts(&self) -> BTreeMap<String, u64> {
        self.refusals.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Rows matching `filter`, newest first.
    pub async fn query(&self, filter: Filter) -> Result<Vec<Row>, String> {
        let (reply, answer) = oneshot::channel();
        self.submit(Job::Query(filter, reply));
        answer.await.map_err(|_| "the event log stopped".to_owned())?
    }

    /// Every session, newest first.
    pub async fn sessions(&self) -> Result<Vec<Session>, String> {
        let (reply, answer) = oneshot::channel();
        self.submit(Job::Sessions(reply));
        answer.await.map_err(|_| "the event log stopped".to_owned())?
    }
}

fn source_kind(source: &CommandSource) -> &'static str {
    match source.kind {
        pawlink_protocol::SourceKind::Button => "button",
        pawlink_protocol::SourceKind::Key => "key",
        pawlink_protocol::SourceKind::Gesture => "gesture",
    }
}

fn insert(db: &Connection, session: i64, category: Category, entry: &Entry, at_ms: i64) -> rusqlite::Result<usize> {
    db.execute(
        "INSERT INTO events (session, at_ms, robot_t, category, kind, client, role, peer, source, gesture, latency_ms, status, detail)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
        params![
            session,
            at_ms,
            entry.robot_t,
            category.name(),
            entry.kind,
            entry.client.map(|c| c as i64),
            entry.role,
            entry.peer,
            entry.source.as_ref().map(source_kind),
            entry.source.as_ref().and_then(|s| s.gesture.clone()),
            entry.source.as_ref().and_then(|s| s.latency_ms),
            entry.status,
            entry.detail,
        ],
    )
}

fn select(db: &Connection, filter: &Filter) -> rusqlite::Result<Vec<Row>> {
    let mut sql = String::from(
        "SELECT id, session, at_ms, robot_t, category, kind, client, role, peer, source, gesture, latency_ms, status, detail FROM events WHERE 1 = 1",
    );
    let mut values: Vec<rusqlite::types::Value> = Vec::new();
    let mut clause = |condition: &str, value: rusqlite::types::Value| {
        values.push(value);
        sql.push_str(&format!(" AND {condition} ?{}", values.len()));
    };
    if let Some(v) = filter.session {
        clause("session =", v.into());
    }
    if let Some(v) = &filter.category {
        clause("category =", v.clone().into());
    }
    if let Some(v) = &filter.kind {
        clause("kind =", v.clone().into());
    }
    if let Some(v) = filter.client {
        clause("client =", v.into());
    }
    if let Some(v) = filter.since_ms {
        clause("at_ms >=", v.into());
    }
    if let Some(v) = filter.until_ms {
        clause("at_ms <", v.into());
    }
    let limit = filter.limit.unwrap_or(MAX_ROWS).min(MAX_ROWS);
    sql.push_str(&format!(" ORDER BY id DESC LIMIT {limit}"));
    let mut statement = db.prepare(&sql)?;
    let rows = statement.query_map(params_from_iter(values), |r| {
        Ok(Row {
            id: r.get(0)?,
            session: r.get(1)?,
            at_ms: r.get(2)?,
            robot_t: r.get(3)?,
            category: r.get(4)?,
            kind: r.get(5)?,
            client: r.get(6)?,
            role: r.get(7)?,
            peer: r.get(8)?,
            source: r.get(9)?,
            gesture: r.get(10)?,
            latency_ms: r.get(11)?,
            status: r.get(12)?,
            detail: r.get(13)?,
        })
    })?;
    rows.collect()
}

fn sessions(db: &Connection) -> rusqlite::Result<Vec<Session>> {
    let mut statement = db.prepare(
        "SELECT s.id, s.started_ms, s.robot, (SELECT COUNT(*) FROM events e WHERE e.session = s.id) FROM sessions s ORDER BY s.id DESC",
    )?;
    let rows = statement
        .query_map([], |r| Ok(Session { id: r.get(0)?, started_ms: r.get(1)?, robot: r.get(2)?, rows: r.get(3)? }))?;
    rows.collect()
}

/// The writer thread: one job at a time, each write its own transaction; `failure` says why
/// the last write failed, until one succeeds.
fn writer(db: Connection, session: i64, queue: Receiver<Job>, failure: &Mutex<Option<String>>) {
    for job in queue {
        match job {
            Job::Write(category, entry, at_ms, done) => {
                let written = insert(&db, session, category, &entry, at_ms).map(drop).map_err(|e| e.to_string());
                let mut failed = failure.lock().unwrap_or_else(|e| e.into_inner());
                match &written {
                    Err(e) if failed.is_none() => tracing::error!("event log: cannot write: {e}"),
                    Ok(()) if failed.is_some() => tracing::info!("event log: writing again"),
                    _ => {}
                }
                *failed = written.as_ref().err().cloned();
                drop(failed);
                if let Some(done) = done {
                    let _ = done.send(written);
                }
            }
            Job::Query(filter, reply) => {
                let _ = reply.send(select(&db, &filter).map_err(|e| e.to_string()));
            }
            Job::Sessions(reply) => {
                let _ = reply.send(sessions(&db).map_err(|e| e.to_string()));
            }
        }
    }
}

/// The CSV export's columns.
const CSV_HEADER: [&str; 14] = [
    "id",
    "session",
    "time_utc",
    "robot_t",
    "category",
    "kind",
    "client",
    "role",
    "peer",
    "source",
    "gesture",
    "latency_ms",
    "status",
    "detail",
];

/// A text cell that a spreadsheet would read as a formula (`=`, `+`, `-`, `@`, tab, carriage
/// return first) gets a leading `'`: details can carry what a client sent (an Origin header),
/// and a caregiver opens the export in a spreadsheet.
fn defuse(value: String) -> String {
    if value.starts_with(['=', '+', '-', '@', '\t', '\r']) { format!("'{value}") } else { value }
}

/// Rows as CSV (RFC 4180 quoting, by the `csv` crate), oldest first, with ISO times.
pub fn to_csv(rows: &[Row]) -> String {
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(CSV_HEADER).expect("writing to memory");
    for r in rows.iter().rev() {
        let time = chrono_like_iso(r.at_ms);
        let cells = [
            Some(r.id.to_string()),
            Some(r.session.to_string()),
            Some(time),
            r.robot_t.map(|t| format!("{t:.3}")),
            Some(r.category.clone()),
            Some(r.kind.clone()),
            r.client.map(|c| c.to_string()),
            r.role.clone(),
            r.peer.clone().map(defuse),
            r.source.clone(),
            r.gesture.clone(),
            r.latency_ms.map(|l| format!("{l:.1}")),
            r.status.clone(),
            r.detail.clone().map(defuse),
        ];
        out.write_record(cells.map(Option::unwrap_or_default)).expect("writing to memory");
    }
    String::from_utf8(out.into_inner().expect("writing to memory")).expect("the cells are UTF-8")
}

/// `YYYY-MM-DDTHH:MM:SS.mmmZ` for ms since 1970 (UTC, proleptic Gregorian).
fn chrono_like_iso(at_ms: i64) -> String {
    let (days, ms) = (at_ms.div_euclid(86_400_000), at_ms.rem_euclid(86_400_000));
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    let (h, m, s, milli) = (ms / 3_600_000, ms / 60_000 % 60, ms / 1000 % 60, ms % 1000);
    format!("{year:04}-{month:02}-{day:02}T{h:02}:{m:02}:{s:02}.{milli:03}Z")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_times_are_utc_calendar_dates() {
        assert_eq!(chrono_like_iso(0), "1970-01-01T00:00:00.000Z");
        assert_eq!(chrono_like_iso(951_782_400_123), "2000-02-29T00:00:00.123Z");
        assert_eq!(chrono_like_iso(1_797_206_400_000), "2026-12-14T00:00:00.000Z");
    }

    #[test]
    fn csv_quotes_what_needs_quoting() {
        let row = Row {
            id: 1,
            session: 1,
            at_ms: 0,
            robot_t: Some(1.5),
            category: "command".into(),
            kind: "STAND".into(),
            client: Some(3),
            role: Some("operator".into()),
            peer: None,
            source: Some("gesture".into()),
            gesture: Some("NOD".into()),
            latency_ms: Some(42.25),
            status: Some("rejected".into()),
            detail: Some("battery \"low\", sit".into()),
        };
        let csv = to_csv(std::slice::from_ref(&row));
        assert!(csv.starts_with("id,session,time_utc,"), "{csv}");
        assert_eq!(
            csv.lines().nth(1).unwrap(),
            r#"1,1,1970-01-01T00:00:00.000Z,1.500,command,STAND,3,operator,,gesture,NOD,42.2,rejected,"battery ""low"", sit""#
        );
        let hostile = Row { detail: Some("=HYPERLINK(\"x\")".into()), peer: Some("+1".into()), ..row };
        let line = to_csv(&[hostile]).lines().nth(1).unwrap().to_owned();
        assert!(line.ends_with(r#","'=HYPERLINK(""x"")""#) && line.contains(",'+1,"), "formulas are defused: {line}");
    }
}
