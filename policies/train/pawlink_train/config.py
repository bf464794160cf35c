"""Every constant of the training pipeline in one place: robot, MDP, rewards, curriculum, PPO.

The values that the Rust runtime must agree with (joint order, default pose, gains, control
period, action and observation conventions) are written into each exported policy's manifest,
and the runtime refuses a manifest that disagrees with the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, asdict, replace
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[3]
#: The project's Go1 MJCF: the very file the Rust simulation embeds.
MJCF_PATH = REPO_ROOT / "crates" / "sim" / "models" / "go1.xml"

#: Leg order of the Unitree SDK (and of every array here).
LEGS = ("FR", "FL", "RR", "RL")
#: Joint order of the Unitree SDK.
JOINT_NAMES = tuple(f"{leg}_{part}_joint" for leg in LEGS for part in ("hip", "thigh", "calf"))
#: Index of the lifted leg (front left) in `LEGS`.
LIFT_LEG = 1
#: The three support legs when FL is lifted: FR, RR, RL.
SUPPORT_LEGS = (0, 2, 3)

# Robot geometry (the same figures as crates/robot/src/description.rs).
LEG_SEGMENT_LENGTH = 0.213
THIGH_OFFSET_Y = 0.08
#: Fore-aft and lateral offsets of the hip (abduction) joints from the trunk origin, magnitudes (m).
HIP_OFFSET = (0.1881, 0.04675)
FOOT_RADIUS = 0.022
#: Hip-to-foot height of the default (balanced stand) pose, m: crates/sim/src/controller.rs STAND_LEG_HEIGHT.
STAND_LEG_HEIGHT = 0.28
#: Position limits the policy's targets are clamped to (the SDK's safe limits), per joint kind.
POSITION_LIMITS = {"hip": (-0.863, 0.863), "thigh": (-0.663, 2.966), "calf": (-2.721, -0.888)}
TORQUE_LIMITS = {"hip": 23.7, "thigh": 23.7, "calf": 35.55}


def stand_leg_angles() -> tuple[float, float, float]:
    """Joint angles (hip, thigh, calf) that put the foot straight below the thigh joint at
    STAND_LEG_HEIGHT: the analytic inverse of the two-link leg."""
    cos_half = STAND_LEG_HEIGHT / (2.0 * LEG_SEGMENT_LENGTH)
    half = math.acos(cos_half)
    return (0.0, half, -2.0 * half)


def default_pose() -> list[float]:
    """The 12 joint angles of the default pose, SDK order."""
    return list(stand_leg_angles()) * 4


def joint_kind(i: int) -> str:
    """`hip`, `thigh` or `calf` for SDK joint index `i`."""
    return ("hip", "thigh", "calf")[i % 3]


@dataclass(frozen=True)
class ControlConfig:
    """How actions become torques: identical in the Python env and the Rust runtime."""

    #: Policy period, s (50 Hz).
    control_period: float = 0.02
    #: PD gains of the joint position controller, N·m/rad and N·m·s/rad.
    kp: float = 40.0
    kd: float = 1.0
    #: Raw policy outputs are clipped to ±action_clip, then scaled.
    action_clip: float = 3.0
    #: Joint target = default pose + action_scale · clipped action, rad.
    action_scale: float = 0.25
    #: Low-pass on targets: new = smoothing·raw + (1 − smoothing)·previous.
    smoothing: float = 0.8
    #: Largest change of a target per control period, rad (≈ 10 rad/s).
    max_target_step: float = 0.2


@dataclass(frozen=True)
class ObservationConfig:
    """Layout and scales of the observation vector (see `observation.py`)."""

    gyro_scale: float = 0.25
    accel_scale: float = 0.1
    joint_pos_scale: float = 1.0
    joint_vel_scale: float = 0.05
    foot_force_scale: float = 0.01
    #: Named blocks in order, with their lengths.
    layout: tuple[tuple[str, int], ...] = (
        ("projected_gravity", 3),
        ("gyro", 3),
        ("accelerometer", 3),
        ("joint_pos_rel", 12),
        ("joint_vel", 12),
        ("foot_force", 4),
        ("last_action", 12),
    )

    @property
    def size(self) -> int:
        """Length of the observation vector."""
        return sum(n for _, n in self.layout)


@dataclass(frozen=True)
class RewardConstants:
    """Constants of the paper's reward terms (names as in ../shared/paper-facts.md)."""

    #: r_distribute: target force ratios α* on (FR, RR, RL) and sharpness k_d.
    alpha_target: tuple[float, float, float] = (1 / 3, 1 / 3, 1 / 3)
    k_d: float = 3.0
    #: r_cop: sharpness k_c (1/m) and safety margin δ inside the anchor edge (m).
    k_c: float = 40.0
    delta: float = 0.03
    #: r_unload: target front-left force fraction φ* and sharpness k_u.
    phi_target: float = 0.08
    k_u: float = 10.0
    #: r_support: support feet should carry more than F_min (N), slope k_s (1/N).
    f_min: float = 15.0
    k_s: float = 0.4
    #: r_no-contact: the lifted foot should carry less than F_thresh (N), slope k_n (1/N).
    f_thresh: float = 5.0
    k_n: float = 1.0
    #: r_clearance: foot height above the ground beyond z* (m), capped at clearance_cap (m).
    z_clear: float = 0.005
    clearance_cap: float = 0.07
    #: r_air-time: air time beyond t* (s), normalised by Δt (s). The paw is "in the air" while it
    #: carries less than F_thresh and its sole is higher than z_air (m): an unloaded paw resting
    #: on the floor does not count.
    t_air: float = 0.2
    dt_air: float = 1.0
    z_air: float = 0.02
    #: r'_clearance (stage 3): target foot height z* (m), sharpness k_h (1/m²).
    z_extend: float = 0.10
    k_h: float = 400.0
    #: r_extend (stage 3): forward offset of the foot from its nominal stance xy (m), k_p (1/m²).
    extend_offset_x: float = 0.12
    k_p: float = 200.0
    #: r_touchdown (rest stage): the band of φ_FL a resting paw should carry (with the Go1's
    #: ≈ 125 N weight, 12–28 N: a touchdown the eval counts, > 10 N, and still light enough to
    #: lift again at once) and its sharpness k_t.
    touchdown_band: tuple[float, float] = (0.10, 0.22)
    k_t: float = 30.0
    #: r_touchdown: sharpness of the paw's sole height above the floor (1/m).
    k_z: float = 30.0
    #: r_upright (rest stage): the tilt at which the term falls to 1/e (rad; 2°).
    upright_tilt: float = 0.035
    #: r_peak_load (rest stage): the largest multiple ρ of the four-leg share any foot should
    #: carry (a foot of a tripod carries 4/3 with the weight centred over it) and sharpness k_l.
    peak_load_ratio: float = 1.4
    k_l: float = 10.0
    #: Target height: sharpness (1/m²).
    k_height: float = 2500.0
    #: Stability gate: orientation (|g_xy|², gravity projected in the body) and CoP speed scales.
    gate_tilt: float = 0.06
    gate_cop_speed: float = 2.5


