//! The control arbiter: a pure state machine that decides, for every command and every robot
//! report, what the robot does next. One motion at a time; a new motion stops the previous one
//! at once; STAND and SIT are exclusive and never interleave; STOP ends any motion; ESTOP damps
//! the robot and latches until RESET; a walk ends by itself after a timeout. It does no I/O:
//! the control actor feeds it and carries out its decisions.

use pawlink_protocol::{CRITICAL_BATTERY_PERCENT, Command, EventKind, LOW_BATTERY_PERCENT, Mode, Motion, Role};
use pawlink_robot::{Activity, Gesture, LinkState, RobotCommand, RobotSnapshot};

/// Tunable limits of the arbiter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArbiterConfig {
    /// A walk or turn without a renewed command stops after this long, s.
    pub walk_timeout: f64,
    /// Yaw rate of a turn in place, rad/s.
    pub turn_rate: f64,
}

impl Default for ArbiterConfig {
    fn default() -> Self {
        ArbiterConfig { walk_timeout: 10.0, turn_rate: 0.5 }
    }
}

/// Walking speed levels, m/s: 0.1 to 0.5 in steps of 0.1.
pub const SPEED_LEVELS: [f64; 5] = [0.1, 0.2, 0.3, 0.4, 0.5];
/// Index of the starting speed (0.2 m/s).
const DEFAULT_SPEED_LEVEL: usize = 1;

/// Why a command was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Rejection {
    /// The sender's role may not send this command.
    NotAllowed(&'static str),
    /// An E-stop or a fault is latched.
    Latched(String),
    /// A posture transition is running that this command may not interrupt.
    Busy(String),
    /// The robot must stand first.
    NotStanding,
    /// Speed already at a bound.
    SpeedLimit(String),
    /// The command exists in the protocol but this server cannot carry it out yet.
    Unsupported(String),
    /// The battery is too low to stand or walk.
    Battery(String),
    /// The link to the robot is still connecting.
    Connecting(String),
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::NotAllowed(why) => f.write_str(why),
            Rejection::Latched(why)
            | Rejection::Busy(why)
            | Rejection::SpeedLimit(why)
            | Rejection::Unsupported(why)
            | Rejection::Battery(why)
            | Rejection::Connecting(why) => f.write_str(why),
            Rejection::NotStanding => f.write_str("the robot must be standing: send STAND first"),
        }
    }
}

/// An event for the clients, before the actor stamps it with time and mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Happening {
    /// What happened.
    pub kind: EventKind,
    /// The motion concerned.
    pub motion: Option<Motion>,
    /// Detail for people.
    pub detail: Option<String>,
}

/// What the arbiter decided.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decision {
    /// For a command: accepted (with an optional note) or rejected.
    pub verdict: Option<Result<Option<String>, Rejection>>,
    /// What to send to the robot, if anything.
    pub robot: Option<RobotCommand>,
    /// What to tell the clients.
    pub happenings: Vec<Happening>,
}

impl Decision {
    fn accept(note: Option<&str>) -> Self {
        Decision { verdict: Some(Ok(note.map(str::to_owned))), ..Default::default() }
    }

    fn reject(why: Rejection) -> Self {
        Decision { verdict: Some(Err(why)), ..Default::default() }
    }

    fn happen(&mut self, kind: EventKind, motion: Option<Motion>, detail: Option<String>) {
        self.happenings.push(Happening { kind, motion, detail });
    }
}

