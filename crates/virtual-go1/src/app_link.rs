//! The consumer Go1's (Air, Pro) MQTT side: an MQTT broker inside the virtual dog, as the real
//! dog runs one, that takes the phone app's actions and sticks and publishes the dog's
//! `firmware/version` and `bms/state` once a second.
//!
//! The actions and sticks become the HighCmd the sport-mode controller would act on, so the
//! same mode emulator serves both paths; motion fields of HighCmds that arrive over UDP are
//! ignored (a consumer dog only answers them with HighState). Sticks time out after a
//! configurable silence. `programming/code` and `usys/sh`, which the real dog executes, are
//! never executed: a warning is printed and nothing else happens.

use std::io;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use pawlink_go1::HighCmd;
use pawlink_go1::high::{gait, mode};
use pawlink_go1::mqtt::{self, Action, BmsState, FirmwareVersion, Model, Stick};
use pawlink_robot::RobotSnapshot;
use rumqttd::{Broker, Config, ConnectionSettings, Notification, RouterConfig, ServerSettings};

/// How long the broker may take to start listening.
const BROKER_START: Duration = Duration::from_secs(5);

/// How to run the MQTT side.
#[derive(Debug, Clone, Copy)]
pub struct AppLinkConfig {
    /// Where the broker listens (the real dog's 192.168.12.1:1883); port 0 picks a free one.
    pub listen: SocketAddr,
    /// The model the firmware frame names.
    pub model: Model,
    /// A stick older than this counts as centred.
    pub stick_timeout: Duration,
}

/// What the app asked for last.
#[derive(Debug, Default)]
struct AppInput {
    action: Option<Action>,
    stick: Stick,
    stick_at: Option<Instant>,
    /// Frames refused (bad sticks) and messages ignored (unknown actions, executing topics).
    refused: u64,
}

/// The running MQTT side; the broker's threads live as long as the process.
pub struct AppLink {
    config: AppLinkConfig,
    listen: SocketAddr,
    input: Arc<Mutex<AppInput>>,
    publisher: rumqttd::local::LinkTx,
}

impl AppLink {
    /// Start the broker and the dog's own subscription.
    pub fn start(config: AppLinkConfig) -> io::Result<AppLink> {
        let listen = free_address(config.listen)?;
        let broker = Broker::new(broker_config(listen));
        let (mut tx, rx) = broker.link("go1").map_err(io::Error::other)?;
        for filter in ["controller/#", mqtt::EXECUTING_TOPICS[0], mqtt::EXECUTING_TOPICS[1]] {
            tx.subscribe(filter).map_err(io::Error::other)?;
        }
        let mut broker = broker;
        std::thread::Builder::new().name("mqtt-broker".into()).spawn(move || {
            if let Err(e) = broker.start() {
                eprintln!("virtual Go1: the MQTT broker stopped: {e}");
            }
        })?;
        wait_listening(listen)?;
        let input = Arc::new(Mutex::new(AppInput::default()));
        let thread_input = input.clone();
        std::thread::Builder::new().name("mqtt-app-input".into()).spawn(move || receive(rx, &thread_input))?;
        Ok(AppLink { config, listen, input, publisher: tx })
    }

    /// Where the broker listens.
    pub fn addr(&self) -> SocketAddr {
        self.listen
    }

    /// Messages refused or ignored so far.
    pub fn refused(&self) -> u64 {
        self.input.lock().unwrap_or_else(|e| e.into_inner()).refused
    }

    /// The HighCmd the sport-mode controller acts on for the app's last action and stick.
    pub fn command(&self, now: Instant) -> HighCmd {
        let input = self.input.lock().unwrap_or_else(|e| e.into_inner());
        let fresh = input.stick_at.is_some_and(|at| now.saturating_duration_since(at) <= self.config.stick_timeout);
        let stick = if fresh { input.stick } else { Stick::ZERO };
        command_for(input.action, stick)
    }

