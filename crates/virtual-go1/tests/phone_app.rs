//! A virtual Go1 Pro driven as the phone app drives a real one: an MQTT client (rumqttc, no
//! pawlink code on the client's side but the payload layouts) publishes actions and 16-byte
//! sticks to the broker inside the virtual dog, and reads `firmware/version` and `bms/state`.
//! HighCmds over UDP are answered with HighStates but move nothing. Times are robot time (the
//! status's `t`).

use std::net::UdpSocket;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pawlink_go1::high::mode;
use pawlink_go1::mqtt::{Model, Stick};
use pawlink_go1::{CrcForm, HighCmd};
use pawlink_virtual_go1::app_link::AppLinkConfig;
use pawlink_virtual_go1::{Status, VirtualConfig, VirtualGo1};
use rumqttc::{Client, Event, MqttOptions, Packet, QoS};

fn pro() -> VirtualGo1 {
    let app_link = AppLinkConfig {
        listen: "127.0.0.1:0".parse().unwrap(),
        model: Model::Pro,
        stick_timeout: Duration::from_millis(500),
    };
    VirtualGo1::spawn(VirtualConfig { app_link: Some(app_link), realtime: false, ..VirtualConfig::default() }).unwrap()
}

/// A phone-app-like client: its publications, and what the dog publishes to it.
fn app(robot: &VirtualGo1) -> (Client, mpsc::Receiver<(String, Vec<u8>)>) {
    let addr = robot.mqtt_addr().expect("a consumer dog has a broker");
    let mut options = MqttOptions::new("a1b2c3", addr.ip().to_string(), addr.port());
    options.set_keep_alive(Duration::from_secs(5));
    let (client, mut connection) = Client::new(options, 64);
    client.subscribe("firmware/version", QoS::AtMostOnce).unwrap();
    client.subscribe("bms/state", QoS::AtMostOnce).unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for event in connection.iter() {
            match event {
                Ok(Event::Incoming(Packet::Publish(p))) => {
                    if tx.send((p.topic.clone(), p.payload.to_vec())).is_err() {
                        return;
                    }
                }
                Ok(_) => {}
                Err(_) => std::thread::sleep(Duration::from_millis(100)),
            }
        }
    });
    (client, rx)
}

fn action(client: &Client, name: &str) {
    client.publish("controller/action", QoS::AtLeastOnce, false, name.as_bytes().to_vec()).unwrap();
}

fn stick(client: &Client, stick: Stick) {
    client.publish("controller/stick", QoS::AtMostOnce, false, stick.encode().to_vec()).unwrap();
}

