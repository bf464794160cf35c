"""The paper's reward terms, each a small function of arrays over environments (leading axis N).

Notation follows ../shared/paper-facts.md: [x]+ = max(0, x), σ = logistic. Forces are vertical
foot forces in N in SDK leg order (FR, FL, RR, RL); positions are metres.
"""

from __future__ import annotations

import numpy as np

from .config import LIFT_LEG, SUPPORT_LEGS


def relu(x: np.ndarray) -> np.ndarray:
    """[x]+."""
    return np.maximum(x, 0.0)


def sigmoid(x: np.ndarray) -> np.ndarray:
    """σ(x), numerically safe for large |x|."""
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def support_ratios(forces: np.ndarray) -> np.ndarray:
    """α: each support foot's (FR, RR, RL) share of the force on the three support feet, (N, 3)."""
    support = forces[:, SUPPORT_LEGS]
    total = support.sum(axis=1, keepdims=True)
    return np.where(total > 1e-6, support / np.maximum(total, 1e-6), 0.0)


def r_distribute(forces: np.ndarray, alpha_target, k_d: float) -> np.ndarray:
    """exp(−k_d ‖α − α*‖₁): the load spread over the support tripod as intended."""
    alpha = support_ratios(forces)
    return np.exp(-k_d * np.abs(alpha - np.asarray(alpha_target)).sum(axis=1))


def centre_of_pressure(forces: np.ndarray, feet_xy: np.ndarray) -> np.ndarray:
    """Force-weighted mean of the feet's ground positions, (N, 2); the feet's mean where no
    foot carries force."""
    total = forces.sum(axis=1, keepdims=True)
    weights = np.where(total > 1e-6, forces / np.maximum(total, 1e-6), 0.25)
    return (weights[:, :, None] * feet_xy).sum(axis=1)


def anchor_edge_distance(cop: np.ndarray, feet_xy: np.ndarray) -> np.ndarray:
    """Signed distance (m) of the CoP from the anchor edge of the support triangle, the line
    through the FR and RL feet that faces the lifted FL foot: positive on the FL side (outside
    the triangle), negative inside."""
    a = feet_xy[:, 0]
    b = feet_xy[:, 3]
    edge = b - a
    normal = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-9)
    # Orient the normal towards the FL foot.
    towards_fl = ((feet_xy[:, LIFT_LEG] - a) * normal).sum(axis=1)
    normal *= np.where(towards_fl >= 0.0, 1.0, -1.0)[:, None]
    return ((cop - a) * normal).sum(axis=1)


def r_cop(edge_distance: np.ndarray, k_c: float, delta: float) -> np.ndarray:
    """exp(−k_c [d + δ]+) with d the signed distance from the anchor edge: full reward once the
    CoP is at least δ inside the support triangle (our reading of the paper's
    exp(−k_c [dist(CoP, L_anchor) − δ]+), with the distance measured as a shortfall)."""
    return np.exp(-k_c * relu(edge_distance + delta))


def front_left_fraction(forces: np.ndarray) -> np.ndarray:
    """φ_FL: the front-left foot's share of the total vertical force."""
    total = forces.sum(axis=1)
    return np.where(total > 1e-6, forces[:, LIFT_LEG] / np.maximum(total, 1e-6), 0.0)


def r_unload(forces: np.ndarray, phi_target: float, k_u: float) -> np.ndarray:
    """exp(−k_u [φ_FL − φ*]+): FL carries at most φ* of the weight."""
    return np.exp(-k_u * relu(front_left_fraction(forces) - phi_target))


def r_touchdown(forces: np.ndarray, foot_height: np.ndarray, band: tuple[float, float], k_t: float,
                k_z: float) -> np.ndarray:
    """exp(−k_t ([φ_lo − φ_FL]+ + [φ_FL − φ_hi]+) − k_z [z]+): the FL paw down (sole height z)
    and carrying a light share of the weight, the rest between two lifts. The height term gives
    a hovering paw a gradient towards the floor (the load term is flat until it touches)."""
    phi = front_left_fraction(forces)
    lo, hi = band
    return np.exp(-k_t * (relu(lo - phi) + relu(phi - hi)) - k_z * relu(foot_height))


def r_upright(projected_gravity: np.ndarray, tilt: float) -> np.ndarray:
    """exp(−(|g_xy| / sin θ)²): the trunk level, θ the tilt at which the term has fallen to 1/e
    (stage 4: a rest, held as level as the stand)."""
    g_xy = np.linalg.norm(projected_gravity[:, :2], axis=1)
    return np.exp(-((g_xy / np.sin(tilt)) ** 2))


