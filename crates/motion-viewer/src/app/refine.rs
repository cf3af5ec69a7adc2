//! Knot insertion in the control-point motion (docs/math.md §12): the motion becomes a
//! stored curve with more control points, each editable as a pose.
//!
//! The poses as control points give the homogeneous points `w_i X(pose_i)`, which lie
//! on the Study quadric `A . B = 0` (dual-quaternion coordinates). Insertion replaces
//! `p - s` of them by convex combinations of neighbours, and those are in general **not**
//! on it (for two points, `A . B` of `a X_1 + b X_2` is `(ab / 2) (t_1 - t_2) .
//! vec(q_2 q_1*)`), so they are not weighted poses in either method; with polar the pair
//! `(G, H)` also loses `|G| = |H|`. Rounding such a point to its pose would change the
//! motion. The refined motion is therefore kept exactly, as its curve (knots, control
//! points in the method's image space, weights): inserting changes no sampled matrix.
//!
//! A control pose is edited by a rigid displacement `M` applied to its homogeneous point
//! in dual-quaternion coordinates, `h' = M h` (the dual-quaternion product). The pose of
//! `h'` is `M` after the pose of `h` exactly, whether or not `h` is on the quadric (§12:
//! `M = (m, m0)`, `h = (A, B)`, `M h = (m A, m B + m0 A)` gives rotation `m A / |A|` and
//! translation `R(m) t + tau`), and the weight stays.

use std::sync::Arc;

use motion_core::bspline::BSplineCurve;
use motion_core::design::ControlOptions;
use motion_core::nalgebra::{Quaternion, UnitQuaternion, Vector3};
use motion_core::{Method, Motion, MotionError, Point8, Pose};

use super::ViewerApp;
use super::compute::{DesignJob, JobSpec};
use crate::error::ViewerError;
use crate::layers::MotionKind;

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
    /// The motion of the curve.
    ///
    /// # Errors
    /// An invalid radius (never for a curve made from a motion).
    pub fn motion(&self) -> Result<Motion, MotionError> {
        let space = self.method.space(self.radius)?;
        Ok(Motion::new(self.curve.clone(), space.as_ref(), self.radius))
    }

    /// The same curve with control point `index` moved by the rigid displacement
    /// `(rotation, translation)` (`x -> R x + tau`), its weight kept.
    pub fn displaced(
        &self,
        index: usize,
        rotation: UnitQuaternion<f64>,
        translation: Vector3<f64>,
    ) -> Option<Self> {
        let point = self.curve.control_points().get(index)?;
        let dual = self.image_to_dual(point);
        let (a, b) = (quat(&dual, 0), quat(&dual, 1));
        let m = rotation.into_inner();
        let m0 = Quaternion::from_imag(translation * 0.5) * m;
        let moved = self.dual_to_image(&join(&(m * a), &(m * b + m0 * a)));
        let mut points = self.curve.control_points().to_vec();
        points[index] = moved;
        let curve = BSplineCurve::new(
            self.curve.knots().clone(),
            points,
            Some(self.curve.weights().to_vec()),
        )
        .ok()?;
        Some(Self { curve, ..*self })
    }

    /// `L`: image coordinates to dual-quaternion coordinates (docs/math.md §2).
    fn image_to_dual(&self, x: &Point8) -> Point8 {
        match self.method {
            Method::DualQuat => *x,
            Method::Polar => {
                let (g, h) = (quat(x, 0), quat(x, 1));
                join(&((g + h) * 0.5), &((g - h) * (0.5 * self.radius)))
            }
        }
    }

    /// `L^-1`: `G = A + B / R`, `H = A - B / R` for polar (docs/math.md §2).
    fn dual_to_image(&self, x: &Point8) -> Point8 {
        match self.method {
            Method::DualQuat => *x,
            Method::Polar => {
                let (a, b) = (quat(x, 0), quat(x, 1));
                join(&(a + b / self.radius), &(a - b / self.radius))
            }
        }
    }

    /// The index of the control point whose Greville abscissa
    /// `(u_(i+1) + .. + u_(i+p)) / p` is nearest `u`: the one that shapes the motion
    /// most there.
    pub fn nearest_control(&self, u: f64) -> usize {
        let knots = self.curve.knots();
        let (p, values) = (knots.degree(), knots.as_slice());
        (0..knots.control_count())
            .min_by(|&a, &b| {
                let g = |i: usize| values[i + 1..=i + p].iter().sum::<f64>() / p as f64;
                (g(a) - u).abs().total_cmp(&(g(b) - u).abs())
            })
            .unwrap_or(0)
    }
}

