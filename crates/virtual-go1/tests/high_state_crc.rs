//! The vendor's library counts a HighState with the plain CRC as a CRC error: the virtual Go1
//! seals HighState with the encrypted form, as a real Go1 does, and pawlink's driver reads both.

use std::net::UdpSocket;
use std::time::Duration;

use pawlink_go1::crc::verify;
use pawlink_go1::{CrcForm, HIGH_STATE_LENGTH, HighCmd, HighState};
use pawlink_virtual_go1::{VirtualConfig, VirtualGo1};

#[test]
fn high_state_carries_the_encrypted_crc_that_the_vendor_library_accepts() {
    let robot = VirtualGo1::spawn(VirtualConfig::default()).unwrap();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    // As the vendor's library sends it: an idle HighCmd with the plain CRC.
    socket.send_to(&HighCmd::default().encode(CrcForm::Plain), robot.high_addr()).unwrap();
    let mut buf = [0u8; 2048];
    let mut states = 0;
    while states < 20 {
        let (n, _) = socket.recv_from(&mut buf).expect("HighState arrives");
        assert_eq!(n, HIGH_STATE_LENGTH);
        assert_eq!(verify(&buf[..n]), Ok(CrcForm::Encrypted), "sealed with rotr8(crc ^ 0xEDCAB9DE)");
        let (_, form) = HighState::decode(&buf[..n]).expect("pawlink's codec reads it");
        assert_eq!(form, CrcForm::Encrypted);
        states += 1;
    }
}
