//! The consumer Go1's (Air, Pro) MQTT payloads, byte-exact, from the project's MQTT notes: the
//! actions and the 16-byte stick a client publishes, and the battery (`bms/state`) and
//! `firmware/version` frames the dog publishes. Decoders check lengths and never panic.
//!
//! No transport here: the driver ([`crate::driver`]) and the virtual Go1 carry these over an
//! MQTT client and broker.

use std::fmt;

/// Topic of the actions (a bare UTF-8 name).
pub const ACTION_TOPIC: &str = "controller/action";
/// Topic of the sticks (16 bytes).
pub const STICK_TOPIC: &str = "controller/stick";
/// Topic of the battery state the dog publishes.
pub const BMS_TOPIC: &str = "bms/state";
/// Topic of the firmware frame the dog publishes (model, temperatures, mode, obstacles).
pub const FIRMWARE_TOPIC: &str = "firmware/version";
/// Topics whose payload the dog executes (Python source, a shell file). pawlink never
/// publishes them and the virtual Go1 never executes them.
pub const EXECUTING_TOPICS: [&str; 2] = ["programming/code", "usys/sh"];

/// Length of a stick frame.
pub const STICK_LENGTH: usize = 16;
/// Length of a battery frame.
pub const BMS_LENGTH: usize = 34;
/// Length of the firmware frame the virtual Go1 publishes (the longest layout known).
pub const FIRMWARE_LENGTH: usize = 44;
/// Shortest firmware frame that carries mode, gait and obstacle distances.
const FIRMWARE_WITH_MODE: usize = 34;
/// Shortest firmware frame that carries the temperatures.
const FIRMWARE_WITH_TEMPERATURES: usize = 28;
/// Robot type byte of a Go1 in the firmware frame.
pub const ROBOT_TYPE_GO1: u8 = 4;
/// Obstacle distance byte meaning "nothing seen".
pub const NO_OBSTACLE: u8 = 255;

/// Trot speeds a full stick stands for: the HighCmd ranges of the protocol notes (trot vx
/// −1.1..1.5 m/s, vy ±1.0 m/s, yaw ±4 rad/s), since no source gives the app's own scaling and a
/// full stick is the gait's top speed. The driver and the virtual Go1 share them, so a walk at
/// the page's 0.3 m/s is 0.3 m/s on both paths.
pub const FULL_STICK_FORWARD: f32 = 1.5;
/// Backward speed of a full stick, m/s.
pub const FULL_STICK_BACKWARD: f32 = 1.1;
/// Side-step speed of a full stick, m/s.
pub const FULL_STICK_SIDEWAYS: f32 = 1.0;
/// Turn rate of a full stick, rad/s.
pub const FULL_STICK_YAW: f32 = 4.0;

/// A consumer Go1's actions: what `controller/action` carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Rise from lying (HighCmd mode 6).
    StandUp,
    /// Lie down, motors still stiff (mode 5).
    StandDown,
    /// Motors limp (mode 7).
    Damping,
    /// Get up after a fall (mode 8).
    RecoverStand,
    /// Pose control: the sticks lean, twist, pitch and raise the body (mode 1).
    Stand,
    /// Velocity walking, trot (mode 2, gait 1).
    Walk,
    /// Velocity walking, trot running (mode 2, gait 2).
    Run,
    /// Velocity walking, stairs (mode 2, gait 3).
    Climb,
}

impl Action {
    /// Every action, in the order of the table in the notes.
    pub const ALL: [Action; 8] = [
        Action::StandUp,
        Action::StandDown,
        Action::Damping,
        Action::RecoverStand,
        Action::Stand,
        Action::Walk,
        Action::Run,
        Action::Climb,
    ];

