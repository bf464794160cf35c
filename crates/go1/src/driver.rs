//! The high-level driver: a 500 Hz UDP loop that sends HighCmd to the Go1's sport-mode
//! controller and turns its HighState into [`RobotSnapshot`]s, behind the same
//! [`RobotLink`] as the simulation.
//!
//! What it sends: `levelFlag` 0x00 (the vendor library initialises 0xEE, but on some Go1
//! firmware high-level commands only take effect with 0x00, as field reports and other SDKs
//! found), the plain CRC, and one command every 2 ms:
//!
//! | pawlink | HighCmd |
//! |---|---|
//! | stand up | mode 6 (stand up) until the body is up, then mode 1 (balanced stand); mode 8 (recovery stand) for a dog found fallen |
//! | lie down | mode 5 (stand down) |
//! | balance stand, hold pose | mode 1 (high level cannot freeze a transition midway) |
//! | body pose | mode 1 with `bodyHeight` and `euler` |
//! | walk | mode 2, trot gait, forward and side velocity and yaw speed |
//! | damp | mode 7 (damping) |
//!
//! A consumer Go1 (Air, Pro) ignores those commands: with [`DriverConfig::app_broker`] the
//! driver sends idle HighCmds (mode 0) only to keep the HighStates coming, and carries every
//! motion over the dog's MQTT broker as the phone app does ([`crate::app_client`]): stand up
//! `standUp` then `stand`, lie down `standDown` then `damping` once down, walk `walk` and the
//! stick, stop a centred stick then `stand`, damp `damping`. Until the first command it sends
//! no action at all (a booted dog is left as it is). A broker that was up and fails is a fault
//! like a lost link.
//!
//! While the link is connecting ([`crate::link`]: no states yet, or for less than a second) it
//! sends what a lost link gets and reports no fault; the snapshot says `connecting`. On its
//! own it stops the robot when the link is lost (up, then no valid state for 100 ms: mode 1),
//! when the front range sensor sees an obstacle closer than 0.3 m while walking forward
//! (mode 1), and when a state holds values no healthy robot reports or the trunk of a commanded
//! dog rolls or pitches past 0.9 rad outside a recovery stand (mode 7); each is reported as the
//! snapshot's fault until the next command.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use pawlink_protocol::{BaseState, Health, JointState, LinkState};
use pawlink_robot::{Activity, BackendEnd, RobotCommand, RobotLink, RobotSnapshot, Worker};

use crate::CrcForm;
use crate::app_client::{AppClient, BrokerState};
use crate::high::{HIGH_STATE_LENGTH, HighCmd, HighState, gait, mode};
use crate::link::LinkWatch;
pub use crate::link::{LinkStats, STATE_TIMEOUT};
use crate::pace::Pacer;
use crate::realtime::Scheduling;

/// Control period, s.
pub const PERIOD: Duration = Duration::from_millis(2);
/// Body height above which a stand-up counts as done, m.
const STOOD_UP: f32 = 0.26;
/// Body height below which a stand-down counts as done, m.
const LAID_DOWN: f32 = 0.15;
/// A transition that has not reached its height by then counts as done anyway, s.
const TRANSITION_LIMIT: f64 = 4.0;
/// The same for a recovery stand, which rights a fallen dog first, s.
const RECOVERY_LIMIT: f64 = 10.0;
/// Roll or pitch beyond which the dog counts as fallen: a stand-up is then a recovery stand
/// (mode 8), rad.
const FALLEN: f64 = pawlink_robot::righting::FALLEN;
/// Forward walking stops when the front range sensor reads less than this, m.
pub const OBSTACLE_STOP: f32 = 0.3;
/// Cycles over which the link loss is counted (one second).
const LOSS_WINDOW: usize = 500;

/// Why the driver stopped the robot on its own.
#[derive(Debug, Clone, PartialEq)]
enum SafetyStop {
    /// Something close ahead while walking forward: stand.
    Obstacle(f32),
    /// The robot reported values no healthy robot reports: damp.
    BadState(String),
    /// The trunk rolled or pitched past [`FALLEN`] (roll, pitch) outside a recovery stand: damp.
    Fell([f32; 2]),
}

