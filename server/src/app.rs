//! Wiring: the control actor over the backend it is given, the HTTP routes, and the listener.

use std::net::SocketAddr;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Instant, SystemTime};

use axum::Router;
use axum::http::{HeaderValue, header};
use axum::routing::get;
use tokio::task::JoinHandle;

use crate::arbiter::{Arbiter, ArbiterConfig};
use crate::auth::{Tokens, generate_token};
use crate::control::{self, ControlHandle};
use crate::limits::{DETAIL_BYTES, clip};

pub use crate::tls::TlsInfo;

/// Everything `pawlink serve` can be told.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// Address to listen on.
    pub bind: SocketAddr,
    /// Operator token; generated when `None`.
    pub operator_token: Option<String>,
    /// Arbiter limits.
    pub arbiter: ArbiterConfig,
    /// A robot description (URDF and meshes) for the 3D viewer; `None`: the built-in model.
    pub robot_description: Option<std::path::PathBuf>,
    /// The SQLite event log's file; `None`: no log.
    pub event_log: Option<std::path::PathBuf>,
    /// The most the event log may grow to, bytes (`None`: the disk is the limit). Past it, as on a
    /// full disk, motion commands are refused and only STOP and E-STOP are carried out.
    pub event_log_max_bytes: Option<u64>,
    /// LAN mode: HTTPS with a kept self-signed certificate, and pairing for every viewer.
    pub lan: Option<LanConfig>,
    /// The folder each run's recording (MCAP) goes to; `None`: no recording.
    pub recordings: Option<std::path::PathBuf>,
    /// How much of that folder the recordings may take.
    pub recordings_keep: crate::retention::Budget,
    /// The most one run's recording may grow to, bytes (`None`: the disk is the limit). Past
    /// it the recording stops, as on a full disk, and the pages are told.
    pub recording_max_bytes: Option<u64>,
    /// Where to serve Foxglove and Lichtblick (loopback only); `None`: not served.
    pub foxglove: Option<SocketAddr>,
    /// Browser origins admitted to the Foxglove server (a client without an Origin always is).
    pub foxglove_origins: Vec<String>,
    /// Join a fleet over Zenoh (`--fleet NAME`): see [`crate::fleet_member`].
    pub fleet: Option<crate::fleet_member::FleetConfig>,
}

/// Settings of LAN mode.
#[derive(Debug, Clone)]
pub struct LanConfig {
    /// Where the certificate and key are kept (made on the first run).
    pub tls_dir: std::path::PathBuf,
}

impl Default for ServerConfig {
    fn default() -> Self {
        ServerConfig {
            bind: SocketAddr::from(([127, 0, 0, 1], 8080)),
            operator_token: None,
            arbiter: ArbiterConfig::default(),
            robot_description: None,
            event_log: None,
            event_log_max_bytes: None,
            lan: None,
            recordings: None,
            recordings_keep: crate::retention::Budget::default(),
            recording_max_bytes: None,
            foxglove: None,
            foxglove_origins: vec![crate::foxglove::FOXGLOVE_WEB_ORIGIN.to_owned()],
            fleet: None,
        }
    }
}

/// State shared by every request handler.
pub struct AppState {
    /// The control actor.
    pub control: ControlHandle,
    /// Accepted tokens.
    pub tokens: Tokens,
    /// Name of the robot backend.
    pub robot_name: String,
    /// Walk timeout, s (announced in `welcome`).
    pub walk_timeout: f64,
    /// The folder of generated assets served under `/assets/`, when there is one.
    pub static_dir: Option<std::path::PathBuf>,
    /// The social gestures the robot can perform, by name.
    pub gestures: Vec<String>,
    /// The robot description the viewer draws, when one was given (else the built-in model).
    pub robot_description: Option<crate::robot_files::RobotDescription>,
    /// The event log, when the server keeps one.
    pub event_log: Option<std::sync::Arc<crate::event_log::EventLog>>,
    /// LAN mode's pairing (every viewer must pair); `None` on loopback.
    pub pairing: Option<crate::pairing::Pairing>,
    /// The recordings folder, when runs are recorded.
    pub recordings: Option<std::path::PathBuf>,
    /// The open connections and their caps.
    pub connections: std::sync::Arc<crate::connections::Connections>,
    next_client: AtomicU64,
    refusal_rows: Mutex<crate::limits::RefusalRows>,
}

