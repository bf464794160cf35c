"""Train one curriculum stage or the whole curriculum with rsl_rl's PPO.

    python -m pawlink_train.train --stage all --run-dir runs/g1 --seed 1

Each stage runs for a fixed budget of environment steps, writes `log.csv` and a learning-curve
PNG, and checkpoints every few iterations to `<run-dir>/stage<k>/checkpoint.pt`; running the
same command again resumes where it stopped. Stage k > 1 starts from stage k − 1's final policy
(stage 4, the rest between lifts, from stage 1's: `StageConfig.init_stage`).
`--control-period 0.05` trains policies that run at 20 Hz (`config.at_control_period`);
`--randomisation wide` randomises what the real dog differs in (`config.wide_randomisation`);
`--randomisation late` the same with the loop's delays from the upper half of their ranges
(`config.late_randomisation`, for a short fine-tune); `--weight distribute=2` changes one reward
term's weight for the run (`config.with_weights`; the run's `config.json` records the weights used).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import torch

from .config import (
    NOMINAL_CONTROL_PERIOD,
    STAGES,
    EnvConfig,
    PpoConfig,
    RewardConstants,
    StageConfig,
    as_dict,
    at_control_period,
    check_reward_terms,
    late_randomisation,
    per_step_discount,
    wide_randomisation,
    with_weights,
)
from .env import Go1GestureEnv
from .hold_states import DEFAULT_MODELS, GESTURE_POLICIES, collect_gestures
from .vecenv import RslVecEnv

LOG_FIELDS = [
    "iteration", "env_steps", "step_reward", "episode_return", "episode_seconds", "episodes", "falls",
    "success", "value_loss", "surrogate_loss", "entropy", "action_std", "steps_per_second",
]


def rsl_config(ppo: PpoConfig, gamma: float, entropy_coef: float) -> dict:
    """The runner-style configuration dictionary rsl_rl's PPO is built from."""
    dist = {"class_name": "GaussianDistribution", "init_std": ppo.init_noise_std, "std_type": "scalar"}
    return {
        "num_steps_per_env": ppo.steps_per_env,
        "obs_groups": {"actor": ["policy"], "critic": ["policy", "privileged"]},
        "actor": {"class_name": "MLPModel", "hidden_dims": list(ppo.actor_hidden), "activation": ppo.activation,
                  "obs_normalization": True, "distribution_cfg": dist},
        "critic": {"class_name": "MLPModel", "hidden_dims": list(ppo.critic_hidden), "activation": ppo.activation,
                   "obs_normalization": True},
        "algorithm": {
            "class_name": "PPO",
            "num_learning_epochs": ppo.num_learning_epochs,
            "num_mini_batches": ppo.num_mini_batches,
            "clip_param": ppo.clip_param,
            "gamma": gamma,
            "lam": ppo.lam,
            "value_loss_coef": ppo.value_loss_coef,
            "entropy_coef": entropy_coef,
            "learning_rate": ppo.learning_rate,
            "max_grad_norm": ppo.max_grad_norm,
            "schedule": "adaptive",
            "desired_kl": ppo.desired_kl,
        },
        "multi_gpu": None,
    }


def build(stage_id: int, num_envs: int, seed: int, ppo: PpoConfig, env_cfg: EnvConfig, randomise: bool = True,
          hold_states=None, stage: StageConfig | None = None):
    """Environment, its rsl_rl adapter and a fresh PPO for one stage (`stage`: the stage's
    configuration as changed for this run; default `STAGES[stage_id]`)."""
    from rsl_rl.algorithms import PPO

    stage = stage or STAGES[stage_id]
    env = Go1GestureEnv(num_envs, stage, env_cfg, seed=seed, randomise=randomise, hold_states=hold_states)
    venv = RslVecEnv(env)
    # Discounts are written per 50 Hz step: the same horizons in seconds at the env's rate.
    period = env_cfg.control.control_period
    ppo = replace(ppo, lam=per_step_discount(ppo.lam, period))
    cfg = rsl_config(ppo, per_step_discount(stage.gamma, period), stage.entropy_coef)
    alg = PPO.construct_algorithm(venv.get_observations(), venv, cfg, "cpu")
    return env, venv, alg, cfg


