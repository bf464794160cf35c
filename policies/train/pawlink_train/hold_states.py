"""States of the deployed gestures holding a paw up, for the rest stage to start from.

Every return begins with a stage-4 policy setting the paw down from where the gesture left the
dog, and G4 switches to its rest from the lift; trained only from stands (with or without a
raised paw) such a policy has never seen the weight over the tripod as the gestures put it.
This module runs the exported policies (ONNX, as deployed: the lift `g1`, and, where asked, the
extension `g2` after its 1 s lead of the lift, as G2 runs them; G3 is G2 mirrored, G5 alternates
the two) in the training environment under the training's randomisation and keeps the states in
which they hold the paw up, with the action filter's state, so that `Go1GestureEnv` can begin
episodes there (`StageConfig.hold_start`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config import LIFT_LEG, REPO_ROOT, STAGES, EnvConfig
from .env import Go1GestureEnv

#: The shipped policies.
DEFAULT_MODELS = REPO_ROOT / "policies" / "models"
#: States are kept from this long after the held policy takes over (its paw has settled) to the
#: end, s.
HOLD_WINDOW = (1.5, 3.0)
#: How long the extension's lead of the lift runs first (`library::EXTENSION_LEAD_IN` in Rust), s.
EXTENSION_LEAD = 1.0
#: A kept state has the paw carrying less than this, N.
LIFTED_FORCE = 5.0


@dataclass
class HoldStates:
    """A bank of simulator and action-filter states, one row each."""

    qpos: np.ndarray
    qvel: np.ndarray
    #: The sensors as the step that reached the state left them (what the policy reads next;
    #: `mj_forward` alone does not give the same contact forces).
    sensordata: np.ndarray
    targets: np.ndarray
    target_history: np.ndarray
    last_action: np.ndarray

    def __len__(self) -> int:
        return len(self.qpos)

    @staticmethod
    def concatenate(banks: list["HoldStates"]) -> "HoldStates":
        """The rows of all `banks`, in turn."""
        return HoldStates(**{k: np.concatenate([getattr(b, k) for b in banks]) for k in HoldStates.__dataclass_fields__})


def load_policy(path: Path, env_cfg: EnvConfig):
    """An onnxruntime session of the exported policy `path`; raises `ValueError` when its
    manifest's control period is not the environment's."""
    import onnxruntime as ort

    manifest = json.loads(path.with_suffix(".json").read_text())
    if abs(manifest["control_period"] - env_cfg.control.control_period) > 1e-9:
        raise ValueError(f"{path} runs every {manifest['control_period']} s, the environment every "
                         f"{env_cfg.control.control_period} s")
    return ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])


#: The policies whose holds can be collected: the lift, and the extension after its lead.
GESTURE_POLICIES = ("g1", "g2")


def collect_gestures(models: Path, env_cfg: EnvConfig, gestures=("g1",), num_envs: int = 32,
                     seed: int = 11) -> HoldStates:
    """The holds of the policies `gestures` (of `GESTURE_POLICIES`) in `models`, together: the
    lift `g1.onnx` alone, the extension `g2.onnx` after its lead of the lift."""
    lift = models / "g1.onnx"
    banks = []
    for k, name in enumerate(gestures):
        if name not in GESTURE_POLICIES:
            raise ValueError(f"no hold of {name!r}: one of {GESTURE_POLICIES}")
        lead = None if name == "g1" else lift
        banks.append(collect(models / f"{name}.onnx", env_cfg, num_envs, seed + k, lead=lead))
    return HoldStates.concatenate(banks)


def collect(policy: Path, env_cfg: EnvConfig, num_envs: int = 32, seed: int = 11, every: int = 5,
            lead: Path | None = None) -> HoldStates:
    """Run `policy` (an ONNX file with its JSON manifest beside it) from the stage-2 starts,
    after `EXTENSION_LEAD` of the policy `lead` where one is given, and keep every `every`-th
    state in `HOLD_WINDOW` of episodes that neither fell nor dropped the paw. Raises
    `ValueError` when a policy's control period is not the environment's or no state was kept."""
    session = load_policy(policy, env_cfg)
    leading = load_policy(lead, env_cfg) if lead is not None else None
    env = Go1GestureEnv(num_envs, STAGES[2], env_cfg, seed=seed, randomise=True)
    period = env_cfg.control.control_period
    lead_steps = int(round(EXTENSION_LEAD / period)) if leading is not None else 0
    first, last = (lead_steps + int(round(t / period)) for t in HOLD_WINDOW)
    alive = np.ones(num_envs, dtype=bool)
    rows: dict[str, list[np.ndarray]] = {k: [] for k in HoldStates.__dataclass_fields__}
    obs = env.obs
    for step in range(1, last + 1):
        running = leading if step <= lead_steps else session
        actions = running.run(["actions"], {"obs": obs.astype(np.float32)})[0]
        obs, _, terminated, timed_out, info = env.step(actions)
        alive &= ~(terminated | timed_out)
        if step < first or step % every:
            continue
        keep = alive & (info.foot_force[:, LIFT_LEG] < LIFTED_FORCE)
        for i in np.nonzero(keep)[0]:
            d = env.datas[i]
            rows["qpos"].append(d.qpos.copy())
            rows["qvel"].append(d.qvel.copy())
            rows["sensordata"].append(d.sensordata.copy())
            rows["targets"].append(env.targets[i].copy())
            rows["target_history"].append(env.target_history[i].copy())
            rows["last_action"].append(env.last_action[i].copy())
    if not rows["qpos"]:
        raise ValueError(f"{policy} never held the paw up in the training environment")
    return HoldStates(**{k: np.stack(v) for k, v in rows.items()})
