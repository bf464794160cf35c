//! States in robot-time order and the two clocks that pick what to draw: live (robot time
//! follows the wall clock a little behind the newest state, so that 50 Hz states render
//! smoothly at display rate) and replay (a recorded log at any speed).

use std::collections::VecDeque;

use crate::sample::Sample;

/// How far behind the newest state the live view draws: two state periods, so that the next
/// state is usually there to interpolate towards.
pub const LIVE_DELAY_S: f64 = 0.04;
/// With no state for this long the live view is stale.
pub const STALE_AFTER_MS: f64 = 500.0;
/// A clock error beyond this (a robot restart, a pause of the tab) resets the live clock.
const RESYNC_S: f64 = 0.25;
/// States kept for the live view.
pub const LIVE_CAPACITY: usize = 64;

/// Samples sorted by robot time.
#[derive(Debug, Default, Clone)]
pub struct Timeline {
    samples: VecDeque<Sample>,
    capacity: Option<usize>,
}

impl Timeline {
    /// A timeline for the live view: the newest [`LIVE_CAPACITY`] samples.
    pub fn live() -> Timeline {
        Timeline { samples: VecDeque::with_capacity(LIVE_CAPACITY), capacity: Some(LIVE_CAPACITY) }
    }

    /// A timeline that keeps everything (a replay).
    pub fn unbounded() -> Timeline {
        Timeline::default()
    }

    /// Add a sample. One older than the newest is dropped (`false`), unless it is older by more
    /// than a second, which means the robot's clock restarted: then the timeline starts again.
    pub fn push(&mut self, sample: Sample) -> bool {
        if let Some(last) = self.samples.back()
            && sample.t <= last.t
        {
            if last.t - sample.t > 1.0 {
                self.samples.clear();
            } else {
                return false;
            }
        }
        if self.capacity.is_some_and(|c| self.samples.len() >= c) {
            self.samples.pop_front();
        }
        self.samples.push_back(sample);
        true
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Robot time of the first and last sample.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.samples.front()?.t, self.samples.back()?.t))
    }

    /// The pose at robot time `t`, interpolated between the samples around it and clamped to
    /// the timeline's ends.
    pub fn at(&self, t: f64) -> Option<Sample> {
        let first = self.samples.front()?;
        let last = self.samples.back()?;
        if t <= first.t {
            return Some(first.clone());
        }
        if t >= last.t {
            return Some(last.clone());
        }
        let after = self.samples.partition_point(|s| s.t <= t);
        let (a, b) = (&self.samples[after - 1], &self.samples[after]);
        Some(a.lerp(b, ((t - a.t) / (b.t - a.t)) as f32))
    }
}

/// Maps the wall clock to the robot time to draw, from the arrival times of live states.
#[derive(Debug, Default, Clone)]
pub struct LiveClock {
    /// Wall time minus robot time, s, smoothed.
    offset: Option<f64>,
    last_arrival_ms: Option<f64>,
    last_drawn_t: f64,
}

impl LiveClock {
    /// A state with robot time `t` arrived at wall time `now_ms`.
    pub fn arrived(&mut self, t: f64, now_ms: f64) {
        let measured = now_ms / 1e3 - t;
        self.offset = Some(match self.offset {
            // Late arrivals (network jitter) pull the estimate only slowly; early ones at once.
            Some(offset) if (measured - offset).abs() < RESYNC_S => {
                if measured < offset {
                    measured
                } else {
                    offset + 0.05 * (measured - offset)
                }
            }
            _ => {
                self.last_drawn_t = f64::NEG_INFINITY;
                measured
            }
        });
        self.last_arrival_ms = Some(now_ms);
    }

    /// The robot time to draw at wall time `now_ms` (never earlier than the last one drawn).
    pub fn robot_time(&mut self, now_ms: f64) -> Option<f64> {
        let t = (now_ms / 1e3 - self.offset?) - LIVE_DELAY_S;
        self.last_drawn_t = self.last_drawn_t.max(t);
        Some(self.last_drawn_t)
    }

    /// Whether states have stopped: none yet, or none for [`STALE_AFTER_MS`].
    pub fn is_stale(&self, now_ms: f64) -> bool {
        self.last_arrival_ms.is_none_or(|last| now_ms - last > STALE_AFTER_MS)
    }
}

/// Plays a recorded timeline at a chosen speed.
#[derive(Debug, Clone)]
pub struct ReplayClock {
    /// Playback speed (1 = real time).
    pub speed: f64,
    /// Whether playback is paused.
    pub paused: bool,
    position: f64,
    last_wall_ms: Option<f64>,
}

impl ReplayClock {
    /// Start at robot time `t0`.
    pub fn new(t0: f64) -> ReplayClock {
        ReplayClock { speed: 1.0, paused: false, position: t0, last_wall_ms: None }
    }

    /// Jump to robot time `t`.
    pub fn seek(&mut self, t: f64) {
        self.position = t;
    }

    /// Advance to wall time `now_ms` and return the robot time to draw, kept within `span`.
    pub fn robot_time(&mut self, now_ms: f64, span: (f64, f64)) -> f64 {
        if let Some(last) = self.last_wall_ms
            && !self.paused
        {
            self.position += (now_ms - last) / 1e3 * self.speed;
        }
        self.last_wall_ms = Some(now_ms);
        self.position = self.position.clamp(span.0, span.1);
        self.position
    }
}

/// Read a recorded state log: JSON lines, each a `state` message (with or without its
/// `"type": "state"` envelope); other message types and blank lines are skipped. An unreadable
/// line is an error naming its line number.
pub fn parse_state_log(text: &str) -> Result<Timeline, String> {
    let mut timeline = Timeline::unbounded();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let value: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("line {}: not JSON ({e})", n + 1))?;
        if value.get("type").is_some_and(|t| t != "state") {
            continue;
        }
        let state: pawlink_protocol::StateMessage =
            serde_json::from_value(value).map_err(|e| format!("line {}: not a state message ({e})", n + 1))?;
        timeline.push(Sample::from_state(&state));
    }
    if timeline.is_empty() {
        return Err("the log holds no state messages".to_owned());
    }
    Ok(timeline)
}
