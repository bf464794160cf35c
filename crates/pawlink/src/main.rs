//! `pawlink`: the command line (`serve`, `hub`, `eval`, `virtual-go1`).

use std::io::Write;
use std::net::SocketAddr;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use pawlink::{BackendConfig, Go1Level, Go1Model, RobotKind};
use pawlink_server::ServerConfig;
use pawlink_server::arbiter::ArbiterConfig;

/// pawlink: gesture control of a Unitree Go1, real or simulated, from a web page.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: CliCommand,
}

/// The control level of the virtual Go1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum LevelArg {
    /// Sport mode (HighCmd).
    High,
    /// Joint control (LowCmd).
    Low,
}

/// How the virtual Go1 is found at start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum StartArg {
    /// Lying, motors damped.
    Lying,
    /// Standing and balancing in sport mode, as a booted Go1.
    Standing,
    /// On its side, motors damped, as after a fall (mode 8 rights it and stands it up).
    Side,
}

// Parsed once at start: the size of the `serve` variant costs nothing worth boxing it for.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
enum CliCommand {
    /// Serve the operator page and drive the robot.
    Serve {
        /// Robot backend.
        #[arg(long, value_enum, default_value_t = RobotKind::Sim)]
        robot: RobotKind,
        /// Address to listen on (loopback by default; port 0 picks a free port).
        #[arg(long, default_value = "127.0.0.1:8080")]
        bind: SocketAddr,
        /// Operator token (generated when not given).
        #[arg(long)]
        operator_token: Option<String>,
        /// Seconds after which a walk or turn without a renewed command stops.
        #[arg(long, default_value_t = 10.0)]
        walk_timeout: f64,
        /// With `--robot go1`: the robot's high-level controller.
        #[arg(long, default_value = pawlink_go1::DEFAULT_HIGH_ADDR)]
        go1_high: SocketAddr,
        /// With `--robot go1`: the control level the robot is in (high: sport mode; low: joint
        /// mode, for the learned social gestures; the remote control switches it).
        #[arg(long, value_enum, default_value_t = Go1Level::High)]
        go1_level: Go1Level,
        /// With `--robot go1`: the model. The EDU obeys sport-mode UDP; the consumer Air and Pro
        /// take their motions over MQTT (`--go1-mqtt`) and have no joint mode.
        #[arg(long, value_enum, default_value_t = Go1Model::Edu)]
        go1_model: Go1Model,
        /// With `--go1-model air|pro`: the dog's MQTT broker.
        #[arg(long, default_value = pawlink_go1::DEFAULT_MQTT_ADDR)]
        go1_mqtt: SocketAddr,
        /// With `--robot go1 --go1-level low`: the robot's motor controller.
        #[arg(long, default_value = pawlink_go1::DEFAULT_LOW_ADDR)]
        go1_low: SocketAddr,
        /// With `--robot go1`: the local address to talk to the robot from.
        #[arg(long, default_value = "0.0.0.0:8090")]
        go1_local: SocketAddr,
        /// Folder of gesture policies (manifests and ONNX files; default: the shipped ones).
        #[arg(long)]
        policies: Option<std::path::PathBuf>,
        /// Seconds a social gesture stays active before it returns to the stand (default: 5 s,
        /// G4 waiting 8 s).
        #[arg(long)]
        gesture_seconds: Option<f64>,
        /// A robot description for the 3D viewer: a URDF file, or a folder with one (in it or
        /// in its urdf/ folder) and the meshes it names (STL, OBJ, COLLADA). Default: the
        /// project's own Go1 model.
        #[arg(long)]
        robot_description: Option<std::path::PathBuf>,
        /// The event log (SQLite): sessions, clients, commands with their source, motions,
        /// faults, refused requests. Default: ~/.local/state/pawlink/events.sqlite.
        #[arg(long, conflicts_with = "no_event_log")]
        event_log: Option<std::path::PathBuf>,
        /// Keep no event log.
        #[arg(long)]
        no_event_log: bool,
        /// The most the event log may grow to, in megabytes (default: no ceiling but the disk).
        /// Past it, as on a full disk, motion commands are refused; STOP and E-STOP still work.
        #[arg(long, conflicts_with = "no_event_log")]
        event_log_max_mb: Option<u64>,
        /// Where each run's recording (MCAP: the state stream and events) goes. Default:
        /// ~/.local/state/pawlink/recordings.
        #[arg(long, conflicts_with = "no_recordings")]
        recordings: Option<std::path::PathBuf>,
        /// Record nothing.
        #[arg(long)]
        no_recordings: bool,
        /// The recordings folder's budget, `SIZE,AGE` (MB or GB; d or h): the oldest recordings
        /// are removed, at start and every 10 minutes, until the rest fit; the current run's never.
        #[arg(long, value_name = "SIZE,AGE", default_value = "2GB,30d")]
        recordings_keep: pawlink_server::retention::Budget,
        /// The most one run's recording may grow to, in megabytes (default: the folder's
        /// budget and the disk are the limit). Past it the recording stops, as on a full disk,
        /// and the page says so; the robot is driven on.
        #[arg(long, conflicts_with = "no_recordings")]
        recording_max_mb: Option<u64>,
        /// Supervision over the LAN: HTTPS with a self-signed certificate made once and kept
        /// (its fingerprint is printed), and every viewer pairs with the code shown on the
        /// operator's page. Use with `--bind ADDR:PORT` on the LAN's address.
        #[arg(long)]
        lan: bool,
        /// With `--lan`: where the certificate is kept (default ~/.local/state/pawlink/tls).
        #[arg(long, requires = "lan")]
        tls_dir: Option<std::path::PathBuf>,
        /// Serve the live session to Foxglove and Lichtblick (Foxglove WebSocket protocol,
        /// read-only) on this loopback address, e.g. 127.0.0.1:8765. See docs/foxglove.md.
        #[arg(long, value_name = "ADDR")]
        foxglove: Option<SocketAddr>,
        /// A browser origin admitted to the Foxglove server besides Foxglove's web app (e.g. a
        /// Lichtblick served at http://localhost:8080); repeatable. Clients that send no Origin
        /// (the desktop apps, scripts) are always admitted.
        #[arg(long, value_name = "ORIGIN", requires = "foxglove")]
        foxglove_origin: Vec<String>,
        /// Join a fleet under this name (a-z, 0-9, '-', '_'): a staff hub (`pawlink hub`) then
        /// sees this dog and may E-STOP it, nothing else. See docs/fleet.md.
        #[arg(long, value_name = "NAME")]
        fleet: Option<String>,
        #[command(flatten)]
        zenoh: ZenohArgs,
    },
    /// Serve the staff's page over a fleet of dogs (each a `pawlink serve --fleet NAME`): a tile,
    /// an E-STOP per dog and an ALL-STOP. See docs/fleet.md.
    Hub {
        /// Address of the staff page (loopback).
        #[arg(long, default_value = "127.0.0.1:8070")]
        bind: SocketAddr,
        /// The hub's name, as each dog logs it with an E-STOP from here.
        #[arg(long, default_value = "hub")]
        name: String,
        /// The staff's token (generated when left out).
        #[arg(long)]
        operator_token: Option<String>,
        /// Serve other machines: HTTPS, and every other browser pairs with the code on the staff
        /// page (as `serve --lan`).
        #[arg(long)]
        lan: bool,
        /// With `--lan`: where the hub's certificate is kept (default ~/.local/state/pawlink/hub-tls).
        #[arg(long, requires = "lan")]
        tls_dir: Option<std::path::PathBuf>,
        #[command(flatten)]
        zenoh: ZenohArgs,
    },
    /// Evaluate a deployed gesture policy in the simulation and print its metrics.
    Eval {
        /// The gesture (G1 … G5).
        #[arg(long, default_value = "G1")]
        gesture: String,
        /// Number of episodes.
        #[arg(long, default_value_t = 100)]
        episodes: usize,
        /// Active seconds per episode.
        #[arg(long, default_value_t = 30.0)]
        seconds: f64,
        /// Seed of the initial-state randomisation.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Folder of policy manifests and ONNX files.
        #[arg(long)]
        policies: Option<std::path::PathBuf>,
        /// Print only the JSON report.
        #[arg(long)]
        json: bool,
        /// Also randomise the trunk's mass and the friction in every episode.
        #[arg(long)]
        randomise_physics: bool,
        /// Perturb every episode as a real robot differs: in every kind, or in those listed
        /// (physics, gains, latency, noise, pushes; ranges in `pawlink::perturb`). The episodes
        /// start from the unperturbed episodes' stands.
        #[arg(long, value_enum, value_delimiter = ',', num_args = 0.., default_missing_value = "all", conflicts_with = "randomise_physics")]
        perturb: Vec<PerturbKind>,
        /// Write the states of one episode (from the command through the return) as JSON lines.
        #[arg(long)]
        trace: Option<std::path::PathBuf>,
        /// The episode `--trace` records, from 0 (the report's `fallen_episodes` name them).
        #[arg(long, default_value_t = 0, requires = "trace")]
        trace_episode: usize,
    },
    /// Serve the Go1's UDP protocol from the simulation (a robot to test with).
    VirtualGo1 {
        /// Address of the sport-mode (high-level) controller.
        #[arg(long, default_value = "127.0.0.1:8082")]
        high: SocketAddr,
        /// Address of the motor (low-level) controller.
        #[arg(long, default_value = "127.0.0.1:8007")]
        low: SocketAddr,
        /// The level the virtual robot starts in.
        #[arg(long, value_enum, default_value_t = LevelArg::High)]
        level: LevelArg,
        /// Fraction of states to drop (0–1).
        #[arg(long, default_value_t = 0.0)]
        loss: f64,
        /// Milliseconds of delay on every state.
        #[arg(long, default_value_t = 0)]
        delay_ms: u64,
        /// Fraction of states sent with a corrupted CRC (0–1).
        #[arg(long, default_value_t = 0.0)]
        corrupt: f64,
        /// Answer the first state only this many seconds after the first command, as a robot
        /// that is still starting.
        #[arg(long, default_value_t = 0.0)]
        first_state_after: f64,
        /// Run the control loop at normal priority (by default it asks for real-time
        /// scheduling, as a real Go1's loop has a computer of its own).
        #[arg(long)]
        no_realtime: bool,
        /// How the dog is found at start: standing in sport mode, as a booted Go1, lying
        /// damped, or on its side after a fall (joint mode always starts damped).
        #[arg(long, value_enum, default_value_t = StartArg::Standing)]
        start: StartArg,
        /// Hang the dog in a stand: the trunk held in the air at 0.5 m, legs free (for the
        /// vendor's low-level examples).
        #[arg(long)]
        hung: bool,
        /// Play a consumer model (air, pro): motions over MQTT from a broker inside the virtual
        /// dog (`--mqtt`); HighCmds are answered but their motion fields ignored. Default: edu.
        #[arg(long, value_enum, default_value_t = Go1Model::Edu)]
        model: Go1Model,
        /// With `--model air|pro`: where the MQTT broker listens (port 0 picks a free port).
        #[arg(long, default_value = "127.0.0.1:1883")]
        mqtt: SocketAddr,
        /// With `--model air|pro`: seconds after which a stick without a new message counts as
        /// centred.
        #[arg(long, default_value_t = 0.5)]
        stick_timeout: f64,
        /// Print what the dog is doing (mode, position, body height, roll/pitch/yaw) and the
        /// link's counters (commands in, states out, CRC errors) on standard error this often.
        #[arg(long, value_name = "SECONDS")]
        status_every: Option<f64>,
    },
}

