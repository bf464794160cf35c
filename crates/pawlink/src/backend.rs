//! The choice of robot backend for `pawlink serve`: the simulated Go1 (the default), a Go1
//! EDU over UDP in sport mode or in joint mode, or a Go1 Air/Pro whose motions go over MQTT.
//! [`start`] builds it and hands the server a [`Backend`]; the server knows none of them.

use std::net::SocketAddr;

use pawlink_robot::GestureLibrary;
use pawlink_server::Backend;
use pawlink_sim::SimConfig;

/// Which robot `pawlink serve` drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum RobotKind {
    /// The MuJoCo simulation of the Go1.
    #[default]
    Sim,
    /// A Unitree Go1 (or a virtual one) over its UDP protocol.
    Go1,
}

impl RobotKind {
    /// The name clients see.
    pub fn name(self) -> &'static str {
        match self {
            RobotKind::Sim => "sim",
            RobotKind::Go1 => "go1",
        }
    }
}

/// Which of the Go1's two control levels the server drives (the robot is in one at a time; the
/// remote control switches it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Go1Level {
    /// Sport mode: the robot's own walking, standing and sitting (HighCmd).
    #[default]
    High,
    /// Joint mode: pawlink's own standing and the learned social gestures (LowCmd); no walking.
    Low,
}

/// Which Go1 it is: the EDU obeys sport-mode UDP, the consumer models MQTT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Go1Model {
    /// Go1 EDU: sport mode and joint mode over UDP.
    #[default]
    Edu,
    /// Go1 Air: motions over the dog's MQTT broker, state over UDP; no joint mode.
    Air,
    /// Go1 Pro: as the Air.
    Pro,
}

impl Go1Model {
    /// The model byte a consumer dog's firmware frame carries; `None` for the EDU, which pawlink
    /// drives without MQTT.
    pub fn mqtt_model(self) -> Option<pawlink_go1::mqtt::Model> {
        match self {
            Go1Model::Edu => None,
            Go1Model::Air => Some(pawlink_go1::mqtt::Model::Air),
            Go1Model::Pro => Some(pawlink_go1::mqtt::Model::Pro),
        }
    }

    /// What the page shows for the robot.
    pub fn label(self) -> &'static str {
        match self {
            Go1Model::Edu => "go1",
            Go1Model::Air => "Go1 Air (MQTT)",
            Go1Model::Pro => "Go1 Pro (MQTT)",
        }
    }
}

/// Why a consumer Go1 performs no social gestures (the page shows it with the refusal).
const NO_GESTURES_ON_CONSUMER_GO1: &str = "the Go1 Air and Pro have no joint mode, which the social gestures need: \
     they run on a Go1 EDU (--go1-model edu --go1-level low)";

/// How to reach a Go1.
#[derive(Debug, Clone, Copy)]
pub struct Go1Config {
    /// The level to drive.
    pub level: Go1Level,
    /// The model.
    pub model: Go1Model,
    /// A consumer model's MQTT broker.
    pub mqtt: SocketAddr,
    /// The robot's high-level controller.
    pub high: SocketAddr,
    /// The robot's motor controller (low level).
    pub low: SocketAddr,
    /// The local address the driver sends from.
    pub local: SocketAddr,
}

impl Default for Go1Config {
    fn default() -> Self {
        Go1Config {
            level: Go1Level::High,
            model: Go1Model::Edu,
            mqtt: pawlink_go1::DEFAULT_MQTT_ADDR.parse().expect("a valid default address"),
            high: pawlink_go1::DEFAULT_HIGH_ADDR.parse().expect("a valid default address"),
            low: pawlink_go1::DEFAULT_LOW_ADDR.parse().expect("a valid default address"),
            local: SocketAddr::from(([0, 0, 0, 0], 8090)),
        }
    }
}

/// Why a Go1 in joint mode does not walk (the page shows it with the refusal).
const NO_WALKING_IN_JOINT_MODE: &str = "the Go1 is in joint mode (--go1-level low), where pawlink runs the social \
     gestures but cannot walk: lay the dog down, switch it to sport mode with the remote control, and restart \
     pawlink with --go1-level high";

/// Power guard factor of the low-level link: budget = factor × 100 W (the vendor's scale 1–10).
const GO1_POWER_FACTOR: u32 = 6;
/// Largest change of a position target per 2 ms cycle, rad (3 rad/s).
const GO1_MAX_TARGET_STEP: f64 = 0.006;

/// What [`start`] is told: which robot, and the settings of each kind.
#[derive(Debug, Clone, Default)]
pub struct BackendConfig {
    /// Which robot.
    pub robot: RobotKind,
    /// Simulation settings (and the gestures' timing on every joint-level backend).
    pub sim: SimConfig,
    /// Go1 link settings.
    pub go1: Go1Config,
    /// Folder of gesture policies. `None`: the shipped ones in this checkout, if present;
    /// a folder given explicitly must load.
    pub policies: Option<std::path::PathBuf>,
}

