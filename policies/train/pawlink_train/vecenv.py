"""The rsl_rl face of `Go1GestureEnv`: torch tensors in, TensorDicts of observation groups out.

The actor sees only the `policy` group (what the real robot reports); the critic also gets a
`privileged` group that only the simulator knows (asymmetric actor-critic).
"""

from __future__ import annotations

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from . import rewards as R
from .config import FOOT_RADIUS, LIFT_LEG
from .env import Go1GestureEnv


class RslVecEnv(VecEnv):
    """Adapter with episode statistics for logging."""

    def __init__(self, env: Go1GestureEnv):
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = 12
        self.max_episode_length = env.max_steps
        self.episode_length_buf = torch.zeros(env.num_envs, dtype=torch.long)
        self.device = "cpu"
        self.cfg = {}
        self.episode_return = np.zeros(env.num_envs)
        self.finished_returns: list[float] = []
        self.finished_lengths: list[int] = []
        self.falls = 0
        self.success_steps = 0
        self.steps = 0

    def privileged(self) -> np.ndarray:
        """Base velocity and height, the lifted foot's height, its air time, the CoP's margin."""
        r = self.env.read()
        vel = np.stack([d.qvel[:3] for d in self.env.datas])
        foot_h = r["feet"][:, LIFT_LEG, 2:3] - FOOT_RADIUS
        cop = R.centre_of_pressure(r["force"], r["feet"][:, :, :2])
        edge = R.anchor_edge_distance(cop, r["feet"][:, :, :2])[:, None]
        return np.concatenate([vel, r["base_pos"][:, 2:3], foot_h, self.env.air_time[:, None], edge], axis=1)

    def _obs(self, obs: np.ndarray) -> TensorDict:
        return TensorDict(
            {
                "policy": torch.from_numpy(obs),
                "privileged": torch.from_numpy(self.privileged().astype(np.float32)),
            },
            batch_size=[self.num_envs],
        )

    def get_observations(self) -> TensorDict:
        """Observations of the current state."""
        return self._obs(self.env.obs)

    def step(self, actions: torch.Tensor):
        """One control period for every environment."""
        obs, reward, terminated, timed_out, info = self.env.step(actions.cpu().numpy())
        self.episode_return += reward
        self.success_steps += int(info.success.sum())
        self.steps += self.num_envs
        done = terminated | timed_out
        for i in np.nonzero(done)[0]:
            self.finished_returns.append(float(self.episode_return[i]))
            self.finished_lengths.append(int(self.episode_length_buf[i]) + 1)
            self.episode_return[i] = 0.0
        self.falls += int(terminated.sum())
        self.episode_length_buf += 1
        self.episode_length_buf[torch.from_numpy(done)] = 0
        extras = {
            "time_outs": torch.from_numpy(timed_out),
            "log": {f"/reward/{k}": float(np.mean(v)) for k, v in info.reward_terms.items()},
        }
        return (
            self._obs(obs),
            torch.from_numpy(reward),
            torch.from_numpy(done.astype(np.int64)),
            extras,
        )

    def take_stats(self) -> dict:
        """Statistics since the previous call, then reset them."""
        stats = {
            "episodes": len(self.finished_returns),
            "episode_return": float(np.mean(self.finished_returns)) if self.finished_returns else float("nan"),
            "episode_seconds": float(np.mean(self.finished_lengths)) * self.env.cfg.control.control_period
            if self.finished_lengths
            else float("nan"),
            "falls": self.falls,
            "success": self.success_steps / max(self.steps, 1),
        }
        self.finished_returns.clear()
        self.finished_lengths.clear()
        self.falls = 0
        self.success_steps = 0
        self.steps = 0
        return stats