/// Where a fleet member or the hub finds the others (Zenoh). With no endpoint given, Zenoh's
/// multicast scouting finds them on the LAN; with endpoints, exactly those links and no multicast.
#[derive(Debug, clap::Args)]
struct ZenohArgs {
    /// Connect to this Zenoh endpoint (the hub or a Zenoh router), e.g. tcp/192.168.1.20:7447;
    /// repeatable.
    #[arg(long, value_name = "ENDPOINT")]
    zenoh_connect: Vec<String>,
    /// Listen on this Zenoh endpoint, e.g. tcp/0.0.0.0:7447; repeatable.
    #[arg(long, value_name = "ENDPOINT")]
    zenoh_listen: Vec<String>,
    /// A Zenoh configuration file (JSON5), read first: TLS, access control (docs/security.md).
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<std::path::PathBuf>,
}

impl ZenohArgs {
    fn network(self) -> pawlink_fleet::FleetNetwork {
        pawlink_fleet::FleetNetwork {
            connect: self.zenoh_connect,
            listen: self.zenoh_listen,
            config_file: self.zenoh_config,
        }
    }

    fn given(&self) -> bool {
        !self.zenoh_connect.is_empty() || !self.zenoh_listen.is_empty() || self.zenoh_config.is_some()
    }
}

