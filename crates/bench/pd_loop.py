"""The Go1 PD loop of pawlink-bench's pd_loop.rs, in Python MuJoCo, for comparison.

Usage: pd_loop.py MJCF STEPS TARGET (TARGET: 12 comma-separated joint angles, SDK order).
Prints the best steps per second of three runs.
"""
import sys
import time

import mujoco
import numpy as np

KP, KD = 100.0, 3.0
LIMITS = np.array([23.7, 23.7, 35.55] * 4)


def run(model, steps, target):
    data = mujoco.MjData(model)
    data.qpos[:7] = [0, 0, 0.31, 1, 0, 0, 0]
    data.qpos[7:] = target
    mujoco.mj_forward(model, data)
    start = time.perf_counter()
    for _ in range(steps):
        tau = KP * (target - data.qpos[7:]) - KD * data.qvel[6:]
        data.ctrl[:] = np.clip(tau, -LIMITS, LIMITS)
        mujoco.mj_step(model, data)
    return steps / (time.perf_counter() - start)


def main():
    model = mujoco.MjModel.from_xml_path(sys.argv[1])
    steps = int(sys.argv[2])
    target = np.array([float(v) for v in sys.argv[3].split(",")])
    print(max(run(model, steps, target) for _ in range(3)))


if __name__ == "__main__":
    main()
