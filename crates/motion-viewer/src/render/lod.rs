//! Level of detail: a body or triad only a few pixels long on screen is drawn as line
//! segments (two triangles each) instead of its mesh (18 and 54 triangles). At 10^4
//! poses the meshes are most of what a software rasteriser (lavapipe) spends a frame
//! on, and at that size the segments look the same. Anything wholly outside the view
//! is left out. A path's points that lie within half a pixel of a straight run on
//! screen are left out of it.

use glam::{Mat4, Vec2, Vec3, Vec4Swizzles as _};

use super::mesh::{AXIS_COLOURS, BODY_LENGTH, BODY_TAIL, BODY_WIDTH};
use super::scene::{MeshInstance, SegmentInstance, segment};

/// Length on screen, in pixels, below which a body is drawn as a segment.
pub const LINES_BELOW: f32 = 6.0;

/// Length on screen, in pixels, below which a triad is drawn as three segments. Its
/// arrow heads are a fifth of its length: below this they are under 3 pixels, and a
/// dense trajectory's triads of this size were two thirds of all its triangles.
pub const TRIAD_LINES_BELOW: f32 = 12.0;

/// Pixels on screen within which a small instance of the same shape and tint as the
/// one drawn before it is left out: a dense trajectory's neighbours (100 Hz motion
/// capture) overlap almost exactly, and drawing them all again only costs time.
pub const MERGE_WITHIN: f32 = 0.75;

/// Pixels on screen within which the points of a path (segments each starting where
/// the last ended, of one width and colour) left out lie of the segment drawn in their
/// place: a fitted motion of 10^4 frames has segments a fraction of a pixel long, each
/// two triangles, and its smooth stretches need few.
pub const JOIN_WITHIN: f32 = 0.5;

/// Width in pixels below which a segment standing in for a mesh is drawn as a line
/// primitive (two vertices, one pixel across) rather than a quad (six vertices). An
/// unantialiased quad under two pixels wide covers one or two pixels across anyway, and
/// at fr2_desk's size three quarters of the bodies' segments are that thin.
pub const THIN: f32 = 2.0;

/// The shade of a mesh's lit side (the shader's `0.5 + 0.5 n·l` at about 40°): the
/// segments standing in for it take that colour.
const LINE_SHADE: f32 = 0.88;

/// How one mesh instance is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detail {
    /// Its triangle mesh.
    Mesh,
    /// Line segments: a body one along its length, a triad its three axes.
    Lines,
    /// Not at all: wholly outside the view.
    Hidden,
}

/// The detail of a mesh of `shape` `pixels` long on screen.
pub fn detail_for(shape: Shape, pixels: f32) -> Detail {
    if pixels < shape.lines_below() {
        Detail::Lines
    } else {
        Detail::Mesh
    }
}

/// Which mesh an instance is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// The body ([`Mesh::body`](super::mesh::Mesh::body)).
    Body,
    /// The axis triad ([`Mesh::triad`](super::mesh::Mesh::triad)).
    Triad,
    /// An overlay's marker ([`Mesh::marker`](super::mesh::Mesh::marker)), the body's
    /// length.
    Marker,
}

impl Shape {
    /// Radius of a sphere about the origin holding the unit mesh.
    fn radius(self) -> f32 {
        match self {
            Shape::Body | Shape::Marker => 0.6,
            Shape::Triad => 1.01,
        }
    }

    /// Length on screen below which it is drawn as segments.
    fn lines_below(self) -> f32 {
        match self {
            Shape::Body | Shape::Marker => LINES_BELOW,
            Shape::Triad => TRIAD_LINES_BELOW,
        }
    }

    /// Longest extent of the unit mesh: what [`detail_for`] is asked about.
    fn length(self) -> f32 {
        match self {
            Shape::Body | Shape::Marker => BODY_LENGTH,
            Shape::Triad => 1.0,
        }
    }
}

/// A camera's view of a viewport, for sizes on screen.
#[derive(Debug, Clone, Copy)]
pub struct Screen {
    view_proj: Mat4,
    /// Pixels per world unit at clip `w = 1`.
    focal: f32,
    /// Half the viewport, pixels.
    half: Vec2,
}