    /// Publish the firmware and battery frames for the dog's current state.
    pub fn publish_state(&mut self, snapshot: &RobotSnapshot, high_mode: u8) {
        let action = self.input.lock().unwrap_or_else(|e| e.into_inner()).action;
        let firmware =
            firmware_frame(self.config.model, snapshot, high_mode, command_for(action, Stick::ZERO).gait_type);
        // A full router queue only delays these frames to the next second.
        let _ = self.publisher.try_publish(mqtt::FIRMWARE_TOPIC, firmware.encode().to_vec());
        let _ = self.publisher.try_publish(mqtt::BMS_TOPIC, bms_frame(snapshot).encode().to_vec());
    }
}

/// The HighCmd an action and a stick stand for.
fn command_for(action: Option<Action>, stick: Stick) -> HighCmd {
    let mut cmd = HighCmd::default();
    let walking_gait = match action {
        None => return cmd,
        Some(Action::StandUp) => {
            cmd.mode = mode::STAND_UP;
            return cmd;
        }
        Some(Action::StandDown) => {
            cmd.mode = mode::STAND_DOWN;
            return cmd;
        }
        Some(Action::Damping) => {
            cmd.mode = mode::DAMPING;
            return cmd;
        }
        Some(Action::RecoverStand) => {
            cmd.mode = mode::RECOVERY;
            return cmd;
        }
        // Pose sticks (lean, twist, pitch, height) are not emulated: the dog holds its stand.
        Some(Action::Stand) => {
            cmd.mode = mode::FORCE_STAND;
            return cmd;
        }
        Some(Action::Walk) => gait::TROT,
        Some(Action::Run) => gait::TROT_RUNNING,
        Some(Action::Climb) => gait::CLIMB_STAIR,
    };
    cmd.mode = mode::WALK;
    cmd.gait_type = walking_gait;
    let (vx, vy, yaw) = stick.velocity();
    cmd.velocity = [vx, vy];
    cmd.yaw_speed = yaw;
    cmd
}

fn firmware_frame(model: Model, snapshot: &RobotSnapshot, high_mode: u8, gait: u8) -> FirmwareVersion {
    let motor_c = snapshot.health.motor_temperature_max_c.unwrap_or(35.0).round().clamp(0.0, 255.0) as u8;
    FirmwareVersion {
        robot_type: mqtt::ROBOT_TYPE_GO1,
        model,
        serial: Some([1, 0, 0, 1]),
        temperatures_c: Some([motor_c; 20]),
        mode_gait: Some((high_mode, if high_mode == mode::WALK { gait } else { 0 })),
        // The simulated room is empty: 2 m all round, as its HighState's range sensors say.
        obstacles: Some([200; 4]),
        versions: Some(([1, 0, 0], [1, 38, 0])),
    }
}

fn bms_frame(snapshot: &RobotSnapshot) -> BmsState {
    let percent = snapshot.health.battery_percent.unwrap_or(100.0);
    // Six cells in series, as the HighState's battery block.
    let cell_mv = snapshot.health.battery_voltage.map_or(4000.0, |v| v / 6.0 * 1000.0).round() as u16;
    BmsState {
        version: [1, 0],
        status: 0,
        charge_percent: percent.round().clamp(0.0, 100.0) as u8,
        current_ma: -2000,
        cycles: 12,
        bq_ntc_c: [30, 30],
        mcu_ntc_c: [32, 32],
        cell_mv: std::array::from_fn(|i| if i < 6 { cell_mv } else { 0 }),
    }
}

