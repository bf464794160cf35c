"""A smoke run of the whole pipeline on a tiny budget, for CI:

    python -m pawlink_train.smoke --out /tmp/pawlink-smoke

Trains every curriculum stage (each from the previous one's checkpoint), checks that the losses
stay finite and that stage 1's reward rises, resumes a stage from its checkpoint, and exports
each stage to ONNX (which checks torch against onnxruntime within 1e-5); then trains stage 1
for two iterations at 20 Hz and exports it with its rate's conventions (`models_20hz`). Exit
status 0 when all of that holds.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import shutil
import sys
from pathlib import Path

import torch

from .config import PpoConfig, at_control_period
from .export import main as export
from .train import train_stage


def read_log(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--stage1-iterations", type=int, default=40)
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    if a.out.exists():
        shutil.rmtree(a.out)
    ppo = PpoConfig(num_envs=32, steps_per_env=50)
    per_iter = ppo.num_envs * ppo.steps_per_env
    failures = []
    previous = None
    for stage, iterations in ((1, a.stage1_iterations), (2, 4), (3, 4)):
        # Stage 2 stops half-way and resumes from its checkpoint, as across sessions.
        if stage == 2:
            train_stage(stage, a.out, 1, 2 * per_iter, ppo.num_envs, previous, ppo=ppo, checkpoint_every=2, quiet=True)
            (a.out / "stage2" / "final.pt").unlink()
        previous = train_stage(stage, a.out, 1, iterations * per_iter, ppo.num_envs, previous, ppo=ppo,
                               checkpoint_every=2, quiet=True)
        rows = read_log(a.out / f"stage{stage}" / "log.csv")
        if len(rows) != iterations:
            failures.append(f"stage {stage}: {len(rows)} log rows for {iterations} iterations")
        for r in rows:
            for key in ("value_loss", "surrogate_loss", "step_reward"):
                if not math.isfinite(float(r[key])):
                    failures.append(f"stage {stage} iteration {r['iteration']}: {key} = {r[key]}")
        rewards = [float(r["step_reward"]) for r in rows]
        print(f"stage {stage}: reward/step {rewards[0]:.4f} → {rewards[-1]:.4f} over {len(rows)} iterations")
        if stage == 1:
            k = max(3, len(rewards) // 4)
            first, last = sum(rewards[:k]) / k, sum(rewards[-k:]) / k
            if not last > first:
                failures.append(f"stage 1 reward did not rise: first {k} iterations {first:.4f}, last {last:.4f}")
        if export(["--checkpoint", str(previous), "--gesture", "G1", "--name", f"smoke_stage{stage}",
                   "--out", str(a.out / f"models_stage{stage}")]) != 0:
            failures.append(f"stage {stage}: export failed")
    slow = at_control_period(0.05)
    ppo_20hz = PpoConfig(num_envs=32, steps_per_env=20)
    checkpoint = train_stage(1, a.out / "rate20", 1, 2 * 32 * 20, 32, None, ppo=ppo_20hz, env_cfg=slow, quiet=True)
    models = a.out / "models_20hz"
    if export(["--checkpoint", str(checkpoint), "--gesture", "G1", "--name", "smoke_20hz", "--out", str(models)]) != 0:
        failures.append("20 Hz: export failed")
    else:
        m = json.loads((models / "smoke_20hz.json").read_text())
        expected = (0.05, slow.control.smoothing, slow.control.max_target_step)
        if (m["control_period"], m["action"]["smoothing"], m["action"]["max_target_step"]) != expected:
            failures.append(f"20 Hz: the manifest says {m['control_period']} s, {m['action']}")
    for f in failures:
        print(f"smoke: {f}", file=sys.stderr)
    print("smoke: ok" if not failures else f"smoke: {len(failures)} failures")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