def save_checkpoint(path: Path, alg, state: dict) -> None:
    """Write a checkpoint atomically (a crash mid-write keeps the previous one)."""
    tmp = path.with_suffix(".tmp")
    torch.save({"alg": alg.save(), **state, "torch_rng": torch.get_rng_state()}, tmp)
    os.replace(tmp, path)


def train_stage(stage_id: int, run_dir: Path, seed: int, budget_steps: int | None, num_envs: int,
                init_from: Path | None, ppo: PpoConfig | None = None, env_cfg: EnvConfig | None = None,
                checkpoint_every: int = 10, quiet: bool = False, hold_models: Path = DEFAULT_MODELS,
                hold_from=("g1",), weights: dict[str, float] | None = None, place_return: float = 0.0,
                stand_start: float = 0.0) -> Path:
    """Train one stage to its step budget (resuming a checkpoint if there is one); returns the
    path of the stage's final checkpoint. A stage that starts episodes from the lift's hold
    (`StageConfig.hold_start`) collects those states first, from the policies `hold_from` in
    `hold_models`. `weights` changes or adds reward weights (`config.with_weights`);
    `place_return` ends that fraction of the episodes in the deployed return's placed set-down
    (`StageConfig.place_return`); `stand_start` starts that fraction as a deployed gesture starts
    (`StageConfig.stand_start`)."""
    ppo = ppo or PpoConfig(num_envs=num_envs)
    env_cfg = env_cfg or EnvConfig()
    stage = with_weights(STAGES[stage_id], weights or {})
    if place_return:
        stage = replace(stage, place_return=place_return)
    if stand_start:
        stage = replace(stage, stand_start=stand_start)
    budget = budget_steps if budget_steps is not None else stage.budget_steps
    out = run_dir / f"stage{stage_id}"
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path = out / "checkpoint.pt"
    final_path = out / "final.pt"
    if final_path.exists():
        if not quiet:
            print(f"stage {stage_id}: already finished ({final_path})")
        return final_path
    torch.manual_seed(seed + 1000 * stage_id)
    holds = None
    if stage.hold_start > 0.0:
        holds = collect_gestures(hold_models, env_cfg, hold_from, seed=seed + 1000 * stage_id + 1)
        if not quiet:
            print(f"stage {stage_id}: {len(holds)} hold states of {', '.join(hold_from)} in {hold_models}")
    env, venv, alg, cfg = build(stage_id, ppo.num_envs, seed + 1000 * stage_id, ppo, env_cfg, hold_states=holds,
                                stage=stage)
    per_iter = ppo.num_envs * ppo.steps_per_env
    iterations = max(1, math.ceil(budget / per_iter))
    start_it = 0
    written = out / "config.json"
    if written.exists():
        before = json.loads(written.read_text())
        period = before["env"]["control"]["control_period"]
        if period != env_cfg.control.control_period:
            raise SystemExit(f"stage {stage_id}: {out} was trained with a control period of {period} s, "
                             f"not {env_cfg.control.control_period} s: use another --run-dir")
        changed = {key: (before["stage_config"].get(key, getattr(STAGES[stage_id], key)), getattr(stage, key))
                   for key in ("weights", "place_return", "stand_start")}
        then_alpha = before["env"].get("rewards", {}).get("alpha_target", list(RewardConstants().alpha_target))
        changed["alpha_target"] = (then_alpha, list(env_cfg.rewards.alpha_target))
        changed = {key: pair for key, pair in changed.items() if pair[0] != pair[1]}
        if changed:
            raise SystemExit(f"stage {stage_id}: {out} was trained with other settings (then, now: {changed}): "
                             "use another --run-dir")
    if ckpt_path.exists():
        saved = torch.load(ckpt_path, weights_only=False)
        alg.load(saved["alg"], None, strict=True)
        torch.set_rng_state(saved["torch_rng"])
        start_it = saved["iteration"] + 1
        if not quiet:
            print(f"stage {stage_id}: resuming at iteration {start_it}/{iterations}")
    elif init_from is not None:
        saved = torch.load(init_from, weights_only=False)
        alg.load(saved["alg"], {"actor": True, "critic": True}, strict=True)
        alg.get_policy().distribution.std_param.data[:] = ppo.init_noise_std * 0.6
        if not quiet:
            print(f"stage {stage_id}: starting from {init_from}")
    (out / "config.json").write_text(json.dumps(
        {"stage": stage_id, "stage_config": as_dict(stage), "env": as_dict(env_cfg), "ppo": as_dict(ppo),
         "seed": seed, "budget_steps": budget, "iterations": iterations}, indent=1))
    log_path = out / "log.csv"
    kept = []
    if log_path.exists() and start_it > 0:
        # Rows written after the checkpoint being resumed are redone: drop them.
        with open(log_path, newline="") as f:
            kept = [r for r in csv.DictReader(f) if int(r["iteration"]) < start_it]
    log = open(log_path, "w", newline="")
    writer = csv.DictWriter(log, fieldnames=LOG_FIELDS)
    writer.writeheader()
    writer.writerows(kept)
    obs = venv.get_observations()
    alg.train_mode()
    for it in range(start_it, iterations):
        t0 = time.time()
        reward_sum = 0.0
        with torch.inference_mode():
            for _ in range(ppo.steps_per_env):
                actions = alg.act(obs)
                obs, rewards, dones, extras = venv.step(actions)
                alg.process_env_step(obs, rewards, dones, extras)
                reward_sum += float(rewards.mean())
            alg.compute_returns(obs)
        losses = alg.update()
        elapsed = time.time() - t0
        stats = venv.take_stats()
        row = {
            "iteration": it,
            "env_steps": (it + 1) * per_iter,
            "step_reward": reward_sum / ppo.steps_per_env,
            **{k: stats[k] for k in ("episode_return", "episode_seconds", "episodes", "falls", "success")},
            "value_loss": losses.get("value", losses.get("value_function", float("nan"))),
            "surrogate_loss": losses.get("surrogate", float("nan")),
            "entropy": losses.get("entropy", float("nan")),
            "action_std": float(alg.get_policy().output_std.detach().mean()),
            "steps_per_second": per_iter / elapsed,
        }
        writer.writerow(row)
        log.flush()
        if not quiet:
            print(
                f"stage {stage_id} it {it + 1}/{iterations} steps {row['env_steps']} reward/step {row['step_reward']:.4f} "
                f"ep {row['episode_seconds']:.1f}s falls {row['falls']} success {row['success']:.3f} "
                f"std {row['action_std']:.2f} {row['steps_per_second']:.0f} steps/s",
                flush=True,
            )
        if (it + 1) % checkpoint_every == 0 or it + 1 == iterations:
            save_checkpoint(ckpt_path, alg, {"iteration": it, "stage": stage_id, "seed": seed})
    log.close()
    save_checkpoint(final_path, alg, {"iteration": iterations - 1, "stage": stage_id, "seed": seed})
    try:
        from .plot import learning_curve

        learning_curve(log_path, out / "learning_curve.png", f"stage {stage_id}: {stage.description}")
    except Exception as e:  # a missing plot must not lose a finished stage
        print(f"stage {stage_id}: no learning curve ({e})", file=sys.stderr)
    return final_path