    /// The payload: the action's name as the phone app sends it.
    pub fn as_str(self) -> &'static str {
        match self {
            Action::StandUp => "standUp",
            Action::StandDown => "standDown",
            Action::Damping => "damping",
            Action::RecoverStand => "recoverStand",
            Action::Stand => "stand",
            Action::Walk => "walk",
            Action::Run => "run",
            Action::Climb => "climb",
        }
    }

    /// The action a payload names; `None` for anything else (the dances, jumps and handshake
    /// included: pawlink neither sends nor emulates them).
    pub fn parse(payload: &[u8]) -> Option<Action> {
        Action::ALL.into_iter().find(|a| a.as_str().as_bytes() == payload)
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The two sticks, each axis in [−1, 1]. In the walking actions `ly` is forward (+), `lx` a
/// side step (+ right) and `rx` a turn (+ right); `ry` is unused there.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stick {
    /// Left stick, sideways.
    pub lx: f32,
    /// Right stick, sideways.
    pub rx: f32,
    /// Right stick, forward.
    pub ry: f32,
    /// Left stick, forward.
    pub ly: f32,
}

impl Stick {
    /// Both sticks centred: the dog stands still.
    pub const ZERO: Stick = Stick { lx: 0.0, rx: 0.0, ry: 0.0, ly: 0.0 };

    /// The stick that asks a trotting dog for `vx` forward and `vy` leftward (m/s) and `yaw`
    /// (rad/s, + left), at the [`FULL_STICK_FORWARD`] scale; beyond the gait's range it is full.
    pub fn for_velocity(vx: f32, vy: f32, yaw: f32) -> Stick {
        let forward = if vx >= 0.0 { FULL_STICK_FORWARD } else { FULL_STICK_BACKWARD };
        let axis = |v: f32| if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 };
        // lx and rx are positive to the right; vy and yaw are positive to the left.
        Stick { lx: axis(-vy / FULL_STICK_SIDEWAYS), rx: axis(-yaw / FULL_STICK_YAW), ry: 0.0, ly: axis(vx / forward) }
    }

    /// What a trotting dog does for this stick: forward and leftward speed (m/s), turn rate
    /// (rad/s, + left).
    pub fn velocity(&self) -> (f32, f32, f32) {
        let forward = if self.ly >= 0.0 { FULL_STICK_FORWARD } else { FULL_STICK_BACKWARD };
        (self.ly * forward, -self.lx * FULL_STICK_SIDEWAYS, -self.rx * FULL_STICK_YAW)
    }

    /// The 16 bytes: lx, rx, ry, ly as little-endian float32, each clamped to [−1, 1] (a value
    /// that is not a number is sent as 0).
    pub fn encode(&self) -> [u8; STICK_LENGTH] {
        let mut out = [0u8; STICK_LENGTH];
        for (slot, value) in out.chunks_exact_mut(4).zip([self.lx, self.rx, self.ry, self.ly]) {
            let value = if value.is_finite() { value.clamp(-1.0, 1.0) } else { 0.0 };
            slot.copy_from_slice(&value.to_le_bytes());
        }
        out
    }

    /// Read a stick frame: exactly 16 bytes of finite values; values beyond ±1 are clamped, as
    /// the dog does.
    pub fn decode(bytes: &[u8]) -> Result<Stick, PayloadError> {
        if bytes.len() != STICK_LENGTH {
            return Err(PayloadError::Length { topic: STICK_TOPIC, expected: "16", got: bytes.len() });
        }
        let mut axes = [0f32; 4];
        for (axis, chunk) in axes.iter_mut().zip(bytes.chunks_exact(4)) {
            let value = f32::from_le_bytes(chunk.try_into().expect("chunks of four"));
            if !value.is_finite() {
                return Err(PayloadError::NotFinite { topic: STICK_TOPIC });
            }
            *axis = value.clamp(-1.0, 1.0);
        }
        let [lx, rx, ry, ly] = axes;
        Ok(Stick { lx, rx, ry, ly })
    }
}

/// The battery frame, `bms/state`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BmsState {
    /// Version, high and low byte.
    pub version: [u8; 2],
    /// Status byte.
    pub status: u8,
    /// State of charge, %.
    pub charge_percent: u8,
    /// Current, mA (negative: discharging).
    pub current_ma: i32,
    /// Charge cycles.
    pub cycles: u16,
    /// The two BQ thermistors, °C.
    pub bq_ntc_c: [i8; 2],
    /// The two MCU thermistors, °C.
    pub mcu_ntc_c: [i8; 2],
    /// The ten cell voltages, mV.
    pub cell_mv: [u16; 10],
}

