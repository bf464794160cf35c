//! Runs the simulated Go1 in real time on its own thread, behind a [`RobotLink`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use std::sync::Arc;

use pawlink_protocol::Health;
use pawlink_robot::behaviour::{Controller, Measured, lying_pose};
use pawlink_robot::executive::Executive;
use pawlink_robot::{
    BackendEnd, GestureLibrary, GestureTiming, NUM_JOINTS, RobotCommand, RobotLink, RobotSnapshot, Worker,
};

use crate::battery::Battery;
use crate::disturbance::{Disturbances, Disturber};
use crate::physics::{Physics, PhysicsError, PhysicsParams};

/// Height a fallen robot is dropped from, m (clear of the floor on its side or back).
const FALLEN_PLACE_HEIGHT: f64 = 0.2;

/// Roll or pitch beyond which the robot counts as fallen, rad.
pub const FALL_ANGLE: f64 = pawlink_robot::righting::FALLEN;
/// Height of the base frame when the simulation starts (legs folded, resting on the feet), m.
const START_HEIGHT: f64 = 0.115;
/// How far the simulation may lag the wall clock before it gives the time up, s.
const MAX_LAG: f64 = 0.1;

/// Settings of the simulated robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Physical parameters.
    pub physics: PhysicsParams,
    /// Simulated seconds per wall-clock second (1.0: real time).
    pub realtime_factor: f64,
    /// Battery charge at start, %.
    pub battery_percent: f64,
    /// How long a gesture's phases last.
    pub gesture_timing: GestureTiming,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            physics: PhysicsParams::default(),
            realtime_factor: 1.0,
            battery_percent: 100.0,
            gesture_timing: GestureTiming::default(),
        }
    }
}

/// The simulated Go1: physics under the joint-level executive (the behaviour controller and the
/// gestures), its targets turned into torques at every physics step; stepped by the caller.
pub struct SimulatedGo1 {
    physics: Physics,
    executive: Executive,
    battery: Battery,
    /// Hung in a stand: the base held at this height.
    hung_at: Option<f64>,
    /// Disturbances of the control loop, if any.
    disturber: Option<Disturber>,
}

impl SimulatedGo1 {
    /// A Go1 lying on the floor with its motors damped.
    pub fn new(params: PhysicsParams) -> Result<Self, PhysicsError> {
        let mut physics = Physics::new(params)?;
        physics.place(START_HEIGHT, &lying_pose());
        let executive = Executive::new(Controller::new(physics.total_mass()));
        Ok(SimulatedGo1 { physics, executive, battery: Battery::new(100.0), hung_at: None, disturber: None })
    }

    /// The same robot able to run the gestures of `library`, with phases lasting `timing`.
    pub fn with_gestures(mut self, library: Arc<dyn GestureLibrary>, timing: GestureTiming) -> Self {
        self.executive = self.executive.with_gestures(library, timing);
        self
    }

    /// The same robot with its control loop disturbed (late and noisy sensors for the gestures,
    /// late motor targets, gains off, pushes), as a real one is.
    pub fn with_disturbances(mut self, disturbances: Disturbances) -> Self {
        self.disturber = Some(Disturber::new(disturbances));
        self
    }

    /// Place the robot standing (base at `height`, joints at `q`, at rest) and hold that pose:
    /// a start for tests and evaluations that skips standing up.
    pub fn place_standing(&mut self, height: f64, q: &[f64; NUM_JOINTS]) {
        self.physics.place(height, q);
        let m = self.measured();
        self.executive.restart_with(RobotCommand::HoldPose, &m);
    }

    /// Lay the robot down rolled `roll` rad about its forward axis (+π/2: on its right side,
    /// π: on its back), legs in the stand pose and motors damped, as after a fall.
    pub fn place_fallen(&mut self, roll: f64) {
        self.physics.place_rolled(FALLEN_PLACE_HEIGHT, roll, &pawlink_robot::poses::stand_pose());
        let m = self.measured();
        self.executive.restart_with(RobotCommand::Damp, &m);
    }

