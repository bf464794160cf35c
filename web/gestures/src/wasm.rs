//! The page's entry point (wasm32 only): landmarks in, commands and progress out, as JSON text
//! (no serde on this path, to keep the module small).

use wasm_bindgen::prelude::*;

use crate::config::GestureConfig;
use crate::hand::{HAND_POINTS, Hand};
use crate::head::Face;
use crate::points::P;
use crate::temporal::{Frame, Recognizer};

/// The gesture pipeline for one camera.
#[wasm_bindgen]
pub struct GestureEngine {
    recognizer: Recognizer,
}

fn points(flat: &[f32], dims: usize, aspect: f64) -> Vec<P> {
    flat.chunks_exact(dims).map(|c| P { x: f64::from(c[0]) * aspect, y: f64::from(c[1]) }).collect()
}

#[wasm_bindgen]
impl GestureEngine {
    /// An engine with the default thresholds, the hold and cooldown given in ms.
    #[wasm_bindgen(constructor)]
    pub fn new(hold_ms: f64, cooldown_ms: f64) -> GestureEngine {
        let mut config = GestureConfig::default();
        config.temporal.hold_ms = hold_ms;
        config.temporal.cooldown_ms = cooldown_ms;
        GestureEngine { recognizer: Recognizer::new(config) }
    }

    /// Change one setting (the page's per-user settings) and start afresh: `hold_ms`,
    /// `cooldown_ms`, `head_window_ms`, or `nod_sensitivity` / `shake_sensitivity` (1 is the
    /// default amplitude, 2 half of it). Returns false, and changes nothing, for an unknown name
    /// or a value that is not a positive number.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        if !(value.is_finite() && value > 0.0) {
            return false;
        }
        let defaults = GestureConfig::default();
        let mut config = self.recognizer.config().clone();
        match name {
            "hold_ms" => config.temporal.hold_ms = value,
            "cooldown_ms" => config.temporal.cooldown_ms = value,
            "head_window_ms" => config.head.window_ms = value,
            "nod_sensitivity" => config.head.nod_amplitude = defaults.head.nod_amplitude / value,
            "shake_sensitivity" => config.head.shake_amplitude = defaults.head.shake_amplitude / value,
            _ => return false,
        }
        self.recognizer = Recognizer::new(config);
        true
    }

    /// Take a frame: `hand` is 21 points of `hand_dims` (2 or 3) floats or empty, `face` is
    /// 6/468/478 points of `face_dims` floats or empty, coordinates normalised to the image;
    /// `aspect` = width / height. Returns `{"emitted":[{"gesture":G,"command":C}],
    /// "candidate":G|null,"why":WHY|null,"hold":0..1,"cooldown_ms":N,"skipped":REASON|null}`,
    /// where WHY = `{"digits":[S,S,S,S,S],"thumb":"up"|"down"|"sideways"}` says how the rules
    /// read index, middle, ring, little and thumb (S: "extended", "flexed" or "unsure").
    pub fn push(
        &mut self,
        t_ms: f64,
        hand: &[f32],
        hand_dims: usize,
        face: &[f32],
        face_dims: usize,
        aspect: f64,
    ) -> String {
        let mut skipped = None;
        let hand = if hand.is_empty() || hand_dims < 2 {
            None
        } else if hand.len() != HAND_POINTS * hand_dims || hand.iter().any(|v| !v.is_finite()) {
            skipped = Some("malformed hand");
            None
        } else {
            Hand::new(points(hand, hand_dims, aspect)).ok()
        };
        let face = if face.is_empty() || face_dims < 2 {
            None
        } else {
            match Face::new(&points(face, face_dims, aspect)) {
                Ok(f) => Some(f),
                Err(_) => {
                    skipped = Some("malformed face");
                    None
                }
            }
        };
        let emitted = self.recognizer.push(&Frame { t_ms, hand, face });
        let progress = self.recognizer.progress();
        let list: Vec<String> = emitted
            .iter()
            .map(|e| format!(r#"{{"gesture":"{}","command":"{}"}}"#, e.gesture.name(), e.command))
            .collect();
        let candidate = progress.candidate.map_or("null".to_owned(), |g| format!("\"{}\"", g.name()));
        let skipped = skipped.map_or("null".to_owned(), |s| format!("\"{s}\""));
        let why = progress.reading.map_or("null".to_owned(), |r| {
            let digits: Vec<String> = r.digits.iter().map(|d| format!("\"{}\"", d.name())).collect();
            format!(r#"{{"digits":[{}],"thumb":"{}"}}"#, digits.join(","), r.thumb.name())
        });
        format!(
            r#"{{"emitted":[{}],"candidate":{candidate},"why":{why},"hold":{:.3},"cooldown_ms":{:.0},"skipped":{skipped}}}"#,
            list.join(","),
            progress.hold,
            progress.cooldown_ms
        )
    }
}
