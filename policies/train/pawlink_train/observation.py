"""The observation and action conventions shared with the Rust runtime (policies/src).

Both sides build the same vector from what the real Go1 reports and post-process actions the
same way; `parity.py` writes vectors that the Rust tests reproduce within 1e-5.
"""

from __future__ import annotations

import numpy as np

from .config import ControlConfig, ObservationConfig, POSITION_LIMITS, joint_kind


def quat_rotate_inverse(quat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate world vectors `v` (N, 3) into the body frame of unit quaternions `quat` (N, 4; w, x, y, z)."""
    w = quat[:, :1]
    u = quat[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v - w * t + np.cross(u, t)


def projected_gravity(quat: np.ndarray) -> np.ndarray:
    """The unit gravity direction in the body frame (0, 0, −1 when level)."""
    down = np.tile(np.array([0.0, 0.0, -1.0]), (quat.shape[0], 1))
    return quat_rotate_inverse(quat, down)


def build_observation(
    cfg: ObservationConfig,
    quat: np.ndarray,
    gyro: np.ndarray,
    accel: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    foot_force: np.ndarray,
    last_action: np.ndarray,
    default_pose: np.ndarray,
) -> np.ndarray:
    """The policy input (N, cfg.size) from IMU, joint and foot-force readings and the last
    (clipped) action, in the order of `cfg.layout`."""
    return np.concatenate(
        [
            projected_gravity(quat),
            gyro * cfg.gyro_scale,
            accel * cfg.accel_scale,
            (q - default_pose) * cfg.joint_pos_scale,
            dq * cfg.joint_vel_scale,
            foot_force * cfg.foot_force_scale,
            last_action,
        ],
        axis=1,
    )


def position_limits() -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper joint target limits, SDK order."""
    lo = np.array([POSITION_LIMITS[joint_kind(i)][0] for i in range(12)])
    hi = np.array([POSITION_LIMITS[joint_kind(i)][1] for i in range(12)])
    return lo, hi


def clip_action(cfg: ControlConfig, action: np.ndarray) -> np.ndarray:
    """The raw policy output clipped to ±action_clip (this is what the next observation sees)."""
    return np.clip(action, -cfg.action_clip, cfg.action_clip)


def joint_targets(cfg: ControlConfig, clipped: np.ndarray, previous: np.ndarray, default_pose: np.ndarray) -> np.ndarray:
    """Joint position targets from a clipped action: scale about the default pose, low-pass
    against the previous targets, limit the change per period, clamp to the joint limits."""
    raw = default_pose + cfg.action_scale * clipped
    smoothed = cfg.smoothing * raw + (1.0 - cfg.smoothing) * previous
    stepped = previous + np.clip(smoothed - previous, -cfg.max_target_step, cfg.max_target_step)
    lo, hi = position_limits()
    return np.clip(stepped, lo, hi)


def pd_torque(kp, kd, target: np.ndarray, q: np.ndarray, dq: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """τ = Kp (q* − q) − Kd q̇, clipped to the motors' torque limits."""
    return np.clip(kp * (target - q) - kd * dq, -limits, limits)
