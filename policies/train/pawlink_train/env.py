"""A vectorised MuJoCo environment of the Go1 for the social-gesture curriculum.

One `mujoco.MjModel` copy per environment (for domain randomisation) over the project's own MJCF,
12 joint position targets per 20 ms through PD control at the physics rate (2 ms), rewards from
`rewards.py` weighted per curriculum stage. Pure NumPy; `vecenv.py` wraps it for rsl_rl.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from . import rewards as R
from .config import (
    FOOT_RADIUS,
    HIP_OFFSET,
    LEGS,
    LIFT_LEG,
    MJCF_PATH,
    RAISED_PAW_CALF,
    RAISED_PAW_THIGH,
    SUPPORT_LEGS,
    THIGH_OFFSET_Y,
    TORQUE_LIMITS,
    EnvConfig,
    StageConfig,
    default_pose,
    joint_kind,
)
from .observation import build_observation, clip_action, joint_targets, pd_torque, position_limits, projected_gravity
from .placement import Placement, foot_jacobian, smoothstep

#: Nominal body-frame xy of the FL foot in the default pose (hip offset + thigh offset).
FL_NOMINAL_XY = (HIP_OFFSET[0], HIP_OFFSET[1] + THIGH_OFFSET_Y)
#: The lifted paw's reward terms, which a placed set-down (`StageConfig.place_return`) holds at
#: their best while it lowers the paw: the policy does not move that leg then.
PAW_TERMS = ("no_contact", "clearance", "air_time", "clearance_extend", "extend", "cop")
#: How long an episode that starts standing (`StageConfig.stand_start`) stands first, s: the
#: deployed evaluation's stand before the command (`crates/pawlink/src/eval.rs`).
STAND_TIME = (1.0, 1.5)
#: The stand controller's gains while it stands the robot (`KP`, `KD` in
#: crates/robot/src/behaviour.rs), with the weight carried by feed-forward torques as there.
STAND_KP, STAND_KD = 100.0, 3.0
#: The blend into the policy's targets of such an episode, s: the player's settle
#: (`GestureTiming::default().settle` in crates/robot/src/gesture.rs).
SETTLE_TIME = 0.5


@dataclass
class StepInfo:
    """Per-environment quantities of the last step, for logging and evaluation."""

    reward_terms: dict[str, np.ndarray]
    success: np.ndarray
    base_height: np.ndarray
    foot_force: np.ndarray
    roll_pitch: np.ndarray


class Layout:
    """Addresses in the Go1 model that the environment reads."""

    def __init__(self, model: mujoco.MjModel):
        def sensor(name: str) -> int:
            return int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)])

        self.quat = sensor("imu_quat")
        self.gyro = sensor("imu_gyro")
        self.acc = sensor("imu_acc")
        self.touch = np.array([sensor(f"{leg}_touch") for leg in LEGS])
        self.foot_sites = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in LEGS])
        self.trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        self.floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        body_geoms = ["trunk_body"] + [f"{leg}_{part}" for leg in LEGS for part in ("hip_motor", "thigh_shank")]
        self.forbidden = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in body_geoms])
        self.friction_geoms = [g for g in range(model.ngeom) if g == self.floor or model.geom_priority[g] > 0]
        if model.nu != 12 or model.nq != 19:
            raise ValueError("the Go1 model must have 12 motors on 12 joints after a free joint")


class Go1GestureEnv:
    """N Go1s learning one curriculum stage."""

    def __init__(self, num_envs: int, stage: StageConfig, cfg: EnvConfig | None = None, seed: int = 0,
                 randomise: bool = True, mjcf_path=MJCF_PATH, hold_states=None):
        self.cfg = cfg or EnvConfig()
        self.stage = stage
        #: The gestures' hold states that `stage.hold_start` of the episodes begin from
        #: (`hold_states.HoldStates`; None: none do).
        self.hold_states = hold_states
        self.num_envs = num_envs
        self.randomise = randomise
        self.rng = np.random.default_rng(seed)
        base = mujoco.MjModel.from_xml_path(str(mjcf_path))
        self.layout = Layout(base)
        self.timestep = base.opt.timestep
        self.decimation = int(round(self.cfg.control.control_period / self.timestep))
        if abs(self.decimation * self.timestep - self.cfg.control.control_period) > 1e-9:
            raise ValueError("the control period must be a whole number of physics steps")
        self.nominal_mass = float(base.body_mass[self.layout.trunk])
        self.nominal_inertia = base.body_inertia[self.layout.trunk].copy()
        #: The weight the stand controller carries (its description's mass, however the
        #: episode's trunk mass is drawn).
        self.nominal_weight = float(base.body_mass.sum()) * 9.81
        self.nominal_damping = base.dof_damping[6:].copy()
        self.nominal_frictionloss = base.dof_frictionloss[6:].copy()
        self.nsensordata = base.nsensordata
        self.models = [mujoco.MjModel.from_xml_path(str(mjcf_path)) for _ in range(num_envs)]
        self.datas = [mujoco.MjData(m) for m in self.models]
        self.q_default = np.array(default_pose())
        self.torque_limits = np.array([TORQUE_LIMITS[joint_kind(i)] for i in range(12)])
        self.max_steps = int(round(self.cfg.episode_seconds / self.cfg.control.control_period))
        n = num_envs
        self.episode_step = np.zeros(n, dtype=np.int64)
        self.last_action = np.zeros((n, 12))
        #: The action filter's targets (the policy's); what is sent has the lifted leg's
        #: replaced while a placement lowers it (`place`), as the deployed player does.
        self.targets = np.zeros((n, 12))
        self.placements: list[Placement | None] = [None] * n
        self.place_at = np.full(n, np.inf)
        #: Episodes that started standing (`StageConfig.stand_start`), and the stood joints
        #: their settle blends from.
        self.settling = np.zeros(n, dtype=bool)
        self.settle_from = np.zeros((n, 12))
        self.joint_lo, self.joint_hi = position_limits()
        self.kp = np.full(n, self.cfg.control.kp)
        self.kd = np.full(n, self.cfg.control.kd)
        self.strength = np.ones(n)
        self.latency = np.zeros(n, dtype=np.int64)
        # Targets of this period and the two before (an action latency of up to two periods).
        self.target_history = np.zeros((n, 3, 12))
        # Sensors of the last physics steps, for an observation latency: one row per step
        # (sensordata, joint positions, joint velocities), `self.cursor` the latest.
        rz = self.cfg.randomisation
        self.obs_latency = np.zeros(n, dtype=np.int64)
        self.sensor_history = np.zeros((n, rz.obs_latency_steps[1] + 1, self.nsensordata + 24))
        self.cursor = 0
        self.next_push = np.full(n, np.inf)
        self.push_end = np.zeros(n)
        self.air_time = np.zeros(n)
        self.last_cop = np.zeros((n, 2))
        self.last_feet_xy = np.zeros((n, 4, 2))
        self.tau = np.zeros((n, 12))
        self.peak_load = np.zeros(n)
        self.support_mask = np.ones(12)
        if "no_contact" in stage.weights:
            self.support_mask[3 * LIFT_LEG : 3 * LIFT_LEG + 3] = 0.0
        for i in range(n):
            self.reset_env(i)
        self.obs = self.observe(noise=False)

    # ----- state ---------------------------------------------------------------------------
    def read(self):
        """Sensor readings and positions of all environments, stacked."""
        L = self.layout
        s = np.stack([d.sensordata for d in self.datas])
        qpos = np.stack([d.qpos for d in self.datas])
        qvel = np.stack([d.qvel for d in self.datas])
        feet = np.stack([d.site_xpos[L.foot_sites] for d in self.datas])
        trunk_rot = np.stack([d.xmat[L.trunk].reshape(3, 3) for d in self.datas])
        return {
            **self.split_sensors(s, qpos[:, 7:], qvel[:, 6:]),
            "base_pos": qpos[:, :3],
            "feet": feet,
            "trunk_rot": trunk_rot,
        }

    def split_sensors(self, s: np.ndarray, q: np.ndarray, dq: np.ndarray) -> dict:
        """What a policy may read, from stacked sensordata and joint positions and velocities."""
        L = self.layout
        return {
            "quat": s[:, L.quat : L.quat + 4],
            "gyro": s[:, L.gyro : L.gyro + 3],
            "acc": s[:, L.acc : L.acc + 3],
            "force": s[:, L.touch],
            "q": q,
            "dq": dq,
        }

    def sensor_row(self, i: int) -> np.ndarray:
        """Environment i's sensors now: sensordata, joint positions, joint velocities."""
        d = self.datas[i]
        return np.concatenate([d.sensordata, d.qpos[7:], d.qvel[6:]])

    def observed_sensors(self) -> dict:
        """What the policy reads: the sensors of `obs_latency` physics steps ago."""
        if self.sensor_history.shape[1] == 1:
            r = self.read()
            return {k: r[k] for k in ("quat", "gyro", "acc", "q", "dq", "force")}
        rows_back = self.obs_latency
        slots = (self.cursor - rows_back) % self.sensor_history.shape[1]
        rows = self.sensor_history[np.arange(self.num_envs), slots]
        ns = self.nsensordata
        return self.split_sensors(rows[:, :ns], rows[:, ns : ns + 12], rows[:, ns + 12 :])

    def observe(self, noise: bool = True) -> np.ndarray:
        """The policy's observation of every environment."""
        r = self.observed_sensors()
        obs = build_observation(
            self.cfg.obs, r["quat"], r["gyro"], r["acc"], r["q"], r["dq"], r["force"], self.last_action, self.q_default
        )
        if noise and self.randomise and self.cfg.randomisation.obs_noise > 0:
            obs = obs + self.rng.normal(0.0, self.cfg.randomisation.obs_noise, obs.shape)
        return obs.astype(np.float32)

    # ----- reset ---------------------------------------------------------------------------
    def reset_env(self, i: int) -> None:
        """New episode for environment i: randomised physics and a random stand-like state (or,
        for `stage.hold_start` of the episodes where hold states are given, one of those)."""
        rz = self.cfg.randomisation
        m, d = self.models[i], self.datas[i]
        if self.randomise:
            added = self.rng.uniform(*rz.added_trunk_mass)
            m.body_mass[self.layout.trunk] = self.nominal_mass + added
            m.body_inertia[self.layout.trunk] = self.nominal_inertia * (self.nominal_mass + added) / self.nominal_mass
            friction = self.rng.uniform(*rz.friction)
            for g in self.layout.friction_geoms:
                m.geom_friction[g, 0] = friction
            self.strength[i] = self.rng.uniform(*rz.motor_strength)
            self.kp[i] = self.cfg.control.kp * self.rng.uniform(*rz.kp_scale)
            self.kd[i] = self.cfg.control.kd * self.rng.uniform(*rz.kd_scale)
            self.latency[i] = self.rng.integers(rz.latency_steps[0], rz.latency_steps[1] + 1)
            self.randomise_more(i)
        mujoco.mj_resetData(m, d)
        self.episode_step[i] = 0
        self.air_time[i] = 0.0
        self.placements[i] = None
        self.place_at[i] = np.inf
        self.settling[i] = False
        if self.stage.place_return > 0.0 and self.rng.random() < self.stage.place_return:
            self.place_at[i] = self.rng.uniform(*self.stage.place_after)
        d.xfrc_applied[self.layout.trunk, :3] = 0.0
        self.push_end[i] = 0.0
        bank = self.hold_states
        if bank is not None and self.stage.hold_start > 0.0 and self.rng.random() < self.stage.hold_start:
            self.start_from_hold(i, int(self.rng.integers(len(bank))))
            return
        q = self.q_default.copy()
        if self.randomise:
            q += self.rng.uniform(-rz.init_joint_noise, rz.init_joint_noise, 12)
            roll, pitch = self.rng.uniform(-rz.init_tilt_noise, rz.init_tilt_noise, 2)
            yaw = self.rng.uniform(-np.pi, np.pi)
        else:
            roll = pitch = yaw = 0.0
        if self.stage.raised_start > 0.0 and self.rng.random() < self.stage.raised_start:
            q[3 * LIFT_LEG + 1] += self.rng.uniform(*RAISED_PAW_THIGH)
            q[3 * LIFT_LEG + 2] += self.rng.uniform(*RAISED_PAW_CALF)
        quat = np.zeros(4)
        mujoco.mju_euler2Quat(quat, np.array([roll, pitch, yaw]), "xyz")
        d.qpos[:3] = [0.0, 0.0, 0.4]
        d.qpos[3:7] = quat
        d.qpos[7:] = q
        mujoco.mj_kinematics(m, d)
        lowest = d.site_xpos[self.layout.foot_sites, 2].min() - FOOT_RADIUS
        d.qpos[2] -= lowest + 0.002
        if self.randomise:
            d.qpos[2] += self.rng.uniform(0.0, rz.init_height_noise)
            d.qvel[:6] = self.rng.normal(0.0, rz.init_velocity_noise * 0.5, 6)
            d.qvel[6:] = self.rng.normal(0.0, rz.init_velocity_noise, 12)
        mujoco.mj_forward(m, d)
        if self.stage.stand_start > 0.0 and self.rng.random() < self.stage.stand_start:
            q = self.stand(i)
        self.targets[i] = q
        self.target_history[i] = q
        self.sensor_history[i] = self.sensor_row(i)
        self.last_action[i] = 0.0

    def stand(self, i: int) -> np.ndarray:
        """Stand environment i at the default pose for a time drawn from `STAND_TIME` as the stand
        controller does before a gesture starts (its gains and weight support, no policy, before
        the episode's first step); its settle then blends from the joints it stood at, which
        this returns."""
        m, d = self.models[i], self.datas[i]
        share = self.nominal_weight / 4.0
        for _ in range(int(round(self.rng.uniform(*STAND_TIME) / m.opt.timestep))):
            q = d.qpos[7:]
            # Each foot pushes a quarter of the weight on the floor (trunk frame): τ = Jᵀ·F.
            down = d.xmat[self.layout.trunk].reshape(3, 3).T @ np.array([0.0, 0.0, -share])
            carry = np.concatenate([foot_jacobian(leg, q[3 * leg : 3 * leg + 3]).T @ down for leg in range(4)])
            tau = STAND_KP * (self.q_default - q) - STAND_KD * d.qvel[6:] + carry
            d.ctrl[:] = np.clip(self.strength[i] * tau, -self.torque_limits, self.torque_limits)
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        self.settling[i] = True
        self.settle_from[i] = d.qpos[7:].copy()
        return self.settle_from[i].copy()

    def start_from_hold(self, i: int, row: int) -> None:
        """Environment i from row `row` of the hold states: the simulator's state and the action
        filter's, as the lift left them (the episode's physics stay as drawn)."""
        bank, d = self.hold_states, self.datas[i]
        d.qpos[:] = bank.qpos[row]
        d.qvel[:] = bank.qvel[row]
        mujoco.mj_forward(self.models[i], d)
        d.sensordata[:] = bank.sensordata[row]
        self.targets[i] = bank.targets[row]
        self.target_history[i] = bank.target_history[row]
        self.last_action[i] = bank.last_action[row]
        self.sensor_history[i] = self.sensor_row(i)

    def randomise_more(self, i: int) -> None:
        """The randomisations beyond the first profile's (joint damping and friction, contact
        softness, observation latency, pushes): each drawn only where its range is a range, so
        that a profile without them draws what it always drew."""
        rz, m = self.cfg.randomisation, self.models[i]

        def draw(lo_hi):
            lo, hi = lo_hi
            return lo if lo == hi else self.rng.uniform(lo, hi)

        m.dof_damping[6:] = self.nominal_damping * draw(rz.joint_damping_scale)
        m.dof_frictionloss[6:] = self.nominal_frictionloss * draw(rz.joint_friction_scale)
        timeconst = draw(rz.contact_timeconst)
        for g in self.layout.friction_geoms:
            m.geom_solref[g, 0] = timeconst
        lo, hi = rz.obs_latency_steps
        self.obs_latency[i] = lo if lo == hi else self.rng.integers(lo, hi + 1)
        self.next_push[i] = np.inf if rz.push_force[1] <= 0 else draw(rz.push_interval)

    def start_pushes(self) -> None:
        """Begin the pushes that are due (episode time) and end those that are over."""
        rz, trunk = self.cfg.randomisation, self.layout.trunk
        t = self.episode_step * self.cfg.control.control_period
        for i in np.nonzero(t >= self.next_push)[0]:
            force, heading = self.rng.uniform(*rz.push_force), self.rng.uniform(0.0, 2 * np.pi)
            self.push_end[i] = t[i] + rz.push_duration
            self.next_push[i] = t[i] + self.rng.uniform(*rz.push_interval)
            self.datas[i].xfrc_applied[trunk, :3] = [force * np.cos(heading), force * np.sin(heading), 0.0]
        for i in np.nonzero((self.push_end > 0) & (t >= self.push_end))[0]:
            self.push_end[i] = 0.0
            self.datas[i].xfrc_applied[trunk, :3] = 0.0

    # ----- step ----------------------------------------------------------------------------
    def step(self, actions: np.ndarray):
        """Apply actions (N, 12) for one control period; returns obs, reward, terminated,
        timed_out, info. Environments that end are reset (obs is the new episode's first)."""
        c = self.cfg.control
        clipped = clip_action(c, np.asarray(actions, dtype=np.float64))
        previous = self.targets.copy()
        self.targets = joint_targets(c, clipped, previous, self.q_default)
        before = self.read()
        sent, placed = self.place(before)
        sent = self.settle(sent)
        self.target_history = np.concatenate([sent[:, None], self.target_history[:, :2]], axis=1)
        if self.randomise:
            self.start_pushes()
        record = self.sensor_history.shape[1] > 1
        slots = self.sensor_history.shape[1]
        touch, track_peak = self.layout.touch, "peak_load" in self.stage.weights
        # The largest foot load of the period over the four-leg share, physics step by step: a
        # jerk of the legs loads a foot for a few milliseconds between two control periods.
        self.peak_load = np.zeros(self.num_envs)
        for i, (m, d) in enumerate(zip(self.models, self.datas)):
            kp, kd, strength, lat = self.kp[i], self.kd[i], self.strength[i], self.latency[i]
            for sub in range(self.decimation):
                # The targets the motors have by now: sent `lat` physics steps ago.
                periods_back = 0 if sub >= lat else min(2, (lat - sub - 1) // self.decimation + 1)
                target = self.target_history[i, periods_back]
                tau = pd_torque(strength * kp, strength * kd, target, d.qpos[7:], d.qvel[6:], self.torque_limits)
                d.ctrl[:] = tau
                mujoco.mj_step(m, d)
                if track_peak:
                    self.peak_load[i] = max(self.peak_load[i], R.peak_load(d.sensordata[None, touch])[0])
                if record:
                    self.sensor_history[i, (self.cursor + sub + 1) % slots] = self.sensor_row(i)
            self.tau[i] = tau
        if record:
            self.cursor = (self.cursor + self.decimation) % slots
        after = self.read()
        placing = np.array([p is not None for p in self.placements])
        reward, info = self.compute_rewards(before, after, clipped, placing=placing)
        self.last_action = clipped
        self.episode_step += 1
        terminated = self.fallen(after)
        # A placed set-down ends its episode once the paw is down: the stand controller's then.
        timed_out = ((self.episode_step >= self.max_steps) | placed) & ~terminated
        reward = reward - terminated * self.cfg.termination.fall_penalty
        for i in np.nonzero(terminated | timed_out)[0]:
            self.reset_env(int(i))
        self.obs = self.observe()
        return self.obs, reward.astype(np.float32), terminated, timed_out, info

    def settle(self, sent: np.ndarray) -> np.ndarray:
        """In the episodes that started standing, the targets `sent` blended from the stood joints
        over `SETTLE_TIME` (the deployed player's settle: a smoothstep in time)."""
        t = self.episode_step * self.cfg.control.control_period
        for i in np.nonzero(self.settling & (t < SETTLE_TIME))[0]:
            w = smoothstep(t[i] / SETTLE_TIME)
            sent[i] = self.settle_from[i] + w * (sent[i] - self.settle_from[i])
        return sent

    def place(self, before) -> tuple[np.ndarray, np.ndarray]:
        """Begin the placements that are due; returns the targets to send (the policy's, with
        every running placement's for the lifted leg, clamped to the joint limits) and the
        environments whose paw is down (their placement over)."""
        period = self.cfg.control.control_period
        t = self.episode_step * period
        sent = self.targets.copy()
        done = np.zeros(self.num_envs, dtype=bool)
        j = slice(3 * LIFT_LEG, 3 * LIFT_LEG + 3)
        for i in np.nonzero(t >= self.place_at)[0]:
            hold = self.target_history[i, 0]
            self.placements[i] = Placement(LIFT_LEG, t[i], hold, before["q"][i], self.q_default)
            self.place_at[i] = np.inf
        for i, placement in enumerate(self.placements):
            if placement is None:
                continue
            angles = placement.step(t[i], before["force"][i, LIFT_LEG], period)
            if angles is None:
                done[i] = True
                angles = self.target_history[i, 0, j]
            sent[i, j] = np.clip(angles, self.joint_lo[j], self.joint_hi[j])
        return sent, done

    def fallen(self, r) -> np.ndarray:
        """Roll/pitch beyond the limit, the base out of its height band, or the body on the floor."""
        t = self.cfg.termination
        g = projected_gravity(r["quat"])
        tilt = np.arcsin(np.clip(np.linalg.norm(g[:, :2], axis=1), 0.0, 1.0))
        h = r["base_pos"][:, 2]
        body_contact = np.zeros(self.num_envs, dtype=bool)
        for i, d in enumerate(self.datas):
            if d.ncon:
                geoms = d.contact.geom[: d.ncon]
                body_contact[i] = np.isin(geoms, self.layout.forbidden).any()
        return (tilt > t.max_tilt) | (h < t.min_height) | (h > t.max_height) | body_contact

    def compute_rewards(self, before, after, clipped, placing=None):
        """The stage's weighted reward terms and regularisers for one control period (the paw's
        terms at their best in the environments `placing` their paw)."""
        k = self.cfg.rewards
        w = self.stage.weights
        dt = self.cfg.control.control_period
        force = after["force"]
        feet_xy = after["feet"][:, :, :2]
        cop = R.centre_of_pressure(force, feet_xy)
        cop_speed = np.linalg.norm(cop - self.last_cop, axis=1) / dt
        cop_speed = np.where(self.episode_step == 0, 0.0, cop_speed)
        self.last_cop = cop
        edge = R.anchor_edge_distance(cop, feet_xy)
        foot_height = after["feet"][:, LIFT_LEG, 2] - FOOT_RADIUS
        lifted = (force[:, LIFT_LEG] < k.f_thresh) & (foot_height > k.z_air)
        self.air_time = np.where(lifted, self.air_time + dt, 0.0)
        rel = after["feet"][:, LIFT_LEG] - after["base_pos"]
        fl_body = np.einsum("nji,nj->ni", after["trunk_rot"], rel)[:, :2]
        h = after["base_pos"][:, 2]
        grav = projected_gravity(after["quat"])
        terms = {
            "distribute": lambda: R.r_distribute(force, k.alpha_target, k.k_d),
            "cop": lambda: R.r_cop(edge, k.k_c, k.delta),
            "unload": lambda: R.r_unload(force, k.phi_target, k.k_u),
            "support": lambda: R.r_support(force, k.f_min, k.k_s),
            "no_contact": lambda: R.r_no_contact(force, k.f_thresh, k.k_n),
            "clearance": lambda: R.r_clearance(foot_height, k.z_clear, k.clearance_cap) / k.clearance_cap,
            "air_time": lambda: R.r_air_time(self.air_time, k.t_air, k.dt_air),
            "clearance_extend": lambda: R.r_clearance_extend(foot_height, k.z_extend, k.k_h),
            "extend": lambda: R.r_extend(fl_body, (FL_NOMINAL_XY[0] + k.extend_offset_x, FL_NOMINAL_XY[1]), k.k_p),
            "touchdown": lambda: R.r_touchdown(force, foot_height, k.touchdown_band, k.k_t, k.k_z),
            "height": lambda: R.r_height(h, self.stage.target_height, k.k_height),
            "upright": lambda: R.r_upright(grav, k.upright_tilt),
            "peak_load": lambda: R.r_peak_load(self.peak_load, k.peak_load_ratio, k.k_l),
        }
        gate = R.stability_gate(grav, cop_speed, k.gate_tilt, k.gate_cop_speed)
        values = {name: terms[name]() for name in w}
        if placing is not None and placing.any():
            for name in PAW_TERMS:
                if name in values:
                    values[name] = np.where(placing, 1.0, values[name])
        task = gate * sum(w[name] * values[name] for name in w)
        reg = self.cfg.regularisers
        feet_speed = np.linalg.norm(feet_xy - before["feet"][:, :, :2], axis=2) / dt
        penalties = (
            reg.torque * R.p_torque(self.tau)
            + reg.default_pose * R.p_default_pose(after["q"], self.q_default, self.support_mask)
            + reg.slip * R.p_slip(feet_speed, force)
            + reg.torque_excess * R.p_torque_excess(self.tau, self.torque_limits)
            + reg.action_rate * R.p_action_rate(clipped, self.last_action)
            + reg.ang_vel * R.p_ang_vel(after["gyro"])
        )
        values["gate"] = gate
        values["penalties"] = penalties
        roll_pitch = np.stack([np.arctan2(-grav[:, 1], -grav[:, 2]), np.arcsin(np.clip(grav[:, 0], -1, 1))], axis=1)
        # The rest stage succeeds with the paw down and loaded, the others with it unloaded.
        paw_as_asked = force[:, LIFT_LEG] > 10.0 if "touchdown" in w else force[:, LIFT_LEG] < 5.0
        success = (
            paw_as_asked
            & (force[:, list(SUPPORT_LEGS)] > 10.0).all(axis=1)
            & (h > 0.20)
            & (h < 0.36)
            & (np.abs(roll_pitch) < 0.5).all(axis=1)
        )
        info = StepInfo(values, success, h, force, roll_pitch)
        return dt * (task - penalties), info