impl Screen {
    /// The view of `view_proj` (from a projection whose `y` scale is `y_scale`) on a
    /// viewport of `size` pixels.
    pub fn new(view_proj: Mat4, y_scale: f32, size: [u32; 2]) -> Self {
        let half = Vec2::new(size[0] as f32, size[1] as f32) * 0.5;
        Self {
            view_proj,
            focal: y_scale * half.y,
            half,
        }
    }

    /// Where `point` lands on screen, in pixels from the viewport's centre (`y` up);
    /// `None` behind the eye.
    pub fn project(&self, point: Vec3) -> Option<Vec2> {
        let clip = self.view_proj * point.extend(1.0);
        (clip.w > 0.0).then(|| clip.xy() / clip.w * self.half)
    }

    /// How many pixels `length` world units at `point` span on screen (across the
    /// view; `None` behind the eye).
    pub fn pixels(&self, point: Vec3, length: f32) -> Option<f32> {
        let w = (self.view_proj * point.extend(1.0)).w;
        (w > 0.0).then(|| length * self.focal / w)
    }

    /// The detail of `shape` drawn with model matrix `model` (a rotation, a uniform
    /// scale and a translation).
    pub fn detail(&self, model: &Mat4, shape: Shape) -> Detail {
        self.place(model, shape).0
    }

    /// [`detail`](Self::detail), and where the origin lands on screen (pixels from
    /// the viewport's centre, `y` up) when it is drawn as lines.
    fn place(&self, model: &Mat4, shape: Shape) -> (Detail, Vec2) {
        let scale = model.x_axis.xyz().length();
        let clip = self.view_proj * model.w_axis;
        let radius_world = scale * shape.radius();
        // in front of the eye by less than its size: the GPU clips it
        if clip.w <= radius_world {
            let detail = if clip.w < -radius_world {
                Detail::Hidden
            } else {
                Detail::Mesh
            };
            return (detail, Vec2::ZERO);
        }
        let radius = radius_world * self.focal / clip.w;
        let centre = clip.xy() / clip.w * self.half;
        if centre.x.abs() > self.half.x + radius || centre.y.abs() > self.half.y + radius {
            return (Detail::Hidden, centre);
        }
        (
            detail_for(shape, scale * shape.length() * self.focal / clip.w),
            centre,
        )
    }
}

/// The segments from a point `from` on screen that pass within [`JOIN_WITHIN`] of
/// every point passed so far: those whose direction lies in the intersection of each
/// point's wedge (half-angle `asin(JOIN_WITHIN / distance)`) and that reach as far as
/// the farthest, so that each point's nearest place on the segment lies on it.
#[derive(Debug, Clone, Copy)]
struct Sleeve {
    from: Vec2,
    /// The direction the angles are measured from: to the first point beyond
    /// [`JOIN_WITHIN`] (points nearer than that are near `from` itself).
    reference: Option<Vec2>,
    /// The wedges' intersection, radians from `reference`.
    low: f32,
    high: f32,
    /// The distance of the farthest point beyond [`JOIN_WITHIN`].
    reach: f32,
}

impl Sleeve {
    fn new(from: Vec2) -> Self {
        Self {
            from,
            reference: None,
            low: -std::f32::consts::PI,
            high: std::f32::consts::PI,
            reach: 0.0,
        }
    }

    fn angle(reference: Vec2, v: Vec2) -> f32 {
        reference.perp_dot(v).atan2(reference.dot(v))
    }

    /// Adds a point the segment must pass within [`JOIN_WITHIN`] of.
    fn pass(&mut self, point: Vec2) {
        let v = point - self.from;
        let distance = v.length();
        if distance <= JOIN_WITHIN {
            return;
        }
        self.reach = self.reach.max(distance);
        let reference = *self.reference.get_or_insert(v / distance);
        let angle = Self::angle(reference, v);
        let half = (JOIN_WITHIN / distance).asin();
        self.low = self.low.max(angle - half);
        self.high = self.high.min(angle + half);
    }

