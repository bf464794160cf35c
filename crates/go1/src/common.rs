//! Parts shared by the four messages: header, IMU, motor state, battery state.

use crate::wire::{Reader, Writer, to_i16_trunc};

/// First two bytes of every packet.
pub const HEAD: [u8; 2] = [0xFE, 0xEF];
/// `levelFlag` of high-level packets as the vendor library initialises them.
pub const HIGH_LEVEL: u8 = 0xEE;
/// `levelFlag` of low-level packets.
pub const LOW_LEVEL: u8 = 0xFF;
/// Motors in a packet (12 legs + 8 unused slots).
pub const MOTOR_SLOTS: usize = 20;

/// The 22-byte header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Header {
    /// 0xEE high level, 0xFF low level (some firmware wants 0x00 for high-level commands).
    pub level_flag: u8,
    /// Reserved.
    pub frame_reserve: u8,
    /// Serial number words.
    pub sn: [u32; 2],
    /// Version words.
    pub version: [u32; 2],
    /// Bandwidth field.
    pub bandwidth: u16,
}

impl Header {
    /// A header with the given level flag and zeros elsewhere.
    pub fn with_level(level_flag: u8) -> Self {
        Header { level_flag, ..Header::default() }
    }

    pub(crate) fn write(&self, w: &mut Writer) {
        w.bytes(&HEAD);
        w.u8(self.level_flag);
        w.u8(self.frame_reserve);
        w.u32(self.sn[0]);
        w.u32(self.sn[1]);
        w.u32(self.version[0]);
        w.u32(self.version[1]);
        w.u16(self.bandwidth);
    }

    pub(crate) fn read(r: &mut Reader) -> Header {
        r.skip(2);
        Header {
            level_flag: r.u8(),
            frame_reserve: r.u8(),
            sn: [r.u32(), r.u32()],
            version: [r.u32(), r.u32()],
            bandwidth: r.u16(),
        }
    }
}

/// The IMU block (53 bytes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Imu {
    /// Orientation, w, x, y, z.
    pub quaternion: [f32; 4],
    /// Angular velocity, rad/s, body frame.
    pub gyroscope: [f32; 3],
    /// Linear acceleration, m/s², body frame.
    pub accelerometer: [f32; 3],
    /// Roll, pitch, yaw, rad.
    pub rpy: [f32; 3],
    /// °C.
    pub temperature: i8,
}

impl Imu {
    pub(crate) fn write(&self, w: &mut Writer) {
        w.f32s(&self.quaternion);
        w.f32s(&self.gyroscope);
        w.f32s(&self.accelerometer);
        w.f32s(&self.rpy);
        w.i8(self.temperature);
    }

    pub(crate) fn read(r: &mut Reader) -> Imu {
        Imu { quaternion: r.f32s(), gyroscope: r.f32s(), accelerometer: r.f32s(), rpy: r.f32s(), temperature: r.i8() }
    }
}

/// One motor's state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorState {
    /// 0x0A servo, 0x00 damping, 0x08 overheat.
    pub mode: u8,
    /// Position, rad.
    pub q: f32,
    /// Velocity, rad/s.
    pub dq: f32,
    /// Acceleration, rad/s².
    pub ddq: f32,
    /// Estimated torque, N·m.
    pub tau_est: f32,
    /// Raw position.
    pub q_raw: f32,
    /// Raw velocity.
    pub dq_raw: f32,
    /// Raw acceleration.
    pub ddq_raw: f32,
    /// °C.
    pub temperature: i8,
}

impl MotorState {
    /// The 38-byte form (HighState).
    pub(crate) fn write_full(&self, w: &mut Writer) {
        w.u8(self.mode);
        w.f32s(&[self.q, self.dq, self.ddq, self.tau_est, self.q_raw, self.dq_raw, self.ddq_raw]);
        w.i8(self.temperature);
        w.skip(8);
    }