@dataclass(frozen=True)
class RegulariserWeights:
    """Penalties (subtracted), each multiplied by the control period like the task terms."""

    torque: float = 5e-5
    default_pose: float = 0.2
    slip: float = 0.5
    torque_excess: float = 0.05
    action_rate: float = 0.005
    ang_vel: float = 0.02


@dataclass(frozen=True)
class TerminationConfig:
    """When an episode ends early (a fall)."""

    max_tilt: float = 0.8
    min_height: float = 0.15
    max_height: float = 0.45
    #: Penalty on a fall (a terminal reward).
    fall_penalty: float = 10.0


@dataclass(frozen=True)
class RandomisationConfig:
    """Domain randomisation and random initial states."""

    added_trunk_mass: tuple[float, float] = (-0.5, 1.5)
    friction: tuple[float, float] = (0.5, 1.2)
    motor_strength: tuple[float, float] = (0.9, 1.1)
    kp_scale: tuple[float, float] = (0.9, 1.1)
    kd_scale: tuple[float, float] = (0.8, 1.2)
    #: Actuation latency, physics steps of 2 ms (drawn per episode; may exceed a control period).
    latency_steps: tuple[int, int] = (0, 4)
    init_joint_noise: float = 0.08
    init_height_noise: float = 0.02
    init_tilt_noise: float = 0.05
    init_velocity_noise: float = 0.1
    #: Sensor noise added to observations (standard deviations, observation units).
    obs_noise: float = 0.01
    # The ranges below are drawn only where they are ranges (lo < hi), so that the default
    # profile draws exactly what it drew before they existed.
    #: Factor on the joints' viscous damping.
    joint_damping_scale: tuple[float, float] = (1.0, 1.0)
    #: Factor on the joints' dry friction (friction loss).
    joint_friction_scale: tuple[float, float] = (1.0, 1.0)
    #: The feet's contact time constant, s (MuJoCo's solref; larger is softer).
    contact_timeconst: tuple[float, float] = (0.02, 0.02)
    #: How many physics steps old the sensors are that the policy observes.
    obs_latency_steps: tuple[int, int] = (0, 0)
    #: Horizontal force of a push on the trunk, N (none by default).
    push_force: tuple[float, float] = (0.0, 0.0)
    #: Time between pushes, s.
    push_interval: tuple[float, float] = (3.0, 6.0)
    #: How long a push lasts, s.
    push_duration: float = 0.15


