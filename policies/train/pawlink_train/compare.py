"""Training curves of the curriculum against direct training (the ablation), from the logs:

    python -m pawlink_train.compare --curriculum policies/runs/g1 --direct policies/runs/ablation_direct \
        --png policies/results/ablation_curves.png

Stage 2 of the curriculum is drawn after stage 1's steps, so both runs share one step axis.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .plot import read_log  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--curriculum", type=Path, required=True)
    p.add_argument("--direct", type=Path, required=True)
    p.add_argument("--png", type=Path, required=True)
    a = p.parse_args(argv)
    s1 = read_log(a.curriculum / "stage1" / "log.csv")
    s2 = read_log(a.curriculum / "stage2" / "log.csv")
    d = read_log(a.direct / "stage2" / "log.csv")
    offset = s1["env_steps"][-1]
    m = lambda xs, off=0.0: [(x + off) / 1e6 for x in xs]  # noqa: E731
    fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax[0].plot(m(s1["env_steps"]), s1["step_reward"], color="C0", label="curriculum: stage 1")
    ax[0].plot(m(s2["env_steps"], offset), s2["step_reward"], color="C1", label="curriculum: stage 2")
    ax[0].plot(m(d["env_steps"]), d["step_reward"], color="C2", label="direct (stage 2 rewards from scratch)")
    ax[0].set_ylabel("reward / step (own stage)")
    ax[0].legend(fontsize=8)
    ax[1].plot(m(s2["env_steps"], offset), s2["success"], color="C1", label="curriculum: stage 2")
    ax[1].plot(m(d["env_steps"]), d["success"], color="C2", label="direct")
    ax[1].set_ylabel("lift success (training)")
    ax[1].set_xlabel("environment steps (millions)")
    ax[1].legend(fontsize=8)
    fig.suptitle("G1 with and without the curriculum")
    fig.tight_layout()
    fig.savefig(a.png, dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
