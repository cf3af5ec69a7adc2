//! The scene as instance data: what the GPU draws, built on the CPU from the poses
//! and the sampled motions. The window and the headless screenshot build it the same
//! way and hand it to the same [`SceneRenderer`](super::SceneRenderer).

use glam::{Mat4, Quat, Vec3};
use motion_core::Pose;
use motion_io::UpAxis;

use super::camera::UpAxisView;
use crate::layers::{Layer, Layers, MotionKind, Rgb};

/// A mesh instance: a model matrix (column-major) and an RGBA tint.
pub type MeshInstance = [f32; 20];

/// A line segment instance: start, width in pixels, end, unused, the RGBA colour at
/// the start and the RGBA colour at the end (the shader blends them along it).
pub type SegmentInstance = [f32; 16];

/// Colour of the selected data pose's body.
pub const SELECTED_COLOUR: Rgb = [1.0, 0.5, 0.12];
/// Colour of the body moving along a motion during playback.
pub const PLAYBACK_COLOUR: Rgb = [1.0, 1.0, 1.0];
/// Colour of the ground grid.
pub const GRID_COLOUR: Rgb = [0.3, 0.31, 0.34];
/// Background colour of the view.
pub const BACKGROUND: [f64; 4] = [0.09, 0.095, 0.11, 1.0];

const PATH_WIDTH: f32 = 2.5;
const POLYGON_WIDTH: f32 = 1.5;
const GRID_WIDTH: f32 = 1.0;
const AXIS_WIDTH: f32 = 2.5;

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Bounds {
    /// The box around `points`, if there are any finite ones.
    pub fn around(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let mut bounds: Option<Self> = None;
        for p in points.into_iter().filter(|p| p.is_finite()) {
            bounds = Some(match bounds {
                None => Self { min: p, max: p },
                Some(b) => Self {
                    min: b.min.min(p),
                    max: b.max.max(p),
                },
            });
        }
        bounds
    }

    /// Half the diagonal.
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }

    /// Grown by `margin` on every side.
    pub fn inflated(self, margin: f32) -> Self {
        Self {
            min: self.min - Vec3::splat(margin),
            max: self.max + Vec3::splat(margin),
        }
    }

    /// The smallest box holding both.
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

/// One motion to draw: its sampled frames and the poses of its control points.
#[derive(Debug, Clone, Copy)]
pub struct MotionDraw<'a> {
    /// Which motion (it picks the colour).
    pub kind: MotionKind,
    /// The frames at `u = z / resolution`, as rigid matrices.
    pub frames: &'a [Mat4],
    /// The control points mapped to poses (the control polygon's corners).
    pub control_poses: &'a [Mat4],
    /// Whether its control poses are its own, editable ones (the control-point
    /// motion after knot insertion): drawn as bodies with their polygon.
    pub own_controls: bool,
    /// Per path segment (frame `z` to `z + 1`), whether it bridges a gap of the data
    /// (docs/math.md §8): drawn dimmed, with the samples between two such segments.
    /// Empty: none does.
    pub gap_segments: &'a [bool],
}

/// Everything the scene is built from.
#[derive(Debug, Clone)]
pub struct SceneInput<'a> {
    /// The data poses.
    pub poses: &'a [Pose],
    /// The selected data pose.
    pub selected: Option<usize>,
    /// The selected control pose of the motion with its own controls.
    pub selected_control: Option<usize>,
    /// What is shown.
    pub layers: Layers,
    /// The shown motions that were computed.
    pub motions: Vec<MotionDraw<'a>>,
    /// Factor on the automatic body size.
    pub body_scale: f32,
    /// Most data poses, and most samples per motion, drawn with a body (every k-th
    /// beyond it).
    pub max_bodies: usize,
    /// Which way is up (the grid lies across it).
    pub up: UpAxis,
}

