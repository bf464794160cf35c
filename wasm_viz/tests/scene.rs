//! The frame's draw list for known states: overlays switch, the balance colour follows the
//! centre of pressure, the foot target is placed in the body frame, the camera projects.

use glam::{Quat, Vec3};
use pawlink_viz::camera::OrbitCamera;
use pawlink_viz::model::RobotModel;
use pawlink_viz::sample::Sample;
use pawlink_viz::scene::{Overlays, Scene, UNIT_CONE, UNIT_SPHERE};

fn standing(force: [f32; 4]) -> Sample {
    let mut q = [0.0; 12];
    for leg in 0..4 {
        q[leg * 3 + 1] = 0.9;
        q[leg * 3 + 2] = -1.8;
    }
    Sample {
        t: 1.0,
        base_pos: Vec3::new(0.0, 0.0, 0.3),
        base_rot: Quat::IDENTITY,
        q,
        foot_force: force,
        gesture: None,
        foot_target: None,
        mode: "standing".into(),
    }
}

fn scene() -> Scene {
    Scene::new(RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap())
}

#[test]
fn each_loaded_foot_gets_an_arrow_and_overlays_switch_off() {
    let scene = scene();
    let all = scene.draw(&standing([30.0; 4]), &Overlays::default(), false);
    assert_eq!(all.solids.iter().filter(|s| s.mesh == UNIT_CONE).count(), 4, "four arrow heads");
    let mut none = Overlays::default();
    for name in ["forces", "support", "cop", "target", "limits", "grid"] {
        none.set(name, false).unwrap();
    }
    assert!(none.set("sparkles", true).is_err());
    let bare = scene.draw(&standing([30.0; 4]), &none, false);
    assert_eq!(bare.solids.iter().filter(|s| s.mesh == UNIT_CONE).count(), 0);
    assert!(bare.lines.is_empty());
    assert!(bare.solids.len() < all.solids.len());
}

#[test]
fn the_support_polygon_is_green_when_balanced_and_red_when_the_cop_leaves_it() {
    let scene = scene();
    let polygon_colour =
        |s: &Sample| scene.draw(s, &Overlays { grid: false, ..Overlays::default() }, false).lines[0].colour;
    let balanced = polygon_colour(&standing([30.0; 4]));
    assert!(balanced[1] > 0.5 && balanced[0] < 0.3, "{balanced:?}");
    // Two diagonal feet: a line, no area: the CoP cannot be inside.
    let unbalanced = polygon_colour(&standing([60.0, 0.0, 0.0, 60.0]));
    assert!(unbalanced[0] > 0.8 && unbalanced[1] < 0.3, "{unbalanced:?}");
}

#[test]
fn the_foot_target_is_placed_in_the_body_frame() {
    let scene = scene();
    let mut s = standing([30.0; 4]);
    s.base_rot = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    s.foot_target = Some((1, Vec3::new(0.35, 0.13, -0.1)));
    let list = scene.draw(&s, &Overlays::default(), false);
    // Turned 90° left: body x is world y, body y is world −x.
    let expected = Vec3::new(-0.13, 0.35, 0.2);
    let found = list
        .solids
        .iter()
        .filter(|i| i.mesh == UNIT_SPHERE)
        .any(|i| i.transform.w_axis.truncate().distance(expected) < 1e-5);
    assert!(found, "no target marker at {expected}");
}

#[test]
fn a_gestures_paw_is_marked_on_the_ground_below_it() {
    let scene = scene();
    let mut s = standing([30.0, 2.0, 30.0, 30.0]);
    let plain = scene.draw(&s, &Overlays { grid: false, ..Overlays::default() }, false).lines.len();
    s.gesture = Some(("G1".into(), "active".into()));
    let marked = scene.draw(&s, &Overlays { grid: false, ..Overlays::default() }, false);
    // One height line and a ring of 24 segments, in the marker's colour, under the FL foot.
    let magenta: Vec<_> = marked.lines.iter().filter(|v| v.colour == [0.85, 0.2, 0.75, 1.0]).collect();
    assert_eq!(marked.lines.len() - plain, 2 * 25);
    let fl = scene.feet(&s)[1].unwrap();
    assert!(magenta.iter().any(|v| v.pos.distance(fl) < 1e-6), "the height line ends at the paw");
    assert!(magenta.iter().all(|v| (v.pos.truncate() - fl.truncate()).length() < 0.051));
}

#[test]
fn legs_resting_on_their_stops_are_no_warning_while_lying() {
    let scene = scene();
    let mut s = standing([30.0; 4]);
    s.q[2] = -2.9; // FR calf past its stop (−2.818)
    let red = [0.9, 0.12, 0.1, 1.0];
    assert!(scene.draw(&s, &Overlays::default(), false).solids.iter().any(|i| i.colour == red));
    s.mode = "lying".into();
    assert!(!scene.draw(&s, &Overlays::default(), false).solids.iter().any(|i| i.colour == red));
}

#[test]
fn a_stale_robot_is_drawn_grey() {
    let scene = scene();
    let live = scene.draw(&standing([30.0; 4]), &Overlays::default(), false);
    let stale = scene.draw(&standing([30.0; 4]), &Overlays::default(), true);
    let head = [0.85, 0.55, 0.15, 1.0];
    assert!(live.solids.iter().any(|s| s.colour == head));
    assert!(
        stale
            .solids
            .iter()
            .take(scene.model.links.iter().map(|l| l.visuals.len()).sum())
            .all(|s| s.colour[0] == s.colour[1])
    );
}

#[test]
fn the_camera_puts_its_target_in_the_middle_and_follows_the_robot() {
    let mut camera = OrbitCamera::default();
    let centre = camera.project(camera.target, 1280.0, 720.0).unwrap();
    assert!((centre.x - 640.0).abs() < 0.01 && (centre.y - 360.0).abs() < 0.01);
    // Higher points are higher on the screen.
    let above = camera.project(camera.target + Vec3::Z * 0.1, 1280.0, 720.0).unwrap();
    assert!(above.y < centre.y);
    camera.track(Vec3::new(2.0, 1.0, 0.3));
    assert_eq!((camera.target.x, camera.target.y), (2.0, 1.0));
    camera.pan(10.0, 0.0, 720.0);
    assert!(!camera.follow, "panning ends follow mode");
    camera.zoom(1e9);
    assert!(camera.distance <= 12.0);
    assert!(
        camera.project(camera.eye() - (camera.target - camera.eye()), 1280.0, 720.0).is_none(),
        "behind the camera"
    );
}