/// Where the body is when no motion runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Posture {
    Lying,
    Standing,
    /// Stopped in the middle of a transition.
    Between,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Latch {
    Estop,
    Fault(String),
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Running {
    motion: Motion,
    /// Robot time after which a walk stops by itself.
    deadline: Option<f64>,
}

/// The arbiter's state.
#[derive(Debug, Clone)]
pub struct Arbiter {
    config: ArbiterConfig,
    latch: Option<Latch>,
    damped: bool,
    posture: Posture,
    running: Option<Running>,
    speed_level: usize,
    /// Robot commands decided so far, to match against the backend's count.
    robot_commands: u64,
    /// The backend's fault that has already been handled.
    fault_seen: Option<String>,
    /// How far the battery warnings have gone.
    battery: BatteryLevel,
    /// The social gestures the robot backend can perform.
    gestures: Vec<Gesture>,
    /// Why the robot cannot walk, when it cannot (a Go1 in joint mode).
    no_walking: Option<String>,
    /// Why the robot performs no gestures at all (a Go1 without joint mode), if so.
    no_gestures: Option<String>,
    /// While the robot's link is connecting: what it waits for.
    connecting: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum BatteryLevel {
    Normal,
    Low,
    Critical,
}

fn is_walk(motion: Motion) -> bool {
    matches!(motion, Motion::WalkForward | Motion::WalkBackward | Motion::TurnLeft | Motion::TurnRight)
}

fn walk_motion(command: Command) -> Option<Motion> {
    match command {
        Command::MoveFwd => Some(Motion::WalkForward),
        Command::MoveBwd => Some(Motion::WalkBackward),
        Command::TurnLeft => Some(Motion::TurnLeft),
        Command::TurnRight => Some(Motion::TurnRight),
        _ => None,
    }
}

impl Arbiter {
    /// A robot that is lying with its motors damped, as after power-on.
    pub fn new(config: ArbiterConfig) -> Self {
        Arbiter {
            config,
            latch: None,
            damped: true,
            posture: Posture::Lying,
            running: None,
            speed_level: DEFAULT_SPEED_LEVEL,
            robot_commands: 0,
            fault_seen: None,
            battery: BatteryLevel::Normal,
            gestures: Vec::new(),
            no_walking: None,
            no_gestures: None,
            connecting: None,
        }
    }

    /// The same arbiter, for a robot that cannot walk now, and why.
    pub fn without_walking(mut self, why: &str) -> Self {
        self.no_walking = Some(why.to_owned());
        self
    }

    /// The same arbiter, for a robot that can perform no gestures at all: each is refused with
    /// `why`.
    pub fn without_gestures(mut self, why: &str) -> Self {
        self.gestures.clear();
        self.no_gestures = Some(why.to_owned());
        self
    }

    /// The same arbiter, for a robot that can perform `gestures`.
    pub fn with_gestures(mut self, gestures: Vec<Gesture>) -> Self {
        self.gestures = gestures;
        self
    }

    /// The configuration.
    pub fn config(&self) -> &ArbiterConfig {
        &self.config
    }

    /// The control mode.
    pub fn mode(&self) -> Mode {
        match (&self.latch, self.running) {
            (Some(Latch::Estop), _) => Mode::Estop,
            (Some(Latch::Fault(_)), _) => Mode::Fault,
            (None, Some(r)) if is_walk(r.motion) => Mode::Walking,
            (None, Some(r)) if r.motion == Motion::Gesture => Mode::Gesturing,
            (None, Some(_)) => Mode::Transition,
            (None, None) if self.damped => Mode::Damped,
            (None, None) => match self.posture {
                Posture::Lying => Mode::Lying,
                Posture::Standing => Mode::Standing,
                Posture::Between => Mode::Transition,
            },
        }
    }

    /// The running motion.
    pub fn motion(&self) -> Option<Motion> {
        self.running.map(|r| r.motion)
    }

    /// The selected walking speed, m/s.
    pub fn speed(&self) -> f64 {
        SPEED_LEVELS[self.speed_level]
    }

    fn robot(&mut self, mut decision: Decision, command: RobotCommand) -> Decision {
        self.robot_commands += 1;
        decision.robot = Some(command);
        decision
    }

    fn walk_command(&self, motion: Motion) -> RobotCommand {
        let v = self.speed();
        let w = self.config.turn_rate;
        match motion {
            Motion::WalkForward => RobotCommand::Walk { vx: v, vy: 0.0, yaw_rate: 0.0 },
            Motion::WalkBackward => RobotCommand::Walk { vx: -v, vy: 0.0, yaw_rate: 0.0 },
            Motion::TurnLeft => RobotCommand::Walk { vx: 0.0, vy: 0.0, yaw_rate: w },
            _ => RobotCommand::Walk { vx: 0.0, vy: 0.0, yaw_rate: -w },
        }
    }

    /// End the running motion (if any), reporting it as interrupted.
    fn interrupt(&mut self, decision: &mut Decision, why: &str) {
        if let Some(r) = self.running.take() {
            decision.happen(EventKind::MotionInterrupted, Some(r.motion), Some(why.to_owned()));
            // Walks and gestures end in the stand (a gesture returns to it by itself).
            self.posture =
                if is_walk(r.motion) || r.motion == Motion::Gesture { Posture::Standing } else { Posture::Between };
        }
    }

    fn start(&mut self, decision: &mut Decision, motion: Motion, now: f64) {
        let deadline = is_walk(motion).then_some(now + self.config.walk_timeout);
        self.running = Some(Running { motion, deadline });
        self.damped = false;
        decision.happen(EventKind::MotionStarted, Some(motion), None);
    }

    /// Decide on a command from a client with `role`, at robot time `now`.
    pub fn command(&mut self, command: Command, role: Role, now: f64) -> Decision {
        if role == Role::Viewer && command != Command::Estop {
            return Decision::reject(Rejection::NotAllowed("viewers may send only ESTOP"));
        }
        match command {
            Command::Estop => return self.estop(),
            Command::Reset => return self.reset(),
            _ => {}
        }
        match &self.latch {
            Some(Latch::Estop) => {
                return Decision::reject(Rejection::Latched("E-stop is latched: send RESET first".into()));
            }
            Some(Latch::Fault(why)) => {
                return Decision::reject(Rejection::Latched(format!("fault latched ({why}): send RESET first")));
            }
            None => {}
        }
        let moves = matches!(
            command,
            Command::Stand
                | Command::MoveFwd
                | Command::MoveBwd
                | Command::TurnLeft
                | Command::TurnRight
                | Command::G1
                | Command::G2
                | Command::G3
                | Command::G4
                | Command::G5
        );
        if let Some(why) = self.connecting.as_ref().filter(|_| moves || command == Command::Sit) {
            return Decision::reject(Rejection::Connecting(format!(
                "the robot is still connecting ({why}): wait until the page shows it connected"
            )));
        }
        if moves && self.battery == BatteryLevel::Critical {
            return Decision::reject(Rejection::Battery(format!(
                "the battery is below {CRITICAL_BATTERY_PERCENT} %: charge the robot before it stands or walks"
            )));
        }
        match command {
            Command::Stand => self.stand(now),
            Command::Sit => self.sit(now),
            Command::Stop => self.stop(),
            Command::SpeedUp | Command::SpeedDown => self.change_speed(command == Command::SpeedUp),
            Command::G1 => self.gesture(Gesture::G1, now),
            Command::G2 => self.gesture(Gesture::G2, now),
            Command::G3 => self.gesture(Gesture::G3, now),
            Command::G4 => self.gesture(Gesture::G4, now),
            Command::G5 => self.gesture(Gesture::G5, now),
            walk => match &self.no_walking {
                Some(why) => Decision::reject(Rejection::Unsupported(why.clone())),
                None => self.walk(walk_motion(walk).expect("every other command is handled above"), now),
            },
        }
    }

    fn estop(&mut self) -> Decision {
        if self.latch == Some(Latch::Estop) {
            return Decision::accept(Some("E-stop already latched"));
        }
        let mut d = Decision::accept(None);
        self.interrupt(&mut d, "E-stop");
        self.latch = Some(Latch::Estop);
        self.damped = true;
        self.posture = Posture::Between;
        d.happen(EventKind::EstopLatched, None, None);
        self.robot(d, RobotCommand::Damp)
    }

    fn reset(&mut self) -> Decision {
        if self.latch.take().is_none() {
            return Decision::accept(Some("nothing to reset"));
        }
        let mut d = Decision::accept(Some("motors stay damped: send STAND or SIT"));
        d.happen(EventKind::EstopCleared, None, None);
        d
    }

    fn stand(&mut self, now: f64) -> Decision {
        match self.running.map(|r| r.motion) {
            Some(Motion::StandUp) => Decision::accept(Some("already standing up")),
            Some(Motion::SitDown) => Decision::reject(Rejection::Busy(
                "sitting down: STAND and SIT cannot interleave; wait, or send STOP first".into(),
            )),
            Some(_) => {
                let mut d = Decision::accept(Some("stopped walking"));
                self.interrupt(&mut d, "STAND");
                self.robot(d, RobotCommand::BalanceStand)
            }
            None if self.posture == Posture::Standing && !self.damped => Decision::accept(Some("already standing")),
            None => {
                let mut d = Decision::accept(None);
                self.start(&mut d, Motion::StandUp, now);
                self.robot(d, RobotCommand::StandUp)
            }
        }
    }

    fn sit(&mut self, now: f64) -> Decision {
        match self.running.map(|r| r.motion) {
            Some(Motion::SitDown) => Decision::accept(Some("already sitting down")),
            Some(Motion::StandUp) => Decision::reject(Rejection::Busy(
                "standing up: STAND and SIT cannot interleave; wait, or send STOP first".into(),
            )),
            None if self.posture == Posture::Lying && !self.damped => Decision::accept(Some("already sitting")),
            running => {
                let mut d = Decision::accept(None);
                if running.is_some() {
                    self.interrupt(&mut d, "SIT");
                }
                self.start(&mut d, Motion::SitDown, now);
                self.robot(d, RobotCommand::LieDown)
            }
        }
    }

    fn stop(&mut self) -> Decision {
        match self.running.map(|r| r.motion) {
            None => Decision::accept(Some("nothing to stop")),
            Some(motion) => {
                let mut d = Decision::accept(None);
                self.interrupt(&mut d, "STOP");
                // A walk stops in the stand and a gesture returns to it; a posture transition
                // freezes where it is.
                let robot = if is_walk(motion) || motion == Motion::Gesture {
                    RobotCommand::BalanceStand
                } else {
                    RobotCommand::HoldPose
                };
                self.robot(d, robot)
            }
        }
    }

    fn gesture(&mut self, gesture: Gesture, now: f64) -> Decision {
        if let Some(why) = &self.no_gestures {
            return Decision::reject(Rejection::Unsupported(format!("{gesture}: {why}")));
        }
        if !self.gestures.contains(&gesture) {
            return Decision::reject(Rejection::Unsupported(format!(
                "{gesture}: this robot has no policy for that gesture"
            )));
        }
        match self.running.map(|r| r.motion) {
            Some(Motion::StandUp | Motion::SitDown) => Decision::reject(Rejection::Busy(
                "a posture transition is running: gestures start from the stand".into(),
            )),
            None if self.posture != Posture::Standing || self.damped => Decision::reject(Rejection::NotStanding),
            running => {
                // A walk stops and the gesture starts from the stand; a running gesture returns
                // to the stand first (the backend sequences both).
                let mut d = Decision::accept(None);
                if running.is_some() {
                    self.interrupt(&mut d, gesture.name());
                }
                self.start(&mut d, Motion::Gesture, now);
                self.robot(d, RobotCommand::Gesture(gesture))
            }
        }
    }

    fn walk(&mut self, motion: Motion, now: f64) -> Decision {
        match self.running {
            Some(r) if r.motion == motion => {
                self.running = Some(Running { motion, deadline: Some(now + self.config.walk_timeout) });
                Decision::accept(Some("renewed"))
            }
            Some(r) if !is_walk(r.motion) && r.motion != Motion::Gesture => {
                Decision::reject(Rejection::Busy(format!("{:?} in progress: wait until it finishes", r.motion)))
            }
            Some(_) => {
                let mut d = Decision::accept(None);
                self.interrupt(&mut d, "a new walk command");
                self.start(&mut d, motion, now);
                let robot = self.walk_command(motion);
                self.robot(d, robot)
            }
            None if self.posture != Posture::Standing || self.damped => Decision::reject(Rejection::NotStanding),
            None => {
                let mut d = Decision::accept(None);
                self.start(&mut d, motion, now);
                let robot = self.walk_command(motion);
                self.robot(d, robot)
            }
        }
    }

    fn change_speed(&mut self, up: bool) -> Decision {
        let level = if up { self.speed_level + 1 } else { self.speed_level.wrapping_sub(1) };
        if level >= SPEED_LEVELS.len() {
            let bound = if up { "maximum" } else { "minimum" };
            return Decision::reject(Rejection::SpeedLimit(format!(
                "already at the {bound} speed, {} m/s",
                self.speed()
            )));
        }
        self.speed_level = level;
        let mut d = Decision::accept(None);
        d.happen(EventKind::SpeedChanged, None, Some(format!("{} m/s", self.speed())));
        match self.running {
            Some(r) if matches!(r.motion, Motion::WalkForward | Motion::WalkBackward) => {
                let robot = self.walk_command(r.motion);
                self.robot(d, robot)
            }
            _ => d,
        }
    }

    /// Take in a robot report: finished transitions, walk timeouts, faults.
    pub fn observe(&mut self, snapshot: &RobotSnapshot) -> Decision {
        let mut d = Decision::default();
        self.connecting = (snapshot.link == LinkState::Connecting)
            .then(|| snapshot.link_note.clone().unwrap_or_else(|| "no steady states yet".to_owned()));
        if snapshot.fault != self.fault_seen {
            self.fault_seen.clone_from(&snapshot.fault);
            if let Some(why) = &snapshot.fault {
                self.interrupt(&mut d, "fault");
                self.latch = Some(Latch::Fault(why.clone()));
                self.damped = true;
                self.posture = Posture::Between;
                d.happen(EventKind::Fault, None, Some(why.clone()));
                return self.robot(d, RobotCommand::Damp);
            }
        }
        self.adopt_found_posture(snapshot);
        let Some(running) = self.running else { return d };
        let current = snapshot.commands_applied == self.robot_commands;
        match running.motion {
            Motion::StandUp | Motion::SitDown | Motion::Gesture
                if current && snapshot.activity == Activity::Holding =>
            {
                self.running = None;
                self.posture = if running.motion == Motion::SitDown { Posture::Lying } else { Posture::Standing };
                d.happen(EventKind::MotionFinished, Some(running.motion), None);
                d
            }
            motion if running.deadline.is_some_and(|deadline| snapshot.t >= deadline) => {
                self.running = None;
                self.posture = Posture::Standing;
                let detail = format!("no renewed command for {} s", self.config.walk_timeout);
                d.happen(EventKind::MotionFinished, Some(motion), Some(detail));
                self.robot(d, RobotCommand::BalanceStand)
            }
            _ => d,
        }
    }

    /// Until pawlink has commanded the robot, its posture is the one the robot reports: a
    /// booted Go1 stands in sport mode (holding), a simulated or switched-off one lies damped.
    /// Only on a steady link, with nothing latched.
    fn adopt_found_posture(&mut self, snapshot: &RobotSnapshot) {
        let untouched = self.robot_commands == 0 && snapshot.command.is_none() && self.running.is_none();
        if !untouched || self.latch.is_some() || snapshot.link != LinkState::Up {
            return;
        }
        let standing = snapshot.activity == Activity::Holding;
        self.posture = if standing { Posture::Standing } else { Posture::Lying };
        self.damped = !standing;
    }

    /// Take in the battery's charge: warn once when low; when critical, sit down and refuse
    /// to stand or walk.
    pub fn battery(&mut self, percent: f64, now: f64) -> Decision {
        let level = if percent < CRITICAL_BATTERY_PERCENT {
            BatteryLevel::Critical
        } else if percent < LOW_BATTERY_PERCENT {
            BatteryLevel::Low
        } else {
            BatteryLevel::Normal
        };
        let mut d = Decision::default();
        if level <= self.battery {
            // Warnings go one way; a charge that climbs back (a fresh battery) resets them.
            self.battery = level;
            return d;
        }
        self.battery = level;
        if level == BatteryLevel::Low {
            d.happen(EventKind::LowBattery, None, Some(format!("battery at {percent:.0} %: charge the robot soon")));
            return d;
        }
        d.happen(EventKind::LowBattery, None, Some(format!("battery at {percent:.0} %: sitting down")));
        if self.latch.is_some() || (self.posture == Posture::Lying && self.running.is_none()) {
            return d;
        }
        if self.running.is_some() {
            self.interrupt(&mut d, "critical battery");
        }
        self.start(&mut d, Motion::SitDown, now);
        self.robot(d, RobotCommand::LieDown)
    }

    /// The operator's page stopped beating (its script is frozen or hidden) but still holds
    /// control: stop a walk or a gesture, which would go on by themselves, and say why. A
    /// posture transition finishes (frozen half-way, the dog would be worse off), and nothing
    /// happens when nothing runs.
    pub fn heartbeat_lost(&mut self) -> Decision {
        if !self.running.is_some_and(|r| is_walk(r.motion) || r.motion == Motion::Gesture) {
            return Decision::default();
        }
        let mut d = self.stop();
        d.verdict = None;
        d.happen(
            EventKind::HeartbeatLost,
            None,
            Some("the operator's page stopped answering for 0.5 s: the robot was stopped".into()),
        );
        d
    }

    /// The operator's connection is gone: stop whatever moves.
    pub fn operator_lost(&mut self) -> Decision {
        let mut d = self.stop();
        d.verdict = None;
        d.happen(EventKind::OperatorDisconnected, None, Some("the robot was stopped".into()));
        d
    }
}

#[cfg(test)]
#[path = "arbiter_tests.rs"]
mod tests;
