//! The high-level driver's MQTT link to a consumer Go1 (Air, Pro), which ignores sport-mode
//! HighCmds and obeys the phone app's protocol instead ([`crate::mqtt`]).
//!
//! Each cycle the driver hands over the HighCmd it would have sent an EDU dog;
//! [`AppClient::carry`] turns it into what the app sends: the action when the wanted one changes
//! (again after every reconnection, since the broker keeps nothing), a centred stick before
//! leaving a walk, and while walking the stick at [`STICK_RATE_HZ`]. Actions go at QoS 1,
//! sticks at QoS 0, as the app does. Nothing is ever published to the topics the dog executes.
//!
//! A thread keeps the connection (rumqttc reconnects on its own) and keeps the dog's latest
//! `bms/state` and `firmware/version`. The broker's state is [`BrokerState`]: a broker that was
//! up and then fails (closed connection, missed keep-alive) is lost, a fault the driver reports.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rumqttc::{Client, Event, MqttOptions, Packet, QoS};

use crate::HighCmd;
use crate::high::{gait, mode};
use crate::mqtt::{self, Action, BmsState, FirmwareVersion, Stick};

/// Sticks a second while walking (the app sends 10; twice that keeps a dog whose stick times out
/// after half a second walking through a lost message or two).
pub const STICK_RATE_HZ: u32 = 20;
/// MQTT keep-alive: a broker that answers nothing for 1.5× this is lost.
pub const KEEP_ALIVE: Duration = Duration::from_secs(5);
/// Wait between two connection attempts.
const RETRY: Duration = Duration::from_millis(200);
/// Requests the client queues while the connection is down.
const QUEUE: usize = 64;

/// The broker as the driver sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BrokerState {
    /// Not connected yet; the last attempt's error, if any.
    Connecting(Option<String>),
    /// Connected.
    Up,
    /// Was up, then failed: why.
    Lost(String),
}

/// What the connection thread has learnt.
#[derive(Debug)]
struct Reported {
    state: BrokerState,
    /// Connections made so far (a new one means the dog must hear the action again).
    connections: u64,
    bms: Option<BmsState>,
    firmware: Option<FirmwareVersion>,
}

/// The driver's side of the MQTT link.
pub struct AppClient {
    broker: SocketAddr,
    client: Client,
    reported: Arc<Mutex<Reported>>,
    stop: Arc<AtomicBool>,
    /// The action last published, and the connection it went out on.
    sent: Option<(Action, u64)>,
    /// Cycles since the last stick.
    since_stick: u32,
    cycles_per_stick: u32,
}

