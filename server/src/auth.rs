//! Tokens: generation, constant-time comparison, and who may connect with which role.

use pawlink_protocol::Role;

/// A fresh random token: 32 hexadecimal characters (128 bits).
pub fn generate_token() -> String {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).expect("the operating system's random source");
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The least strength of an operator token given at start, in bits (the generated one has 128).
pub const MIN_TOKEN_BITS: f64 = 128.0;

/// An upper bound of a token's strength: its length times the bits of a character of the
/// smallest usual alphabet that holds it (hexadecimal, lower-case letters and digits, letters
/// and digits, printable ASCII; anything else counts as printable ASCII too). A chosen word is
/// weaker than this says, a random one as strong.
pub fn token_bits(token: &str) -> f64 {
    let all = |f: fn(&char) -> bool| token.chars().all(|c| f(&c));
    let alphabet: f64 =
        if all(char::is_ascii_hexdigit) && (all(|c| !c.is_ascii_uppercase()) || all(|c| !c.is_ascii_lowercase())) {
            16.0
        } else if all(|c| c.is_ascii_lowercase() || c.is_ascii_digit()) {
            36.0
        } else if all(char::is_ascii_alphanumeric) {
            62.0
        } else {
            95.0
        };
    token.chars().count() as f64 * alphabet.log2()
}

/// `Err` with what to do when an operator token given at start is under [`MIN_TOKEN_BITS`].
pub fn check_token_strength(token: &str) -> Result<(), String> {
    let bits = token_bits(token);
    if bits >= MIN_TOKEN_BITS {
        return Ok(());
    }
    Err(format!(
        "the operator token is too weak: at most {bits:.0} bits, at least {MIN_TOKEN_BITS:.0} needed \
         (32 random hexadecimal characters, or leave --operator-token out to have one generated)"
    ))
}

/// Compare two strings in time that depends only on their lengths (`subtle`).
pub fn tokens_match(given: &str, expected: &str) -> bool {
    use subtle::ConstantTimeEq;
    given.as_bytes().ct_eq(expected.as_bytes()).into()
}

/// The tokens a server accepts.
#[derive(Debug, Clone)]
pub struct Tokens {
    /// Needed for the operator role.
    pub operator: String,
    /// Needed for the viewer role; `None` when viewers need no token (loopback binding).
    pub viewer: Option<String>,
}

/// Why a `hello` was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refusal {
    /// Missing or wrong token.
    BadToken(Role),
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::BadToken(Role::Operator) => f.write_str("missing or wrong operator token"),
            Refusal::BadToken(Role::Viewer) => f.write_str("missing or wrong viewer token"),
        }
    }
}

impl Tokens {
    /// Check a `hello`'s token for `role`.
    pub fn admit(&self, role: Role, token: Option<&str>) -> Result<(), Refusal> {
        let ok = match role {
            Role::Operator => token.is_some_and(|t| tokens_match(t, &self.operator)),
            Role::Viewer => match &self.viewer {
                None => true,
                Some(expected) => token.is_some_and(|t| tokens_match(t, expected) || tokens_match(t, &self.operator)),
            },
        };
        if ok { Ok(()) } else { Err(Refusal::BadToken(role)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_under_128_bits_is_refused() {
        assert!(check_token_strength(&generate_token()).is_ok(), "the generated token is strong enough");
        assert_eq!(token_bits(&generate_token()), 128.0);
        assert_eq!(token_bits("1234"), 16.0);
        for weak in ["1234", "operator-secret", "0123456789abcdef0123456789abcde", "Correct-Horse-9"] {
            let error = check_token_strength(weak).expect_err(weak);
            assert!(error.contains("too weak"), "{error}");
        }
        // 22 letters and digits carry 131 bits; 20 printable characters 131.
        assert!(check_token_strength("aZ3kQ9mX2pL7vB5nR8tY4w").is_ok());
        assert!(check_token_strength("x!9-Q_4z&7mK#2pV*8nL").is_ok());
    }

    #[test]
    fn generated_tokens_are_distinct_hex() {
        let (a, b) = (generate_token(), generate_token());
        assert_eq!(a.len(), 32);
        assert!(a.chars().all(|c| c.is_ascii_hexdigit()));
        assert_ne!(a, b);
    }

    #[test]
    fn comparison_needs_exact_equality() {
        assert!(tokens_match("abc", "abc"));
        assert!(!tokens_match("abd", "abc"));
        assert!(!tokens_match("ab", "abc"));
        assert!(!tokens_match("", "abc"));
    }

    #[test]
    fn roles_need_their_tokens() {
        let local = Tokens { operator: "op".into(), viewer: None };
        assert!(local.admit(Role::Operator, Some("op")).is_ok());
        assert!(local.admit(Role::Operator, Some("nope")).is_err());
        assert!(local.admit(Role::Operator, None).is_err());
        assert!(local.admit(Role::Viewer, None).is_ok());
        let lan = Tokens { operator: "op".into(), viewer: Some("view".into()) };
        assert!(lan.admit(Role::Viewer, None).is_err());
        assert!(lan.admit(Role::Viewer, Some("view")).is_ok());
        assert!(lan.admit(Role::Viewer, Some("op")).is_ok());
    }
}
