//! Tokens: generation, constant-time comparison, and who may connect with which role.

use pawlink_protocol::Role;

/// A fresh random token: 32 hexadecimal characters (128 bits).
pub fn generate_token() -> String {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).expect("the operating system's random source");
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Compare two strings in time that depends only on their lengths.
pub fn tokens_match(given: &str, expected: &str) -> bool {
    let (a, b) = (given.as_bytes(), expected.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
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
