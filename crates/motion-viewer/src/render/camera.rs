//! The orbit camera of the 3D view: orbit, pan, zoom and framing, with glam.

use glam::{Mat3, Mat4, Vec2, Vec3};
use serde::{Deserialize, Serialize};

use glam::camera::rh::{proj::directx::perspective, view::look_at_mat4};

use motion_io::UpAxis;

/// What the 3D view needs of the world's up axis (core's [`UpAxis`], the one the
/// command lines and glTF export use): the grid lies across it and the camera orbits
/// about it.
pub trait UpAxisView {
    /// The label shown in the panel: `+z`, `+y` or `-y`.
    fn label(self) -> &'static str;

    /// The basis whose columns are world "east", "north" and "up": the camera's
    /// z-up orbit coordinates map to world coordinates through it (right-handed).
    fn basis(self) -> Mat3;

    /// The world up vector, in the view's single precision.
    fn up_vec3(self) -> Vec3;
}

impl UpAxisView for UpAxis {
    fn label(self) -> &'static str {
        match self {
            UpAxis::PlusZ => "+z",
            UpAxis::PlusY => "+y",
            UpAxis::MinusY => "-y",
        }
    }

    fn basis(self) -> Mat3 {
        match self {
            UpAxis::PlusZ => Mat3::IDENTITY,
            UpAxis::PlusY => Mat3::from_cols(Vec3::X, Vec3::NEG_Z, Vec3::Y),
            UpAxis::MinusY => Mat3::from_cols(Vec3::X, Vec3::Z, Vec3::NEG_Y),
        }
    }

    fn up_vec3(self) -> Vec3 {
        self.basis().z_axis
    }
}

/// The up axis as the viewer saves it (its state and camera): the variant names
/// `PlusZ`, `PlusY`, `MinusY` it has always written, so saved state keeps loading;
/// core's names (`z`, `y`, `-y`) are read too.
pub(crate) mod saved_up {
    use motion_io::UpAxis;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(rename = "UpAxis")]
    enum Saved {
        #[serde(alias = "z")]
        PlusZ,
        #[serde(alias = "y")]
        PlusY,
        #[serde(alias = "-y")]
        MinusY,
    }

    /// Writes `up` under its saved name.
    ///
    /// # Errors
    /// The serializer's.
    pub(crate) fn serialize<S: Serializer>(up: &UpAxis, s: S) -> Result<S::Ok, S::Error> {
        match up {
            UpAxis::PlusZ => Saved::PlusZ,
            UpAxis::PlusY => Saved::PlusY,
            UpAxis::MinusY => Saved::MinusY,
        }
        .serialize(s)
    }

    /// Reads a saved name or core's.
    ///
    /// # Errors
    /// A name that is neither, or the deserializer's.
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<UpAxis, D::Error> {
        Ok(match Saved::deserialize(d)? {
            Saved::PlusZ => UpAxis::PlusZ,
            Saved::PlusY => UpAxis::PlusY,
            Saved::MinusY => UpAxis::MinusY,
        })
    }
}

/// An orbit camera: a target point, a distance, and two angles about the up axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OrbitCamera {
    /// The point orbited and looked at.
    pub target: Vec3,
    /// Distance from the eye to the target.
    pub distance: f32,
    /// Angle about the up axis, radians.
    pub yaw: f32,
    /// Elevation above the ground plane, radians.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Which way is up.
    #[serde(with = "saved_up")]
    pub up: UpAxis,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: Vec3::ZERO,
            distance: 10.0,
            yaw: (-60f32).to_radians(),
            pitch: 28f32.to_radians(),
            fov_y: 45f32.to_radians(),
            up: UpAxis::PlusZ,
        }
    }
}

/// Largest elevation, short of the pole where the view would flip.
const MAX_PITCH: f32 = 1.55;

