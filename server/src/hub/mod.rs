//! `pawlink hub`: the staff's page over a fleet. It follows every dog through the fleet's
//! roster ([`pawlink_fleet::roster`]) and serves one page with a tile per dog, an E-STOP per
//! dog and an ALL-STOP, and the same as JSON for scripts ([`routes`]). The hub drives nothing:
//! each E-STOP is a request the dog's own arbiter carries out.
//!
//! On loopback the staff link's token is all there is. With `--lan` the hub follows `serve
//! --lan`'s rules: HTTPS with a certificate made once and kept, and every other browser pairs
//! with the six-digit code that the staff page (opened with the token link) shows.

pub mod routes;

use std::net::SocketAddr;
use std::sync::Arc;

use pawlink_fleet::FleetNetwork;
use pawlink_fleet::roster::Roster;
use tokio::task::JoinHandle;

/// How a hub starts.
#[derive(Debug, Clone)]
pub struct HubConfig {
    /// The page's address: loopback, or any with [`HubConfig::lan`].
    pub bind: SocketAddr,
    /// LAN mode: HTTPS and pairing (`--lan`).
    pub lan: Option<crate::app::LanConfig>,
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
    /// Off loopback without `--lan`: no page without HTTPS and pairing.
    #[error("{0} is not a loopback address: serve other machines with --lan (HTTPS and pairing)")]
    NotLoopback(SocketAddr),
    /// The LAN mode's certificate cannot be made or read.
    #[error(transparent)]
    Certificate(#[from] crate::tls::TlsError),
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
    /// In LAN mode, the other browsers' pairings.
    pub pairing: Option<crate::pairing::Pairing>,
    /// The generated assets (`static/`), for the tiles' 3D view (`viz/`); none in a checkout
    /// not set up.
    pub static_dir: Option<std::path::PathBuf>,
}

/// A running hub.
pub struct RunningHub {
    /// The page's bound address.
    pub addr: SocketAddr,
    /// The staff's token.
    pub token: String,
    /// In LAN mode, what identifies its certificate.
    pub tls: Option<crate::tls::TlsInfo>,
    task: JoinHandle<()>,
}

impl RunningHub {
    /// The link that opens the staff page.
    pub fn link(&self) -> String {
        let scheme = if self.tls.is_some() { "https" } else { "http" };
        format!("{scheme}://{}/#token={}", self.addr, self.token)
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
    if config.lan.is_none() && !config.bind.ip().is_loopback() {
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
    let (acceptor, tls) = match &config.lan {
        None => (None, None),
        Some(lan) => {
            let (acceptor, info) = crate::tls::lan_acceptor(&lan.tls_dir, addr)?;
            (Some(acceptor), Some(info))
        }
    };
    let pairing = config.lan.as_ref().map(|_| crate::pairing::Pairing::default());
    let static_dir = crate::assets::find_static_dir();
    let state = Arc::new(HubState { roster, token: token.clone(), pairing, static_dir });
    let connections = crate::connections::Connections::new(crate::connections::raise_descriptor_limit());
    let router = routes::router(state, addr.port());
    let task = tokio::spawn(crate::connections::serve(listener, router, acceptor, connections));
    Ok(RunningHub { addr, token, tls, task })
}