    /// Whether the segment from `from` to `to` passes every point passed.
    fn admits(&self, to: Vec2) -> bool {
        let Some(reference) = self.reference else {
            return true;
        };
        let v = to - self.from;
        let angle = Self::angle(reference, v);
        v.length() >= self.reach && self.low <= angle && angle <= self.high
    }
}

/// Instances split by detail, rebuilt when the camera or the scene changes.
#[derive(Debug, Clone, Default)]
pub struct Split {
    /// Triads drawn as meshes.
    pub triads: Vec<MeshInstance>,
    /// Bodies drawn as meshes.
    pub bodies: Vec<MeshInstance>,
    /// Markers drawn as meshes.
    pub markers: Vec<MeshInstance>,
    /// The segments standing in for the rest, [`THIN`] pixels wide or more (drawn
    /// as quads); the thinner ones are in [`thin`](Self::thin).
    pub lines: Vec<SegmentInstance>,
    /// The segments standing in for the rest under [`THIN`] pixels wide (drawn as line
    /// primitives).
    pub thin: Vec<SegmentInstance>,
    /// The scene's segments, their paths thinned to the points they need (see
    /// [`Split::join`]).
    pub segments: Vec<SegmentInstance>,
}

impl Split {
    /// Splits the instances of each shape, `meshes` (replacing what this held, keeping
    /// its memory). A small instance within [`MERGE_WITHIN`] pixels of the last one
    /// drawn as lines, of the same tint, is left out.
    pub fn build(&mut self, screen: &Screen, meshes: [(Shape, &[MeshInstance]); 3]) {
        self.triads.clear();
        self.bodies.clear();
        self.markers.clear();
        self.lines.clear();
        self.thin.clear();
        for (shape, instances) in meshes {
            let mut last: Option<(Vec2, &[f32])> = None;
            for instance in instances {
                let model = Mat4::from_cols_slice(&instance[..16]);
                match screen.place(&model, shape) {
                    (Detail::Mesh, _) => match shape {
                        Shape::Triad => self.triads.push(*instance),
                        Shape::Body => self.bodies.push(*instance),
                        Shape::Marker => self.markers.push(*instance),
                    },
                    (Detail::Lines, at) => {
                        let tint = &instance[16..20];
                        if last.is_some_and(|(p, t)| t == tint && p.distance(at) < MERGE_WITHIN) {
                            continue;
                        }
                        last = Some((at, tint));
                        self.push_lines(screen, &model, instance, shape);
                    }
                    (Detail::Hidden, _) => {}
                }
            }
        }
    }

    /// Takes `segments` (replacing those held), joining each run of a path into one
    /// segment, from the run's first point to its last, while every point between lies
    /// within [`JOIN_WITHIN`] pixels of that segment on screen (a greedy sleeve: the
    /// directions from the run's first point that pass that close to each point between
    /// narrow as the run grows). A point behind the eye is never skipped.
    pub fn join(&mut self, screen: &Screen, segments: &[SegmentInstance]) {
        self.segments.clear();
        // the next segment continues `s`'s path: it starts where `s` ends, same style
        let continues = |s: &SegmentInstance, next: &SegmentInstance| {
            next[..3] == s[4..7] && next[3] == s[3] && next[8..] == s[8..]
        };
        let end = |s: &SegmentInstance| screen.project(Vec3::from_slice(&s[4..7]));
        let mut i = 0;
        while i < segments.len() {
            let mut last = i;
            if let Some(first) = screen.project(Vec3::from_slice(&segments[i][..3])) {
                let mut sleeve = Sleeve::new(first);
                let mut passed = end(&segments[i]);
                while let Some(next) = segments.get(last + 1)
                    && continues(&segments[last], next)
                    && let Some(point) = passed
                    && let Some(to) = end(next)
                {
                    sleeve.pass(point);
                    if !sleeve.admits(to) {
                        break;
                    }
                    last += 1;
                    passed = Some(to);
                }
            }
            let mut joined = segments[i];
            joined[4..7].copy_from_slice(&segments[last][4..7]);
            joined[12..].copy_from_slice(&segments[last][12..]);
            self.segments.push(joined);
            i = last + 1;
        }
    }

