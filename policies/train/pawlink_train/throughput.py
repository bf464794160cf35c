"""Training throughput, printed as Markdown table rows for BENCHMARKS.md (`cargo xtask bench`):
environment steps per second of the vectorised MuJoCo environment alone, and of PPO training
(collection and update) with the shipped configuration (64 environments, 50 steps each)."""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from .config import STAGES, PpoConfig
from .env import Go1GestureEnv
from .train import train_stage


def main() -> int:
    torch.set_num_threads(1)
    env = Go1GestureEnv(64, STAGES[2], seed=0)
    rng = np.random.default_rng(0)
    actions = rng.normal(0, 0.3, (100, 64, 12))
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    env_rate = 64 * len(actions) / (time.perf_counter() - start)
    ppo = PpoConfig()
    per_iter = ppo.num_envs * ppo.steps_per_env
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        train_stage(1, Path(tmp), 1, 4 * per_iter, ppo.num_envs, None, ppo=ppo, quiet=True)
        ppo_rate = 4 * per_iter / (time.perf_counter() - start)
    notes = "64 Go1s, 10 physics steps of 2 ms per 20 ms control step, one torch thread, CPU"
    print(f"| training environment alone | {env_rate:,.0f} env steps/s | {notes} |")
    print(f"| PPO training (collect + update, 4 iterations of 3,200 steps) | {ppo_rate:,.0f} env steps/s | {notes} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