impl OrbitCamera {
    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let local = Vec3::new(cp * cy, cp * sy, sp);
        self.target + self.up.basis() * local * self.distance
    }

    /// World-to-view matrix.
    pub fn view(&self) -> Mat4 {
        look_at_mat4(self.eye(), self.target, self.up.up_vec3())
    }

    /// View-to-clip matrix for a viewport of `aspect` = width / height; near and far
    /// planes follow the distance so any scale of data keeps depth precision.
    pub fn projection(&self, aspect: f32, scene_radius: f32) -> Mat4 {
        let near = (self.distance * 0.01).max(1e-5);
        let far = (self.distance + scene_radius.max(self.distance)) * 4.0;
        perspective(self.fov_y, aspect.max(1e-3), near, far)
    }

    /// World-to-clip matrix.
    pub fn view_proj(&self, aspect: f32, scene_radius: f32) -> Mat4 {
        self.projection(aspect, scene_radius) * self.view()
    }

    /// Rotates the view by a mouse drag of `delta` pixels.
    pub fn orbit(&mut self, delta: Vec2) {
        self.yaw -= delta.x * 0.008;
        self.pitch = (self.pitch + delta.y * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target with a drag of `delta` pixels in a viewport `height` pixels high,
    /// so the point under the cursor follows it.
    pub fn pan(&mut self, delta: Vec2, height: f32) {
        let per_pixel = 2.0 * self.distance * (self.fov_y * 0.5).tan() / height.max(1.0);
        let forward = (self.target - self.eye()).normalize_or_zero();
        let right = forward.cross(self.up.up_vec3()).normalize_or_zero();
        let up = right.cross(forward);
        self.target += (-right * delta.x + up * delta.y) * per_pixel;
    }

    /// Zooms by a scroll of `amount` points (positive: closer).
    pub fn zoom(&mut self, amount: f32) {
        self.distance = (self.distance * (-amount * 0.002).exp()).clamp(1e-4, 1e9);
    }

    /// Points the camera at the box `min..max` so all of it is in view in a viewport
    /// of `aspect`, keeping the viewing direction.
    pub fn frame(&mut self, min: Vec3, max: Vec3, aspect: f32) {
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { min.x } else { max.x },
                    if i & 2 == 0 { min.y } else { max.y },
                    if i & 4 == 0 { min.z } else { max.z },
                )
            })
            .collect();
        self.frame_points(&corners, aspect);
    }

    /// Points the camera at `points` so all of them are in view in a viewport of
    /// `aspect`, keeping the viewing direction: tighter than framing their box.
    pub fn frame_points(&mut self, points: &[Vec3], aspect: f32) {
        let Some(first) = points.iter().copied().find(|p| p.is_finite()) else {
            return;
        };
        let (mut lo, mut hi) = (first, first);
        for p in points.iter().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        // The eye direction does not depend on target or distance.
        self.target = (lo + hi) * 0.5;
        self.distance = radius;
        let back = (self.eye() - self.target).normalize_or(Vec3::Z);
        let right = self.up.up_vec3().cross(back).normalize_or(Vec3::X);
        let up = back.cross(right);
        // Centre the points across the view, then back off until every one is inside.
        let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for p in points.iter().filter(|p| p.is_finite()) {
            let d = *p - self.target;
            let (x, y) = (d.dot(right), d.dot(up));
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        self.target += right * (x0 + x1) * 0.5 + up * (y0 + y1) * 0.5;
        let tan_v = (self.fov_y * 0.5).tan();
        let tan_h = tan_v * aspect.max(1e-3);
        let mut distance: f32 = 0.0;
        for p in points.iter().filter(|p| p.is_finite()) {
            let d = *p - self.target;
            let (x, y, z) = (d.dot(right), d.dot(up), d.dot(back));
            distance = distance.max(z + x.abs() / tan_h).max(z + y.abs() / tan_v);
        }
        self.distance = (distance * 1.06).max(radius * 0.1);
    }

    /// Projects a world point to pixels in a `size` viewport (origin top left), or
    /// `None` when it is behind the eye.
    pub fn project(&self, point: Vec3, size: Vec2, scene_radius: f32) -> Option<Vec2> {
        let clip = self.view_proj(size.x / size.y.max(1.0), scene_radius) * point.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(Vec2::new(
            (ndc.x * 0.5 + 0.5) * size.x,
            (0.5 - ndc.y * 0.5) * size.y,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_the_centre_and_up_points_up() {
        for up in UpAxis::ALL {
            let camera = OrbitCamera {
                up,
                ..Default::default()
            };
            let size = Vec2::new(400.0, 300.0);
            let centre = camera.project(Vec3::ZERO, size, 1.0).unwrap();
            assert!((centre - size / 2.0).length() < 1e-3, "{up:?}");
            let above = camera.project(up.up_vec3(), size, 1.0).unwrap();
            assert!(above.y < centre.y, "{up:?}: up must point up the screen");
        }
    }

    #[test]
    fn framing_keeps_every_corner_in_view() {
        let mut camera = OrbitCamera::default();
        let (min, max) = (Vec3::new(-3.0, 10.0, -1.0), Vec3::new(7.0, 18.0, 4.0));
        let size = Vec2::new(640.0, 360.0);
        camera.frame(min, max, size.x / size.y);
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            );
            let p = camera.project(corner, size, 10.0).unwrap();
            assert!(
                p.x >= 0.0 && p.x <= size.x && p.y >= 0.0 && p.y <= size.y,
                "{p}"
            );
        }
    }

    #[test]
    fn pan_moves_the_target_with_the_cursor() {
        let mut camera = OrbitCamera::default();
        let size = Vec2::new(400.0, 400.0);
        let point = Vec3::ZERO;
        let before = camera.project(point, size, 1.0).unwrap();
        camera.pan(Vec2::new(30.0, 0.0), size.y);
        let after = camera.project(point, size, 1.0).unwrap();
        assert!(
            (after.x - before.x - 30.0).abs() < 0.5,
            "{before} -> {after}"
        );
    }
}