impl BmsState {
    /// The pack voltage: the sum of the cells, V.
    pub fn pack_voltage(&self) -> f64 {
        self.cell_mv.iter().map(|&mv| f64::from(mv)).sum::<f64>() / 1000.0
    }

    /// The 34 bytes.
    pub fn encode(&self) -> [u8; BMS_LENGTH] {
        let mut out = [0u8; BMS_LENGTH];
        out[0..2].copy_from_slice(&self.version);
        out[2] = self.status;
        out[3] = self.charge_percent;
        out[4..8].copy_from_slice(&self.current_ma.to_le_bytes());
        out[8..10].copy_from_slice(&self.cycles.to_le_bytes());
        out[10..12].copy_from_slice(&self.bq_ntc_c.map(|t| t as u8));
        out[12..14].copy_from_slice(&self.mcu_ntc_c.map(|t| t as u8));
        for (slot, mv) in out[14..].chunks_exact_mut(2).zip(self.cell_mv) {
            slot.copy_from_slice(&mv.to_le_bytes());
        }
        out
    }

    /// Read a battery frame (exactly 34 bytes).
    pub fn decode(bytes: &[u8]) -> Result<BmsState, PayloadError> {
        if bytes.len() != BMS_LENGTH {
            return Err(PayloadError::Length { topic: BMS_TOPIC, expected: "34", got: bytes.len() });
        }
        let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
        let mut cell_mv = [0u16; 10];
        for (k, cell) in cell_mv.iter_mut().enumerate() {
            *cell = u16_at(14 + 2 * k);
        }
        Ok(BmsState {
            version: [bytes[0], bytes[1]],
            status: bytes[2],
            charge_percent: bytes[3],
            current_ma: i32::from_le_bytes(bytes[4..8].try_into().expect("four bytes")),
            cycles: u16_at(8),
            bq_ntc_c: [bytes[10] as i8, bytes[11] as i8],
            mcu_ntc_c: [bytes[12] as i8, bytes[13] as i8],
            cell_mv,
        })
    }
}

/// A consumer Go1's model byte in the firmware frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// Go1 Air (1).
    Air,
    /// Go1 Pro (2).
    Pro,
    /// Go1 EDU (3).
    Edu,
    /// Any other byte (4 PC, 5 XX, or unknown).
    Other(u8),
}

impl Model {
    /// The byte in the frame.
    pub fn byte(self) -> u8 {
        match self {
            Model::Air => 1,
            Model::Pro => 2,
            Model::Edu => 3,
            Model::Other(b) => b,
        }
    }

    /// The product's name, for people (`Go1 Pro`).
    pub fn product_name(self) -> String {
        match self {
            Model::Air => "Go1 Air".into(),
            Model::Pro => "Go1 Pro".into(),
            Model::Edu => "Go1 EDU".into(),
            Model::Other(b) => format!("Go1 (model byte {b})"),
        }
    }

    /// The model a byte names.
    pub fn from_byte(byte: u8) -> Model {
        match byte {
            1 => Model::Air,
            2 => Model::Pro,
            3 => Model::Edu,
            other => Model::Other(other),
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Model::Air => f.write_str("AIR"),
            Model::Pro => f.write_str("PRO"),
            Model::Edu => f.write_str("EDU"),
            Model::Other(b) => write!(f, "model {b}"),
        }
    }
}

/// The firmware frame, `firmware/version`. Its later parts exist only in longer frames: the
/// decoder gives `None` for what a short frame lacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FirmwareVersion {
    /// Robot type (4: Go1).
    pub robot_type: u8,
    /// Model.
    pub model: Model,
    /// Serial number parts (bytes 2–5; valid when the first is below 255).
    pub serial: Option<[u8; 4]>,
    /// Twenty temperatures, °C (frames of 28 bytes or more).
    pub temperatures_c: Option<[u8; 20]>,
    /// Sport mode (as HighState's) and gait (frames of 34 bytes or more).
    pub mode_gait: Option<(u8, u8)>,
    /// Obstacle distances front, left, right, back, cm-like units, 255 = none (34 bytes or more).
    pub obstacles: Option<[u8; 4]>,
    /// Hardware and software versions (frames of 44 bytes or more).
    pub versions: Option<([u8; 3], [u8; 3])>,
}

