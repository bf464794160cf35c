//! The learned G1 through the real robot's low-level path: the Go1 low-level backend (behaviour
//! controller + policies runtime + low-level driver) sends LowCmd over loopback UDP to the
//! virtual Go1 in joint mode, whose motors' PD moves the simulated body. The paw must lift and
//! hold like the same policy run directly in the simulation (within 20 %), in robot time.

use std::sync::Arc;
use std::time::{Duration, Instant};

use pawlink_go1::low_backend::{LowBackendConfig, spawn};
use pawlink_go1::low_driver::LowDriverConfig;
use pawlink_policies::{PolicyLibrary, RobotSpec};
use pawlink_robot::{Activity, Gesture, GestureTiming, Leg, LinkState, RobotCommand, RobotLink, RobotSnapshot};
use pawlink_sim::{PhysicsParams, SimulatedGo1};
use pawlink_virtual_go1::{Faults, Level, VirtualConfig, VirtualGo1};

const FL: usize = Leg::FrontLeft as usize;
const TIMING: GestureTiming = GestureTiming { settle: 0.5, active: Some(5.0), ret: 1.0 };

fn library() -> Arc<PolicyLibrary> {
    Arc::new(
        PolicyLibrary::load_dir(
            &pawlink_policies::library::shipped_models_dir(),
            &RobotSpec::go1(Some(pawlink_sim::GO1_MJCF)),
        )
        .expect("the shipped policies load"),
    )
}

fn paw_height(s: &RobotSnapshot) -> f64 {
    pawlink_robot::kinematics::foot_heights(s.base.pos, s.base.quat, &s.joints.q)[FL]
}

fn lifted(s: &RobotSnapshot) -> bool {
    s.foot_force[FL] < 5.0 && paw_height(s) > 0.02
}

/// Over a gesture: the fraction of states after 1.5 s with the paw up, and its mean height then.
#[derive(Debug, Default)]
struct Lift {
    up: usize,
    seen: usize,
    height: f64,
}

impl Lift {
    fn add(&mut self, s: &RobotSnapshot, since_start: f64) {
        if (1.5..TIMING.settle + 5.0).contains(&since_start) {
            self.seen += 1;
            if lifted(s) {
                self.up += 1;
                self.height += paw_height(s);
            }
        }
    }
    fn fraction(&self) -> f64 {
        self.up as f64 / self.seen.max(1) as f64
    }
    fn mean_height(&self) -> f64 {
        self.height / self.up.max(1) as f64
    }
}

fn direct() -> Lift {
    let mut robot = SimulatedGo1::new(PhysicsParams::default()).unwrap().with_gestures(library(), TIMING);
    robot.place_standing(0.31, &pawlink_robot::poses::stand_pose());
    robot.apply(RobotCommand::BalanceStand);
    let settle = robot.time() + 1.0;
    while robot.time() < settle {
        robot.step();
    }
    robot.apply(RobotCommand::Gesture(Gesture::G1));
    let t0 = robot.time();
    let mut lift = Lift::default();
    while robot.time() < t0 + TIMING.settle + 5.0 {
        robot.step();
        lift.add(&robot.snapshot(), robot.time() - t0);
    }
    lift
}

