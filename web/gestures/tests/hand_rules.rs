//! The hand rules at known poses, their invariances, and malformed input.

mod common;

use common::{FIST, OPEN, POINT, THUMB, hand, hand_3d, place};
use pawlink_gestures::config::HandConfig;
use pawlink_gestures::fingers::features;
use pawlink_gestures::input::{InputError, parse_line};
use pawlink_gestures::{FrameError, Gesture, Hand};

fn classify(h: &Hand) -> Option<Gesture> {
    h.classify(&HandConfig::default())
}

#[test]
fn each_pose_is_its_gesture() {
    assert_eq!(classify(&hand(OPEN, 0.0)), Some(Gesture::OpenPalm));
    assert_eq!(classify(&hand(FIST, 0.0)), Some(Gesture::Fist));
    assert_eq!(classify(&hand(POINT, 0.0)), Some(Gesture::PointingUp));
    // A thumb-up hand: the fist turned on its side so that the extended thumb points up.
    assert_eq!(classify(&hand(THUMB, -38.0)), Some(Gesture::ThumbUp));
    assert_eq!(classify(&hand(THUMB, 180.0 - 38.0)), Some(Gesture::ThumbDown));
}

#[test]
fn position_size_mirroring_and_a_small_roll_change_nothing() {
    for (pose, gesture, roll) in [
        (OPEN, Gesture::OpenPalm, 0.0),
        (FIST, Gesture::Fist, 0.0),
        (POINT, Gesture::PointingUp, 0.0),
        (THUMB, Gesture::ThumbUp, -38.0),
    ] {
        let pts = hand_3d(pose);
        for scale in [0.05, 0.12, 0.3] {
            for mirror in [false, true] {
                for at in [(0.2, 0.3), (0.5, 0.6), (0.8, 0.7)] {
                    for extra in [-10.0, 0.0, 10.0] {
                        let roll = if mirror { -roll + extra } else { roll + extra };
                        let h = Hand::new(place(&pts, roll, scale, mirror, at)).unwrap();
                        assert_eq!(
                            classify(&h),
                            Some(gesture),
                            "{gesture:?} at scale {scale}, mirror {mirror}, {at:?}, roll {roll}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn pointing_sideways_or_down_is_not_pointing_up() {
    assert_eq!(classify(&hand(POINT, 70.0)), None);
    assert_eq!(classify(&hand(POINT, -90.0)), None);
    assert_eq!(classify(&hand(POINT, 180.0)), None);
}

#[test]
fn an_unknown_aspect_ratio_is_tolerated() {
    // MediaPipe divides x by the width: a 16:9 frame read as square squeezes x by 9/16.
    for (pose, gesture) in [(OPEN, Gesture::OpenPalm), (FIST, Gesture::Fist), (POINT, Gesture::PointingUp)] {
        let squeezed: Vec<_> = place(&hand_3d(pose), 0.0, 0.12, false, (0.5, 0.6))
            .into_iter()
            .map(|p| pawlink_gestures::P { x: p.x * 0.75, y: p.y })
            .collect();
        assert_eq!(classify(&Hand::new(squeezed).unwrap()), Some(gesture), "{gesture:?}");
    }
}

#[test]
fn thresholds_decide_at_their_values() {
    let h = hand(POINT, 0.0);
    let strict = HandConfig { pointing_cone_deg: 1.0, ..HandConfig::default() };
    let tilted = hand(POINT, 20.0);
    assert_eq!(classify(&tilted), Some(Gesture::PointingUp), "20° is inside the default 45° cone");
    assert_eq!(tilted.classify(&strict), None, "but outside a 1° cone");
    let never_extended = HandConfig { extended_above: 1e9, ..HandConfig::default() };
    assert_eq!(h.classify(&never_extended), None);
    let spread_demand = HandConfig { open_spread: 10.0, ..HandConfig::default() };
    assert_eq!(hand(OPEN, 0.0).classify(&spread_demand), None, "fingertips must be apart");
    let thumb_demand = HandConfig { open_thumb_clear: 10.0, ..HandConfig::default() };
    assert_eq!(hand(OPEN, 0.0).classify(&thumb_demand), None, "the thumb must be clear of the palm");
    let narrow_thumb = HandConfig { thumb_cone_deg: 20.0, ..HandConfig::default() };
    let tilted_thumb = hand(THUMB, -38.0 + 30.0);
    assert_eq!(classify(&tilted_thumb), Some(Gesture::ThumbUp), "30° is inside the default 50° cone");
    assert_eq!(tilted_thumb.classify(&narrow_thumb), None, "but outside a 20° cone");
    let no_thumb_near = HandConfig { pointing_thumb_near: 0.0, ..HandConfig::default() };
    assert_eq!(h.classify(&no_thumb_near), None, "a pointer's thumb lies near the fingers");
    let ring_allowed = HandConfig { open_thumb_index_apart: 10.0, ..HandConfig::default() };
    assert_eq!(hand(OPEN, 0.0).classify(&ring_allowed), None, "an open palm's thumb and index tips are apart");
    let thumb_off_fingers = HandConfig { fist_thumb_over: 0.0, ..HandConfig::default() };
    assert_eq!(hand(FIST, 0.0).classify(&thumb_off_fingers), None, "a fist's thumb lies over the fingers");
    // A fist's tucked thumb does not stand out beyond the fingers, so no threshold of straightness
    // makes it a thumb; with no demand on how far it stands out, any straight thumb counts.
    let any_straight = HandConfig { thumb_beyond: -10.0, thumb_straight: 0.0, ..HandConfig::default() };
    assert_eq!(classify(&hand(FIST, 0.0)), Some(Gesture::Fist));
    assert_ne!(hand(FIST, 0.0).classify(&any_straight), Some(Gesture::Fist), "the thumb then counts as extended");
    // A ring of thumb and index (a pinch, an OK) is never a fist or a pointer: with a ring
    // "touch" as wide as the hand and no reach asked of the index tip, every fist and pointer
    // has one.
    let everything_a_ring = HandConfig { ring_touch: 10.0, ring_reach: 0.0, ..HandConfig::default() };
    assert_eq!(hand(FIST, 0.0).classify(&everything_a_ring), None, "a fist makes no ring");
    assert_eq!(h.classify(&everything_a_ring), None, "a pointer makes no ring");
    let ring_far_out = HandConfig { ring_touch: 10.0, ring_reach: 10.0, ..HandConfig::default() };
    assert_eq!(hand(FIST, 0.0).classify(&ring_far_out), Some(Gesture::Fist), "a ring's index tip stands out");
    // A thumb raised above everything else counts as extended even where neither the network
    // nor the straightness rule says so.
    let only_on_top = HandConfig { extended_above: 1e9, thumb_straight: 10.0, ..HandConfig::default() };
    assert_eq!(hand(THUMB, -38.0).classify(&only_on_top), Some(Gesture::ThumbUp), "its tip stands on top");
    let not_even_on_top = HandConfig { thumb_on_top: 10.0, ..only_on_top };
    assert_ne!(hand(THUMB, -38.0).classify(&not_even_on_top), Some(Gesture::ThumbUp), "nothing reads the thumb");
    let never_flexed = HandConfig { flexed_below: -1e9, ..HandConfig::default() };
    assert_eq!(hand(FIST, 0.0).classify(&never_flexed), None, "a fist needs flexed fingers");
}

#[test]
fn finger_scores_say_which_fingers_are_extended() {
    // Index, middle, ring, little, thumb.
    let open = hand(OPEN, 0.0).extension();
    assert!(open.iter().all(|&s| s > 0.0), "open hand: {open:?}");
    let fist = hand(FIST, 0.0).extension();
    assert!(fist.iter().all(|&s| s < 0.0), "fist: {fist:?}");
    let point = hand(POINT, 0.0).extension();
    assert!(point[0] > 0.0 && point[1..4].iter().all(|&s| s < 0.0), "pointer: {point:?}");
    let thumb = hand(THUMB, -38.0).extension();
    assert!(thumb[..4].iter().all(|&s| s < 0.0) && thumb[4] > 0.0, "thumb up: {thumb:?}");
}

#[test]
fn finger_features_ignore_position_size_rotation_and_mirroring() {
    let pts = hand_3d(POINT);
    let reference = features(&Hand::new(place(&pts, 0.0, 0.12, false, (0.5, 0.5))).unwrap());
    for (roll, scale, mirror, at) in [(37.0, 0.3, false, (0.2, 0.7)), (-120.0, 0.05, true, (0.8, 0.3))] {
        let moved = features(&Hand::new(place(&pts, roll, scale, mirror, at)).unwrap());
        for (a, b) in reference.iter().zip(&moved) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b} at roll {roll}, scale {scale}, mirror {mirror}");
        }
    }
}

#[test]
fn malformed_frames_are_refused_with_a_reason_never_a_panic() {
    assert!(matches!(Hand::new(vec![]), Err(FrameError::WrongCount { got: 0, .. })));
    assert!(matches!(Hand::new(vec![pawlink_gestures::P::default(); 21]), Err(FrameError::Degenerate)));
    let point = "[0.5,0.5,0.0]";
    let line = |hand: String| format!(r#"{{"t_ms":5,"hand":{hand}}}"#);
    let twenty = format!("[{}]", vec![point; 20].join(","));
    assert!(matches!(
        parse_line(&line(twenty)),
        Err(InputError::Landmarks("hand", FrameError::WrongCount { got: 20, .. }))
    ));
    let with_text = format!("[{},[\"NaN\",0.5]]", vec![point; 20].join(","));
    assert!(matches!(parse_line(&line(with_text)), Err(InputError::Landmarks("hand", FrameError::NotFinite(20)))));
    let two_hands = format!("[[{p}],[{p}]]", p = vec![point; 21].join(","));
    assert!(matches!(parse_line(&line(two_hands)), Err(InputError::Shape(_))));
    assert!(matches!(parse_line("{nope"), Err(InputError::NotJson(_))));
    assert!(matches!(parse_line(r#"{"hand":null}"#), Err(InputError::NoTime)));
    let none = parse_line(r#"{"t_ms":1,"hand":[]}"#).unwrap();
    assert!(none.hand.is_none(), "no hand is not an error");
    let with_z_or_not = format!("[{}]", vec!["[0.5,0.5]"; 21].join(","));
    assert!(matches!(parse_line(&line(with_z_or_not)), Err(InputError::Landmarks("hand", FrameError::Degenerate))));
}

#[test]
fn a_thumb_laid_along_an_upright_fist_is_no_thumb_up() {
    // An upright fist, palm to the camera, its thumb raised straight beside the curled index:
    // the thumb runs across the knuckle line, not along it as a thumb up's does.
    let mut pts = hand_3d(FIST);
    let cmc = pts[1];
    for (k, reach) in [0.4, 0.72, 0.98].into_iter().enumerate() {
        pts[2 + k] = [cmc[0], cmc[1] - reach, 0.0];
    }
    let beside = Hand::new(place(&pts, 0.0, 0.12, false, (0.5, 0.6))).unwrap();
    assert_ne!(classify(&beside), Some(Gesture::ThumbUp), "a thumb across the knuckle line");
    let any_angle = HandConfig { thumb_knuckles_deg: 89.0, ..HandConfig::default() };
    assert_eq!(beside.classify(&any_angle), Some(Gesture::ThumbUp), "the knuckle rule is what says no");
    let strict = HandConfig { thumb_knuckles_deg: 20.0, ..HandConfig::default() };
    assert_eq!(classify(&hand(THUMB, -38.0)), Some(Gesture::ThumbUp), "a thumb up is 43° off the knuckle line");
    assert_ne!(hand(THUMB, -38.0).classify(&strict), Some(Gesture::ThumbUp), "outside a 20° demand");
}

#[test]
fn a_thumb_up_needs_its_little_finger_curled() {
    // A "call me" holds the little finger out; a thumb up curls it near its knuckle.
    assert_eq!(classify(&hand(THUMB, -38.0)), Some(Gesture::ThumbUp));
    let no_reach = HandConfig { thumb_little_reach: 0.0, ..HandConfig::default() };
    assert_eq!(hand(THUMB, -38.0).classify(&no_reach), None, "the rule is what decides");
    assert_eq!(hand(THUMB, 180.0 - 38.0).classify(&no_reach), None, "for a thumb down too");
}
