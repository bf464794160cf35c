//! One frame's picture, independent of the GPU: the robot's visuals placed by forward
//! kinematics, and the overlays (grid, shadow and contact spots, force arrows, support polygon,
//! centre of pressure, foot target, joint-limit colours) as instances, lines and flat
//! translucent triangles for the renderer to draw.

use std::f32::consts::TAU;

use glam::{Affine3A, Mat4, Quat, Vec2, Vec3};

use crate::balance::{self, FootLoad, LimitLevel};
use crate::joint_map::{LEGS, SdkJointMap};
use crate::kinematics::link_poses;
use crate::mesh::{self, TriMesh};
use crate::model::{RobotModel, Shape};
use crate::sample::Sample;

/// Which overlays are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overlays {
    /// Vertical force arrows at the feet, scaled in newtons.
    pub forces: bool,
    /// The support polygon of the feet in contact.
    pub support: bool,
    /// The centre of pressure.
    pub cop: bool,
    /// The gesture's paw during a social gesture (a ring below it, its height) and, where the
    /// gesture has one, the paw's target.
    pub target: bool,
    /// Links coloured where their joint is near or at a limit.
    pub limits: bool,
    /// The ground grid.
    pub grid: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Overlays { forces: true, support: true, cop: true, target: true, limits: true, grid: true }
    }
}

impl Overlays {
    /// Switch the overlay called `name` (`forces`, `support`, `cop`, `target`, `limits`, `grid`).
    pub fn set(&mut self, name: &str, on: bool) -> Result<(), String> {
        let slot = match name {
            "forces" => &mut self.forces,
            "support" => &mut self.support,
            "cop" => &mut self.cop,
            "target" => &mut self.target,
            "limits" => &mut self.limits,
            "grid" => &mut self.grid,
            other => return Err(format!("no overlay called {other}")),
        };
        *slot = on;
        Ok(())
    }
}

/// Arrow length per newton of foot force, m/N (the Go1 standing puts ≈ 30 N on each foot).
pub const ARROW_M_PER_N: f32 = 0.004;
/// The CoP closer than this to the polygon's edge is drawn as a warning, m.
pub const COP_WARNING_MARGIN_M: f32 = 0.02;

/// A mesh drawn with a transform and a colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instance {
    /// Index into the [`MeshSet`].
    pub mesh: usize,
    /// Mesh → world.
    pub transform: Mat4,
    /// RGBA.
    pub colour: [f32; 4],
}

/// A vertex of an unlit overlay (line or flat triangle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatVertex {
    /// World position.
    pub pos: Vec3,
    /// RGBA.
    pub colour: [f32; 4],
}

/// Everything one frame draws.
#[derive(Debug, Clone, Default)]
pub struct DrawList {
    /// Lit, opaque meshes (the robot, arrows, markers).
    pub solids: Vec<Instance>,
    /// Line segments (pairs of vertices).
    pub lines: Vec<FlatVertex>,
    /// Translucent triangles on or near the ground (triples of vertices).
    pub flats: Vec<FlatVertex>,
}

/// The meshes the scene uses: built-in primitives first, then one per capsule or mesh file.
#[derive(Debug, Clone)]
pub struct MeshSet {
    /// The meshes; the renderer uploads those it has not seen (the set only grows).
    pub meshes: Vec<TriMesh>,
}

/// Index of the unit cube in a [`MeshSet`].
pub const UNIT_BOX: usize = 0;
/// Index of the unit cylinder (radius 1, length 1, along z).
pub const UNIT_CYLINDER: usize = 1;
/// Index of the unit sphere.
pub const UNIT_SPHERE: usize = 2;
/// Index of the unit cone (radius 1, height 1, base at z = 0).
pub const UNIT_CONE: usize = 3;

impl MeshSet {
    fn new() -> MeshSet {
        MeshSet {
            meshes: vec![
                mesh::cuboid(Vec3::ONE),
                mesh::cylinder(1.0, 1.0, 24),
                mesh::sphere(1.0),
                mesh::cone(1.0, 1.0, 16),
            ],
        }
    }