    pub(crate) fn read_full(r: &mut Reader) -> MotorState {
        let m = MotorState {
            mode: r.u8(),
            q: r.f32(),
            dq: r.f32(),
            ddq: r.f32(),
            tau_est: r.f32(),
            q_raw: r.f32(),
            dq_raw: r.f32(),
            ddq_raw: r.f32(),
            temperature: r.i8(),
        };
        r.skip(8);
        m
    }

    /// The 32-byte wire form (LowState): accelerations as i16, torque as i16 / 256.
    pub(crate) fn write_wire(&self, w: &mut Writer) {
        w.u8(self.mode);
        w.f32(self.q);
        w.f32(self.dq);
        w.i16(to_i16_trunc(self.ddq));
        w.i16(to_i16_trunc(self.tau_est * 256.0));
        w.f32(self.q_raw);
        w.f32(self.dq_raw);
        w.i16(to_i16_trunc(self.ddq_raw));
        w.i8(self.temperature);
        w.skip(8);
    }

    pub(crate) fn read_wire(r: &mut Reader) -> MotorState {
        let m = MotorState {
            mode: r.u8(),
            q: r.f32(),
            dq: r.f32(),
            ddq: f32::from(r.i16()),
            tau_est: f32::from(r.i16()) / 256.0,
            q_raw: r.f32(),
            dq_raw: r.f32(),
            ddq_raw: f32::from(r.i16()),
            temperature: r.i8(),
        };
        r.skip(8);
        m
    }
}

/// The battery management system's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Bms {
    /// Firmware version, high byte.
    pub version_h: u8,
    /// Firmware version, low byte.
    pub version_l: u8,
    /// Status code.
    pub status: u8,
    /// State of charge, %.
    pub soc: u8,
    /// Current, mA (negative: discharging).
    pub current_ma: i32,
    /// Charge cycles.
    pub cycle: u16,
    /// Battery temperatures, °C.
    pub bq_ntc: [i8; 2],
    /// Controller temperatures, °C.
    pub mcu_ntc: [i8; 2],
    /// Cell voltages, mV.
    pub cell_vol_mv: [u16; 10],
}

impl Bms {
    fn write_head(&self, w: &mut Writer) {
        w.u8(self.version_h);
        w.u8(self.version_l);
        w.u8(self.status);
        w.u8(self.soc);
        w.i32(self.current_ma);
        w.u16(self.cycle);
        w.i8(self.bq_ntc[0]);
        w.i8(self.bq_ntc[1]);
        w.i8(self.mcu_ntc[0]);
        w.i8(self.mcu_ntc[1]);
    }

    fn read_head(r: &mut Reader) -> Bms {
        Bms {
            version_h: r.u8(),
            version_l: r.u8(),
            status: r.u8(),
            soc: r.u8(),
            current_ma: r.i32(),
            cycle: r.u16(),
            bq_ntc: [r.i8(), r.i8()],
            mcu_ntc: [r.i8(), r.i8()],
            cell_vol_mv: [0; 10],
        }
    }

    /// The 34-byte form (HighState): cell voltages as u16 mV.
    pub(crate) fn write_full(&self, w: &mut Writer) {
        self.write_head(w);
        for v in self.cell_vol_mv {
            w.u16(v);
        }
    }

    pub(crate) fn read_full(r: &mut Reader) -> Bms {
        let mut bms = Bms::read_head(r);
        bms.cell_vol_mv = std::array::from_fn(|_| r.u16());
        bms
    }

    /// The 24-byte wire form (LowState): cell voltages as u8 in units of 32 mV.
    pub(crate) fn write_wire(&self, w: &mut Writer) {
        self.write_head(w);
        for v in self.cell_vol_mv {
            w.u8((v / 32).min(255) as u8);
        }
    }

    pub(crate) fn read_wire(r: &mut Reader) -> Bms {
        let mut bms = Bms::read_head(r);
        bms.cell_vol_mv = std::array::from_fn(|_| u16::from(r.u8()) * 32);
        bms
    }
}
