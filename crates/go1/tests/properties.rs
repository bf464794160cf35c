//! Property tests: every message survives encode → decode; decoders never panic, whatever the
//! bytes; corrupted packets are refused.

use pawlink_go1::high::{HIGH_CMD_LENGTH, HIGH_STATE_LENGTH};
use pawlink_go1::low::{LOW_CMD_LENGTH, LOW_STATE_LENGTH};
use pawlink_go1::{CrcForm, DecodeError, HighCmd, HighState, LowCmd, LowState, MotorCmd, MotorState};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f32> {
    -1000.0f32..1000.0
}

fn form() -> impl Strategy<Value = CrcForm> {
    prop_oneof![Just(CrcForm::Plain), Just(CrcForm::Encrypted)]
}

prop_compose! {
    fn high_cmd()(mode in 0u8..14, gait in 0u8..5, level in prop_oneof![Just(0u8), Just(0xEE)],
                  v in prop::array::uniform2(finite()), yaw in finite(), h in finite(), foot in finite(),
                  euler in prop::array::uniform3(finite()), remote in prop::array::uniform32(any::<u8>()))
                  -> HighCmd {
        let mut cmd = HighCmd { mode, gait_type: gait, velocity: v, yaw_speed: yaw, body_height: h,
                                foot_raise_height: foot, euler, ..HighCmd::default() };
        cmd.header.level_flag = level;
        cmd.wireless_remote[..32].copy_from_slice(&remote);
        cmd
    }
}

prop_compose! {
    fn motor_state()(mode in any::<u8>(), q in finite(), dq in finite(), temp in any::<i8>(),
                     ddq in -30000i16..30000, tau in -30000i16..30000) -> MotorState {
        // Values a LowState can carry exactly: accelerations integral, torques in 1/256 steps.
        MotorState { mode, q, dq, ddq: f32::from(ddq), tau_est: f32::from(tau) / 256.0, q_raw: q, dq_raw: dq,
                     ddq_raw: f32::from(ddq), temperature: temp }
    }
}

prop_compose! {
    fn motor_cmd()(mode in prop_oneof![Just(0u8), Just(0x0A)], q in finite(), dq in finite(),
                   tau in -30000i16..30000, kp in 0i16..30000, kd in 0i16..30000) -> MotorCmd {
        MotorCmd { mode, q, dq, tau: f32::from(tau) / 256.0, kp: f32::from(kp) / 32.0, kd: f32::from(kd) / 16.0 }
    }
}

proptest! {
    #[test]
    fn high_cmd_round_trips(cmd in high_cmd(), form in form()) {
        prop_assert_eq!(HighCmd::decode(&cmd.encode(form)), Ok((cmd, form)));
    }

    #[test]
    fn high_state_round_trips(motors in prop::array::uniform12(motor_state()), mode in any::<u8>(),
                              pos in prop::array::uniform3(finite()), ranges in prop::array::uniform4(finite()),
                              ff in prop::array::uniform4(any::<i16>()), soc in 0u8..=100, form in form()) {
        let mut state = HighState { mode, position: pos, range_obstacle: ranges, foot_force: ff, ..HighState::default() };
        state.motors[..12].copy_from_slice(&motors);
        state.bms.soc = soc;
        state.bms.cell_vol_mv = [3900; 10];
        prop_assert_eq!(HighState::decode(&state.encode(form)), Ok((state, form)));
    }

    #[test]
    fn low_cmd_round_trips(motors in prop::array::uniform12(motor_cmd()), form in form()) {
        let mut cmd = LowCmd::default();
        cmd.motors[..12].copy_from_slice(&motors);
        prop_assert_eq!(LowCmd::decode(&cmd.encode(form)), Ok((cmd, form)));
    }

    #[test]
    fn low_state_round_trips(motors in prop::array::uniform12(motor_state()), tick in any::<u32>(),
                             cells in prop::array::uniform10(0u16..255), form in form()) {
        let mut state = LowState { tick, ..LowState::default() };
        state.motors[..12].copy_from_slice(&motors);
        state.bms.cell_vol_mv = cells.map(|c| c * 32);
        prop_assert_eq!(LowState::decode(&state.encode(form)), Ok((state, form)));
    }


    #[test]
    fn decoders_never_panic_on_sealed_garbage_of_the_right_length(seed in prop::collection::vec(any::<u8>(), 1087), form in form()) {
        for len in [HIGH_CMD_LENGTH, HIGH_STATE_LENGTH, LOW_CMD_LENGTH, LOW_STATE_LENGTH] {
            let mut bytes = seed[..len].to_vec();
            bytes[0] = 0xFE;
            bytes[1] = 0xEF;
            pawlink_go1::crc::seal(&mut bytes, form);
            let _ = HighCmd::decode(&bytes);
            let _ = HighState::decode(&bytes);
            let _ = LowCmd::decode(&bytes);
            let _ = LowState::decode(&bytes);
        }
    }

    /// The CRC covers the first 124 bytes (31 words) and sits in the last 4; byte 124, the end
    /// of the reserved word, is outside both, as in the vendor's protocol.
    #[test]
    fn any_single_bit_flip_in_the_covered_bytes_or_the_crc_is_refused(
        cmd in high_cmd(),
        bit in prop_oneof![0usize..124 * 8, 125 * 8..HIGH_CMD_LENGTH * 8],
    ) {
        let mut bytes = cmd.encode(CrcForm::Plain);
        bytes[bit / 8] ^= 1 << (bit % 8);
        prop_assert!(HighCmd::decode(&bytes).is_err());
    }
}

proptest! {
    // The decoders' fuzz run: a bounded number of arbitrary datagrams on every CI run.
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn decoders_never_panic_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..1200)) {
        let _ = HighCmd::decode(&bytes);
        let _ = HighState::decode(&bytes);
        let _ = LowCmd::decode(&bytes);
        let _ = LowState::decode(&bytes);
    }
}

#[test]
fn wrong_lengths_and_heads_are_named() {
    let bytes = HighCmd::default().encode(CrcForm::Plain);
    assert!(matches!(HighCmd::decode(&bytes[..128]), Err(DecodeError::WrongLength { expected: 129, got: 128, .. })));
    let mut bad = bytes;
    bad[0] = 0;
    assert!(matches!(HighCmd::decode(&bad), Err(DecodeError::BadHead { .. })));
    assert!(matches!(LowState::decode(&bytes), Err(DecodeError::WrongLength { kind: "LowState", .. })));
}
