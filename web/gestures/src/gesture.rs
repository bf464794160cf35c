//! The seven gestures and the commands they stand for.

use serde::{Deserialize, Serialize};

/// A recognised gesture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Gesture {
    /// All five fingers extended.
    OpenPalm,
    /// All fingers folded into the palm.
    Fist,
    /// Thumb pointing up, other fingers folded.
    ThumbUp,
    /// Thumb pointing down, other fingers folded.
    ThumbDown,
    /// Only the index extended, pointing up.
    PointingUp,
    /// Head nod.
    Nod,
    /// Head shake.
    Shake,
}

impl Gesture {
    /// Every gesture.
    pub const ALL: [Gesture; 7] = [
        Gesture::OpenPalm,
        Gesture::Fist,
        Gesture::ThumbUp,
        Gesture::ThumbDown,
        Gesture::PointingUp,
        Gesture::Nod,
        Gesture::Shake,
    ];

    /// The wire name, e.g. `OPEN_PALM`.
    pub fn name(self) -> &'static str {
        match self {
            Gesture::OpenPalm => "OPEN_PALM",
            Gesture::Fist => "FIST",
            Gesture::ThumbUp => "THUMB_UP",
            Gesture::ThumbDown => "THUMB_DOWN",
            Gesture::PointingUp => "POINTING_UP",
            Gesture::Nod => "NOD",
            Gesture::Shake => "SHAKE",
        }
    }

    /// The gesture with this wire name.
    pub fn from_name(name: &str) -> Option<Gesture> {
        Gesture::ALL.into_iter().find(|g| g.name() == name)
    }

    /// The pawlink command the gesture sends (the paper's mapping).
    pub fn command(self) -> &'static str {
        match self {
            Gesture::OpenPalm => "MOVE_FWD",
            Gesture::Fist => "MOVE_BWD",
            Gesture::ThumbUp => "SPEED_UP",
            Gesture::ThumbDown => "SPEED_DOWN",
            Gesture::PointingUp => "STOP",
            Gesture::Nod => "STAND",
            Gesture::Shake => "SIT",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_commands_follow_the_paper() {
        for g in Gesture::ALL {
            assert_eq!(Gesture::from_name(g.name()), Some(g));
            assert_eq!(serde_json::to_string(&g).unwrap(), format!("\"{}\"", g.name()));
        }
        assert_eq!(Gesture::OpenPalm.command(), "MOVE_FWD");
        assert_eq!(Gesture::PointingUp.command(), "STOP");
        assert_eq!(Gesture::Shake.command(), "SIT");
    }
}