/// The scene as instance arrays, one per kind of thing drawn.
#[derive(Debug, Clone, Default)]
pub struct SceneData {
    /// Changes whenever the arrays do, so the GPU copy knows when to re-upload.
    pub version: u64,
    /// Grid, world axes, control polygons and motion paths.
    pub segments: Vec<SegmentInstance>,
    /// Axis triads of the data poses.
    pub triads: Vec<MeshInstance>,
    /// Bodies of the data poses and of every motion sample.
    pub bodies: Vec<MeshInstance>,
    /// Markers of an overlay's poses (a shape of their own, so that no colour of the
    /// overlay's can pass for a data pose).
    pub markers: Vec<MeshInstance>,
    /// The box around everything shown.
    pub bounds: Option<Bounds>,
    /// Points of everything shown, thinned to a few thousand, for framing.
    pub frame_points: Vec<Vec3>,
    /// Length of a data body, in world units.
    pub body_size: f32,
    /// Every how many data poses one is drawn (1: all).
    pub data_stride: usize,
    /// Every how many motion samples one is drawn with a body (1: all).
    pub sample_stride: usize,
}

impl SceneData {
    /// Half the diagonal of the shown content (at least 1e-3).
    pub fn radius(&self) -> f32 {
        self.bounds.map_or(1.0, |b| b.radius()).max(1e-3)
    }

    /// Points `camera` at everything shown, in a viewport of `aspect`.
    pub fn frame(&self, camera: &mut super::OrbitCamera, aspect: f32) {
        if self.frame_points.is_empty() {
            if let Some(b) = self.bounds {
                camera.frame(b.min, b.max, aspect);
            }
        } else {
            camera.frame_points(&self.frame_points, aspect);
            // room for the bodies drawn around the points
            camera.distance += self.body_size * 0.5;
        }
    }
}

/// A pose as a rigid matrix in f32.
pub fn pose_matrix(pose: &Pose) -> Mat4 {
    let [x, y, z, w] = pose.rotation_xyzw();
    let t = pose.translation();
    Mat4::from_rotation_translation(
        Quat::from_xyzw(x as f32, y as f32, z as f32, w as f32).normalize(),
        Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32),
    )
}

/// The origin of a pose.
pub fn pose_origin(pose: &Pose) -> Vec3 {
    let t = pose.translation();
    Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32)
}

/// A mesh instance at `frame`, scaled by `size`, tinted `colour`.
pub fn mesh_instance(frame: Mat4, size: f32, colour: Rgb) -> MeshInstance {
    let model = frame * Mat4::from_scale(Vec3::splat(size));
    let mut out = [0.0; 20];
    out[..16].copy_from_slice(&model.to_cols_array());
    out[16..19].copy_from_slice(&colour);
    out[19] = 1.0;
    out
}

/// A segment instance from `a` to `b`, in one colour.
pub fn segment(a: Vec3, b: Vec3, width: f32, colour: Rgb) -> SegmentInstance {
    blended_segment(a, b, width, colour, colour)
}

/// A segment instance from `a` in colour `from` to `b` in colour `to`.
pub fn blended_segment(a: Vec3, b: Vec3, width: f32, from: Rgb, to: Rgb) -> SegmentInstance {
    [
        a.x, a.y, a.z, width, b.x, b.y, b.z, 0.0, from[0], from[1], from[2], 1.0, to[0], to[1],
        to[2], 1.0,
    ]
}

/// The automatic size of a data body: a few percent of the data's extent, smaller
/// for many poses so dense trajectories stay readable.
pub fn auto_body_size(poses: &[Pose]) -> f32 {
    let Some(bounds) = Bounds::around(poses.iter().map(pose_origin)) else {
        return 1.0;
    };
    let extent = bounds.radius() * 2.0;
    if !(extent > 1e-6) {
        return 1.0;
    }
    let crowding = (poses.len() as f32 / 4.0).cbrt().max(1.0);
    extent * 0.06 / crowding
}

/// Most points kept for framing.
const FRAME_POINTS: usize = 20_000;

/// Size of a motion's sample bodies relative to a data body.
pub const SAMPLE_BODY: f32 = 0.55;
/// Length of a data triad relative to a data body.
pub const TRIAD: f32 = 1.3;

/// Brightness of a motion's path where it bridges a gap of the data.
pub const GAP_DIM: f32 = 0.35;

fn darker(c: Rgb, f: f32) -> Rgb {
    [c[0] * f, c[1] * f, c[2] * f]
}