/// Check a state for values no healthy robot reports.
pub fn check_state(state: &HighState) -> Result<(), String> {
    crate::safety::check_body(&state.imu, &state.motors)?;
    if !(state.body_height.is_finite() && (-0.1..1.0).contains(&state.body_height)) {
        return Err(format!("body height {} m", state.body_height));
    }
    Ok(())
}

/// Where the robot is and how to reach it.
#[derive(Debug, Clone, Copy)]
pub struct DriverConfig {
    /// The robot's high-level controller (192.168.123.161:8082 on the robot's network).
    pub robot: SocketAddr,
    /// Local address to send from and receive on.
    pub local: SocketAddr,
    /// `levelFlag` of the commands.
    pub level_flag: u8,
    /// Ask for real-time scheduling of the 500 Hz loop ([`crate::realtime`]).
    pub realtime: bool,
    /// A consumer Go1's MQTT broker (the dog's 192.168.12.1:1883): motions go there, not in
    /// the HighCmds. `None`: an EDU dog, driven by HighCmd.
    pub app_broker: Option<SocketAddr>,
}

/// A running driver thread; dropping it stops the thread (after one damping command).
pub type DriverHandle = Worker;

/// Start the driver thread; also says how its loop is scheduled.
pub fn spawn(config: DriverConfig) -> io::Result<(RobotLink, DriverHandle, Scheduling)> {
    let socket = UdpSocket::bind(config.local)?;
    socket.connect(config.robot)?;
    socket.set_nonblocking(true)?;
    let (link, end) = pawlink_robot::link();
    let app = config.app_broker.map(|broker| AppClient::connect(broker, PERIOD)).transpose()?;
    let driver = Driver::new(config, socket, end, app);
    let (worker, scheduling) = crate::realtime::spawn_loop("go1-high", config.realtime, move |stop| driver.run(stop))?;
    Ok((link, worker, scheduling))
}

struct Driver {
    config: DriverConfig,
    socket: UdpSocket,
    end: BackendEnd,
    started: Instant,
    command: Option<RobotCommand>,
    command_since: f64,
    /// The stand-up under way found the dog fallen: it is a recovery stand (mode 8).
    recovering: bool,
    commands_applied: u64,
    latency: Option<Duration>,
    state: Option<HighState>,
    link: LinkWatch,
    counters: LinkStats,
    safety_stop: Option<SafetyStop>,
    /// For each of the last cycles, whether a valid state came in.
    answered: std::collections::VecDeque<bool>,
    /// A consumer Go1's MQTT link, which carries the motions.
    app: Option<AppClient>,
}

impl Driver {
    fn new(config: DriverConfig, socket: UdpSocket, end: BackendEnd, app: Option<AppClient>) -> Self {
        Driver {
            config,
            socket,
            end,
            started: Instant::now(),
            command: None,
            command_since: 0.0,
            recovering: false,
            commands_applied: 0,
            latency: None,
            state: None,
            link: LinkWatch::new(Instant::now()),
            counters: LinkStats::default(),
            safety_stop: None,
            answered: std::collections::VecDeque::with_capacity(LOSS_WINDOW),
            app,
        }
    }