impl AppState {
    /// Log `entry` (no wait), when the server keeps a log.
    pub fn log(&self, category: crate::event_log::Category, entry: crate::event_log::Entry) {
        if let Some(log) = &self.event_log {
            log.write(category, entry);
        }
    }

    /// Count a refused request and log it with its detail cut to [`DETAIL_BYTES`], unless its
    /// address (or everyone) has written too many such rows lately: then it is only counted.
    pub fn refusal(&self, kind: &str, client: Option<u64>, peer: Option<SocketAddr>, detail: impl Into<String>) {
        let Some(log) = &self.event_log else { return };
        let written =
            self.refusal_rows.lock().unwrap_or_else(|e| e.into_inner()).allow(peer.map(|p| p.ip()), Instant::now());
        if written {
            let detail = clip(&detail.into(), DETAIL_BYTES).into_owned();
            log.refusal(kind, client, peer.map(|p| p.to_string()), detail);
        } else {
            log.count_refusal(kind);
        }
    }

    /// A fresh connection id.
    pub fn next_client_id(&self) -> u64 {
        self.next_client.fetch_add(1, Ordering::Relaxed) + 1
    }
}

/// A server that is listening.
pub struct RunningServer {
    /// The bound address (useful with port 0).
    pub addr: SocketAddr,
    /// The tokens it accepts.
    pub tokens: Tokens,
    /// In LAN mode, what identifies its certificate.
    pub tls: Option<TlsInfo>,
    /// Where the Foxglove server listens, when it was asked for.
    pub foxglove: Option<SocketAddr>,
    task: JoinHandle<()>,
    foxglove_task: Option<JoinHandle<()>>,
    fleet_task: Option<JoinHandle<()>>,
    recorder: Option<std::thread::JoinHandle<()>>,
    /// The robot backend's worker: dropping it stops the backend.
    _worker: pawlink_robot::Worker,
}

impl RunningServer {
    fn scheme(&self) -> &'static str {
        if self.tls.is_some() { "https" } else { "http" }
    }

    /// The link that opens the operator page with control.
    pub fn operator_link(&self) -> String {
        format!("{}://{}/#token={}", self.scheme(), self.addr, self.tokens.operator)
    }

    /// The link that opens the viewer page (in LAN mode a viewer then pairs).
    pub fn viewer_link(&self) -> String {
        match &self.tokens.viewer {
            None => format!("{}://{}/", self.scheme(), self.addr),
            Some(token) => format!("{}://{}/#viewer={token}", self.scheme(), self.addr),
        }
    }

    /// The recorder's thread: join it after the runtime has stopped, so that the recording is
    /// finished (summary and footer) before the process exits.
    pub fn take_recorder(&mut self) -> Option<std::thread::JoinHandle<()>> {
        self.recorder.take()
    }

    /// Serve until the listener fails.
    pub async fn wait(mut self) {
        let _ = (&mut self.task).await;
    }
}

impl Drop for RunningServer {
    fn drop(&mut self) {
        self.task.abort();
        for task in [&self.foxglove_task, &self.fleet_task].into_iter().flatten() {
            task.abort();
        }
    }
}

