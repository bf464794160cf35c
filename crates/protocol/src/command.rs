//! The commands an operator can send.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A command on the wire, written in upper case (`"MOVE_FWD"`, `"G1"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Command {
    /// Walk forward at the current speed.
    #[serde(rename = "MOVE_FWD")]
    MoveFwd,
    /// Walk backward at the current speed.
    #[serde(rename = "MOVE_BWD")]
    MoveBwd,
    /// Turn left in place.
    #[serde(rename = "TURN_LEFT")]
    TurnLeft,
    /// Turn right in place.
    #[serde(rename = "TURN_RIGHT")]
    TurnRight,
    /// Raise the walking speed by one level.
    #[serde(rename = "SPEED_UP")]
    SpeedUp,
    /// Lower the walking speed by one level.
    #[serde(rename = "SPEED_DOWN")]
    SpeedDown,
    /// End any motion; the robot holds its posture.
    #[serde(rename = "STOP")]
    Stop,
    /// Stand up (or, when walking, stop in a balanced stand).
    #[serde(rename = "STAND")]
    Stand,
    /// Sit down: lower the body to the ground.
    #[serde(rename = "SIT")]
    Sit,
    /// Emergency stop: damp the motors and refuse motion until RESET.
    #[serde(rename = "ESTOP")]
    Estop,
    /// Clear a latched emergency stop or fault.
    #[serde(rename = "RESET")]
    Reset,
    /// Social gesture 1: attract attention (paw lift).
    G1,
    /// Social gesture 2: go left (point with the front-left leg).
    G2,
    /// Social gesture 3: go right (point with the front-right leg).
    G3,
    /// Social gesture 4: waiting (rhythmic paw lift).
    G4,
    /// Social gesture 5: waving (paw offer).
    G5,
}

impl Command {
    /// Every command, in the order the protocol document lists them.
    pub const ALL: [Command; 16] = [
        Command::MoveFwd,
        Command::MoveBwd,
        Command::TurnLeft,
        Command::TurnRight,
        Command::SpeedUp,
        Command::SpeedDown,
        Command::Stop,
        Command::Stand,
        Command::Sit,
        Command::Estop,
        Command::Reset,
        Command::G1,
        Command::G2,
        Command::G3,
        Command::G4,
        Command::G5,
    ];

    /// The wire name.
    pub fn as_str(self) -> &'static str {
        match self {
            Command::MoveFwd => "MOVE_FWD",
            Command::MoveBwd => "MOVE_BWD",
            Command::TurnLeft => "TURN_LEFT",
            Command::TurnRight => "TURN_RIGHT",
            Command::SpeedUp => "SPEED_UP",
            Command::SpeedDown => "SPEED_DOWN",
            Command::Stop => "STOP",
            Command::Stand => "STAND",
            Command::Sit => "SIT",
            Command::Estop => "ESTOP",
            Command::Reset => "RESET",
            Command::G1 => "G1",
            Command::G2 => "G2",
            Command::G3 => "G3",
            Command::G4 => "G4",
            Command::G5 => "G5",
        }
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The text is not a command of the protocol.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownCommand(pub String);

impl fmt::Display for UnknownCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown command {:?}", self.0)
    }
}

impl std::error::Error for UnknownCommand {}

impl FromStr for Command {
    type Err = UnknownCommand;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Command::ALL.into_iter().find(|c| c.as_str() == s).ok_or_else(|| UnknownCommand(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wire_names_round_trip_through_serde_and_from_str() {
        for command in Command::ALL {
            let json = serde_json::to_string(&command).unwrap();
            assert_eq!(json, format!("\"{}\"", command.as_str()));
            assert_eq!(serde_json::from_str::<Command>(&json).unwrap(), command);
            assert_eq!(command.as_str().parse::<Command>().unwrap(), command);
        }
        assert!("move_fwd".parse::<Command>().is_err());
        assert!("JUMP".parse::<Command>().is_err());
    }
}
