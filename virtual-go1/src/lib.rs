//! A virtual Go1: it listens where the robot's sport-mode controller listens, answers every
//! HighCmd with a HighState from the MuJoCo simulation at 500 Hz, and emulates the high-level
//! modes with the simulated Go1's own behaviours (stand up, stand down, balance, trot,
//! damping). Low-level frames (levelFlag 0xFF) are ignored, as the real robot in high-level
//! mode ignores them. Faults can be injected to test the driver: packet loss, delay, corrupted
//! CRCs and silence.

mod faults;
mod modes;
mod state;

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use pawlink_go1::{HIGH_CMD_LENGTH, HighCmd};
use pawlink_sim::{PhysicsParams, SimulatedGo1};

pub use faults::Faults;
use faults::Outbox;
use modes::ModeEmulator;

/// The robot's control period.
const PERIOD: Duration = Duration::from_millis(2);

/// A running virtual Go1; dropping it stops it.
pub struct VirtualGo1 {
    addr: SocketAddr,
    faults: Arc<Mutex<Faults>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl VirtualGo1 {
    /// Listen on `addr` (port 0 picks one) with a simulation of the given physics.
    pub fn spawn(addr: SocketAddr, physics: PhysicsParams, faults: Faults) -> io::Result<VirtualGo1> {
        let socket = UdpSocket::bind(addr)?;
        socket.set_nonblocking(true)?;
        let addr = socket.local_addr()?;
        let robot = SimulatedGo1::new(physics).map_err(io::Error::other)?;
        let faults = Arc::new(Mutex::new(faults));
        let stop = Arc::new(AtomicBool::new(false));
        let (thread_faults, thread_stop) = (faults.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("virtual-go1".into())
            .spawn(move || run(socket, robot, &thread_faults, &thread_stop))?;
        Ok(VirtualGo1 { addr, faults, stop, thread: Some(thread) })
    }

    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Change the injected faults.
    pub fn set_faults(&self, faults: Faults) {
        *self.faults.lock().unwrap_or_else(|e| e.into_inner()) = faults;
    }

    /// Serve until the thread ends.
    pub fn wait(mut self) {
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for VirtualGo1 {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn run(socket: UdpSocket, mut robot: SimulatedGo1, faults: &Mutex<Faults>, stop: &AtomicBool) {
    let mut emulator = ModeEmulator::default();
    let mut outbox = Outbox::default();
    let mut peer: Option<SocketAddr> = None;
    let mut rng = faults::Rng::new(0x5EED);
    let start = Instant::now();
    let sim_start = robot.time();
    let mut buf = [0u8; 2048];
    while !stop.load(Ordering::Relaxed) {
        while let Ok((n, from)) = socket.recv_from(&mut buf) {
            // Only well-formed high-level commands count; the real robot drops the rest.
            if n == HIGH_CMD_LENGTH
                && let Ok((cmd, _)) = HighCmd::decode(&buf[..n])
                && cmd.header.level_flag != pawlink_go1::LOW_LEVEL
            {
                peer = Some(from);
                if let Some(command) = emulator.on_command(&cmd, &robot.snapshot()) {
                    robot.apply(command);
                }
            }
        }
        let target = sim_start + start.elapsed().as_secs_f64();
        let mut steps = 0;
        while robot.time() < target && steps < 50 {
            robot.step();
            steps += 1;
        }
        if let Some(peer) = peer {
            let f = *faults.lock().unwrap_or_else(|e| e.into_inner());
            let packet = state::high_state(&robot.snapshot(), emulator.mode());
            outbox.post(packet, &f, &mut rng);
            outbox.deliver(&socket, peer);
        }
        std::thread::sleep(PERIOD);
    }
}