    fn now(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    fn run(mut self, stop: &AtomicBool) {
        let mut pacer = Pacer::new(PERIOD);
        while !stop.load(Ordering::Relaxed) {
            self.receive();
            if self.recovering && self.activity() == Activity::Holding {
                // Up again: from now on a fall is a fall.
                self.recovering = false;
            }
            loop {
                match self.end.commands.try_recv() {
                    Ok(stamped) => {
                        // A new command from the arbiter (after RESET) lifts the driver's own stop.
                        self.safety_stop = None;
                        self.command = Some(stamped.command);
                        self.command_since = self.now();
                        self.recovering = stamped.command == RobotCommand::StandUp && self.fallen();
                        self.commands_applied += 1;
                        self.latency = Some(stamped.received_at.elapsed());
                    }
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => return self.shut_down(),
                }
            }
            let mut cmd = self.high_cmd();
            if self.app.is_some() {
                let motion = self.app_motion(&cmd);
                if let Some(app) = self.app.as_mut() {
                    app.carry(&motion);
                }
                // The dog ignores the motion fields; idle frames keep its HighStates coming.
                cmd = HighCmd { header: cmd.header, ..HighCmd::default() };
            }
            if self.socket.send(&cmd.encode(CrcForm::Plain)).is_ok() {
                self.counters.sent += 1;
            }
            self.end.publish(&self.snapshot());
            pacer.wait();
        }
        self.shut_down();
    }

    /// What a consumer Go1 is to do this cycle: as an EDU dog, but nothing before the first
    /// command, and a laid-down dog goes limp (`standDown` leaves its motors stiff).
    fn app_motion(&self, cmd: &HighCmd) -> HighCmd {
        match self.command {
            None => HighCmd { mode: mode::IDLE, ..*cmd },
            Some(RobotCommand::LieDown) if cmd.mode == mode::STAND_DOWN && self.activity() == Activity::Holding => {
                HighCmd { mode: mode::DAMPING, ..*cmd }
            }
            Some(_) => *cmd,
        }
    }

    /// The MQTT broker of a consumer Go1, unless it is up (always `Up` for an EDU dog).
    fn broker_state(&self) -> BrokerState {
        self.app.as_ref().map_or(BrokerState::Up, AppClient::state)
    }

    /// Leave the robot damped when the driver stops.
    fn shut_down(&mut self) {
        if let Some(app) = self.app.as_mut() {
            app.carry(&HighCmd { mode: mode::DAMPING, ..HighCmd::default() });
        }
        let damp = HighCmd {
            mode: mode::DAMPING,
            header: crate::Header::with_level(self.config.level_flag),
            ..HighCmd::default()
        };
        let _ = self.socket.send(&damp.encode(CrcForm::Plain));
    }

    fn receive(&mut self) {
        let before = self.counters.received;
        self.receive_all();
        if self.answered.len() == LOSS_WINDOW {
            self.answered.pop_front();
        }
        self.answered.push_back(self.counters.received > before);
    }

    fn receive_all(&mut self) {
        let mut buf = [0u8; HIGH_STATE_LENGTH + 64];
        loop {
            match self.socket.recv(&mut buf) {
                Ok(n) => match HighState::decode(&buf[..n]) {
                    Ok((state, _)) => {
                        self.counters.received += 1;
                        match check_state(&state) {
                            Ok(()) => {
                                self.state = Some(state);
                                self.link.state_arrived(Instant::now());
                                self.check_obstacle(&state);
                                self.check_fall(&state);
                            }
                            Err(why) => self.safety_stop = Some(SafetyStop::BadState(why)),
                        }
                    }
                    Err(_) => self.counters.refused += 1,
                },
                // Nothing more now, or the robot's port is closed (ICMP refused): both just mean
                // no state this cycle; the timeout below notices a lasting silence.
                Err(_) => return,
            }
        }
    }

    fn check_obstacle(&mut self, state: &HighState) {
        let forward = matches!(self.command, Some(RobotCommand::Walk { vx, .. }) if vx > 0.0);
        // A consumer Go1 also reports its obstacles in the firmware frame (once a second, in
        // cm, 255 for none): the nearer of the two readings counts.
        let app_front = self.app.as_ref().and_then(AppClient::firmware).and_then(|f| f.obstacles).map(|o| o[0]);
        let app_front =
            app_front.filter(|&cm| cm != crate::mqtt::NO_OBSTACLE).map_or(f32::INFINITY, |cm| f32::from(cm) / 100.0);
        let front = state.range_obstacle[0].min(app_front);
        if forward && self.safety_stop.is_none() && front.is_finite() && front < OBSTACLE_STOP {
            self.safety_stop = Some(SafetyStop::Obstacle(front));
        }
    }

    /// A commanded dog that falls is damped, as the simulation does; not while it is damped
    /// already, never commanded, or righting itself in a recovery stand.
    fn check_fall(&mut self, state: &HighState) {
        let moving = !matches!(self.command, None | Some(RobotCommand::Damp));
        let righting = self.recovering && self.command == Some(RobotCommand::StandUp);
        if moving && !righting && self.safety_stop.is_none() && self.fallen() {
            self.safety_stop = Some(SafetyStop::Fell([state.imu.rpy[0], state.imu.rpy[1]]));
        }
    }

    /// No steady states yet (the robot may still be starting), or no broker yet.
    fn connecting(&self) -> bool {
        self.link.state() == LinkState::Connecting || matches!(self.broker_state(), BrokerState::Connecting(_))
    }

    /// The HighStates stopped, or a consumer Go1's broker failed.
    fn link_lost(&self) -> bool {
        self.link.lost(Instant::now()) || matches!(self.broker_state(), BrokerState::Lost(_))
    }

    fn body_height(&self) -> f32 {
        self.state.map_or(0.0, |s| s.body_height)
    }

    /// Before pawlink's first command, whether the dog reports itself standing in sport mode:
    /// not damping or standing down, and its body at least [`STOOD_UP`] high (a booted Go1
    /// stands; one switched to damping with the remote lies).
    fn found_standing(&self) -> bool {
        self.state.is_some_and(|s| !matches!(s.mode, mode::DAMPING | mode::STAND_DOWN) && s.body_height >= STOOD_UP)
    }

    /// Whether the dog reports its trunk rolled or pitched past [`FALLEN`].
    fn fallen(&self) -> bool {
        self.state.is_some_and(|s| s.imu.rpy.iter().take(2).any(|a| f64::from(a.abs()) > FALLEN))
    }

    /// How far the current command has got. Before the first command: holding for a dog that
    /// stands by itself ([`Self::found_standing`]), damped otherwise.
    fn activity(&self) -> Activity {
        let elapsed = self.now() - self.command_since;
        match self.command {
            None if self.found_standing() => Activity::Holding,
            None | Some(RobotCommand::Damp) => Activity::Damped,
            Some(RobotCommand::Walk { .. }) => Activity::Walking,
            Some(RobotCommand::StandUp) if self.body_height() < STOOD_UP && elapsed < self.transition_limit() => {
                Activity::Transition
            }
            Some(RobotCommand::LieDown) if self.body_height() > LAID_DOWN && elapsed < TRANSITION_LIMIT => {
                Activity::Transition
            }
            Some(_) => Activity::Holding,
        }
    }

    /// How long the current transition may take before it counts as done.
    fn transition_limit(&self) -> f64 {
        if self.recovering { RECOVERY_LIMIT } else { TRANSITION_LIMIT }
    }

    /// The command to send this cycle.
    fn high_cmd(&self) -> HighCmd {
        let mut cmd = HighCmd { header: crate::Header::with_level(self.config.level_flag), ..HighCmd::default() };
        match self.safety_stop {
            Some(SafetyStop::BadState(_) | SafetyStop::Fell(_)) => {
                cmd.mode = mode::DAMPING;
                return cmd;
            }
            Some(SafetyStop::Obstacle(_)) => {
                cmd.mode = mode::FORCE_STAND;
                return cmd;
            }
            None => {}
        }
        if self.link_lost() || self.connecting() {
            // No news from the robot: ask it to stand still rather than carry on. A dog never
            // commanded is left as it is (idle): a booted Go1 stands, and damping would drop it.
            cmd.mode = match self.command {
                None => mode::IDLE,
                Some(RobotCommand::Damp) => mode::DAMPING,
                Some(RobotCommand::LieDown) => mode::STAND_DOWN,
                Some(_) => mode::FORCE_STAND,
            };
            return cmd;
        }
        match self.command {
            None => cmd.mode = mode::IDLE,
            Some(RobotCommand::Damp) => cmd.mode = mode::DAMPING,
            Some(RobotCommand::LieDown) => cmd.mode = mode::STAND_DOWN,
            Some(RobotCommand::StandUp) if self.activity() == Activity::Transition => {
                cmd.mode = if self.recovering { mode::RECOVERY } else { mode::STAND_UP };
            }
            // Sport mode has no joint-level gestures (the server does not send one to this
            // driver): should one arrive, the robot keeps standing.
            Some(
                RobotCommand::StandUp | RobotCommand::BalanceStand | RobotCommand::HoldPose | RobotCommand::Gesture(_),
            ) => {
                cmd.mode = mode::FORCE_STAND;
            }
            Some(RobotCommand::BodyPose { height, rpy }) => {
                cmd.mode = mode::FORCE_STAND;
                cmd.body_height = height as f32;
                cmd.euler = rpy.map(|a| a as f32);
            }
            Some(RobotCommand::Walk { vx, vy, yaw_rate }) => {
                cmd.mode = mode::WALK;
                cmd.gait_type = gait::TROT;
                cmd.velocity = [vx as f32, vy as f32];
                cmd.yaw_speed = yaw_rate as f32;
            }
        }
        cmd
    }

    fn snapshot(&self) -> RobotSnapshot {
        let stop = self.safety_stop.as_ref().map(|stop| match stop {
            SafetyStop::Obstacle(range) => format!("obstacle {range:.2} m ahead: forward walking stopped"),
            SafetyStop::BadState(why) => format!("out-of-range state from the Go1 ({why}): motors damped"),
            SafetyStop::Fell([roll, pitch]) => {
                format!("fall detected (roll {roll:.2} rad, pitch {pitch:.2} rad): motors damped")
            }
        });
        let now = Instant::now();
        let c = self.counters;
        let broker = self.broker_state();
        let link = if self.link.lost(now) {
            Some(format!(
                "no valid state from the Go1 for {} ms (received {}, refused {})",
                self.link.silence(now).unwrap_or_default().as_millis(),
                c.received,
                c.refused
            ))
        } else if let BrokerState::Lost(why) = &broker {
            let at = self.config.app_broker.map_or_else(String::new, |a| format!(" at {a}"));
            Some(format!("the Go1's MQTT broker{at} is lost ({why}): motions cannot reach the dog"))
        } else {
            None
        };
        let mut snapshot = RobotSnapshot {
            t: self.now(),
            command: self.command,
            activity: self.activity(),
            fault: stop.or(link),
            commands_applied: self.commands_applied,
            last_command_latency: self.latency,
            link: if self.connecting() { LinkState::Connecting } else { self.link.state() },
            link_note: self.link.note(now, self.config.robot, c),
            reported_model: self.app.as_ref().and_then(AppClient::firmware).map(|f| f.model.product_name()),
            ..RobotSnapshot::default()
        };
        if let (BrokerState::Connecting(why), Some(at)) = (&broker, self.config.app_broker) {
            let why = why.as_deref().map_or_else(String::new, |w| format!(" ({w})"));
            snapshot.link_note = Some(format!("waiting for the Go1's MQTT broker at {at}{why}"));
        }
        if let Some(state) = &self.state {
            snapshot.base = base_state(state);
            snapshot.joints = joint_state(state);
            snapshot.foot_force = state.foot_force.map(f64::from);
            snapshot.health = health(state);
        }
        // A consumer Go1's battery frame is the fuller account; its firmware frame's first
        // twelve temperatures are the leg motors'.
        if let Some(bms) = self.app.as_ref().and_then(AppClient::bms) {
            snapshot.health.battery_percent = Some(f64::from(bms.charge_percent));
            snapshot.health.battery_voltage = Some(bms.pack_voltage());
            snapshot.health.battery_temperature_c = bms.bq_ntc_c.iter().max().map(|&t| f64::from(t));
        }
        if let Some(hottest) = self
            .app
            .as_ref()
            .and_then(AppClient::firmware)
            .and_then(|f| f.temperatures_c)
            .and_then(|t| t.iter().take(12).max().copied())
        {
            let reported = snapshot.health.motor_temperature_max_c.unwrap_or(f64::NEG_INFINITY);
            snapshot.health.motor_temperature_max_c = Some(reported.max(f64::from(hottest)));
        }
        if !self.answered.is_empty() {
            let lost = self.answered.iter().filter(|&&a| !a).count();
            snapshot.health.link_loss_percent = Some(100.0 * lost as f64 / self.answered.len() as f64);
        }
        snapshot
    }
}

/// Base pose and velocity from a HighState: odometry position with the body height as z, IMU
/// orientation, body-frame velocity turned into the world frame by the yaw.
pub fn base_state(state: &HighState) -> BaseState {
    let q = state.imu.quaternion.map(f64::from);
    let rpy = state.imu.rpy.map(f64::from);
    let (s, c) = rpy[2].sin_cos();
    let [vx, vy, vz] = state.velocity.map(f64::from);
    BaseState {
        pos: [f64::from(state.position[0]), f64::from(state.position[1]), f64::from(state.body_height)],
        quat: q,
        rpy,
        vel: [c * vx - s * vy, s * vx + c * vy, vz],
        gyro: state.imu.gyroscope.map(f64::from),
    }
}

/// Battery and temperatures from a HighState.
pub fn health(state: &HighState) -> Health {
    health_of(&state.bms, &state.motors)
}

/// Battery and temperatures from the battery state and the motor states (both levels carry them).
pub fn health_of(bms: &crate::common::Bms, motors: &[crate::common::MotorState]) -> Health {
    let cells: Vec<u16> = bms.cell_vol_mv.iter().copied().filter(|&v| v > 0).collect();
    Health {
        battery_percent: Some(f64::from(bms.soc)),
        battery_voltage: (!cells.is_empty()).then(|| cells.iter().map(|&v| f64::from(v)).sum::<f64>() / 1000.0),
        battery_temperature_c: bms.bq_ntc.iter().max().map(|&t| f64::from(t)),
        motor_temperature_max_c: motors.iter().take(12).map(|m| m.temperature).max().map(f64::from),
        link_loss_percent: None,
    }
}

/// Joint states from the first 12 motor slots.
pub fn joint_state(state: &HighState) -> JointState {
    let mut joints = JointState::default();
    for (i, m) in state.motors.iter().take(12).enumerate() {
        joints.q[i] = f64::from(m.q);
        joints.dq[i] = f64::from(m.dq);
        joints.tau[i] = f64::from(m.tau_est);
    }
    joints
}

#[cfg(test)]
mod tests {
    use super::*;

    fn healthy() -> HighState {
        let mut state = HighState::default();
        state.imu.quaternion = [1.0, 0.0, 0.0, 0.0];
        state.body_height = 0.3;
        state
    }

    #[test]
    fn healthy_states_pass_and_broken_ones_are_named() {
        assert_eq!(check_state(&healthy()), Ok(()));
        let mut nan = healthy();
        nan.imu.quaternion[2] = f32::NAN;
        assert!(check_state(&nan).unwrap_err().contains("quaternion"));
        let mut joint = healthy();
        joint.motors[4].q = 40.0;
        assert!(check_state(&joint).unwrap_err().contains("joint 4"));
        let mut height = healthy();
        height.body_height = f32::INFINITY;
        assert!(check_state(&height).unwrap_err().contains("body height"));
    }

    #[test]
    fn base_velocity_is_turned_into_the_world_frame() {
        let mut state = healthy();
        state.imu.rpy = [0.0, 0.0, std::f32::consts::FRAC_PI_2];
        state.velocity = [0.5, 0.0, 0.0];
        let base = base_state(&state);
        assert!(base.vel[0].abs() < 1e-6 && (base.vel[1] - 0.5).abs() < 1e-6, "{:?}", base.vel);
    }
}
