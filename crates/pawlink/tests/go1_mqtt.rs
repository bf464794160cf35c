//! A consumer Go1 (Pro) end to end on one machine: the server's driver sends motions over MQTT
//! to the broker inside a virtual Go1 Pro, and reads HighStates over UDP; the dog ignores
//! sport-mode UDP commands, as a real Pro does. A relay between the driver and the broker
//! stands for the dog's Wi-Fi, so that the broker can be lost and come back.

mod common;

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use common::{Client, height, server_on};
use pawlink::{BackendConfig, Go1Config, Go1Level, Go1Model, RobotKind};
use pawlink_go1::mqtt::Model;
use pawlink_server::ServerConfig;
use pawlink_virtual_go1::app_link::AppLinkConfig;
use pawlink_virtual_go1::{VirtualConfig, VirtualGo1};
use tokio::net::{TcpListener, TcpStream};

fn virtual_pro() -> VirtualGo1 {
    virtual_consumer(Model::Pro)
}

fn virtual_consumer(model: Model) -> VirtualGo1 {
    let app_link =
        AppLinkConfig { listen: "127.0.0.1:0".parse().unwrap(), model, stick_timeout: Duration::from_millis(500) };
    VirtualGo1::spawn(VirtualConfig { app_link: Some(app_link), ..VirtualConfig::default() }).unwrap()
}

async fn serve_pro(robot: &VirtualGo1, mqtt: SocketAddr) -> pawlink_server::RunningServer {
    let backend = BackendConfig {
        robot: RobotKind::Go1,
        go1: Go1Config {
            model: Go1Model::Pro,
            mqtt,
            high: robot.high_addr(),
            local: "127.0.0.1:0".parse().unwrap(),
            ..Go1Config::default()
        },
        ..BackendConfig::default()
    };
    server_on(ServerConfig::default(), &backend).await
}

fn x(state: &serde_json::Value) -> f64 {
    state["base"]["pos"][0].as_f64().unwrap()
}

fn speed(state: &serde_json::Value) -> f64 {
    state["base"]["vel"][0].as_f64().unwrap().hypot(state["base"]["vel"][1].as_f64().unwrap())
}

#[tokio::test]
async fn a_go1_pro_stands_walks_stops_and_sits_over_mqtt() {
    let robot = virtual_pro();
    let server = serve_pro(&robot, robot.mqtt_addr().unwrap()).await;
    let mut op = Client::operator(&server).await;
    let first = op.link_up().await;
    assert_eq!(first["robot"], "Go1 Pro (MQTT)", "the page shows the model and the transport");
    op.accepted("STAND").await;
    let (state, stood) = op.until(4.0, |s| s["mode"] == "standing" && (0.27..=0.31).contains(&height(s))).await;
    assert!(stood, "standUp then stand: {} m, {}", height(&state), state["mode"]);
    let battery = state["health"]["battery_percent"].as_f64();
    assert!(battery.is_some_and(|b| b > 0.0), "the battery is reported: {}", state["health"]);

    let start = x(&state);
    op.accepted("MOVE_FWD").await;
    let (state, walked) = op.until(5.0, |s| x(s) - start >= 0.3).await;
    assert!(walked, "walk and the stick move the dog ≥ 0.3 m in 5 s: {:.3} m", x(&state) - start);
    op.accepted("STOP").await;
    let (state, stopped) = op.until(1.5, |s| speed(s) < 0.05).await;
    assert!(stopped, "a centred stick then stand stops it: {:.3} m/s", speed(&state));
    let (ack, _) = op.command("G1").await;
    assert_eq!(ack["status"], "rejected", "{ack}");
    assert!(ack["reason"].as_str().unwrap_or_default().contains("no joint mode"), "the refusal says why: {ack}");
    op.accepted("SIT").await;
    let (state, sat) = op.until(4.0, |s| height(s) < 0.15).await;
    assert!(sat, "standDown lays it down: {}", height(&state));
    assert!(op.events.iter().all(|e| e["event"] != "fault"), "no fault on a clean link: {:?}", op.events);
}

