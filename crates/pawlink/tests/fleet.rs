//! A fleet on loopback: three simulated dogs (`serve --fleet`) and a hub (`pawlink hub`) over
//! Zenoh, no multicast. The hub lists the three live; its E-STOP stops one dog through that
//! dog's arbiter (its state says `estop`, its log names the hub and the user) and leaves the
//! others alone; ALL-STOP stops the rest; a dog whose server stops turns lost, and back live when
//! it starts again. Bad requests change nothing.

mod common;

use std::io::{Read, Write};
use std::net::SocketAddr;
use std::time::Instant;

use common::{Client, PATIENCE, server_with};
use pawlink_fleet::{DogName, FleetNetwork};
use pawlink_server::fleet_member::FleetConfig;
use pawlink_server::hub::{HubConfig, RunningHub};
use pawlink_server::{RunningServer, ServerConfig};
use serde_json::Value;

const TOKEN: &str = "0123456789abcdef0123456789abcdef";

/// A free loopback port for the hub's Zenoh listener, below Linux's ephemeral range (32768 and
/// up): a port from that range may meanwhile become the source port of some other connection of
/// the tests (a dog retrying its link can even connect to itself), and the hub's listener would
/// then fail with "address in use".
/// Each call starts its search elsewhere (tests run side by side), as do other test processes.
fn free_port() -> u16 {
    static CALLS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let start = std::process::id() % 1_000 * 10 + call * 101;
    (0..12_000)
        .map(|i| 20_000 + ((start + i) % 12_000) as u16)
        .find(|&port| std::net::TcpListener::bind(("127.0.0.1", port)).is_ok())
        .expect("a free loopback port below 32768")
}

/// One HTTP/1.0 request: the status code and the body.
async fn http(addr: SocketAddr, method: &str, path: &str, token: Option<&str>, body: &str) -> (u16, String) {
    let request = format!(
        "{method} {path} HTTP/1.0\r\nHost: {addr}\r\n{}Content-Length: {}\r\n\r\n{body}",
        token.map_or(String::new(), |t| format!("Authorization: Bearer {t}\r\n")),
        body.len()
    );
    tokio::task::spawn_blocking(move || {
        let mut stream = std::net::TcpStream::connect(addr).unwrap();
        stream.write_all(request.as_bytes()).unwrap();
        let mut answer = String::new();
        stream.read_to_string(&mut answer).unwrap();
        let status = answer.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
        (status, answer.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_owned())
    })
    .await
    .unwrap()
}

async fn fleet(hub: &RunningHub) -> Vec<Value> {
    let (status, body) = http(hub.addr, "GET", "/fleet.json", Some(TOKEN), "").await;
    assert_eq!(status, 200, "{body}");
    serde_json::from_str::<Value>(&body).unwrap()["dogs"].as_array().unwrap().clone()
}

/// Poll `/fleet.json` until `done` holds for the list (wall-clock patience only).
async fn until(hub: &RunningHub, what: &str, done: impl Fn(&[Value]) -> bool) -> Vec<Value> {
    let start = Instant::now();
    loop {
        let dogs = fleet(hub).await;
        if done(&dogs) {
            return dogs;
        }
        assert!(start.elapsed() < PATIENCE, "{what}: never happened; last list {dogs:#?}");
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
}

fn dog<'a>(dogs: &'a [Value], name: &str) -> Option<&'a Value> {
    dogs.iter().find(|d| d["name"] == name)
}

fn is(dogs: &[Value], name: &str, status: &str) -> bool {
    dog(dogs, name).is_some_and(|d| d["status"] == status)
}

fn temp_log(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pawlink-fleet-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("events.sqlite")
}

/// A hub "office" on a loopback port with the tests' token, on `network`.
async fn hub_on(network: FleetNetwork) -> RunningHub {
    let config = HubConfig {
        bind: "127.0.0.1:0".parse().unwrap(),
        lan: None,
        name: "office".into(),
        operator_token: Some(TOKEN.into()),
        network,
    };
    pawlink_server::hub::start(config).await.expect("the hub starts")
}

