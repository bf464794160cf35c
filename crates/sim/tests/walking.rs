//! The simulated Go1 walks because its feet push it: speed tracking across speeds, directions,
//! trunk masses and frictions; turning in place; stopping. All in simulation time.

use pawlink_robot::{Activity, RobotCommand};
use pawlink_sim::{PhysicsParams, SimulatedGo1};

fn run_for(robot: &mut SimulatedGo1, seconds: f64, mut each: impl FnMut(&SimulatedGo1)) {
    let end = robot.time() + seconds;
    while robot.time() < end {
        robot.step();
        each(robot);
    }
}

fn standing(params: PhysicsParams) -> SimulatedGo1 {
    let mut robot = SimulatedGo1::new(params).unwrap();
    robot.apply(RobotCommand::StandUp);
    run_for(&mut robot, 3.0, |_| {});
    assert_eq!(robot.snapshot().activity, Activity::Holding);
    robot
}

/// Mean forward speed over 4 s of steady walking (after 2 s to reach the speed), and the
/// largest roll or pitch seen.
fn walk_speed(params: PhysicsParams, vx: f64) -> (f64, f64) {
    let mut robot = standing(params);
    robot.apply(RobotCommand::Walk { vx, vy: 0.0, yaw_rate: 0.0 });
    let mut tilt: f64 = 0.0;
    let mut track = |r: &SimulatedGo1| {
        let s = r.snapshot();
        assert!(s.fault.is_none(), "no fall: {:?}", s.fault);
        tilt = tilt.max(s.base.rpy[0].abs()).max(s.base.rpy[1].abs());
    };
    run_for(&mut robot, 2.0, &mut track);
    let start = robot.snapshot().base.pos;
    run_for(&mut robot, 4.0, &mut track);
    let end = robot.snapshot().base.pos;
    ((end[0] - start[0]) / 4.0, tilt)
}

#[test]
fn walking_speed_tracks_the_command_within_ten_percent_across_masses_and_frictions() {
    let variants = [
        PhysicsParams::default(),
        PhysicsParams { trunk_mass_scale: 0.8, ..PhysicsParams::default() },
        PhysicsParams { trunk_mass_scale: 1.2, ..PhysicsParams::default() },
        PhysicsParams { foot_friction: 0.4, ..PhysicsParams::default() },
        PhysicsParams { foot_friction: 1.0, ..PhysicsParams::default() },
        PhysicsParams { trunk_mass_scale: 1.2, foot_friction: 0.4, ..PhysicsParams::default() },
    ];
    let mut report = Vec::new();
    for params in variants {
        for speed in [0.1, 0.2, 0.3, 0.5] {
            for direction in [1.0, -1.0] {
                let command = speed * direction;
                let (measured, tilt) = walk_speed(params, command);
                report.push(format!("{params:?} {command:+.1} m/s -> {measured:+.3} m/s, tilt {tilt:.3} rad"));
                assert!(
                    (measured - command).abs() <= 0.1 * speed,
                    "{params:?}: commanded {command} m/s, walked {measured:.3} m/s"
                );
                assert!(tilt < 0.3, "{params:?} at {command} m/s: tilt {tilt}");
            }
        }
    }
    println!("{}", report.join("\n"));
}

#[test]
fn turning_in_place_changes_the_heading_without_travelling() {
    for (rate, sign) in [(0.5, 1.0), (-0.5, -1.0)] {
        let mut robot = standing(PhysicsParams::default());
        let start = robot.snapshot().base;
        robot.apply(RobotCommand::Walk { vx: 0.0, vy: 0.0, yaw_rate: rate });
        run_for(&mut robot, 5.0, |_| {});
        let end = robot.snapshot().base;
        let turned = end.rpy[2] - start.rpy[2];
        assert!(sign * turned > 0.3 * 5.0, "turned {turned} rad in 5 s at {rate} rad/s");
        let moved = ((end.pos[0] - start.pos[0]).powi(2) + (end.pos[1] - start.pos[1]).powi(2)).sqrt();
        assert!(moved < 0.3, "moved {moved} m while turning");
    }
}