def reward_weight(text: str) -> tuple[str, float]:
    """`TERM=W` of `--weight`, as (term, weight)."""
    name, sep, value = text.partition("=")
    try:
        if not sep:
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected TERM=WEIGHT (e.g. distribute=2), got {text!r}") from None


def main(argv=None) -> int:
    """Command line."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stage", default="all", help="1, 2, 3, 4 (the rest, from stage 1), or all (1 → 2 → 3); `k` needs the stage "
                   "it starts from unless --init-from")
    p.add_argument("--until", type=int, default=3, help="with --stage all: the last stage to train")
    p.add_argument("--run-dir", type=Path, required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--budget-steps", type=int, default=None, help="environment steps per stage (default: the stage's)")
    p.add_argument("--num-envs", type=int, default=64)
    p.add_argument("--steps-per-env", type=int, default=None)
    p.add_argument("--init-from", type=Path, default=None)
    p.add_argument("--from-scratch", action="store_true",
                   help="start the first stage from a random policy (the ablation without curriculum)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (1 is fastest on a small machine)")
    p.add_argument("--control-period", type=float, default=NOMINAL_CONTROL_PERIOD,
                   help="policy period, s (0.02: 50 Hz, 0.05: 20 Hz); a multiple of the 2 ms physics step")
    p.add_argument("--randomisation", choices=("default", "wide", "late"), default="default",
                   help="wide: also what the real dog differs in (config.wide_randomisation); late: wide with "
                   "the loop's delays from the upper half of their ranges (config.late_randomisation)")
    p.add_argument("--hold-models", type=Path, default=DEFAULT_MODELS,
                   help="the folder of the exported policies whose holds the rest stage starts from (stage 4)")
    p.add_argument("--hold-from", nargs="+", choices=GESTURE_POLICIES, default=["g1"],
                   help="whose holds: the lift g1 (shipped), and also the extension g2 (tried)")
    p.add_argument("--place-returns", type=float, default=0.0, metavar="FRACTION",
                   help="end this fraction of the episodes in the deployed return's placed set-down (placement.py)")
    p.add_argument("--alpha-target", type=float, nargs=3, metavar=("FR", "RR", "RL"),
                   help="r_distribute's target shares of the three support feet (RewardConstants.alpha_target; "
                   "default a third each)")
    p.add_argument("--stand-starts", type=float, default=0.0, metavar="FRACTION",
                   help="start this fraction of the episodes as a deployed gesture starts: stood at the default "
                   "pose first, then the player's settle blend")
    p.add_argument("--weight", action="append", default=[], metavar="TERM=W", type=reward_weight,
                   help="change (or add, or with 0 remove) one reward term's weight for this run; repeatable")
    a = p.parse_args(argv)
    weights = dict(a.weight)
    try:
        check_reward_terms(weights)
    except ValueError as e:
        p.error(str(e))
    env_cfg = at_control_period(a.control_period)
    if a.randomisation == "wide":
        env_cfg = replace(env_cfg, randomisation=wide_randomisation(a.control_period))
    elif a.randomisation == "late":
        env_cfg = replace(env_cfg, randomisation=late_randomisation(a.control_period))
    if a.alpha_target:
        if min(a.alpha_target) < 0.0 or abs(sum(a.alpha_target) - 1.0) > 1e-6:
            p.error(f"--alpha-target: three shares of at least 0 that add up to 1, not {a.alpha_target}")
        env_cfg = replace(env_cfg, rewards=replace(env_cfg.rewards, alpha_target=tuple(a.alpha_target)))
    torch.set_num_threads(a.threads)
    ppo = PpoConfig(num_envs=a.num_envs)
    if a.steps_per_env:
        ppo = PpoConfig(num_envs=a.num_envs, steps_per_env=a.steps_per_env)
    stages = list(range(1, a.until + 1)) if a.stage == "all" else [int(a.stage)]
    previous = a.init_from
    if previous is None and stages[0] > 1 and not a.from_scratch:
        init_stage = STAGES[stages[0]].init_stage or stages[0] - 1
        candidate = a.run_dir / f"stage{init_stage}" / "final.pt"
        if not candidate.exists():
            p.error(f"stage {stages[0]} starts from stage {init_stage}'s policy: {candidate} is missing")
        previous = candidate
    for s in stages:
        previous = train_stage(s, a.run_dir, a.seed, a.budget_steps, a.num_envs, previous, ppo=ppo, env_cfg=env_cfg,
                               hold_models=a.hold_models, hold_from=tuple(a.hold_from), weights=weights,
                               place_return=a.place_returns, stand_start=a.stand_starts)
    return 0


if __name__ == "__main__":
    sys.exit(main())
