//! The joint-level executive: turns commands and sensors into [`MotorTargets`] for every
//! backend that drives the Go1's joints itself — the simulation (targets → torques at each
//! physics step) and the Go1 in joint mode (targets → LowCmd). One behaviour, two backends
//! that cannot drift apart:
//!
//! - the behaviour [`Controller`] stands, sits, holds, walks and damps;
//! - a social gesture runs from a [`GestureLibrary`] controller, called once per its period;
//!   it starts from the stand (a gesture asked for elsewhere waits until the stand is reached);
//! - while it runs, any command but `Damp` returns it to the stand first and is then carried
//!   out ("finish, then");
//! - a fault damps the motors and stays until the next command that is not `Damp`.

use std::sync::Arc;

use crate::RobotCommand;
use crate::behaviour::{Controller, Measured, MotorTargets};
use crate::{Activity, Gesture, GestureController, GestureLibrary, GestureStatus, GestureTiming, JointSensors};

/// A gesture that runs: its controller, the targets of its current period, and what to do once
/// it has returned to the stand.
struct Running {
    controller: Box<dyn GestureController>,
    gesture: Gesture,
    targets: Option<MotorTargets>,
    next_call: f64,
    then: Option<RobotCommand>,
}

/// Commands and sensors in, motor targets out (see the module doc).
pub struct Executive {
    controller: Controller,
    gestures: Option<Arc<dyn GestureLibrary>>,
    timing: GestureTiming,
    running: Option<Running>,
    /// A gesture waiting for the stand (it came while walking or standing up).
    queued: Option<Gesture>,
    /// Why this robot does not walk, where it does not (the Go1 in joint mode).
    no_walking: Option<String>,
    fault: Option<String>,
    commands_applied: u64,
}

impl Executive {
    /// An executive over `controller`, with no gestures.
    pub fn new(controller: Controller) -> Self {
        Executive {
            controller,
            gestures: None,
            timing: GestureTiming::default(),
            running: None,
            queued: None,
            no_walking: None,
            fault: None,
            commands_applied: 0,
        }
    }

    /// The same executive able to run the gestures of `library`, with phases lasting `timing`.
    pub fn with_gestures(mut self, library: Arc<dyn GestureLibrary>, timing: GestureTiming) -> Self {
        self.gestures = Some(library);
        self.timing = timing;
        self
    }

    /// The same executive on a robot that cannot walk: a walk is a balanced stand and the
    /// fault `why`.
    pub fn without_walking(mut self, why: &str) -> Self {
        self.no_walking = Some(why.to_owned());
        self
    }

    /// Lift the feet `height` m at the top of each swing when walking (see
    /// [`Controller::set_swing_height`]).
    pub fn set_swing_height(&mut self, height: f64) {
        self.controller.set_swing_height(height);
    }

    /// Start over with `command` (no gesture, no fault, not counted): for a robot that was
    /// placed somewhere by hand (tests, evaluations).
    pub fn restart_with(&mut self, command: RobotCommand, m: &Measured) {
        self.running = None;
        self.queued = None;
        self.fault = None;
        self.controller.apply(command, m);
    }

    /// Carry out a command from the arbiter, measured `m` now; `sensors` reads what a gesture
    /// controller needs (called only when one starts or steps).
    pub fn apply(&mut self, command: RobotCommand, m: &Measured, sensors: &dyn Fn() -> JointSensors) {
        self.commands_applied += 1;
        if command != RobotCommand::Damp {
            self.fault = None;
        }
        self.queued = None;
        if let Some(running) = &mut self.running {
            if command != RobotCommand::Damp {
                // Return to the stand first, then do what was asked.
                running.controller.finish();
                running.then = Some(command);
                return;
            }
            self.running = None;
        }
        self.start(command, m, sensors);
    }

    /// A command that came before the robot's first state: counted; `Damp` changes nothing
    /// (the motors are damped until then), anything else is refused with the fault `why`.
    pub fn refuse_before_state(&mut self, command: RobotCommand, why: impl FnOnce() -> String) {
        self.commands_applied += 1;
        if command != RobotCommand::Damp {
            self.fault = Some(why());
        }
    }

    /// Damp the motors and say why; the fault stays until the next command that is not `Damp`.
    pub fn fail(&mut self, why: String) {
        self.fault = Some(why);
        self.running = None;
        self.queued = None;
        self.controller.damp();
    }

