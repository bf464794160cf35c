//! The `pawlink` program around the server: the robot backend chosen from the command line
//! ([`backend`]), and the evaluation of the learned gestures in the simulation ([`eval`],
//! `pawlink eval`, and its robustness randomisation, [`perturb`]). `main.rs` is the command line itself (`serve`, `hub`, `eval`,
//! `virtual-go1`); the server (`pawlink-server`) is given a backend and knows no simulator.

pub mod backend;
pub mod eval;
pub mod perturb;
pub mod touchdown;

pub use backend::{BackendConfig, BackendError, Go1Config, Go1Level, Go1Model, RobotKind};

/// Start the backend `backend` asks for and a server over it. The server's own checks (the
/// token's strength, the robot description, the event log) come after the backend has
/// started; one that fails drops the backend again before any command can have reached it.
pub async fn serve(
    config: pawlink_server::ServerConfig,
    backend: &BackendConfig,
) -> Result<pawlink_server::RunningServer, ServeError> {
    let backend = backend::start(backend)?;
    Ok(pawlink_server::start(config, backend).await?)
}

/// `pawlink serve` could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The robot backend.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The server.
    #[error(transparent)]
    Server(#[from] pawlink_server::app::StartError),
}
