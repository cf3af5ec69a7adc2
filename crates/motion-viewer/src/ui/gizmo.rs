//! The transform gizmo of the selected pose: three arrows that move it along the
//! world axes and three rings that turn it about them, drawn with egui's painter over
//! the 3D view.

use egui::{Color32, Pos2, Stroke, Vec2};
use glam::Vec3;

use crate::app::GizmoDrag;
use crate::render::OrbitCamera;
use crate::render::mesh::AXIS_COLOURS;

/// Pixels within which a handle counts as hit.
const HIT: f32 = 7.0;
const RING_POINTS: usize = 48;

/// The gizmo of one pose as seen by one camera.
#[derive(Debug, Clone)]
pub struct Gizmo {
    /// The pose's origin on screen.
    pub centre: Pos2,
    /// Where each arrow ends on screen.
    pub tips: [Option<Pos2>; 3],
    /// Each ring on screen.
    pub rings: [Vec<Pos2>; 3],
    /// The arrows' length in world units.
    pub length: f32,
    /// Whether each axis points towards the eye (it decides which way a ring turns).
    pub facing: [bool; 3],
}

fn axis(i: usize) -> Vec3 {
    let mut v = Vec3::ZERO;
    v[i] = 1.0;
    v
}

impl Gizmo {
    /// The gizmo at `origin` with arrows `length` long, in a view at `view_min` of
    /// `size` points.
    pub fn new(
        camera: &OrbitCamera,
        origin: Vec3,
        length: f32,
        view_min: Pos2,
        size: Vec2,
        scene_radius: f32,
    ) -> Option<Self> {
        let size_g = glam::Vec2::new(size.x, size.y);
        let project = |p: Vec3| {
            camera
                .project(p, size_g, scene_radius)
                .map(|s| view_min + Vec2::new(s.x, s.y))
        };
        let centre = project(origin)?;
        let tips = std::array::from_fn(|i| project(origin + axis(i) * length));
        let rings = std::array::from_fn(|i| {
            let (u, v) = (axis((i + 1) % 3), axis((i + 2) % 3));
            let radius = length * 0.7;
            (0..=RING_POINTS)
                .filter_map(|k| {
                    let a = k as f32 / RING_POINTS as f32 * std::f32::consts::TAU;
                    project(origin + (u * a.cos() + v * a.sin()) * radius)
                })
                .collect()
        });
        let eye = camera.eye() - origin;
        let facing = std::array::from_fn(|i| axis(i).dot(eye) > 0.0);
        Some(Self {
            centre,
            tips,
            rings,
            length,
            facing,
        })
    }

    /// The handle under `pointer`: arrows first, then rings.
    pub fn hit(&self, pointer: Pos2) -> Option<GizmoDrag> {
        let arrow = (0..3)
            .filter_map(|i| {
                let tip = self.tips[i]?;
                let d = distance_to_segment(pointer, self.centre + (tip - self.centre) * 0.25, tip);
                (d < HIT).then_some((d, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, i)) = arrow {
            return Some(GizmoDrag::Translate(i));
        }
        (0..3)
            .filter_map(|i| {
                let d = self.rings[i]
                    .windows(2)
                    .map(|w| distance_to_segment(pointer, w[0], w[1]))
                    .fold(f32::INFINITY, f32::min);
                (d < HIT).then_some((d, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, i)| GizmoDrag::Rotate(i))
    }

    /// How far (world units) a drag of `delta` points moves the pose along arrow `i`.
    pub fn translation(&self, i: usize, delta: Vec2) -> f32 {
        let Some(tip) = self.tips[i] else { return 0.0 };
        let s = tip - self.centre;
        let len2 = s.length_sq();
        if len2 < 4.0 {
            return 0.0; // the arrow points at the eye: no screen direction to follow
        }
        delta.dot(s) / len2 * self.length
    }

    /// The angle (radians) a drag from `from` to `to` turns the pose about axis `i`.
    pub fn rotation(&self, i: usize, from: Pos2, to: Pos2) -> f32 {
        let (a, b) = (from - self.centre, to - self.centre);
        if a.length_sq() < 1.0 || b.length_sq() < 1.0 {
            return 0.0;
        }
        // screen y points down: a turn that looks counter-clockwise has a negative angle
        let screen = a.x * b.y - a.y * b.x;
        let angle = screen.atan2(a.dot(b));
        if self.facing[i] { -angle } else { angle }
    }

    /// Paints the gizmo, the active handle brighter.
    pub fn paint(&self, painter: &egui::Painter, active: Option<GizmoDrag>) {
        for i in 0..3 {
            let [r, g, b] = AXIS_COLOURS[i].map(|c| (c * 255.0) as u8);
            let colour = Color32::from_rgb(r, g, b);
            let ring_active = active == Some(GizmoDrag::Rotate(i));
            painter.add(egui::Shape::line(
                self.rings[i].clone(),
                Stroke::new(
                    if ring_active { 3.0 } else { 1.5 },
                    colour.gamma_multiply(0.85),
                ),
            ));
            if let Some(tip) = self.tips[i] {
                let width = if active == Some(GizmoDrag::Translate(i)) {
                    4.0
                } else {
                    2.5
                };
                painter.line_segment([self.centre, tip], Stroke::new(width, colour));
                painter.circle_filled(tip, 5.0, colour);
            }
        }
        painter.circle_filled(self.centre, 3.0, Color32::WHITE);
    }
}

fn distance_to_segment(p: Pos2, a: Pos2, b: Pos2) -> f32 {
    let ab = b - a;
    let t = if ab.length_sq() > 0.0 {
        ((p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gizmo() -> Gizmo {
        let camera = OrbitCamera::default();
        Gizmo::new(
            &camera,
            Vec3::ZERO,
            2.0,
            Pos2::ZERO,
            Vec2::new(600.0, 400.0),
            1.0,
        )
        .unwrap()
    }

    #[test]
    fn dragging_along_an_arrow_moves_by_its_projected_length() {
        let g = gizmo();
        for i in 0..3 {
            let tip = g.tips[i].unwrap();
            assert_eq!(g.hit(tip), Some(GizmoDrag::Translate(i)));
            let moved = g.translation(i, tip - g.centre);
            assert!((moved - 2.0).abs() < 1e-4, "{moved}");
        }
        assert_eq!(g.hit(Pos2::new(5.0, 5.0)), None);
    }

    #[test]
    fn rings_are_hit_and_turn_with_the_drag() {
        let g = gizmo();
        let on_ring = g.rings[2][5];
        assert_eq!(g.hit(on_ring), Some(GizmoDrag::Rotate(2)));
        // the default camera looks down on +z: counter-clockwise on screen is positive
        let from = g.centre + Vec2::new(50.0, 0.0);
        let to = g.centre + Vec2::new(0.0, -50.0);
        assert!(g.facing[2]);
        assert!((g.rotation(2, from, to) - std::f32::consts::FRAC_PI_2).abs() < 1e-4);
    }
}
