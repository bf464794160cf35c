//! Synthetic landmarks for the tests: a small 3-D hand model (finger joints bending toward the
//! camera, orthographic projection) and a 3-D head whose keypoints rotate about the neck. Both
//! are rough anatomy, documented here, good enough to put the rules at known poses; the real
//! accuracy is measured on the real landmarks in `../shared/data`.

#![allow(dead_code)] // each test file uses its own part

use pawlink_gestures::{Face, Hand, P};

/// A 3-D point.
pub type V3 = [f64; 3];

/// Bend angles of one finger (MCP, PIP, DIP), degrees; 0 = straight.
pub type Bend = [f64; 3];

pub const STRAIGHT: Bend = [0.0, 0.0, 0.0];
pub const CURLED: Bend = [85.0, 100.0, 60.0];

/// A hand pose: bends of index, middle, ring, pinky, and the thumb's state.
#[derive(Clone, Copy)]
pub struct Pose {
    pub fingers: [Bend; 4],
    /// Thumb: `true` extended out to the side, `false` tucked across the palm.
    pub thumb_out: bool,
}

pub const OPEN: Pose = Pose { fingers: [STRAIGHT; 4], thumb_out: true };
pub const FIST: Pose = Pose { fingers: [CURLED; 4], thumb_out: false };
pub const POINT: Pose = Pose { fingers: [STRAIGHT, CURLED, CURLED, CURLED], thumb_out: false };
pub const THUMB: Pose = Pose { fingers: [CURLED; 4], thumb_out: true };

/// MCP positions (palm-size units, wrist at the origin, fingers up = −y) and segment lengths.
const MCP: [V3; 4] = [[0.32, -0.95, 0.0], [0.10, -1.0, 0.0], [-0.12, -0.95, 0.0], [-0.32, -0.85, 0.0]];
const SEGMENTS: [[f64; 3]; 4] = [[0.42, 0.25, 0.20], [0.46, 0.28, 0.22], [0.42, 0.26, 0.20], [0.33, 0.20, 0.18]];

fn add(a: V3, b: V3, k: f64) -> V3 {
    [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]
}

/// 21 landmarks of a right hand, palm to the camera, fingers up, in palm-size units.
pub fn hand_3d(pose: Pose) -> Vec<V3> {
    let mut pts = vec![[0.0; 3]; 21];
    // Thumb: CMC, MCP, IP, TIP.
    let cmc = [0.28, -0.22, 0.0];
    let (dir, lens) = if pose.thumb_out {
        ([0.62, -0.78, 0.0], [0.4, 0.32, 0.26])
    } else {
        ([-0.1, -0.85, -0.52], [0.25, 0.2, 0.18])
    };
    pts[1] = cmc;
    let mut at = cmc;
    for (k, len) in lens.iter().enumerate() {
        let mut d = dir;
        if !pose.thumb_out {
            // Curl across the palm: turn toward the fingers and the camera.
            let a = (30.0 * (k as f64 + 1.0)).to_radians();
            d = [dir[0] * a.cos() - 0.6 * a.sin(), dir[1] * a.cos(), dir[2] * a.cos() - 0.7 * a.sin()];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            d = d.map(|c| c / n);
        }
        at = add(at, d, *len);
        pts[2 + k] = at;
    }
    for f in 0..4 {
        let base = MCP[f];
        let n = (base[0] * base[0] + base[1] * base[1]).sqrt();
        let up = [base[0] / n * 0.3, base[1] / n, 0.0];
        let un = (up[0] * up[0] + up[1] * up[1]).sqrt();
        let up = [up[0] / un, up[1] / un, 0.0];
        let toward_camera = [0.0, 0.0, -1.0];
        pts[5 + 4 * f] = base;
        let mut at = base;
        let mut angle: f64 = 0.0;
        for k in 0..3 {
            angle += pose.fingers[f][k].to_radians();
            let d = [up[0] * angle.cos(), up[1] * angle.cos(), toward_camera[2] * angle.sin()];
            // Bending toward the camera also brings the finger back down over the palm.
            let d = [d[0], d[1], d[2]];
            at = add(at, d, SEGMENTS[f][k]);
            pts[6 + 4 * f + k] = at;
        }
    }
    pts
}

/// Rotate about the camera axis by `roll` degrees, scale, mirror (left hand), shift, project.
pub fn place(pts: &[V3], roll_deg: f64, scale: f64, mirror: bool, at: (f64, f64)) -> Vec<P> {
    let (s, c) = roll_deg.to_radians().sin_cos();
    pts.iter()
        .map(|p| {
            let x = if mirror { -p[0] } else { p[0] };
            let (x, y) = (c * x - s * p[1], s * x + c * p[1]);
            P { x: at.0 + scale * x, y: at.1 + scale * y }
        })
        .collect()
}

/// A hand at a usual size and place in the image.
pub fn hand(pose: Pose, roll_deg: f64) -> Hand {
    Hand::new(place(&hand_3d(pose), roll_deg, 0.12, false, (0.5, 0.6))).unwrap()
}

/// Keypoints of a head (FaceDetector order: right eye, left eye, nose tip, mouth, right ear,
/// left ear) in cm, head centre at the origin, facing the camera (−z), y down.
const HEAD: [V3; 6] =
    [[-3.2, -1.0, -8.0], [3.2, -1.0, -8.0], [0.0, 2.5, -10.5], [0.0, 5.5, -8.5], [-7.5, 1.0, 0.0], [7.5, 1.0, 0.0]];

/// The 6 keypoints, normalised to a 640×480 image, of a head turned by `pitch` (down positive)
/// and `yaw` degrees about a neck pivot 10 cm below its centre, rolled by `roll` (a lean), seen
/// by a pinhole camera 60 cm away, and shifted by `shift` in the image (image heights), as a
/// person drifting across the frame or a moving crop of the picture.
pub fn face(pitch: f64, yaw: f64, roll: f64, shift: (f64, f64)) -> Face {
    let (sp, cp) = pitch.to_radians().sin_cos();
    let (sy, cy) = yaw.to_radians().sin_cos();
    let (sr, cr) = roll.to_radians().sin_cos();
    let pts: Vec<P> = HEAD
        .iter()
        .map(|&[x, y, z]| {
            // About the neck pivot: pitch about x, then yaw about y.
            let y0 = y - 10.0;
            let (y1, z1) = (cp * y0 + sp * z, -sp * y0 + cp * z);
            let (x2, z2) = (cy * x + sy * z1, -sy * x + cy * z1);
            let y2 = y1 + 10.0;
            // A lean rolls the head in the image plane.
            let (x3, y3) = (cr * x2 - sr * y2, sr * x2 + cr * y2);
            let depth = 60.0 + z2;
            let f = 500.0;
            P { x: (320.0 + f * x3 / depth) / 480.0 + shift.0, y: (240.0 + f * y3 / depth) / 480.0 + shift.1 }
        })
        .collect();
    Face::new(&pts).unwrap()
}