    /// Hang the robot in a stand: its base held level at `height` (legs free, feet off the
    /// ground), as the vendor runs its low-level examples.
    pub fn hang(&mut self, height: f64) {
        self.hung_at = Some(height);
        self.physics.hold_base(height);
    }

    /// Lift the feet `height` m at the top of each swing when walking (the default is
    /// [`pawlink_robot::gait::SWING_HEIGHT`]; see [`pawlink_robot::gait::SWING_HEIGHT_RANGE`]).
    pub fn set_swing_height(&mut self, height: f64) {
        self.executive.set_swing_height(height);
    }

    /// The physics (read-only), for measurements.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The same robot with its battery charged to `percent`.
    pub fn with_battery(mut self, percent: f64) -> Self {
        self.battery = Battery::new(percent);
        self
    }

    fn measured(&self) -> Measured {
        Measured {
            t: self.physics.time(),
            q: self.physics.joint_positions(),
            dq: self.physics.joint_velocities(),
            quat: self.physics.base().quat,
            vel: self.physics.base().vel,
        }
    }

    /// Start executing a command. While a gesture runs, any command but `Damp` first returns
    /// the gesture to the stand and then takes effect.
    pub fn apply(&mut self, command: RobotCommand) {
        let m = self.measured();
        self.executive.apply(command, &m, &|| self.physics.joint_sensors());
    }

    /// One physics step (2 ms) under the executive's targets; damps the robot if it has fallen.
    pub fn step(&mut self) {
        let m = self.measured();
        let dt = self.physics.timestep();
        let targets = match &mut self.disturber {
            None => self.executive.targets(&m, &|| self.physics.joint_sensors(), dt),
            Some(disturber) => {
                let seen = disturber.sensed(self.physics.joint_sensors());
                let planned = self.executive.targets(&m, &|| seen, dt);
                self.physics.push_trunk(disturber.push_at(m.t));
                disturber.actuated(planned)
            }
        };
        let tau = targets.torques(&m);
        self.physics.step(&tau);
        self.hold_if_hung();
        self.battery.drain(&tau, &m.dq, dt);
        // A dog righting itself is down on purpose; one that gave up is caught here.
        if self.executive.drives_the_joints() && !self.executive.is_righting() {
            let [roll, pitch, _] = self.physics.base().rpy;
            if roll.abs() > FALL_ANGLE || pitch.abs() > FALL_ANGLE {
                let why = format!("fall detected (roll {roll:.2} rad, pitch {pitch:.2} rad): motors damped");
                self.executive.fail(why);
            }
        }
    }

    /// One physics step with joint torques chosen outside, bypassing the behaviour controller:
    /// the Go1's low-level mode, where the caller is the motor controller.
    pub fn step_with_torques(&mut self, tau: &[f64; NUM_JOINTS]) {
        let dq = self.physics.joint_velocities();
        self.physics.step(tau);
        self.hold_if_hung();
        self.battery.drain(tau, &dq, self.physics.timestep());
    }

    fn hold_if_hung(&mut self) {
        if let Some(height) = self.hung_at {
            self.physics.hold_base(height);
        }
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.physics.time()
    }

    /// The robot's state now.
    pub fn snapshot(&self) -> RobotSnapshot {
        RobotSnapshot {
            t: self.physics.time(),
            base: self.physics.base(),
            joints: self.physics.joints(),
            foot_force: self.physics.foot_forces(),
            command: self.executive.command(),
            activity: self.executive.activity(self.physics.time()),
            gesture: self.executive.gesture(),
            fault: self.executive.fault().map(str::to_owned),
            commands_applied: self.executive.commands_applied(),
            last_command_latency: None,
            health: Health {
                battery_percent: Some(self.battery.percent()),
                battery_voltage: Some(self.battery.voltage()),
                // Temperatures are not modelled.
                ..Health::default()
            },
            // The simulation runs in the server's process: its link is always up.
            link: pawlink_robot::LinkState::Up,
            link_note: None,
            reported_model: None,
        }
    }
}

