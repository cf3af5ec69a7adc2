use nalgebra::Quaternion;

use super::{ImageSpace, Method, Point8, check_radius, join, quat};
use crate::{MotionError, Pose};

/// The polar decomposition of Purwar & Ge (2013): with the hyperspherical radius
/// `R`, `D = (t, 2R) / sqrt(4R^2 + |t|^2)`, `G = D q`, `H = D* q`, `X = (G, H)`.
///
/// Back to dual-quaternion coordinates, exactly and linearly:
/// `A = (G + H)/2`, `B = R (G - H)/2` (and back, `G = A + B/R`, `H = A - B/R`); for a data pose that is `D_w (q + eps q0)`.
///
/// ```
/// use motion_core::{Pose, space::{DualQuatSpace, ImageSpace, PolarSpace}};
/// let pose = Pose::try_from_xyzw([0.3, 0., 0., 1.], [1., 2., 3.]).unwrap();
/// let polar = PolarSpace::new(5.0).unwrap();
/// let (dq, back) = (DualQuatSpace.to_image(&pose), polar.to_dual(&polar.to_image(&pose)));
/// let scale = back[3] / dq[3]; // D_w > 0
/// assert!(scale > 0.0 && (back - dq * scale).amax() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarSpace {
    radius: f64,
}

impl PolarSpace {
    /// The space of radius `radius`, which must be positive and finite.
    ///
    /// # Errors
    /// [`MotionError::InvalidRadius`] for a radius that is not positive and finite.
    pub fn new(radius: f64) -> Result<Self, MotionError> {
        Ok(Self {
            radius: check_radius(radius)?,
        })
    }

    /// The hyperspherical radius `R`.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl ImageSpace for PolarSpace {
    fn method(&self) -> Method {
        Method::Polar
    }

    #[inline]
    fn to_image(&self, pose: &Pose) -> Point8 {
        let t = pose.translation();
        let two_r = 2.0 * self.radius;
        let s = 1.0 / (two_r * two_r + t.norm_squared()).sqrt();
        let d = Quaternion::new(two_r * s, t.x * s, t.y * s, t.z * s);
        let q = pose.rotation().into_inner();
        join(&(d * q), &(d.conjugate() * q))
    }

    #[inline]
    fn to_dual(&self, x: &Point8) -> Point8 {
        let (g, h) = (quat(x, 0), quat(x, 1));
        join(&((g + h) * 0.5), &((g - h) * (0.5 * self.radius)))
    }

    /// `G = A + B / R`, `H = A - B / R`.
    #[inline]
    fn from_dual(&self, h: &Point8) -> Point8 {
        let (a, b) = (quat(h, 0), quat(h, 1));
        join(&(a + b / self.radius), &(a - b / self.radius))
    }
}
