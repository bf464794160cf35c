//! The balance overlays' quantities: support polygon, centre of pressure, margins, joint limits.

use glam::{Vec2, Vec3};
use pawlink_viz::balance::{
    FootLoad, LimitLevel, centre_of_pressure, convex_hull, inside_margin, limit_warnings, support_polygon,
};
use pawlink_viz::model::RobotModel;

fn foot(x: f32, y: f32, force: f32) -> FootLoad {
    FootLoad { ground: Vec3::new(x, y, 0.0), force }
}

#[test]
fn the_hull_drops_inner_and_collinear_points_and_runs_counter_clockwise() {
    let points = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.5, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(0.5, 0.5),
    ];
    let hull = convex_hull(&points);
    assert_eq!(hull.len(), 4, "{hull:?}");
    let area: f32 = (0..hull.len()).map(|i| hull[i].perp_dot(hull[(i + 1) % hull.len()])).sum::<f32>() / 2.0;
    assert!((area - 1.0).abs() < 1e-6, "counter-clockwise area {area}");
}

#[test]
fn three_legs_carry_a_triangle_and_the_cop_sits_inside_it() {
    // Paw lift: FL in the air (2 N), the other three loaded.
    let feet = [foot(0.19, -0.13, 40.0), foot(0.19, 0.13, 2.0), foot(-0.19, -0.13, 45.0), foot(-0.19, 0.13, 35.0)];
    let polygon = support_polygon(&feet);
    assert_eq!(polygon.len(), 3);
    let cop = centre_of_pressure(&feet).unwrap();
    let expected =
        (Vec2::new(0.19, -0.13) * 40.0 + Vec2::new(-0.19, -0.13) * 45.0 + Vec2::new(-0.19, 0.13) * 35.0) / 120.0;
    assert!(cop.distance(expected) < 1e-6);
    assert!(inside_margin(&polygon, cop).unwrap() > 0.0);
    // A point beyond the lifted corner is outside.
    assert!(inside_margin(&polygon, Vec2::new(0.19, 0.13)).unwrap() < 0.0);
}

#[test]
fn in_the_air_there_is_no_polygon_and_no_cop() {
    let feet = [foot(0.0, 0.0, 1.0); 4];
    assert!(support_polygon(&feet).is_empty());
    assert_eq!(centre_of_pressure(&feet), None);
    assert_eq!(inside_margin(&[Vec2::ZERO, Vec2::X], Vec2::ZERO), None);
}

#[test]
fn joints_near_or_past_their_limits_are_flagged() {
    let model = RobotModel::from_urdf(pawlink_viz::BUILT_IN_URDF).unwrap();
    let mut q = vec![0.0f32; model.joints.len()];
    let calf = model.joint("FL_calf_joint").unwrap();
    let hip = model.joint("RR_hip_joint").unwrap();
    let thigh = model.joint("FR_thigh_joint").unwrap();
    q[calf] = -1.5; // within range
    q[hip] = 0.80; // 0.063 from 0.863
    q[thigh] = 4.6; // beyond 4.501
    let flagged = limit_warnings(&model, &q);
    assert!(flagged.contains(&(hip, LimitLevel::Near)), "{flagged:?}");
    assert!(flagged.contains(&(thigh, LimitLevel::At)));
    // The calves at 0 are past their upper limit (−0.888): all four flagged.
    assert_eq!(flagged.iter().filter(|(j, _)| model.joints[*j].name.ends_with("calf_joint")).count(), 3);
}