/// Wait (wall clock, generously: the virtual robot runs in real time) until `done`.
fn wait_until(link: &RobotLink, seconds: f64, mut done: impl FnMut(&RobotSnapshot) -> bool) -> RobotSnapshot {
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    loop {
        let s = link.snapshot();
        if done(&s) || Instant::now() > end {
            return s;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn g1_through_the_low_level_path_lifts_the_paw_like_the_direct_simulation() {
    let robot = VirtualGo1::spawn(VirtualConfig { level: Level::Low, ..VirtualConfig::default() }).unwrap();
    let (link, _backend, _) = spawn(LowBackendConfig {
        driver: LowDriverConfig {
            robot: robot.low_addr(),
            local: "127.0.0.1:0".parse().unwrap(),
            power_factor: 10,
            max_step: 0.006,
            realtime: false,
        },
        gestures: Some(library()),
        timing: TIMING,
    })
    .unwrap();
    let s = wait_until(&link, 5.0, |s| s.link == LinkState::Up);
    assert!(s.fault.is_none() && s.link == LinkState::Up, "LowStates arrive: {:?} {:?}", s.link, s.fault);

    link.send(RobotCommand::StandUp, Instant::now()).unwrap();
    let t0 = link.snapshot().t;
    let s = wait_until(&link, 20.0, |s| s.t > t0 + 0.5 && s.activity == Activity::Holding);
    assert_eq!(s.activity, Activity::Holding, "stood up (t {:.2}, fault {:?})", s.t, s.fault);
    assert!((0.26..0.33).contains(&s.base.pos[2]), "stand height from the legs: {:.3}", s.base.pos[2]);
    let t1 = s.t;
    wait_until(&link, 5.0, |s| s.t > t1 + 1.0);

    link.send(RobotCommand::Gesture(Gesture::G1), Instant::now()).unwrap();
    let start = link.snapshot().t;
    let mut lift = Lift::default();
    let mut last_t = start;
    let end = wait_until(&link, 20.0, |s| {
        if s.t > last_t {
            last_t = s.t;
            lift.add(s, s.t - start);
        }
        assert!(s.fault.is_none(), "fault at {:.2}: {:?}", s.t, s.fault);
        // The placed return at its longest, then half a second of the stand controller.
        s.t > start + TIMING.settle + 5.0 + pawlink_policies::placement::LONGEST + 0.5
    });
    let reference = direct();
    eprintln!(
        "low-level path: paw up {:.1} % at {:.3} m; direct simulation: {:.1} % at {:.3} m",
        100.0 * lift.fraction(),
        lift.mean_height(),
        100.0 * reference.fraction(),
        reference.mean_height()
    );
    assert!(
        lift.fraction() >= 0.8 * reference.fraction(),
        "paw up {:.2} vs {:.2}",
        lift.fraction(),
        reference.fraction()
    );
    let error = (lift.mean_height() - reference.mean_height()).abs() / reference.mean_height();
    assert!(error <= 0.2, "paw height {:.3} vs {:.3} m", lift.mean_height(), reference.mean_height());
    assert!(end.gesture.is_none(), "the gesture returned");
    assert!(end.foot_force.iter().all(|&f| f > 10.0), "back on four feet: {:?}", end.foot_force);
}

#[test]
fn walking_in_joint_mode_is_refused_with_a_reason_and_the_dog_keeps_standing() {
    let robot = VirtualGo1::spawn(VirtualConfig { level: Level::Low, ..VirtualConfig::default() }).unwrap();
    let (link, _backend) = joint_mode_backend(&robot);
    wait_until(&link, 5.0, |s| s.link == LinkState::Up);
    link.send(RobotCommand::StandUp, Instant::now()).unwrap();
    let t0 = link.snapshot().t;
    wait_until(&link, 20.0, |s| s.t > t0 + 0.5 && s.activity == Activity::Holding);
    link.send(RobotCommand::Walk { vx: 0.3, vy: 0.0, yaw_rate: 0.0 }, Instant::now()).unwrap();
    let s = wait_until(&link, 2.0, |s| s.fault.is_some());
    assert!(s.fault.as_deref().is_some_and(|f| f.contains("sport mode")), "{:?}", s.fault);
    assert_ne!(s.activity, Activity::Walking);
    assert!(s.foot_force.iter().all(|&f| f > 10.0), "still on four feet: {:?}", s.foot_force);
}

fn joint_mode_backend(robot: &VirtualGo1) -> (RobotLink, pawlink_robot::Worker) {
    let (link, worker, _) = spawn(LowBackendConfig {
        driver: LowDriverConfig {
            robot: robot.low_addr(),
            local: "127.0.0.1:0".parse().unwrap(),
            power_factor: 10,
            max_step: 0.006,
            realtime: false,
        },
        gestures: None,
        timing: TIMING,
    })
    .unwrap();
    (link, worker)
}

#[test]
fn lossy_links_are_ridden_out_a_silent_one_damps_and_a_new_command_recovers() {
    let robot = VirtualGo1::spawn(VirtualConfig {
        level: Level::Low,
        faults: Faults { loss: 0.2, delay: Duration::from_millis(50), ..Faults::default() },
        ..VirtualConfig::default()
    })
    .unwrap();
    let (link, _backend) = joint_mode_backend(&robot);
    wait_until(&link, 5.0, |s| s.link == LinkState::Up);
    link.send(RobotCommand::StandUp, Instant::now()).unwrap();
    let t0 = link.snapshot().t;
    let s = wait_until(&link, 20.0, |s| s.t > t0 + 0.5 && s.activity == Activity::Holding);
    assert_eq!(s.activity, Activity::Holding, "stands with 20 % of the states lost and 50 ms of delay: {:?}", s.fault);
    assert!(s.fault.is_none(), "{:?}", s.fault);

    robot.set_faults(Faults { silent: true, ..Faults::default() });
    let s = wait_until(&link, 2.0, |s| s.fault.is_some());
    assert!(s.fault.as_deref().is_some_and(|f| f.contains("100 ms")), "silence is a fault: {:?}", s.fault);
    assert_eq!(s.activity, Activity::Damped, "and the motors are damped");

    robot.set_faults(Faults::default());
    std::thread::sleep(Duration::from_millis(300));
    assert!(link.snapshot().fault.is_some(), "the fault stays until a new command");
    link.send(RobotCommand::StandUp, Instant::now()).unwrap();
    let t1 = link.snapshot().t;
    let s = wait_until(&link, 20.0, |s| s.t > t1 + 0.5 && s.activity == Activity::Holding && s.fault.is_none());
    assert_eq!(s.activity, Activity::Holding, "stands again: {:?}", s.fault);
    assert!(s.foot_force.iter().all(|&f| f > 10.0), "on four feet: {:?}", s.foot_force);
}
