//! The low-level driver: a 500 Hz UDP loop that sends LowCmd (joint PD targets) to the Go1's
//! motor controller and reads its LowState, with the safety layers joint control needs:
//!
//! - targets clamped to the project's joint limits (the URDF's range within the vendor's);
//! - target changes rate-limited per cycle, so a jump in the targets becomes a ramp;
//! - the vendor's power guard (Σ|τ·q̇| over the budget for more than five cycles → damping);
//! - no LowState for 100 ms once the link is up, or one with values no healthy robot reports
//!   → damping;
//! - damping, too, while the link is still connecting ([`crate::link`]: no states yet, or for
//!   less than a second), which is no fault: the robot is starting.
//!
//! Once the driver has damped the robot it stays damped until new targets arrive after
//! [`LowLink::release`]. The learned gestures' runtime feeds it targets at its own rate.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use pawlink_robot::{JointKind, NUM_JOINTS, Worker};

use crate::realtime::Scheduling;

use pawlink_protocol::LinkState;

pub use crate::link::STATE_TIMEOUT;
use crate::link::{LinkStats, LinkWatch};
use crate::low::{LOW_STATE_LENGTH, LowCmd, LowState, MODE_DAMPING, MODE_SERVO, MotorCmd};
use crate::pace::Pacer;
use crate::safety::{Power, PowerGuard};
use crate::{CrcForm, LOW_LEVEL};

/// Control period.
pub const PERIOD: Duration = Duration::from_millis(2);

/// The motor targets the driver sends: the same type the behaviour controller produces.
pub use pawlink_robot::behaviour::MotorTargets;

/// Settings of the low-level link.
#[derive(Debug, Clone, Copy)]
pub struct LowDriverConfig {
    /// The robot's motor controller (192.168.123.10:8007).
    pub robot: SocketAddr,
    /// Local address.
    pub local: SocketAddr,
    /// Power guard factor 1–10 (budget = factor × 100 W).
    pub power_factor: u32,
    /// Largest change of a position target per cycle, rad.
    pub max_step: f64,
    /// Ask for real-time scheduling of the 500 Hz loop ([`crate::realtime`]).
    pub realtime: bool,
}

/// Why the driver damped the robot.
#[derive(Debug, Clone, PartialEq)]
pub enum DampReason {
    /// The link was up, then no valid state for 100 ms.
    LinkLost,
    /// The power guard tripped.
    Power,
    /// A state with values no healthy robot reports.
    BadState(String),
}

/// What the driver knows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LowSnapshot {
    /// The latest valid state.
    pub state: Option<LowState>,
    /// Why the robot is damped by the driver, if it is.
    pub damped: Option<DampReason>,
    /// The command sent last.
    pub last_command: Option<LowCmd>,
    /// Datagrams refused (CRC, length, head).
    pub refused: u64,
    /// Connecting (the default: the motors are damped, no fault) or up.
    pub link: LinkState,
    /// While connecting: what the link waits for, for people.
    pub link_note: Option<String>,
}

/// The caller's end; dropping it stops the driver (after one damping command).
pub struct LowLink {
    targets: mpsc::Sender<Option<MotorTargets>>,
    latest: Arc<Mutex<LowSnapshot>>,
    scheduling: Scheduling,
    _worker: Worker,
}

impl LowLink {
    /// New targets (taken at the next cycle, rate-limited).
    pub fn set(&self, targets: MotorTargets) {
        let _ = self.targets.send(Some(targets));
    }

    /// Clear a damping the driver decided, so that the next targets are followed again.
    pub fn release(&self) {
        let _ = self.targets.send(None);
    }

    /// What the driver knows now.
    pub fn snapshot(&self) -> LowSnapshot {
        self.latest.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// How the driver's loop is scheduled.
    pub fn scheduling(&self) -> &Scheduling {
        &self.scheduling
    }
}

/// Start the low-level driver.
pub fn spawn(config: LowDriverConfig) -> io::Result<LowLink> {
    let socket = UdpSocket::bind(config.local)?;
    socket.connect(config.robot)?;
    socket.set_nonblocking(true)?;
    let (tx, rx) = mpsc::channel();
    let latest = Arc::new(Mutex::new(LowSnapshot::default()));
    let thread_latest = latest.clone();
    let (worker, scheduling) = crate::realtime::spawn_loop("go1-low", config.realtime, move |stop| {
        LowDriver::new(config, socket, rx, thread_latest).run(stop)
    })?;
    Ok(LowLink { targets: tx, latest, scheduling, _worker: worker })
}

struct LowDriver {
    config: LowDriverConfig,
    socket: UdpSocket,
    inbox: mpsc::Receiver<Option<MotorTargets>>,
    latest: Arc<Mutex<LowSnapshot>>,
    wanted: Option<MotorTargets>,
    sent_q: Option<[f64; NUM_JOINTS]>,
    guard: PowerGuard,
    snapshot: LowSnapshot,
    link: LinkWatch,
    /// Commands sent, valid states received, datagrams refused.
    counters: LinkStats,
}

/// Check a LowState for values no healthy robot reports.
pub fn check_low_state(state: &LowState) -> Result<(), String> {
    crate::safety::check_body(&state.imu, &state.motors)
}

impl LowDriver {
    fn new(
        config: LowDriverConfig,
        socket: UdpSocket,
        inbox: mpsc::Receiver<Option<MotorTargets>>,
        latest: Arc<Mutex<LowSnapshot>>,
    ) -> Self {
        LowDriver {
            config,
            socket,
            inbox,
            latest,
            wanted: None,
            sent_q: None,
            guard: PowerGuard::new(),
            snapshot: LowSnapshot::default(),
            link: LinkWatch::new(Instant::now()),
            counters: LinkStats::default(),
        }
    }

