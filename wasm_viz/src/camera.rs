//! The orbit camera: turn around a target, zoom, pan, optionally follow the robot.

use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};

/// Vertical field of view, rad.
const FOV_Y: f32 = 0.75;
const MIN_DISTANCE: f32 = 0.3;
const MAX_DISTANCE: f32 = 12.0;
const MIN_PITCH: f32 = -0.05;
const MAX_PITCH: f32 = 1.5;
/// Radians of turn per pixel dragged.
const TURN_PER_PIXEL: f32 = 0.006;

/// A camera orbiting a target point (world frame, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at.
    pub target: Vec3,
    /// Heading of the camera around the target, rad (0: on the +x side, looking back along −x).
    pub yaw: f32,
    /// Elevation above the horizon, rad.
    pub pitch: f32,
    /// Distance from the target, m.
    pub distance: f32,
    /// Whether the target follows the robot.
    pub follow: bool,
}

impl Default for OrbitCamera {
    /// Front-left of the robot, slightly above: the side the front-left paw gestures are on.
    fn default() -> Self {
        OrbitCamera { target: Vec3::new(0.0, 0.0, 0.18), yaw: 0.9, pitch: 0.32, distance: 1.45, follow: true }
    }
}

impl OrbitCamera {
    /// Camera position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(cp * cy, cp * sy, sp)
    }

    /// World → view.
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Z)
    }

    /// View → clip (wgpu's 0–1 depth) for a viewport of `aspect` = width / height.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(FOV_Y, aspect.max(1e-3), 0.02, 60.0)
    }

    /// World → clip.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Turn by a drag of (`dx`, `dy`) pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * TURN_PER_PIXEL;
        self.pitch = (self.pitch + dy * TURN_PER_PIXEL).clamp(MIN_PITCH, MAX_PITCH);
    }

    /// Move closer (`factor` < 1) or away (> 1).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
        }
    }

    /// Slide the target by a drag of (`dx`, `dy`) pixels in a viewport `height` pixels tall, so
    /// that the scene follows the pointer; panning ends follow mode.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let metres_per_pixel = 2.0 * self.distance * (FOV_Y / 2.0).tan() / height.max(1.0);
        let forward = (self.target - self.eye()).normalize_or_zero();
        let right = forward.cross(Vec3::Z).normalize_or_zero();
        let up = right.cross(forward);
        self.target += (-dx * right + dy * up) * metres_per_pixel;
        self.follow = false;
    }

    /// Keep looking at the robot at `base` (its height above the ground is not followed).
    pub fn track(&mut self, base: Vec3) {
        if self.follow {
            self.target.x = base.x;
            self.target.y = base.y;
        }
    }

    /// Where `world` appears in a `width` × `height` viewport, pixels from the top-left
    /// corner; `None` behind the camera.
    pub fn project(&self, world: Vec3, width: f32, height: f32) -> Option<Vec2> {
        let clip = self.view_projection(width / height) * world.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.xy() / clip.w;
        Some(Vec2::new((ndc.x + 1.0) / 2.0 * width, (1.0 - ndc.y) / 2.0 * height))
    }
}
