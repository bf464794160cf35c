//! How much a landmark signal jitters from frame to frame, measured on the face in view.
//!
//! A detector's landmarks jitter by a pixel or two whatever the face does; on a face 60 px wide
//! (1.2 m from a laptop camera) that is a sizeable part of a nod's signal, and it grows with
//! distance and falls with light. The jitter is read from the signal's second difference,
//! `x[t] − 2·x[t−1] + x[t−2]`: for independent noise of standard deviation σ its variance is
//! 6σ², while a nod or shake, slow against the frame rate, barely contributes. The short-term
//! estimate (an exponential average over `average_ms`) still rises during a fast nod, so the
//! estimate used is its lowest value over the last `floor_ms` (a noise floor): quiet moments
//! measure the noise, and a gesture does not raise its own threshold. The lowest of many
//! estimates reads low, the more so the fewer frames each averages: over 1 s at 18 frames a
//! second the floor of a generated face read its yaw jitter at two thirds of the true one, over
//! 2 s it is closer.

use std::collections::VecDeque;

/// The noise floor of one signal.
#[derive(Debug, Clone, Default)]
pub struct Jitter {
    previous: [Option<f64>; 2],
    last_ms: Option<f64>,
    /// When the first second difference came.
    since_ms: Option<f64>,
    /// Second differences averaged so far.
    samples: u32,
    variance: Option<f64>,
    /// The short-term standard deviation at each frame, for the floor.
    history: VecDeque<(f64, f64)>,
}

impl Jitter {
    /// Take the signal's raw (unsmoothed) value at `t_ms`; returns the noise floor (a standard
    /// deviation, in the signal's units) of estimates averaged over `average_ms`, or `None` until
    /// `warm_up_ms` of frames have measured it (an estimate from fewer frames may be far too low).
    pub fn push(&mut self, t_ms: f64, raw: f64, average_ms: f64, warm_up_ms: f64, floor_ms: f64) -> Option<f64> {
        if let [Some(older), Some(old)] = self.previous {
            let d2 = raw - 2.0 * old + older;
            let sample = d2 * d2 / 6.0;
            let dt = self.last_ms.map_or(0.0, |last| (t_ms - last).max(0.0));
            // A plain mean until the window is full (an average of one sample may be near zero,
            // and the floor would keep it), then an exponential average over the window.
            self.samples += 1;
            let weight = (1.0 - (-dt / average_ms.max(1e-9)).exp()).max(1.0 / f64::from(self.samples));
            self.variance = Some(self.variance.map_or(sample, |v| v + weight * (sample - v)));
            self.since_ms.get_or_insert(t_ms);
        }
        self.previous = [self.previous[1], Some(raw)];
        self.last_ms = Some(t_ms);
        let sigma = self.variance?.sqrt();
        if self.since_ms.is_none_or(|since| t_ms - since < warm_up_ms) {
            return None;
        }
        self.history.push_back((t_ms, sigma));
        while self.history.front().is_some_and(|&(t, _)| t_ms - t > floor_ms) {
            self.history.pop_front();
        }
        Some(self.history.iter().map(|&(_, s)| s).fold(f64::INFINITY, f64::min))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn the_floor_reads_the_noise_and_not_a_slow_swing() {
        let mut rng = Rng(7);
        let mut jitter = Jitter::default();
        let sigma = 0.01;
        let mut floor = None;
        for i in 0..300 {
            let t = f64::from(i) * 33.3;
            // Uniform noise in [−1, 1) has σ = 1/√3.
            let swing = 0.1 * (std::f64::consts::TAU * 1.5 * t / 1000.0).sin();
            floor = jitter.push(t, swing + sigma * 3f64.sqrt() * rng.between(-1.0, 1.0), 300.0, 300.0, 3000.0);
        }
        let floor = floor.expect("measured after 300 ms");
        assert!((floor - sigma).abs() < 0.5 * sigma, "floor {floor} for noise {sigma}");
    }

    #[test]
    fn nothing_is_claimed_before_the_window_has_been_measured() {
        let mut jitter = Jitter::default();
        assert_eq!(jitter.push(0.0, 0.0, 300.0, 300.0, 3000.0), None);
        assert_eq!(jitter.push(33.0, 0.0, 300.0, 300.0, 3000.0), None);
        assert_eq!(jitter.push(66.0, 0.0, 300.0, 300.0, 3000.0), None);
        assert_eq!(jitter.push(300.0, 0.0, 300.0, 300.0, 3000.0), None, "267 ms measured");
        assert_eq!(jitter.push(400.0, 0.0, 300.0, 300.0, 3000.0), Some(0.0), "367 ms measured");
    }
}
