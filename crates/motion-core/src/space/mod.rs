//! Image spaces: each method turns a pose into a point of R^8, runs the B-spline
//! machinery there, and maps curve points back to dual-quaternion coordinates.
//!
//! A new representation is one new type implementing [`ImageSpace`].

mod dual_quat;
mod polar;

use std::fmt;
use std::str::FromStr;

use nalgebra::{Quaternion, SVector, Vector3};
use rayon::prelude::*;

pub use dual_quat::DualQuatSpace;
pub use polar::PolarSpace;

use crate::{MotionError, Pose};

/// A point of R^8: two quaternions, each stored `(x, y, z, w)`, scalar last.
///
/// In dual-quaternion coordinates the first four are the real part `A`, the last
/// four the dual part `B`.
pub type Point8 = SVector<f64, 8>;

/// A representation of poses as points of R^8.
///
/// [`to_dual`](ImageSpace::to_dual) must be *linear*: then the B-spline curve maps
/// to a B-spline curve in dual-quaternion coordinates, and the motion stays
/// rational (docs/math.md §5).
pub trait ImageSpace: fmt::Debug + Send + Sync {
    /// The method this space implements.
    fn method(&self) -> Method;

    /// The image of a pose.
    fn to_image(&self, pose: &Pose) -> Point8;

    /// The linear map `L` from image coordinates to dual-quaternion coordinates `(A, B)`.
    fn to_dual(&self, x: &Point8) -> Point8;

    /// The inverse `L^-1` of [`to_dual`](ImageSpace::to_dual): a point in
    /// dual-quaternion coordinates `(A, B)` back into image coordinates
    /// (docs/math.md §2), so that `from_dual(to_dual(x)) = x` for every point, on the
    /// Study quadric or not.
    ///
    /// ```
    /// use motion_core::{Point8, space::{ImageSpace, PolarSpace}};
    /// let polar = PolarSpace::new(2.0).unwrap();
    /// let x = Point8::from([1., 2., 3., 4., 5., 6., 7., 8.]);
    /// assert!((polar.from_dual(&polar.to_dual(&x)) - x).amax() < 1e-12);
    /// ```
    // the inverse of `to_dual`, named to pair with it; it needs the space (its radius)
    #[allow(clippy::wrong_self_convention)]
    fn from_dual(&self, h: &Point8) -> Point8;

    /// The image point `x` moved by the rigid displacement `by` (`p -> R p + tau`),
    /// applied in dual-quaternion coordinates as the product `M h` (docs/math.md §12):
    /// with `M = (m, m0)`, `m0 = 1/2 tau m`, and `L(x) = (A, B)`, the result is
    /// `L^-1 (m A, m B + m0 A)`. The pose of the result is `by` after the pose of `x`
    /// exactly, whether or not `x` lies on the Study quadric, and scaling `x` scales the
    /// result (a weight stays a weight).
    ///
    /// ```
    /// use motion_core::{Pose, space::{DualQuatSpace, ImageSpace}};
    /// use motion_core::nalgebra::{UnitQuaternion, Vector3};
    /// let pose = Pose::try_from_xyzw([0., 0., 0., 1.], [1., 0., 0.]).unwrap();
    /// let turn = Pose::new(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2), Vector3::new(0., 0., 2.));
    /// let moved = DualQuatSpace.displaced(&DualQuatSpace.to_image(&pose), &turn);
    /// // the origin (1, 0, 0) turns to (0, 1, 0), then rises by 2
    /// let want = Pose::new(*turn.rotation(), Vector3::new(0., 1., 2.));
    /// assert!((moved - DualQuatSpace.to_image(&want)).amax() < 1e-12);
    /// ```
    fn displaced(&self, x: &Point8, by: &Pose) -> Point8 {
        let h = self.to_dual(x);
        let (a, b) = (quat(&h, 0), quat(&h, 1));
        let m = by.rotation().into_inner();
        let m0 = pure(by.translation()) * m * 0.5;
        self.from_dual(&join(&(m * a), &(m * b + m0 * a)))
    }
}

/// The two methods (docs/math.md §2): B-splines on dual quaternions or on their polar
/// decomposition (double quaternions).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum Method {
    /// Dual quaternions `(q, 1/2 t q)`.
    #[default]
    #[serde(rename = "dq")]
    DualQuat,
    /// Polar decomposition into the double quaternion `(D q, D* q)`.
    #[serde(rename = "polar")]
    Polar,
}

impl Method {
    /// Both methods, in display order.
    pub const ALL: [Method; 2] = [Method::DualQuat, Method::Polar];