/// A round grid step: 1, 2 or 5 times a power of ten, near `span / 12`.
fn grid_step(span: f32) -> f32 {
    let raw = (span / 12.0).max(1e-6);
    let power = 10f32.powf(raw.log10().floor());
    let m = raw / power;
    power
        * if m < 1.5 {
            1.0
        } else if m < 3.5 {
            2.0
        } else if m < 7.5 {
            5.0
        } else {
            10.0
        }
}

/// Builds the instance arrays. `version` labels the result.
pub fn build(input: &SceneInput, version: u64) -> SceneData {
    let size = auto_body_size(input.poses) * input.body_scale.max(1e-3);
    let layers = input.layers;
    let mut data = SceneData {
        version,
        body_size: size,
        data_stride: 1,
        sample_stride: 1,
        ..Default::default()
    };

    // Content first: its bounds place the grid.
    let mut content = Vec::new();
    let max = input.max_bodies.max(1);
    let data_stride = input.poses.len().div_ceil(max).max(1);
    data.data_stride = data_stride;
    if layers.data {
        for (i, pose) in input.poses.iter().enumerate() {
            let selected = input.selected == Some(i);
            // thinned out beyond `max_bodies`, always keeping the ends and the selection
            if i % data_stride != 0 && i + 1 != input.poses.len() && !selected {
                continue;
            }
            let frame = pose_matrix(pose);
            data.triads
                .push(mesh_instance(frame, size * TRIAD, [1.0; 3]));
            let (colour, scale) = if selected {
                (SELECTED_COLOUR, 1.25)
            } else {
                (Layer::Data.colour(), 1.0)
            };
            data.bodies.push(mesh_instance(frame, size * scale, colour));
        }
    }
    if layers.polygon && input.poses.len() > 1 {
        let colour = Layer::Polygon.colour();
        for w in input.poses.windows(2) {
            data.segments.push(segment(
                pose_origin(&w[0]),
                pose_origin(&w[1]),
                POLYGON_WIDTH,
                colour,
            ));
        }
    }
    for motion in &input.motions {
        let colour = motion.kind.colour();
        let origin = |m: &Mat4| m.w_axis.truncate();
        // what bridges a gap of the data is not the data's motion: dimmed
        let bridged = darker(colour, GAP_DIM);
        for (z, w) in motion.frames.windows(2).enumerate() {
            let c = match motion.gap_segments.get(z) {
                Some(true) => bridged,
                _ => colour,
            };
            data.segments
                .push(segment(origin(&w[0]), origin(&w[1]), PATH_WIDTH, c));
        }
        let stride = motion.frames.len().div_ceil(max).max(1);
        data.sample_stride = data.sample_stride.max(stride);
        // a sample between two bridging segments lies in the gap too
        let gap = |z: usize| motion.gap_segments.get(z) == Some(&true);
        for (z, frame) in motion.frames.iter().enumerate() {
            if z % stride == 0 || z + 1 == motion.frames.len() {
                let c = if z > 0 && gap(z - 1) && gap(z) {
                    bridged
                } else {
                    colour
                };
                data.bodies
                    .push(mesh_instance(*frame, size * SAMPLE_BODY, c));
            }
        }
        if motion.own_controls {
            // the refined control-point motion: its control poses, editable
            for (i, frame) in motion.control_poses.iter().enumerate() {
                let (colour, scale) = if input.selected_control == Some(i) {
                    (SELECTED_COLOUR, 1.25)
                } else {
                    (colour, 0.8)
                };
                data.triads
                    .push(mesh_instance(*frame, size * TRIAD * 0.8, [1.0; 3]));
                data.bodies
                    .push(mesh_instance(*frame, size * scale, colour));
            }
        }
        // The data polygon already is the control polygon of the control-point motion,
        // unless knots were inserted into it.
        if (layers.polygon && motion.kind != MotionKind::BSpline) || motion.own_controls {
            let dim = darker(colour, 0.6);
            for w in motion.control_poses.windows(2) {
                data.segments
                    .push(segment(origin(&w[0]), origin(&w[1]), POLYGON_WIDTH, dim));
            }
            content.extend(motion.control_poses.iter().map(origin));
        }
        content.extend(motion.frames.iter().map(origin));
    }
    if layers.data || layers.polygon || content.is_empty() {
        content.extend(input.poses.iter().map(pose_origin));
    }
    let bounds = Bounds::around(content.iter().copied()).map(|b| b.inflated(size));
    data.bounds = bounds;
    // Framing sees the triads' tips too: near the eye they are what sticks out.
    let mut framed = content.clone();
    if layers.data {
        for pose in input.poses {
            let frame = pose_matrix(pose);
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                framed.push(frame.transform_point3(axis * size * TRIAD));
            }
        }
    }
    let stride = framed.len().div_ceil(FRAME_POINTS).max(1);
    data.frame_points = framed.iter().step_by(stride).copied().collect();
    if let Some(last) = framed.last() {
        data.frame_points.push(*last);
    }

    // Ground grid across the up axis, under the content, and the world axes.
    let basis = input.up.basis();
    let to_local = basis.transpose();
    let b = bounds.unwrap_or(Bounds {
        min: Vec3::splat(-1.0),
        max: Vec3::splat(1.0),
    });
    let local = Bounds::around((0..8).map(|i| {
        to_local
            * Vec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            )
    }))
    .unwrap_or(b);
    let span = (local.max.x - local.min.x).max(local.max.y - local.min.y);
    let step = grid_step(span.max(1e-3));
    // just under the content, wherever it floats (motion-capture data sits a metre up)
    let height = local.min.z;
    let (x0, x1) = (
        (local.min.x / step).floor() - 1.0,
        (local.max.x / step).ceil() + 1.0,
    );
    let (y0, y1) = (
        (local.min.y / step).floor() - 1.0,
        (local.max.y / step).ceil() + 1.0,
    );
    if x1 - x0 <= 400.0 && y1 - y0 <= 400.0 {
        let at = |x: f32, y: f32| basis * Vec3::new(x * step, y * step, height);
        let mut x = x0;
        while x <= x1 {
            data.segments
                .push(segment(at(x, y0), at(x, y1), GRID_WIDTH, GRID_COLOUR));
            x += 1.0;
        }
        let mut y = y0;
        while y <= y1 {
            data.segments
                .push(segment(at(x0, y), at(x1, y), GRID_WIDTH, GRID_COLOUR));
            y += 1.0;
        }
    }
    let axis_length = (step * 2.0).max(size * 2.0);
    for (axis, colour) in super::mesh::AXIS_COLOURS.iter().enumerate() {
        let mut end = Vec3::ZERO;
        end[axis] = axis_length;
        data.segments
            .push(segment(Vec3::ZERO, end, AXIS_WIDTH, *colour));
    }
    data
}

