//! The standing start (a booted Go1) and the status the virtual Go1 reports: its mode, pose and
//! link counters, driven as the vendor's library would (HighCmd with the plain CRC).

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use pawlink_go1::{CrcForm, HighCmd, HighState};
use pawlink_virtual_go1::{Level, Start, Status, VirtualConfig, VirtualGo1};

/// Send `cmd` every 2 ms for `seconds` of robot time (`corrupt_every`-th frame with a broken
/// CRC); the last HighState and the status after it.
fn drive(robot: &VirtualGo1, cmd: &HighCmd, seconds: f64, corrupt_every: Option<usize>) -> (HighState, Status) {
    drive_watching(robot, cmd, seconds, corrupt_every, &mut |_| {})
}

/// [`drive`], showing `watch` every HighState that arrives.
fn drive_watching(
    robot: &VirtualGo1,
    cmd: &HighCmd,
    seconds: f64,
    corrupt_every: Option<usize>,
    watch: &mut dyn FnMut(&HighState),
) -> (HighState, Status) {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.set_read_timeout(Some(Duration::from_millis(50))).unwrap();
    let start = robot.status().t;
    let patience = Instant::now() + Duration::from_secs(60);
    let mut last = None;
    let mut buf = [0u8; 2048];
    let mut sent = 0usize;
    while robot.status().t < start + seconds && Instant::now() < patience {
        let mut frame = cmd.encode(CrcForm::Plain);
        sent += 1;
        if corrupt_every.is_some_and(|n| sent.is_multiple_of(n)) {
            let end = frame.len() - 1;
            frame[end] ^= 0x5A;
        }
        socket.send_to(&frame, robot.high_addr()).unwrap();
        while let Ok((n, _)) = socket.recv_from(&mut buf) {
            if let Ok((state, _)) = HighState::decode(&buf[..n]) {
                watch(&state);
                last = Some(state);
            }
            socket.set_nonblocking(true).unwrap();
        }
        socket.set_nonblocking(false).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    (last.expect("HighStates arrive"), robot.status())
}

#[test]
fn a_standing_start_stands_like_a_booted_go1_and_a_lying_one_lies() {
    let standing = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    let (state, status) = drive(&standing, &HighCmd::default(), 1.0, None);
    assert!((0.26..=0.33).contains(&state.body_height), "standing: {} m", state.body_height);
    assert_eq!(status.level, Some(Level::High));
    let lying = VirtualGo1::spawn(VirtualConfig::default()).unwrap();
    let (state, _) = drive(&lying, &HighCmd::default(), 1.0, None);
    assert!(state.body_height < 0.15, "lying: {} m", state.body_height);
}

#[test]
fn the_status_counts_commands_states_and_crc_errors_and_follows_the_walk() {
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    let walk = HighCmd { mode: pawlink_go1::high::mode::WALK, velocity: [0.4, 0.0], ..HighCmd::default() };
    let (_, status) = drive(&robot, &walk, 3.0, Some(10));
    assert_eq!(status.mode, pawlink_go1::high::mode::WALK);
    assert!(status.position[0] > 0.3, "walked forward: {:?}", status.position);
    assert!(status.commands_in > 300, "{status}");
    assert!(status.crc_errors > 30, "one frame in ten broken: {status}");
    assert!(status.crc_errors * 5 < status.commands_in, "{status}");
    assert!(status.states_out >= status.commands_in / 2, "{status}");
    let line = status.to_string();
    assert!(line.contains("sport mode, mode 2") && line.contains("CRC errors"), "{line}");
}

#[test]
fn a_hung_dog_keeps_its_trunk_in_the_air_with_its_feet_off_the_ground() {
    let hung = VirtualGo1::spawn(VirtualConfig { hung: true, ..VirtualConfig::default() }).unwrap();
    let (state, status) = drive(&hung, &HighCmd::default(), 2.0, None);
    assert!((status.position[2] - pawlink_virtual_go1::HUNG_HEIGHT).abs() < 1e-6, "{status}");
    assert!(status.rpy.iter().all(|a| a.abs() < 1e-6), "level: {status}");
    assert!(state.foot_force.iter().all(|f| *f == 0), "no foot touches the ground: {:?}", state.foot_force);
}

#[test]
fn mode_1_after_a_walk_stops_the_dog_within_a_third_of_a_second() {
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    let walk = HighCmd { mode: pawlink_go1::high::mode::WALK, velocity: [0.5, 0.0], ..HighCmd::default() };
    let (state, _) = drive(&robot, &walk, 3.0, None);
    assert!(state.velocity[0] > 0.35, "walking: {:?}", state.velocity);
    let stand = HighCmd { mode: pawlink_go1::high::mode::FORCE_STAND, ..HighCmd::default() };
    // The stop is judged in robot time; the drive loop overshoots by at most a few frames.
    let (state, status) = drive(&robot, &stand, 0.3, None);
    let speed = state.velocity[0].hypot(state.velocity[1]);
    assert!(speed < 0.15, "still moving at {speed} m/s 0.3 s after mode 1 ({status})");
    assert!(state.foot_force.iter().all(|&f| f > 0), "a foot still in the air: {:?}", state.foot_force);
    assert_eq!(state.mode, pawlink_go1::high::mode::FORCE_STAND);
}

#[test]
fn high_state_gives_the_feet_in_the_body_frame_and_their_speeds() {
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    let (state, _) = drive(&robot, &HighCmd::default(), 1.0, None);
    // SDK order FR, FL, RR, RL: front feet ahead of the trunk's centre, right feet to its right,
    // every foot a standing leg's length below it.
    let (fore, side) = ([1.0, 1.0, -1.0, -1.0], [-1.0, 1.0, -1.0, 1.0]);
    for (i, p) in state.foot_position.iter().enumerate() {
        assert!(fore[i] * p[0] > 0.1 && side[i] * p[1] > 0.05, "foot {i} at {p:?}");
        assert!((-0.33..=-0.25).contains(&p[2]), "foot {i} at {p:?}");
        let speed = state.foot_speed[i].iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!(speed < 0.05, "foot {i} moves at {speed} m/s in a still stand");
    }
    let walk = HighCmd { mode: pawlink_go1::high::mode::WALK, velocity: [0.4, 0.0], ..HighCmd::default() };
    let (state, _) = drive(&robot, &walk, 2.0, None);
    let fastest = state.foot_speed.iter().map(|v| v.iter().map(|x| x * x).sum::<f32>().sqrt()).fold(0.0, f32::max);
    assert!(fastest > 0.2, "walking, the feet move relative to the body: {:?}", state.foot_speed);
}

#[test]
fn mode_1_raises_lowers_and_tilts_the_body_over_still_feet() {
    use pawlink_go1::high::mode::{FORCE_STAND, IDLE};
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    // As the vendor's library sends them: levelFlag 0xEE.
    let header = pawlink_go1::Header::with_level(pawlink_go1::HIGH_LEVEL);
    let pose = |height: f32, euler: [f32; 3]| HighCmd {
        header,
        mode: FORCE_STAND,
        body_height: height,
        euler,
        ..HighCmd::default()
    };
    let (stand, _) = drive(&robot, &pose(0.0, [0.0; 3]), 1.0, None);
    let h0 = stand.body_height;
    assert!((0.26..=0.33).contains(&h0), "the plain stand: {h0} m");
    let feet = |s: &HighState| s.foot_force.iter().all(|&f| f > 0);

    for height in [-0.08f32, 0.03, -0.13] {
        let (state, status) = drive(&robot, &pose(height, [0.0; 3]), 1.5, None);
        let err = state.body_height - (h0 + height);
        assert!(err.abs() < 0.02, "bodyHeight {height}: {} m against {} m ({status})", state.body_height, h0 + height);
        assert!(feet(&state), "every foot stays down: {:?}", state.foot_force);
        println!("bodyHeight {height:+.2}: {:.3} m (asked {:.3})", state.body_height, h0 + height);
    }
    for euler in [[0.0f32, 0.3, 0.0], [-0.25, 0.0, 0.0], [0.2, -0.2, 0.3]] {
        let (state, status) = drive(&robot, &pose(0.0, euler), 1.5, None);
        for (axis, (&asked, &got)) in euler.iter().zip(&state.imu.rpy).enumerate() {
            let yaw_from_start = if axis == 2 { got - stand.imu.rpy[2] } else { got };
            assert!(
                (yaw_from_start - asked).abs() <= 0.2 * asked.abs() + 0.02,
                "euler {euler:?}, axis {axis}: {yaw_from_start} rad ({status})"
            );
        }
        assert!(feet(&state), "every foot stays down at {euler:?}: {:?}", state.foot_force);
        println!("euler {euler:?}: rpy {:.3?} (yaw from {:.3})", state.imu.rpy, stand.imu.rpy[2]);
    }
    let (back, _) = drive(&robot, &HighCmd { header, mode: IDLE, ..HighCmd::default() }, 1.0, None);
    assert!((back.body_height - h0).abs() < 0.02 && back.imu.rpy[0].abs() < 0.03, "mode 0 returns to the stand");
}

#[test]
fn mode_2_side_steps_and_keeps_each_gaits_speed_limits() {
    use pawlink_go1::high::{gait, mode::WALK};
    let header = pawlink_go1::Header::with_level(pawlink_go1::HIGH_LEVEL);
    let walk =
        |gait_type: u8, velocity: [f32; 2]| HighCmd { header, mode: WALK, gait_type, velocity, ..HighCmd::default() };
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    let (start, _) = drive(&robot, &walk(gait::TROT, [0.0, 0.25]), 1.0, None);
    let (end, status) = drive(&robot, &walk(gait::TROT, [0.0, 0.25]), 2.0, None);
    let sideways = (end.position[1] - start.position[1]) / 2.0;
    assert!((sideways - 0.25).abs() <= 0.05, "velocity[1] 0.25 m/s: walked {sideways:.3} m/s sideways ({status})");
    assert!(end.velocity[1] > 0.15, "HighState reports the side step in the body frame: {:?}", end.velocity);
    println!("side step 0.25 m/s: {sideways:.3} m/s");

    // Stairs allow 0.25 m/s forward at most: a 0.6 m/s command walks at that.
    let (start, _) = drive(&robot, &walk(gait::CLIMB_STAIR, [0.6, 0.0]), 1.5, None);
    let (end, status) = drive(&robot, &walk(gait::CLIMB_STAIR, [0.6, 0.0]), 2.0, None);
    let forward = (end.position[0] - start.position[0]) / 2.0;
    assert!((forward - 0.25).abs() <= 0.05, "gait 3 keeps 0.25 m/s: walked {forward:.3} m/s ({status})");
    println!("stairs gait at 0.6 m/s asked: {forward:.3} m/s");
}

#[test]
fn modes_10_and_11_leave_a_standing_dog_in_mode_1() {
    use pawlink_go1::high::mode::{FORCE_STAND, JUMP_YAW, STRAIGHT_HAND};
    let header = pawlink_go1::Header::with_level(pawlink_go1::HIGH_LEVEL);
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    let (stand, _) = drive(&robot, &HighCmd { header, mode: FORCE_STAND, ..HighCmd::default() }, 0.5, None);
    for m in [JUMP_YAW, STRAIGHT_HAND] {
        let (state, status) = drive(&robot, &HighCmd { header, mode: m, ..HighCmd::default() }, 1.0, None);
        assert_eq!(state.mode, FORCE_STAND, "mode {m} is not played: HighState says mode 1 ({status})");
        assert!((state.body_height - stand.body_height).abs() < 0.02, "mode {m}: still standing ({status})");
        assert!(state.foot_force.iter().all(|&f| f > 0), "mode {m}: four feet down: {:?}", state.foot_force);
    }
}

#[test]
fn foot_raise_height_lifts_the_swinging_feet_higher_or_lower() {
    use pawlink_go1::high::{gait, mode::WALK};
    let header = pawlink_go1::Header::with_level(pawlink_go1::HIGH_LEVEL);
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::Standing, ..VirtualConfig::default() }).unwrap();
    // How high each foot rises in the body frame over two seconds of walking, the lowest of the four.
    let lift = |raise: f32| {
        let walk = HighCmd {
            header,
            mode: WALK,
            gait_type: gait::TROT,
            velocity: [0.3, 0.0],
            foot_raise_height: raise,
            ..HighCmd::default()
        };
        drive(&robot, &walk, 1.0, None);
        let (mut low, mut high) = ([f32::INFINITY; 4], [f32::NEG_INFINITY; 4]);
        let (state, status) = drive_watching(&robot, &walk, 2.0, None, &mut |s| {
            for (i, p) in s.foot_position.iter().enumerate() {
                low[i] = low[i].min(p[2]);
                high[i] = high[i].max(p[2]);
            }
        });
        assert_eq!(state.foot_raise_height, raise.clamp(-0.06, 0.03), "HighState reports the delta ({status})");
        assert_eq!(state.gait_type, gait::TROT);
        assert!(state.velocity[0] > 0.15, "still walking at foot raise {raise}: {:?} ({status})", state.velocity);
        (0..4).map(|i| high[i] - low[i]).fold(f32::INFINITY, f32::min)
    };
    let (lower, usual, higher) = (lift(-0.03), lift(0.0), lift(0.03));
    println!("swing lift: {lower:.3} m at -0.03, {usual:.3} m at 0, {higher:.3} m at +0.03");
    assert!(usual > 0.05, "the usual trot lifts its feet ≈ 7 cm: {usual:.3} m");
    assert!(higher - usual > 0.015, "+3 cm lifts higher: {higher:.3} against {usual:.3} m");
    assert!(usual - lower > 0.015, "-3 cm lifts lower: {lower:.3} against {usual:.3} m");
}