def peak_load(forces: np.ndarray) -> np.ndarray:
    """max_i F_i / (ΣF / 4): the heaviest foot's load over the share it would carry on four feet
    (0 for a dog in the air)."""
    total = forces.sum(axis=1)
    return np.where(total > 1e-6, forces.max(axis=1) / np.maximum(total / 4.0, 1e-6), 0.0)


def r_peak_load(peak: np.ndarray, ratio: float, k_l: float) -> np.ndarray:
    """exp(−k_l [peak − ρ]+) of a period's largest `peak_load`: no foot carries more than ρ
    times its four-leg share (stage 4: setting the paw down moves no more weight onto the support feet
    than the lift already put there)."""
    return np.exp(-k_l * relu(peak - ratio))


def r_support(forces: np.ndarray, f_min: float, k_s: float) -> np.ndarray:
    """Π over support feet of σ(k_s (F_z,i − F_min)): every support foot carries load."""
    return np.prod(sigmoid(k_s * (forces[:, SUPPORT_LEGS] - f_min)), axis=1)


def r_no_contact(forces: np.ndarray, f_thresh: float, k_n: float) -> np.ndarray:
    """σ(k_n (F_thresh − F_z,FL)): the lifted foot carries (almost) nothing."""
    return sigmoid(k_n * (f_thresh - forces[:, LIFT_LEG]))


def r_clearance(foot_height: np.ndarray, z_clear: float, cap: float) -> np.ndarray:
    """[z_rel − z*]+, capped: the lifted foot's height above the ground beyond z*."""
    return np.minimum(relu(foot_height - z_clear), cap)


def r_air_time(air_time: np.ndarray, t_air: float, dt_air: float) -> np.ndarray:
    """min(1, [t_air − t*]+ / Δt): the paw stays up, not only flicks up."""
    return np.minimum(1.0, relu(air_time - t_air) / dt_air)


def r_clearance_extend(foot_height: np.ndarray, z_target: float, k_h: float) -> np.ndarray:
    """r'_clearance = exp(−k_h ‖z − z*‖²) on the lifted foot's world height (stage 3)."""
    return np.exp(-k_h * (foot_height - z_target) ** 2)


def r_extend(foot_xy_body: np.ndarray, target_xy_body, k_p: float) -> np.ndarray:
    """exp(−k_p ‖p_xy − p*_xy‖²) on the lifted foot's body-frame xy (stage 3)."""
    d = foot_xy_body - np.asarray(target_xy_body)
    return np.exp(-k_p * (d**2).sum(axis=1))


def r_height(base_height: np.ndarray, target: float, k_height: float) -> np.ndarray:
    """exp(−k (h − h*)²): the base at the stage's target height."""
    return np.exp(-k_height * (base_height - target) ** 2)


def stability_gate(projected_gravity: np.ndarray, cop_speed: np.ndarray, tilt_scale: float, cop_speed_scale: float):
    """g_stable ∈ [0, 1] from orientation and CoP stability: exp(−|g_xy|²/s_tilt) ·
    exp(−(v_CoP/s_v)²). It multiplies the task rewards so that nothing pays while tipping."""
    tilt = (projected_gravity[:, :2] ** 2).sum(axis=1)
    return np.exp(-tilt / tilt_scale) * np.exp(-((cop_speed / cop_speed_scale) ** 2))


def p_torque(tau: np.ndarray) -> np.ndarray:
    """Σ τ²."""
    return (tau**2).sum(axis=1)


def p_torque_excess(tau: np.ndarray, limits: np.ndarray, fraction: float = 0.8) -> np.ndarray:
    """Σ [|τ| − 0.8·τ_max]+: torques near the motors' limits."""
    return relu(np.abs(tau) - fraction * limits).sum(axis=1)


def p_default_pose(q: np.ndarray, q_default: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Σ (q − q₀)² over the joints in `mask` (the support legs: the lifted leg may move)."""
    return (((q - q_default) * mask) ** 2).sum(axis=1)


def p_slip(foot_speed_xy: np.ndarray, forces: np.ndarray, contact_force: float = 5.0) -> np.ndarray:
    """Σ over feet in contact of |v_xy|²: feet that slide while loaded."""
    return ((foot_speed_xy**2) * (forces > contact_force)).sum(axis=1)


def p_action_rate(action: np.ndarray, last_action: np.ndarray) -> np.ndarray:
    """Σ (a_t − a_{t−1})²."""
    return ((action - last_action) ** 2).sum(axis=1)


def p_ang_vel(gyro: np.ndarray) -> np.ndarray:
    """Σ ω² of the base (wobbling)."""
    return (gyro**2).sum(axis=1)
