//! The temporal layer: hold, emission on change, cooldown, smoothing; head gestures from
//! rotating a 3-D head; hand and head channels independent.

mod common;

use common::{FIST, OPEN, POINT, face, hand};
use pawlink_gestures::temporal::Frame;
use pawlink_gestures::{Emission, Gesture, GestureConfig, Recognizer};

const FRAME_MS: f64 = 33.3;

/// Run `frames` frames made by `make(t_ms)` and collect what was emitted.
fn run(recognizer: &mut Recognizer, from_ms: f64, frames: usize, make: impl Fn(f64) -> Frame) -> Vec<Emission> {
    (0..frames).flat_map(|k| recognizer.push(&make(from_ms + k as f64 * FRAME_MS))).collect()
}

fn with_hand(pose: common::Pose) -> impl Fn(f64) -> Frame {
    move |t_ms| Frame { t_ms, hand: Some(hand(pose, 0.0)), face: None }
}

#[test]
fn a_gesture_counts_after_the_hold_time_once_until_it_changes() {
    let mut r = Recognizer::new(GestureConfig::default());
    let first = run(&mut r, 0.0, 8, with_hand(OPEN));
    assert!(first.is_empty(), "under the 300 ms hold: {first:?}");
    let held = run(&mut r, 8.0 * FRAME_MS, 60, with_hand(OPEN));
    assert_eq!(held.len(), 1, "one command for a held gesture: {held:?}");
    assert_eq!(held[0].command, "MOVE_FWD");
    assert!(held[0].t_ms >= 300.0);
    let switched = run(&mut r, 68.0 * FRAME_MS, 30, with_hand(POINT));
    assert_eq!(switched.iter().map(|e| e.gesture).collect::<Vec<_>>(), vec![Gesture::PointingUp]);
}

#[test]
fn the_cooldown_swallows_a_quick_second_command() {
    let config = GestureConfig::default();
    let mut r = Recognizer::new(config);
    let mut out = run(&mut r, 0.0, 12, with_hand(OPEN));
    // A fist right after: its hold ends within the 1 s cooldown, so it waits.
    out.extend(run(&mut r, 12.0 * FRAME_MS, 12, with_hand(FIST)));
    assert_eq!(out.iter().map(|e| e.gesture).collect::<Vec<_>>(), vec![Gesture::OpenPalm]);
    out.extend(run(&mut r, 24.0 * FRAME_MS, 30, with_hand(FIST)));
    let gestures: Vec<_> = out.iter().map(|e| e.gesture).collect();
    assert_eq!(gestures, vec![Gesture::OpenPalm, Gesture::Fist], "after the cooldown the fist counts");
    assert!(out[1].t_ms - out[0].t_ms >= 1000.0);
}

#[test]
fn showing_the_hand_again_renews_the_command() {
    let mut r = Recognizer::new(GestureConfig::default());
    let mut out = run(&mut r, 0.0, 40, with_hand(OPEN));
    out.extend(run(&mut r, 40.0 * FRAME_MS, 20, |t_ms| Frame { t_ms, ..Frame::default() }));
    out.extend(run(&mut r, 60.0 * FRAME_MS, 40, with_hand(OPEN)));
    assert_eq!(out.len(), 2, "a walk can be renewed by showing the palm again: {out:?}");
}

#[test]
fn a_single_glitched_frame_does_not_break_a_hold() {
    let mut r = Recognizer::new(GestureConfig::default());
    let out = run(&mut r, 0.0, 20, |t_ms| {
        let glitch = (t_ms / FRAME_MS).round() as i64 == 5;
        Frame { t_ms, hand: Some(hand(if glitch { FIST } else { OPEN }, 0.0)), face: None }
    });
    assert_eq!(out.iter().map(|e| e.gesture).collect::<Vec<_>>(), vec![Gesture::OpenPalm], "smoothing absorbs it");
}

/// A head's pose over time: t (s) → (pitch °, yaw °, roll °, image shift x, y).
type HeadPath = dyn Fn(f64) -> (f64, f64, f64, f64, f64);

/// How long a face is held still before it moves, s: the head rules measure its landmark jitter
/// for their first second and count nothing meanwhile.
const FACE_IN_VIEW_S: f64 = 1.2;

