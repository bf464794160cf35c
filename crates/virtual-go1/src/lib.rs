//! A virtual Go1: it listens where the robot's sport-mode controller listens, answers every
//! HighCmd with a HighState (sealed with the encrypted CRC the vendor's library expects) from
//! the MuJoCo simulation at 500 Hz, and emulates the sport modes with the simulated Go1's own
//! behaviours (`modes.rs`: stand up and down, body height and attitude, trot with side steps and
//! gaits, recovery stand, damping). In high level, low-level frames (levelFlag 0xFF) are
//! ignored, as the real robot ignores them; started in joint mode ([`Level::Low`]) it answers
//! LowCmds with LowStates instead, its motors following each LowCmd's PD targets (`motors.rs`),
//! and can be hung in the air ([`VirtualConfig::hung`]). As a consumer Go1 (Air, Pro: [`VirtualConfig::app_link`]) it runs an MQTT
//! broker and obeys the phone app's actions and sticks instead ([`app_link`]), still answering
//! HighCmds with HighStates but ignoring their motion fields. Faults can be injected to test the driver: packet loss, delay, corrupted
//! CRCs and silence.
//!
//! The loop keeps a 2 ms deadline (not a sleep after its work) and sends one state every
//! cycle. Should it fall behind (a loaded machine), it steps the simulation at most
//! [`CATCH_UP_STEPS`] times a cycle and lets the robot's clock slip rather than go quiet while
//! it catches up; a state that leaves over [`LATE_WARNING`] after the one before is reported on
//! standard error. It can run under real-time scheduling ([`realtime`]), as a real Go1's loop
//! has a computer of its own.

pub mod app_link;
mod faults;
mod modes;
mod motors;
mod state;

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use pawlink_go1::low_driver::damping;
use pawlink_go1::pace::Pacer;
use pawlink_go1::{CrcForm, DecodeError, HIGH_CMD_LENGTH, HighCmd, LOW_CMD_LENGTH, LowCmd};
use pawlink_robot::Worker;
use pawlink_sim::{PhysicsParams, SimulatedGo1};

pub use faults::Faults;
use faults::Outbox;
use modes::ModeEmulator;
use pawlink_go1::realtime;
pub use pawlink_go1::realtime::Scheduling;

/// The robot's control period.
const PERIOD: Duration = Duration::from_millis(2);
/// Most simulation steps in one cycle when the loop has fallen behind (10 ms of robot time);
/// beyond that the robot's clock slips.
pub const CATCH_UP_STEPS: usize = 5;
/// A gap between two states this long is reported (half the driver's link deadline).
pub const LATE_WARNING: Duration = Duration::from_millis(50);

/// Which controller the robot listens to. Like the real Go1 it is in one level at a time; the
/// switch stands for the remote control's key sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Sport mode: HighCmd on the high address.
    High,
    /// Joint control: LowCmd on the low address.
    Low,
}

/// How the dog is found when the virtual Go1 starts. The library's default is lying, which the
/// tests of stand-ups want; `pawlink virtual-go1` starts standing, as a booted Go1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Start {
    /// Lying on the floor, motors damped (as after the remote's switch to a level).
    #[default]
    Lying,
    /// Standing and balancing in sport mode, as a booted Go1 (joint mode still starts damped).
    Standing,
    /// On its right side, motors damped, as after a fall (for mode 8, the recovery stand).
    OnSide,
}

/// Height the trunk is held at when hung, m.
pub const HUNG_HEIGHT: f64 = 0.5;

/// Base height of the standing start, m.
const STANDING_BASE_HEIGHT: f64 = 0.31;

/// What the virtual dog is doing and what its link has carried so far (`--status-every`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Status {
    /// Robot time, s.
    pub t: f64,
    /// The level it is in (`None` before the loop's first cycle).
    pub level: Option<Level>,
    /// The sport mode HighState reports.
    pub mode: u8,
    /// Base position in the world, m.
    pub position: [f64; 3],
    /// Roll, pitch and yaw, rad.
    pub rpy: [f64; 3],
    /// Commands of the current level decoded and obeyed.
    pub commands_in: u64,
    /// States sent.
    pub states_out: u64,
    /// Frames of a command's length refused for their CRC.
    pub crc_errors: u64,
    /// A consumer Go1's MQTT messages refused or ignored (bad sticks, unknown actions, code to
    /// execute).
    pub app_ignored: u64,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let level = match self.level {
            Some(Level::High) => "sport mode",
            Some(Level::Low) => "joint mode",
            None => "starting",
        };
        let [x, y, height] = self.position;
        let [roll, pitch, yaw] = self.rpy;
        write!(
            f,
            "virtual Go1 t {:.2} s, {level}, mode {}: at ({x:.2}, {y:.2}) m, body height {height:.3} m, \
             roll {roll:.3} pitch {pitch:.3} yaw {yaw:.3} rad; {} commands in, {} states out, {} CRC errors",
            self.t, self.mode, self.commands_in, self.states_out, self.crc_errors
        )
    }
}

