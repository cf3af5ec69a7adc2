use super::{ImageSpace, Method, Point8, join, pure};
use crate::Pose;

/// Dual quaternions: a pose `(q, t)` is `X = (q, q0)` with `q0 = 1/2 t q`, the dual
/// quaternion `q + eps q0`. Its map to dual-quaternion coordinates is the identity.
///
/// ```
/// use motion_core::{Pose, space::{DualQuatSpace, ImageSpace}};
/// let pose = Pose::try_from_xyzw([0., 0., 0., 1.], [2., 0., 0.]).unwrap();
/// let x = DualQuatSpace.to_image(&pose);
/// assert_eq!(x.as_slice(), &[0., 0., 0., 1., 1., 0., 0., 0.]);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DualQuatSpace;

impl ImageSpace for DualQuatSpace {
    fn method(&self) -> Method {
        Method::DualQuat
    }

    #[inline]
    fn to_image(&self, pose: &Pose) -> Point8 {
        let q = pose.rotation().into_inner();
        let q0 = pure(pose.translation()) * q * 0.5;
        join(&q, &q0)
    }

    #[inline]
    fn to_dual(&self, x: &Point8) -> Point8 {
        *x
    }

    #[inline]
    fn from_dual(&self, h: &Point8) -> Point8 {
        *h
    }
}
