//! Low-level (joint) messages in their wire forms: LowCmd (614 bytes, what the vendor's
//! `refineCmd` sends) and LowState (807 bytes, what the robot sends).

use crate::common::{Bms, Header, Imu, LOW_LEVEL, MOTOR_SLOTS, MotorState};
use crate::crc::{CrcForm, seal};
use crate::error::{DecodeError, check};
use crate::wire::{Reader, Writer, to_i16_trunc};

/// Wire length of LowCmd.
pub const LOW_CMD_LENGTH: usize = 614;
/// Wire length of LowState.
pub const LOW_STATE_LENGTH: usize = 807;
/// "No position target" sentinel.
pub const POS_STOP_F: f32 = 2.146e9;
/// "No velocity target" sentinel.
pub const VEL_STOP_F: f32 = 16000.0;
/// Motor mode: servo (PD control).
pub const MODE_SERVO: u8 = 0x0A;
/// Motor mode: damping.
pub const MODE_DAMPING: u8 = 0x00;

/// One motor's command. On the wire τ, Kp and Kd are fixed-point i16 (×256, ×32, ×16, truncated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorCmd {
    /// [`MODE_SERVO`] or [`MODE_DAMPING`].
    pub mode: u8,
    /// Target position, rad (or [`POS_STOP_F`]).
    pub q: f32,
    /// Target velocity, rad/s (or [`VEL_STOP_F`]).
    pub dq: f32,
    /// Feed-forward torque, N·m.
    pub tau: f32,
    /// Position gain.
    pub kp: f32,
    /// Velocity gain.
    pub kd: f32,
}

impl Default for MotorCmd {
    /// As the vendor's `InitCmdData`: servo mode, no targets, no gains.
    fn default() -> Self {
        MotorCmd { mode: MODE_SERVO, q: POS_STOP_F, dq: VEL_STOP_F, tau: 0.0, kp: 0.0, kd: 0.0 }
    }
}

impl MotorCmd {
    fn write(&self, w: &mut Writer) {
        w.u8(self.mode);
        w.f32(self.q);
        w.f32(self.dq);
        w.i16(to_i16_trunc(self.tau * 256.0));
        w.i16(to_i16_trunc(self.kp * 32.0));
        w.i16(to_i16_trunc(self.kd * 16.0));
        w.skip(12);
    }

    fn read(r: &mut Reader) -> MotorCmd {
        let m = MotorCmd {
            mode: r.u8(),
            q: r.f32(),
            dq: r.f32(),
            tau: f32::from(r.i16()) / 256.0,
            kp: f32::from(r.i16()) / 32.0,
            kd: f32::from(r.i16()) / 16.0,
        };
        r.skip(12);
        m
    }
}

/// A low-level command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowCmd {
    /// Header (level flag 0xFF).
    pub header: Header,
    /// Motor commands (12 used, SDK order).
    pub motors: [MotorCmd; MOTOR_SLOTS],
    /// Battery "off" flag.
    pub bms_off: u8,
    /// Remote-control bytes.
    pub wireless_remote: [u8; 40],
}

impl Default for LowCmd {
    /// As the vendor's `InitCmdData`.
    fn default() -> Self {
        LowCmd {
            header: Header::with_level(LOW_LEVEL),
            motors: [MotorCmd::default(); MOTOR_SLOTS],
            bms_off: 0,
            wireless_remote: [0; 40],
        }
    }
}

impl LowCmd {
    /// The 614 wire bytes.
    pub fn encode(&self, form: CrcForm) -> Vec<u8> {
        let mut out = vec![0u8; LOW_CMD_LENGTH];
        let mut w = Writer::new(&mut out);
        self.header.write(&mut w);
        for m in &self.motors {
            m.write(&mut w);
        }
        w.u8(self.bms_off);
        w.skip(3);
        w.bytes(&self.wireless_remote);
        debug_assert_eq!(w.pos(), 606);
        seal(&mut out, form);
        out
    }

    /// Decode a datagram (either CRC form).
    pub fn decode(bytes: &[u8]) -> Result<(LowCmd, CrcForm), DecodeError> {
        let form = check("LowCmd", bytes, LOW_CMD_LENGTH)?;
        let mut r = Reader::new(bytes);
        let header = Header::read(&mut r);
        let motors = std::array::from_fn(|_| MotorCmd::read(&mut r));
        let bms_off = r.u8();
        r.skip(3);
        Ok((LowCmd { header, motors, bms_off, wireless_remote: r.array::<40>() }, form))
    }
}

/// The robot's low-level state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowState {
    /// Header.
    pub header: Header,
    /// IMU.
    pub imu: Imu,
    /// Motor states (12 used, SDK order), at wire precision.
    pub motors: [MotorState; MOTOR_SLOTS],
    /// Battery (cell voltages in steps of 32 mV).
    pub bms: Bms,
    /// Foot contact forces.
    pub foot_force: [i16; 4],
    /// Estimated foot forces.
    pub foot_force_est: [i16; 4],
    /// Robot clock, ms.
    pub tick: u32,
    /// Remote-control bytes.
    pub wireless_remote: [u8; 40],
}

impl Default for LowState {
    fn default() -> Self {
        LowState {
            header: Header::with_level(LOW_LEVEL),
            imu: Imu::default(),
            motors: [MotorState::default(); MOTOR_SLOTS],
            bms: Bms::default(),
            foot_force: [0; 4],
            foot_force_est: [0; 4],
            tick: 0,
            wireless_remote: [0; 40],
        }
    }
}

impl LowState {
    /// The 807 wire bytes.
    pub fn encode(&self, form: CrcForm) -> Vec<u8> {
        let mut out = vec![0u8; LOW_STATE_LENGTH];
        let mut w = Writer::new(&mut out);
        self.header.write(&mut w);
        self.imu.write(&mut w);
        for m in &self.motors {
            m.write_wire(&mut w);
        }
        self.bms.write_wire(&mut w);
        for f in self.foot_force.iter().chain(&self.foot_force_est) {
            w.i16(*f);
        }
        w.u32(self.tick);
        w.bytes(&self.wireless_remote);
        debug_assert_eq!(w.pos(), 799);
        seal(&mut out, form);
        out
    }

    /// Decode a datagram (either CRC form).
    pub fn decode(bytes: &[u8]) -> Result<(LowState, CrcForm), DecodeError> {
        let form = check("LowState", bytes, LOW_STATE_LENGTH)?;
        let bytes: &[u8; LOW_STATE_LENGTH] = bytes.try_into().expect("length checked above");
        Ok((LowState::decode_fields(bytes), form))
    }

    /// Decode the fields of an 807-byte buffer without checking head or CRC.
    pub fn decode_fields(bytes: &[u8; LOW_STATE_LENGTH]) -> LowState {
        let mut r = Reader::new(bytes);
        let header = Header::read(&mut r);
        let imu = Imu::read(&mut r);
        let motors = std::array::from_fn(|_| MotorState::read_wire(&mut r));
        let bms = Bms::read_wire(&mut r);
        LowState {
            header,
            imu,
            motors,
            bms,
            foot_force: std::array::from_fn(|_| r.i16()),
            foot_force_est: std::array::from_fn(|_| r.i16()),
            tick: r.u32(),
            wireless_remote: r.array::<40>(),
        }
    }
}