impl AppClient {
    /// Connect (in the background) to the dog's broker; `period` is the driver's cycle.
    pub fn connect(broker: SocketAddr, period: Duration) -> std::io::Result<AppClient> {
        let id = format!("pawlink-{:06x}", std::process::id() & 0xFF_FFFF);
        let mut options = MqttOptions::new(id, broker.ip().to_string(), broker.port());
        options.set_keep_alive(KEEP_ALIVE).set_clean_session(true);
        let (client, connection) = Client::new(options, QUEUE);
        let reported = Arc::new(Mutex::new(Reported {
            state: BrokerState::Connecting(None),
            connections: 0,
            bms: None,
            firmware: None,
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let (thread_client, thread_reported, thread_stop) = (client.clone(), reported.clone(), stop.clone());
        std::thread::Builder::new()
            .name("go1-mqtt".into())
            .spawn(move || keep_connection(connection, &thread_client, &thread_reported, &thread_stop))?;
        let cycles_per_stick = (1.0 / (period.as_secs_f64() * f64::from(STICK_RATE_HZ))).round().max(1.0) as u32;
        Ok(AppClient { broker, client, reported, stop, sent: None, since_stick: 0, cycles_per_stick })
    }

    /// The broker's address.
    pub fn broker(&self) -> SocketAddr {
        self.broker
    }

    /// The broker's state now.
    pub fn state(&self) -> BrokerState {
        self.lock().state.clone()
    }

    /// The dog's latest battery frame.
    pub fn bms(&self) -> Option<BmsState> {
        self.lock().bms
    }

    /// The dog's latest firmware frame.
    pub fn firmware(&self) -> Option<FirmwareVersion> {
        self.lock().firmware
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Reported> {
        self.reported.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Carry one cycle's command to the dog (see the module's notes).
    pub fn carry(&mut self, cmd: &HighCmd) {
        let (state, connection) = {
            let reported = self.lock();
            (reported.state.clone(), reported.connections)
        };
        if state != BrokerState::Up {
            return;
        }
        let Some(action) = action_for(cmd) else { return };
        let walking = action == Action::Walk;
        if self.sent != Some((action, connection)) {
            if self.sent.is_some_and(|(a, _)| a == Action::Walk) && !walking {
                self.publish_stick(Stick::ZERO);
            }
            let _ = self.client.try_publish(mqtt::ACTION_TOPIC, QoS::AtLeastOnce, false, action.as_str());
            self.sent = Some((action, connection));
            self.since_stick = self.cycles_per_stick;
        }
        if walking {
            self.since_stick += 1;
            if self.since_stick >= self.cycles_per_stick {
                self.publish_stick(Stick::for_velocity(cmd.velocity[0], cmd.velocity[1], cmd.yaw_speed));
                self.since_stick = 0;
            }
        }
    }

    fn publish_stick(&self, stick: Stick) {
        // A full queue (the broker is slow) drops this stick; the next one follows in 50 ms.
        let _ = self.client.try_publish(mqtt::STICK_TOPIC, QoS::AtMostOnce, false, stick.encode().to_vec());
    }
}

impl Drop for AppClient {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.client.try_disconnect();
    }
}

/// The app's action for the sport-mode command an EDU dog would get (`None`: idle, send
/// nothing). Walking gaits other than the trot are not sent by pawlink.
pub fn action_for(cmd: &HighCmd) -> Option<Action> {
    match cmd.mode {
        mode::FORCE_STAND => Some(Action::Stand),
        mode::WALK if cmd.gait_type == gait::TROT => Some(Action::Walk),
        mode::STAND_UP => Some(Action::StandUp),
        mode::STAND_DOWN => Some(Action::StandDown),
        mode::DAMPING => Some(Action::Damping),
        mode::RECOVERY => Some(Action::RecoverStand),
        _ => None,
    }
}

/// Drive the connection until the driver goes, recording what the broker and the dog say.
fn keep_connection(
    mut connection: rumqttc::Connection,
    client: &Client,
    reported: &Mutex<Reported>,
    stop: &AtomicBool,
) {
    let set = |f: &dyn Fn(&mut Reported)| f(&mut reported.lock().unwrap_or_else(|e| e.into_inner()));
    while !stop.load(Ordering::Relaxed) {
        match connection.recv() {
            Ok(Ok(Event::Incoming(Packet::ConnAck(_)))) => {
                set(&|r| {
                    r.state = BrokerState::Up;
                    r.connections += 1;
                });
                for topic in [mqtt::BMS_TOPIC, mqtt::FIRMWARE_TOPIC] {
                    let _ = client.try_subscribe(topic, QoS::AtMostOnce);
                }
            }
            Ok(Ok(Event::Incoming(Packet::Publish(publish)))) => {
                let payload = &publish.payload[..];
                match &publish.topic[..] {
                    mqtt::BMS_TOPIC => {
                        if let Ok(bms) = BmsState::decode(payload) {
                            set(&|r| r.bms = Some(bms));
                        }
                    }
                    mqtt::FIRMWARE_TOPIC => {
                        if let Ok(firmware) = FirmwareVersion::decode(payload) {
                            set(&|r| r.firmware = Some(firmware));
                        }
                    }
                    _ => {}
                }
            }
            Ok(Ok(_)) => {}
            Ok(Err(e)) => {
                let why = e.to_string();
                set(&|r| {
                    r.state = match r.state {
                        BrokerState::Connecting(_) => BrokerState::Connecting(Some(why.clone())),
                        BrokerState::Up | BrokerState::Lost(_) => BrokerState::Lost(why.clone()),
                    }
                });
                std::thread::sleep(RETRY);
            }
            // Every client handle is gone: the driver has stopped.
            Err(_) => return,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sport_modes_map_to_the_apps_actions() {
        let cmd = |m: u8, g: u8| HighCmd { mode: m, gait_type: g, ..HighCmd::default() };
        assert_eq!(action_for(&cmd(mode::IDLE, 0)), None);
        assert_eq!(action_for(&cmd(mode::FORCE_STAND, 0)), Some(Action::Stand));
        assert_eq!(action_for(&cmd(mode::WALK, gait::TROT)), Some(Action::Walk));
        assert_eq!(action_for(&cmd(mode::WALK, gait::TROT_RUNNING)), None, "pawlink never runs the dog");
        assert_eq!(action_for(&cmd(mode::STAND_UP, 0)), Some(Action::StandUp));
        assert_eq!(action_for(&cmd(mode::STAND_DOWN, 0)), Some(Action::StandDown));
        assert_eq!(action_for(&cmd(mode::DAMPING, 0)), Some(Action::Damping));
        assert_eq!(action_for(&cmd(mode::RECOVERY, 0)), Some(Action::RecoverStand));
    }
}
