//! The Go1 link: the driver's 500 Hz send period as the robot sees it (jitter), and the round
//! trip from a HighCmd to the next HighState of the virtual Go1, over loopback UDP.

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use pawlink_go1::driver::{DriverConfig, spawn};
use pawlink_go1::{CrcForm, HighCmd, HighState};
use pawlink_virtual_go1::{VirtualConfig, VirtualGo1};

use crate::Row;

const PERIODS: usize = 2500;
const ROUND_TRIPS: usize = 1000;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[(p / 100.0 * (sorted.len() - 1) as f64).round() as usize]
}

/// Stand in for the robot: time the driver's commands and answer each with a state.
fn send_period() -> Result<Vec<f64>, String> {
    let robot = UdpSocket::bind("127.0.0.1:0").map_err(|e| e.to_string())?;
    robot.set_read_timeout(Some(Duration::from_secs(2))).map_err(|e| e.to_string())?;
    let config = DriverConfig {
        robot: robot.local_addr().map_err(|e| e.to_string())?,
        local: "127.0.0.1:0".parse().expect("an address"),
        level_flag: 0,
        // As the server runs it (real-time where the machine allows it).
        realtime: true,
        app_broker: None,
    };
    let (_link, _driver, _) = spawn(config).map_err(|e| e.to_string())?;
    let state = HighState::default().encode(CrcForm::Plain);
    let mut buf = [0u8; 256];
    let mut arrivals = Vec::with_capacity(PERIODS + 1);
    while arrivals.len() <= PERIODS {
        let (_, from) = robot.recv_from(&mut buf).map_err(|e| format!("no command from the driver: {e}"))?;
        arrivals.push(Instant::now());
        let _ = robot.send_to(&state, from);
    }
    Ok(arrivals.windows(2).map(|w| (w[1] - w[0]).as_secs_f64() * 1e3).collect())
}

/// The virtual Go1's own period: the gaps between the HighStates it sends to one client that
/// keeps commanding it (as the driver does, every 2 ms), real-time scheduled where the machine
/// allows it, as `pawlink virtual-go1` runs.
fn state_period() -> Result<Vec<f64>, String> {
    let robot =
        VirtualGo1::spawn(VirtualConfig { realtime: true, ..VirtualConfig::default() }).map_err(|e| e.to_string())?;
    let socket = UdpSocket::bind("127.0.0.1:0").map_err(|e| e.to_string())?;
    socket.connect(robot.high_addr()).map_err(|e| e.to_string())?;
    socket.set_read_timeout(Some(Duration::from_millis(1))).map_err(|e| e.to_string())?;
    let cmd = HighCmd::default().encode(CrcForm::Plain);
    let mut buf = [0u8; 2048];
    let mut arrivals = Vec::with_capacity(PERIODS + 1);
    let mut next_command = Instant::now();
    let patience = Instant::now() + Duration::from_secs(30);
    while arrivals.len() <= PERIODS && Instant::now() < patience {
        if Instant::now() >= next_command {
            socket.send(&cmd).map_err(|e| e.to_string())?;
            next_command += Duration::from_millis(2);
        }
        if socket.recv(&mut buf).is_ok() {
            arrivals.push(Instant::now());
        }
    }
    if arrivals.len() <= PERIODS {
        return Err(format!("only {} states from the virtual Go1 in 30 s", arrivals.len()));
    }
    Ok(arrivals.windows(2).map(|w| (w[1] - w[0]).as_secs_f64() * 1e3).collect())
}

/// Send a command to the virtual Go1 and time the next state.
fn round_trips() -> Result<Vec<f64>, String> {
    let robot = VirtualGo1::spawn(VirtualConfig::default()).map_err(|e| e.to_string())?;
    let socket = UdpSocket::bind("127.0.0.1:0").map_err(|e| e.to_string())?;
    socket.connect(robot.high_addr()).map_err(|e| e.to_string())?;
    socket.set_read_timeout(Some(Duration::from_secs(2))).map_err(|e| e.to_string())?;
    let cmd = HighCmd::default().encode(CrcForm::Plain);
    let mut buf = [0u8; 2048];
    let mut samples = Vec::with_capacity(ROUND_TRIPS);
    // The first command makes the robot know its peer.
    socket.send(&cmd).map_err(|e| e.to_string())?;
    socket.recv(&mut buf).map_err(|e| format!("no state from the virtual Go1: {e}"))?;
    while samples.len() < ROUND_TRIPS {
        socket.set_nonblocking(true).map_err(|e| e.to_string())?;
        while socket.recv(&mut buf).is_ok() {}
        socket.set_nonblocking(false).map_err(|e| e.to_string())?;
        let sent = Instant::now();
        socket.send(&cmd).map_err(|e| e.to_string())?;
        socket.recv(&mut buf).map_err(|e| e.to_string())?;
        samples.push(sent.elapsed().as_secs_f64() * 1e3);
        std::thread::sleep(Duration::from_millis(3));
    }
    Ok(samples)
}

/// Measure both.
pub fn measure() -> Result<Vec<Row>, String> {
    let mut periods = send_period()?;
    periods.sort_by(f64::total_cmp);
    let mut trips = round_trips()?;
    trips.sort_by(f64::total_cmp);
    let mut states = state_period()?;
    states.sort_by(f64::total_cmp);
    let within = states.iter().filter(|p| (**p - 2.0).abs() <= 0.2).count();
    Ok(vec![
        Row {
            name: "Go1 driver send period (500 Hz loop)".into(),
            figure: format!(
                "p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
                percentile(&periods, 50.0),
                percentile(&periods, 99.0),
                periods[periods.len() - 1]
            ),
            notes: format!("{PERIODS} HighCmd inter-arrival times at a loopback stand-in robot (target 2 ms)"),
        },
        Row {
            name: "HighCmd → next HighState, virtual Go1".into(),
            figure: format!("p50 {:.3} ms, p99 {:.3} ms", percentile(&trips, 50.0), percentile(&trips, 99.0)),
            notes: format!("{ROUND_TRIPS} samples over loopback UDP; the virtual robot sends a state every 2 ms"),
        },
        Row {
            name: "virtual Go1 state period (500 Hz deadline)".into(),
            figure: format!(
                "p1 {:.3} ms, p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms; {:.1} % within 2 ± 0.2 ms",
                percentile(&states, 1.0),
                percentile(&states, 50.0),
                percentile(&states, 99.0),
                states[states.len() - 1],
                100.0 * within as f64 / states.len() as f64
            ),
            notes: format!(
                "{PERIODS} HighState inter-arrival times at a client commanding it every 2 ms over loopback UDP (target 2 ms)"
            ),
        },
    ])
}
