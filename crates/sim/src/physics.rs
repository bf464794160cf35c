//! The MuJoCo model of the Go1 and reading its state: one place that knows the MJCF's layout.

use mujoco_rs::prelude::*;
use pawlink_protocol::{BaseState, JointState};
use pawlink_robot::NUM_JOINTS;

/// The project's MJCF, embedded so that the binary needs no model file beside it.
pub const GO1_MJCF: &str = include_str!("../models/go1.xml");

/// Physical parameters that may differ from the nominal model (robustness tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicsParams {
    /// Factor on the trunk's mass and inertia.
    pub trunk_mass_scale: f64,
    /// Sliding friction coefficient of the feet (and the floor).
    pub foot_friction: f64,
    /// Factor on the torque every motor gives, and on its limit (a weaker or stronger motor).
    pub motor_strength: f64,
    /// Factor on the joints' viscous damping.
    pub joint_damping_scale: f64,
    /// Factor on the joints' dry friction (MuJoCo's friction loss).
    pub joint_friction_scale: f64,
    /// Time constant of the feet's contact with the floor, s (MuJoCo's `solref`; larger is
    /// softer).
    pub contact_timeconst: f64,
}

/// MuJoCo's default contact time constant, s (the model sets none).
pub const NOMINAL_CONTACT_TIMECONST: f64 = 0.02;

impl Default for PhysicsParams {
    fn default() -> Self {
        PhysicsParams {
            trunk_mass_scale: 1.0,
            foot_friction: pawlink_robot::mjcf::FOOT_FRICTION,
            motor_strength: 1.0,
            joint_damping_scale: 1.0,
            joint_friction_scale: 1.0,
            contact_timeconst: NOMINAL_CONTACT_TIMECONST,
        }
    }
}

/// Loading the model failed.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// MuJoCo rejected the MJCF.
    #[error("MuJoCo could not load the Go1 model: {0}")]
    Load(String),
    /// The MJCF lacks something the simulation relies on.
    #[error("the Go1 model lacks {0}")]
    Layout(String),
}

/// Sensor addresses in `sensordata`.
#[derive(Debug, Clone, Copy)]
struct SensorLayout {
    quat: usize,
    gyro: usize,
    accel: usize,
    linvel: usize,
    touch: [usize; 4],
}

/// The Go1 in MuJoCo: model, data and the layout of its state.
pub struct Physics {
    data: MjData<Box<MjModel>>,
    sensors: SensorLayout,
    applied: [f64; NUM_JOINTS],
    motor_strength: f64,
    trunk: usize,
}

fn sensor_address(model: &MjModel, name: &str) -> Result<usize, PhysicsError> {
    let id = model
        .name_to_id(MjtObjBase::mjOBJ_SENSOR, name)
        .ok_or_else(|| PhysicsError::Layout(format!("sensor {name}")))?;
    Ok(model.sensor_adr()[id] as usize)
}

impl Physics {
    /// Load the project's Go1 with the given parameters.
    pub fn new(params: PhysicsParams) -> Result<Self, PhysicsError> {
        let mut model = Box::new(MjModel::from_xml_string(GO1_MJCF).map_err(|e| PhysicsError::Load(e.to_string()))?);
        if model.ffi().nu as usize != NUM_JOINTS || model.ffi().nq as usize != 7 + NUM_JOINTS {
            return Err(PhysicsError::Layout("12 motors on 12 joints after a free joint".into()));
        }
        let sensors = SensorLayout {
            quat: sensor_address(&model, "imu_quat")?,
            gyro: sensor_address(&model, "imu_gyro")?,
            accel: sensor_address(&model, "imu_acc")?,
            linvel: sensor_address(&model, "base_linvel")?,
            touch: [
                sensor_address(&model, "FR_touch")?,
                sensor_address(&model, "FL_touch")?,
                sensor_address(&model, "RR_touch")?,
                sensor_address(&model, "RL_touch")?,
            ],
        };
        let trunk =
            model.name_to_id(MjtObjBase::mjOBJ_BODY, "trunk").ok_or_else(|| PhysicsError::Layout("trunk".into()))?;
        model.body_mass_mut()[trunk] *= params.trunk_mass_scale;
        for inertia in &mut model.body_inertia_mut()[trunk] {
            *inertia *= params.trunk_mass_scale;
        }
        let floor =
            model.name_to_id(MjtObjBase::mjOBJ_GEOM, "floor").ok_or_else(|| PhysicsError::Layout("floor".into()))?;
        for geom in 0..model.ffi().ngeom as usize {
            if geom == floor || model.geom_priority()[geom] > 0 {
                model.geom_friction_mut()[geom][0] = params.foot_friction;
                model.geom_solref_mut()[geom][0] = params.contact_timeconst;
            }
        }
        // The joints' degrees of freedom follow the free joint's six.
        for damping in &mut model.dof_damping_mut()[6..] {
            *damping *= params.joint_damping_scale;
        }
        for friction in &mut model.dof_frictionloss_mut()[6..] {
            *friction *= params.joint_friction_scale;
        }
        // A motor's strength is its gear: the commanded torque stays within the control range.
        for gear in model.actuator_gear_mut() {
            gear[0] *= params.motor_strength;
        }
        let data = MjData::new(model);
        Ok(Physics { data, sensors, applied: [0.0; NUM_JOINTS], motor_strength: params.motor_strength, trunk })
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.data.time()
    }

