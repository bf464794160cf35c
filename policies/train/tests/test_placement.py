"""The placed set-down in the training environment is the deployed one (policies/src/placement.rs)."""

import math
import re

import numpy as np
import pytest

from pawlink_train import placement as P
from pawlink_train.config import LIFT_LEG, REPO_ROOT, STAGES, default_pose

RUST = REPO_ROOT / "policies" / "src" / "placement.rs"


def hold():
    """A hold like G1's: FL raised (thigh up, knee bent), the support legs as in the stand."""
    q = np.array(default_pose())
    q[4] -= 0.6
    q[5] -= 0.4
    return q


def test_the_constants_are_the_rust_modules():
    text = RUST.read_text()
    for name in ("MOVE_TIME", "CLEARANCE", "DESCENT_SPEED", "TOUCHDOWN_FORCE", "MAX_DEPTH"):
        m = re.search(rf"pub const {name}: f64 = ([0-9.]+);", text)
        assert m, f"{name} not found in {RUST}"
        assert getattr(P, name) == float(m.group(1)), name


def test_inverse_undoes_forward():
    for leg in range(4):
        for q in ([0.0, 0.9, -1.8], [0.3, 0.4, -1.0], [-0.5, 1.5, -2.6]):
            back = P.inverse(leg, P.foot_position(leg, q))
            assert back is not None and np.allclose(back, q, atol=1e-9), (leg, q, back)
    assert P.inverse(LIFT_LEG, [0.0, 0.0, -0.6]) is None, "beyond the leg's reach"


def test_the_carry_starts_at_the_hold_and_ends_above_the_stand_foot():
    stand, h = np.array(default_pose()), hold()
    p = P.Placement(LIFT_LEG, 1.0, h, stand, stand)
    assert np.allclose(p.step(1.0, 0.0, 0.02), h[3:6], atol=1e-9)
    end = P.foot_position(LIFT_LEG, p.step(1.0 + P.MOVE_TIME - 1e-9, 0.0, 0.02))
    stand_foot = P.foot_position(LIFT_LEG, stand[3:6])
    assert np.allclose(end[:2], stand_foot[:2], atol=1e-6)
    assert end[2] == pytest.approx(stand_foot[2] + P.CLEARANCE, abs=1e-6)


def test_the_descent_stops_at_the_touchdown_or_gives_up_below_the_ground():
    stand, h = np.array(default_pose()), hold()
    p = P.Placement(LIFT_LEG, 0.0, h, stand, stand)
    t, lowest = P.MOVE_TIME, math.inf
    while (angles := p.step(t, 0.0, 0.02)) is not None:
        lowest = min(lowest, P.foot_position(LIFT_LEG, angles)[2])
        t += 0.02
        assert t < 10.0
    ground = P.foot_position(2, stand[6:9])[2]
    assert lowest == pytest.approx(ground - P.MAX_DEPTH, abs=1e-3)
    p = P.Placement(LIFT_LEG, 0.0, h, stand, stand)
    assert p.step(P.MOVE_TIME + 0.1, 3.0, 0.02) is not None, "a light touch is not a touchdown"
    assert p.step(P.MOVE_TIME + 0.12, P.TOUCHDOWN_FORCE + 1.0, 0.02) is None


def test_placed_episodes_lower_the_paw_and_end_when_it_is_down():
    from dataclasses import replace

    from pawlink_train.config import FOOT_RADIUS
    from pawlink_train.env import Go1GestureEnv

    stage = replace(STAGES[4], raised_start=1.0, hold_start=0.0, place_return=1.0, place_after=(0.5, 0.5))
    env = Go1GestureEnv(2, stage, seed=0, randomise=False)
    start = env.datas[0].site_xpos[env.layout.foot_sites[LIFT_LEG], 2] - FOOT_RADIUS
    assert start > 0.05, "the paw starts raised"
    ended = None
    for k in range(200):
        _, _, terminated, timed_out, info = env.step(np.zeros((2, 12)))
        assert not terminated.any()
        if timed_out[0]:
            ended = k
            break
        loaded = info.foot_force[0, LIFT_LEG]
    assert ended is not None, "the placement ended the episode"
    seconds = (ended + 1) * env.cfg.control.control_period
    assert 0.5 + P.MOVE_TIME < seconds < 0.5 + P.MOVE_TIME + (P.CLEARANCE + P.MAX_DEPTH) / P.DESCENT_SPEED + 0.1
    assert loaded > 0.5 * P.TOUCHDOWN_FORCE, f"the paw came down ({loaded:.1f} N a period before the end)"