    /// How many segments stand in for triads and bodies (wide and thin).
    pub fn line_count(&self) -> usize {
        self.lines.len() + self.thin.len()
    }

    fn push_line(&mut self, line: SegmentInstance) {
        if line[3] < THIN {
            self.thin.push(line);
        } else {
            self.lines.push(line);
        }
    }

    fn push_lines(&mut self, screen: &Screen, model: &Mat4, instance: &MeshInstance, shape: Shape) {
        let origin = model.w_axis.xyz();
        let tint = Vec3::from_slice(&instance[16..19]) * LINE_SHADE;
        let px = |length: f32| screen.pixels(origin, length).unwrap_or(1.0).max(1.0);
        match shape {
            Shape::Body | Shape::Marker => {
                let axis = model.x_axis.xyz();
                let width = px(axis.length() * BODY_WIDTH);
                self.push_line(segment(
                    origin + axis * BODY_TAIL,
                    origin + axis * (BODY_TAIL + BODY_LENGTH),
                    width,
                    tint.to_array(),
                ));
            }
            Shape::Triad => {
                let width = px(model.x_axis.xyz().length() * super::mesh::ARROW_WIDTH);
                for (k, colour) in AXIS_COLOURS.iter().enumerate() {
                    let colour = (Vec3::from_array(*colour) * tint).to_array();
                    let tip = origin + model.col(k).xyz();
                    self.push_line(segment(origin, tip, width, colour));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::mesh_instance;
    use crate::render::{OrbitCamera, UpAxisView as _};

    const SIZE: [u32; 2] = [800, 600];

    fn screen(camera: &OrbitCamera) -> Screen {
        let aspect = SIZE[0] as f32 / SIZE[1] as f32;
        let projection = camera.projection(aspect, 1.0);
        Screen::new(projection * camera.view(), projection.y_axis.y, SIZE)
    }

    fn camera() -> OrbitCamera {
        OrbitCamera {
            target: Vec3::ZERO,
            distance: 10.0,
            ..Default::default()
        }
    }

    #[test]
    fn small_on_screen_is_lines_and_large_is_mesh() {
        for (shape, below) in [
            (Shape::Body, LINES_BELOW),
            (Shape::Triad, TRIAD_LINES_BELOW),
        ] {
            assert_eq!(detail_for(shape, 0.0), Detail::Lines);
            assert_eq!(detail_for(shape, below - 0.01), Detail::Lines);
            assert_eq!(detail_for(shape, below), Detail::Mesh);
            assert_eq!(detail_for(shape, 500.0), Detail::Mesh);
        }
        assert_eq!(detail_for(Shape::Body, 8.0), Detail::Mesh);
        assert_eq!(detail_for(Shape::Triad, 8.0), Detail::Lines);
    }

    #[test]
    fn pixels_agree_with_the_cameras_projection() {
        let camera = camera();
        let screen = screen(&camera);
        let size = Vec2::new(SIZE[0] as f32, SIZE[1] as f32);
        // a short length across the view, at points near and far
        let back = (camera.eye() - camera.target).normalize();
        let right = camera.up.up_vec3().cross(back).normalize();
        for point in [Vec3::ZERO, back * 6.0, -back * 30.0 + right * 3.0] {
            let length = 0.05;
            let a = camera.project(point, size, 1.0).unwrap();
            let b = camera.project(point + right * length, size, 1.0).unwrap();
            let pixels = screen.pixels(point, length).unwrap();
            assert!(
                (pixels - a.distance(b)).abs() < 1e-3 * pixels + 1e-3,
                "{pixels} vs {}",
                a.distance(b)
            );
        }
        assert_eq!(screen.pixels(camera.eye() + back, 1.0), None);
    }

    #[test]
    fn each_instance_gets_the_detail_of_its_size_and_place() {
        let camera = camera();
        let screen = screen(&camera);
        let at = |p: Vec3, size: f32| mesh_instance(Mat4::from_translation(p), size, [1.0; 3]);
        let back = (camera.eye() - camera.target).normalize();
        let right = camera.up.up_vec3().cross(back).normalize();
        let big = at(Vec3::ZERO, 1.0);
        let small = at(Vec3::ZERO, 0.01);
        let behind = at(camera.eye() + back * 5.0, 0.01);
        let aside = at(right * 1000.0, 0.01);
        let model = |i: &MeshInstance| Mat4::from_cols_slice(&i[..16]);
        assert_eq!(screen.detail(&model(&big), Shape::Body), Detail::Mesh);
        assert_eq!(screen.detail(&model(&small), Shape::Body), Detail::Lines);
        assert_eq!(screen.detail(&model(&behind), Shape::Body), Detail::Hidden);
        assert_eq!(screen.detail(&model(&aside), Shape::Triad), Detail::Hidden);
        // straddling the eye: left to the GPU's clipping
        let around_eye = at(camera.eye(), 1.0);
        assert_eq!(
            screen.detail(&model(&around_eye), Shape::Body),
            Detail::Mesh
        );

        let mut split = Split::default();
        split.build(
            &screen,
            [
                (Shape::Triad, &[big, small]),
                (Shape::Body, &[big, small, behind, aside]),
                (Shape::Marker, &[big, small]),
            ],
        );
        assert_eq!(
            (split.triads.len(), split.bodies.len(), split.markers.len()),
            (1, 1, 1)
        );
        // three axes of the small triad, one segment each for the small body and marker
        assert_eq!(split.line_count(), 5);
        assert!(split.thin.iter().all(|s| s[3] < THIN));
        assert!(split.lines.iter().all(|s| s[3] >= THIN));
        // the body's segment runs tail to nose along its x axis, at least a pixel wide;
        // the triad's start at its origin
        let all: Vec<_> = split.lines.iter().chain(&split.thin).collect();
        let body = **all.iter().find(|s| s[0] != 0.0).unwrap();
        assert!((body[0] - BODY_TAIL * 0.01).abs() < 1e-6);
        assert!((body[4] - (BODY_TAIL + BODY_LENGTH) * 0.01).abs() < 1e-6);
        assert!(body[3] >= 1.0);
    }

    /// `bodies` alone, for [`Split::build`].
    fn bodies(bodies: &[MeshInstance]) -> [(Shape, &[MeshInstance]); 3] {
        [
            (Shape::Triad, &[]),
            (Shape::Body, bodies),
            (Shape::Marker, &[]),
        ]
    }

    #[test]
    fn coincident_small_instances_are_drawn_once_unless_their_tint_differs() {
        let camera = camera();
        let screen = screen(&camera);
        let dense: Vec<MeshInstance> = (0..100)
            .map(|i| {
                let p = Vec3::new(i as f32 * 1e-5, 0.0, 0.0);
                mesh_instance(Mat4::from_translation(p), 0.01, [1.0, 0.86, 0.1])
            })
            .collect();
        let mut split = Split::default();
        split.build(&screen, bodies(&dense));
        assert_eq!(split.line_count(), 1);
        let mut selected = dense.clone();
        selected[50][16..19].copy_from_slice(&[1.0, 0.5, 0.12]);
        split.build(&screen, bodies(&selected));
        // the selected one, and the next plain one after it
        assert_eq!(split.line_count(), 3);
        // spread out, every one is drawn
        let spread: Vec<MeshInstance> = (0..100)
            .map(|i| {
                mesh_instance(
                    Mat4::from_translation(Vec3::new(i as f32 * 0.05, 0.0, 0.0)),
                    0.01,
                    [1.0; 3],
                )
            })
            .collect();
        split.build(
            &screen,
            [
                (Shape::Triad, &spread),
                (Shape::Body, &spread),
                (Shape::Marker, &[]),
            ],
        );
        assert_eq!(split.line_count(), 100 * 3 + 100);
    }

    /// The distance on screen from `p` to the drawn segment `s`, in pixels.
    fn off(screen: &Screen, s: &SegmentInstance, p: Vec3) -> f32 {
        let [a, b, p] = [&s[..3], &s[4..7], &p.to_array()[..]]
            .map(|q| screen.project(Vec3::from_slice(q)).unwrap());
        let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        p.distance(a + (b - a) * t)
    }

    #[test]
    fn a_paths_points_are_left_out_only_within_half_a_pixel_of_what_is_drawn() {
        let camera = camera();
        let screen = screen(&camera);
        let colour = [0.9, 0.2, 0.9];
        // a wiggly path of 2001 points over a few hundred pixels: 0.2 px a step
        let points: Vec<Vec3> = (0..=2000)
            .map(|i| {
                let t = i as f32 / 2000.0;
                Vec3::new(8.0 * t - 4.0, (t * 40.0).sin() * 0.3, (t * 7.0).cos())
            })
            .collect();
        let path: Vec<SegmentInstance> = points
            .windows(2)
            .map(|w| segment(w[0], w[1], 2.5, colour))
            .collect();
        // and after it, a zigzag of a few long segments, and one of another colour
        let zig = |i: usize| Vec3::new(i as f32, 2.0 + 0.5 * (i % 2) as f32, 0.0);
        let long: Vec<SegmentInstance> = (0..4)
            .map(|i| segment(zig(i), zig(i + 1), 2.5, colour))
            .collect();
        let other = segment(
            long[3][4..7].try_into().map(Vec3::from_array).unwrap(),
            Vec3::new(5.0, 2.1, 0.0),
            2.5,
            [0.2; 3],
        );
        let mut all = path.clone();
        all.extend(&long);
        all.push(other);
        let mut split = Split::default();
        split.join(&screen, &all);
        let joined = &split.segments;
        // the long ones and the other colour stay as they are, at the end
        assert_eq!(
            joined[joined.len() - 5..],
            [long.as_slice(), &[other]].concat()[..]
        );
        let path_joined = &joined[..joined.len() - 5];
        assert!(
            path_joined.len() * 10 < path.len(),
            "{} of {} segments",
            path_joined.len(),
            path.len()
        );
        // still one path from the first point to the last, each joined segment
        // starting where the one before ended
        assert_eq!(path_joined[0][..3], path[0][..3]);
        assert_eq!(
            path_joined[path_joined.len() - 1][4..7],
            path[path.len() - 1][4..7]
        );
        for w in path_joined.windows(2) {
            assert_eq!(w[1][..3], w[0][4..7]);
            assert_eq!(w[1][3], 2.5);
        }
        // and every point left out lies within a pixel of what is drawn
        let worst = points
            .iter()
            .map(|p| {
                path_joined
                    .iter()
                    .map(|s| off(&screen, s, *p))
                    .fold(f32::INFINITY, f32::min)
            })
            .fold(0.0, f32::max);
        assert!(
            worst <= JOIN_WITHIN * 1.001,
            "a point {worst} px off the path"
        );
        // a straight path is one segment, however many points it has
        let straight: Vec<SegmentInstance> = (0..50)
            .map(|i| {
                let at = |i: usize| Vec3::new(-2.0 + 0.08 * i as f32, 0.5, 0.0);
                segment(at(i), at(i + 1), 2.5, colour)
            })
            .collect();
        split.join(&screen, &straight);
        assert_eq!(split.segments.len(), 1);
        assert_eq!(split.segments[0][..3], straight[0][..3]);
        assert_eq!(split.segments[0][4..7], straight[49][4..7]);
    }

    #[test]
    fn a_path_turning_back_is_not_joined_past_its_turn() {
        // out and back along one line: the far point must stay, though every point
        // lies on the line through the first and the last
        let camera = camera();
        let screen = screen(&camera);
        let at = |x: f32| Vec3::new(x, 0.0, 0.0);
        let xs = [0.0, 0.5, 1.0, 1.5, 1.0, 0.5];
        let path: Vec<SegmentInstance> = xs
            .windows(2)
            .map(|w| segment(at(w[0]), at(w[1]), 2.0, [1.0; 3]))
            .collect();
        let mut split = Split::default();
        split.join(&screen, &path);
        let far = at(1.5).to_array();
        assert!(
            split.segments.iter().any(|s| s[4..7] == far),
            "{:?}",
            split.segments
        );
        assert_eq!(split.segments.len(), 2);
    }
}
