"""Each reward term against values computed by hand."""

import math

import numpy as np
import pytest

from pawlink_train import rewards as R

# Feet at the corners of a 0.4 × 0.26 m rectangle, SDK order FR, FL, RR, RL.
FEET = np.array([[[0.2, -0.13], [0.2, 0.13], [-0.2, -0.13], [-0.2, 0.13]]])


def forces(fr, fl, rr, rl):
    return np.array([[fr, fl, rr, rl]], dtype=float)


def test_support_ratios_and_distribute():
    f = forces(40, 0, 20, 20)
    assert R.support_ratios(f) == pytest.approx(np.array([[0.5, 0.25, 0.25]]))
    # ‖α − (1/3, 1/3, 1/3)‖₁ = 1/6 + 1/12 + 1/12 = 1/3
    assert R.r_distribute(f, (1 / 3, 1 / 3, 1 / 3), 3.0)[0] == pytest.approx(math.exp(-1.0))
    assert R.r_distribute(forces(10, 5, 10, 10), (1 / 3, 1 / 3, 1 / 3), 3.0)[0] == pytest.approx(1.0)
    assert R.r_distribute(forces(0, 30, 0, 0), (1 / 3, 1 / 3, 1 / 3), 3.0)[0] == pytest.approx(math.exp(-3.0))


def test_centre_of_pressure_is_the_force_weighted_mean():
    cop = R.centre_of_pressure(forces(10, 10, 10, 10), FEET)
    assert cop[0] == pytest.approx([0.0, 0.0])
    cop = R.centre_of_pressure(forces(30, 0, 0, 10), FEET)
    assert cop[0] == pytest.approx([0.75 * 0.2 + 0.25 * -0.2, 0.75 * -0.13 + 0.25 * 0.13])


def test_anchor_edge_distance_is_positive_towards_the_lifted_foot():
    # The FR–RL diagonal passes through the origin: the centre is on the edge.
    assert R.anchor_edge_distance(np.array([[0.0, 0.0]]), FEET)[0] == pytest.approx(0.0)
    # Towards FL (+x, +y) is outside the support triangle.
    n = np.array([0.26, 0.4]) / math.hypot(0.26, 0.4)
    d = R.anchor_edge_distance(np.array([[0.01, 0.01]]), FEET)[0]
    assert d == pytest.approx(0.01 * n[0] + 0.01 * n[1])
    assert R.anchor_edge_distance(np.array([[-0.05, -0.05]]), FEET)[0] < 0


def test_cop_reward_is_full_only_delta_inside_the_triangle():
    assert R.r_cop(np.array([-0.05]), 40.0, 0.03)[0] == 1.0
    assert R.r_cop(np.array([-0.03]), 40.0, 0.03)[0] == 1.0
    assert R.r_cop(np.array([0.0]), 40.0, 0.03)[0] == pytest.approx(math.exp(-1.2))
    assert R.r_cop(np.array([0.02]), 40.0, 0.03)[0] == pytest.approx(math.exp(-2.0))


def test_unload():
    # φ_FL = 10 / 100 = 0.1; [0.1 − 0.08]+ = 0.02
    assert R.r_unload(forces(30, 10, 30, 30), 0.08, 10.0)[0] == pytest.approx(math.exp(-0.2))
    assert R.r_unload(forces(30, 0, 30, 30), 0.08, 10.0)[0] == 1.0


def test_support_is_a_product_of_logistics():
    sig = lambda x: 1 / (1 + math.exp(-x))  # noqa: E731
    got = R.r_support(forces(15, 0, 25, 5), 15.0, 0.4)[0]
    assert got == pytest.approx(sig(0.0) * sig(4.0) * sig(-4.0))


def test_no_contact():
    assert R.r_no_contact(forces(0, 5, 0, 0), 5.0, 1.0)[0] == pytest.approx(0.5)
    assert R.r_no_contact(forces(0, 0, 0, 0), 5.0, 1.0)[0] == pytest.approx(1 / (1 + math.exp(-5)))


def test_clearance_air_time_and_stage3_terms():
    assert R.r_clearance(np.array([0.0, 0.03, 0.5]), 0.005, 0.07) == pytest.approx([0.0, 0.025, 0.07])
    assert R.r_air_time(np.array([0.1, 0.7, 3.0]), 0.2, 1.0) == pytest.approx([0.0, 0.5, 1.0])
    assert R.r_clearance_extend(np.array([0.15]), 0.10, 400.0)[0] == pytest.approx(math.exp(-1.0))
    assert R.r_extend(np.array([[0.3, 0.1]]), (0.2, 0.1), 200.0)[0] == pytest.approx(math.exp(-2.0))
    assert R.r_height(np.array([0.28]), 0.27, 800.0)[0] == pytest.approx(math.exp(-0.08))


