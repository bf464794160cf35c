//! The Go1's motor controllers in low-level mode: each motor follows its LowCmd entry with
//! τ = Kp·(q* − q) + Kd·(q̇* − q̇) + τff, clamped to the motor's peak torque; the "no target"
//! sentinels switch the position term off and aim the velocity term at rest; damping mode is
//! pure damping.

use pawlink_go1::LowCmd;
use pawlink_go1::low::{MODE_SERVO, POS_STOP_F, VEL_STOP_F};
use pawlink_robot::{JointKind, NUM_JOINTS};

/// Damping of a motor in damping mode, N·m·s/rad.
const DAMPING: f64 = 3.0;

/// Joint torques for the command at the measured joint state.
pub fn torques(cmd: &LowCmd, q: &[f64; NUM_JOINTS], dq: &[f64; NUM_JOINTS]) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|i| {
        let m = cmd.motors[i];
        let limit = JointKind::ALL[i % 3].torque_limit();
        let tau = if m.mode == MODE_SERVO {
            let position = if m.q.abs() >= POS_STOP_F * 0.5 { 0.0 } else { f64::from(m.kp) * (f64::from(m.q) - q[i]) };
            let target_velocity = if m.dq.abs() >= VEL_STOP_F * 0.5 { 0.0 } else { f64::from(m.dq) };
            position + f64::from(m.kd) * (target_velocity - dq[i]) + f64::from(m.tau)
        } else {
            -DAMPING * dq[i]
        };
        if tau.is_finite() { tau.clamp(-limit, limit) } else { 0.0 }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use pawlink_go1::MotorCmd;

    #[test]
    fn servo_mode_is_pd_with_feed_forward_and_clamped() {
        let mut cmd = LowCmd::default();
        cmd.motors[1] = MotorCmd { mode: MODE_SERVO, q: 1.0, dq: 0.0, tau: 0.5, kp: 20.0, kd: 0.5 };
        cmd.motors[2] = MotorCmd { mode: MODE_SERVO, q: -1.0, dq: 0.0, tau: 0.0, kp: 1000.0, kd: 0.0 };
        let q = [0.0; NUM_JOINTS];
        let mut dq = [0.0; NUM_JOINTS];
        dq[1] = 2.0;
        let tau = torques(&cmd, &q, &dq);
        assert!((tau[1] - (20.0 * 1.0 + 0.5 * -2.0 + 0.5)).abs() < 1e-5);
        assert_eq!(tau[2], -35.55, "clamped to the knee's peak torque");
        assert_eq!(tau[0], 0.0, "no target, no gains: no torque");
    }

    #[test]
    fn damping_mode_only_resists_motion() {
        let mut cmd = LowCmd::default();
        cmd.motors[4].mode = 0;
        let mut dq = [0.0; NUM_JOINTS];
        dq[4] = 1.5;
        assert_eq!(torques(&cmd, &[0.0; NUM_JOINTS], &dq)[4], -4.5);
    }
}
