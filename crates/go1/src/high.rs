//! High-level ("sport mode") messages: HighCmd (129 bytes) and HighState (1087 bytes); the wire
//! form is the C struct as it is.

use crate::common::{Bms, HIGH_LEVEL, Header, Imu, MOTOR_SLOTS, MotorState};
use crate::crc::{CrcForm, seal};
use crate::error::{DecodeError, check};
use crate::wire::{Reader, Writer};

/// Wire length of HighCmd.
pub const HIGH_CMD_LENGTH: usize = 129;
/// Wire length of HighState.
pub const HIGH_STATE_LENGTH: usize = 1087;

/// `HighCmd.mode` values (the SDK's comments).
pub mod mode {
    /// Idle, default stand.
    pub const IDLE: u8 = 0;
    /// Force stand: body height and Euler angles.
    pub const FORCE_STAND: u8 = 1;
    /// Walk at a target velocity and yaw speed.
    pub const WALK: u8 = 2;
    /// Position stand down (lie).
    pub const STAND_DOWN: u8 = 5;
    /// Position stand up.
    pub const STAND_UP: u8 = 6;
    /// Damping: motors passive.
    pub const DAMPING: u8 = 7;
    /// Recovery stand (after a fall).
    pub const RECOVERY: u8 = 8;
    /// Jump turn (after mode 1).
    pub const JUMP_YAW: u8 = 10;
    /// A raised front leg, "straight hand" (after mode 1).
    pub const STRAIGHT_HAND: u8 = 11;
}

/// `HighCmd.gaitType` values.
pub mod gait {
    /// Idle.
    pub const IDLE: u8 = 0;
    /// Trot.
    pub const TROT: u8 = 1;
    /// Trot running.
    pub const TROT_RUNNING: u8 = 2;
    /// Stair climbing.
    pub const CLIMB_STAIR: u8 = 3;
}

/// A high-level command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighCmd {
    /// Header (level flag 0xEE by default).
    pub header: Header,
    /// See [`mode`].
    pub mode: u8,
    /// See [`gait`].
    pub gait_type: u8,
    /// Speed level (unused on the Go1).
    pub speed_level: u8,
    /// Foot raise height offset, m.
    pub foot_raise_height: f32,
    /// Body height offset, m.
    pub body_height: f32,
    /// Target position (reserved).
    pub position: [f32; 2],
    /// Roll, pitch, yaw for force stand, rad.
    pub euler: [f32; 3],
    /// Forward and lateral velocity, m/s.
    pub velocity: [f32; 2],
    /// Yaw speed, rad/s.
    pub yaw_speed: f32,
    /// Battery "off" flag.
    pub bms_off: u8,
    /// LED colours.
    pub led: [[u8; 3]; 4],
    /// Remote-control bytes.
    pub wireless_remote: [u8; 40],
}

impl Default for HighCmd {
    /// A command as the vendor's `InitCmdData` makes it: level flag 0xEE, all else zero.
    fn default() -> Self {
        HighCmd {
            header: Header::with_level(HIGH_LEVEL),
            mode: 0,
            gait_type: 0,
            speed_level: 0,
            foot_raise_height: 0.0,
            body_height: 0.0,
            position: [0.0; 2],
            euler: [0.0; 3],
            velocity: [0.0; 2],
            yaw_speed: 0.0,
            bms_off: 0,
            led: [[0; 3]; 4],
            wireless_remote: [0; 40],
        }
    }
}

impl HighCmd {
    /// The 129 wire bytes, sealed with the given CRC form.
    pub fn encode(&self, form: CrcForm) -> [u8; HIGH_CMD_LENGTH] {
        let mut out = [0u8; HIGH_CMD_LENGTH];
        let mut w = Writer::new(&mut out);
        self.header.write(&mut w);
        w.u8(self.mode);
        w.u8(self.gait_type);
        w.u8(self.speed_level);
        w.f32(self.foot_raise_height);
        w.f32(self.body_height);
        w.f32s(&self.position);
        w.f32s(&self.euler);
        w.f32s(&self.velocity);
        w.f32(self.yaw_speed);
        w.u8(self.bms_off);
        w.skip(3);
        for led in self.led {
            w.bytes(&led);
        }
        w.bytes(&self.wireless_remote);
        debug_assert_eq!(w.pos(), 121);
        seal(&mut out, form);
        out
    }

    /// Decode a datagram (either CRC form).
    pub fn decode(bytes: &[u8]) -> Result<(HighCmd, CrcForm), DecodeError> {
        let form = check("HighCmd", bytes, HIGH_CMD_LENGTH)?;
        let mut r = Reader::new(bytes);
        let header = Header::read(&mut r);
        let cmd = HighCmd {
            header,
            mode: r.u8(),
            gait_type: r.u8(),
            speed_level: r.u8(),
            foot_raise_height: r.f32(),
            body_height: r.f32(),
            position: r.f32s(),
            euler: r.f32s(),
            velocity: r.f32s(),
            yaw_speed: r.f32(),
            bms_off: {
                let off = r.u8();
                r.skip(3);
                off
            },
            led: std::array::from_fn(|_| r.array::<3>()),
            wireless_remote: r.array::<40>(),
        };
        Ok((cmd, form))
    }
}

