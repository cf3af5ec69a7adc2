//! The refined control-point motion as a job computes it: its curve kept exactly
//! (knots, control points in the method's image space, weights), since the points
//! knot insertion makes are in general not weighted poses (docs/math.md §12). The
//! math is core's; the app's side (the control net, its edits) is in `refine`.

use motion_core::bspline::BSplineCurve;
use motion_core::{Method, Motion, MotionError, Pose};

/// A refined control-point motion: its curve, in the method's image space.
#[derive(Debug, Clone, PartialEq)]
pub struct RefinedCurve {
    /// Knots, control points `P_i` and weights `w_i`.
    pub curve: BSplineCurve,
    /// The image space of the control points.
    pub method: Method,
    /// The hyperspherical radius (polar).
    pub radius: f64,
}

impl RefinedCurve {
    /// The curve of `motion`.
    pub fn of(motion: &Motion) -> Self {
        Self {
            curve: motion.curve().clone(),
            method: motion.method(),
            radius: motion.radius(),
        }
    }

    /// The motion of the curve.
    ///
    /// # Errors
    /// [`MotionError::InvalidRadius`] for an invalid radius (never for a curve made
    /// from a motion).
    pub fn motion(&self) -> Result<Motion, MotionError> {
        let space = self.method.space(self.radius)?;
        Ok(Motion::new(self.curve.clone(), space.as_ref(), self.radius))
    }

    /// The same curve with control point `index` moved by the rigid displacement `by`
    /// (`x -> R x + tau`, world), its weight kept ([`Motion::with_control_displaced`]);
    /// `None` for an index past the last control point.
    pub fn displaced(&self, index: usize, by: &Pose) -> Option<Self> {
        let moved = self.motion().ok()?.with_control_displaced(index, by)?;
        Some(Self::of(&moved))
    }

    /// The index of the control point whose Greville abscissa is nearest `u`
    /// ([`KnotVector::nearest_greville`](motion_core::bspline::KnotVector::nearest_greville)):
    /// the one that shapes the motion most there.
    pub fn nearest_control(&self, u: f64) -> usize {
        self.curve.knots().nearest_greville(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::Point8;
    use motion_core::design::{ControlOptions, control_motion};
    use motion_core::nalgebra::{Quaternion, UnitQuaternion, Vector3};

    fn curve(method: Method) -> RefinedCurve {
        let poses = [
            Pose::identity(),
            Pose::try_from_xyzw([0., 0., 1., 1.], [2., 0., 0.]).unwrap(),
            Pose::try_from_xyzw([0., 1., 1., 1.], [2., 3., 0.]).unwrap(),
            Pose::try_from_xyzw([1., 0., 0., 2.], [0., 3., 1.]).unwrap(),
        ];
        let options = ControlOptions {
            degree: 2,
            method,
            radius: Some(1.5),
            weights: Some(vec![1.0, 2.0, 0.5, 1.0]),
            ..Default::default()
        };
        let motion = control_motion(&poses, &options).unwrap().motion;
        RefinedCurve::of(&motion.insert_knots(&[0.3]).unwrap())
    }

    /// The quaternion of half `half` of a point (`x y z w` each).
    fn quat(x: &Point8, half: usize) -> Quaternion<f64> {
        let o = 4 * half;
        Quaternion::new(x[o + 3], x[o], x[o + 1], x[o + 2])
    }

    #[test]
    fn inserted_points_are_not_weighted_poses_so_the_curve_is_kept() {
        for method in Method::ALL {
            let c = curve(method);
            let space = method.space(c.radius).unwrap();
            let motion = c.motion().unwrap();
            // some new homogeneous point is off the Study quadric A . B = 0
            let off = c
                .curve
                .control_points()
                .iter()
                .map(|p| {
                    let d = space.to_dual(p);
                    let (a, b) = (quat(&d, 0), quat(&d, 1));
                    a.coords.dot(&b.coords).abs() / a.norm_squared()
                })
                .fold(0.0, f64::max);
            assert!(off > 1e-3, "{method}: {off}");
            // L^-1 undoes L
            for p in c.curve.control_points() {
                assert!((space.from_dual(&space.to_dual(p)) - p).norm() < 1e-12);
            }
            assert_eq!(motion.control_poses().len(), 5);
        }
    }

    #[test]
    fn a_displacement_moves_the_control_pose_exactly_and_only_it() {
        for method in Method::ALL {
            let c = curve(method);
            let before = c.motion().unwrap().control_poses();
            let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7);
            let tau = Vector3::new(0.5, -1.0, 2.0);
            for index in 0..before.len() {
                let moved = c.displaced(index, &Pose::new(r, tau)).unwrap();
                let after = moved.motion().unwrap().control_poses();
                let want = before[index].unwrap();
                let want = Pose::new(r * want.rotation(), r * want.translation() + tau);
                assert!(
                    after[index].unwrap().approx_eq(&want, 1e-9),
                    "{method} {index}"
                );
                for j in (0..before.len()).filter(|&j| j != index) {
                    assert_eq!(after[j], before[j]);
                }
                assert_eq!(moved.curve.weights(), c.curve.weights());
            }
            assert_eq!(c.displaced(before.len(), &Pose::new(r, tau)), None);
        }
    }

    #[test]
    fn the_nearest_control_point_is_by_greville_abscissa() {
        // degree 2 on 0,0,0,.3,.5,1,1,1: abscissae 0, .15, .4, .75, 1
        let c = curve(Method::DualQuat);
        assert_eq!(c.curve.knots().as_slice().len(), 8);
        assert_eq!(c.nearest_control(0.0), 0);
        assert_eq!(c.nearest_control(0.2), 1);
        assert_eq!(c.nearest_control(0.45), 2);
        assert_eq!(c.nearest_control(0.8), 3);
        assert_eq!(c.nearest_control(1.0), 4);
    }
}
