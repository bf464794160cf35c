"""A time-series figure of one deployed gesture from `pawlink eval --trace FILE`:

    python -m pawlink_train.plot_trace trace.jsonl figure.png "G1, shipped policy"

Base height, the lifted paw's height, roll and pitch, and the four foot forces, with the
gesture's phases shaded.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PHASES = {0: ("settling", "#fde9c8"), 1: ("active", "#dff3e0"), 2: ("returning", "#fde9c8")}


def plot(trace: Path, png: Path, title: str) -> None:
    """Draw the figure."""
    points = [json.loads(line) for line in trace.read_text().splitlines() if line.strip()]
    t = [p["t"] for p in points]
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for ax in axes:
        start = 0
        for i in range(1, len(points) + 1):
            if i == len(points) or points[i]["phase"] != points[start]["phase"]:
                phase = points[start]["phase"]
                if phase in PHASES:
                    ax.axvspan(t[start], t[i - 1], color=PHASES[phase][1], lw=0)
                start = i
    axes[0].plot(t, [p["height"] for p in points])
    axes[0].set_ylabel("base height, m")
    axes[1].plot(t, [p["paw_height"] for p in points], color="tab:orange")
    axes[1].set_ylabel("lifted paw height, m")
    axes[2].plot(t, [p["roll_pitch"][0] * 57.2958 for p in points], label="roll")
    axes[2].plot(t, [p["roll_pitch"][1] * 57.2958 for p in points], label="pitch")
    axes[2].set_ylabel("degrees")
    axes[2].legend(loc="upper right")
    for k, leg in enumerate(("FR", "FL", "RR", "RL")):
        axes[3].plot(t, [p["foot_force"][k] for p in points], label=leg)
    axes[3].set_ylabel("foot force, N")
    axes[3].set_xlabel("seconds after the command (shading: settle, active, return)")
    axes[3].legend(loc="upper right", ncol=4)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    plot(Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3])
