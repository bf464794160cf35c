//! The Zenoh configuration a dog or the hub opens its session with.
//!
//! Two ways to find each other, never both:
//! - **endpoints** (`--zenoh-connect tcp/HOST:PORT`, `--zenoh-listen tcp/ADDR:PORT`): exactly
//!   these links, and no multicast at all;
//! - **none given**: Zenoh's multicast scouting on the LAN finds the other peers.
//!
//! A Zenoh configuration file (`--zenoh-config`, Zenoh's own JSON5) is read first, so a care home
//! can add TLS with client certificates or access control (docs/security.md); the endpoints
//! given on the command line are then set on top.

use std::path::PathBuf;

/// Where a fleet member or the hub connects and listens.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FleetNetwork {
    /// Endpoints to connect to (`tcp/HOST:PORT`, `tls/HOST:PORT`): a hub or a Zenoh router.
    pub connect: Vec<String>,
    /// Endpoints to listen on.
    pub listen: Vec<String>,
    /// A Zenoh configuration file (JSON5) read before the endpoints are set.
    pub config_file: Option<PathBuf>,
}

/// A configuration that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum NetworkError {
    /// The file could not be read or is not a Zenoh configuration.
    #[error("the Zenoh configuration {path}: {why}")]
    ConfigFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// An endpoint is not one Zenoh takes.
    #[error("{endpoint:?} is not a Zenoh endpoint (write it as tcp/HOST:PORT or tls/HOST:PORT): {why}")]
    Endpoint {
        /// The endpoint.
        endpoint: String,
        /// Zenoh's words.
        why: String,
    },
    /// Zenoh did not open the session.
    #[error("Zenoh did not start: {0}")]
    Open(String),
}

impl FleetNetwork {
    /// Whether members find each other by multicast (no endpoint given).
    pub fn scouts_by_multicast(&self) -> bool {
        self.connect.is_empty() && self.listen.is_empty()
    }

    /// The Zenoh configuration: peer mode, these endpoints, multicast only without them.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, NetworkError> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| NetworkError::ConfigFile { path: path.clone(), why: e.to_string() })?,
            None => zenoh::Config::default(),
        };
        let set = |config: &mut zenoh::Config, key: &str, value: &str| {
            config.insert_json5(key, value).map_err(|e| NetworkError::Open(format!("{key}: {e}")))
        };
        if self.config_file.is_none() {
            set(&mut config, "mode", r#""peer""#)?;
        }
        for endpoint in self.connect.iter().chain(&self.listen) {
            endpoint
                .parse::<zenoh::config::EndPoint>()
                .map_err(|e| NetworkError::Endpoint { endpoint: endpoint.clone(), why: e.to_string() })?;
        }
        if !self.scouts_by_multicast() {
            set(&mut config, "scouting/multicast/enabled", "false")?;
            set(&mut config, "connect/endpoints", &json_list(&self.connect))?;
            set(&mut config, "listen/endpoints", &json_list(&self.listen))?;
        }
        Ok(config)
    }

    /// Open a Zenoh session on this network.
    pub async fn open(&self) -> Result<zenoh::Session, NetworkError> {
        let config = self.zenoh_config()?;
        zenoh::open(config).await.map_err(|e| NetworkError::Open(e.to_string()))
    }
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).expect("strings serialise")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_turn_multicast_off() {
        let network = FleetNetwork { connect: vec!["tcp/127.0.0.1:7447".into()], ..FleetNetwork::default() };
        assert!(!network.scouts_by_multicast());
        let config = network.zenoh_config().unwrap();
        assert_eq!(config.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert_eq!(config.get_json("connect/endpoints").unwrap(), r#"["tcp/127.0.0.1:7447"]"#);
        assert_eq!(config.get_json("mode").unwrap(), r#""peer""#);
    }

    #[test]
    fn bad_endpoints_and_files_are_named() {
        let network = FleetNetwork { listen: vec!["127.0.0.1:7447".into()], ..FleetNetwork::default() };
        let error = network.zenoh_config().unwrap_err().to_string();
        assert!(error.contains("127.0.0.1:7447") && error.contains("tcp/HOST:PORT"), "{error}");
        let missing = FleetNetwork { config_file: Some("/nonexistent/zenoh.json5".into()), ..FleetNetwork::default() };
        let error = missing.zenoh_config().unwrap_err().to_string();
        assert!(error.contains("/nonexistent/zenoh.json5"), "{error}");
    }
}