    /// The short name used on command lines and in files: `dq` or `polar`.
    pub fn name(self) -> &'static str {
        match self {
            Method::DualQuat => "dq",
            Method::Polar => "polar",
        }
    }

    /// The image space of this method, with the hyperspherical radius `radius`
    /// (used by `polar` only).
    ///
    /// # Errors
    /// [`MotionError::InvalidRadius`] for the polar method with a radius that is not
    /// positive and finite.
    pub fn space(self, radius: f64) -> Result<Box<dyn ImageSpace>, MotionError> {
        Ok(match self {
            Method::DualQuat => Box::new(DualQuatSpace),
            Method::Polar => Box::new(PolarSpace::new(radius)?),
        })
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "dq" => Ok(Method::DualQuat),
            "polar" => Ok(Method::Polar),
            _ => Err(format!("unknown method `{s}`: choose dq or polar")),
        }
    }
}

/// The automatic hyperspherical radius `R = 24 L / pi`, `L` the largest absolute
/// translation component over all poses; `1` when every translation is zero.
///
/// ```
/// use motion_core::{Pose, space::auto_radius};
/// let poses = [Pose::identity(), Pose::try_from_xyzw([0., 0., 0., 1.], [0., -3., 1.]).unwrap()];
/// assert!((auto_radius(&poses) - 72.0 / std::f64::consts::PI).abs() < 1e-12);
/// ```
pub fn auto_radius(poses: &[Pose]) -> f64 {
    let l = poses
        .iter()
        .map(|p| p.translation().amax())
        .fold(0.0, f64::max);
    if l > 0.0 {
        24.0 * l / std::f64::consts::PI
    } else {
        1.0
    }
}

/// Checks a user-given radius: positive and finite.
///
/// # Errors
/// [`MotionError::InvalidRadius`] for a radius that is not positive and finite.
pub fn check_radius(radius: f64) -> Result<f64, MotionError> {
    if radius.is_finite() && radius > 0.0 {
        Ok(radius)
    } else {
        Err(MotionError::InvalidRadius { value: radius })
    }
}

/// Hemisphere alignment (docs/math.md §1): for `k = 1..m`, flip `q_k` when
/// `q_k . q_(k-1) < 0`, comparing with the already aligned `q_(k-1)`.
///
/// Returns, per pose, whether its quaternion is flipped.
///
/// ```
/// use motion_core::{Pose, space::alignment_flips};
/// let a = Pose::identity();
/// let b = a.with_flipped_sign();
/// assert_eq!(alignment_flips(&[a, b, a]), vec![false, true, false]);
/// ```
pub fn alignment_flips(poses: &[Pose]) -> Vec<bool> {
    // The aligned q_(k-1) is +-q_(k-1), so q_k flips exactly when an odd number of the
    // raw products q_j . q_(j-1), j <= k, are negative: a prefix XOR of signs that are
    // computed independently.
    let mut flips: Vec<bool> = (0..poses.len())
        .into_par_iter()
        .with_min_len(1 << 14)
        .map(|k| {
            k > 0
                && poses[k]
                    .rotation()
                    .coords
                    .dot(&poses[k - 1].rotation().coords)
                    < 0.0
        })
        .collect();
    let mut flip = false;
    for f in &mut flips {
        flip ^= *f;
        *f = flip;
    }
    flips
}

/// A quaternion from the first (`half = 0`) or second (`half = 1`) half of a point.
#[inline]
pub(crate) fn quat(x: &Point8, half: usize) -> Quaternion<f64> {
    let o = 4 * half;
    Quaternion::new(x[o + 3], x[o], x[o + 1], x[o + 2])
}

/// Joins two quaternions into a point.
#[inline]
pub(crate) fn join(a: &Quaternion<f64>, b: &Quaternion<f64>) -> Point8 {
    let (a, b) = (&a.coords, &b.coords);
    Point8::from([a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]])
}

