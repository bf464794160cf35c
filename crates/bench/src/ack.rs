//! What a page sees of the server: the round trip from sending a command to reading its ack,
//! and how late state frames arrive, over a plain websocket and over TLS (`--lan`), both on
//! loopback while the 50 Hz state stream flows and the event log commits every command.
//!
//! States carry robot time, not a wall clock, so a state's lateness is measured against the
//! promptest one: for each state, (arrival on the client's clock − its robot time), minus the
//! smallest such value of the run. The simulation runs in real time, so this is how much later
//! than the promptest frame each one arrived (the promptest one's own delay, well under a
//! millisecond on loopback, is not counted).

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use sha2::{Digest, Sha256};
use tokio_rustls::rustls;

use crate::Row;
use crate::client::Client;

/// Commands per run.
const COMMANDS: usize = 100;
/// Time between commands (the server allows 20 messages a second).
const SPACING: Duration = Duration::from_millis(100);

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let rank = (p / 100.0 * (sorted.len() - 1) as f64).round() as usize;
    sorted[rank]
}

/// Accepts exactly the server's own certificate, by its SHA-256 (what a paired page trusts).
#[derive(Debug)]
struct PinnedCertificate {
    fingerprint: String,
    provider: Arc<rustls::crypto::CryptoProvider>,
}

impl rustls::client::danger::ServerCertVerifier for PinnedCertificate {
    fn verify_server_cert(
        &self,
        end_entity: &rustls::pki_types::CertificateDer<'_>,
        _intermediates: &[rustls::pki_types::CertificateDer<'_>],
        _server_name: &rustls::pki_types::ServerName<'_>,
        _ocsp: &[u8],
        _now: rustls::pki_types::UnixTime,
    ) -> Result<rustls::client::danger::ServerCertVerified, rustls::Error> {
        let hex: Vec<String> = Sha256::digest(end_entity.as_ref()).iter().map(|b| format!("{b:02X}")).collect();
        if hex.join(":").eq_ignore_ascii_case(&self.fingerprint) {
            Ok(rustls::client::danger::ServerCertVerified::assertion())
        } else {
            Err(rustls::Error::General("not the server's certificate".into()))
        }
    }

    fn verify_tls12_signature(
        &self,
        message: &[u8],
        cert: &rustls::pki_types::CertificateDer<'_>,
        dss: &rustls::DigitallySignedStruct,
    ) -> Result<rustls::client::danger::HandshakeSignatureValid, rustls::Error> {
        rustls::crypto::verify_tls12_signature(message, cert, dss, &self.provider.signature_verification_algorithms)
    }

    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &rustls::pki_types::CertificateDer<'_>,
        dss: &rustls::DigitallySignedStruct,
    ) -> Result<rustls::client::danger::HandshakeSignatureValid, rustls::Error> {
        rustls::crypto::verify_tls13_signature(message, cert, dss, &self.provider.signature_verification_algorithms)
    }

    fn supported_verify_schemes(&self) -> Vec<rustls::SignatureScheme> {
        self.provider.signature_verification_algorithms.supported_schemes()
    }
}

/// Connect to `server`: plain, or TLS pinned to its certificate.
async fn connect(server: &pawlink_server::RunningServer) -> Result<Client, String> {
    let token = server.tokens.operator.clone();
    let Some(tls) = &server.tls else {
        return Client::connect(&server.addr.to_string(), "operator", Some(&token)).await;
    };
    // ring, as the server uses (see server/src/tls.rs for why the deprecation is accepted).
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let verifier = PinnedCertificate { fingerprint: tls.fingerprint.clone(), provider: provider.clone() };
    let config = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| e.to_string())?
        .dangerous()
        .with_custom_certificate_verifier(Arc::new(verifier))
        .with_no_client_auth();
    let tcp = tokio::net::TcpStream::connect(server.addr).await.map_err(|e| e.to_string())?;
    tcp.set_nodelay(true).map_err(|e| e.to_string())?;
    let name = rustls::pki_types::ServerName::try_from("localhost").map_err(|e| e.to_string())?;
    let stream =
        tokio_rustls::TlsConnector::from(Arc::new(config)).connect(name, tcp).await.map_err(|e| e.to_string())?;
    let (ws, _) = tokio_tungstenite::client_async(format!("wss://{}/ws", server.addr), stream)
        .await
        .map_err(|e| e.to_string())?;
    Client::over(ws, "operator", Some(&token)).await
}