/// Wait (wall clock, bounded) until the dog's status satisfies `done`, keeping the UDP side
/// asking for states with idle HighCmds and calling `each` every 100 ms.
fn until(
    robot: &VirtualGo1,
    udp: &UdpSocket,
    seconds: f64,
    mut each: impl FnMut(),
    done: impl Fn(&Status) -> bool,
) -> Status {
    let start = robot.status().t;
    let deadline = Instant::now() + Duration::from_secs_f64(seconds * 4.0 + 5.0);
    let mut last_each = Instant::now() - Duration::from_secs(1);
    loop {
        let status = robot.status();
        if done(&status) || status.t - start > seconds || Instant::now() > deadline {
            return status;
        }
        udp.send(&HighCmd::default().encode(CrcForm::Plain)).unwrap();
        if last_each.elapsed() >= Duration::from_millis(100) {
            each();
            last_each = Instant::now();
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn udp_to(robot: &VirtualGo1) -> UdpSocket {
    let udp = UdpSocket::bind("127.0.0.1:0").unwrap();
    udp.connect(robot.high_addr()).unwrap();
    udp
}

#[test]
fn the_phone_apps_actions_and_sticks_stand_walk_stop_and_lay_the_dog_down() {
    let robot = pro();
    let (client, _published) = app(&robot);
    let udp = udp_to(&robot);

    action(&client, "standUp");
    let stood = until(&robot, &udp, 4.0, || {}, |s| s.position[2] > 0.27);
    assert!(stood.position[2] > 0.27, "standUp raises the dog: {stood}");
    action(&client, "stand");
    action(&client, "walk");
    let (x0, t0) = (robot.status().position[0], robot.status().t);
    // 0.3 m/s at the trot scale, at the app's 10 Hz.
    let walked =
        until(&robot, &udp, 5.0, || stick(&client, Stick::for_velocity(0.3, 0.0, 0.0)), |s| s.position[0] - x0 >= 0.3);
    assert!(walked.position[0] - x0 >= 0.3, "walk + sticks move the dog ≥ 0.3 m in 5 s: {walked}");
    assert_eq!(walked.mode, mode::WALK, "HighState reports the walk");
    let walk_time = walked.t - t0;

    // The app goes quiet: the stick times out after 0.5 s and the dog walks on the spot.
    let x1 = robot.status().position[0];
    let quiet = until(&robot, &udp, 2.0, || {}, |_| false);
    assert!(quiet.position[0] - x1 < 0.35, "a silent stick stops the walk: {:.3} m in 2 s", quiet.position[0] - x1);
    let x2 = quiet.position[0];
    let still = until(&robot, &udp, 1.0, || {}, |_| false);
    assert!((still.position[0] - x2).abs() < 0.05, "and it does not creep on: {still}");

    stick(&client, Stick::ZERO);
    action(&client, "stand");
    let standing = until(&robot, &udp, 1.0, || {}, |s| s.mode == mode::FORCE_STAND);
    assert_eq!(standing.mode, mode::FORCE_STAND, "{standing}");
    action(&client, "standDown");
    let down = until(&robot, &udp, 4.0, || {}, |s| s.position[2] < 0.15);
    assert!(down.position[2] < 0.15, "standDown lays the dog down: {down}");
    action(&client, "damping");
    let limp = until(&robot, &udp, 1.0, || {}, |s| s.mode == mode::DAMPING);
    assert_eq!(limp.mode, mode::DAMPING, "{limp}");
    println!("walked 0.3 m in {walk_time:.2} s of robot time");
}

#[test]
fn the_dog_publishes_its_firmware_and_battery_frames_once_a_second() {
    let robot = pro();
    let (_client, published) = app(&robot);
    let udp = udp_to(&robot);
    let mut frames = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(10);
    while frames.len() < 4 && Instant::now() < deadline {
        udp.send(&HighCmd::default().encode(CrcForm::Plain)).unwrap();
        if let Ok(frame) = published.recv_timeout(Duration::from_millis(50)) {
            frames.push(frame);
        }
    }
    let firmware = frames.iter().find(|(t, _)| t == "firmware/version").expect("a firmware/version frame");
    assert_eq!((firmware.1[0], firmware.1[1]), (4, 2), "robot type 4 (Go1), model 2 (PRO)");
    assert!(firmware.1.len() >= 44, "the long layout, with mode, gait, obstacles and versions");
    assert_eq!(firmware.1[30], 200, "the empty room's 2 m in front");
    let bms = frames.iter().find(|(t, _)| t == "bms/state").expect("a bms/state frame");
    assert_eq!(bms.1.len(), 34);
    assert!((1..=100).contains(&bms.1[3]), "state of charge {} %", bms.1[3]);
    let cells: u32 = bms.1[14..34].chunks(2).map(|c| u32::from(u16::from_le_bytes([c[0], c[1]]))).sum();
    assert!((18_000..=26_000).contains(&cells), "a Go1 pack's voltage: {cells} mV");
}

#[test]
fn sport_mode_udp_commands_move_nothing_and_code_is_never_run() {
    let robot = pro();
    let (client, _published) = app(&robot);
    let udp = udp_to(&robot);
    let stand_up = HighCmd { mode: mode::STAND_UP, ..HighCmd::default() };
    let start = robot.status().t;
    while robot.status().t - start < 2.0 {
        udp.send(&stand_up.encode(CrcForm::Plain)).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    let status = robot.status();
    assert!(status.commands_in > 100 && status.states_out > 100, "HighCmds are answered: {status}");
    assert!(status.position[2] < 0.15 && status.mode == mode::IDLE, "but a consumer dog does not obey them: {status}");

    let marker = std::env::temp_dir().join(format!("pawlink-never-run-{}", std::process::id()));
    let code = format!("open({:?}, 'w').write('ran')", marker.display().to_string());
    client.publish("programming/code", QoS::AtLeastOnce, false, code.into_bytes()).unwrap();
    client.publish("usys/sh", QoS::AtLeastOnce, false, format!("touch {}", marker.display()).into_bytes()).unwrap();
    action(&client, "backflip");
    let after = until(&robot, &udp, 2.0, || {}, |s| s.app_ignored >= 3);
    assert_eq!(after.app_ignored, 3, "the three messages arrived and were ignored: {after:?}");
    let after = until(&robot, &udp, 0.5, || {}, |_| false);
    assert!(!marker.exists(), "nothing sent to programming/code or usys/sh is executed");
    assert!(after.position[2] < 0.15 && after.mode == mode::IDLE, "and nothing moves: {after}");
}
