//! pawlink's gesture recognition, after the landmark detector: the paper's seven gestures
//! (open palm, fist, thumb up, thumb down, pointing up; nod, shake) from MediaPipe hand and face
//! landmarks, and the temporal layer that turns them into commands. Pure Rust without browser
//! dependencies, built natively (tests, `pawlink-classify`) and for wasm32 (the page).

pub mod config;
mod finger_model;
pub mod fingers;
pub mod gesture;
pub mod hand;
pub mod head;
#[cfg(not(target_arch = "wasm32"))]
pub mod head_sim;
pub mod input;
mod jitter;
pub mod points;
#[cfg(not(target_arch = "wasm32"))]
pub mod rng;
pub mod temporal;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use config::GestureConfig;
pub use gesture::Gesture;
pub use hand::Hand;
pub use head::{Face, HeadDetector};
pub use points::{FrameError, P};
pub use temporal::{Emission, Frame, Recognizer};