    /// Time step, s.
    pub fn timestep(&self) -> f64 {
        self.data.model().opt().timestep
    }

    /// Total mass of the model, kg.
    pub fn total_mass(&self) -> f64 {
        self.data.model().body_mass().iter().sum()
    }

    /// Place the base at `height` (level, at the origin) with joint angles `q`, at rest.
    pub fn place(&mut self, height: f64, q: &[f64; NUM_JOINTS]) {
        self.place_rolled(height, 0.0, q);
    }

    /// Place the base at `height` at the origin, rolled `roll` rad about its forward axis
    /// (+π/2: lying on its right side), with joint angles `q`, at rest.
    pub fn place_rolled(&mut self, height: f64, roll: f64, q: &[f64; NUM_JOINTS]) {
        self.data.reset();
        let (s, c) = (roll / 2.0).sin_cos();
        let qpos = self.data.qpos_mut();
        qpos[..7].copy_from_slice(&[0.0, 0.0, height, c, s, 0.0, 0.0]);
        qpos[7..].copy_from_slice(q);
        self.data.forward();
    }

    /// Hold the base still at `height` (level, at the origin), as a robot hung in a stand: the
    /// legs move freely beneath it. Call after each step.
    pub fn hold_base(&mut self, height: f64) {
        self.data.qpos_mut()[..7].copy_from_slice(&[0.0, 0.0, height, 1.0, 0.0, 0.0, 0.0]);
        self.data.qvel_mut()[..6].fill(0.0);
        self.data.forward();
    }

    /// Apply joint torques (clamped by the motors' limits, both scaled by the motor strength)
    /// and advance one step.
    pub fn step(&mut self, torques: &[f64; NUM_JOINTS]) {
        self.applied = *torques;
        for (i, (ctrl, &tau)) in self.data.ctrl_mut().iter_mut().zip(torques.iter()).enumerate() {
            let limit = pawlink_robot::JointKind::ALL[i % 3].torque_limit();
            *ctrl = tau.clamp(-limit, limit);
            self.applied[i] = *ctrl * self.motor_strength;
        }
        self.data.step();
    }

    /// Push the trunk with `force` (world frame, N, through its centre of mass) from now until
    /// it is changed; `[0.0; 3]` ends a push.
    pub fn push_trunk(&mut self, force: [f64; 3]) {
        let applied = &mut self.data.xfrc_applied_mut()[self.trunk];
        applied[..3].copy_from_slice(&force);
    }

    /// Joint positions, SDK order.
    pub fn joint_positions(&self) -> [f64; NUM_JOINTS] {
        let mut q = [0.0; NUM_JOINTS];
        q.copy_from_slice(&self.data.qpos()[7..7 + NUM_JOINTS]);
        q
    }

    /// Joint velocities, SDK order.
    pub fn joint_velocities(&self) -> [f64; NUM_JOINTS] {
        let mut dq = [0.0; NUM_JOINTS];
        dq.copy_from_slice(&self.data.qvel()[6..6 + NUM_JOINTS]);
        dq
    }

    /// Joint positions, velocities and the torques applied in the last step.
    pub fn joints(&self) -> JointState {
        JointState { q: self.joint_positions(), dq: self.joint_velocities(), tau: self.applied }
    }

    /// Base pose and velocity (world frame), as the IMU and the base frame give them.
    pub fn base(&self) -> BaseState {
        let qpos = self.data.qpos();
        let s = self.data.sensordata();
        let quat = [s[self.sensors.quat], s[self.sensors.quat + 1], s[self.sensors.quat + 2], s[self.sensors.quat + 3]];
        BaseState {
            pos: [qpos[0], qpos[1], qpos[2]],
            quat,
            rpy: pawlink_robot::geometry::quat_to_rpy(quat),
            vel: [s[self.sensors.linvel], s[self.sensors.linvel + 1], s[self.sensors.linvel + 2]],
            gyro: [s[self.sensors.gyro], s[self.sensors.gyro + 1], s[self.sensors.gyro + 2]],
        }
    }

    /// The IMU's specific force (accelerometer), body frame, m/s².
    pub fn imu_accel(&self) -> [f64; 3] {
        let s = self.data.sensordata();
        [s[self.sensors.accel], s[self.sensors.accel + 1], s[self.sensors.accel + 2]]
    }

    /// Everything a joint-level controller may read, as the real Go1 reports it.
    pub fn joint_sensors(&self) -> pawlink_robot::JointSensors {
        let base = self.base();
        pawlink_robot::JointSensors {
            t: self.time(),
            quat: base.quat,
            gyro: base.gyro,
            accel: self.imu_accel(),
            q: self.joint_positions(),
            dq: self.joint_velocities(),
            foot_force: self.foot_forces(),
        }
    }

    /// World positions of the foot sites (foot centres), SDK leg order.
    pub fn foot_site_positions(&self) -> [[f64; 3]; 4] {
        let model = self.data.model();
        let xpos = self.data.site_xpos();
        ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]
            .map(|name| model.name_to_id(MjtObjBase::mjOBJ_SITE, name).map_or([f64::NAN; 3], |id| xpos[id]))
    }

    /// Normal contact force on each foot, N, SDK leg order.
    pub fn foot_forces(&self) -> [f64; 4] {
        let s = self.data.sensordata();
        self.sensors.touch.map(|adr| s[adr])
    }
}