/// `~/.local/state/pawlink/events.sqlite` (`$XDG_STATE_HOME/pawlink/…` where set); none
/// without a home.
fn default_event_log() -> Option<std::path::PathBuf> {
    let state = std::env::var_os("XDG_STATE_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".local/state")))?;
    Some(state.join("pawlink/events.sqlite"))
}

/// The LAN mode asked for with `--lan` and `--tls-dir`: the certificate in `tls_dir`, else in
/// `~/.local/state/pawlink/FOLDER` (under `$XDG_STATE_HOME` where set). `Err` when there is no
/// folder to keep it in (said on standard error).
fn lan_config(
    lan: bool,
    tls_dir: Option<std::path::PathBuf>,
    folder: &str,
) -> Result<Option<pawlink_server::app::LanConfig>, ()> {
    let default = || default_event_log().and_then(|log| log.parent().map(|dir| dir.join(folder)));
    match (lan, tls_dir.or_else(default)) {
        (false, _) => Ok(None),
        (true, Some(tls_dir)) => Ok(Some(pawlink_server::app::LanConfig { tls_dir })),
        (true, None) => {
            eprintln!("pawlink: --lan needs --tls-dir (there is no home folder to keep the certificate in)");
            Err(())
        }
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "pawlink=info,pawlink_server=info".into()),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let (
        robot,
        bind,
        operator_token,
        walk_timeout,
        go1,
        policies,
        gesture_seconds,
        robot_description,
        event_log,
        event_log_max_mb,
        lan,
        recordings,
        recordings_keep,
        recording_max_mb,
        foxglove,
        fleet,
    ) = match Cli::parse().command {
        CliCommand::Serve {
            robot,
            bind,
            operator_token,
            walk_timeout,
            go1_high,
            go1_level,
            go1_model,
            go1_mqtt,
            go1_low,
            go1_local,
            policies,
            gesture_seconds,
            robot_description,
            event_log,
            no_event_log,
            event_log_max_mb,
            lan,
            tls_dir,
            recordings,
            no_recordings,
            recordings_keep,
            recording_max_mb,
            foxglove,
            foxglove_origin,
            fleet,
            zenoh,
        } => {
            let fleet = match (fleet, zenoh.given()) {
                (None, false) => None,
                (None, true) => {
                    eprintln!("pawlink: --zenoh-connect, --zenoh-listen and --zenoh-config need --fleet NAME");
                    return ExitCode::FAILURE;
                }
                (Some(name), _) => match pawlink_fleet::DogName::new(&name) {
                    Ok(name) => Some(pawlink_server::fleet_member::FleetConfig { name, network: zenoh.network() }),
                    Err(e) => {
                        eprintln!("pawlink: --fleet: {e}");
                        return ExitCode::FAILURE;
                    }
                },
            };
            let go1 = pawlink::Go1Config {
                level: go1_level,
                model: go1_model,
                mqtt: go1_mqtt,
                high: go1_high,
                low: go1_low,
                local: go1_local,
            };
            let event_log = if no_event_log { None } else { event_log.or_else(default_event_log) };
            let recordings = if no_recordings {
                None
            } else {
                recordings.or_else(|| default_event_log().and_then(|l| l.parent().map(|d| d.join("recordings"))))
            };
            let Ok(lan) = lan_config(lan, tls_dir, "tls") else { return ExitCode::FAILURE };
            (
                robot,
                bind,
                operator_token,
                walk_timeout,
                go1,
                policies,
                gesture_seconds,
                robot_description,
                event_log,
                event_log_max_mb,
                lan,
                recordings,
                recordings_keep,
                recording_max_mb,
                (foxglove, foxglove_origin),
                fleet,
            )
        }
        CliCommand::Hub { bind, name, operator_token, lan, tls_dir, zenoh } => {
            let Ok(lan) = lan_config(lan, tls_dir, "hub-tls") else { return ExitCode::FAILURE };
            let config = pawlink_server::hub::HubConfig { bind, lan, name, operator_token, network: zenoh.network() };
            return hub(config);
        }
        CliCommand::Eval {
            gesture,
            episodes,
            seconds,
            seed,
            policies,
            json,
            randomise_physics,
            perturb,
            trace,
            trace_episode,
        } => {
            let trace = trace.map(|path| (path, trace_episode));
            let options = EvalOptions { episodes, seconds, seed, json, randomise_physics, perturb, trace };
            return eval(&gesture, options, policies);
        }
        CliCommand::VirtualGo1 {
            high,
            low,
            level,
            loss,
            delay_ms,
            corrupt,
            first_state_after,
            no_realtime,
            start,
            hung,
            model,
            mqtt,
            stick_timeout,
            status_every,
        } => {
            if !(0.01..=60.0).contains(&stick_timeout) {
                eprintln!("pawlink: --stick-timeout must be between 0.01 and 60 seconds");
                return ExitCode::FAILURE;
            }
            let app_link = model.mqtt_model().map(|model| pawlink_virtual_go1::app_link::AppLinkConfig {
                listen: mqtt,
                model,
                stick_timeout: std::time::Duration::from_secs_f64(stick_timeout),
            });
            if !(0.0..=60.0).contains(&first_state_after) {
                eprintln!("pawlink: --first-state-after must be between 0 and 60 seconds");
                return ExitCode::FAILURE;
            }
            if status_every.is_some_and(|s| !(0.01..=3600.0).contains(&s)) {
                eprintln!("pawlink: --status-every must be between 0.01 and 3600 seconds");
                return ExitCode::FAILURE;
            }
            let level = match level {
                LevelArg::High => pawlink_virtual_go1::Level::High,
                LevelArg::Low => pawlink_virtual_go1::Level::Low,
            };
            let faults = pawlink_virtual_go1::Faults {
                loss,
                delay: std::time::Duration::from_millis(delay_ms),
                corrupt,
                ..pawlink_virtual_go1::Faults::default()
            };
            let config = pawlink_virtual_go1::VirtualConfig {
                high,
                low,
                level,
                faults,
                realtime: !no_realtime,
                first_state_after: std::time::Duration::from_secs_f64(first_state_after),
                start: match start {
                    StartArg::Lying => pawlink_virtual_go1::Start::Lying,
                    StartArg::Standing => pawlink_virtual_go1::Start::Standing,
                    StartArg::Side => pawlink_virtual_go1::Start::OnSide,
                },
                hung,
                app_link,
                ..Default::default()
            };
            let status_every = status_every.map(std::time::Duration::from_secs_f64);
            return virtual_go1(config, loss, corrupt, status_every);
        }
    };
    if !(walk_timeout > 0.0 && walk_timeout.is_finite()) {
        eprintln!("pawlink: --walk-timeout must be a positive number of seconds");
        return ExitCode::FAILURE;
    }
    if gesture_seconds.is_some_and(|s| !(s > 0.0 && s <= 600.0)) {
        eprintln!("pawlink: --gesture-seconds must be between 0 and 600 seconds");
        return ExitCode::FAILURE;
    }
    let mut sim = pawlink_sim::SimConfig::default();
    sim.gesture_timing.active = gesture_seconds;
    let backend = BackendConfig { robot, sim, go1, policies };
    let config = ServerConfig {
        bind,
        operator_token,
        arbiter: ArbiterConfig { walk_timeout, ..ArbiterConfig::default() },
        robot_description,
        event_log,
        event_log_max_bytes: event_log_max_mb.map(|mb| mb.saturating_mul(1_000_000)),
        lan,
        recordings,
        recordings_keep,
        recording_max_bytes: recording_max_mb.map(|mb| mb.saturating_mul(1_000_000)),
        foxglove: foxglove.0,
        foxglove_origins: std::iter::once(pawlink_server::foxglove::FOXGLOVE_WEB_ORIGIN.to_owned())
            .chain(foxglove.1)
            .collect(),
        fleet,
    };
    let runtime = tokio::runtime::Runtime::new().expect("a tokio runtime");
    let (code, recorder) = runtime.block_on(async move {
        let mut server = match pawlink::serve(config, &backend).await {
            Ok(server) => server,
            Err(e) => {
                eprintln!("pawlink: {e}");
                return (ExitCode::FAILURE, None);
            }
        };
        // Whoever started us may stop reading stdout: never let that stop the server.
        let mut out = std::io::stdout();
        let scheme = if server.tls.is_some() { "https" } else { "http" };
        let _ = writeln!(out, "pawlink listening on {scheme}://{}", server.addr);
        let _ = writeln!(out, "operator (control): {}", server.operator_link());
        let _ = writeln!(out, "viewers (watch):    {}", server.viewer_link());
        if let Some(addr) = server.foxglove {
            let _ = writeln!(out, "Foxglove/Lichtblick: ws://{addr}");
        }
        if let Some(tls) = &server.tls {
            let _ = writeln!(out, "certificate SHA-256: {}", tls.fingerprint);
            let _ = writeln!(out, "public key SHA-256 (base64): {}", tls.spki_sha256);
            let _ = writeln!(out, "viewers pair with the code shown on the operator's page");
        }
        let _ = out.flush();
        let recorder = server.take_recorder();
        let mut terminate = match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(signal) => signal,
            Err(e) => {
                eprintln!("pawlink: cannot watch for SIGTERM: {e}");
                return (ExitCode::FAILURE, recorder);
            }
        };
        let code = tokio::select! {
            _ = server.wait() => ExitCode::FAILURE,
            _ = tokio::signal::ctrl_c() => ExitCode::SUCCESS,
            _ = terminate.recv() => ExitCode::SUCCESS,
        };
        eprintln!("pawlink: shutting down");
        (code, recorder)
    });
    // Stopping the runtime ends the state stream; the recorder then finishes its file.
    drop(runtime);
    if let Some(recorder) = recorder {
        let _ = recorder.join();
    }
    code
}

