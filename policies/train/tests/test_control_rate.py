"""Policies trained for another control rate: the same behaviour in time as at 50 Hz."""

import math

import numpy as np

from pawlink_train.config import STAGES, EnvConfig, at_control_period, per_step_discount
from pawlink_train.env import Go1GestureEnv
from pawlink_train.observation import joint_targets


def test_the_nominal_period_is_the_default_environment():
    assert at_control_period(0.02) == EnvConfig()


def filtered_after(period: float, seconds: float, raw: float) -> float:
    """Where a target starting at 0 is after `seconds` of a constant raw target."""
    c = at_control_period(period).control
    target = np.zeros((1, 12))
    clipped = np.full((1, 12), raw)
    for _ in range(round(seconds / period)):
        target = joint_targets(c, clipped, target, np.zeros(12))
    return float(target[0, 0])


def test_at_20_hz_the_targets_follow_a_step_as_they_do_at_50_hz():
    # A small step (under the rate limit): the low-pass keeps its time constant.
    at_50, at_20 = filtered_after(0.02, 0.1, 0.2), filtered_after(0.05, 0.1, 0.2)
    assert math.isclose(at_50, at_20, rel_tol=1e-9), (at_50, at_20)
    # A large step: the rate limit is the same 10 rad/s at either rate, and the two (low-pass
    # and limit together, which is not linear) end up within 1 % of each other.
    assert math.isclose(filtered_after(0.05, 0.05, 3.0) / 0.05, 10.0, rel_tol=1e-9)
    assert math.isclose(filtered_after(0.02, 0.04, 3.0) / 0.04, 10.0, rel_tol=1e-9)
    at_50, at_20 = filtered_after(0.02, 0.1, 3.0), filtered_after(0.05, 0.1, 3.0)
    assert math.isclose(at_50, at_20, rel_tol=1e-2) and at_50 < 0.25 * 3.0, (at_50, at_20)


def test_discounts_keep_their_horizon_in_seconds():
    for gamma in (s.gamma for s in STAGES.values()):
        per_second_50 = gamma ** (1 / 0.02)
        per_second_20 = per_step_discount(gamma, 0.05) ** (1 / 0.05)
        assert math.isclose(per_second_50, per_second_20, rel_tol=1e-12)
    assert per_step_discount(0.99, 0.02) == 0.99


def test_a_20_hz_environment_runs_25_physics_steps_a_period_and_episodes_of_the_same_seconds():
    cfg = at_control_period(0.05)
    env = Go1GestureEnv(2, STAGES[1], cfg, seed=0, randomise=False)
    assert env.decimation == 25
    assert math.isclose(env.max_steps * 0.05, cfg.episode_seconds)
    for _ in range(20):  # 1 s of holding the default pose
        _, reward, terminated, _, info = env.step(np.zeros((2, 12)))
    assert not terminated.any() and np.isfinite(reward).all()
    assert (info.foot_force > 10).all(), info.foot_force
