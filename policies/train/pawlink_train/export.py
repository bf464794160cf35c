"""Export a trained stage to ONNX (opset 17, one file) with its manifest and parity vectors.

    python -m pawlink_train.export --checkpoint runs/g1/stage2/final.pt --gesture G1 --out policies/models

Writes `<name>.onnx`, `<name>.json` (the manifest the Rust runtime checks) and
`<name>.parity.json` (sensors → observation → action → targets from a real rollout, which the
Rust tests reproduce). Fails if onnxruntime and torch disagree by more than 1e-5. A policy
trained at another rate (`train --control-period`) is exported with that rate's control
conventions, read from its stage's `config.json`.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import torch

from .config import (
    FOOT_RADIUS,
    JOINT_NAMES,
    MJCF_PATH,
    STAGES,
    TORQUE_LIMITS,
    EnvConfig,
    PpoConfig,
    at_control_period,
    default_pose,
    joint_kind,
)
from .observation import clip_action, joint_targets, position_limits

#: The greatest difference between torch and onnxruntime outputs that an export accepts.
ONNX_TOLERANCE = 1e-5


def trained_env_config(checkpoint: Path) -> EnvConfig:
    """The environment a checkpoint was trained in: its control period from the stage's
    `config.json` (the nominal one where there is none)."""
    written = checkpoint.parent / "config.json"
    if not written.exists():
        return EnvConfig()
    return at_control_period(json.loads(written.read_text())["env"]["control"]["control_period"])


def load_actor(checkpoint: Path, env_cfg: EnvConfig):
    """The trained actor of a checkpoint, and the stage it belongs to."""
    from .train import build

    saved = torch.load(checkpoint, weights_only=False)
    stage = int(saved["stage"])
    _, _, alg, _ = build(stage, 2, 0, PpoConfig(num_envs=2), env_cfg, randomise=False)
    alg.load(saved["alg"], {"actor": True}, strict=True)
    alg.eval_mode()
    return alg.get_policy(), stage, saved


def export_onnx(actor, path: Path) -> float:
    """Write the deterministic actor (observation normaliser included) as ONNX; returns the
    largest torch/onnxruntime difference on random observations."""
    import onnxruntime as ort

    module = actor.as_onnx(verbose=False)
    module.to("cpu").eval()
    size = EnvConfig().obs.size
    torch.onnx.export(module, (torch.zeros(1, size),), str(path), opset_version=17, dynamo=False,
                      input_names=["obs"], output_names=["actions"], dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}})
    obs = torch.randn(256, size) * 0.5
    with torch.no_grad():
        expected = module(obs).numpy()
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    got = session.run(["actions"], {"obs": obs.numpy()})[0]
    return float(np.abs(got - expected).max())


def training_summary(run_stage_dir: Path, iterations: int | None = None) -> dict:
    """Figures of the last iterations of a stage's log, up to `iterations` (the checkpoint's,
    when it is an earlier one than the log's end)."""
    log = run_stage_dir / "log.csv"
    if not log.exists():
        return {}
    with open(log, newline="") as f:
        rows = list(csv.DictReader(f))
    if iterations is not None:
        rows = rows[:iterations]
    if not rows:
        return {}
    tail = rows[-10:]

    def mean(key: str):
        values = [float(r[key]) for r in tail if r[key] not in ("", "nan")]
        return float(np.mean(values)) if values else None

    return {
        "iterations": len(rows),
        "env_steps": int(float(rows[-1]["env_steps"])),
        "final_step_reward": mean("step_reward"),
        "final_success": mean("success"),
        "final_episode_seconds": mean("episode_seconds"),
    }


def foot_target_body(stage: int) -> list[float] | None:
    """Where a stage-3 (extension) policy puts the FL foot, body frame: the nominal stance xy plus
    the forward offset, at the trained sole height above the ground for the trained base height."""
    if stage != 3:
        return None
    from .env import FL_NOMINAL_XY

    k = EnvConfig().rewards
    z = k.z_extend + FOOT_RADIUS - STAGES[stage].target_height
    return [FL_NOMINAL_XY[0] + k.extend_offset_x, FL_NOMINAL_XY[1], z]