/// `pawlink hub`: serve the staff page until killed.
fn hub(config: pawlink_server::hub::HubConfig) -> ExitCode {
    if config.name.is_empty()
        || config.name.len() > pawlink_fleet::wire::MAX_WHO
        || config.name.chars().any(char::is_control)
    {
        eprintln!("pawlink: --name: 1 to 64 characters, no control characters");
        return ExitCode::FAILURE;
    }
    let runtime = tokio::runtime::Runtime::new().expect("a tokio runtime");
    runtime.block_on(async move {
        let hub = match pawlink_server::hub::start(config).await {
            Ok(hub) => hub,
            Err(e) => {
                eprintln!("pawlink: {e}");
                return ExitCode::FAILURE;
            }
        };
        let mut out = std::io::stdout();
        let scheme = if hub.tls.is_some() { "https" } else { "http" };
        let _ = writeln!(out, "pawlink hub listening on {scheme}://{}", hub.addr);
        let _ = writeln!(out, "staff page: {}", hub.link());
        if let Some(tls) = &hub.tls {
            let _ = writeln!(out, "certificate SHA-256: {}", tls.fingerprint);
            let _ = writeln!(out, "public key SHA-256 (base64): {}", tls.spki_sha256);
            let _ = writeln!(out, "other browsers pair with the code shown on the staff page");
        }
        let _ = out.flush();
        let Ok(mut terminate) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) else {
            eprintln!("pawlink: cannot watch for SIGTERM");
            return ExitCode::FAILURE;
        };
        tokio::select! {
            _ = hub.wait() => ExitCode::FAILURE,
            _ = tokio::signal::ctrl_c() => ExitCode::SUCCESS,
            _ = terminate.recv() => ExitCode::SUCCESS,
        }
    })
}

