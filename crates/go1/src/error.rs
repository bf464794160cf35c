//! Why a packet could not be decoded.

/// A packet that is not a valid message of the expected kind.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// The datagram has the wrong size.
    #[error("{kind}: expected {expected} bytes, got {got}")]
    WrongLength {
        /// Message kind.
        kind: &'static str,
        /// Its wire length.
        expected: usize,
        /// The datagram's length.
        got: usize,
    },
    /// The first two bytes are not FE EF.
    #[error("{kind}: bad head bytes {0:02x} {1:02x}", .found[0], .found[1])]
    BadHead {
        /// Message kind.
        kind: &'static str,
        /// What was there.
        found: [u8; 2],
    },
    /// Neither the plain nor the encrypted CRC matches.
    #[error("{kind}: CRC mismatch (computed {expected:08x}, packet has {found:08x})")]
    BadCrc {
        /// Message kind.
        kind: &'static str,
        /// The CRC of the contents.
        expected: u32,
        /// The CRC field.
        found: u32,
    },
}

/// Check length, head and CRC of a datagram before field decoding.
pub(crate) fn check(kind: &'static str, bytes: &[u8], expected: usize) -> Result<crate::crc::CrcForm, DecodeError> {
    if bytes.len() != expected {
        return Err(DecodeError::WrongLength { kind, expected, got: bytes.len() });
    }
    if bytes[..2] != crate::common::HEAD {
        return Err(DecodeError::BadHead { kind, found: [bytes[0], bytes[1]] });
    }
    crate::crc::verify(bytes).map_err(|(expected, found)| DecodeError::BadCrc { kind, expected, found })
}