/// How to start a virtual Go1.
#[derive(Debug, Clone, Copy)]
pub struct VirtualConfig {
    /// Where the sport-mode controller listens (the robot's 192.168.123.161:8082).
    pub high: SocketAddr,
    /// Where the motor controller listens (the robot's 192.168.123.10:8007).
    pub low: SocketAddr,
    /// The simulated body.
    pub physics: PhysicsParams,
    /// Link faults to inject.
    pub faults: Faults,
    /// The level it starts in.
    pub level: Level,
    /// How the dog is found at start.
    pub start: Start,
    /// Hung in a stand: the trunk held in the air at [`HUNG_HEIGHT`], legs free (the vendor
    /// runs its low-level examples so).
    pub hung: bool,
    /// Ask for real-time scheduling of the control loop ([`pawlink_go1::realtime`]).
    pub realtime: bool,
    /// Answer the first state only this long after the first command arrives, as a robot
    /// that is still starting (zero: at once).
    pub first_state_after: Duration,
    /// Play a consumer Go1 (Air, Pro): motions come over MQTT from this broker, not HighCmd.
    pub app_link: Option<app_link::AppLinkConfig>,
}

impl Default for VirtualConfig {
    fn default() -> Self {
        VirtualConfig {
            high: SocketAddr::from(([127, 0, 0, 1], 0)),
            low: SocketAddr::from(([127, 0, 0, 1], 0)),
            physics: PhysicsParams::default(),
            faults: Faults::default(),
            level: Level::High,
            start: Start::Lying,
            hung: false,
            realtime: false,
            first_state_after: Duration::ZERO,
            app_link: None,
        }
    }
}

/// Settings the tests (or a local switch) may change while it runs.
#[derive(Debug, Clone, Copy)]
struct Controls {
    faults: Faults,
    level: Level,
}

/// A running virtual Go1; dropping it stops it.
pub struct VirtualGo1 {
    high: SocketAddr,
    low: SocketAddr,
    mqtt: Option<SocketAddr>,
    controls: Arc<Mutex<Controls>>,
    status: Arc<Mutex<Status>>,
    scheduling: Scheduling,
    worker: Worker,
}

fn bind(addr: SocketAddr) -> io::Result<UdpSocket> {
    let socket = UdpSocket::bind(addr)?;
    socket.set_nonblocking(true)?;
    Ok(socket)
}

impl VirtualGo1 {
    /// Start listening (port 0 picks free ports).
    pub fn spawn(config: VirtualConfig) -> io::Result<VirtualGo1> {
        let sockets = [bind(config.high)?, bind(config.low)?];
        let (high, low) = (sockets[0].local_addr()?, sockets[1].local_addr()?);
        let mut robot = SimulatedGo1::new(config.physics).map_err(io::Error::other)?;
        match config.start {
            Start::Lying => {}
            Start::Standing => {
                robot.place_standing(STANDING_BASE_HEIGHT, &pawlink_robot::poses::stand_pose());
                robot.apply(pawlink_robot::RobotCommand::BalanceStand);
            }
            Start::OnSide => robot.place_fallen(std::f64::consts::FRAC_PI_2),
        }
        if config.hung {
            robot.hang(HUNG_HEIGHT);
        }
        let app = config.app_link.map(app_link::AppLink::start).transpose()?;
        let mqtt = app.as_ref().map(app_link::AppLink::addr);
        let controls = Arc::new(Mutex::new(Controls { faults: config.faults, level: config.level }));
        let status = Arc::new(Mutex::new(Status::default()));
        let (thread_controls, thread_status) = (controls.clone(), status.clone());
        let (worker, scheduling) = realtime::spawn_loop("virtual-go1", config.realtime, move |stop| {
            let shared = Shared { controls: &thread_controls, status: &thread_status };
            run(sockets, robot, app, shared, config.first_state_after, stop)
        })?;
        Ok(VirtualGo1 { high, low, mqtt, controls, status, scheduling, worker })
    }