    fn start(&mut self, command: RobotCommand, m: &Measured, sensors: &dyn Fn() -> JointSensors) {
        match command {
            RobotCommand::Walk { .. } if self.no_walking.is_some() => {
                self.fault = self.no_walking.clone();
                self.controller.apply(RobotCommand::BalanceStand, m);
            }
            RobotCommand::Gesture(gesture) => {
                if self.controller.activity(m.t) != Activity::Holding {
                    // Gestures start from the stand: get there first.
                    self.controller.apply(RobotCommand::BalanceStand, m);
                    self.queued = Some(gesture);
                    return;
                }
                let started = match &self.gestures {
                    Some(library) => library.start(gesture, self.timing, &sensors()),
                    None => Err("this robot has no gesture policies".to_owned()),
                };
                match started {
                    Ok(controller) => {
                        self.controller.apply(command, m);
                        let running = Running { controller, gesture, targets: None, next_call: m.t, then: None };
                        self.running = Some(running);
                    }
                    Err(why) => self.fail(format!("gesture {gesture} could not start ({why}): motors damped")),
                }
            }
            other => self.controller.apply(other, m),
        }
    }

    /// The motor targets for the next `dt` s, measured `m` now (`sensors` as for
    /// [`Executive::apply`]).
    pub fn targets(&mut self, m: &Measured, sensors: &dyn Fn() -> JointSensors, dt: f64) -> MotorTargets {
        if let Some(gesture) = self.queued
            && self.controller.activity(m.t) == Activity::Holding
        {
            self.queued = None;
            self.start(RobotCommand::Gesture(gesture), m, sensors);
        }
        if let Some(running) = &mut self.running {
            // Half a step of slack keeps the call on the same step despite rounding.
            if running.targets.is_none() || m.t + 0.5 * dt >= running.next_call {
                match running.controller.step(&sensors()) {
                    Ok(Some(command)) => {
                        running.targets = Some(MotorTargets::hold(command.q, command.kp, command.kd));
                        running.next_call += running.controller.period();
                    }
                    Ok(None) => {
                        // Back at the stand: the behaviour controller takes over, from the
                        // gesture's last targets and gains, or carries out what was to follow.
                        let finished = self.running.take();
                        let last = finished.as_ref().and_then(|r| r.targets);
                        match (finished.and_then(|r| r.then), last) {
                            (None | Some(RobotCommand::BalanceStand), Some(last)) => {
                                self.controller.take_over_to_stand(m, last.q, last.kp[0], last.kd[0]);
                            }
                            (then, _) => self.start(then.unwrap_or(RobotCommand::BalanceStand), m, sensors),
                        }
                    }
                    Err(why) => self.fail(format!("gesture failed ({why}): motors damped")),
                }
            }
            if let Some(targets) = self.running.as_ref().and_then(|r| r.targets) {
                return targets;
            }
        }
        self.controller.motor_targets(m, dt)
    }

    /// The command being carried out: the running or waiting gesture, else the controller's.
    pub fn command(&self) -> Option<RobotCommand> {
        match (&self.running, self.queued) {
            (Some(running), _) => Some(RobotCommand::Gesture(running.gesture)),
            (None, Some(gesture)) => Some(RobotCommand::Gesture(gesture)),
            (None, None) => self.controller.command(),
        }
    }

    /// How far the current behaviour has got at time `t`.
    pub fn activity(&self, t: f64) -> Activity {
        if self.running.is_some() || self.queued.is_some() { Activity::Gesturing } else { self.controller.activity(t) }
    }

    /// The running gesture's name, policy and phase.
    pub fn gesture(&self) -> Option<GestureStatus> {
        self.running.as_ref().map(|r| r.controller.status())
    }

    /// Whether the motors are meant to move the robot (anything but damping, or a gesture), so
    /// that a fall is a fault.
    pub fn drives_the_joints(&self) -> bool {
        self.controller.command() != Some(RobotCommand::Damp) || self.running.is_some()
    }

    /// Whether a fallen dog is righting itself (down on purpose, not a fall).
    pub fn is_righting(&self) -> bool {
        self.controller.is_righting()
    }

