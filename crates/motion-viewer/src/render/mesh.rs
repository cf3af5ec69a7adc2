//! The meshes poses are drawn with: an RGB axis triad and a small body, and the
//! marker that tells an overlay's poses from the data's.
//!
//! Vertices are plain `[f32; 9]` arrays (position, normal, colour) so they cast to
//! bytes with `bytemuck::cast_slice` without derive macros (the crate forbids unsafe).

use glam::Vec3;

/// One vertex: position, normal, colour (gamma-space RGB).
pub type Vertex = [f32; 9];

/// A triangle mesh: vertices and 32-bit indices.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

/// Where the body starts along its `x` axis (its tail), in body lengths of the mesh.
pub const BODY_TAIL: f32 = -0.42;
/// Length of the body along `x`, tail to nose.
pub const BODY_LENGTH: f32 = 0.97;
/// Width of the body across `y`.
pub const BODY_WIDTH: f32 = 0.52;
/// Width (and height) of the marker across its diagonals: wider than the body, whose
/// silhouette a diamond's half fills.
pub const MARKER_WIDTH: f32 = 0.84;
/// Width of a triad arrow's shaft.
pub const ARROW_WIDTH: f32 = 0.07;

/// Colours of the triad's axes: x red, y green, z blue, kept clear of the motion colours.
pub const AXIS_COLOURS: [[f32; 3]; 3] = [[0.92, 0.22, 0.2], [0.3, 0.82, 0.25], [0.3, 0.52, 0.95]];

impl Mesh {
    /// Pushes a flat face's vertices (normal from its first three corners); returns the
    /// index of the first.
    fn face(&mut self, corners: &[Vec3], colour: [f32; 3]) -> u32 {
        let normal = (corners[1] - corners[0])
            .cross(corners[2] - corners[0])
            .normalize_or_zero();
        let base = self.vertices.len() as u32;
        for c in corners {
            self.vertices.push([
                c.x, c.y, c.z, normal.x, normal.y, normal.z, colour[0], colour[1], colour[2],
            ]);
        }
        base
    }