def manifest(name: str, gesture: str, stage: int, onnx_file: str, training: dict, mirror: bool = False,
             cfg: EnvConfig | None = None) -> dict:
    """The manifest of an exported policy trained in environment `cfg` (the nominal one by default)."""
    cfg = cfg or EnvConfig()
    lo, hi = position_limits()
    return {
        "format_version": 1,
        "name": name,
        "gesture": gesture,
        "stage": stage,
        "onnx": onnx_file,
        "input_name": "obs",
        "output_name": "actions",
        "joint_names": list(JOINT_NAMES),
        "default_pose": default_pose(),
        "position_limits": [[float(a), float(b)] for a, b in zip(lo, hi)],
        "torque_limits": [TORQUE_LIMITS[joint_kind(i)] for i in range(12)],
        "kp": cfg.control.kp,
        "kd": cfg.control.kd,
        "control_period": cfg.control.control_period,
        "observation": {
            "layout": [{"name": n, "size": s} for n, s in cfg.obs.layout],
            "gyro_scale": cfg.obs.gyro_scale,
            "accel_scale": cfg.obs.accel_scale,
            "joint_pos_scale": cfg.obs.joint_pos_scale,
            "joint_vel_scale": cfg.obs.joint_vel_scale,
            "foot_force_scale": cfg.obs.foot_force_scale,
        },
        "action": {
            "size": 12,
            "clip": cfg.control.action_clip,
            "scale": cfg.control.action_scale,
            "smoothing": cfg.control.smoothing,
            "max_target_step": cfg.control.max_target_step,
        },
        "target_height": STAGES[stage].target_height,
        "mjcf_sha256": hashlib.sha256(MJCF_PATH.read_bytes()).hexdigest(),
        "mirror": mirror,
        "foot_target_body": foot_target_body(stage),
        "training": training,
    }


def parity_vectors(actor, stage: int, env_cfg: EnvConfig, steps: int = 20, seed: int = 3) -> list[dict]:
    """(sensors, previous targets, observation, raw action, targets) along a real rollout of the
    deterministic policy in the training environment (randomised physics, no sensor noise)."""
    from .env import Go1GestureEnv

    env = Go1GestureEnv(1, STAGES[stage], env_cfg, seed=seed, randomise=True)
    c = env.cfg.control
    vectors = []
    for _ in range(steps):
        r = env.read()
        obs = env.observe(noise=False)
        with torch.no_grad():
            from tensordict import TensorDict

            raw = actor(TensorDict({"policy": torch.from_numpy(obs)}, batch_size=[1])).numpy()
        previous = env.targets.copy()
        targets = joint_targets(c, clip_action(c, raw.astype(np.float64)), previous, env.q_default)
        vectors.append({
            "sensors": {
                "quat": r["quat"][0].tolist(), "gyro": r["gyro"][0].tolist(), "accel": r["acc"][0].tolist(),
                "q": r["q"][0].tolist(), "dq": r["dq"][0].tolist(), "foot_force": r["force"][0].tolist(),
            },
            "last_action": env.last_action[0].tolist(),
            "previous_targets": previous[0].tolist(),
            "observation": obs[0].astype(float).tolist(),
            "raw_action": raw[0].astype(float).tolist(),
            "targets": targets[0].tolist(),
        })
        env.step(raw.astype(np.float64))
    return vectors


def main(argv=None) -> int:
    """Command line."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", type=Path, required=True)
    p.add_argument("--gesture", default="G1")
    p.add_argument("--name", default=None, help="file stem (default: the gesture in lower case)")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--mirror", action="store_true",
                   help="run the network on the robot's mirror image (a right-leg gesture from a left-leg policy)")
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    env_cfg = trained_env_config(a.checkpoint)
    actor, stage, _ = load_actor(a.checkpoint, env_cfg)
    name = a.name or a.gesture.lower()
    a.out.mkdir(parents=True, exist_ok=True)
    onnx_path = a.out / f"{name}.onnx"
    diff = export_onnx(actor, onnx_path)
    if diff > ONNX_TOLERANCE:
        print(f"export: onnxruntime differs from torch by {diff:.2e} (> {ONNX_TOLERANCE})", file=sys.stderr)
        return 1
    # The checkpoint's last iteration (0-based): the log's rows up to it describe this policy.
    saved_iteration = torch.load(a.checkpoint, weights_only=False).get("iteration")
    training = training_summary(a.checkpoint.parent, None if saved_iteration is None else saved_iteration + 1)
    training["onnx_vs_torch_max_abs"] = diff
    (a.out / f"{name}.json").write_text(
        json.dumps(manifest(name, a.gesture, stage, onnx_path.name, training, a.mirror, env_cfg), indent=1, allow_nan=False)
        + "\n"
    )
    if not a.mirror:
        # A mirrored policy's conventions are the Rust runtime's (policies/src/mirror.rs, tested there).
        vectors = parity_vectors(actor, stage, env_cfg)
        (a.out / f"{name}.parity.json").write_text(json.dumps({"policy": name, "vectors": vectors}) + "\n")
    print(f"exported {onnx_path} ({onnx_path.stat().st_size} bytes; torch vs onnxruntime max |Δ| {diff:.1e})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
