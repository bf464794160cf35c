//! A modelled battery for the simulated Go1, so that the page shows the battery as with the
//! real robot: a 6-cell lithium pack of 130 Wh (the Go1's 21.6 V, 6 Ah), drained by the
//! electronics, by the motors' mechanical power at 60 % efficiency and by their copper losses.

/// Pack capacity, Wh.
const CAPACITY_WH: f64 = 130.0;
/// Cells in series.
const CELLS: f64 = 6.0;
/// Electronics (computers, sensors), W.
const IDLE_W: f64 = 40.0;
/// Share of electrical power that becomes mechanical power.
const EFFICIENCY: f64 = 0.6;
/// Copper loss per joint, W per (N·m)².
const COPPER_W_PER_NM2: f64 = 0.05;

/// The battery's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Battery {
    energy_wh: f64,
}

impl Battery {
    /// A battery charged to `percent`.
    pub fn new(percent: f64) -> Self {
        Battery { energy_wh: CAPACITY_WH * percent.clamp(0.0, 100.0) / 100.0 }
    }

    /// Drain for `dt` seconds at the given joint torques and speeds.
    pub fn drain(&mut self, tau: &[f64], dq: &[f64], dt: f64) {
        let mechanical: f64 = tau.iter().zip(dq).map(|(t, v)| (t * v).abs()).sum();
        let copper: f64 = tau.iter().map(|t| COPPER_W_PER_NM2 * t * t).sum();
        let power = IDLE_W + mechanical / EFFICIENCY + copper;
        self.energy_wh = (self.energy_wh - power * dt / 3600.0).max(0.0);
    }

    /// State of charge, %.
    pub fn percent(&self) -> f64 {
        100.0 * self.energy_wh / CAPACITY_WH
    }

    /// Pack voltage, V: 3.3 V a cell empty to 4.2 V full.
    pub fn voltage(&self) -> f64 {
        CELLS * (3.3 + 0.9 * self.percent() / 100.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idle_drain_matches_the_electronics_power() {
        let mut b = Battery::new(100.0);
        b.drain(&[0.0; 12], &[0.0; 12], 3600.0);
        assert!((b.percent() - 100.0 * (1.0 - IDLE_W / CAPACITY_WH)).abs() < 1e-9);
        assert!(b.voltage() < 6.0 * 4.2);
    }

    #[test]
    fn work_drains_faster_and_the_charge_stops_at_zero() {
        let (mut idle, mut busy) = (Battery::new(50.0), Battery::new(50.0));
        idle.drain(&[0.0; 12], &[0.0; 12], 60.0);
        busy.drain(&[10.0; 12], &[5.0; 12], 60.0);
        assert!(busy.percent() < idle.percent());
        busy.drain(&[20.0; 12], &[20.0; 12], 1e6);
        assert_eq!(busy.percent(), 0.0);
    }
}