    fn add(&mut self, mesh: TriMesh) -> usize {
        self.meshes.push(mesh);
        self.meshes.len() - 1
    }
}

/// How one visual is drawn: a mesh and its placement in the link frame.
#[derive(Debug, Clone, PartialEq)]
struct VisualDraw {
    link: usize,
    mesh: usize,
    local: Affine3A,
    colour: [f32; 4],
    /// The mesh file, while it is not loaded (drawn as its fallback meanwhile).
    waiting_for: Option<String>,
}

/// The robot's drawing: model, meshes, joint map.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The model.
    pub model: RobotModel,
    /// The meshes.
    pub meshes: MeshSet,
    /// SDK order → model joints.
    pub joint_map: SdkJointMap,
    visuals: Vec<VisualDraw>,
    feet: [Option<usize>; 4],
}

/// Draw a primitive shape: a built-in mesh scaled, or a capsule of its own.
fn primitive(meshes: &mut MeshSet, shape: &Shape) -> Option<(usize, Affine3A)> {
    Some(match shape {
        Shape::Box { size } => (UNIT_BOX, Affine3A::from_scale(*size)),
        Shape::Cylinder { radius, length } => {
            (UNIT_CYLINDER, Affine3A::from_scale(Vec3::new(*radius, *radius, *length)))
        }
        Shape::Sphere { radius } => (UNIT_SPHERE, Affine3A::from_scale(Vec3::splat(*radius))),
        Shape::Capsule { radius, length } => (meshes.add(mesh::capsule(*radius, *length, 20, 6)), Affine3A::IDENTITY),
        Shape::Mesh { .. } => return None,
    })
}

impl Scene {
    /// The drawing of `model`. Mesh visuals are drawn as the link's primitive collision shapes
    /// (or a small grey box) until [`Scene::set_mesh`] gives their file.
    pub fn new(model: RobotModel) -> Scene {
        let mut meshes = MeshSet::new();
        let mut visuals = Vec::new();
        for (l, link) in model.links.iter().enumerate() {
            for visual in &link.visuals {
                if let Some((mesh, scale)) = primitive(&mut meshes, &visual.shape) {
                    visuals.push(VisualDraw {
                        link: l,
                        mesh,
                        local: visual.origin * scale,
                        colour: visual.colour,
                        waiting_for: None,
                    });
                } else if let Shape::Mesh { filename, .. } = &visual.shape {
                    let fallback: Vec<(usize, Affine3A)> = link
                        .collision_primitives
                        .iter()
                        .filter_map(|(origin, shape)| primitive(&mut meshes, shape).map(|(m, s)| (m, *origin * s)))
                        .collect();
                    let fallback = if fallback.is_empty() {
                        vec![(UNIT_BOX, visual.origin * Affine3A::from_scale(Vec3::splat(0.04)))]
                    } else {
                        fallback
                    };
                    for (mesh, local) in fallback {
                        visuals.push(VisualDraw {
                            link: l,
                            mesh,
                            local,
                            colour: visual.colour,
                            waiting_for: Some(filename.clone()),
                        });
                    }
                }
            }
        }
        let feet = std::array::from_fn(|i| model.link(&format!("{}_foot", LEGS[i])));
        let joint_map = SdkJointMap::new(&model);
        Scene { model, meshes, joint_map, visuals, feet }
    }

    /// The mesh files still awaited.
    pub fn awaited_meshes(&self) -> Vec<String> {
        let mut files: Vec<String> = Vec::new();
        for name in self.visuals.iter().filter_map(|v| v.waiting_for.as_ref()) {
            if !files.contains(name) {
                files.push(name.clone());
            }
        }
        files
    }