#[test]
fn mode_8_rights_a_dog_on_its_side_and_stands_it_up() {
    use pawlink_go1::high::mode::{FORCE_STAND, RECOVERY};
    let header = pawlink_go1::Header::with_level(pawlink_go1::HIGH_LEVEL);
    let robot = VirtualGo1::spawn(VirtualConfig { start: Start::OnSide, ..VirtualConfig::default() }).unwrap();
    let (down, _) = drive(&robot, &HighCmd { header, ..HighCmd::default() }, 0.5, None);
    assert!(down.imu.rpy[0] > 1.0, "on its side: {:?}", down.imu.rpy);
    let (up, status) = drive(&robot, &HighCmd { header, mode: RECOVERY, ..HighCmd::default() }, 7.0, None);
    assert!(up.body_height > 0.26, "stood up after righting itself: {} m ({status})", up.body_height);
    assert!(up.imu.rpy[0].abs() < 0.05 && up.imu.rpy[1].abs() < 0.05, "level: {:?}", up.imu.rpy);
    assert!(up.foot_force.iter().all(|&f| f > 0), "on four feet: {:?}", up.foot_force);
    let (stand, _) = drive(&robot, &HighCmd { header, mode: FORCE_STAND, ..HighCmd::default() }, 0.5, None);
    assert_eq!(stand.mode, FORCE_STAND, "and mode 1 holds the stand");
}
