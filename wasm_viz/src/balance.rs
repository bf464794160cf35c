//! What the balance overlays show: which feet carry load, the support polygon they span, the
//! centre of pressure, and joints near their limits.

use glam::{Vec2, Vec3};

use crate::model::RobotModel;

/// A foot counts as in contact above this vertical force, N (the Go1's foot sensors read a few
/// newtons of noise in the air).
pub const CONTACT_FORCE_N: f32 = 10.0;
/// A joint within this of a limit is drawn as a warning, rad.
pub const LIMIT_MARGIN_RAD: f32 = 0.1;

/// One foot on the ground plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootLoad {
    /// Where the foot meets the ground (its centre dropped to z = 0), world frame.
    pub ground: Vec3,
    /// Vertical force, N.
    pub force: f32,
}

impl FootLoad {
    /// Whether the foot carries load.
    pub fn in_contact(&self) -> bool {
        self.force > CONTACT_FORCE_N
    }
}

/// Convex hull (counter-clockwise, no repeated or collinear points) of `points`.
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = points.iter().copied().filter(|p| p.is_finite()).collect();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| a.distance(*b) < 1e-6);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Vec2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in ordered {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 1e-9 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The support polygon: the hull of the feet in contact, on the ground plane.
pub fn support_polygon(feet: &[FootLoad]) -> Vec<Vec2> {
    let points: Vec<Vec2> = feet.iter().filter(|f| f.in_contact()).map(|f| f.ground.truncate()).collect();
    convex_hull(&points)
}

/// The centre of pressure: the force-weighted mean of the feet in contact; `None` in the air.
pub fn centre_of_pressure(feet: &[FootLoad]) -> Option<Vec2> {
    let total: f32 = feet.iter().filter(|f| f.in_contact()).map(|f| f.force).sum();
    (total > 0.0)
        .then(|| feet.iter().filter(|f| f.in_contact()).map(|f| f.ground.truncate() * f.force).sum::<Vec2>() / total)
}

/// Signed distance of `p` inside a counter-clockwise convex polygon (negative outside); `None`
/// for fewer than three corners (no area to balance in).
pub fn inside_margin(polygon: &[Vec2], p: Vec2) -> Option<f32> {
    if polygon.len() < 3 {
        return None;
    }
    let mut margin = f32::INFINITY;
    for (i, &a) in polygon.iter().enumerate() {
        let b = polygon[(i + 1) % polygon.len()];
        let edge = b - a;
        let length = edge.length();
        if length > 0.0 {
            margin = margin.min(edge.perp_dot(p - a) / length);
        }
    }
    Some(margin)
}

/// How close a joint is to its limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LimitLevel {
    /// Within [`LIMIT_MARGIN_RAD`] of a limit.
    Near,
    /// At or past a limit.
    At,
}

/// Joints (model indices) at or near their limits, with how near.
pub fn limit_warnings(model: &RobotModel, q: &[f32]) -> Vec<(usize, LimitLevel)> {
    model
        .joints
        .iter()
        .enumerate()
        .filter_map(|(i, joint)| {
            let (lo, hi) = joint.limits?;
            let value = *q.get(i)?;
            let room = (value - lo).min(hi - value);
            if room <= 0.0 {
                Some((i, LimitLevel::At))
            } else if room < LIMIT_MARGIN_RAD {
                Some((i, LimitLevel::Near))
            } else {
                None
            }
        })
        .collect()
}