    /// Use `mesh` for every visual that names `filename`, in place of its fallback.
    pub fn set_mesh(&mut self, filename: &str, mesh: TriMesh) {
        let id = self.meshes.add(mesh);
        let mut replaced = Vec::new();
        let mut kept = Vec::new();
        for visual in self.visuals.drain(..) {
            if visual.waiting_for.as_deref() == Some(filename) {
                replaced.push(visual.link);
            } else {
                kept.push(visual);
            }
        }
        replaced.dedup();
        for (l, link) in self.model.links.iter().enumerate() {
            if !replaced.contains(&l) {
                continue;
            }
            for visual in &link.visuals {
                if let Shape::Mesh { filename: f, scale } = &visual.shape
                    && f == filename
                {
                    kept.push(VisualDraw {
                        link: l,
                        mesh: id,
                        local: visual.origin * Affine3A::from_scale(*scale),
                        colour: visual.colour,
                        waiting_for: None,
                    });
                }
            }
        }
        self.visuals = kept;
    }

    /// World pose of every link for `sample`.
    pub fn link_poses(&self, sample: &Sample) -> Vec<Affine3A> {
        let q = self.joint_map.to_model(&sample.q, self.model.joints.len());
        link_poses(&self.model, &q, Affine3A::from_rotation_translation(sample.base_rot, sample.base_pos))
    }

    /// Centre of each foot (SDK leg order) in the world for `sample`, where the model has foot
    /// links (`FR_foot` …).
    pub fn feet(&self, sample: &Sample) -> [Option<Vec3>; 4] {
        let poses = self.link_poses(sample);
        self.feet.map(|f| f.map(|f| poses[f].translation.into()))
    }

    /// The feet on the ground plane with their forces (SDK leg index, load), for `sample`
    /// drawn at `poses` ([`Scene::link_poses`]); legs whose foot link the model lacks are left out.
    pub fn foot_loads(&self, sample: &Sample, poses: &[Affine3A]) -> Vec<(usize, FootLoad)> {
        (0..4)
            .filter_map(|leg| {
                let centre: Vec3 = poses[self.feet[leg]?].translation.into();
                Some((leg, FootLoad { ground: Vec3::new(centre.x, centre.y, 0.0), force: sample.foot_force[leg] }))
            })
            .collect()
    }