/// `pawlink virtual-go1`: serve until killed, printing its status every `status_every`.
fn virtual_go1(
    config: pawlink_virtual_go1::VirtualConfig,
    loss: f64,
    corrupt: f64,
    status_every: Option<std::time::Duration>,
) -> ExitCode {
    if !(0.0..=1.0).contains(&loss) || !(0.0..=1.0).contains(&corrupt) {
        eprintln!("pawlink: --loss and --corrupt are fractions between 0 and 1");
        return ExitCode::FAILURE;
    }
    match pawlink_virtual_go1::VirtualGo1::spawn(config) {
        Ok(robot) => {
            let mut out = std::io::stdout();
            let _ = writeln!(
                out,
                "virtual Go1 listening on udp://{} (high level), udp://{} (low level)",
                robot.high_addr(),
                robot.low_addr()
            );
            let _ = writeln!(out, "control loop: 500 Hz, {}", robot.scheduling());
            if let (Some(mqtt), Some(app)) = (robot.mqtt_addr(), config.app_link) {
                let _ = writeln!(out, "Go1 {}: the phone app's MQTT broker on tcp://{mqtt}", app.model);
            }
            let _ = out.flush();
            if let Some(every) = status_every {
                while robot.is_running() {
                    std::thread::sleep(every);
                    eprintln!("{}", robot.status());
                }
            }
            robot.wait();
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pawlink: cannot start the virtual Go1 on {} / {}: {e}", config.high, config.low);
            ExitCode::FAILURE
        }
    }
}

