//! A fixed-period loop clock: sleep until the next tick; after a stall, carry on from now
//! rather than rush to catch up.

use std::time::{Duration, Instant};

/// The clock of a loop with a fixed period.
pub struct Pacer {
    period: Duration,
    next: Instant,
}

impl Pacer {
    /// A clock whose first tick is now.
    pub fn new(period: Duration) -> Self {
        Pacer { period, next: Instant::now() }
    }

    /// Sleep until the next tick.
    pub fn wait(&mut self) {
        self.next += self.period;
        let now = Instant::now();
        if self.next > now {
            std::thread::sleep(self.next - now);
        } else {
            self.next = now;
        }
    }
}
