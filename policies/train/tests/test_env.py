"""The environment over the project's MJCF: shapes, determinism, terminations."""

import numpy as np

from pawlink_train.config import STAGES, EnvConfig
from pawlink_train.env import Go1GestureEnv


def test_holding_the_default_pose_stands_with_four_feet_loaded():
    env = Go1GestureEnv(4, STAGES[1], seed=0, randomise=False)
    for _ in range(50):
        obs, reward, terminated, timed_out, info = env.step(np.zeros((4, 12)))
    assert obs.shape == (4, EnvConfig().obs.size) and obs.dtype == np.float32
    assert not terminated.any() and not timed_out.any()
    assert (info.foot_force > 10).all(), info.foot_force
    assert ((info.base_height > 0.25) & (info.base_height < 0.31)).all(), info.base_height
    assert np.isfinite(reward).all()


def test_the_same_seed_gives_the_same_rollout():
    runs = []
    for _ in range(2):
        env = Go1GestureEnv(2, STAGES[2], seed=7)
        rng = np.random.default_rng(1)
        total = 0.0
        for _ in range(20):
            _, r, *_ = env.step(rng.normal(0, 0.5, (2, 12)))
            total += float(r.sum())
        runs.append(total)
    assert runs[0] == runs[1]


def test_a_fall_terminates_and_resets():
    env = Go1GestureEnv(1, STAGES[2], seed=0, randomise=False)
    env.datas[0].qpos[3:7] = [np.cos(0.6), np.sin(0.6), 0, 0]  # rolled 1.2 rad
    _, reward, terminated, _, _ = env.step(np.zeros((1, 12)))
    assert terminated[0] and reward[0] < -5
    assert env.episode_step[0] == 0, "the environment was reset"


def test_the_rest_stage_starts_some_episodes_with_the_paw_raised():
    from pawlink_train.config import FOOT_RADIUS, LIFT_LEG

    env = Go1GestureEnv(16, STAGES[4], seed=0, randomise=False)
    heights = np.array([d.site_xpos[env.layout.foot_sites[LIFT_LEG], 2] for d in env.datas]) - FOOT_RADIUS
    raised = heights > 0.05
    # 16 episodes at raised_start 0.5: both kinds of start, the raised paws 7–12 cm up.
    assert 3 <= raised.sum() <= 13, heights
    assert (heights[raised] < 0.13).all() and (heights[~raised] < 0.01).all(), heights
    # The other stages start from the stand only.
    env = Go1GestureEnv(16, STAGES[1], seed=0, randomise=False)
    heights = np.array([d.site_xpos[env.layout.foot_sites[LIFT_LEG], 2] for d in env.datas]) - FOOT_RADIUS
    assert (heights < 0.01).all(), heights


def test_the_rest_stage_counts_a_loaded_paw_as_success():
    from pawlink_train.config import LIFT_LEG

    env = Go1GestureEnv(16, STAGES[4], seed=0, randomise=False)
    raised = np.array([d.site_xpos[env.layout.foot_sites[LIFT_LEG], 2] for d in env.datas]) > 0.07
    _, _, _, _, info = env.step(np.zeros((16, 12)))
    assert (info.foot_force[~raised, LIFT_LEG] > 10.0).all(), info.foot_force
    assert (info.success == ~raised).all(), (info.success, raised)


def test_a_rest_episode_can_start_from_the_lifts_hold():
    from dataclasses import replace

    from pawlink_train.hold_states import HoldStates

    source = Go1GestureEnv(1, STAGES[2], seed=0, randomise=False)
    for _ in range(10):
        source.step(np.full((1, 12), 0.1))
    d = source.datas[0]
    bank = HoldStates(d.qpos[None].copy(), d.qvel[None].copy(), d.sensordata[None].copy(), source.targets.copy(),
                      source.target_history.copy(), source.last_action.copy())
    env = Go1GestureEnv(1, replace(STAGES[4], hold_start=1.0), seed=0, randomise=False, hold_states=bank)
    assert np.array_equal(env.datas[0].qpos, d.qpos) and np.array_equal(env.datas[0].qvel, d.qvel)
    assert np.array_equal(env.targets, source.targets) and np.array_equal(env.last_action, source.last_action)
    assert np.array_equal(env.obs, source.observe(noise=False)), "the policy sees the hold as the lift left it"
    plain = Go1GestureEnv(1, replace(STAGES[4], hold_start=0.0), seed=0, randomise=False, hold_states=bank)
    assert not np.array_equal(plain.datas[0].qpos, d.qpos), "without hold_start the episode starts from a stand"