    /// How its control loop is scheduled.
    pub fn scheduling(&self) -> &Scheduling {
        &self.scheduling
    }

    /// The sport-mode (high-level) address.
    pub fn high_addr(&self) -> SocketAddr {
        self.high
    }

    /// The motor-controller (low-level) address.
    pub fn low_addr(&self) -> SocketAddr {
        self.low
    }

    /// Where its MQTT broker listens (a consumer Go1 only).
    pub fn mqtt_addr(&self) -> Option<SocketAddr> {
        self.mqtt
    }

    /// Change the injected faults.
    pub fn set_faults(&self, faults: Faults) {
        self.controls.lock().unwrap_or_else(|e| e.into_inner()).faults = faults;
    }

    /// Switch the level, as the remote control's key sequence does on the robot.
    pub fn set_level(&self, level: Level) {
        self.controls.lock().unwrap_or_else(|e| e.into_inner()).level = level;
    }

    /// What it is doing now, and its link's counters.
    pub fn status(&self) -> Status {
        *self.status.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Whether its loop is still running.
    pub fn is_running(&self) -> bool {
        self.worker.is_running()
    }

    /// Serve until the thread ends.
    pub fn wait(self) {
        self.worker.wait();
    }
}

/// What arrived on one socket this cycle: the latest valid command and its sender. `decode`
/// gives `Ok(None)` for a frame of the other level (dropped); a frame refused for its CRC is
/// counted in `crc_errors`.
fn drain<T>(
    socket: &UdpSocket,
    length: usize,
    decode: impl Fn(&[u8]) -> Result<Option<T>, DecodeError>,
    crc_errors: &mut u64,
) -> Option<(T, SocketAddr)> {
    let mut buf = [0u8; 2048];
    let mut latest = None;
    while let Ok((n, from)) = socket.recv_from(&mut buf) {
        if n != length {
            continue;
        }
        match decode(&buf[..n]) {
            Ok(Some(cmd)) => latest = Some((cmd, from)),
            Ok(None) => {}
            Err(DecodeError::BadCrc { .. }) => *crc_errors += 1,
            Err(_) => {}
        }
    }
    latest
}

/// What the loop shares with its owner.
struct Shared<'a> {
    controls: &'a Mutex<Controls>,
    status: &'a Mutex<Status>,
}

/// Warns on standard error when a cycle reaches its state late, so that a link the driver
/// found lost can be told from a robot that was not scheduled.
struct Punctuality {
    last: Option<Instant>,
}

impl Punctuality {
    fn cycle_done(&mut self, now: Instant, slipped: f64) {
        if let Some(gap) = self.last.map(|at| now.saturating_duration_since(at))
            && gap > LATE_WARNING
        {
            eprintln!(
                "virtual Go1: a state was due {} ms after the one before, not {} ms (the loop was held up); \
                 robot clock {slipped:.3} s behind the wall clock",
                gap.as_millis(),
                PERIOD.as_millis(),
            );
        }
        self.last = Some(now);
    }
}

/// Cycles between two firmware and battery frames of a consumer Go1 (one second).
const APP_STATE_EVERY: u64 = 500;

