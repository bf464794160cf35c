"""Summarise a seed study: one stage trained with several seeds (`<runs>/s<k>/stage<n>/log.csv`).

    python -m pawlink_train.seeds --runs policies/runs/seeds --stage 2 --png policies/results/seeds.png

Prints a Markdown table (final lift success of each seed: the mean of its last 10 iterations)
with mean ± sd and range, and draws every seed's reward curve.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def final(rows: list[dict], key: str, k: int = 10) -> float:
    """Mean of `key` over the last k iterations."""
    tail = rows[-k:]
    return sum(float(r[key]) for r in tail) / len(tail)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=Path, required=True)
    p.add_argument("--stage", type=int, default=2)
    p.add_argument("--png", type=Path, required=True)
    a = p.parse_args(argv)
    logs = sorted(a.runs.glob(f"s*/stage{a.stage}/log.csv"))
    if not logs:
        print(f"no logs under {a.runs}", file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(7, 4))
    rows_out = []
    for log in logs:
        with open(log, newline="") as f:
            rows = list(csv.DictReader(f))
        seed = log.parent.parent.name
        ax.plot([float(r["env_steps"]) / 1e6 for r in rows], [float(r["step_reward"]) for r in rows], label=seed)
        rows_out.append((seed, len(rows), int(float(rows[-1]["env_steps"])), final(rows, "success"), final(rows, "step_reward")))
    ax.set_xlabel("environment steps (millions)")
    ax.set_ylabel("reward / step")
    ax.set_title(f"stage {a.stage}, {len(logs)} seeds")
    ax.legend(ncol=3, fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png, dpi=90)
    successes = [r[3] for r in rows_out]
    print("| seed | iterations | env steps | final lift success | final reward / step |")
    print("|---|---|---|---|---|")
    for seed, its, steps, success, reward in rows_out:
        print(f"| {seed} | {its} | {steps:,} | {100 * success:.1f} % | {reward:.3f} |")
    sd = statistics.stdev(successes) if len(successes) > 1 else 0.0
    print(f"\nfinal lift success: mean {100 * statistics.mean(successes):.1f} ± {100 * sd:.1f} % "
          f"(range {100 * min(successes):.1f}–{100 * max(successes):.1f} %) over {len(successes)} seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