/// The quaternion of half `half` of a point (`x y z w` each).
fn quat(x: &Point8, half: usize) -> Quaternion<f64> {
    let o = 4 * half;
    Quaternion::new(x[o + 3], x[o], x[o + 1], x[o + 2])
}

fn join(a: &Quaternion<f64>, b: &Quaternion<f64>) -> Point8 {
    let (a, b) = (&a.coords, &b.coords);
    Point8::from([a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]])
}

/// The control-point motion with inserted knots, and what it refined.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlNet {
    /// The pose version and options of the control-point motion it refined: when
    /// either changes, the poses are the control points again.
    pub base: (u64, ControlOptions),
    /// The refined curve (shared with the jobs computing it).
    pub curve: Arc<RefinedCurve>,
    /// The knots inserted, in order.
    pub inserted: Vec<f64>,
}

impl ViewerApp {
    /// The refined control-point motion, while it refines the current one.
    pub fn control_net(&self) -> Option<&ControlNet> {
        self.net.as_ref()
    }

    /// The spec of the control-point motion from the settings alone.
    fn base_control(&self) -> Option<(u64, ControlOptions)> {
        let spec = JobSpec::new(
            MotionKind::BSpline,
            &self.settings,
            self.doc.poses.len(),
            self.doc.timestamps().is_some(),
            self.doc.version,
        );
        Some((spec.poses_version, spec.control_options()?.clone()))
    }

    /// Drops the refinement once the poses or the control-point options change.
    pub(crate) fn drop_stale_net(&mut self) {
        if let Some(net) = &self.net
            && self.base_control().as_ref() != Some(&net.base)
        {
            self.net = None;
            self.selected_control = None;
        }
    }

    /// The control-point motion's job: the refined curve while there is one.
    pub(crate) fn refined_job(&self) -> Option<DesignJob> {
        let net = self.net.as_ref()?;
        (self.base_control().as_ref() == Some(&net.base))
            .then(|| DesignJob::Refined(net.curve.clone()))
    }

    /// Why a knot cannot be inserted at the playback position now, if it cannot.
    pub fn knot_insertion_blocked(&self) -> Option<String> {
        let Some(result) = self.motion(MotionKind::BSpline) else {
            return Some("show the control-point motion to insert a knot into it".to_owned());
        };
        let u = self.playback.u;
        if !(u > 0.0 && u < 1.0) {
            return Some("move playback inside (0, 1) to insert a knot there".to_owned());
        }
        let knots = result.design.motion.curve().knots();
        let p = knots.degree();
        let multiplicity = knots.as_slice().iter().filter(|&&k| k == u).count();
        (multiplicity >= p).then(|| {
            format!("u = {u} is already a knot {multiplicity} times, the most degree {p} allows")
        })
    }

