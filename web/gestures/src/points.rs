//! Landmarks as points in a square image frame, and their validation.

/// A 2-D point; x right, y down, in units of the image height (so that x and y share a scale).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct P {
    /// Right.
    pub x: f64,
    /// Down.
    pub y: f64,
}

impl P {
    /// Distance to another point (a plain square root: landmarks never come near the range
    /// where `hypot`'s care about overflow matters, and it is several times faster).
    pub fn dist(self, o: P) -> f64 {
        self.to(o).norm()
    }

    /// Vector from `self` to `o`.
    pub fn to(self, o: P) -> P {
        P { x: o.x - self.x, y: o.y - self.y }
    }

    /// Dot product of two vectors.
    pub fn dot(self, o: P) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// Length of a vector.
    pub fn norm(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }
}

/// Why a frame's landmarks cannot be used; the frame is skipped and counted.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameError {
    /// Not the expected number of points.
    WrongCount {
        /// What was expected.
        expected: &'static str,
        /// What came.
        got: usize,
    },
    /// A coordinate is missing, not a number or infinite.
    NotFinite(usize),
    /// The points collapse (zero size): no hand or face can be measured.
    Degenerate,
}

impl std::fmt::Display for FrameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FrameError::WrongCount { expected, got } => write!(f, "expected {expected} points, got {got}"),
            FrameError::NotFinite(i) => write!(f, "point {i} is not a finite number"),
            FrameError::Degenerate => f.write_str("the points have no extent"),
        }
    }
}

impl std::error::Error for FrameError {}

/// Turn normalised MediaPipe coordinates (x over the width, y over the height; z, if present,
/// ignored) into [`P`]s. `aspect` is width / height when known; 1 otherwise.
pub fn to_points(raw: &[Vec<f64>], aspect: f64) -> Result<Vec<P>, FrameError> {
    raw.iter()
        .enumerate()
        .map(|(i, p)| match p.as_slice() {
            [x, y, ..] if x.is_finite() && y.is_finite() => Ok(P { x: x * aspect, y: *y }),
            _ => Err(FrameError::NotFinite(i)),
        })
        .collect()
}
