//! G4's rests judged as touchdowns: in each rest segment (a run of states of the rest policy)
//! the paw must be set down and take load — more than [`TOUCHDOWN_FORCE`] for at least
//! [`TOUCHDOWN_TIME`] at a stretch — not hover above the floor.

/// A resting paw carries more than this, N.
pub const TOUCHDOWN_FORCE: f64 = 10.0;
/// For at least this long at a stretch, s.
pub const TOUCHDOWN_TIME: f64 = 0.3;

/// The rest segments of one episode, fed state by state.
#[derive(Debug, Clone, Copy, Default)]
pub struct RestSegments {
    open: Option<Segment>,
    /// Rest segments judged: begun after the lift-success grace and ended by the next lift.
    pub segments: usize,
    /// Of those, segments with a touchdown.
    pub touchdowns: usize,
}

#[derive(Debug, Clone, Copy)]
struct Segment {
    counted: bool,
    loaded_since: Option<f64>,
    touched: bool,
}

impl RestSegments {
    /// One state at robot time `t`: whether the rest policy ran it, whether it is past the
    /// grace after the command (a segment begun before the grace is not judged), and the force
    /// on the paw, N.
    pub fn state(&mut self, resting: bool, past_grace: bool, t: f64, paw_force: f64) {
        if !resting {
            if let Some(segment) = self.open.take()
                && segment.counted
            {
                self.segments += 1;
                self.touchdowns += usize::from(segment.touched);
            }
            return;
        }
        let segment = self.open.get_or_insert(Segment { counted: past_grace, loaded_since: None, touched: false });
        if paw_force > TOUCHDOWN_FORCE {
            let since = *segment.loaded_since.get_or_insert(t);
            segment.touched |= t - since >= TOUCHDOWN_TIME - 1e-9;
        } else {
            segment.loaded_since = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rest of `seconds` sampled every 20 ms with the paw carrying `force(t)`, then a lift.
    fn rest(segments: &mut RestSegments, start: f64, seconds: f64, force: impl Fn(f64) -> f64) {
        let states = (seconds / 0.02).round() as usize;
        for k in 0..states {
            let t = start + 0.02 * k as f64;
            segments.state(true, true, t, force(t - start));
        }
        segments.state(false, true, start + seconds, 0.0);
    }

    #[test]
    fn a_rest_counts_as_a_touchdown_only_with_load_held_long_enough() {
        let mut s = RestSegments::default();
        rest(&mut s, 2.0, 0.75, |t| if t > 0.3 { 25.0 } else { 0.0 }); // 0.44 s loaded
        rest(&mut s, 4.0, 0.75, |_| 3.0); // hovering
        rest(&mut s, 6.0, 0.75, |t| if (0.2..0.4).contains(&t) || t > 0.55 { 25.0 } else { 0.0 }); // two short loads
        assert_eq!((s.segments, s.touchdowns), (3, 1));
    }

    #[test]
    fn a_rest_begun_before_the_grace_or_left_open_is_not_judged() {
        let mut s = RestSegments::default();
        s.state(true, false, 1.0, 0.0);
        s.state(true, true, 1.6, 0.0);
        s.state(false, true, 1.8, 0.0);
        s.state(true, true, 3.0, 30.0); // cut by the end of the episode
        assert_eq!((s.segments, s.touchdowns), (0, 0));
    }
}