    /// The fault that damped the motors, until the next command clears it.
    pub fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }

    /// Commands received so far.
    pub fn commands_applied(&self) -> u64 {
        self.commands_applied
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;
    use crate::{GesturePhase, JointCommand, NUM_JOINTS};

    /// A gesture that holds a pose a little off the stand: `active` periods, then, once
    /// finished (by the schedule or by `finish`), `ret` periods of return; it fails at period
    /// `fail_at` where given. The test reads how often it was stepped.
    struct Scripted {
        active: usize,
        ret: usize,
        fail_at: Option<usize>,
        steps: Arc<Mutex<usize>>,
        finished_at: Option<usize>,
    }

    impl GestureController for Scripted {
        fn status(&self) -> GestureStatus {
            let phase = if self.finished_at.is_some() { GesturePhase::Returning } else { GesturePhase::Active };
            GestureStatus { gesture: Gesture::G1, policy: "scripted".into(), phase, foot_target_body: None }
        }
        fn period(&self) -> f64 {
            0.02
        }
        fn step(&mut self, _: &JointSensors) -> Result<Option<JointCommand>, String> {
            let mut steps = self.steps.lock().unwrap();
            *steps += 1;
            if self.fail_at == Some(*steps) {
                return Err("scripted failure".into());
            }
            if self.finished_at.is_none() && *steps > self.active {
                self.finished_at = Some(*steps);
            }
            if self.finished_at.is_some_and(|at| *steps >= at + self.ret) {
                return Ok(None);
            }
            let mut q = crate::poses::stand_pose();
            q[1] += 0.3;
            Ok(Some(JointCommand { q, kp: 30.0, kd: 1.0 }))
        }
        fn finish(&mut self) {
            let steps = *self.steps.lock().unwrap();
            self.finished_at.get_or_insert(steps);
        }
    }

    struct Library {
        fail_at: Option<usize>,
        steps: Arc<Mutex<usize>>,
    }

    impl GestureLibrary for Library {
        fn available(&self) -> Vec<Gesture> {
            vec![Gesture::G1]
        }
        fn start(&self, _: Gesture, _: GestureTiming, _: &JointSensors) -> Result<Box<dyn GestureController>, String> {
            let steps = self.steps.clone();
            Ok(Box::new(Scripted { active: 50, ret: 5, fail_at: self.fail_at, steps, finished_at: None }))
        }
    }

    const DT: f64 = 0.002;

    fn standing(t: f64) -> Measured {
        Measured { t, q: crate::poses::stand_pose(), dq: [0.0; NUM_JOINTS], quat: [1.0, 0.0, 0.0, 0.0], vel: [0.0; 3] }
    }

    fn sensors_at(t: f64) -> JointSensors {
        JointSensors {
            t,
            quat: [1.0, 0.0, 0.0, 0.0],
            gyro: [0.0; 3],
            accel: [0.0, 0.0, 9.81],
            q: crate::poses::stand_pose(),
            dq: [0.0; NUM_JOINTS],
            foot_force: [30.0; 4],
        }
    }

    /// An executive holding the stand at t = 0, with the scripted gesture.
    fn scripted(fail_at: Option<usize>) -> (Executive, Arc<Mutex<usize>>) {
        let steps = Arc::new(Mutex::new(0));
        let library = Arc::new(Library { fail_at, steps: steps.clone() });
        let mut executive = Executive::new(Controller::new(12.0)).with_gestures(library, GestureTiming::default());
        executive.restart_with(RobotCommand::HoldPose, &standing(0.0));
        (executive, steps)
    }

    /// Run from `from` for `seconds`; the last targets.
    fn run(executive: &mut Executive, from: f64, seconds: f64) -> MotorTargets {
        let mut targets = None;
        for k in 0..(seconds / DT).round() as usize {
            let t = from + k as f64 * DT;
            targets = Some(executive.targets(&standing(t), &|| sensors_at(t), DT));
        }
        targets.expect("at least one step")
    }

    #[test]
    fn a_gesture_runs_at_its_own_period_and_the_stand_follows_it() {
        let (mut executive, steps) = scripted(None);
        executive.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.0), &|| sensors_at(0.0));
        assert_eq!(executive.activity(0.0), Activity::Gesturing);
        let targets = run(&mut executive, 0.0, 0.2);
        assert_eq!(*steps.lock().unwrap(), 10, "0.2 s at a 0.02 s period");
        assert_eq!(targets.kp, [30.0; NUM_JOINTS], "the gesture's own gains");
        assert!((targets.q[1] - crate::poses::stand_pose()[1] - 0.3).abs() < 1e-12);
        run(&mut executive, 0.2, 1.0);
        assert_eq!(executive.gesture(), None, "returned after 50 + 5 periods");
        assert_eq!(executive.command(), Some(RobotCommand::BalanceStand), "the stand follows a gesture");
        assert_eq!(executive.fault(), None);
    }

    #[test]
    fn the_stand_takes_over_from_the_gestures_last_targets_and_gains() {
        let (mut executive, _) = scripted(None);
        executive.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.0), &|| sensors_at(0.0));
        let mut t = 0.0;
        let mut targets = run(&mut executive, t, DT);
        while executive.gesture().is_some() {
            t += DT;
            targets = executive.targets(&standing(t), &|| sensors_at(t), DT);
        }
        // The first targets of the stand: where the gesture left the joints, at its gains.
        assert!((targets.q[1] - crate::poses::stand_pose()[1] - 0.3).abs() < 1e-3, "{:?}", targets.q);
        assert!(targets.kp[0] < 31.0, "gains ramp up from the gesture's 30, not a jump to the stand's");
        let later = run(&mut executive, t, crate::behaviour::TAKE_OVER_TIME + 0.1);
        assert_eq!(later.q[1], crate::poses::stand_pose()[1]);
        assert_eq!(later.kp, [crate::behaviour::KP; NUM_JOINTS]);
    }

    #[test]
    fn a_command_during_a_gesture_returns_it_first_and_damp_does_not_wait() {
        let (mut executive, steps) = scripted(None);
        executive.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.0), &|| sensors_at(0.0));
        run(&mut executive, 0.0, 0.1);
        executive.apply(RobotCommand::LieDown, &standing(0.1), &|| sensors_at(0.1));
        assert_eq!(executive.command(), Some(RobotCommand::Gesture(Gesture::G1)), "still returning");
        assert_eq!(executive.gesture().map(|g| g.phase), Some(GesturePhase::Returning));
        run(&mut executive, 0.1, 0.2);
        assert_eq!(*steps.lock().unwrap(), 10, "five periods active, five of return, then done");
        assert_eq!(executive.command(), Some(RobotCommand::LieDown), "then what was asked");
        assert_eq!(executive.commands_applied(), 2);

        let (mut executive, _) = scripted(None);
        executive.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.0), &|| sensors_at(0.0));
        run(&mut executive, 0.0, 0.1);
        executive.apply(RobotCommand::Damp, &standing(0.1), &|| sensors_at(0.1));
        assert_eq!(executive.gesture(), None, "damping ends the gesture at once");
        assert_eq!(run(&mut executive, 0.1, DT).kp, [0.0; NUM_JOINTS]);
    }

    #[test]
    fn a_gesture_asked_for_off_the_stand_waits_for_it() {
        let (mut executive, steps) = scripted(None);
        executive.apply(RobotCommand::LieDown, &standing(0.0), &|| sensors_at(0.0));
        run(&mut executive, 0.0, 0.1);
        executive.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.1), &|| sensors_at(0.1));
        assert_eq!(executive.command(), Some(RobotCommand::Gesture(Gesture::G1)), "waiting counts as the gesture");
        assert_eq!(executive.activity(0.1), Activity::Gesturing);
        run(&mut executive, 0.1, 0.05);
        assert_eq!(*steps.lock().unwrap(), 0, "not started while the stand is being reached");
        run(&mut executive, 0.15, 3.0);
        assert!(*steps.lock().unwrap() > 0, "started once the stand was held");
    }

    #[test]
    fn a_failing_gesture_damps_and_the_fault_stays_until_the_next_command() {
        let (mut executive, _) = scripted(Some(3));
        executive.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.0), &|| sensors_at(0.0));
        let targets = run(&mut executive, 0.0, 0.1);
        assert_eq!(targets.kp, [0.0; NUM_JOINTS], "damped");
        assert_eq!(executive.fault(), Some("gesture failed (scripted failure): motors damped"));
        assert_eq!(executive.command(), Some(RobotCommand::Damp));
        executive.apply(RobotCommand::Damp, &standing(0.1), &|| sensors_at(0.1));
        assert!(executive.fault().is_some(), "damping again is no reset");
        executive.apply(RobotCommand::StandUp, &standing(0.1), &|| sensors_at(0.1));
        assert_eq!(executive.fault(), None);
    }

    #[test]
    fn a_robot_that_cannot_walk_stands_and_says_why_and_nothing_moves_before_a_state() {
        let mut executive = Executive::new(Controller::new(12.0)).without_walking("joint mode");
        executive.restart_with(RobotCommand::HoldPose, &standing(0.0));
        let walk = RobotCommand::Walk { vx: 0.3, vy: 0.0, yaw_rate: 0.0 };
        executive.apply(walk, &standing(0.0), &|| sensors_at(0.0));
        assert_eq!(executive.fault(), Some("joint mode"));
        assert_eq!(executive.command(), Some(RobotCommand::BalanceStand));

        let mut fresh = Executive::new(Controller::new(12.0));
        fresh.refuse_before_state(RobotCommand::Damp, || unreachable!("damping needs no reason"));
        assert_eq!((fresh.fault(), fresh.commands_applied()), (None, 1));
        fresh.refuse_before_state(RobotCommand::StandUp, || "no state yet".into());
        assert_eq!((fresh.fault(), fresh.commands_applied()), (Some("no state yet"), 2));
        assert_eq!(fresh.command(), None, "nothing was started");
        let mut no_gestures = Executive::new(Controller::new(12.0));
        no_gestures.restart_with(RobotCommand::HoldPose, &standing(0.0));
        no_gestures.apply(RobotCommand::Gesture(Gesture::G1), &standing(0.0), &|| sensors_at(0.0));
        assert!(no_gestures.fault().unwrap().contains("no gesture policies"), "{:?}", no_gestures.fault());
    }
}