fn run(
    sockets: [UdpSocket; 2],
    mut robot: SimulatedGo1,
    mut app: Option<app_link::AppLink>,
    shared: Shared<'_>,
    first_state_after: Duration,
    stop: &AtomicBool,
) {
    let [high_socket, low_socket] = sockets;
    let mut emulator = ModeEmulator::default();
    let mut outbox = Outbox::default();
    let (mut high_peer, mut low_peer) = (None, None);
    let mut low_cmd: Option<LowCmd> = None;
    let mut rng = faults::Rng::new(0x5EED);
    let mut pacer = Pacer::new(PERIOD);
    let mut punctuality = Punctuality { last: None };
    // Robot time runs with the wall clock, less what it slipped while the loop was behind.
    let start = Instant::now();
    let sim_start = robot.time();
    let mut slipped = 0.0;
    let mut first_command_at: Option<Instant> = None;
    let mut level = Level::High;
    let mut status = Status::default();
    let mut cycle: u64 = 0;
    while !stop.load(Ordering::Relaxed) {
        let now = *shared.controls.lock().unwrap_or_else(|e| e.into_inner());
        if now.level != level {
            // Entering either level, the motors start out damped, as after the remote's switch.
            level = now.level;
            low_cmd = None;
            emulator = ModeEmulator::default();
            robot.apply(pawlink_robot::RobotCommand::Damp);
        }
        // Frames for the other level are read and dropped, as the robot ignores them.
        let high = drain(
            &high_socket,
            HIGH_CMD_LENGTH,
            |b| HighCmd::decode(b).map(|(c, _)| Some(c).filter(|c| c.header.level_flag != pawlink_go1::LOW_LEVEL)),
            &mut status.crc_errors,
        );
        let low = drain(
            &low_socket,
            LOW_CMD_LENGTH,
            |b| LowCmd::decode(b).map(|(c, _)| Some(c).filter(|c| c.header.level_flag == pawlink_go1::LOW_LEVEL)),
            &mut status.crc_errors,
        );
        match level {
            // A consumer Go1 answers HighCmds but takes its motions from the app's MQTT link.
            Level::High if app.is_some() => {
                if let Some((_, from)) = high {
                    status.commands_in += 1;
                    high_peer = Some(from);
                }
                let cmd = app.as_ref().map(|a| a.command(Instant::now())).unwrap_or_default();
                if let Some(command) = emulator.on_command(&cmd, &robot.snapshot()) {
                    robot.apply(command);
                }
            }
            Level::High => {
                if let Some((cmd, from)) = high {
                    status.commands_in += 1;
                    high_peer = Some(from);
                    if let Some(command) = emulator.on_command(&cmd, &robot.snapshot()) {
                        robot.apply(command);
                    }
                    robot.set_swing_height(emulator.swing_height());
                }
            }
            Level::Low => {
                if let Some((cmd, from)) = low {
                    status.commands_in += 1;
                    low_peer = Some(from);
                    low_cmd = Some(cmd);
                }
            }
        }
        if high_peer.is_some() || low_peer.is_some() {
            first_command_at.get_or_insert_with(Instant::now);
        }
        let target = sim_start + start.elapsed().as_secs_f64() - slipped;
        let mut steps = 0;
        while robot.time() < target {
            if steps == CATCH_UP_STEPS {
                slipped += target - robot.time();
                break;
            }
            match (level, &low_cmd) {
                (Level::High, _) => robot.step(),
                (Level::Low, cmd) => {
                    let s = robot.snapshot();
                    let tau = motors::torques(&cmd.unwrap_or_else(damping), &s.joints.q, &s.joints.dq);
                    robot.step_with_torques(&tau);
                }
            }
            steps += 1;
        }
        // One snapshot a cycle serves the state sent and the status.
        let snapshot = robot.snapshot();
        let (packet, peer, socket) = match level {
            Level::High => {
                let mut state = state::high_state(&snapshot, emulator.mode());
                state.gait_type = emulator.gait_type();
                state.foot_raise_height = emulator.foot_raise();
                now.faults.distort_high(&mut state);
                (state.encode(CrcForm::Encrypted), high_peer, &high_socket)
            }
            Level::Low => {
                let mut state = state::low_state(&snapshot);
                now.faults.distort_low(&mut state);
                (state.encode(CrcForm::Plain), low_peer, &low_socket)
            }
        };
        let answering = first_command_at.is_some_and(|at| at.elapsed() >= first_state_after);
        if let Some(peer) = peer.filter(|_| answering) {
            outbox.post(packet, &now.faults, &mut rng);
            status.states_out += outbox.deliver(socket, peer);
            punctuality.cycle_done(Instant::now(), slipped);
        }
        cycle += 1;
        if let Some(app) = app.as_mut() {
            if cycle % APP_STATE_EVERY == 1 {
                app.publish_state(&snapshot, emulator.mode());
            }
            status.app_ignored = app.refused();
        }
        status.t = snapshot.t;
        status.level = Some(level);
        status.mode = if level == Level::High { emulator.mode() } else { 0 };
        status.position = snapshot.base.pos;
        status.rpy = snapshot.base.rpy;
        *shared.status.lock().unwrap_or_else(|e| e.into_inner()) = status;
        pacer.wait();
    }
}