/// What `pawlink eval` was asked for.
struct EvalOptions {
    episodes: usize,
    seconds: f64,
    seed: u64,
    json: bool,
    randomise_physics: bool,
    perturb: Vec<PerturbKind>,
    /// Where to write the trace of which episode.
    trace: Option<(std::path::PathBuf, usize)>,
}

/// A kind of perturbation `pawlink eval --perturb` applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum PerturbKind {
    /// Every kind below.
    All,
    /// Trunk mass, foot friction, motor strength, joint damping and friction, contact softness.
    Physics,
    /// The motors' PD gains.
    Gains,
    /// Sensor and action latency.
    Latency,
    /// IMU and joint noise.
    Noise,
    /// Nudges on the trunk.
    Pushes,
}

/// The kinds listed, as the evaluation takes them.
fn perturb_factors(kinds: &[PerturbKind]) -> pawlink::perturb::Factors {
    use pawlink::perturb::Factors;
    kinds.iter().fold(Factors::default(), |f, kind| match kind {
        PerturbKind::All => Factors::ALL,
        PerturbKind::Physics => Factors { physics: true, ..f },
        PerturbKind::Gains => Factors { gains: true, ..f },
        PerturbKind::Latency => Factors { latency: true, ..f },
        PerturbKind::Noise => Factors { noise: true, ..f },
        PerturbKind::Pushes => Factors { pushes: true, ..f },
    })
}