def test_the_shipped_lift_and_extension_hold_the_paw_up_in_the_training_environment():
    from dataclasses import replace

    from pawlink_train.hold_states import DEFAULT_MODELS, collect_gestures

    holds = collect_gestures(DEFAULT_MODELS, EnvConfig(), ("g1", "g2"), num_envs=4)
    assert len(holds) >= 2 * 4 * 10, "most of the window's states of both hold the paw up"
    # A rest episode from some of the states of each, stepped once with the gesture's last action.
    env = Go1GestureEnv(16, replace(STAGES[4], hold_start=1.0), seed=0, randomise=False, hold_states=holds)
    _, _, terminated, _, info = env.step(env.last_action.copy())
    force = info.foot_force
    assert not terminated.any()
    assert (force[:, 1] < 5.0).all() and (force[:, [0, 2, 3]] > 10.0).all(), force


def test_every_reward_term_a_stage_may_weight_is_computed():
    from pawlink_train.config import REWARD_TERMS, with_weights

    stage = with_weights(STAGES[2], {name: 1.0 for name in REWARD_TERMS})
    env = Go1GestureEnv(2, stage, seed=0, randomise=False)
    _, reward, _, _, info = env.step(np.zeros((2, 12)))
    assert np.isfinite(reward).all()
    assert set(REWARD_TERMS) <= set(info.reward_terms), sorted(info.reward_terms)


def test_a_standing_start_stands_first_then_blends_into_the_policy_like_the_player():
    from dataclasses import replace

    from pawlink_train.env import SETTLE_TIME

    env = Go1GestureEnv(2, replace(STAGES[2], stand_start=1.0), seed=0, randomise=False)
    plain = Go1GestureEnv(2, STAGES[2], seed=0, randomise=False)
    assert env.settling.all() and not plain.settling.any()
    # Stood at the default pose: four feet loaded, not where the plain start drops the robot.
    assert (env.read()["force"] > 15.0).all() and (plain.read()["force"] < 15.0).any()
    stood = env.settle_from.copy()
    # At the default pose, the weight spread over the four feet, as the stand controller holds it.
    assert np.abs(stood - env.q_default).max() < 0.02, stood - env.q_default
    force = env.read()["force"]
    share = force.sum(axis=1, keepdims=True) / 4
    assert (np.abs(force - share) < 0.15 * share).all(), force
    action = np.full((2, 12), 2.0)
    env.step(action)
    # The first period sends the stood joints (the blend's weight is 0), then the policy's
    # targets take over within the settle time.
    np.testing.assert_allclose(env.target_history[:, 0], stood)
    for _ in range(int(round(SETTLE_TIME / env.cfg.control.control_period))):
        env.step(action)
    np.testing.assert_allclose(env.target_history[:, 0], env.targets)
    assert np.abs(env.targets - stood).max() > 0.1


def test_the_alpha_target_option_refuses_shares_that_do_not_add_up_to_one():
    import pytest

    from pawlink_train import train

    with pytest.raises(SystemExit):
        train.main(["--stage", "2", "--run-dir", "/nonexistent", "--alpha-target", "0.5", "0.3", "0.3"])


def test_the_standing_start_uses_the_deployed_stand_and_settle():
    import re

    from pawlink_train import env as E
    from pawlink_train.config import REPO_ROOT

    behaviour = (REPO_ROOT / "crates" / "robot" / "src" / "behaviour.rs").read_text()
    for name, value in (("KP", E.STAND_KP), ("KD", E.STAND_KD)):
        m = re.search(rf"pub const {name}: f64 = ([0-9.]+);", behaviour)
        assert m and float(m.group(1)) == value, name
    gesture = (REPO_ROOT / "crates" / "robot" / "src" / "gesture.rs").read_text()
    m = re.search(r"GestureTiming \{ settle: ([0-9.]+),", gesture)
    assert m and float(m.group(1)) == E.SETTLE_TIME