    /// Inserts a knot into the control-point motion at the playback parameter and
    /// selects the control pose it shapes most; the motion stays the same.
    ///
    /// # Errors
    /// The message to show: why no knot can be inserted there.
    pub fn insert_knot_at_playback(&mut self) -> Result<String, ViewerError> {
        let blocked = |why: &str| ViewerError::KnotInsertion(why.to_owned());
        if let Some(why) = self.knot_insertion_blocked() {
            return Err(ViewerError::KnotInsertion(why));
        }
        let base = self
            .base_control()
            .ok_or_else(|| blocked("the control-point motion has no valid options"))?;
        let result = self
            .motion(MotionKind::BSpline)
            .ok_or_else(|| blocked("the control-point motion is not computed"))?;
        if result.spec != self.spec(MotionKind::BSpline) {
            return Err(blocked("the control-point motion is still being computed"));
        }
        let u = self.playback.u;
        let motion = &result.design.motion;
        let refined = motion.insert_knots(&[u])?;
        let curve = RefinedCurve {
            curve: refined.curve().clone(),
            method: motion.method(),
            radius: motion.radius(),
        };
        let selected = curve.nearest_control(u);
        let mut inserted = self.net.take().map(|n| n.inserted).unwrap_or_default();
        inserted.push(u);
        let count = curve.curve.control_points().len();
        self.net = Some(ControlNet {
            base,
            curve: Arc::new(curve),
            inserted,
        });
        self.selected = None;
        self.selected_control = Some(selected);
        Ok(format!(
            "inserted the knot u = {u:.4}: {count} control poses, the same motion"
        ))
    }

    /// Goes back to the poses as control points.
    pub fn reset_control_net(&mut self) {
        self.net = None;
        self.selected_control = None;
    }

    /// Control pose `index` of the refined motion (its homogeneous point's pose).
    pub fn control_pose(&self, index: usize) -> Option<Pose> {
        let motion = self.net.as_ref()?.curve.motion().ok()?;
        motion.control_poses().get(index).copied().flatten()
    }

    /// Every control pose of the refined motion (empty without one).
    pub fn refined_control_poses(&self) -> Vec<Pose> {
        self.net
            .as_ref()
            .and_then(|n| n.curve.motion().ok())
            .map(|m| m.control_poses().into_iter().flatten().collect())
            .unwrap_or_default()
    }

    /// Moves control pose `index` by the rigid displacement `x -> R x + tau`.
    pub fn displace_control(
        &mut self,
        index: usize,
        rotation: UnitQuaternion<f64>,
        translation: Vector3<f64>,
    ) {
        let Some(net) = &mut self.net else {
            return;
        };
        if let Some(moved) = net.curve.displaced(index, rotation, translation) {
            net.curve = Arc::new(moved);
        }
    }

    /// Moves control pose `index` by `delta` in world coordinates.
    pub fn translate_control(&mut self, index: usize, delta: [f64; 3]) {
        self.displace_control(index, UnitQuaternion::identity(), Vector3::from(delta));
    }

    /// Turns control pose `index` by `angle` radians about world axis `axis` through
    /// its origin.
    pub fn rotate_control(&mut self, index: usize, axis: usize, angle: f64) {
        let Some(pose) = self.control_pose(index) else {
            return;
        };
        let r = UnitQuaternion::from_axis_angle(&Vector3::ith_axis(axis.min(2)), angle);
        let c = pose.translation();
        // about the pose's origin c: x -> R (x - c) + c
        self.displace_control(index, r, c - r * c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::design::control_motion;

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
        let refined = motion.insert_knots(&[0.3]).unwrap();
        RefinedCurve {
            curve: refined.curve().clone(),
            method,
            radius: 1.5,
        }
    }

    #[test]
    fn inserted_points_are_not_weighted_poses_so_the_curve_is_kept() {
        for method in Method::ALL {
            let c = curve(method);
            let motion = c.motion().unwrap();
            // some new homogeneous point is off the Study quadric A . B = 0
            let off = c
                .curve
                .control_points()
                .iter()
                .map(|p| {
                    let d = c.image_to_dual(p);
                    let (a, b) = (quat(&d, 0), quat(&d, 1));
                    a.coords.dot(&b.coords).abs() / a.norm_squared()
                })
                .fold(0.0, f64::max);
            assert!(off > 1e-3, "{method}: {off}");
            // L^-1 undoes L
            for p in c.curve.control_points() {
                assert!((c.dual_to_image(&c.image_to_dual(p)) - p).norm() < 1e-12);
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
                let moved = c.displaced(index, r, tau).unwrap();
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