/// A head held still for [`FACE_IN_VIEW_S`], then moving by `pose(t_s)` = (pitch, yaw, roll,
/// shift x, shift y) for `seconds`.
fn head_motion(seconds: f64, pose: impl Fn(f64) -> (f64, f64, f64, f64, f64)) -> Vec<Gesture> {
    let mut r = Recognizer::new(GestureConfig::default());
    let frames = ((seconds + FACE_IN_VIEW_S) * 1000.0 / FRAME_MS) as usize;
    run(&mut r, 0.0, frames, |t_ms| {
        let (p, y, roll, sx, sy) = pose((t_ms / 1000.0 - FACE_IN_VIEW_S).max(0.0));
        Frame { t_ms, hand: None, face: Some(face(p, y, roll, (sx, sy))) }
    })
    .into_iter()
    .map(|e| e.gesture)
    .collect()
}

fn sine(t: f64, hz: f64, amplitude: f64) -> f64 {
    amplitude * (2.0 * std::f64::consts::PI * hz * t).sin()
}

#[test]
fn nods_and_shakes_at_one_to_two_and_a_half_hertz_and_ten_to_thirty_degrees() {
    for hz in [1.0, 1.5, 2.5] {
        for degrees in [10.0, 20.0, 30.0] {
            let nod = head_motion(2.0, |t| (sine(t, hz, degrees / 2.0), 0.0, 0.0, 0.0, 0.0));
            assert_eq!(nod.first(), Some(&Gesture::Nod), "nod {hz} Hz {degrees}°: {nod:?}");
            let shake = head_motion(2.0, |t| (0.0, sine(t, hz, degrees / 2.0), 0.0, 0.0, 0.0));
            assert_eq!(shake.first(), Some(&Gesture::Shake), "shake {hz} Hz {degrees}°: {shake:?}");
            assert!(!shake.contains(&Gesture::Nod) && !nod.contains(&Gesture::Shake));
        }
    }
}

#[test]
fn looking_aside_or_down_leaning_and_drifting_are_not_gestures() {
    let smooth = |t: f64, start: f64, len: f64| ((t - start) / len).clamp(0.0, 1.0);
    let cases: [(&str, Box<HeadPath>); 5] = [
        (
            "look aside and back",
            Box::new(move |t| (0.0, 30.0 * (smooth(t, 0.2, 0.4) - smooth(t, 1.5, 0.4)), 0.0, 0.0, 0.0)),
        ),
        (
            "look down and back",
            Box::new(move |t| (25.0 * (smooth(t, 0.2, 0.4) - smooth(t, 1.5, 0.4)), 0.0, 0.0, 0.0, 0.0)),
        ),
        ("look aside and stay", Box::new(move |t| (0.0, 35.0 * smooth(t, 0.3, 0.5), 0.0, 0.0, 0.0))),
        ("lean", Box::new(move |t| (0.0, 0.0, 20.0 * sine(t, 0.5, 1.0), 0.0, 0.0))),
        ("drift", Box::new(move |t| (0.0, 0.0, 0.0, sine(t, 1.0, 0.15), sine(t, 1.5, 0.1)))),
    ];
    for (name, pose) in cases {
        let out = head_motion(3.0, pose);
        assert!(out.is_empty(), "{name}: {out:?}");
    }
}

#[test]
fn a_nod_while_a_hand_is_visible_is_still_a_nod() {
    let mut r = Recognizer::new(GestureConfig::default());
    let out = run(&mut r, 0.0, 100, |t_ms| Frame {
        t_ms,
        hand: Some(hand(FIST, 0.0)),
        face: Some(face(sine((t_ms / 1000.0 - FACE_IN_VIEW_S).max(0.0), 1.5, 8.0), 0.0, 0.0, (0.0, 0.0))),
    });
    let gestures: Vec<_> = out.iter().map(|e| e.gesture).collect();
    assert!(gestures.contains(&Gesture::Nod) && gestures.contains(&Gesture::Fist), "{gestures:?}");
}

#[test]
fn reversals_count_at_their_amplitude() {
    use pawlink_gestures::head::Reversals;
    let swing = |amplitude_seen: f64| {
        let mut r = Reversals::default();
        // Down and up twice with a peak-to-peak of `amplitude_seen`, against a 0.05 threshold.
        for (i, v) in [0.0, -1.0, 0.0, -1.0, 0.0].iter().enumerate() {
            let t = 100.0 * i as f64;
            if r.push(t, v * amplitude_seen, 0.05, 0.6).is_some() {
                r.count(t, 700.0);
            }
        }
        r.within(400.0, 1500.0)
    };
    assert_eq!(swing(0.049), 0, "below the amplitude nothing counts");
    assert_eq!(swing(0.051), 3, "above it: the first swing sets the direction, then three turns");
}