    fn run(mut self, stop: &AtomicBool) {
        let mut pacer = Pacer::new(PERIOD);
        while !stop.load(Ordering::Relaxed) {
            self.receive();
            loop {
                match self.inbox.try_recv() {
                    Ok(Some(targets)) => self.wanted = Some(targets),
                    Ok(None) => {
                        self.snapshot.damped = None;
                        self.guard = PowerGuard::new();
                    }
                    Err(mpsc::TryRecvError::Empty) => break,
                    Err(mpsc::TryRecvError::Disconnected) => return,
                }
            }
            let now = Instant::now();
            if self.link.lost(now) && self.snapshot.damped.is_none() {
                self.snapshot.damped = Some(DampReason::LinkLost);
            }
            let cmd = self.command();
            // Publish first, so that whoever sees this command on the wire sees why, too.
            self.snapshot.last_command = Some(cmd);
            self.snapshot.link = self.link.state();
            self.snapshot.refused = self.counters.refused;
            self.snapshot.link_note = self.link.note(now, self.config.robot, self.counters);
            self.latest.lock().unwrap_or_else(|e| e.into_inner()).clone_from(&self.snapshot);
            if self.socket.send(&cmd.encode(CrcForm::Plain)).is_ok() {
                self.counters.sent += 1;
            }
            pacer.wait();
        }
        // Leave the robot damped.
        let _ = self.socket.send(&damping().encode(CrcForm::Plain));
    }

    fn receive(&mut self) {
        let mut buf = [0u8; LOW_STATE_LENGTH + 64];
        while let Ok(n) = self.socket.recv(&mut buf) {
            match LowState::decode(&buf[..n]) {
                Ok((state, _)) => match check_low_state(&state) {
                    Ok(()) => {
                        self.snapshot.state = Some(state);
                        self.counters.received += 1;
                        self.link.state_arrived(Instant::now());
                    }
                    Err(why) => self.snapshot.damped = Some(DampReason::BadState(why)),
                },
                Err(_) => self.counters.refused += 1,
            }
        }
    }

    /// The command for this cycle: damping (nothing wanted, damped, or still connecting), or
    /// the wanted targets limited and ramped.
    fn command(&mut self) -> LowCmd {
        let (Some(wanted), None, LinkState::Up) = (self.wanted, &self.snapshot.damped, self.link.state()) else {
            self.sent_q = None;
            return damping();
        };
        let measured = self.snapshot.state.map(|s| std::array::from_fn(|i| f64::from(s.motors[i].q)));
        let from = self.sent_q.or(measured).unwrap_or(wanted.q);
        let mut cmd = LowCmd::default();
        let mut sent = [0.0; NUM_JOINTS];
        for i in 0..NUM_JOINTS {
            let (lo, hi) = JointKind::ALL[i % 3].position_limits();
            let target = wanted.q[i].clamp(lo, hi);
            let step = (target - from[i]).clamp(-self.config.max_step, self.config.max_step);
            sent[i] = (from[i] + step).clamp(lo, hi);
            cmd.motors[i] = MotorCmd {
                mode: MODE_SERVO,
                q: sent[i] as f32,
                dq: wanted.dq[i] as f32,
                tau: wanted.tau[i].clamp(-JointKind::ALL[i % 3].torque_limit(), JointKind::ALL[i % 3].torque_limit())
                    as f32,
                kp: wanted.kp[i] as f32,
                kd: wanted.kd[i] as f32,
            };
        }
        self.sent_q = Some(sent);
        if let Some(state) = &self.snapshot.state
            && self.guard.check(&mut cmd, state, self.config.power_factor) == Power::Tripped
        {
            self.snapshot.damped = Some(DampReason::Power);
        }
        cmd
    }
}

/// Every motor in damping mode.
pub fn damping() -> LowCmd {
    let mut cmd = LowCmd::default();
    cmd.header.level_flag = LOW_LEVEL;
    for motor in cmd.motors.iter_mut() {
        motor.mode = MODE_DAMPING;
    }
    cmd
}
