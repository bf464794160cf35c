//! The state of a link to the robot, judged from the arrival of valid states. A link is
//! *connecting* until states have arrived steadily (no gap over [`STATE_TIMEOUT`]) for
//! [`WARM_UP`]; then it is *up*, and it is *lost* once an up link has had no valid state for
//! [`STATE_TIMEOUT`]. A silence while connecting is no fault: the robot is still starting (a
//! Go1 takes a while after power-on, a virtual one after its process starts), so the warm-up
//! begins again and the motors stay damped. Only a link that was up and then went silent is a
//! lost link, which the drivers report as a fault.
//!
//! The same rule serves both levels (the high-level driver and the low-level one); times are
//! passed in, so the rule is tested without waiting.

use std::fmt;
use std::time::{Duration, Instant};

use pawlink_protocol::LinkState;

/// An up link without a valid state for this long is lost.
pub const STATE_TIMEOUT: Duration = Duration::from_millis(100);
/// States must arrive this long without a gap before the link counts as up.
pub const WARM_UP: Duration = Duration::from_secs(1);

/// A link's packet counters, for the texts that describe it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Commands sent.
    pub sent: u64,
    /// States received.
    pub received: u64,
    /// Datagrams refused (bad CRC, length or head).
    pub refused: u64,
}

impl fmt::Display for LinkStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sent {}, received {}, refused {}", self.sent, self.received, self.refused)
    }
}

/// Watches one link's states.
#[derive(Debug, Clone)]
pub struct LinkWatch {
    started: Instant,
    last_state_at: Option<Instant>,
    /// When the current unbroken run of states began (while connecting).
    streak_since: Option<Instant>,
    up: bool,
}

impl LinkWatch {
    /// A link that starts connecting at `now`.
    pub fn new(now: Instant) -> Self {
        LinkWatch { started: now, last_state_at: None, streak_since: None, up: false }
    }

    /// A valid state arrived at `now`.
    pub fn state_arrived(&mut self, now: Instant) {
        if !self.up {
            let broken = self.last_state_at.is_none_or(|at| now.saturating_duration_since(at) > STATE_TIMEOUT);
            if broken || self.streak_since.is_none() {
                self.streak_since = Some(now);
            }
            if self.streak_since.is_some_and(|since| now.saturating_duration_since(since) >= WARM_UP) {
                self.up = true;
                self.streak_since = None;
            }
        }
        self.last_state_at = Some(now);
    }

    /// Connecting or up (a lost link is still "up": see [`LinkWatch::lost`]).
    pub fn state(&self) -> LinkState {
        if self.up { LinkState::Up } else { LinkState::Connecting }
    }

    /// Whether the link was up and has had no valid state for [`STATE_TIMEOUT`] at `now`.
    pub fn lost(&self, now: Instant) -> bool {
        self.up && self.silence(now).is_some_and(|quiet| quiet > STATE_TIMEOUT)
    }

    /// How long since the last valid state, if there was one.
    pub fn silence(&self, now: Instant) -> Option<Duration> {
        self.last_state_at.map(|at| now.saturating_duration_since(at))
    }

    /// While connecting: what the link waits for, for people (`robot` names the robot's
    /// address, `counters` the link's counts); nothing is formatted once the link is up.
    pub fn note(&self, now: Instant, robot: impl fmt::Display, counters: impl fmt::Display) -> Option<String> {
        if self.up {
            return None;
        }
        let waited = now.saturating_duration_since(self.started).as_secs_f64();
        Some(match self.silence(now) {
            None => format!("waiting for the first state from the Go1 at {robot} ({waited:.0} s; {counters})"),
            Some(quiet) if quiet <= STATE_TIMEOUT => {
                format!("the Go1 at {robot} answers; checking that the link is steady ({counters})")
            }
            Some(quiet) => {
                format!("the Go1 at {robot} answered, then went quiet {:.1} s ago ({counters})", quiet.as_secs_f64())
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    /// States every `every` from `from` until (excluding) `until`, ms after `t0`.
    fn feed(watch: &mut LinkWatch, t0: Instant, from: u64, until: u64, every: u64) {
        for ms in (from..until).step_by(every as usize) {
            watch.state_arrived(t0 + MS * ms as u32);
        }
    }

    #[test]
    fn connecting_until_a_second_of_steady_states_then_up() {
        let t0 = Instant::now();
        let mut watch = LinkWatch::new(t0);
        assert_eq!(watch.state(), LinkState::Connecting);
        assert!(!watch.lost(t0 + MS * 5000), "never up, so never lost");
        assert!(watch.note(t0 + MS * 3000, "x", "sent 0").unwrap().contains("first state"));
        feed(&mut watch, t0, 500, 1400, 2);
        assert_eq!(watch.state(), LinkState::Connecting, "0.9 s of states is not yet steady");
        assert!(watch.note(t0 + MS * 1400, "x", "").unwrap().contains("steady"));
        feed(&mut watch, t0, 1400, 1600, 2);
        assert_eq!(watch.state(), LinkState::Up);
        assert_eq!(watch.note(t0 + MS * 1600, "x", ""), None);
    }

    #[test]
    fn a_gap_while_connecting_restarts_the_warm_up_and_is_no_loss() {
        let t0 = Instant::now();
        let mut watch = LinkWatch::new(t0);
        feed(&mut watch, t0, 0, 800, 2);
        assert!(!watch.lost(t0 + MS * 1000), "silent while connecting: not lost");
        assert!(watch.note(t0 + MS * 1000, "x", "").unwrap().contains("went quiet"));
        feed(&mut watch, t0, 1000, 1900, 2);
        assert_eq!(watch.state(), LinkState::Connecting, "the run began again at 1.0 s");
        feed(&mut watch, t0, 1900, 2100, 2);
        assert_eq!(watch.state(), LinkState::Up);
    }

    #[test]
    fn an_up_link_is_lost_after_the_timeout_and_only_then() {
        let t0 = Instant::now();
        let mut watch = LinkWatch::new(t0);
        feed(&mut watch, t0, 0, 1100, 2);
        let last = t0 + MS * 1098;
        assert!(!watch.lost(last + MS * 100), "exactly the timeout is not over it");
        assert!(watch.lost(last + MS * 101));
        watch.state_arrived(last + MS * 300);
        assert!(!watch.lost(last + MS * 300), "a state ends the loss");
        assert_eq!(watch.state(), LinkState::Up, "once up, a link stays up (its losses are faults)");
    }
}