/// Starting the server failed.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The robot description folder cannot be used.
    #[error(transparent)]
    RobotDescription(#[from] crate::robot_files::DescriptionError),
    /// The event log cannot be opened.
    #[error(transparent)]
    EventLog(#[from] crate::event_log::LogError),
    /// The operator token given is too weak to guard the robot.
    #[error("{0}")]
    WeakToken(String),
    /// The LAN mode's certificate cannot be made or read.
    #[error(transparent)]
    Certificate(#[from] crate::tls::TlsError),
    /// The recording cannot be started.
    #[error(transparent)]
    Recording(#[from] crate::recorder::RecordingError),
    /// The Foxglove server cannot start.
    #[error(transparent)]
    Foxglove(#[from] crate::foxglove::FoxgloveError),
    /// The fleet network cannot be joined.
    #[error("the fleet: {0}")]
    Fleet(#[from] pawlink_fleet::NetworkError),
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
}

async fn healthz(
    axum::extract::State(app): axum::extract::State<std::sync::Arc<AppState>>,
) -> axum::Json<serde_json::Value> {
    let refused = app.event_log.as_ref().map(|log| log.refusal_counts()).unwrap_or_default();
    let log_failure = app.event_log.as_ref().and_then(|log| log.failure());
    axum::Json(serde_json::json!({
        // Degraded: the robot only stops (motion is refused while the log cannot be written).
        "status": if log_failure.is_some() { "degraded" } else { "ok" },
        "event_log_failure": log_failure,
        "robot": app.robot_name,
        "protocol": pawlink_protocol::PROTOCOL_VERSION,
        "event_log": app.event_log.is_some(),
        "refused": refused,
        "connections": { "open": app.connections.open(), "cap": app.connections.total_cap() },
    }))
}

/// Content-Security-Policy of every response: only the page's own origin.
/// (`wasm-unsafe-eval` lets the page compile WebAssembly: the gesture rules and MediaPipe.)
const CSP: &str = "default-src 'self'; connect-src 'self'; img-src 'self' data: blob:; media-src 'self' blob:; style-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self' blob:; frame-ancestors 'none'";

/// Add the security headers every answer carries; an answer that brings its own policy and
/// framing rule (the Face Mesh frame) keeps them.
pub(crate) async fn security_headers(mut response: axum::response::Response) -> axum::response::Response {
    let headers = response.headers_mut();
    headers.entry(header::CONTENT_SECURITY_POLICY).or_insert(HeaderValue::from_static(CSP));
    headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    headers.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    headers.entry(header::X_FRAME_OPTIONS).or_insert(HeaderValue::from_static("DENY"));
    response
}

fn router(state: std::sync::Arc<AppState>, port: u16) -> Router {
    let hosts = HostCheck { app: state.clone(), port };
    Router::new()
        .route("/", get(crate::assets::index))
        .route("/healthz", get(healthz))
        .route("/face-mesh-frame.html", get(crate::assets::face_mesh_frame))
        .route("/ws", get(crate::session::upgrade))
        .route("/assets/{*path}", get(crate::assets::generated))
        .route("/pair", axum::routing::post(crate::pairing::pair_route))
        .route("/history", get(crate::assets::history))
        .route("/history/events.json", get(crate::history::events_json))
        .route("/history/events.csv", get(crate::history::events_csv))
        .route("/history/sessions.json", get(crate::history::sessions))
        .route("/history/recordings.json", get(crate::history::recordings))
        .route("/history/recordings/{name}", get(crate::history::recording))
        .route("/history/recordings/{name}/states.jsonl", get(crate::history::recording_states))
        .route("/robot/description.urdf", get(crate::robot_files::description))
        .route("/robot/files/{*path}", get(crate::robot_files::file))
        .route("/{*path}", get(crate::assets::file))
        .with_state(state)
        .layer(axum::middleware::from_fn_with_state(hosts, check_host))
        .layer(axum::middleware::map_response(security_headers))
}

/// What [`check_host`] needs: the port the server listens on, and the log for refusals.
#[derive(Clone)]
struct HostCheck {
    app: std::sync::Arc<AppState>,
    port: u16,
}

/// Refuse (421) a request whose `Host` is not a name of this server ([`host_allowed`]).
async fn check_host(
    axum::extract::State(check): axum::extract::State<HostCheck>,
    axum::extract::ConnectInfo(peer): axum::extract::ConnectInfo<SocketAddr>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    let host = request.headers().get(header::HOST).and_then(|h| h.to_str().ok());
    if crate::limits::host_allowed(host, check.port) {
        return next.run(request).await;
    }
    let host = host.unwrap_or("(none)");
    tracing::warn!(%peer, host = %clip(host, DETAIL_BYTES), "request for another host name refused");
    check.app.refusal("bad_host", None, Some(peer), format!("Host {host}"));
    use axum::response::IntoResponse;
    (
        axum::http::StatusCode::MISDIRECTED_REQUEST,
        "this server answers to localhost and to its IP addresses only (see docs/security.md)",
    )
        .into_response()
}

/// Start the control actor over `backend`, and the listener.
pub async fn start(config: ServerConfig, backend: crate::backend::Backend) -> Result<RunningServer, StartError> {
    // Checked before anything starts: a bad folder must not leave a robot running.
    if let Some(token) = &config.operator_token {
        crate::auth::check_token_strength(token).map_err(StartError::WeakToken)?;
    }
    let robot_description =
        config.robot_description.as_deref().map(crate::robot_files::RobotDescription::open).transpose()?;
    let event_log = config
        .event_log
        .as_deref()
        .map(|path| crate::event_log::EventLog::open_within(path, backend.kind, config.event_log_max_bytes))
        .transpose()?
        .map(std::sync::Arc::new);
    let crate::backend::Backend { link, worker, kind: _, label, gestures, no_walking, no_gestures } = backend;
    let mut arbiter = Arbiter::new(config.arbiter).with_gestures(gestures.clone());
    if let Some(why) = &no_walking {
        arbiter = arbiter.without_walking(why);
    }
    if let Some(why) = &no_gestures {
        arbiter = arbiter.without_gestures(why);
    }
    let control = control::spawn(arbiter, link, &label, event_log.clone());
    let channels = std::sync::Arc::new(foxglove_channels(robot_description.as_ref()));
    let recorder = match &config.recordings {
        Some(dir) => {
            // Named after the event log's session, so that the two belong together.
            let id = event_log.as_ref().map_or_else(
                || format!("{}", SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs())),
                |log| log.session().to_string(),
            );
            let name = format!("session-{id}.mcap");
            let reporter = control.clone();
            let failed = move |why: String| reporter.recording_failed_blocking(why);
            let thread = crate::recorder::start(
                dir.join(&name),
                control.subscribe(),
                channels.clone(),
                config.recording_max_bytes,
                failed,
            )?;
            tokio::spawn(keep_within_budget(dir.clone(), name, config.recordings_keep));
            Some(thread)
        }
        None => None,
    };
    // Off loopback, viewers need a token: in LAN mode each pairs for its own, otherwise the one
    // printed at start.
    let viewer = (!config.bind.ip().is_loopback() && config.lan.is_none()).then(generate_token);
    let tokens = Tokens { operator: config.operator_token.clone().unwrap_or_else(generate_token), viewer };
    let connections = crate::connections::Connections::new(crate::connections::raise_descriptor_limit());
    let foxglove = match config.foxglove {
        Some(addr) => {
            let (control, description, origins) =
                (control.clone(), robot_description.clone(), config.foxglove_origins.clone());
            let live = |port| crate::foxglove::live::Live::new(channels, control, description, origins, port);
            let (bound, task) = crate::foxglove::start(addr, live).await?;
            Some((bound, task))
        }
        None => None,
    };
    let fleet_control = control.clone();
    let fleet_log = event_log.clone();
    let state = std::sync::Arc::new(AppState {
        connections: connections.clone(),
        control,
        tokens: tokens.clone(),
        robot_name: label,
        walk_timeout: config.arbiter.walk_timeout,
        static_dir: crate::assets::find_static_dir(),
        gestures: gestures.iter().map(|g| g.to_string()).collect(),
        robot_description,
        event_log,
        pairing: config.lan.as_ref().map(|_| crate::pairing::Pairing::default()),
        recordings: config.recordings.clone(),
        next_client: AtomicU64::new(0),
        refusal_rows: Mutex::new(crate::limits::RefusalRows::default()),
    });
    let listener = tokio::net::TcpListener::bind(config.bind)
        .await
        .map_err(|source| StartError::Bind { addr: config.bind, source })?;
    let addr = listener.local_addr().map_err(|source| StartError::Bind { addr: config.bind, source })?;
    let app = router(state, addr.port());
    let (acceptor, tls) = match &config.lan {
        None => (None, None),
        Some(lan) => {
            let (acceptor, info) = crate::tls::lan_acceptor(&lan.tls_dir, addr)?;
            (Some(acceptor), Some(info))
        }
    };
    let page = format!("{}://{addr}/", if tls.is_some() { "https" } else { "http" });
    let fleet_task = match config.fleet {
        Some(fleet) => Some(crate::fleet_member::start(fleet, fleet_control, fleet_log, page).await?),
        None => None,
    };
    let task = tokio::spawn(crate::connections::serve(listener, app, acceptor, connections));
    let (foxglove, foxglove_task) = foxglove.map_or((None, None), |(bound, task)| (Some(bound), Some(task)));
    Ok(RunningServer { addr, tokens, tls, foxglove, task, foxglove_task, fleet_task, recorder, _worker: worker })
}

/// The channels of the recordings and the Foxglove server, for the robot description given
/// (its mesh names made `package://` URIs the Foxglove server answers), or the built-in model
/// where it cannot be read as a URDF.
fn foxglove_channels(
    description: Option<&crate::robot_files::RobotDescription>,
) -> crate::foxglove::channels::Channels {
    use crate::foxglove::channels::Channels;
    if let Some(description) = description {
        let urdf = description
            .urdf_text()
            .map_err(|e| e.to_string())
            .map(|text| crate::robot_files::meshes_as_package_uris(&text, &description.urdf_folder()))
            .and_then(|urdf| Channels::new(&urdf));
        match urdf {
            Ok(channels) => return channels,
            Err(why) => tracing::warn!("recordings and Foxglove show the built-in Go1: {why}"),
        }
    }
    Channels::new(pawlink_viz::BUILT_IN_URDF).expect("the built-in URDF reads")
}

/// Remove old recordings from `dir` (never `current`) at once and every
/// [`crate::retention::PRUNE_EVERY`].
async fn keep_within_budget(dir: std::path::PathBuf, current: String, budget: crate::retention::Budget) {
    loop {
        let (dir, current) = (dir.clone(), current.clone());
        let _ = tokio::task::spawn_blocking(move || crate::retention::prune(&dir, &current, budget)).await;
        tokio::time::sleep(crate::retention::PRUNE_EVERY).await;
    }
}

/// Kernel send buffer of every accepted socket (Linux doubles it for its bookkeeping). With
/// the default auto-tuning a client that stops reading could have megabytes (tens of seconds
/// of states) queued for it; bounded, the session's writer soon sees it is slow and sends it
/// the newest state instead of a stale backlog.
pub const SEND_BUFFER_BYTES: usize = 64 * 1024;

/// Set up every socket the server accepts, plain or TLS. Small frames (acks, 50 Hz states)
/// leave at once: without `TCP_NODELAY`, Nagle's algorithm meeting the client's delayed ACKs
/// held them back ≈ 40 ms (issue 17's bimodal round trip). And the send buffer is bounded
/// ([`SEND_BUFFER_BYTES`]).
pub(crate) fn tune_accepted(tcp: &mut tokio::net::TcpStream) {
    if let Err(e) = tcp.set_nodelay(true) {
        tracing::warn!("cannot set TCP_NODELAY: {e}");
    }
    if let Err(e) = socket2::SockRef::from(&*tcp).set_send_buffer_size(SEND_BUFFER_BYTES) {
        tracing::warn!("cannot bound the send buffer: {e}");
    }
}

#[cfg(test)]
mod tests {
    #[tokio::test]
    async fn accepted_sockets_send_small_frames_at_once_from_a_bounded_buffer() {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let client = tokio::net::TcpStream::connect(listener.local_addr().unwrap());
        let ((mut accepted, _), _client) = tokio::try_join!(listener.accept(), client).unwrap();
        assert!(!accepted.nodelay().unwrap(), "the kernel's default is Nagle's algorithm on");
        super::tune_accepted(&mut accepted);
        assert!(accepted.nodelay().unwrap(), "TCP_NODELAY set");
        let buffer = socket2::SockRef::from(&accepted).send_buffer_size().unwrap();
        assert!(buffer <= 2 * super::SEND_BUFFER_BYTES, "send buffer bounded: {buffer} bytes");
    }
}
