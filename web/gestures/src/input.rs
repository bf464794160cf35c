//! The JSON-lines input of `pawlink-classify` (and of recorded sessions):
//! `{"t_ms":T,"hand":[[x,y(,z)]×21],"face":[[x,y(,z)]×6|468|478],"image_size":[w,h]}`, with
//! coordinates normalised to the image (x right, y down, origin top-left). Missing, `null` or
//! empty `hand`/`face` mean none was found; other fields are ignored.

use serde_json::Value;

use crate::hand::Hand;
use crate::head::Face;
use crate::points::{FrameError, to_points};
use crate::temporal::Frame;

/// Why a line could not be used.
#[derive(Debug, Clone, PartialEq)]
pub enum InputError {
    /// Not JSON, or not an object.
    NotJson(String),
    /// `t_ms` missing or not a number.
    NoTime,
    /// A field has the wrong shape (e.g. two hands, a point that is not a list of numbers).
    Shape(&'static str),
    /// The landmarks cannot be used.
    Landmarks(&'static str, FrameError),
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InputError::NotJson(e) => write!(f, "not a JSON object: {e}"),
            InputError::NoTime => f.write_str("missing or non-numeric t_ms"),
            InputError::Shape(what) => write!(f, "{what}"),
            InputError::Landmarks(which, e) => write!(f, "{which}: {e}"),
        }
    }
}

impl std::error::Error for InputError {}

fn points(value: &Value, which: &'static str) -> Result<Option<Vec<Vec<f64>>>, InputError> {
    let list = match value {
        Value::Null => return Ok(None),
        Value::Array(list) if list.is_empty() => return Ok(None),
        Value::Array(list) => list,
        _ => {
            return Err(InputError::Shape(if which == "hand" {
                "hand must be a list of points"
            } else {
                "face must be a list of points"
            }));
        }
    };
    if list.first().and_then(Value::as_array).and_then(|p| p.first()).is_some_and(Value::is_array) {
        return Err(InputError::Shape(if which == "hand" {
            "more than one hand in a frame"
        } else {
            "more than one face in a frame"
        }));
    }
    list.iter()
        .map(|p| {
            p.as_array()
                .filter(|c| (2..=3).contains(&c.len()))
                .map(|c| c.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
                .ok_or(InputError::Shape("a point must be [x, y] or [x, y, z]"))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// Parse one line.
pub fn parse_line(line: &str) -> Result<Frame, InputError> {
    let value: Value = serde_json::from_str(line).map_err(|e| InputError::NotJson(e.to_string()))?;
    if !value.is_object() {
        return Err(InputError::NotJson("expected an object".into()));
    }
    let t_ms = value.get("t_ms").and_then(Value::as_f64).ok_or(InputError::NoTime)?;
    let aspect = match value.get("image_size").and_then(Value::as_array).map(|s| s.as_slice()) {
        Some([w, h]) => match (w.as_f64(), h.as_f64()) {
            (Some(w), Some(h)) if w > 0.0 && h > 0.0 => w / h,
            _ => return Err(InputError::Shape("image_size must be two positive numbers")),
        },
        _ => 1.0,
    };
    let hand = match points(value.get("hand").unwrap_or(&Value::Null), "hand")? {
        None => None,
        Some(raw) => {
            let pts = to_points(&raw, aspect).map_err(|e| InputError::Landmarks("hand", e))?;
            Some(Hand::new(pts).map_err(|e| InputError::Landmarks("hand", e))?)
        }
    };
    let face = match points(value.get("face").unwrap_or(&Value::Null), "face")? {
        None => None,
        Some(raw) => {
            let pts = to_points(&raw, aspect).map_err(|e| InputError::Landmarks("face", e))?;
            Some(Face::new(&pts).map_err(|e| InputError::Landmarks("face", e))?)
        }
    };
    Ok(Frame { t_ms, hand, face })
}