/// The backend could not be started.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// The simulation could not start.
    #[error(transparent)]
    Sim(#[from] pawlink_sim::PhysicsError),
    /// The Go1 driver could not open its socket.
    #[error("cannot open the Go1 link from {local} to {robot}: {source}")]
    Go1 {
        /// Local address.
        local: SocketAddr,
        /// Robot address.
        robot: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// Gesture policies given explicitly could not be loaded.
    #[error(transparent)]
    Policies(#[from] pawlink_policies::policy::PolicyError),
    /// Joint mode was asked of a Go1 that has none.
    #[error("the {0} has no joint mode (--go1-level low needs a Go1 EDU)")]
    NoJointMode(&'static str),
}

/// The gestures a policy library offers, and the library as a backend takes it.
type Policies = (Vec<pawlink_robot::Gesture>, Option<std::sync::Arc<dyn GestureLibrary>>);

/// The gesture policies for a joint-level backend (the simulation, a Go1 in joint mode), with
/// the gestures they offer: from `dir` (which must load), or the shipped ones (a checkout
/// without them runs without gestures, with a warning).
fn load_policies(dir: Option<&std::path::Path>) -> Result<Policies, BackendError> {
    let robot = pawlink_policies::RobotSpec::go1(Some(pawlink_sim::GO1_MJCF));
    let library = match dir {
        Some(dir) => pawlink_policies::PolicyLibrary::load_dir(dir, &robot)?,
        None => {
            match pawlink_policies::PolicyLibrary::load_dir(&pawlink_policies::library::shipped_models_dir(), &robot) {
                Ok(library) => library,
                Err(e) => {
                    tracing::warn!("social gestures are off: {e}");
                    return Ok((Vec::new(), None));
                }
            }
        }
    };
    for warning in library.warnings() {
        tracing::warn!("{warning}");
    }
    let gestures = library.available();
    tracing::info!(?gestures, "gesture policies loaded");
    Ok((gestures, Some(std::sync::Arc::new(library))))
}

/// Start the robot backend `config` asks for.
pub fn start(config: &BackendConfig) -> Result<Backend, BackendError> {
    let go1 = config.go1;
    let joint_mode = config.robot == RobotKind::Go1 && go1.level == Go1Level::Low;
    let consumer = (config.robot == RobotKind::Go1).then(|| go1.model.mqtt_model()).flatten();
    if joint_mode && consumer.is_some() {
        return Err(BackendError::NoJointMode(go1.model.label()));
    }
    match config.robot {
        RobotKind::Sim => {
            let (gestures, library) = load_policies(config.policies.as_deref())?;
            let (link, handle) = pawlink_sim::spawn_with_gestures(config.sim, library)?;
            Ok(Backend::new(link, handle, RobotKind::Sim.name(), gestures))
        }
        RobotKind::Go1 if joint_mode => {
            let (gestures, library) = load_policies(config.policies.as_deref())?;
            let low = pawlink_go1::low_backend::LowBackendConfig {
                driver: pawlink_go1::low_driver::LowDriverConfig {
                    robot: go1.low,
                    local: go1.local,
                    power_factor: GO1_POWER_FACTOR,
                    max_step: GO1_MAX_TARGET_STEP,
                    realtime: true,
                },
                gestures: library,
                timing: config.sim.gesture_timing,
            };
            let (link, handle, scheduling) = pawlink_go1::low_backend::spawn(low)
                .map_err(|source| BackendError::Go1 { local: go1.local, robot: go1.low, source })?;
            tracing::info!(%scheduling, "Go1 low-level link: 500 Hz loop");
            let mut backend = Backend::new(link, handle, RobotKind::Go1.name(), gestures);
            backend.no_walking = Some(NO_WALKING_IN_JOINT_MODE.to_owned());
            Ok(backend)
        }
        RobotKind::Go1 => {
            let driver = pawlink_go1::driver::DriverConfig {
                robot: go1.high,
                local: go1.local,
                level_flag: 0x00,
                realtime: true,
                app_broker: consumer.map(|_| go1.mqtt),
            };
            let (link, handle, scheduling) = pawlink_go1::driver::spawn(driver)
                .map_err(|source| BackendError::Go1 { local: go1.local, robot: go1.high, source })?;
            tracing::info!(%scheduling, "Go1 high-level link: 500 Hz loop");
            let mut backend = Backend::new(link, handle, RobotKind::Go1.name(), Vec::new());
            backend.label = go1.model.label().to_owned();
            if consumer.is_some() {
                backend.no_gestures = Some(NO_GESTURES_ON_CONSUMER_GO1.to_owned());
            }
            Ok(backend)
        }
    }
}
