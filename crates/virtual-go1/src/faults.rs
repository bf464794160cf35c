//! Injected link faults and the outgoing queue that applies them.

use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use pawlink_go1::{HighState, LowState};

/// What goes wrong on the virtual robot's side of the link.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Fraction of states not sent (0..1).
    pub loss: f64,
    /// Delay added to every state.
    pub delay: Duration,
    /// Fraction of states sent with a corrupted CRC (0..1).
    pub corrupt: f64,
    /// Send nothing at all.
    pub silent: bool,
    /// Front range sensor reading, m (`None`: open space, 2 m).
    pub obstacle: Option<f32>,
    /// Send states with a valid CRC but a broken IMU reading.
    pub garbage: bool,
    /// Report the trunk rolled this far, rad, whatever it does (an IMU that says the dog fell).
    pub rolled: Option<f32>,
}

impl Faults {
    /// Apply the faults that change a HighState's contents.
    pub fn distort_high(&self, state: &mut HighState) {
        if let Some(range) = self.obstacle {
            state.range_obstacle[0] = range;
        }
        if self.garbage {
            state.imu.quaternion = [f32::NAN; 4];
        }
        if let Some(roll) = self.rolled {
            state.imu.rpy[0] = roll;
            let (s, c) = (roll / 2.0).sin_cos();
            state.imu.quaternion = [c, s, 0.0, 0.0];
        }
    }

    /// Apply the faults that change a LowState's contents.
    pub fn distort_low(&self, state: &mut LowState) {
        if self.garbage {
            state.imu.quaternion = [f32::NAN; 4];
        }
    }
}

/// A small deterministic random source (xorshift64*).
pub struct Rng(u64);

impl Rng {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// States waiting for their (delayed) send time.
#[derive(Default)]
pub struct Outbox {
    queue: VecDeque<(Instant, Vec<u8>)>,
}

impl Outbox {
    /// Queue an encoded state under the current faults.
    pub fn post(&mut self, mut bytes: Vec<u8>, faults: &Faults, rng: &mut Rng) {
        if faults.silent || rng.unit() < faults.loss {
            return;
        }
        if rng.unit() < faults.corrupt {
            let last = bytes.len() - 1;
            bytes[last] ^= 0xA5;
        }
        self.queue.push_back((Instant::now() + faults.delay, bytes));
    }

    /// Send every state that is due; how many were sent.
    pub fn deliver(&mut self, socket: &UdpSocket, peer: SocketAddr) -> u64 {
        let mut sent = 0;
        while self.queue.front().is_some_and(|(due, _)| *due <= Instant::now()) {
            let (_, bytes) = self.queue.pop_front().expect("front exists");
            sent += u64::from(socket.send_to(&bytes, peer).is_ok());
        }
        sent
    }
}
