//! The key expressions a dog publishes under (`pawlink/NAME/…`) and the names dogs may have.

use std::fmt;

/// The root of every pawlink key.
pub const ROOT: &str = "pawlink";

/// The longest dog name, bytes.
pub const MAX_NAME: usize = 32;

/// A dog's name in the fleet: 1–32 of `a-z`, `0-9`, `-`, `_`, starting with a letter or digit.
/// Zenoh's wildcards and separators (`*`, `$`, `/`, `?`, `#`) can never be part of one, so a
/// name always names one dog.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct DogName(String);

/// A name that is not a [`DogName`], with why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0:?} is not a dog name: {1}")]
pub struct InvalidName(pub String, pub &'static str);

impl DogName {
    /// Check `name`.
    pub fn new(name: &str) -> Result<Self, InvalidName> {
        let invalid = |why| Err(InvalidName(name.chars().take(MAX_NAME + 8).collect(), why));
        if name.is_empty() {
            return invalid("it is empty");
        }
        if name.len() > MAX_NAME {
            return invalid("it is longer than 32 characters");
        }
        if !name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_') {
            return invalid("use only a-z, 0-9, '-' and '_'");
        }
        if !name.as_bytes()[0].is_ascii_alphanumeric() {
            return invalid("it must start with a letter or a digit");
        }
        Ok(Self(name.to_owned()))
    }

    /// The name as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// `pawlink/NAME/status`: the fleet view's summary, 10 Hz.
    pub fn status_key(&self) -> String {
        format!("{ROOT}/{}/status", self.0)
    }

    /// `pawlink/NAME/state`: every state at the server's rate (50 Hz), sent only while someone
    /// subscribes.
    pub fn state_key(&self) -> String {
        format!("{ROOT}/{}/state", self.0)
    }

    /// `pawlink/NAME/events`: each event, as the pages get it.
    pub fn events_key(&self) -> String {
        format!("{ROOT}/{}/events", self.0)
    }

    /// `pawlink/NAME/estop`: the one request a dog answers.
    pub fn estop_key(&self) -> String {
        format!("{ROOT}/{}/estop", self.0)
    }

    /// `pawlink/NAME/alive`: the dog's liveliness token (gone the moment its session is).
    pub fn alive_key(&self) -> String {
        format!("{ROOT}/{}/alive", self.0)
    }
}

impl fmt::Display for DogName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Every dog's status.
pub const ALL_STATUS: &str = "pawlink/*/status";
/// Every dog's events.
pub const ALL_EVENTS: &str = "pawlink/*/events";
/// Every dog's liveliness token.
pub const ALL_ALIVE: &str = "pawlink/*/alive";

/// The dog a key under `pawlink/NAME/…` belongs to, if it is one.
pub fn dog_of(key: &str) -> Option<DogName> {
    let mut parts = key.split('/');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some(ROOT), Some(name), Some(_), None) => DogName::new(name).ok(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_checked() {
        assert!(DogName::new("lounge-1").is_ok());
        assert!(DogName::new("floor_2").is_ok());
        for bad in ["", "Lounge", "a/b", "*", "a*", "$x", "-a", "a b", "é", &"a".repeat(33)] {
            assert!(DogName::new(bad).is_err(), "{bad:?} was taken");
        }
    }

    #[test]
    fn keys_round_trip_to_their_dog() {
        let dog = DogName::new("lounge").unwrap();
        for key in [dog.status_key(), dog.events_key(), dog.estop_key(), dog.alive_key(), dog.state_key()] {
            assert_eq!(dog_of(&key), Some(dog.clone()), "{key}");
        }
        assert_eq!(dog_of("pawlink/lounge"), None);
        assert_eq!(dog_of("other/lounge/status"), None);
        assert_eq!(dog_of("pawlink/lounge/status/extra"), None);
        assert_eq!(dog_of("pawlink/BAD/status"), None);
    }
}
