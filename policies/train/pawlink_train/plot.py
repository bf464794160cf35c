"""Learning curves from a stage's `log.csv`."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_log(path: Path) -> dict[str, list[float]]:
    """Columns of a training log as floats."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0].keys() if rows else [])}


def learning_curve(log_path: Path, png_path: Path, title: str) -> None:
    """Reward per step, success rate and episode length against environment steps."""
    log = read_log(log_path)
    steps = [s / 1e6 for s in log["env_steps"]]
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    axes[0].plot(steps, log["step_reward"])
    axes[0].set_ylabel("reward / step")
    axes[1].plot(steps, log["success"])
    axes[1].set_ylabel("lift success")
    axes[1].set_ylim(-0.02, 1.02)
    axes[2].plot(steps, log["episode_seconds"])
    axes[2].set_ylabel("episode length, s")
    axes[2].set_xlabel("environment steps (millions)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=90)
    plt.close(fig)
