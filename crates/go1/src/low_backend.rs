//! The Go1 in low-level (joint) mode, behind the same [`RobotLink`] as the simulation: standing
//! up, lying down, holding, damping and the social gestures (a [`GestureLibrary`]: the learned
//! policies) come from the joint-level executive ([`pawlink_robot::executive`], the one the
//! simulation runs), and its motor targets go to the robot through the low-level driver ([`crate::low_driver`]: LowCmd at 500 Hz, joint limits, rate limits, the
//! power guard, damping when the link is lost). Every gesture runs settle → active → return;
//! STOP or a new command returns it to the stand first; a fault damps.
//!
//! Walking needs the robot's own locomotion (sport mode, high level): in low level the server
//! does not offer it, and this backend turns a walk into a balanced stand with a fault that says
//! why. The robot does not measure its base position in low level; the state reports the body
//! height from the legs' kinematics and the IMU's orientation. Time is the robot's own clock
//! (LowState's tick, ms), so that schedules run in robot time.

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use pawlink_protocol::{BaseState, JointState};
use pawlink_robot::behaviour::{Controller, Measured};
use pawlink_robot::executive::Executive;
use pawlink_robot::{
    Activity, BackendEnd, GestureLibrary, GestureTiming, JointSensors, NUM_JOINTS, RobotCommand, RobotLink,
    RobotSnapshot, Worker,
};

use crate::low::LowState;
use crate::low_driver::{DampReason, LowDriverConfig, LowLink, LowSnapshot};
use crate::pace::Pacer;
use crate::realtime::Scheduling;

/// Control period of the behaviours (the driver sends at the same rate).
pub const PERIOD: Duration = Duration::from_millis(2);
/// After a new command lifts the driver's damping, how long its old damping reason is ignored
/// (the driver takes the release on its next cycle).
const RELEASE_GRACE: Duration = Duration::from_millis(20);
/// The Go1's mass with its battery, kg (gravity support of the stand).
pub const GO1_MASS: f64 = 12.0;

/// Settings of the low-level backend.
#[derive(Clone)]
pub struct LowBackendConfig {
    /// The low-level link.
    pub driver: LowDriverConfig,
    /// The learned gestures, if any.
    pub gestures: Option<Arc<dyn GestureLibrary>>,
    /// How long their phases last.
    pub timing: GestureTiming,
}

/// Start the backend: the low-level driver and the control loop on their own threads.
/// Also says how the driver's 500 Hz loop is scheduled (the behaviours' loop is not real-time:
/// it runs the policies, and the driver damps by itself if it falls silent).
pub fn spawn(config: LowBackendConfig) -> io::Result<(RobotLink, Worker, Scheduling)> {
    let driver = crate::low_driver::spawn(config.driver)?;
    let scheduling = driver.scheduling().clone();
    let (link, end) = pawlink_robot::link();
    let robot = config.driver.robot;
    let worker = Worker::spawn("go1-low-backend", move |stop| {
        LowBackend::new(config.gestures, config.timing, driver, end, robot.to_string()).run(stop)
    })?;
    Ok((link, worker, scheduling))
}

/// Why the Go1 in joint mode does not walk.
const NO_WALKING: &str = "walking needs the Go1 in sport mode (high level); it is in joint mode";

struct LowBackend {
    driver: LowLink,
    end: BackendEnd,
    robot: String,
    executive: Executive,
    latency: Option<Duration>,
    /// Robot time of the latest state, s.
    t: f64,
    /// Until when the driver's damping reason is stale (a new command released it).
    released_at: Option<Instant>,
    /// Whether the driver has the motors damped (as of this cycle).
    driver_damped: bool,
}

impl LowBackend {
    fn new(
        gestures: Option<Arc<dyn GestureLibrary>>,
        timing: GestureTiming,
        driver: LowLink,
        end: BackendEnd,
        robot: String,
    ) -> Self {
        // The righting moves were found in the simulation only: not on a real dog.
        let mut executive = Executive::new(Controller::new(GO1_MASS).without_righting()).without_walking(NO_WALKING);
        if let Some(library) = gestures {
            executive = executive.with_gestures(library, timing);
        }
        LowBackend { driver, end, robot, executive, latency: None, t: 0.0, released_at: None, driver_damped: false }
    }