impl FirmwareVersion {
    /// The 44-byte frame (unknown bytes zero, a missing serial as 255).
    pub fn encode(&self) -> [u8; FIRMWARE_LENGTH] {
        let mut out = [0u8; FIRMWARE_LENGTH];
        out[0] = self.robot_type;
        out[1] = self.model.byte();
        out[2..6].copy_from_slice(&self.serial.unwrap_or([255, 0, 0, 0]));
        out[8..28].copy_from_slice(&self.temperatures_c.unwrap_or_default());
        let (mode, gait) = self.mode_gait.unwrap_or_default();
        out[28] = mode;
        out[29] = gait;
        out[30..34].copy_from_slice(&self.obstacles.unwrap_or([NO_OBSTACLE; 4]));
        let (hardware, software) = self.versions.unwrap_or_default();
        out[36..39].copy_from_slice(&hardware);
        out[39..42].copy_from_slice(&software);
        out
    }

    /// Read a firmware frame of any known length (at least the two type bytes).
    pub fn decode(bytes: &[u8]) -> Result<FirmwareVersion, PayloadError> {
        if bytes.len() < 2 {
            return Err(PayloadError::Length { topic: FIRMWARE_TOPIC, expected: "at least 2", got: bytes.len() });
        }
        let array = |range: std::ops::Range<usize>| bytes.get(range);
        Ok(FirmwareVersion {
            robot_type: bytes[0],
            model: Model::from_byte(bytes[1]),
            serial: array(2..6).filter(|s| s[0] < 255).map(|s| s.try_into().expect("four bytes")),
            temperatures_c: (bytes.len() >= FIRMWARE_WITH_TEMPERATURES)
                .then(|| bytes[8..28].try_into().expect("twenty bytes")),
            mode_gait: (bytes.len() >= FIRMWARE_WITH_MODE).then(|| (bytes[28], bytes[29])),
            obstacles: (bytes.len() >= FIRMWARE_WITH_MODE).then(|| bytes[30..34].try_into().expect("four bytes")),
            versions: (bytes.len() >= FIRMWARE_LENGTH).then(|| {
                (bytes[36..39].try_into().expect("three bytes"), bytes[39..42].try_into().expect("three bytes"))
            }),
        })
    }
}

