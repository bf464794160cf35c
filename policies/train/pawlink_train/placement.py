"""The placed set-down of the deployed returns (`policies/src/placement.rs`), for training a
gesture's policy to balance its own return: the lifted foot is carried by inverse kinematics to
`CLEARANCE` above where it stands in the four-leg stand, over the plane of the three support
feet, in `MOVE_TIME`; then lowered at `DESCENT_SPEED` until it carries `TOUCHDOWN_FORCE`, or gives
up `MAX_DEPTH` below that plane. The constants and the geometry are the Rust module's
(tests/test_placement.py checks the constants against it); positions are in the lifted leg's hip
frame, trunk-aligned, as in `crates/robot/src/kinematics.rs`.
"""

from __future__ import annotations

import math

import numpy as np

from .config import HIP_OFFSET, LEG_SEGMENT_LENGTH, LEGS, THIGH_OFFSET_Y

MOVE_TIME = 0.8
CLEARANCE = 0.015
DESCENT_SPEED = 0.03
TOUCHDOWN_FORCE = 10.0
MAX_DEPTH = 0.04


def side_sign(leg: int) -> float:
    """+1 for the left legs, −1 for the right (SDK order FR, FL, RR, RL)."""
    return 1.0 if LEGS[leg].endswith("L") else -1.0


def fore_aft_sign(leg: int) -> float:
    """+1 for the front legs, −1 for the rear."""
    return 1.0 if LEGS[leg].startswith("F") else -1.0


def foot_position(leg: int, q) -> np.ndarray:
    """Foot position relative to the leg's hip joint for joint angles (hip, thigh, calf)."""
    l, y = LEG_SEGMENT_LENGTH, side_sign(leg) * THIGH_OFFSET_Y
    x = -l * math.sin(q[1]) - l * math.sin(q[1] + q[2])
    z = -l * math.cos(q[1]) - l * math.cos(q[1] + q[2])
    s0, c0 = math.sin(q[0]), math.cos(q[0])
    return np.array([x, y * c0 - z * s0, y * s0 + z * c0])


def foot_jacobian(leg: int, q, h: float = 1e-6) -> np.ndarray:
    """d(foot position)/d(joint angles), 3 × 3, by central differences of `foot_position`."""
    q = np.asarray(q, dtype=float)
    columns = [(foot_position(leg, q + h * e) - foot_position(leg, q - h * e)) / (2 * h) for e in np.eye(3)]
    return np.stack(columns, axis=1)


def inverse(leg: int, p) -> np.ndarray | None:
    """Joint angles (knee bent backwards) that put the foot at `p`; None out of reach."""
    l, y = LEG_SEGMENT_LENGTH, side_sign(leg) * THIGH_OFFSET_Y
    yz2 = p[1] * p[1] + p[2] * p[2]
    if yz2 <= y * y:
        return None
    z = -math.sqrt(yz2 - y * y)
    q0 = math.atan2(p[2], p[1]) - math.atan2(z, y)
    q0 = (q0 + math.pi) % (2.0 * math.pi) - math.pi
    x = p[0]
    cos_half = math.sqrt(x * x + z * z) / (2.0 * l)
    if not 1e-6 <= cos_half <= 1.0:
        return None
    q2 = -2.0 * math.acos(cos_half)
    q1 = math.atan2(-x, -z) - q2 / 2.0
    return np.array([q0, q1, q2])


def feet_in_body(q) -> np.ndarray:
    """Each foot's centre in the trunk frame for the 12 joint angles `q`, (4, 3)."""
    feet = np.zeros((4, 3))
    for leg in range(4):
        p = foot_position(leg, q[3 * leg : 3 * leg + 3])
        feet[leg] = [p[0] + fore_aft_sign(leg) * HIP_OFFSET[0], p[1] + side_sign(leg) * HIP_OFFSET[1], p[2]]
    return feet


def ground_under(lifted: int, q, xy) -> float:
    """The trunk-frame height at `xy` of the plane through the feet other than `lifted`'s."""
    feet = feet_in_body(q)
    a, b, c = (feet[leg] for leg in range(4) if leg != lifted)
    n = np.cross(b - a, c - a)
    if abs(n[2]) < 1e-9:
        return float((a[2] + b[2] + c[2]) / 3.0)
    return float(a[2] - (n[0] * (xy[0] - a[0]) + n[1] * (xy[1] - a[1])) / n[2])


def smoothstep(s: float) -> float:
    """3s² − 2s³ on [0, 1] (the player's)."""
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


class Placement:
    """One placement of `leg`'s foot, begun at time `t` from the hold's targets `hold` with the
    measured joints `q` (the support feet say where the floor is) and the stand's pose `stand`."""

    def __init__(self, leg: int, t: float, hold, q, stand):
        self.leg, self.start_t = leg, t
        j = slice(3 * leg, 3 * leg + 3)
        stand_foot = foot_position(leg, stand[j])
        x, y, _ = feet_in_body(stand)[leg]
        self.start = foot_position(leg, hold[j])
        self.above = np.array([stand_foot[0], stand_foot[1], ground_under(leg, q, (x, y)) + CLEARANCE])
        self.descent = 0.0
        self.targets = np.array(hold[j], dtype=float)
        self.down = False

    def step(self, t: float, force: float, period: float) -> np.ndarray | None:
        """The leg's joint targets for the period at `t` with the foot carrying `force` N, or
        None once the paw is down (or the descent found no floor)."""
        elapsed = t - self.start_t
        if elapsed < MOVE_TIME:
            w = smoothstep(elapsed / MOVE_TIME)
            foot = self.start + w * (self.above - self.start)
        else:
            if force > TOUCHDOWN_FORCE:
                self.down = True
            if self.down or self.descent >= CLEARANCE + MAX_DEPTH:
                return None
            self.descent = min(self.descent + DESCENT_SPEED * period, CLEARANCE + MAX_DEPTH)
            foot = self.above - np.array([0.0, 0.0, self.descent])
        angles = inverse(self.leg, foot)
        if angles is not None:
            self.targets = angles
        return self.targets.copy()