async fn dog_server(name: &str, zenoh_port: u16) -> RunningServer {
    let network = FleetNetwork { connect: vec![format!("tcp/127.0.0.1:{zenoh_port}")], ..FleetNetwork::default() };
    let config = ServerConfig {
        fleet: Some(FleetConfig { name: DogName::new(name).unwrap(), network }),
        event_log: Some(temp_log(name)),
        ..ServerConfig::default()
    };
    server_with(config).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_hub_sees_three_dogs_stops_one_then_all_and_tells_lost_from_live() {
    let zenoh_port = free_port();
    let hub =
        hub_on(FleetNetwork { listen: vec![format!("tcp/127.0.0.1:{zenoh_port}")], ..FleetNetwork::default() }).await;
    let mut dogs = Vec::new();
    for name in ["lounge", "floor-1", "floor-2"] {
        dogs.push(dog_server(name, zenoh_port).await);
    }
    let listed =
        until(&hub, "three live dogs", |d| ["lounge", "floor-1", "floor-2"].iter().all(|n| is(d, n, "live"))).await;
    assert_eq!(listed.len(), 3, "{listed:#?}");
    let lounge = dog(&listed, "lounge").unwrap();
    assert_eq!(lounge["latest"]["robot"], "sim");
    assert_eq!(lounge["latest"]["page"], format!("http://{}/", dogs[0].addr));
    assert!(lounge["t"].as_f64().unwrap() > 0.0);

    // The page carries serve's security headers.
    let page = {
        let addr = hub.addr;
        tokio::task::spawn_blocking(move || {
            let mut stream = std::net::TcpStream::connect(addr).unwrap();
            write!(stream, "GET / HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
            let mut answer = String::new();
            stream.read_to_string(&mut answer).unwrap();
            answer.to_ascii_lowercase()
        })
        .await
        .unwrap()
    };
    assert!(page.contains("content-security-policy: default-src 'self'"), "{page}");
    assert!(page.contains("x-frame-options: deny") && page.contains("x-content-type-options: nosniff"), "{page}");

    // Without the token, with a bad body or a bad name: refused, nothing stops.
    assert_eq!(http(hub.addr, "GET", "/fleet.json", None, "").await.0, 401);
    assert_eq!(http(hub.addr, "POST", "/fleet/estop", Some("wrong"), "").await.0, 401);
    assert_eq!(http(hub.addr, "POST", "/fleet/lounge/estop", Some(TOKEN), "{\"who\":1}").await.0, 400);
    assert_eq!(http(hub.addr, "POST", "/fleet/BAD*/estop", Some(TOKEN), "").await.0, 400);
    assert_eq!(http(hub.addr, "POST", "/fleet/nobody/estop", Some(TOKEN), "").await.0, 504);
    let (refused, _) = {
        let request =
            format!("GET /fleet.json HTTP/1.0\r\nHost: evil.example:80\r\nAuthorization: Bearer {TOKEN}\r\n\r\n");
        let addr = hub.addr;
        tokio::task::spawn_blocking(move || {
            let mut stream = std::net::TcpStream::connect(addr).unwrap();
            stream.write_all(request.as_bytes()).unwrap();
            let mut answer = String::new();
            stream.read_to_string(&mut answer).unwrap();
            (answer.split(' ').nth(1).unwrap_or("").to_owned(), answer)
        })
        .await
        .unwrap()
    };
    assert_eq!(refused, "421", "a foreign Host is refused");
    let now = fleet(&hub).await;
    assert!(now.iter().all(|d| d["mode"] != "estop"), "nothing was stopped: {now:#?}");

    // E-STOP one: its own arbiter latches it; the others run on.
    let (status, body) = http(hub.addr, "POST", "/fleet/lounge/estop", Some(TOKEN), r#"{"user":"nurse Ann"}"#).await;
    assert_eq!(status, 200, "{body}");
    let answer: Value = serde_json::from_str(&body).unwrap();
    assert_eq!(answer["dog"], "lounge");
    assert_eq!(answer["accepted"], true);
    let mut viewer = Client::viewer(&dogs[0]).await;
    let (state, stopped) = viewer.until(5.0, |s| s["mode"] == "estop").await;
    assert!(stopped, "the dog's own state says estop: {state}");
    let stopped =
        until(&hub, "the hub sees the E-STOP", |d| dog(d, "lounge").is_some_and(|d| d["mode"] == "estop")).await;
    assert!(["floor-1", "floor-2"].iter().all(|n| dog(&stopped, n).unwrap()["mode"] != "estop"), "{stopped:#?}");
    let (_, rows) = http(dogs[0].addr, "GET", "/history/events.json?category=command", None, "").await;
    let rows: Value = serde_json::from_str(&rows).unwrap();
    let logged = rows["rows"].as_array().unwrap().iter().find(|r| r["kind"] == "ESTOP").expect("the E-STOP is logged");
    assert_eq!(logged["role"], "fleet");
    let detail = logged["detail"].as_str().unwrap();
    assert!(detail.contains("\"office\"") && detail.contains("\"nurse Ann\""), "{detail}");

    // ALL-STOP: every dog answers, every dog stops.
    let (status, body) = http(hub.addr, "POST", "/fleet/estop", Some(TOKEN), r#"{"user":"nurse Ann"}"#).await;
    assert_eq!(status, 200, "{body}");
    let answers: Value = serde_json::from_str(&body).unwrap();
    for name in ["lounge", "floor-1", "floor-2"] {
        assert_eq!(answers["answers"][name]["answer"]["accepted"], true, "{answers}");
    }
    until(&hub, "every dog stopped", |d| d.iter().all(|d| d["mode"] == "estop")).await;

    // A dog's server stops: lost; it starts again: live (and, being a new run, not stopped).
    drop(dogs.remove(2));
    let lost = until(&hub, "floor-2 lost", |d| is(d, "floor-2", "lost")).await;
    assert!(is(&lost, "lounge", "live") && is(&lost, "floor-1", "live"), "{lost:#?}");
    let (status, body) = http(hub.addr, "POST", "/fleet/estop", Some(TOKEN), "").await;
    assert_eq!(status, 504, "a lost dog cannot confirm an ALL-STOP: {body}");
    assert!(body.contains("floor-2") && body.contains("did not answer"), "{body}");
    dogs.push(dog_server("floor-2", zenoh_port).await);
    let back =
        until(&hub, "floor-2 back", |d| is(d, "floor-2", "live") && dog(d, "floor-2").unwrap()["mode"] != "estop")
            .await;
    assert_eq!(back.len(), 3, "{back:#?}");
}

/// A care home's certificate authority and certificates from it, as PEM files in `dir`.
struct Pki {
    dir: std::path::PathBuf,
}

impl Pki {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("pawlink-fleet-pki-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self { dir }
    }

    /// A certificate authority `ca` (its certificate in `ca.pem`) and its issuer.
    fn authority(&self, ca: &str) -> rcgen::Issuer<'static, rcgen::KeyPair> {
        let mut params = rcgen::CertificateParams::new(Vec::<String>::new()).unwrap();
        params.is_ca = rcgen::IsCa::Ca(rcgen::BasicConstraints::Unconstrained);
        params.distinguished_name.push(rcgen::DnType::CommonName, ca);
        params.key_usages = vec![rcgen::KeyUsagePurpose::KeyCertSign, rcgen::KeyUsagePurpose::DigitalSignature];
        let key = rcgen::KeyPair::generate().unwrap();
        std::fs::write(self.dir.join(format!("{ca}.pem")), params.self_signed(&key).unwrap().pem()).unwrap();
        rcgen::Issuer::new(params, key)
    }

    /// A certificate for `names`, issued by `issuer`, as `who.pem` and `who.key`.
    fn leaf(&self, who: &str, names: &[&str], issuer: &rcgen::Issuer<'static, rcgen::KeyPair>) {
        let mut params =
            rcgen::CertificateParams::new(names.iter().map(|n| n.to_string()).collect::<Vec<_>>()).unwrap();
        params.distinguished_name.push(rcgen::DnType::CommonName, who);
        params.extended_key_usages =
            vec![rcgen::ExtendedKeyUsagePurpose::ServerAuth, rcgen::ExtendedKeyUsagePurpose::ClientAuth];
        let key = rcgen::KeyPair::generate().unwrap();
        std::fs::write(self.dir.join(format!("{who}.pem")), params.signed_by(&key, issuer).unwrap().pem()).unwrap();
        std::fs::write(self.dir.join(format!("{who}.key")), key.serialize_pem()).unwrap();
    }

    /// A Zenoh configuration file: trust `ca`, present `who`'s certificate, demand one back.
    fn zenoh_config(&self, ca: &str, who: &str) -> std::path::PathBuf {
        let file = |name: String| self.dir.join(name).to_string_lossy().into_owned();
        let (cert, key) = (file(format!("{who}.pem")), file(format!("{who}.key")));
        let config = serde_json::json!({
            "mode": "peer",
            "transport": { "link": { "tls": {
                "root_ca_certificate": file(format!("{ca}.pem")),
                "listen_certificate": cert, "listen_private_key": key,
                "connect_certificate": cert, "connect_private_key": key,
                "enable_mtls": true,
            } } },
        });
        let path = self.dir.join(format!("{who}.json5"));
        std::fs::write(&path, config.to_string()).unwrap();
        path
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_client_certificates_only_the_care_homes_dogs_join() {
    let pki = Pki::new("mtls");
    let home = pki.authority("home-ca");
    pki.leaf("hub", &["127.0.0.1", "localhost"], &home);
    pki.leaf("lounge", &["lounge"], &home);
    let stranger = pki.authority("stranger-ca");
    pki.leaf("intruder", &["intruder"], &stranger);

    let zenoh_port = free_port();
    let endpoint = format!("tls/127.0.0.1:{zenoh_port}");
    let hub = hub_on(FleetNetwork {
        listen: vec![endpoint.clone()],
        config_file: Some(pki.zenoh_config("home-ca", "hub")),
        ..FleetNetwork::default()
    })
    .await;
    let join = |name: &str, ca: &str| {
        let network = FleetNetwork {
            connect: vec![endpoint.clone()],
            config_file: Some(pki.zenoh_config(ca, name)),
            ..FleetNetwork::default()
        };
        ServerConfig {
            fleet: Some(FleetConfig { name: DogName::new(name).unwrap(), network }),
            ..ServerConfig::default()
        }
    };
    // The intruder trusts the hub's authority (it can check the hub) but its own certificate
    // comes from another: the hub refuses its link.
    let _intruder = server_with(join("intruder", "home-ca")).await;
    let _lounge = server_with(join("lounge", "home-ca")).await;
    until(&hub, "the care home's dog joins over TLS", |d| is(d, "lounge", "live")).await;
    // Two seconds more of the lounge's status: the intruder, which started first, is still unseen.
    for _ in 0..20 {
        let dogs = fleet(&hub).await;
        assert!(dog(&dogs, "intruder").is_none(), "a dog without the home's certificate joined: {dogs:#?}");
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    let (status, body) = http(hub.addr, "POST", "/fleet/estop", Some(TOKEN), "").await;
    assert_eq!(status, 200, "{body}");
    let answers: Value = serde_json::from_str(&body).unwrap();
    assert_eq!(answers["answers"].as_object().unwrap().keys().collect::<Vec<_>>(), ["lounge"], "{answers}");
}

#[tokio::test]
async fn a_hub_off_loopback_needs_lan_mode() {
    let config = HubConfig {
        bind: "0.0.0.0:0".parse().unwrap(),
        lan: None,
        name: "office".into(),
        operator_token: None,
        network: FleetNetwork { listen: vec!["tcp/127.0.0.1:0".into()], ..FleetNetwork::default() },
    };
    let error = pawlink_server::hub::start(config).await.err().expect("refused");
    assert!(error.to_string().contains("--lan"), "{error}");
    let weak = HubConfig {
        bind: "127.0.0.1:0".parse().unwrap(),
        lan: None,
        name: "office".into(),
        operator_token: Some("secret".into()),
        network: FleetNetwork { listen: vec!["tcp/127.0.0.1:0".into()], ..FleetNetwork::default() },
    };
    let error = pawlink_server::hub::start(weak).await.err().expect("refused");
    assert!(error.to_string().contains("too weak"), "{error}");
}