/// The triad and body of the playback highlight at `frame`.
pub fn highlight(frame: Mat4, body_size: f32) -> (MeshInstance, MeshInstance) {
    (
        mesh_instance(frame, body_size * TRIAD * 1.1, [1.0; 3]),
        mesh_instance(frame, body_size * 1.1, PLAYBACK_COLOUR),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poses() -> Vec<Pose> {
        (0..4)
            .map(|k| Pose::try_from_xyzw([0., 0., 0., 1.], [k as f64 * 2.0, 1.0, 0.5]).unwrap())
            .collect()
    }

    #[test]
    fn data_layer_makes_one_triad_and_body_per_pose() {
        let poses = poses();
        let input = SceneInput {
            poses: &poses,
            selected: Some(2),
            selected_control: None,
            layers: Layers::only(&[Layer::Data]),
            motions: vec![],
            body_scale: 1.0,
            max_bodies: 1000,
            up: UpAxis::PlusZ,
        };
        let data = build(&input, 7);
        assert_eq!(data.version, 7);
        assert_eq!(data.triads.len(), 4);
        assert_eq!(data.bodies.len(), 4);
        assert_eq!(&data.bodies[2][16..19], &SELECTED_COLOUR);
        assert_eq!(&data.bodies[1][16..19], &Layer::Data.colour());
        // the body sits at its pose
        assert_eq!(&data.bodies[3][12..15], &[6.0, 1.0, 0.5]);
        let b = data.bounds.unwrap();
        assert!(b.min.x < 0.0 && b.max.x > 6.0);
    }

    #[test]
    fn motions_add_a_path_and_a_body_per_sample() {
        let poses = poses();
        let frames: Vec<Mat4> = (0..5)
            .map(|i| Mat4::from_translation(Vec3::new(i as f32, 0.0, 0.0)))
            .collect();
        let base = SceneInput {
            poses: &poses,
            selected: None,
            selected_control: None,
            layers: Layers::NONE,
            motions: vec![],
            body_scale: 1.0,
            max_bodies: 1000,
            up: UpAxis::PlusZ,
        };
        let empty = build(&base, 0);
        let with = build(
            &SceneInput {
                layers: Layers::only(&[Layer::DualQuat]),
                motions: vec![MotionDraw {
                    kind: MotionKind::DualQuat,
                    frames: &frames,
                    control_poses: &frames,
                    own_controls: false,
                    gap_segments: &[],
                }],
                ..base.clone()
            },
            1,
        );
        assert_eq!(with.bodies.len(), 5);
        assert_eq!(with.triads.len(), 0);
        let magenta = Layer::DualQuat.colour();
        let paths = with.segments.iter().filter(|s| s[8..11] == magenta).count();
        assert_eq!(paths, 4);
        assert!(empty.segments.iter().all(|s| s[8..11] != magenta));
    }

    #[test]
    fn segments_bridging_a_gap_are_the_dimmed_ones() {
        let poses = poses();
        let frames: Vec<Mat4> = (0..6)
            .map(|i| Mat4::from_translation(Vec3::new(i as f32, 0.0, 0.0)))
            .collect();
        let gaps = [false, true, true, false, false];
        let scene = build(
            &SceneInput {
                poses: &poses,
                selected: None,
                selected_control: None,
                layers: Layers::only(&[Layer::DualQuat]),
                motions: vec![MotionDraw {
                    kind: MotionKind::DualQuat,
                    frames: &frames,
                    control_poses: &[],
                    own_controls: false,
                    gap_segments: &gaps,
                }],
                body_scale: 1.0,
                max_bodies: 1000,
                up: UpAxis::PlusZ,
            },
            0,
        );
        let colour = Layer::DualQuat.colour();
        let dim = darker(colour, GAP_DIM);
        // the path's segments in order, each by where it starts (x) and its colour
        let path: Vec<(f32, bool)> = scene
            .segments
            .iter()
            .filter(|s| s[8..11] == colour || s[8..11] == dim)
            .map(|s| (s[0], s[8..11] == dim))
            .collect();
        assert_eq!(
            path,
            [
                (0.0, false),
                (1.0, true),
                (2.0, true),
                (3.0, false),
                (4.0, false)
            ]
        );
        // the one sample between two bridging segments, at x = 2, is dimmed too
        let bodies: Vec<(f32, bool)> = scene
            .bodies
            .iter()
            .map(|b| (b[12], b[16..19] == dim))
            .collect();
        assert_eq!(
            bodies,
            [
                (0.0, false),
                (1.0, false),
                (2.0, true),
                (3.0, false),
                (4.0, false),
                (5.0, false)
            ]
        );
    }

    #[test]
    fn many_poses_are_thinned_but_keep_ends_and_selection() {
        let poses: Vec<Pose> = (0..10_001)
            .map(|k| Pose::try_from_xyzw([0., 0., 0., 1.], [k as f64, 0.0, 0.0]).unwrap())
            .collect();
        let input = SceneInput {
            poses: &poses,
            selected: Some(7),
            selected_control: None,
            layers: Layers::only(&[Layer::Data]),
            motions: vec![],
            body_scale: 1.0,
            max_bodies: 1000,
            up: UpAxis::PlusZ,
        };
        let data = build(&input, 0);
        assert_eq!(data.data_stride, 11);
        assert!(data.triads.len() <= 1002 && data.triads.len() >= 900);
        let xs: Vec<f32> = data.bodies.iter().map(|b| b[12]).collect();
        assert!(xs.contains(&0.0) && xs.contains(&7.0) && xs.contains(&10_000.0));
    }

    #[test]
    fn grid_step_is_round() {
        assert_eq!(grid_step(12.0), 1.0);
        assert_eq!(grid_step(30.0), 2.0);
        assert_eq!(grid_step(600.0), 50.0);
    }
}