    fn quad(&mut self, corners: [Vec3; 4], colour: [f32; 3]) {
        let base = self.face(&corners, colour);
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    fn triangle(&mut self, corners: [Vec3; 3], colour: [f32; 3]) {
        let base = self.face(&corners, colour);
        self.indices.extend_from_slice(&[base, base + 1, base + 2]);
    }

    /// An axis-aligned box, faces wound counter-clockwise seen from outside.
    pub fn push_box(&mut self, min: Vec3, max: Vec3, colour: [f32; 3]) {
        let p = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { max.x } else { min.x },
                if y { max.y } else { min.y },
                if z { max.z } else { min.z },
            )
        };
        let (f, t) = (false, true);
        self.quad([p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t)], colour); // +x
        self.quad([p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f)], colour); // -x
        self.quad([p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f)], colour); // +y
        self.quad([p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t)], colour); // -y
        self.quad([p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)], colour); // +z
        self.quad([p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f)], colour); // -z
    }

    /// A square pyramid along `axis` (0, 1 or 2): base centred at `base` on that axis,
    /// tip at `tip`, half width `half`.
    pub fn push_pyramid(&mut self, axis: usize, base: f32, tip: f32, half: f32, colour: [f32; 3]) {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let point = |a: f32, du: f32, dv: f32| {
            let mut p = [0.0; 3];
            p[axis] = a;
            p[u] = du;
            p[v] = dv;
            Vec3::from(p)
        };
        let corners = [
            point(base, -half, -half),
            point(base, half, -half),
            point(base, half, half),
            point(base, -half, half),
        ];
        let apex = point(tip, 0.0, 0.0);
        for i in 0..4 {
            self.triangle([corners[i], corners[(i + 1) % 4], apex], colour);
        }
        self.quad([corners[0], corners[3], corners[2], corners[1]], colour);
    }

    /// An arrow along `axis` from the origin to 1: a square shaft and a pyramid head.
    pub fn push_arrow(&mut self, axis: usize, colour: [f32; 3]) {
        let shaft = ARROW_WIDTH * 0.5;
        let mut min = Vec3::splat(-shaft);
        let mut max = Vec3::splat(shaft);
        min[axis] = 0.0;
        max[axis] = 0.78;
        self.push_box(min, max, colour);
        self.push_pyramid(axis, 0.78, 1.0, 0.09, colour);
    }

    /// The axis triad of unit length: x red, y green, z blue.
    pub fn triad() -> Self {
        let mut mesh = Self::default();
        for (axis, colour) in AXIS_COLOURS.iter().enumerate() {
            mesh.push_arrow(axis, *colour);
        }
        mesh
    }

    /// The body: a flat box longest along x, with a nose on +x so its heading reads at a
    /// glance, about one unit long; white, to be tinted per instance.
    pub fn body() -> Self {
        let mut mesh = Self::default();
        let white = [1.0; 3];
        let half = BODY_WIDTH * 0.5;
        let nose = BODY_TAIL + BODY_LENGTH;
        mesh.push_box(
            Vec3::new(BODY_TAIL, -half, -0.11),
            Vec3::new(0.32, half, 0.11),
            white,
        );
        mesh.push_pyramid(0, 0.32, nose, 0.15, white);
        mesh
    }

    /// The marker of an overlay's poses: a diamond (an octahedron) along x from the
    /// body's tail to its nose, as tall as it is wide ([`MARKER_WIDTH`]), so that its
    /// silhouette differs from the flat body's whatever their colours; white, to be
    /// tinted per instance.
    pub fn marker() -> Self {
        let mut mesh = Self::default();
        let white = [1.0; 3];
        let (tail, nose) = (
            Vec3::new(BODY_TAIL, 0.0, 0.0),
            Vec3::new(BODY_TAIL + BODY_LENGTH, 0.0, 0.0),
        );
        let (x, h) = (0.05, MARKER_WIDTH * 0.5);
        // counter-clockwise about +x: y, z, -y, -z
        let ring = [
            Vec3::new(x, h, 0.0),
            Vec3::new(x, 0.0, h),
            Vec3::new(x, -h, 0.0),
            Vec3::new(x, 0.0, -h),
        ];
        for i in 0..4 {
            let (a, b) = (ring[i], ring[(i + 1) % 4]);
            mesh.triangle([a, b, nose], white);
            mesh.triangle([b, a, tail], white);
        }
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed meshes wound outwards have a positive signed volume.
    fn signed_volume(mesh: &Mesh) -> f32 {
        mesh.indices
            .chunks(3)
            .map(|t| {
                let v = |i: u32| Vec3::from_slice(&mesh.vertices[i as usize][..3]);
                v(t[0]).dot(v(t[1]).cross(v(t[2]))) / 6.0
            })
            .sum()
    }

    #[test]
    fn meshes_are_closed_and_wound_outwards() {
        let mut cube = Mesh::default();
        cube.push_box(Vec3::splat(-1.0), Vec3::splat(1.0), [1.0; 3]);
        assert!((signed_volume(&cube) - 8.0).abs() < 1e-5);
        let mut pyramid = Mesh::default();
        pyramid.push_pyramid(2, 0.0, 3.0, 1.0, [1.0; 3]);
        assert!((signed_volume(&pyramid) - 4.0).abs() < 1e-5);
        assert!(signed_volume(&Mesh::body()) > 0.0);
        assert!(signed_volume(&Mesh::triad()) > 0.0);
        // the diamond: two square pyramids on one base of diagonal MARKER_WIDTH
        let base = MARKER_WIDTH * MARKER_WIDTH / 2.0;
        let want = base * BODY_LENGTH / 3.0;
        assert!((signed_volume(&Mesh::marker()) - want).abs() < 1e-5);
        for mesh in [Mesh::body(), Mesh::triad(), Mesh::marker()] {
            assert!(
                mesh.indices
                    .iter()
                    .all(|&i| (i as usize) < mesh.vertices.len())
            );
        }
    }
}
