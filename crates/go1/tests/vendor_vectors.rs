//! Byte-exact agreement with the vendor library: every vector in
//! `../shared/go1/vectors.json` (made by calling the vendor's own functions).

use pawlink_go1::crc::crc32_words;
use pawlink_go1::high::{gait, mode};
use pawlink_go1::low::{LOW_STATE_LENGTH, MODE_DAMPING};
use pawlink_go1::safety::{Power, PowerGuard, position_limit};
use pawlink_go1::{CrcForm, HighCmd, LowCmd, LowState, MotorCmd};
use serde_json::Value;

fn vectors() -> Option<Value> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/go1/vectors.json");
    match std::fs::read_to_string(path) {
        Ok(text) => Some(serde_json::from_str(&text).expect("vectors.json parses")),
        Err(_) => {
            eprintln!("skipped: {path} is absent (reference data lives in ../shared)");
            None
        }
    }
}

fn hex(v: &Value, key: &str) -> Vec<u8> {
    let s = v[key].as_str().unwrap_or_else(|| panic!("vector {key}"));
    (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap()).collect()
}

fn word(v: &Value, key: &str) -> u32 {
    u32::from_str_radix(v[key].as_str().unwrap(), 16).unwrap()
}

#[test]
fn crc_vectors() {
    let Some(v) = vectors() else { return };
    assert_eq!(crc32_words(&[0; 16]), word(&v, "crc32_words_zero4"));
    assert_eq!(crc32_words(&[1, 2, 3, 4, 5, 6, 7, 8]), word(&v, "crc32_words_01..08"));
    assert_eq!(crc32_words(&[]), word(&v, "crc32_words_len0"));
    assert_eq!(v["decryptCRC(encrypted_crc)==crc"], true);
    let state = hex(&v, "lowstate_wire807_pattern_i*37+11");
    assert_eq!(crc32_words(&state[..800]), word(&v, "crc32_of_lowstate_wire_first_200_words"));
}

#[test]
fn high_commands_are_byte_exact() {
    let Some(v) = vectors() else { return };
    let idle = HighCmd::default();
    assert_eq!(idle.encode(CrcForm::Plain).to_vec(), hex(&v, "highcmd_idle_mode0"));
    let walk = HighCmd {
        mode: mode::WALK,
        gait_type: gait::TROT,
        foot_raise_height: 0.08,
        velocity: [0.2, -0.1],
        yaw_speed: 0.5,
        ..HighCmd::default()
    };
    let key = "highcmd_walk_mode2_trot_vx0.2_vy-0.1_yaw0.5_foot0.08";
    assert_eq!(walk.encode(CrcForm::Plain).to_vec(), hex(&v, key));
    assert_eq!(walk.encode(CrcForm::Encrypted).to_vec(), hex(&v, "highcmd_walk_same_with_encryptCRC"));
    let stand = HighCmd { mode: mode::FORCE_STAND, body_height: -0.1, euler: [0.3, -0.2, 0.1], ..HighCmd::default() };
    assert_eq!(
        stand.encode(CrcForm::Plain).to_vec(),
        hex(&v, "highcmd_forcestand_mode1_roll0.3_pitch-0.2_yaw0.1_dh-0.1")
    );
    for (m, key) in
        [(mode::STAND_DOWN, "highcmd_mode5"), (mode::STAND_UP, "highcmd_mode6"), (mode::DAMPING, "highcmd_mode7")]
    {
        let cmd = HighCmd { mode: m, ..HighCmd::default() };
        assert_eq!(cmd.encode(CrcForm::Plain).to_vec(), hex(&v, key), "{key}");
    }
    // And back: the decoder reads what the vendor wrote, in either CRC form.
    let (decoded, form) = HighCmd::decode(&hex(&v, "highcmd_walk_same_with_encryptCRC")).unwrap();
    assert_eq!((decoded, form), (walk, CrcForm::Encrypted));
}