    fn run(mut self, stop: &AtomicBool) {
        let mut pacer = Pacer::new(PERIOD);
        while !stop.load(Ordering::Relaxed) {
            let low = self.driver.snapshot();
            if let Some(state) = &low.state {
                self.t = f64::from(state.tick) / 1000.0;
            }
            self.driver_damped = low.damped.is_some();
            let t = self.t;
            // The latest state and what the controllers read from it, measured once a cycle.
            let now = low.state.as_ref().map(|s| (s, measured(s, t)));
            loop {
                match self.end.commands.try_recv() {
                    Ok(stamped) => {
                        self.latency = Some(stamped.received_at.elapsed());
                        match &now {
                            Some((state, m)) => self.apply(stamped.command, m, state),
                            // Before the first state the motors are damped anyway (the arbiter
                            // sends no motion to a connecting link).
                            None => self.executive.refuse_before_state(stamped.command, || {
                                format!("no state from the Go1's low level at {} yet", self.robot)
                            }),
                        }
                    }
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => return,
                }
            }
            let stale = self.released_at.is_some_and(|at| at.elapsed() < RELEASE_GRACE);
            // The driver damps by itself while connecting, without a reason: that is no fault.
            if let Some(reason) = low.damped.as_ref().filter(|_| !stale) {
                self.fault_damp(reason_text(reason));
            }
            if let Some((state, m)) = &now {
                let targets = self.executive.targets(m, &|| sensors(state, m.t), PERIOD.as_secs_f64());
                self.driver.set(targets);
            }
            self.end.publish(&self.snapshot(now.as_ref(), &low));
            pacer.wait();
        }
    }

    /// Carry out a command from the arbiter.
    fn apply(&mut self, command: RobotCommand, m: &Measured, state: &LowState) {
        if command != RobotCommand::Damp && (self.executive.fault().is_some() || self.driver_damped) {
            // A new command after RESET (or the first one): the driver follows targets again.
            self.driver.release();
            self.released_at = Some(Instant::now());
        }
        self.executive.apply(command, m, &|| sensors(state, m.t));
    }

    /// Damp the robot and say why (once: the driver repeats its reason every cycle).
    fn fault_damp(&mut self, why: String) {
        if self.executive.fault() != Some(why.as_str()) {
            self.executive.fail(why);
        }
    }

    fn snapshot(&self, now: Option<&(&LowState, Measured)>, low: &LowSnapshot) -> RobotSnapshot {
        let t = self.t;
        let stale = self.released_at.is_some_and(|at| at.elapsed() < RELEASE_GRACE);
        let activity = if low.damped.is_some() && !stale { Activity::Damped } else { self.executive.activity(t) };
        let mut snapshot = RobotSnapshot {
            t,
            command: self.executive.command(),
            activity,
            fault: self.executive.fault().map(str::to_owned),
            link: low.link,
            link_note: low.link_note.clone(),
            commands_applied: self.executive.commands_applied(),
            last_command_latency: self.latency,
            gesture: self.executive.gesture(),
            ..RobotSnapshot::default()
        };
        if let Some((state, m)) = now {
            snapshot.base = base_state(state, m);
            snapshot.joints = joint_state(state);
            snapshot.foot_force = state.foot_force.map(f64::from);
            snapshot.health = crate::driver::health_of(&state.bms, &state.motors);
        }
        snapshot
    }
}

fn reason_text(reason: &DampReason) -> String {
    match reason {
        DampReason::LinkLost => "no valid low-level state from the Go1 for 100 ms: motors damped".into(),
        DampReason::Power => "the power guard tripped (too much joint power): motors damped".into(),
        DampReason::BadState(why) => format!("out-of-range state from the Go1 ({why}): motors damped"),
    }
}

/// What the behaviour controller needs, from a LowState (no base velocity in low level).
fn measured(state: &LowState, t: f64) -> Measured {
    Measured {
        t,
        q: std::array::from_fn(|i| f64::from(state.motors[i].q)),
        dq: std::array::from_fn(|i| f64::from(state.motors[i].dq)),
        quat: state.imu.quaternion.map(f64::from),
        vel: [0.0; 3],
    }
}

/// What a gesture controller reads, from a LowState.
fn sensors(state: &LowState, t: f64) -> JointSensors {
    JointSensors {
        t,
        quat: state.imu.quaternion.map(f64::from),
        gyro: state.imu.gyroscope.map(f64::from),
        accel: state.imu.accelerometer.map(f64::from),
        q: std::array::from_fn(|i| f64::from(state.motors[i].q)),
        dq: std::array::from_fn(|i| f64::from(state.motors[i].dq)),
        foot_force: state.foot_force.map(f64::from),
    }
}

/// Base state in low level: the IMU's orientation and rates; the body height over the three
/// lowest feet from the legs' kinematics (one may be raised in a gesture); no position or
/// velocity.
fn base_state(state: &LowState, m: &Measured) -> BaseState {
    let mut feet = pawlink_robot::kinematics::foot_heights([0.0; 3], m.quat, &m.q);
    feet.sort_by(f64::total_cmp);
    let height = -feet[..3].iter().sum::<f64>() / 3.0;
    BaseState {
        pos: [0.0, 0.0, height],
        quat: m.quat,
        rpy: state.imu.rpy.map(f64::from),
        vel: [0.0; 3],
        gyro: state.imu.gyroscope.map(f64::from),
    }
}

fn joint_state(state: &LowState) -> JointState {
    let mut joints = JointState::default();
    for (i, m) in state.motors.iter().take(NUM_JOINTS).enumerate() {
        joints.q[i] = f64::from(m.q);
        joints.dq[i] = f64::from(m.dq);
        joints.tau[i] = f64::from(m.tau_est);
    }
    joints
}