#[test]
fn a_stop_ends_in_a_still_four_leg_stand_within_a_second() {
    let mut robot = standing(PhysicsParams::default());
    robot.apply(RobotCommand::Walk { vx: 0.3, vy: 0.0, yaw_rate: 0.0 });
    run_for(&mut robot, 3.0, |_| {});
    robot.apply(RobotCommand::BalanceStand);
    run_for(&mut robot, 1.0, |_| {});
    let s = robot.snapshot();
    let speed = s.base.vel[0].hypot(s.base.vel[1]);
    assert!(speed < 0.05, "speed {speed} m/s one second after the stop");
    run_for(&mut robot, 1.0, |_| {});
    let s = robot.snapshot();
    assert_eq!(s.activity, Activity::Holding);
    assert!(s.foot_force.iter().all(|&f| f > 10.0), "all four feet carry weight: {:?}", s.foot_force);
    assert!((0.27..=0.31).contains(&s.base.pos[2]));
}

#[test]
fn walking_is_physical_the_feet_push_the_body() {
    // With frictionless feet the same gait goes nowhere: the motion comes from contact forces.
    let mut robot = standing(PhysicsParams { foot_friction: 0.0, ..PhysicsParams::default() });
    let start = robot.snapshot().base.pos;
    robot.apply(RobotCommand::Walk { vx: 0.3, vy: 0.0, yaw_rate: 0.0 });
    run_for(&mut robot, 3.0, |_| {});
    let end = robot.snapshot().base.pos;
    assert!((end[0] - start[0]).abs() < 0.3, "slid {} m on ice", end[0] - start[0]);
}

/// Robot time from a stop command until the trunk moves at under 0.15 m/s and the gait has
/// ended (no foot in the air), after walking at `vx` and `yaw_rate` for `walked` seconds.
fn time_to_stop(vx: f64, yaw_rate: f64, walked: f64) -> f64 {
    let mut robot = standing(PhysicsParams::default());
    robot.apply(RobotCommand::Walk { vx, vy: 0.0, yaw_rate });
    run_for(&mut robot, walked, |_| {});
    robot.apply(RobotCommand::BalanceStand);
    let start = robot.time();
    loop {
        robot.step();
        let s = robot.snapshot();
        let speed = s.base.vel[0].hypot(s.base.vel[1]);
        if speed < 0.15 && s.activity != Activity::Walking {
            return robot.time() - start;
        }
        assert!(robot.time() - start < 3.0, "no stop within 3 s");
    }
}

#[test]
fn a_stop_from_any_walk_ends_within_a_third_of_a_second() {
    // The Go1's sport mode stops a walk when mode 0 or 1 comes (docs/real-robot.md: within
    // 0.3 s of robot time), and so does the page's STOP.
    // Stopped at four points of the step cycle (0.4 s at 2.5 Hz).
    for (vx, yaw_rate) in [(0.5, 0.0), (-0.5, 0.0), (0.3, 0.5), (0.1, 0.0), (0.0, 0.8)] {
        for walked in [3.0, 3.1, 3.2, 3.3] {
            let took = time_to_stop(vx, yaw_rate, walked);
            println!("stop from {vx} m/s, {yaw_rate} rad/s after {walked} s: {took:.3} s");
            assert!(took <= 0.3, "from {vx} m/s and {yaw_rate} rad/s after {walked} s the stop took {took:.3} s");
        }
    }
}

#[test]
fn side_steps_track_the_sideways_command_and_hold_the_heading() {
    let mut report = Vec::new();
    for (vx, vy) in [(0.0, 0.2), (0.0, -0.2), (0.0, 0.3), (0.2, 0.15)] {
        let mut robot = standing(PhysicsParams::default());
        robot.apply(RobotCommand::Walk { vx, vy, yaw_rate: 0.0 });
        let check = |r: &SimulatedGo1| assert!(r.snapshot().fault.is_none(), "no fall: {:?}", r.snapshot().fault);
        run_for(&mut robot, 2.0, check);
        let start = robot.snapshot().base;
        run_for(&mut robot, 3.0, check);
        let end = robot.snapshot().base;
        // The heading is held, so world x and y are the body's forward and left.
        let (mx, my) = ((end.pos[0] - start.pos[0]) / 3.0, (end.pos[1] - start.pos[1]) / 3.0);
        let turned = (end.rpy[2] - start.rpy[2]).abs();
        report.push(format!("({vx:+.2}, {vy:+.2}) m/s -> ({mx:+.3}, {my:+.3}) m/s, turned {turned:.3} rad"));
        assert!((my - vy).abs() <= 0.2 * vy.abs(), "sideways {vy} m/s, walked {my:.3} m/s");
        assert!((mx - vx).abs() <= 0.2 * vx.abs().max(0.1), "forward {vx} m/s, walked {mx:.3} m/s");
        assert!(turned < 0.1, "the heading holds: turned {turned:.3} rad");
    }
    println!("{}", report.join("\n"));
}
