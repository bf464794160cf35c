//! The vendor SDK's safety helpers for low-level control, reimplemented: `PositionLimit` and
//! `PowerProtect` (Go1 figures).

use crate::common::{Imu, MotorState};
use crate::low::{LowCmd, LowState, MODE_DAMPING};

/// Joint position limits the vendor enforces on the Go1, per joint kind (hip, thigh, calf), rad.
pub const VENDOR_LIMITS: [(f32, f32); 3] = [(-1.047, 1.047), (-0.663, 2.966), (-2.721, -0.837)];
/// Power budget at factor 10, W.
const WATT_LIMIT: f32 = 1000.0;
/// Overloaded ticks tolerated before damping.
const OVERLOAD_TICKS: u32 = 5;

/// Check what both state messages report for values no healthy robot reports: the IMU's
/// quaternion must have unit norm, the 12 leg joints finite positions within ±10 rad and speeds
/// within ±100 rad/s.
pub fn check_body(imu: &Imu, motors: &[MotorState]) -> Result<(), String> {
    let norm = imu.quaternion.iter().map(|v| v * v).sum::<f32>().sqrt();
    if !(0.9..=1.1).contains(&norm) {
        return Err(format!("IMU quaternion of norm {norm}"));
    }
    for (i, m) in motors.iter().take(12).enumerate() {
        if !(m.q.is_finite() && m.q.abs() < 10.0 && m.dq.is_finite() && m.dq.abs() < 100.0) {
            return Err(format!("joint {i} at q {} rad, dq {} rad/s", m.q, m.dq));
        }
    }
    Ok(())
}

/// Clamp the 12 leg motors' position targets to the vendor limits, as `Safety::PositionLimit`
/// does (including its clamping of the "no position" sentinel).
pub fn position_limit(cmd: &mut LowCmd) {
    for (i, motor) in cmd.motors.iter_mut().take(12).enumerate() {
        let (lo, hi) = VENDOR_LIMITS[i % 3];
        motor.q = motor.q.max(lo).min(hi);
    }
}

/// `Safety::PowerProtect`: damp all motors once the joints' mechanical power has exceeded the
/// budget for more than a few consecutive ticks.
#[derive(Debug, Clone, Default)]
pub struct PowerGuard {
    overloaded: u32,
}

/// The guard's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Power {
    /// Within budget (or not for long).
    Ok,
    /// Over budget too long: the command was set to damping.
    Tripped,
}

impl PowerGuard {
    /// A guard that has seen no overload.
    pub fn new() -> Self {
        PowerGuard::default()
    }

    /// Check `state`'s power Σ|τ·q̇| against `factor`/10 × 1000 W (factor clamped to 1..10);
    /// on a trip, every motor of `cmd` is set to damping.
    pub fn check(&mut self, cmd: &mut LowCmd, state: &LowState, factor: u32) -> Power {
        let limit = factor.clamp(1, 10) as f32 / 10.0 * WATT_LIMIT;
        let power: f32 = state.motors.iter().take(12).map(|m| (m.tau_est * m.dq).abs()).sum();
        if power > limit {
            self.overloaded += 1;
        } else {
            self.overloaded = self.overloaded.saturating_sub(1);
        }
        if self.overloaded > OVERLOAD_TICKS {
            for motor in cmd.motors.iter_mut().take(12) {
                motor.mode = MODE_DAMPING;
            }
            Power::Tripped
        } else {
            Power::Ok
        }
    }
}