/// A TCP relay that can be cut: while cut it closes every connection it has and every new one.
struct Relay {
    addr: SocketAddr,
    cut: Arc<AtomicBool>,
}

impl Relay {
    async fn to(target: SocketAddr) -> Relay {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let cut = Arc::new(AtomicBool::new(false));
        let accepting = cut.clone();
        tokio::spawn(async move {
            while let Ok((client, _)) = listener.accept().await {
                if accepting.load(Ordering::SeqCst) {
                    continue;
                }
                let cut = accepting.clone();
                tokio::spawn(async move {
                    let Ok(broker) = TcpStream::connect(target).await else { return };
                    let (mut a, mut b) = (client, broker);
                    let copy = tokio::io::copy_bidirectional(&mut a, &mut b);
                    let watch = async {
                        while !cut.load(Ordering::SeqCst) {
                            tokio::time::sleep(Duration::from_millis(10)).await;
                        }
                    };
                    tokio::select! { _ = copy => {}, _ = watch => {} }
                });
            }
        });
        Relay { addr, cut }
    }

    fn set_cut(&self, cut: bool) {
        self.cut.store(cut, Ordering::SeqCst);
    }
}

#[tokio::test]
async fn a_lost_broker_is_a_fault_and_reset_works_once_it_is_back() {
    let robot = virtual_pro();
    let relay = Relay::to(robot.mqtt_addr().unwrap()).await;
    let server = serve_pro(&robot, relay.addr).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    op.accepted("STAND").await;
    assert!(op.until(4.0, |s| s["mode"] == "standing" && height(s) > 0.27).await.1);

    relay.set_cut(true);
    let (state, faulted) = op.until(2.0, |s| s["mode"] == "fault").await;
    assert!(faulted, "a lost broker is a fault: {}", state["mode"]);
    let fault = op.events.iter().find(|e| e["event"] == "fault").expect("a fault event");
    assert!(fault["detail"].as_str().unwrap().contains("MQTT broker"), "the page is told why: {fault}");
    let (ack, _) = op.command("STAND").await;
    assert_eq!(ack["status"], "rejected", "no motion while the fault is latched: {ack}");

    relay.set_cut(false);
    // The driver reconnects by itself (retrying every 0.2 s); the fault stays latched.
    let (state, _) = op.until(1.5, |_| false).await;
    assert_eq!(state["mode"], "fault", "until RESET");
    op.accepted("RESET").await;
    op.accepted("STAND").await;
    let (state, stood) = op.until(5.0, |s| s["mode"] == "standing" && height(s) > 0.27).await;
    assert!(stood, "obeys again after RESET: {} {} m", state["mode"], height(&state));
}

#[tokio::test]
async fn joint_mode_is_refused_for_a_consumer_go1_before_anything_starts() {
    let backend = BackendConfig {
        robot: RobotKind::Go1,
        go1: Go1Config { model: Go1Model::Air, level: Go1Level::Low, ..Go1Config::default() },
        ..BackendConfig::default()
    };
    let error = pawlink::backend::start(&backend).err().expect("a consumer Go1 has no joint mode");
    assert!(error.to_string().contains("no joint mode"), "{error}");
}

#[tokio::test]
async fn the_page_shows_the_model_the_dog_reports_when_it_is_not_the_one_started_for() {
    let robot = virtual_consumer(Model::Air);
    let server = serve_pro(&robot, robot.mqtt_addr().unwrap()).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    // firmware/version comes at 1 Hz: within two seconds of robot time the page has the dog's word.
    let (state, told) = op.until(2.0, |s| s["robot"] != "Go1 Pro (MQTT)").await;
    assert!(told, "the dog's firmware/version never changed what the page shows: {state}");
    assert_eq!(state["robot"], "Go1 Air (says the dog; started as Go1 Pro (MQTT))");
    let robot = virtual_pro();
    let server = serve_pro(&robot, robot.mqtt_addr().unwrap()).await;
    let mut op = Client::operator(&server).await;
    op.link_up().await;
    let (state, changed) = op.until(2.0, |s| s["robot"] != "Go1 Pro (MQTT)").await;
    assert!(!changed, "a Pro that says it is a Pro is shown as started: {state}");
}
