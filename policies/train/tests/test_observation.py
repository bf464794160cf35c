"""The observation and action conventions (the Rust runtime mirrors them)."""

import math

import numpy as np
import pytest

from pawlink_train.config import ControlConfig, ObservationConfig, default_pose, stand_leg_angles
from pawlink_train.observation import build_observation, joint_targets, pd_torque, position_limits, projected_gravity


def test_default_pose_puts_the_foot_0_28_m_below_the_thigh_joint():
    _, thigh, calf = stand_leg_angles()
    l = 0.213
    x = -l * math.sin(thigh) - l * math.sin(thigh + calf)
    z = -l * math.cos(thigh) - l * math.cos(thigh + calf)
    assert x == pytest.approx(0.0, abs=1e-12) and z == pytest.approx(-0.28)
    assert len(default_pose()) == 12


def test_projected_gravity():
    assert projected_gravity(np.array([[1.0, 0, 0, 0]]))[0] == pytest.approx([0, 0, -1])
    half = 0.15  # 0.3 rad about +y
    g = projected_gravity(np.array([[math.cos(half), 0, math.sin(half), 0]]))[0]
    assert g == pytest.approx([math.sin(0.3), 0, -math.cos(0.3)])


def test_observation_layout_and_scales():
    cfg = ObservationConfig()
    q0 = np.array(default_pose())
    obs = build_observation(cfg, np.array([[1.0, 0, 0, 0]]), np.array([[4.0, 0, 0]]), np.array([[0, 0, 9.81]]),
                            (q0 + 0.1)[None], np.full((1, 12), 2.0), np.array([[10.0, 20, 30, 40]]),
                            np.full((1, 12), -1.0), q0)
    assert obs.shape == (1, cfg.size) == (1, 49)
    assert obs[0, :3] == pytest.approx([0, 0, -1])
    assert obs[0, 3] == pytest.approx(1.0)
    assert obs[0, 8] == pytest.approx(0.981)
    assert obs[0, 9:21] == pytest.approx([0.1] * 12)
    assert obs[0, 21:33] == pytest.approx([0.1] * 12)
    assert obs[0, 33:37] == pytest.approx([0.1, 0.2, 0.3, 0.4])
    assert obs[0, 37:] == pytest.approx([-1.0] * 12)


def test_targets_are_smoothed_rate_limited_and_clamped():
    c = ControlConfig()
    q0 = np.array(default_pose())
    # From the default pose, a full action: raw target q0 + 0.25·3 = q0 + 0.75, smoothed to 0.6,
    # limited to one step of 0.2.
    t = joint_targets(c, np.full((1, 12), 3.0), q0[None], q0)
    assert t[0] == pytest.approx(np.minimum(q0 + 0.2, position_limits()[1]))
    # A small action passes the step limit: 0.8 · (q0 + 0.05) + 0.2 · q0 = q0 + 0.04.
    t = joint_targets(c, np.full((1, 12), 0.2), q0[None], q0)
    assert t[0] == pytest.approx(q0 + 0.04)
    lo, hi = position_limits()
    t = joint_targets(c, np.full((1, 12), -3.0), lo[None], q0)
    assert (t[0] >= lo).all() and (t[0] <= hi).all()


def test_pd_torque_is_clipped():
    tau = pd_torque(40.0, 1.0, np.array([1.0, 0.0]), np.array([0.0, 0.0]), np.array([0.0, 30.0]), np.array([23.7, 23.7]))
    assert tau == pytest.approx([23.7, -23.7])