#[test]
fn slow_swings_are_not_a_run() {
    use pawlink_gestures::head::Reversals;
    let run_with_gap = |gap_ms: f64| {
        let mut r = Reversals::default();
        for (i, v) in [0.0, -0.2, 0.0, -0.2].iter().enumerate() {
            let t = gap_ms * i as f64;
            if r.push(t, *v, 0.05, 0.6).is_some() {
                r.count(t, 700.0);
            }
        }
        r.within(3.0 * gap_ms, 10_000.0)
    };
    assert_eq!(run_with_gap(650.0), 2, "brisk swings make a run");
    assert_eq!(run_with_gap(750.0), 1, "each slow swing starts the run again");
}

#[test]
fn a_turn_held_at_the_side_only_flickers() {
    use pawlink_gestures::head::Reversals;
    // A turn of 1.0 against a 0.05 amplitude, then dips of `dip` at the far end.
    let turns = |dip: f64| {
        let mut r = Reversals::default();
        for (i, v) in [0.0, 1.0, 1.0 - dip, 1.0, 1.0 - dip].iter().enumerate() {
            let t = 100.0 * i as f64;
            if r.push(t, *v, 0.05, 0.6).is_some() {
                r.count(t, 700.0);
            }
        }
        r.within(400.0, 1500.0)
    };
    assert_eq!(turns(0.5), 0, "dips of half the turn are flicker at the side");
    assert_eq!(turns(0.7), 3, "coming back by most of the turn is a reversal each time");
}

#[test]
fn one_frame_glitches_of_the_face_are_smoothed_away() {
    let glitches = |config: GestureConfig| {
        let mut r = Recognizer::new(config);
        run(&mut r, 0.0, 100, |t_ms| {
            let glitch = matches!((t_ms / FRAME_MS).round() as i64, 60 | 62);
            Frame { t_ms, hand: None, face: Some(face(if glitch { 12.0 } else { 0.0 }, 0.0, 0.0, (0.0, 0.0))) }
        })
    };
    let mut raw = GestureConfig::default();
    raw.head.smoothing_ms = 0.0;
    assert!(!glitches(raw).is_empty(), "unsmoothed, two jumps read as a nod");
    let out = glitches(GestureConfig::default());
    assert!(out.is_empty(), "smoothed, they are not: {out:?}");
}

#[test]
fn a_look_down_that_jolts_the_face_sideways_is_not_a_shake() {
    // Looking down and back up, with the face points jumping sideways for two frames at each
    // move, as FaceDetector's ear points do: the pitch moves more than the yaw in those swings.
    let ramp = |t: f64, start: f64| ((t - start) / 0.3).clamp(0.0, 1.0);
    let out = head_motion(3.0, move |t| {
        let frame = (t * 1000.0 / FRAME_MS).round() as i64;
        let jolt = if matches!(frame, 12 | 13 | 42 | 43) { -6.0 } else { 0.0 };
        (35.0 * (ramp(t, 0.3) - ramp(t, 1.3)), jolt, 0.0, 0.0, 0.0)
    });
    assert!(!out.contains(&Gesture::Shake), "{out:?}");
}

#[test]
fn a_small_wobble_while_the_face_sweeps_across_the_frame_is_not_a_nod() {
    // The same small pitch wobble (±6° at 2 Hz, like a detector's jitter on a moving face), once
    // on a face that stays put and once on one sweeping across the frame.
    let wobble = move |t: f64| sine(t, 2.0, 6.0);
    let still = head_motion(2.0, move |t| (wobble(t), 0.0, 0.0, 0.0, 0.0));
    assert!(still.contains(&Gesture::Nod), "on a still face it is a (small) nod: {still:?}");
    let sweeping = head_motion(2.0, move |t| (wobble(t), 0.0, 0.0, 0.6 * t - 0.6, 0.0));
    assert!(!sweeping.contains(&Gesture::Nod), "on a face sweeping across the frame it is not: {sweeping:?}");
}