/// A running simulation thread; dropping it stops the thread.
pub type SimHandle = Worker;

/// Start the simulated Go1 on its own thread, paced to the wall clock.
pub fn spawn(config: SimConfig) -> Result<(RobotLink, SimHandle), PhysicsError> {
    // Loaded here so that a broken model is reported to the caller, not lost in the thread.
    spawn_with_gestures(config, None)
}

/// Start the simulated Go1 with gesture policies from `library`.
pub fn spawn_with_gestures(
    config: SimConfig,
    library: Option<Arc<dyn GestureLibrary>>,
) -> Result<(RobotLink, SimHandle), PhysicsError> {
    let mut robot = SimulatedGo1::new(config.physics)?.with_battery(config.battery_percent);
    if let Some(library) = library {
        robot = robot.with_gestures(library, config.gesture_timing);
    }
    let (link, end) = pawlink_robot::link();
    // The first state is there before the caller sees the link (a simulation has no start-up
    // to wait for).
    end.publish(&robot.snapshot());
    let worker = Worker::spawn("sim-go1", move |stop| run(robot, end, config.realtime_factor, stop))
        .expect("spawning the simulation thread");
    Ok((link, worker))
}

/// The robot time the simulation should have reached: the wall clock since a start, times the
/// real-time factor. After a stall longer than [`MAX_LAG`] (an overloaded machine, a process
/// that was stopped) it starts again from now, so the robot never races to catch up.
#[derive(Debug, Clone, Copy)]
struct Pace {
    clock_start: Instant,
    sim_start: f64,
    realtime_factor: f64,
}

impl Pace {
    fn new(now: Instant, robot_time: f64, realtime_factor: f64) -> Self {
        Pace { clock_start: now, sim_start: robot_time, realtime_factor }
    }

    /// The robot time to step to at wall time `now`, the robot being at `robot_time`.
    fn target(&mut self, now: Instant, robot_time: f64) -> f64 {
        let target = self.sim_start + now.duration_since(self.clock_start).as_secs_f64() * self.realtime_factor;
        if target - robot_time > MAX_LAG {
            *self = Pace::new(now, robot_time, self.realtime_factor);
            return robot_time;
        }
        target
    }
}

fn run(mut robot: SimulatedGo1, end: BackendEnd, realtime_factor: f64, stop: &AtomicBool) {
    let mut pace = Pace::new(Instant::now(), robot.time(), realtime_factor);
    let mut latency = None;
    while !stop.load(Ordering::Relaxed) {
        let target = pace.target(Instant::now(), robot.time());
        while robot.time() < target {
            loop {
                match end.commands.try_recv() {
                    Ok(stamped) => {
                        robot.apply(stamped.command);
                        latency = Some(stamped.received_at.elapsed());
                    }
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => return,
                }
            }
            robot.step();
        }
        let mut snapshot = robot.snapshot();
        snapshot.last_command_latency = latency;
        end.publish(&snapshot);
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pace_follows_the_wall_clock_and_restarts_from_now_after_a_stall() {
        let start = Instant::now();
        let mut pace = Pace::new(start, 10.0, 1.0);
        let at = |ms: u64| start + Duration::from_millis(ms);
        assert!((pace.target(at(20), 10.0) - 10.02).abs() < 1e-9, "20 ms of wall time, 20 ms of robot time");
        // The process was stopped for 2 s: no 2 s of robot time in one go.
        assert_eq!(pace.target(at(2020), 10.02), 10.02, "nothing to catch up");
        // …and from then on real time again, from the moment it resumed.
        assert!((pace.target(at(2040), 10.02) - 10.04).abs() < 1e-9);
        let mut fast = Pace::new(start, 0.0, 2.0);
        assert!((fast.target(at(30), 0.0) - 0.06).abs() < 1e-9, "a real-time factor of 2");
    }
}