/// An MQTT payload that is not what its topic carries.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PayloadError {
    /// The wrong number of bytes.
    #[error("{topic}: expected {expected} bytes, got {got}")]
    Length {
        /// The topic.
        topic: &'static str,
        /// What it carries.
        expected: &'static str,
        /// What arrived.
        got: usize,
    },
    /// A stick axis that is not a number.
    #[error("{topic}: an axis is not a finite number")]
    NotFinite {
        /// The topic.
        topic: &'static str,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_are_the_apps_names_and_nothing_else_parses() {
        for action in Action::ALL {
            assert_eq!(Action::parse(action.as_str().as_bytes()), Some(action));
        }
        assert_eq!(Action::parse(b"standUp"), Some(Action::StandUp));
        for other in [&b"dance1"[..], b"backflip", b"StandUp", b"walk ", b"", b"\xff"] {
            assert_eq!(Action::parse(other), None, "{other:?}");
        }
    }

    #[test]
    fn the_stick_is_lx_rx_ry_ly_little_endian_and_clamped() {
        let stick = Stick { lx: -0.25, rx: 0.5, ry: 0.0, ly: 2.0 };
        let bytes = stick.encode();
        assert_eq!(&bytes[0..4], &(-0.25f32).to_le_bytes());
        assert_eq!(&bytes[4..8], &0.5f32.to_le_bytes());
        assert_eq!(&bytes[12..16], &1.0f32.to_le_bytes(), "ly is last and clamped to 1");
        assert_eq!(Stick::decode(&bytes), Ok(Stick { ly: 1.0, ..stick }));
        let mut wide = bytes;
        wide[0..4].copy_from_slice(&(-7.0f32).to_le_bytes());
        assert_eq!(Stick::decode(&wide).map(|s| s.lx), Ok(-1.0));
        let mut nan = bytes;
        nan[8..12].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(Stick::decode(&nan), Err(PayloadError::NotFinite { topic: STICK_TOPIC }));
        assert!(matches!(Stick::decode(&bytes[..15]), Err(PayloadError::Length { got: 15, .. })));
        assert_eq!(Stick { lx: f32::NAN, ..Stick::ZERO }.encode(), [0u8; 16]);
    }

    #[test]
    fn velocities_and_sticks_convert_both_ways_at_the_trot_scale() {
        let stick = Stick::for_velocity(0.3, 0.0, 0.5);
        assert!((stick.ly - 0.2).abs() < 1e-6 && (stick.rx + 0.125).abs() < 1e-6, "{stick:?}");
        let (vx, vy, yaw) = stick.velocity();
        assert!((vx - 0.3).abs() < 1e-6 && vy.abs() < 1e-6 && (yaw - 0.5).abs() < 1e-6);
        let back = Stick::for_velocity(-0.55, 0.5, 0.0);
        assert!((back.ly + 0.5).abs() < 1e-6 && (back.lx + 0.5).abs() < 1e-6, "{back:?}");
        assert!((back.velocity().0 + 0.55).abs() < 1e-6);
        assert_eq!(Stick::for_velocity(9.0, f32::NAN, -40.0), Stick { lx: 0.0, rx: 1.0, ry: 0.0, ly: 1.0 });
    }

    #[test]
    fn the_battery_frame_has_its_fields_where_the_notes_put_them() {
        let bms = BmsState {
            version: [1, 2],
            status: 8,
            charge_percent: 87,
            current_ma: -3200,
            cycles: 513,
            bq_ntc_c: [31, -5],
            mcu_ntc_c: [35, 36],
            cell_mv: [4100, 4101, 4102, 4103, 4104, 4105, 4106, 4107, 4108, 4109],
        };
        let bytes = bms.encode();
        assert_eq!(bytes.len(), 34);
        assert_eq!(bytes[3], 87);
        assert_eq!(&bytes[4..8], &(-3200i32).to_le_bytes());
        assert_eq!(&bytes[8..10], &[1, 2], "513 little-endian");
        assert_eq!(bytes[11], (-5i8) as u8);
        assert_eq!(&bytes[14..16], &4100u16.to_le_bytes());
        assert_eq!(&bytes[32..34], &4109u16.to_le_bytes());
        assert_eq!(BmsState::decode(&bytes), Ok(bms));
        assert!((bms.pack_voltage() - 41.045).abs() < 1e-9);
        assert!(BmsState::decode(&bytes[..33]).is_err());
    }

    #[test]
    fn firmware_frames_of_every_length_decode_what_they_hold() {
        let full = FirmwareVersion {
            robot_type: ROBOT_TYPE_GO1,
            model: Model::Pro,
            serial: Some([1, 2, 3, 4]),
            temperatures_c: Some([40; 20]),
            mode_gait: Some((2, 1)),
            obstacles: Some([120, 255, 255, 40]),
            versions: Some(([1, 0, 0], [1, 38, 0])),
        };
        let bytes = full.encode();
        assert_eq!((bytes[0], bytes[1], bytes[28], bytes[29], bytes[30]), (4, 2, 2, 1, 120));
        assert_eq!(FirmwareVersion::decode(&bytes), Ok(full));
        let short = FirmwareVersion::decode(&bytes[..28]).unwrap();
        assert_eq!((short.temperatures_c, short.mode_gait, short.obstacles), (Some([40; 20]), None, None));
        let minimal = FirmwareVersion::decode(&[4, 1]).unwrap();
        assert_eq!((minimal.model, minimal.serial, minimal.temperatures_c), (Model::Air, None, None));
        assert!(FirmwareVersion::decode(&[4]).is_err());
        let mut no_serial = bytes;
        no_serial[2] = 255;
        assert_eq!(FirmwareVersion::decode(&no_serial).unwrap().serial, None);
        assert_eq!(Model::from_byte(9), Model::Other(9));
    }
}