/// `pawlink eval`: measure a gesture policy in the simulation.
fn eval(gesture: &str, options: EvalOptions, dir: Option<std::path::PathBuf>) -> ExitCode {
    let EvalOptions { episodes, seconds, seed, json, randomise_physics, perturb, trace } = options;
    let Some(gesture) = pawlink_robot::Gesture::from_name(gesture) else {
        eprintln!("pawlink: unknown gesture {gesture:?} (G1 … G5)");
        return ExitCode::FAILURE;
    };
    let dir = dir.unwrap_or_else(pawlink_policies::library::shipped_models_dir);
    let robot = pawlink_policies::RobotSpec::go1(Some(pawlink_sim::GO1_MJCF));
    let library = match pawlink_policies::PolicyLibrary::load_dir(&dir, &robot) {
        Ok(library) => library,
        Err(e) => {
            eprintln!("pawlink: {e}");
            return ExitCode::FAILURE;
        }
    };
    for warning in library.warnings() {
        eprintln!("pawlink: warning: {warning}");
    }
    let Some(program) = library.program(gesture) else {
        eprintln!("pawlink: no policy for {gesture} in {}", dir.display());
        return ExitCode::FAILURE;
    };
    // The height the gesture's policies hold, their period (the library makes them agree), and
    // whether one of them sends the paw to a target.
    let (target_height, control_period, measures_target) = {
        let manifests: Vec<(f64, f64, bool)> = program
            .segments
            .iter()
            .map(|segment| {
                let p = segment.policy.lock().unwrap_or_else(|e| e.into_inner());
                let m = p.manifest();
                (m.target_height, m.control_period, m.foot_target_body.is_some())
            })
            .collect();
        (manifests[0].0, manifests[0].1, manifests.iter().any(|(.., target)| *target))
    };
    let lifted_leg = if gesture == pawlink_robot::Gesture::G3 {
        pawlink_robot::Leg::FrontRight
    } else {
        pawlink_robot::Leg::FrontLeft
    } as usize;
    let rest_policy = (gesture == pawlink_robot::Gesture::G4).then(|| pawlink_policies::library::REST.to_owned());
    let config = pawlink::eval::EvalConfig {
        gesture,
        episodes,
        seconds,
        seed,
        target_height,
        randomise_physics,
        perturb: perturb_factors(&perturb),
        control_period,
        lifted_leg,
        measures_target,
        rest_policy,
    };
    let library: std::sync::Arc<dyn pawlink_robot::GestureLibrary> = std::sync::Arc::new(library);
    if let Some((path, index)) = trace {
        let written = pawlink::eval::trace(library.clone(), &config, index).and_then(|points| {
            let lines: Vec<String> =
                points.iter().map(|p| serde_json::to_string(p).expect("a trace point serialises")).collect();
            std::fs::write(&path, lines.join("\n") + "\n").map_err(|e| format!("cannot write {}: {e}", path.display()))
        });
        if let Err(e) = written {
            eprintln!("pawlink: {e}");
            return ExitCode::FAILURE;
        }
    }
    match pawlink::eval::evaluate(library, &config) {
        Ok((report, _)) => {
            let mut out = std::io::stdout();
            if !json {
                let _ = writeln!(out, "{}", pawlink::eval::table(&report));
            }
            let _ = writeln!(out, "{}", serde_json::to_string(&report).expect("a report serialises"));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pawlink: {e}");
            ExitCode::FAILURE
        }
    }
}
