"""The wide randomisation (what the real dog differs in): latencies, pushes, physics."""

from dataclasses import replace

import numpy as np

from pawlink_train.config import STAGES, EnvConfig, late_randomisation, wide_randomisation
from pawlink_train.env import Go1GestureEnv

WIDE = replace(EnvConfig(), randomisation=wide_randomisation())


def test_the_policy_sees_the_sensors_of_its_observation_latency_ago():
    env = Go1GestureEnv(2, STAGES[1], WIDE, seed=1)
    env.obs_latency[:] = env.decimation  # one control period
    rng = np.random.default_rng(0)
    env.step(rng.normal(0, 0.5, (2, 12)))
    true_q = env.read()["q"].copy()
    env.step(rng.normal(0, 0.5, (2, 12)))
    assert np.array_equal(env.observed_sensors()["q"], true_q)
    assert not np.allclose(env.read()["q"], true_q), "the joints moved meanwhile"
    env.obs_latency[:] = 0
    assert np.array_equal(env.observed_sensors()["q"], env.read()["q"])


def test_targets_reach_the_motors_up_to_two_periods_late():
    def joints_after(actions):
        env = Go1GestureEnv(1, STAGES[1], seed=0, randomise=False)
        env.latency[:] = 2 * env.decimation
        for a in actions:
            env.step(np.full((1, 12), a))
        return env.read()["q"][0]

    quiet, kicked = [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]
    assert np.array_equal(joints_after(quiet[:2]), joints_after(kicked[:2])), "not arrived after two periods"
    assert not np.allclose(joints_after(quiet), joints_after(kicked)), "arrived in the third"


def test_a_push_moves_the_trunk_and_ends():
    env = Go1GestureEnv(2, STAGES[1], WIDE, seed=2)
    env.next_push[:] = [0.0, np.inf]
    env.step(np.zeros((2, 12)))
    assert np.linalg.norm(env.datas[0].xfrc_applied[env.layout.trunk, :2]) >= 10.0
    assert not env.datas[1].xfrc_applied.any()
    for _ in range(10):  # 0.2 s: longer than a push
        env.step(np.zeros((2, 12)))
    assert not env.datas[0].xfrc_applied[env.layout.trunk].any(), "the push ended"
    assert env.next_push[0] >= 3.0, "the next one is scheduled"


def test_wide_physics_are_drawn_within_their_ranges():
    env = Go1GestureEnv(8, STAGES[1], WIDE, seed=3)
    nominal = Go1GestureEnv(1, STAGES[1], seed=3, randomise=False).models[0]
    rz = WIDE.randomisation
    for m in env.models:
        damping = m.dof_damping[6:] / nominal.dof_damping[6:]
        assert rz.joint_damping_scale[0] <= damping[0] <= rz.joint_damping_scale[1]
        assert np.allclose(damping, damping[0])
        assert rz.contact_timeconst[0] <= m.geom_solref[env.layout.floor, 0] <= rz.contact_timeconst[1]
    assert env.obs_latency.max() <= 20 and env.latency.max() <= 20
    assert len({round(float(m.dof_frictionloss[6]), 6) for m in env.models}) > 1, "drawn per environment"


def test_the_late_profile_draws_only_the_slow_half_of_the_wide_delays():
    late = replace(EnvConfig(), randomisation=late_randomisation())
    env = Go1GestureEnv(16, STAGES[1], late, seed=4)
    wide = WIDE.randomisation
    assert 10 <= env.latency.min() and env.latency.max() <= wide.latency_steps[1], "1-2 control periods"
    assert 5 <= env.obs_latency.min() and env.obs_latency.max() <= wide.obs_latency_steps[1], "10-40 ms"
    assert replace(late.randomisation, latency_steps=wide.latency_steps,
                   obs_latency_steps=wide.obs_latency_steps) == wide, "the rest as wide"
