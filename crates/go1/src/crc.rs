//! The Go1's packet checksum: CRC-32/MPEG-2 (polynomial 0x04C11DB7, initial value 0xFFFFFFFF,
//! no reflection, no final xor) over little-endian 32-bit words, fed most significant bit first,
//! and the vendor's optional "encrypted" variant.

const POLY: u32 = 0x04C1_1DB7;
/// Key of the vendor's encrypted CRC.
const ENCRYPT_KEY: u32 = 0xEDCA_B9DE;

/// CRC of `bytes` read as little-endian u32 words (a trailing partial word is ignored).
pub fn crc32_words(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for word in bytes.chunks_exact(4) {
        let word = u32::from_le_bytes([word[0], word[1], word[2], word[3]]);
        for bit in (0..32).rev() {
            let top = crc >> 31;
            crc <<= 1;
            if top != 0 {
                crc ^= POLY;
            }
            if (word >> bit) & 1 != 0 {
                crc ^= POLY;
            }
        }
    }
    crc
}

/// The CRC of a packet: over its first `(len / 4 − 1)` words.
pub fn packet_crc(packet: &[u8]) -> u32 {
    let words = (packet.len() >> 2).saturating_sub(1);
    crc32_words(&packet[..words * 4])
}

/// The vendor's "encrypted" form of a CRC: xor with a key, then rotate right by 8 bits.
pub fn encrypt(crc: u32) -> u32 {
    (crc ^ ENCRYPT_KEY).rotate_right(8)
}

/// Undo [`encrypt`].
pub fn decrypt(encrypted: u32) -> u32 {
    encrypted.rotate_left(8) ^ ENCRYPT_KEY
}

/// Which checksum form a packet carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrcForm {
    /// The plain CRC.
    Plain,
    /// The vendor's encrypted CRC.
    Encrypted,
}

/// Write the checksum of `packet` into its last four bytes.
pub fn seal(packet: &mut [u8], form: CrcForm) {
    let crc = packet_crc(packet);
    let value = match form {
        CrcForm::Plain => crc,
        CrcForm::Encrypted => encrypt(crc),
    };
    let n = packet.len();
    packet[n - 4..].copy_from_slice(&value.to_le_bytes());
}

/// Check the checksum in the last four bytes; `Err((expected, found))` when it matches neither form.
pub fn verify(packet: &[u8]) -> Result<CrcForm, (u32, u32)> {
    let n = packet.len();
    let found = u32::from_le_bytes([packet[n - 4], packet[n - 3], packet[n - 2], packet[n - 1]]);
    let crc = packet_crc(packet);
    if found == crc {
        Ok(CrcForm::Plain)
    } else if decrypt(found) == crc {
        Ok(CrcForm::Encrypted)
    } else {
        Err((crc, found))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encryption_round_trips() {
        for crc in [0u32, 1, 0xDEAD_BEEF, u32::MAX] {
            assert_eq!(decrypt(encrypt(crc)), crc);
        }
    }

    #[test]
    fn a_flipped_bit_breaks_the_seal() {
        let mut packet = vec![7u8; 129];
        seal(&mut packet, CrcForm::Encrypted);
        assert_eq!(verify(&packet), Ok(CrcForm::Encrypted));
        packet[40] ^= 0x10;
        assert!(verify(&packet).is_err());
    }
}