    /// The frame for `sample`; `stale` greys the robot out.
    pub fn draw(&self, sample: &Sample, overlays: &Overlays, stale: bool) -> DrawList {
        let mut out = DrawList::default();
        let poses = self.link_poses(sample);
        let q = self.joint_map.to_model(&sample.q, self.model.joints.len());
        // Lying down or damped, the legs rest against their stops: that is no warning.
        let resting = matches!(sample.mode.as_str(), "lying" | "damped");
        let warnings = if overlays.limits && !resting { balance::limit_warnings(&self.model, &q) } else { Vec::new() };
        for visual in &self.visuals {
            let warning =
                warnings.iter().filter(|(j, _)| self.model.joints[*j].child == visual.link).map(|(_, l)| *l).max();
            let mut colour = match warning {
                Some(LimitLevel::At) => [0.9, 0.12, 0.1, 1.0],
                Some(LimitLevel::Near) => [0.95, 0.62, 0.1, 1.0],
                None => visual.colour,
            };
            if stale {
                let grey = (colour[0] + colour[1] + colour[2]) / 3.0 * 0.6 + 0.3;
                colour = [grey, grey, grey, 1.0];
            }
            out.solids.push(Instance {
                mesh: visual.mesh,
                transform: Mat4::from(poses[visual.link] * visual.local),
                colour,
            });
        }
        if overlays.grid {
            grid(&mut out.lines, sample.base_pos.truncate());
        }
        shadow(&mut out.flats, sample);
        let feet = self.foot_loads(sample, &poses);
        for (_, foot) in &feet {
            if foot.in_contact() {
                let radius = 0.02 + (foot.force / 60.0).min(1.0) * 0.025;
                fan(&mut out.flats, foot.ground + Vec3::Z * 0.002, radius, [0.05, 0.05, 0.08, 0.55]);
            }
        }
        if overlays.forces {
            for (_, foot) in &feet {
                if foot.force > 1.0 {
                    arrow(&mut out.solids, foot.ground, foot.force * ARROW_M_PER_N, [0.1, 0.65, 0.75, 1.0]);
                }
            }
        }
        let loads: Vec<FootLoad> = feet.iter().map(|(_, f)| *f).collect();
        let polygon = balance::support_polygon(&loads);
        let cop = balance::centre_of_pressure(&loads);
        let margin = cop.and_then(|c| balance::inside_margin(&polygon, c));
        let balance_colour = match margin {
            Some(m) if m > COP_WARNING_MARGIN_M => [0.15, 0.7, 0.3, 1.0],
            Some(m) if m > 0.0 => [0.95, 0.65, 0.1, 1.0],
            _ => [0.9, 0.15, 0.1, 1.0],
        };
        if overlays.support && polygon.len() >= 2 {
            let z = 0.004;
            for (i, a) in polygon.iter().enumerate() {
                let b = polygon[(i + 1) % polygon.len()];
                line(&mut out.lines, a.extend(z), b.extend(z), balance_colour);
            }
            if polygon.len() >= 3 {
                let [r, g, b, _] = balance_colour;
                for i in 1..polygon.len() - 1 {
                    for p in [polygon[0], polygon[i], polygon[i + 1]] {
                        out.flats.push(FlatVertex { pos: p.extend(z), colour: [r, g, b, 0.22] });
                    }
                }
            }
        }
        if overlays.cop
            && let Some(c) = cop
        {
            let colour = if overlays.support { balance_colour } else { [0.9, 0.9, 0.95, 1.0] };
            out.solids.push(Instance {
                mesh: UNIT_SPHERE,
                transform: Mat4::from_scale_rotation_translation(Vec3::splat(0.015), Quat::IDENTITY, c.extend(0.006)),
                colour,
            });
            let s = 0.04;
            line(&mut out.lines, (c - Vec2::X * s).extend(0.006), (c + Vec2::X * s).extend(0.006), colour);
            line(&mut out.lines, (c - Vec2::Y * s).extend(0.006), (c + Vec2::Y * s).extend(0.006), colour);
        }
        if overlays.target
            && let Some((gesture, _)) = &sample.gesture
        {
            // The gesture's paw: a ring on the ground below it and its height as a line.
            let leg = crate::sample::lifted_leg(gesture);
            if let Some(foot) = self.feet[leg].map(|f| Vec3::from(poses[f].translation)) {
                let colour = [0.85, 0.2, 0.75, 1.0];
                let ground = Vec3::new(foot.x, foot.y, 0.003);
                line(&mut out.lines, ground, foot, colour);
                ring(&mut out.lines, ground, 0.05, colour);
            }
        }
        if overlays.target
            && let Some((leg, target_body)) = sample.foot_target
        {
            let target = sample.base_pos + sample.base_rot * target_body;
            let colour = [0.85, 0.2, 0.75, 1.0];
            out.solids.push(Instance {
                mesh: UNIT_SPHERE,
                transform: Mat4::from_scale_rotation_translation(Vec3::splat(0.018), Quat::IDENTITY, target),
                colour,
            });
            if let Some(foot) = self.feet[leg].map(|f| Vec3::from(poses[f].translation)) {
                line(&mut out.lines, foot, target, colour);
            }
        }
        out
    }
}

fn line(out: &mut Vec<FlatVertex>, a: Vec3, b: Vec3, colour: [f32; 4]) {
    out.push(FlatVertex { pos: a, colour });
    out.push(FlatVertex { pos: b, colour });
}

