//! `pawlink`: the server binary.

use std::io::Write;
use std::net::SocketAddr;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use pawlink_server::arbiter::ArbiterConfig;
use pawlink_server::{RobotKind, ServerConfig};

/// pawlink: gesture control of a Unitree Go1, real or simulated, from a web page.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: CliCommand,
}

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
    },
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "pawlink_server=info".into()),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let Cli { command: CliCommand::Serve { robot, bind, operator_token, walk_timeout } } = Cli::parse();
    if !(walk_timeout > 0.0 && walk_timeout.is_finite()) {
        eprintln!("pawlink: --walk-timeout must be a positive number of seconds");
        return ExitCode::FAILURE;
    }
    let config = ServerConfig {
        bind,
        robot,
        operator_token,
        arbiter: ArbiterConfig { walk_timeout, ..ArbiterConfig::default() },
        ..ServerConfig::default()
    };
    let runtime = tokio::runtime::Runtime::new().expect("a tokio runtime");
    runtime.block_on(async move {
        let server = match pawlink_server::start(config).await {
            Ok(server) => server,
            Err(e) => {
                eprintln!("pawlink: {e}");
                return ExitCode::FAILURE;
            }
        };
        // Whoever started us may stop reading stdout: never let that stop the server.
        let mut out = std::io::stdout();
        let _ = writeln!(out, "pawlink listening on http://{}", server.addr);
        let _ = writeln!(out, "operator (control): {}", server.operator_link());
        let _ = writeln!(out, "viewers (watch):    {}", server.viewer_link());
        let _ = out.flush();
        tokio::select! {
            _ = server.wait() => ExitCode::FAILURE,
            _ = tokio::signal::ctrl_c() => {
                eprintln!("pawlink: shutting down");
                ExitCode::SUCCESS
            }
        }
    })
}