#[test]
fn low_commands_are_byte_exact() {
    let Some(v) = vectors() else { return };
    let init = LowCmd::default();
    assert_eq!(init.encode(CrcForm::Plain), hex(&v, "lowcmd_init_all_stop_wire614"));
    assert_eq!(init.encode(CrcForm::Encrypted), hex(&v, "lowcmd_init_all_stop_wire614_encryptCRC"));

    let mut stand = LowCmd::default();
    for (i, motor) in stand.motors.iter_mut().take(12).enumerate() {
        let hip_tau = if i / 3 % 2 == 0 { -0.65 } else { 0.65 };
        let (q, tau) = [(0.0, hip_tau), (0.9, 0.0), (-1.8, 0.0)][i % 3];
        *motor = MotorCmd { mode: 0x0A, q, dq: 0.0, tau, kp: 20.0, kd: 0.5 };
    }
    assert_eq!(stand.encode(CrcForm::Plain), hex(&v, "lowcmd_stand_q0/0.9/-1.8_kp20_kd0.5_tauhip+-0.65_wire614"));
    assert_eq!(stand.encode(CrcForm::Encrypted), hex(&v, "lowcmd_stand_wire614_encryptCRC"));

    let mut mixed = LowCmd::default();
    mixed.motors[1] = MotorCmd { mode: 0x0A, q: 1.2345, dq: -0.5, tau: 3.3, kp: 7.9, kd: 1.3 };
    mixed.motors[2] = MotorCmd { tau: -12.34, kp: 0.1, kd: 0.05, ..MotorCmd::default() };
    let key = "lowcmd_FR1_q1.2345_dq-0.5_tau3.3_kp7.9_kd1.3__FR2_tau-12.34_kp0.1_kd0.05_wire614";
    assert_eq!(mixed.encode(CrcForm::Plain), hex(&v, key));
}

#[test]
fn low_state_fields_decode_as_the_vendor_refines_them() {
    let Some(v) = vectors() else { return };
    let bytes: [u8; LOW_STATE_LENGTH] = hex(&v, "lowstate_wire807_pattern_i*37+11").try_into().unwrap();
    let state = LowState::decode_fields(&bytes);
    assert_eq!(state.motors[0].ddq, v["lowstate_pattern_motor0_ddq"].as_f64().unwrap() as f32);
    assert!((f64::from(state.motors[0].tau_est) - v["lowstate_pattern_motor0_tauEst"].as_f64().unwrap()).abs() < 1e-3);
    assert_eq!(f64::from(state.bms.cell_vol_mv[0]), v["lowstate_pattern_bms_cell_vol0"].as_f64().unwrap());
    assert_eq!(f64::from(state.tick), v["lowstate_pattern_tick"].as_f64().unwrap());
    // The pattern's last word is no CRC: the checked decoder refuses it.
    assert!(LowState::decode(&bytes).is_err());
}

#[test]
fn safety_helpers_match_the_vendor() {
    let Some(v) = vectors() else { return };
    let floats =
        |key: &str| -> Vec<f32> { v[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect() };
    let mut cmd = LowCmd::default();
    for (motor, q) in cmd.motors.iter_mut().zip(floats("positionlimit_in")) {
        motor.q = q;
    }
    position_limit(&mut cmd);
    let out: Vec<f32> = cmd.motors.iter().take(12).map(|m| m.q).collect();
    assert_eq!(out, floats("positionlimit_out"));
    let mut sentinel = LowCmd::default();
    position_limit(&mut sentinel);
    let out: Vec<f32> = sentinel.motors.iter().take(12).map(|m| m.q).collect();
    assert_eq!(out, floats("positionlimit_on_PosStopF_out"));

    // 12 joints × 5 N·m × 2 rad/s = 120 W.
    let mut state = LowState::default();
    for m in state.motors.iter_mut().take(12) {
        m.tau_est = 5.0;
        m.dq = 2.0;
    }
    for (factor, key) in [(1, "powerprotect_factor1_120W_returns"), (2, "powerprotect_factor2_120W_returns")] {
        let mut guard = PowerGuard::new();
        let mut cmd = LowCmd::default();
        let returns: Vec<f32> =
            (0..8).map(|_| if guard.check(&mut cmd, &state, factor) == Power::Ok { 1.0 } else { -1.0 }).collect();
        assert_eq!(returns, floats(key), "factor {factor}");
        if factor == 1 {
            let modes: Vec<f32> = cmd.motors.iter().take(12).map(|m| f32::from(m.mode)).collect();
            assert_eq!(modes, floats("powerprotect_motor_modes_after"));
            assert!(cmd.motors.iter().take(12).all(|m| m.mode == MODE_DAMPING));
        }
    }
}

#[test]
fn sizes_match() {
    let Some(v) = vectors() else { return };
    let sizes = &v["sizes"];
    assert_eq!(sizes["HighCmd"], pawlink_go1::HIGH_CMD_LENGTH);
    assert_eq!(sizes["HighState"], pawlink_go1::HIGH_STATE_LENGTH);
    assert_eq!(sizes["LowCmd_wire"], pawlink_go1::LOW_CMD_LENGTH);
    assert_eq!(sizes["LowState_wire"], pawlink_go1::LOW_STATE_LENGTH);
}