/// Take the app's messages as they come.
fn receive(mut rx: rumqttd::local::LinkRx, input: &Mutex<AppInput>) {
    loop {
        let notification = match rx.recv() {
            Ok(Some(n)) => n,
            Ok(None) => continue,
            Err(e) => {
                eprintln!("virtual Go1: the MQTT broker's link closed: {e}");
                return;
            }
        };
        let Notification::Forward(forward) = notification else { continue };
        let (topic, payload) = (forward.publish.topic, forward.publish.payload);
        let mut input = input.lock().unwrap_or_else(|e| e.into_inner());
        match &topic[..] {
            t if t == mqtt::STICK_TOPIC.as_bytes() => match Stick::decode(&payload) {
                Ok(stick) => {
                    input.stick = stick;
                    input.stick_at = Some(Instant::now());
                }
                Err(_) => input.refused += 1,
            },
            t if t == mqtt::ACTION_TOPIC.as_bytes() => match Action::parse(&payload) {
                Some(action) => input.action = Some(action),
                None => {
                    input.refused += 1;
                    eprintln!(
                        "virtual Go1: ignored the action {:?} (not one the virtual dog plays)",
                        String::from_utf8_lossy(&payload[..payload.len().min(40)])
                    );
                }
            },
            t if mqtt::EXECUTING_TOPICS.iter().any(|e| e.as_bytes() == t) => {
                input.refused += 1;
                eprintln!(
                    "virtual Go1: WARNING: a client sent {} bytes to {}; the real dog would execute them, \
                     the virtual dog never does (ignored)",
                    payload.len(),
                    String::from_utf8_lossy(&topic)
                );
            }
            // Other controller topics (face lights and the like) change nothing here.
            _ => {}
        }
    }
}

/// `addr`, with a free port picked when it names port 0 (the broker cannot report the port it
/// bound).
fn free_address(addr: SocketAddr) -> io::Result<SocketAddr> {
    if addr.port() != 0 {
        return Ok(addr);
    }
    TcpListener::bind(addr)?.local_addr()
}

/// Wait until the broker accepts connections (it reports a failed bind only in its log).
fn wait_listening(addr: SocketAddr) -> io::Result<()> {
    let started = Instant::now();
    while started.elapsed() < BROKER_START {
        if TcpStream::connect_timeout(&addr, Duration::from_millis(200)).is_ok() {
            return Ok(());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Err(io::Error::new(io::ErrorKind::AddrNotAvailable, format!("the MQTT broker did not start listening on {addr}")))
}

fn broker_config(listen: SocketAddr) -> Config {
    let connections = ConnectionSettings {
        connection_timeout_ms: 5000,
        max_payload_size: 20 * 1024,
        max_inflight_count: 100,
        auth: None,
        external_auth: None,
        dynamic_filters: true,
    };
    let server =
        ServerSettings { name: "go1-mqtt".into(), listen, tls: None, next_connection_delay_ms: 1, connections };
    Config {
        router: RouterConfig {
            max_connections: 64,
            max_outgoing_packet_count: 200,
            max_segment_size: 1 << 20,
            max_segment_count: 4,
            ..RouterConfig::default()
        },
        v4: Some([("1".to_owned(), server)].into()),
        ..Config::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walking_actions_turn_the_stick_into_velocities_and_the_rest_into_modes() {
        let stick = Stick { lx: 0.5, rx: -0.25, ry: 0.9, ly: 0.2 };
        let walk = command_for(Some(Action::Walk), stick);
        assert_eq!((walk.mode, walk.gait_type), (mode::WALK, gait::TROT));
        assert!((walk.velocity[0] - 0.3).abs() < 1e-6 && (walk.velocity[1] + 0.5).abs() < 1e-6);
        assert!((walk.yaw_speed - 1.0).abs() < 1e-6, "rx − is a left turn: yaw +");
        assert!((command_for(Some(Action::Walk), Stick { ly: -1.0, ..Stick::ZERO }).velocity[0] + 1.1).abs() < 1e-6);
        assert_eq!(command_for(Some(Action::Run), stick).gait_type, gait::TROT_RUNNING);
        for (action, m) in [
            (Action::StandUp, mode::STAND_UP),
            (Action::StandDown, mode::STAND_DOWN),
            (Action::Damping, mode::DAMPING),
            (Action::RecoverStand, mode::RECOVERY),
            (Action::Stand, mode::FORCE_STAND),
        ] {
            let cmd = command_for(Some(action), stick);
            assert_eq!((cmd.mode, cmd.velocity, cmd.yaw_speed), (m, [0.0; 2], 0.0), "{action}");
        }
        assert_eq!(command_for(None, stick).mode, mode::IDLE);
    }
}