/// A ground grid of 0.25 m squares, 8 m across, centred on the 1 m square under the robot.
/// Each line is drawn square by square: a long line that passes behind the camera is dropped
/// whole by some rasterisers (SwiftShader's WebGL2) instead of being clipped.
fn grid(out: &mut Vec<FlatVertex>, around: Vec2) {
    let centre = around.round();
    let half = 4.0;
    let steps = 32;
    let step = 2.0 * half / steps as f32;
    for k in 0..=steps {
        let offset = -half + k as f32 * step;
        let colour = if k % 4 == 0 { [0.42, 0.45, 0.5, 1.0] } else { [0.6, 0.63, 0.67, 1.0] };
        for s in 0..steps {
            let (a, b) = (-half + s as f32 * step, -half + (s + 1) as f32 * step);
            line(
                out,
                Vec3::new(centre.x + offset, centre.y + a, 0.0),
                Vec3::new(centre.x + offset, centre.y + b, 0.0),
                colour,
            );
            line(
                out,
                Vec3::new(centre.x + a, centre.y + offset, 0.0),
                Vec3::new(centre.x + b, centre.y + offset, 0.0),
                colour,
            );
        }
    }
}

/// A circle of line segments in the ground plane.
fn ring(out: &mut Vec<FlatVertex>, centre: Vec3, radius: f32, colour: [f32; 4]) {
    let segments = 24;
    let at = |k: u32| {
        let a = TAU * k as f32 / segments as f32;
        centre + Vec3::new(a.cos(), a.sin(), 0.0) * radius
    };
    for k in 0..segments {
        line(out, at(k), at(k + 1), colour);
    }
}

/// A disc of flat triangles in the ground plane.
fn fan(out: &mut Vec<FlatVertex>, centre: Vec3, radius: f32, colour: [f32; 4]) {
    ellipse(out, centre, Vec2::splat(radius), 0.0, colour);
}

fn ellipse(out: &mut Vec<FlatVertex>, centre: Vec3, radii: Vec2, heading: f32, colour: [f32; 4]) {
    let segments = 24;
    let (s, c) = heading.sin_cos();
    let at = |a: f32| {
        let local = Vec2::new(a.cos() * radii.x, a.sin() * radii.y);
        centre + Vec3::new(c * local.x - s * local.y, s * local.x + c * local.y, 0.0)
    };
    for k in 0..segments {
        let (a0, a1) = (TAU * k as f32 / segments as f32, TAU * (k + 1) as f32 / segments as f32);
        for pos in [centre, at(a0), at(a1)] {
            out.push(FlatVertex { pos, colour });
        }
    }
}

/// A soft shadow of the trunk straight below it, fading as the body rises.
fn shadow(out: &mut Vec<FlatVertex>, sample: &Sample) {
    let height = sample.base_pos.z.max(0.0);
    let alpha = (0.35 - height * 0.5).clamp(0.08, 0.35);
    let heading = {
        let forward = sample.base_rot * Vec3::X;
        forward.y.atan2(forward.x)
    };
    ellipse(
        out,
        Vec3::new(sample.base_pos.x, sample.base_pos.y, 0.001),
        Vec2::new(0.26, 0.1),
        heading,
        [0.0, 0.0, 0.0, alpha],
    );
}

/// A vertical arrow from `from` up `length` metres: a shaft and a cone head.
fn arrow(out: &mut Vec<Instance>, from: Vec3, length: f32, colour: [f32; 4]) {
    let head = 0.03f32.min(length * 0.5);
    let shaft = length - head;
    out.push(Instance {
        mesh: UNIT_CYLINDER,
        transform: Mat4::from_scale_rotation_translation(
            Vec3::new(0.006, 0.006, shaft),
            Quat::IDENTITY,
            from + Vec3::Z * (shaft / 2.0),
        ),
        colour,
    });
    out.push(Instance {
        mesh: UNIT_CONE,
        transform: Mat4::from_scale_rotation_translation(
            Vec3::new(0.014, 0.014, head),
            Quat::IDENTITY,
            from + Vec3::Z * shaft,
        ),
        colour,
    });
}