/// The next message of type `kind`, and when it arrived; states on the way go to `states`
/// (arrival, robot time).
async fn next_of(
    client: &mut Client,
    kind: &str,
    states: &mut Vec<(Instant, f64)>,
) -> Result<(Instant, Value), String> {
    loop {
        let (at, value) = client.next_timed().await?;
        if value["type"] == "state"
            && let Some(t) = value["t"].as_f64()
        {
            states.push((at, t));
        }
        if value["type"] == kind {
            return Ok((at, value));
        }
    }
}

/// One run against a server in `lan` mode or not.
async fn run(lan: bool) -> Result<Vec<Row>, String> {
    let scratch = std::env::temp_dir().join(format!("pawlink-bench-ack-{}-{lan}", std::process::id()));
    std::fs::create_dir_all(&scratch).map_err(|e| e.to_string())?;
    let config = pawlink_server::ServerConfig {
        bind: "127.0.0.1:0".parse().unwrap(),
        event_log: Some(scratch.join("events.sqlite")),
        lan: lan.then(|| pawlink_server::app::LanConfig { tls_dir: scratch.join("tls") }),
        ..Default::default()
    };
    let server = pawlink::serve(config, &pawlink::BackendConfig::default()).await.map_err(|e| e.to_string())?;
    let mut client = connect(&server).await?;
    let mut states = Vec::new();
    let mut round_trips = Vec::with_capacity(COMMANDS);
    let started = Instant::now();
    for id in 1..=COMMANDS {
        let sent = Instant::now();
        client.send(&json!({"type": "command", "id": id, "command": "STOP"}));
        let (at, ack) = loop {
            let (at, ack) = next_of(&mut client, "ack", &mut states).await?;
            if ack["id"] == id {
                break (at, ack);
            }
        };
        if ack["status"] != "accepted" {
            return Err(format!("STOP not accepted: {ack}"));
        }
        round_trips.push(at.duration_since(sent).as_secs_f64() * 1e3);
        tokio::time::sleep_until((started + SPACING * id as u32).into()).await;
    }
    drop(server);
    let _ = std::fs::remove_dir_all(&scratch);
    round_trips.sort_by(f64::total_cmp);
    let offsets: Vec<f64> = states.iter().map(|(at, t)| at.duration_since(started).as_secs_f64() - t).collect();
    let promptest = offsets.iter().copied().fold(f64::INFINITY, f64::min);
    let mut lateness: Vec<f64> = offsets.iter().map(|o| (o - promptest) * 1e3).collect();
    lateness.sort_by(f64::total_cmp);
    if lateness.is_empty() {
        return Err("no states arrived".into());
    }
    let how = if lan { "TLS (--lan)" } else { "plain websocket" };
    let p = |v: &[f64]| {
        format!(
            "p50 {:.2} ms, p95 {:.2} ms, p99 {:.2} ms",
            percentile(v, 50.0),
            percentile(v, 95.0),
            percentile(v, 99.0)
        )
    };
    Ok(vec![
        Row {
            name: format!("ack round trip seen by a client, {how}"),
            figure: format!("{}, max {:.2} ms", p(&round_trips), round_trips[round_trips.len() - 1]),
            notes: format!(
                "{COMMANDS} STOP commands {} ms apart on loopback while the 50 Hz states flow, event log on",
                SPACING.as_millis()
            ),
        },
        Row {
            name: format!("state lateness on arrival, {how}"),
            figure: p(&lateness),
            notes: format!(
                "{} states during the same run; arrival minus robot time, against the promptest state",
                lateness.len()
            ),
        },
    ])
}

/// Both runs: plain, then TLS.
pub async fn measure() -> Result<Vec<Row>, String> {
    let mut rows = run(false).await?;
    rows.extend(run(true).await?);
    Ok(rows)
}