/// Cartesian x, y, z.
pub type Cartesian = [f32; 3];

/// The robot's high-level state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighState {
    /// Header.
    pub header: Header,
    /// IMU.
    pub imu: Imu,
    /// Motor states (12 used, SDK order).
    pub motors: [MotorState; MOTOR_SLOTS],
    /// Battery.
    pub bms: Bms,
    /// Foot contact forces (sensor units).
    pub foot_force: [i16; 4],
    /// Estimated foot forces.
    pub foot_force_est: [i16; 4],
    /// Current mode.
    pub mode: u8,
    /// Progress of the current action.
    pub progress: f32,
    /// Current gait.
    pub gait_type: u8,
    /// Foot raise height, m.
    pub foot_raise_height: f32,
    /// Odometry position, m.
    pub position: [f32; 3],
    /// Body height, m.
    pub body_height: f32,
    /// Velocity (body frame), m/s.
    pub velocity: [f32; 3],
    /// Yaw speed, rad/s.
    pub yaw_speed: f32,
    /// Distance to obstacles (front, left, right, rear ultrasound), m.
    pub range_obstacle: [f32; 4],
    /// Foot positions relative to the body, m.
    pub foot_position: [Cartesian; 4],
    /// Foot velocities relative to the body, m/s.
    pub foot_speed: [Cartesian; 4],
    /// Remote-control bytes.
    pub wireless_remote: [u8; 40],
}

impl Default for HighState {
    fn default() -> Self {
        HighState {
            header: Header::with_level(HIGH_LEVEL),
            imu: Imu::default(),
            motors: [MotorState::default(); MOTOR_SLOTS],
            bms: Bms::default(),
            foot_force: [0; 4],
            foot_force_est: [0; 4],
            mode: 0,
            progress: 0.0,
            gait_type: 0,
            foot_raise_height: 0.0,
            position: [0.0; 3],
            body_height: 0.0,
            velocity: [0.0; 3],
            yaw_speed: 0.0,
            range_obstacle: [0.0; 4],
            foot_position: [[0.0; 3]; 4],
            foot_speed: [[0.0; 3]; 4],
            wireless_remote: [0; 40],
        }
    }
}

impl HighState {
    /// The 1087 wire bytes.
    pub fn encode(&self, form: CrcForm) -> Vec<u8> {
        let mut out = vec![0u8; HIGH_STATE_LENGTH];
        let mut w = Writer::new(&mut out);
        self.header.write(&mut w);
        self.imu.write(&mut w);
        for m in &self.motors {
            m.write_full(&mut w);
        }
        self.bms.write_full(&mut w);
        for f in self.foot_force.iter().chain(&self.foot_force_est) {
            w.i16(*f);
        }
        w.u8(self.mode);
        w.f32(self.progress);
        w.u8(self.gait_type);
        w.f32(self.foot_raise_height);
        w.f32s(&self.position);
        w.f32(self.body_height);
        w.f32s(&self.velocity);
        w.f32(self.yaw_speed);
        w.f32s(&self.range_obstacle);
        for p in self.foot_position.iter().chain(&self.foot_speed) {
            w.f32s(p);
        }
        w.bytes(&self.wireless_remote);
        debug_assert_eq!(w.pos(), 1079);
        seal(&mut out, form);
        out
    }

    /// Decode a datagram (either CRC form).
    pub fn decode(bytes: &[u8]) -> Result<(HighState, CrcForm), DecodeError> {
        let form = check("HighState", bytes, HIGH_STATE_LENGTH)?;
        let mut r = Reader::new(bytes);
        let header = Header::read(&mut r);
        let imu = Imu::read(&mut r);
        let motors = std::array::from_fn(|_| MotorState::read_full(&mut r));
        let bms = Bms::read_full(&mut r);
        let foot_force = std::array::from_fn(|_| r.i16());
        let foot_force_est = std::array::from_fn(|_| r.i16());
        let state = HighState {
            header,
            imu,
            motors,
            bms,
            foot_force,
            foot_force_est,
            mode: r.u8(),
            progress: r.f32(),
            gait_type: r.u8(),
            foot_raise_height: r.f32(),
            position: r.f32s(),
            body_height: r.f32(),
            velocity: r.f32s(),
            yaw_speed: r.f32(),
            range_obstacle: r.f32s(),
            foot_position: std::array::from_fn(|_| r.f32s()),
            foot_speed: std::array::from_fn(|_| r.f32s()),
            wireless_remote: r.array::<40>(),
        };
        Ok((state, form))
    }
}
