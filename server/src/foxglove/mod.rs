//! Foxglove and Lichtblick: the live session over the Foxglove WebSocket protocol
//! (`pawlink serve --foxglove ADDR`), and the channels the recordings share with it.
//!
//! Read-only: no client publishing, services or parameters. Loopback only (a supervisor
//! elsewhere tunnels, e.g. over SSH): the stream carries what the camera saw a person do, and
//! the protocol has no login of its own. The Host rule of the page applies (no DNS rebinding),
//! and a browser's Origin must be one admitted with `--foxglove-origin` (default: Foxglove's
//! web app), so that no other web page the caregiver opens can read the stream. See
//! `docs/foxglove.md`.

pub mod channels;
pub mod live;
pub mod wire;

use std::net::SocketAddr;
use std::sync::Arc;

use axum::Router;
use axum::routing::get;

/// The Origin admitted by default: Foxglove's web app.
pub const FOXGLOVE_WEB_ORIGIN: &str = "https://app.foxglove.dev";

/// Nanoseconds since 1970 (the messages' log time).
pub fn now_ns() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// Why the Foxglove server cannot start.
#[derive(Debug, thiserror::Error)]
pub enum FoxgloveError {
    /// Only loopback addresses are served.
    #[error("--foxglove {0}: only a loopback address (127.0.0.1, [::1]) is served; tunnel to reach it from elsewhere")]
    NotLoopback(SocketAddr),
    /// The address could not be bound.
    #[error("--foxglove {addr}: cannot listen: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
}

/// Listen on `addr` and serve Foxglove clients until the process ends; the bound address.
pub async fn start(
    addr: SocketAddr,
    make: impl FnOnce(u16) -> live::Live,
) -> Result<(SocketAddr, tokio::task::JoinHandle<()>), FoxgloveError> {
    if !addr.ip().is_loopback() {
        return Err(FoxgloveError::NotLoopback(addr));
    }
    let listener = tokio::net::TcpListener::bind(addr).await.map_err(|source| FoxgloveError::Bind { addr, source })?;
    let bound = listener.local_addr().map_err(|source| FoxgloveError::Bind { addr, source })?;
    let live = Arc::new(make(bound.port()));
    let app = Router::new().route("/", get(live::upgrade)).with_state(live);
    // The page's accept loop, with its own table: a request head within its timeout, and
    // connections capped.
    let connections = crate::connections::Connections::new(crate::connections::raise_descriptor_limit());
    let task = tokio::spawn(crate::connections::serve(listener, app, None, connections));
    Ok((bound, task))
}
