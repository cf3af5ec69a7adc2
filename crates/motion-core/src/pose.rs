//! A rigid-body pose: a unit quaternion and a translation.

use nalgebra::{Matrix3, Matrix4, Point3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::error::PoseProblem;
use crate::limits::MIN_QUATERNION_NORM;

/// A rigid-body pose: it maps a body point `p` to `q p q* + t`.
///
/// The quaternion is stored as given (after normalisation), sign included: `q` and
/// `-q` are the same rotation, but hemisphere alignment and the image spaces see the
/// sign. As a matrix the pose is
///
/// ```text
/// | R(q)  t |
/// | 0 0 0 1 |
/// ```
///
/// # Examples
/// ```
/// use motion_core::Pose;
/// let pose = Pose::try_from_xyzw([0.0, 0.0, 1.0, 1.0], [1.0, 2.0, 3.0]).unwrap();
/// // a quarter turn about z, then the translation
/// let p = pose.transform_point([1.0, 0.0, 0.0]);
/// assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 3.0).abs() < 1e-12 && (p[2] - 3.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    rotation: UnitQuaternion<f64>,
    translation: Vector3<f64>,
}

impl Pose {
    /// The identity pose.
    pub fn identity() -> Self {
        Self {
            rotation: UnitQuaternion::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pose from a unit quaternion and a translation.
    pub fn new(rotation: UnitQuaternion<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pose from a quaternion `[x, y, z, w]` (scalar last, any non-zero norm:
    /// it is normalised) and a translation `[x, y, z]`.
    ///
    /// Fails on NaN or infinite numbers and on quaternions of norm below
    /// [`MIN_QUATERNION_NORM`](crate::MIN_QUATERNION_NORM).
    ///
    /// # Errors
    /// [`PoseProblem::NonFinite`] for a NaN or infinite number,
    /// [`PoseProblem::ZeroQuaternion`] for a quaternion of norm below
    /// [`MIN_QUATERNION_NORM`](crate::MIN_QUATERNION_NORM).
    pub fn try_from_xyzw(q: [f64; 4], t: [f64; 3]) -> Result<Self, PoseProblem> {
        Self::unchecked_xyzw(q, t).checked()
    }

    /// A pose holding `q` as it is, neither checked nor normalised: for parsers, which
    /// check a batch of rows at once with [`Pose::checked`], so that the divisions and
    /// square roots of many rows overlap. Until then it is no rigid motion (its
    /// quaternion need not be unit): pass it to nothing else.
    pub fn unchecked_xyzw(q: [f64; 4], t: [f64; 3]) -> Self {
        Self {
            rotation: UnitQuaternion::new_unchecked(Quaternion::new(q[3], q[0], q[1], q[2])),
            translation: Vector3::from(t),
        }
    }

    /// The pose of [`Pose::try_from_xyzw`] for the quaternion and translation this one
    /// holds (as made by [`Pose::unchecked_xyzw`]).
    ///
    /// # Errors
    /// As [`Pose::try_from_xyzw`].
    pub fn checked(&self) -> Result<Self, PoseProblem> {
        let q = self.rotation_xyzw();
        let t = [self.translation.x, self.translation.y, self.translation.z];
        if !q.iter().all(|v| v.is_finite()) {
            return Err(PoseProblem::NonFinite { part: "rotation" });
        }
        if !t.iter().all(|v| v.is_finite()) {
            return Err(PoseProblem::NonFinite {
                part: "translation",
            });
        }
        // scaled by the largest component first, so that huge components do not
        // overflow the norm (nor tiny ones underflow it)
        let largest = q.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        if largest == 0.0 {
            return Err(PoseProblem::ZeroQuaternion { norm: 0.0 });
        }
        let quaternion = Quaternion::new(q[3], q[0], q[1], q[2]) / largest;
        let scaled = quaternion.norm();
        let norm = largest * scaled;
        if norm < MIN_QUATERNION_NORM {
            return Err(PoseProblem::ZeroQuaternion { norm });
        }
        Ok(Self {
            rotation: UnitQuaternion::new_unchecked(quaternion / scaled),
            translation: Vector3::from(t),
        })
    }

    /// A pose from a rotation matrix and a translation, if the matrix is a rotation to
    /// within `tolerance` (largest entry of `R^T R - I`, and `|det R - 1|`).
    ///
    /// On failure returns the deviation and the determinant.
    ///
    /// # Errors
    /// The deviation and the determinant when the matrix is not a rotation to within
    /// `tolerance`, or when a number is NaN or the translation is not finite.
    pub fn try_from_rotation_matrix(
        r: &Matrix3<f64>,
        t: Vector3<f64>,
        tolerance: f64,
    ) -> Result<Self, (f64, f64)> {
        let deviation = (r.transpose() * r - Matrix3::identity()).amax();
        let determinant = r.determinant();
        let finite = t.iter().all(|v| v.is_finite());
        if !(deviation <= tolerance && (determinant - 1.0).abs() <= tolerance && finite) {
            return Err((deviation, determinant));
        }
        // the quaternion of a matrix that is a rotation only to within `tolerance` is
        // unit only to within it too (KITTI's are off by 1e-7): renormalised, or every
        // product of such rotations drifts off the unit sphere
        let mut rotation =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
        rotation.renormalize();
        Ok(Self {
            rotation,
            translation: t,
        })
    }

    /// The rotation.
    pub fn rotation(&self) -> &UnitQuaternion<f64> {
        &self.rotation
    }

    /// The translation.
    pub fn translation(&self) -> &Vector3<f64> {
        &self.translation
    }

    /// The rotation as `[x, y, z, w]`, scalar last.
    pub fn rotation_xyzw(&self) -> [f64; 4] {
        let c = &self.rotation.coords;
        [c[0], c[1], c[2], c[3]]
    }

    /// The same pose with the quaternion's sign flipped (`-q`: the same rotation).
    pub fn with_flipped_sign(&self) -> Self {
        Self {
            rotation: UnitQuaternion::new_unchecked(-self.rotation.into_inner()),
            translation: self.translation,
        }
    }

    /// Maps a body point to the world: `R p + t`.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        let q = self.rotation * Point3::from(p) + self.translation;
        [q.x, q.y, q.z]
    }

    /// Rotates a body vector to the world (no translation): `R v`.
    pub fn transform_vector(&self, v: [f64; 3]) -> [f64; 3] {
        let w = self.rotation * Vector3::from(v);
        [w.x, w.y, w.z]
    }

    /// The homogeneous 4x4 matrix `[[R, t], [0 0 0 1]]`.
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = self.rotation.to_homogeneous();
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// The angle in radians of the rotation from `self` to `other`, in `[0, pi]`,
    /// computed stably as `2 atan2(|vec(r)|, |w(r)|)` with `r = q_self* q_other`.
    pub fn angle_to(&self, other: &Pose) -> f64 {
        rotation_angle(&self.rotation, &other.rotation)
    }

    /// Whether two poses are the same rigid motion, the quaternion modulo sign, to
    /// within `eps` in every component.
    pub fn approx_eq(&self, other: &Pose, eps: f64) -> bool {
        let a = &self.rotation.coords;
        let b = &other.rotation.coords;
        let same_rotation = (a - b).amax() <= eps || (a + b).amax() <= eps;
        same_rotation && (self.translation - other.translation).amax() <= eps
    }
}

impl Default for Pose {
    fn default() -> Self {
        Self::identity()
    }
}

/// The angle of the relative rotation `a* b`, in `[0, pi]`, insensitive to the
/// quaternions' signs.
pub(crate) fn rotation_angle(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let r = a.conjugate().into_inner() * b.into_inner();
    2.0 * r.imag().norm().atan2(r.w.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_holds_rotation_and_translation() {
        let pose = Pose::try_from_xyzw([0.0, 0.0, 1.0, 1.0], [1.0, 2.0, 3.0]).unwrap();
        let m = pose.to_matrix();
        let expected = Matrix4::new(
            0.0, -1.0, 0.0, 1.0, //
            1.0, 0.0, 0.0, 2.0, //
            0.0, 0.0, 1.0, 3.0, //
            0.0, 0.0, 0.0, 1.0,
        );
        assert!((m - expected).amax() < 1e-15, "{m}");
    }

    #[test]
    fn rejects_zero_and_non_finite() {
        assert_eq!(
            Pose::try_from_xyzw([0.0, 0.0, 0.0, 1e-10], [0.0; 3]),
            Err(PoseProblem::ZeroQuaternion { norm: 1e-10 })
        );
        assert_eq!(
            Pose::try_from_xyzw([f64::NAN, 0.0, 0.0, 1.0], [0.0; 3]),
            Err(PoseProblem::NonFinite { part: "rotation" })
        );
        assert_eq!(
            Pose::try_from_xyzw([0.0, 0.0, 0.0, 1.0], [0.0, f64::INFINITY, 0.0]),
            Err(PoseProblem::NonFinite {
                part: "translation"
            })
        );
    }

    #[test]
    fn rotation_matrix_round_trip_and_rejection() {
        let pose = Pose::try_from_xyzw([0.1, -0.2, 0.3, 0.9], [1.0, 0.0, -1.0]).unwrap();
        let m = pose.to_matrix();
        let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into();
        let back = Pose::try_from_rotation_matrix(&r, *pose.translation(), 1e-9).unwrap();
        assert!(back.approx_eq(&pose, 1e-12));
        let sheared = r + Matrix3::new(0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (deviation, _) =
            Pose::try_from_rotation_matrix(&sheared, Vector3::zeros(), 1e-5).unwrap_err();
        assert!(deviation > 1e-4);
        let mirrored = -r;
        assert!(Pose::try_from_rotation_matrix(&mirrored, Vector3::zeros(), 1e-5).is_err());
    }

    #[test]
    fn a_nearly_orthonormal_matrix_gives_a_unit_quaternion() {
        // KITTI's matrices are rotations to about 1e-7: the quaternion must still be
        // unit, or `q^-1 q` of a pose with itself is 1e-7 away from the identity
        let pose = Pose::try_from_xyzw([0.1, -0.2, 0.3, 0.9], [0.0; 3]).unwrap();
        let r: Matrix3<f64> = pose.to_matrix().fixed_view::<3, 3>(0, 0).into();
        let off = r * (1.0 + 2e-7);
        let near = Pose::try_from_rotation_matrix(&off, Vector3::zeros(), 1e-6).unwrap();
        assert!((near.rotation().quaternion().norm() - 1.0).abs() < 1e-15);
        let product = near.rotation().inverse() * near.rotation();
        assert!(product.angle() < 1e-7);
        assert!((product.to_rotation_matrix().matrix().trace() - 3.0).abs() < 1e-14);
    }

    #[test]
    fn angle_is_sign_blind_and_matches_closed_form() {
        let a = Pose::identity();
        let b = Pose::try_from_xyzw([0.0, (0.3f64).sin(), 0.0, (0.3f64).cos()], [0.0; 3]).unwrap();
        assert!((a.angle_to(&b) - 0.6).abs() < 1e-15);
        assert!((a.angle_to(&b.with_flipped_sign()) - 0.6).abs() < 1e-15);
    }
}
