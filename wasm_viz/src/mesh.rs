//! Triangle meshes: the primitives URDF visuals are made of, and the overlays' shapes.

use std::f32::consts::{PI, TAU};

use glam::{Affine3A, Vec3};

/// An indexed triangle mesh with per-vertex normals.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl TriMesh {
    fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        (self.positions.len() - 1) as u32
    }

    /// Append `other` moved by `transform`.
    pub fn append(&mut self, other: &TriMesh, transform: Affine3A) {
        let base = self.positions.len() as u32;
        for (p, n) in other.positions.iter().zip(&other.normals) {
            self.positions.push(transform.transform_point3(*p));
            self.normals.push(transform.transform_vector3(*n).normalize_or_zero());
        }
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// A mesh of unconnected triangles (`positions` in threes) with flat normals.
    pub fn from_triangles(positions: Vec<Vec3>) -> TriMesh {
        let mut mesh = TriMesh::default();
        for tri in positions.chunks_exact(3) {
            let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
            for p in tri {
                mesh.vertex(*p, n);
            }
        }
        mesh.indices = (0..mesh.positions.len() as u32).collect();
        mesh
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Smallest and largest corner of the axis-aligned box around the vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))))
    }
}

/// A box with edge lengths `size`, centred on the origin.
pub fn cuboid(size: Vec3) -> TriMesh {
    let h = size / 2.0;
    let mut mesh = TriMesh::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let (u, v) = (Vec3::from_array(std::array::from_fn(|i| if i == (axis + 1) % 3 { 1.0 } else { 0.0 })), {
                let mut v = Vec3::ZERO;
                v[(axis + 2) % 3] = 1.0;
                v
            });
            // u × v = n for sign +1; swap for −1 so that triangles face outwards.
            let (u, v) = if sign > 0.0 { (u, v) } else { (v, u) };
            let centre = n * h;
            let corner = |a: f32, b: f32| centre + u * h * a + v * h * b;
            let i =
                [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)].map(|p| mesh.vertex(p, n));
            mesh.indices.extend([i[0], i[1], i[2], i[0], i[2], i[3]]);
        }
    }
    mesh
}

/// A cylinder along z of `radius` and `length`, centred on the origin, with end caps.
pub fn cylinder(radius: f32, length: f32, segments: u32) -> TriMesh {
    let mut mesh = TriMesh::default();
    let h = length / 2.0;
    for k in 0..segments {
        let (a0, a1) = (TAU * k as f32 / segments as f32, TAU * (k + 1) as f32 / segments as f32);
        let (d0, d1) = (Vec3::new(a0.cos(), a0.sin(), 0.0), Vec3::new(a1.cos(), a1.sin(), 0.0));
        let side = [
            d0 * radius - Vec3::Z * h,
            d1 * radius - Vec3::Z * h,
            d1 * radius + Vec3::Z * h,
            d0 * radius + Vec3::Z * h,
        ];
        let i =
            [mesh.vertex(side[0], d0), mesh.vertex(side[1], d1), mesh.vertex(side[2], d1), mesh.vertex(side[3], d0)];
        mesh.indices.extend([i[0], i[1], i[2], i[0], i[2], i[3]]);
        for (z, n) in [(h, Vec3::Z), (-h, -Vec3::Z)] {
            let c = mesh.vertex(Vec3::Z * z, n);
            let p0 = mesh.vertex(d0 * radius + Vec3::Z * z, n);
            let p1 = mesh.vertex(d1 * radius + Vec3::Z * z, n);
            mesh.indices.extend(if z > 0.0 { [c, p0, p1] } else { [c, p1, p0] });
        }
    }
    mesh
}

/// A capsule along z: a cylinder part of `length` between hemispheres of `radius`.
/// `length` 0 gives a sphere.
pub fn capsule(radius: f32, length: f32, segments: u32, rings: u32) -> TriMesh {
    let mut mesh = TriMesh::default();
    let h = length / 2.0;
    // Rings from the south pole to the north pole; the equator ring is doubled (one copy per
    // hemisphere) so that the cylinder part joins them.
    let mut ring_rows: Vec<(f32, f32)> = Vec::new(); // (polar angle, z offset)
    for r in 0..=rings {
        ring_rows.push((PI - (PI / 2.0) * r as f32 / rings as f32, -h));
    }
    for r in 0..=rings {
        ring_rows.push((PI / 2.0 - (PI / 2.0) * r as f32 / rings as f32, h));
    }
    let columns = segments + 1;
    for (theta, z) in &ring_rows {
        for k in 0..columns {
            let phi = TAU * k as f32 / segments as f32;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            mesh.vertex(n * radius + Vec3::Z * *z, n);
        }
    }
    for row in 0..ring_rows.len() as u32 - 1 {
        for k in 0..segments {
            let a = row * columns + k;
            let b = a + columns;
            mesh.indices.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
    mesh
}

/// A sphere.
pub fn sphere(radius: f32) -> TriMesh {
    capsule(radius, 0.0, 20, 8)
}

/// A cone along +z: base of `radius` at z = 0, apex at z = `height`.
pub fn cone(radius: f32, height: f32, segments: u32) -> TriMesh {
    let mut mesh = TriMesh::default();
    let apex = Vec3::Z * height;
    for k in 0..segments {
        let (a0, a1) = (TAU * k as f32 / segments as f32, TAU * (k + 1) as f32 / segments as f32);
        let (p0, p1) = (Vec3::new(a0.cos(), a0.sin(), 0.0) * radius, Vec3::new(a1.cos(), a1.sin(), 0.0) * radius);
        let n = (p1 - p0).cross(apex - p0).normalize_or_zero();
        let i = [mesh.vertex(p0, n), mesh.vertex(p1, n), mesh.vertex(apex, n)];
        mesh.indices.extend(i);
        let c = mesh.vertex(Vec3::ZERO, -Vec3::Z);
        let (q0, q1) = (mesh.vertex(p0, -Vec3::Z), mesh.vertex(p1, -Vec3::Z));
        mesh.indices.extend([c, q1, q0]);
    }
    mesh
}
