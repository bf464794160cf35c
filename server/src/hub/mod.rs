//! `pawlink hub`: the staff's page over a fleet. It follows every dog through the fleet's
//! roster ([`pawlink_fleet::roster`]) and serves one page with a tile per dog, an E-STOP per
//! dog and an ALL-STOP, and the same as JSON for scripts ([`routes`]). The hub drives nothing:
//! each E-STOP is a request the dog's own arbiter carries out.

pub mod routes;

use std::net::SocketAddr;
use std::sync::Arc;

use pawlink_fleet::FleetNetwork;
use pawlink_fleet::roster::Roster;
use tokio::task::JoinHandle;

/// How a hub starts.
#[derive(Debug, Clone)]
pub struct HubConfig {
    /// The page's address. Loopback only for now (see [`HubError::NotLoopback`]).
    pub bind: SocketAddr,
    /// The hub's name, as dogs log it with each E-STOP.
    pub name: String,
    /// The staff's token (`--operator-token`); one is generated when `None`.
    pub operator_token: Option<String>,
    /// The fleet network.
    pub network: FleetNetwork,
}

/// Why a hub did not start.
#[derive(Debug, thiserror::Error)]
pub enum HubError {
    /// The hub's LAN mode (HTTPS and pairing, as `serve --lan`) is not built yet.
    #[error(
        "the hub serves loopback addresses only for now ({0} is not one): reach it from another machine \
         through an SSH tunnel (ssh -L 8070:127.0.0.1:8070 staff-office)"
    )]
    NotLoopback(SocketAddr),
    /// The token is too weak.
    #[error("{0}")]
    WeakToken(String),
    /// The fleet network.
    #[error("the fleet: {0}")]
    Network(#[from] pawlink_fleet::NetworkError),
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
}

/// What the routes share.
pub struct HubState {
    /// The fleet as the hub sees it.
    pub roster: Roster,
    /// The staff's token.
    pub token: String,
}

/// A running hub.
pub struct RunningHub {
    /// The page's bound address.
    pub addr: SocketAddr,
    /// The staff's token.
    pub token: String,
    task: JoinHandle<()>,
}

impl RunningHub {
    /// The link that opens the staff page.
    pub fn link(&self) -> String {
        format!("http://{}/#token={}", self.addr, self.token)
    }

    /// Run until the listener fails.
    pub async fn wait(mut self) {
        let _ = (&mut self.task).await;
    }
}

impl Drop for RunningHub {
    fn drop(&mut self) {
        self.task.abort();
    }
}

/// Start a hub: join the fleet, then serve the page.
pub async fn start(config: HubConfig) -> Result<RunningHub, HubError> {
    if !config.bind.ip().is_loopback() {
        return Err(HubError::NotLoopback(config.bind));
    }
    if let Some(token) = &config.operator_token {
        crate::auth::check_token_strength(token).map_err(HubError::WeakToken)?;
    }
    let token = config.operator_token.clone().unwrap_or_else(crate::auth::generate_token);
    let roster = Roster::follow(&config.name, &config.network).await?;
    let listener = tokio::net::TcpListener::bind(config.bind)
        .await
        .map_err(|source| HubError::Bind { addr: config.bind, source })?;
    let addr = listener.local_addr().map_err(|source| HubError::Bind { addr: config.bind, source })?;
    let state = Arc::new(HubState { roster, token: token.clone() });
    let connections = crate::connections::Connections::new(crate::connections::raise_descriptor_limit());
    let task = tokio::spawn(crate::connections::serve(listener, routes::router(state), None, connections));
    Ok(RunningHub { addr, token, task })
}