/// The pure quaternion of a vector.
#[inline]
pub(crate) fn pure(v: &Vector3<f64>) -> Quaternion<f64> {
    Quaternion::from_imag(*v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
        }
        assert!(
            "dual"
                .parse::<Method>()
                .unwrap_err()
                .contains("dq or polar")
        );
    }

    /// The pose of a homogeneous point `(A, B)` by docs/math.md §5: rotation `A / |A|`,
    /// translation `2 vec(B A*) / (A . A)`.
    fn pose_of(h: &Point8) -> Pose {
        let (a, b) = (quat(h, 0), quat(h, 1));
        let t = (b * a.conjugate()).imag() * (2.0 / a.norm_squared());
        Pose::new(nalgebra::UnitQuaternion::from_quaternion(a), t)
    }

    /// Points of both kinds: images of poses, with weights, and blends off the quadric.
    fn points(space: &dyn ImageSpace) -> Vec<Point8> {
        let a = Pose::try_from_xyzw([0.1, 0.2, 0.3, 0.9], [1.0, -2.0, 0.5]).unwrap();
        let b = Pose::try_from_xyzw([0.7, 0.0, -0.2, 0.4], [-3.0, 0.0, 2.0]).unwrap();
        let (x, y) = (space.to_image(&a), space.to_image(&b));
        vec![x, y * 2.5, x * 0.3 + y * 0.7]
    }

    #[test]
    fn from_dual_inverts_to_dual_in_both_spaces() {
        for method in Method::ALL {
            let space = method.space(1.7).unwrap();
            for x in points(space.as_ref()) {
                let back = space.from_dual(&space.to_dual(&x));
                assert!((back - x).amax() < 1e-12, "{method}: {back} vs {x}");
                let h = space.to_dual(&x);
                assert!((space.to_dual(&space.from_dual(&h)) - h).amax() < 1e-12);
            }
        }
        // polar by hand: A = (G + H)/2, B = R (G - H)/2 with R = 2, G = 1, H = -1 (w)
        let polar = PolarSpace::new(2.0).unwrap();
        let h = Point8::from([0., 0., 0., 0., 0., 0., 0., 2.]);
        assert_eq!(
            polar.from_dual(&h),
            Point8::from([0., 0., 0., 1., 0., 0., 0., -1.])
        );
    }

    #[test]
    fn a_displaced_point_has_the_displacement_after_its_pose() {
        let by = Pose::try_from_xyzw([0.0, 0.6, 0.0, 0.8], [0.5, -1.0, 2.0]).unwrap();
        for method in Method::ALL {
            let space = method.space(1.7).unwrap();
            let points = points(space.as_ref());
            // the blend is off the Study quadric A . B = 0: the product still moves it
            let blend = space.to_dual(&points[2]);
            assert!(quat(&blend, 0).coords.dot(&quat(&blend, 1).coords).abs() > 1e-3);
            for x in points {
                let before = pose_of(&space.to_dual(&x));
                let moved = space.displaced(&x, &by);
                let after = pose_of(&space.to_dual(&moved));
                let want = Pose::new(
                    by.rotation() * before.rotation(),
                    by.rotation() * before.translation() + by.translation(),
                );
                assert!(
                    after.approx_eq(&want, 1e-12),
                    "{method}: {after:?} vs {want:?}"
                );
                // linear: a weight stays a weight
                assert!((space.displaced(&(x * 3.0), &by) - moved * 3.0).amax() < 1e-12);
            }
            // the identity moves nothing
            let x = space.to_image(&by);
            assert!((space.displaced(&x, &Pose::identity()) - x).amax() < 1e-15);
        }
    }

    #[test]
    fn radius_defaults_to_one_without_translation() {
        assert_eq!(auto_radius(&[Pose::identity(), Pose::identity()]), 1.0);
        assert!(check_radius(0.0).is_err());
        assert!(check_radius(-1.0).is_err());
        assert!(check_radius(f64::NAN).is_err());
        assert_eq!(check_radius(2.5).unwrap(), 2.5);
    }

    #[test]
    fn prefix_alignment_matches_the_sequential_rule() {
        // the rule as docs/math.md §1 states it, one pose after the other
        let sequential = |poses: &[Pose]| {
            let mut out = Vec::new();
            let mut previous: Option<nalgebra::Vector4<f64>> = None;
            for p in poses {
                let mut q = p.rotation().coords;
                let flip = previous.is_some_and(|r| q.dot(&r) < 0.0);
                if flip {
                    q = -q;
                }
                out.push(flip);
                previous = Some(q);
            }
            out
        };
        let poses: Vec<Pose> = (0..50_000)
            .map(|k| {
                let a = k as f64 * 0.37;
                let q = [
                    a.sin(),
                    (1.3 * a).cos(),
                    0.2,
                    if k % 7 == 0 { -1.0 } else { 0.5 },
                ];
                Pose::try_from_xyzw(q, [0.0; 3]).unwrap()
            })
            .collect();
        assert_eq!(alignment_flips(&poses), sequential(&poses));
    }

    #[test]
    fn alignment_compares_with_the_aligned_predecessor() {
        // b is 100 degrees from a; c = -b. After flipping nothing at b, c must flip.
        let a = Pose::identity();
        let half = 50f64.to_radians();
        let b = Pose::try_from_xyzw([half.sin(), 0.0, 0.0, half.cos()], [0.0; 3]).unwrap();
        let flips = alignment_flips(&[a, b.with_flipped_sign(), b]);
        assert_eq!(flips, vec![false, true, false]);
    }
}