def test_stability_gate():
    level = np.array([[0.0, 0.0, -1.0]])
    assert R.stability_gate(level, np.array([0.0]), 0.06, 2.5)[0] == 1.0
    tilted = np.array([[math.sin(0.2), 0.0, -math.cos(0.2)]])
    assert R.stability_gate(tilted, np.array([2.5]), 0.06, 2.5)[0] == pytest.approx(
        math.exp(-math.sin(0.2) ** 2 / 0.06) * math.exp(-1.0)
    )


def test_regularisers():
    tau = np.array([[1.0, -2.0] + [0.0] * 10])
    assert R.p_torque(tau)[0] == 5.0
    limits = np.full(12, 2.0)
    assert R.p_torque_excess(tau, limits)[0] == pytest.approx(0.4)
    q = np.ones((1, 12))
    mask = np.array([1.0] * 3 + [0.0] * 3 + [1.0] * 6)
    assert R.p_default_pose(q, np.zeros(12), mask)[0] == 9.0
    speed = np.array([[0.1, 1.0, 0.2, 0.0]])
    assert R.p_slip(speed, forces(20, 0, 20, 20))[0] == pytest.approx(0.01 + 0.04)
    assert R.p_action_rate(np.ones((1, 12)), np.zeros((1, 12)))[0] == 12.0
    assert R.p_ang_vel(np.array([[1.0, 2.0, 0.0]]))[0] == 5.0


def test_touchdown_rewards_a_paw_that_is_down_and_lightly_loaded():
    band, down = (0.10, 0.22), np.zeros(1)
    # φ_FL = 15 / 120 = 0.125: inside the band.
    assert R.r_touchdown(forces(35, 15, 35, 35), down, band, 30.0, 30.0)[0] == pytest.approx(1.0)
    # A paw carrying a quarter of the weight is 0.03 over it.
    assert R.r_touchdown(forces(25, 25, 25, 25), down, band, 30.0, 30.0)[0] == pytest.approx(math.exp(-0.9))
    # An unloaded paw is 0.10 short of the band, and a hovering one (the old stance's, 1.5 cm
    # up) loses more: the reward leads it down before it touches.
    unloaded = forces(40, 0, 40, 40)
    assert R.r_touchdown(unloaded, down, band, 30.0, 30.0)[0] == pytest.approx(math.exp(-3.0))
    assert R.r_touchdown(unloaded, np.array([0.015]), band, 30.0, 30.0)[0] == pytest.approx(math.exp(-3.45))


def test_upright_and_peak_load():
    level, tilted = np.array([[0.0, 0.0, -1.0]]), np.array([[math.sin(0.035), 0.0, -math.cos(0.035)]])
    assert R.r_upright(level, 0.035)[0] == pytest.approx(1.0)
    assert R.r_upright(tilted, 0.035)[0] == pytest.approx(math.exp(-1.0))
    # 120 N in all: 30 N a foot on four; the heaviest foot of an even tripod carries 4/3 of it.
    assert R.peak_load(forces(40, 0, 40, 40))[0] == pytest.approx(4 / 3)
    assert R.peak_load(forces(54, 0, 36, 30))[0] == pytest.approx(1.8)
    assert R.peak_load(forces(0, 0, 0, 0))[0] == 0.0, "a dog in the air is not judged"
    assert R.r_peak_load(np.array([4 / 3, 1.8]), 1.4, 5.0) == pytest.approx([1.0, math.exp(-5.0 * (1.8 - 1.4))])


def test_a_run_may_change_a_stage_s_reward_weights_but_not_invent_terms():
    from pawlink_train.config import STAGES, with_weights

    stage = with_weights(STAGES[2], {"distribute": 2.0, "peak_load": 3.0, "air_time": 0.0})
    assert stage.weights["distribute"] == 2.0 and stage.weights["peak_load"] == 3.0
    assert "air_time" not in stage.weights and stage.weights["clearance"] == STAGES[2].weights["clearance"]
    assert STAGES[2].weights["distribute"] == 0.5, "the shipped stage is left as it was"
    with pytest.raises(ValueError, match="distribut"):
        with_weights(STAGES[2], {"distribut": 1.0})


def test_the_weight_option_parses_term_and_weight():
    import argparse

    from pawlink_train.train import reward_weight

    assert reward_weight("distribute=2") == ("distribute", 2.0)
    for bad in ("distribute", "distribute=x", "distribute:2"):
        with pytest.raises(argparse.ArgumentTypeError):
            reward_weight(bad)