def wide_randomisation(control_period: float = 0.02) -> RandomisationConfig:
    """What the real dog differs in (the issue "Social gestures…", item 4), the ranges of
    `pawlink eval --perturb` (crates/pawlink/src/perturb.rs): motor strength and PD gains
    ±20 %, joint damping and friction ×0.5–2, contact up to twice as soft, observation latency
    0–40 ms, action latency 0–2 control periods, twice the sensor noise, and pushes."""

    def steps(seconds: float) -> int:
        """Physics steps of 2 ms."""
        return int(round(seconds / 0.002))

    return RandomisationConfig(
        motor_strength=(0.8, 1.2),
        kp_scale=(0.8, 1.2),
        kd_scale=(0.8, 1.2),
        latency_steps=(0, steps(2 * control_period)),
        obs_noise=0.02,
        joint_damping_scale=(0.5, 2.0),
        joint_friction_scale=(0.5, 2.0),
        contact_timeconst=(0.02, 0.04),
        obs_latency_steps=(0, steps(0.04)),
        push_force=(10.0, 30.0),
    )


def late_randomisation(control_period: float = 0.02) -> RandomisationConfig:
    """The wide profile with the loop's delays drawn from the upper half of their ranges:
    action latency 1–2 control periods, sensors 10–40 ms old. A short fine-tune under it
    teaches the slow corner of the wide profile, where the shipped policies still fell under
    `pawlink eval --perturb` (RESULTS.md, "The slow corner")."""
    wide = wide_randomisation(control_period)
    return replace(
        wide,
        latency_steps=(wide.latency_steps[1] // 2, wide.latency_steps[1]),
        obs_latency_steps=(wide.obs_latency_steps[1] // 4, wide.obs_latency_steps[1]),
    )


#: Offsets (rad) added to the FL thigh and calf of the stand for a raised-paw start: the paw
#: 7–12 cm up, where the paw lift holds it (RESULTS.md: 8.8 cm).
RAISED_PAW_THIGH = (0.1, 0.3)
RAISED_PAW_CALF = (-0.7, -0.4)


@dataclass(frozen=True)
class StageConfig:
    """One curriculum stage: its reward weights, target height and PPO discount."""

    name: str
    description: str
    weights: dict[str, float]
    target_height: float
    gamma: float
    entropy_coef: float
    #: Fixed budget of environment steps for the shipped policy.
    budget_steps: int
    #: The stage whose final policy this one starts from (None: the stage before).
    init_stage: int | None = None
    #: Fraction of episodes that start with the FL paw raised, as a lift leaves it
    #: (`RAISED_PAW_THIGH`, `RAISED_PAW_CALF` added to the FL joints of the stand).
    raised_start: float = 0.0
    #: Fraction of episodes that start from a state of the deployed gestures holding the paw up
    #: (`hold_states.py`: where G4's rests, and its return, begin); the others start as
    #: `raised_start` says.
    hold_start: float = 0.0
    #: Fraction of episodes that end in the deployed return's placed set-down (`placement.py`):
    #: at a time drawn from `place_after` (s) the placement takes the lifted leg over while the
    #: policy balances on the other three, and the episode ends when the paw is down.
    place_return: float = 0.0
    place_after: tuple[float, float] = (3.0, 12.0)
    #: Fraction of episodes that start as a deployed gesture does (`env.STAND_TIME`,
    #: `env.SETTLE_TIME`): the robot first stood at the default pose for 1.0–1.5 s, then the
    #: policy's targets blended in from the stood joints over 0.5 s, the player's settle. The
    #: lift reaches another hold from there than from the plain start (a trunk 8 mm higher under
    #: G1), and a policy trained only from the plain start shifts its weight in the placement
    #: from that hold where it does not from its own.
    stand_start: float = 0.0


STAGES: dict[int, StageConfig] = {
    1: StageConfig(
        name="stage1_preload",
        description="four-leg stance that pre-loads the tripod (FR, RR, RL) and unloads FL",
        weights={"distribute": 1.0, "cop": 1.0, "unload": 1.0, "height": 1.0},
        target_height=0.30,
        gamma=0.998,
        entropy_coef=0.01,
        budget_steps=600_000,
    ),
    2: StageConfig(
        name="stage2_lift",
        description="three-leg balance with the front-left paw lifted (G1)",
        weights={
            "distribute": 0.5,
            "cop": 1.0,
            "support": 1.0,
            "no_contact": 1.5,
            "clearance": 4.0,
            "air_time": 1.0,
            "height": 2.0,
        },
        target_height=0.27,
        gamma=0.995,
        entropy_coef=0.01,
        budget_steps=1_600_000,
    ),
    3: StageConfig(
        name="stage3_extend",
        description="the lifted front-left leg extended forward (pointing, G2)",
        weights={
            "distribute": 0.5,
            "cop": 1.0,
            "support": 1.0,
            "no_contact": 1.0,
            "clearance_extend": 1.0,
            "extend": 1.5,
            "height": 1.0,
        },
        target_height=0.27,
        gamma=0.995,
        entropy_coef=0.015,
        budget_steps=3_200_000,
    ),
    4: StageConfig(
        name="stage4_rest",
        description="the rest between lifts (G4), which also begins its return: FL set down and lightly loaded, the trunk level, no foot overloaded; from a gesture's hold, a raised paw or the stand",
        weights={"distribute": 0.5, "cop": 0.5, "touchdown": 3.0, "height": 1.0, "upright": 1.0, "peak_load": 3.0},
        target_height=0.27,
        gamma=0.998,
        entropy_coef=0.01,
        budget_steps=480_000,
        init_stage=1,
        raised_start=0.5,
        hold_start=0.5,
    ),
}


#: The reward terms a stage may weight (`Go1GestureEnv.compute_rewards` computes each by name).
REWARD_TERMS = (
    "distribute", "cop", "unload", "support", "no_contact", "clearance", "air_time", "clearance_extend",
    "extend", "touchdown", "height", "upright", "peak_load",
)


def check_reward_terms(names) -> None:
    """Raise ValueError naming any of `names` that is not a reward term."""
    unknown = sorted(set(names) - set(REWARD_TERMS))
    if unknown:
        raise ValueError(f"unknown reward term(s) {', '.join(unknown)}; known: {', '.join(REWARD_TERMS)}")


def with_weights(stage: StageConfig, overrides: dict[str, float]) -> StageConfig:
    """The stage with some reward weights changed or added (a fine-tune that asks for more of one
    term, e.g. an even tripod); a weight of 0 removes the term. Unknown names are an error."""
    check_reward_terms(overrides)
    weights = {**stage.weights, **overrides}
    return replace(stage, weights={name: w for name, w in weights.items() if w != 0.0})


@dataclass(frozen=True)
class PpoConfig:
    """PPO hyper-parameters (the paper's where it gives them)."""

    num_envs: int = 64
    #: 64 × 50 = 3,200 steps per iteration (the paper: ≈ 3,000–4,000).
    steps_per_env: int = 50
    actor_hidden: tuple[int, ...] = (256, 128, 64)
    critic_hidden: tuple[int, ...] = (256, 128, 64)
    activation: str = "elu"
    clip_param: float = 0.15
    lam: float = 0.95
    learning_rate: float = 1e-3
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    desired_kl: float = 0.01
    max_grad_norm: float = 1.0
    value_loss_coef: float = 1.0
    init_noise_std: float = 0.5


@dataclass(frozen=True)
class EnvConfig:
    """Everything an environment needs."""

    control: ControlConfig = field(default_factory=ControlConfig)
    obs: ObservationConfig = field(default_factory=ObservationConfig)
    rewards: RewardConstants = field(default_factory=RewardConstants)
    regularisers: RegulariserWeights = field(default_factory=RegulariserWeights)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    randomisation: RandomisationConfig = field(default_factory=RandomisationConfig)
    #: Episode length for training, s.
    episode_seconds: float = 20.0


#: The policy period the per-step constants (target smoothing and step limit, the stages'
#: discounts, GAE's lambda) are written for: 50 Hz.
NOMINAL_CONTROL_PERIOD = 0.02


def per_step_discount(discount: float, period: float) -> float:
    """A discount written per nominal period, for steps of `period`: the same horizon in seconds."""
    return discount ** (period / NOMINAL_CONTROL_PERIOD)


def at_control_period(period: float) -> EnvConfig:
    """The environment with its policy run every `period` seconds and the same behaviour in
    time: the targets' low-pass keeps its time constant and their step limit its rate (rad/s).
    Rewards are already per second (each term is multiplied by the period) and episodes last
    `episode_seconds` whatever the rate."""
    ratio = period / NOMINAL_CONTROL_PERIOD
    c = ControlConfig()
    control = replace(c, control_period=period, smoothing=1.0 - (1.0 - c.smoothing) ** ratio,
                      max_target_step=c.max_target_step * ratio)
    return EnvConfig(control=control)


def as_dict(cfg) -> dict:
    """A JSON-friendly copy of a config dataclass."""
    return asdict(cfg)
