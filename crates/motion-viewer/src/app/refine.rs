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
//! in dual-quaternion coordinates, `h' = M h` ([`Motion::with_control_displaced`],
//! docs/math.md §12): its pose moves exactly by `M`, and its weight stays.

use std::sync::Arc;

#[cfg(doc)]
use motion_core::Motion;
use motion_core::Pose;
use motion_core::design::ControlOptions;
use motion_core::nalgebra::{UnitQuaternion, Vector3};

use super::ViewerApp;
use super::compute::{DesignJob, JobSpec};
use super::refined::RefinedCurve;
use crate::error::ViewerError;
use crate::layers::MotionKind;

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
        if knots.is_closed() {
            // a loop's knots are simple (docs/math.md §12)
            return (multiplicity > 0).then(|| {
                format!("u = {u} is a breakpoint of the loop already, and a loop's knots are simple: move playback off it")
            });
        }
        (multiplicity >= p).then(|| {
            format!("u = {u} is already a knot {multiplicity} times, the most degree {p} allows")
        })
    }

    /// Inserts a knot into the control-point motion at the playback parameter and
    /// selects the control pose it shapes most; the motion stays the same.
    ///
    /// # Errors
    /// The message to show: why no knot can be inserted there.
    pub(super) fn insert_knot_at_playback(&mut self) -> Result<String, ViewerError> {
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
        let curve = RefinedCurve::of(&refined);
        let selected = curve.nearest_control(u);
        let mut inserted = self.net.take().map(|n| n.inserted).unwrap_or_default();
        inserted.push(u);
        // a loop's repeated control points are not poses of their own
        let count = curve.curve.knots().loop_count();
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
    pub(super) fn reset_control_net(&mut self) {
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
    pub(super) fn displace_control(
        &mut self,
        index: usize,
        rotation: UnitQuaternion<f64>,
        translation: Vector3<f64>,
    ) {
        let Some(net) = &mut self.net else {
            return;
        };
        if let Some(moved) = net
            .curve
            .displaced(index, &Pose::new(rotation, translation))
        {
            net.curve = Arc::new(moved);
        }
    }

    /// Moves control pose `index` by `delta` in world coordinates.
    pub(super) fn translate_control(&mut self, index: usize, delta: [f64; 3]) {
        self.displace_control(index, UnitQuaternion::identity(), Vector3::from(delta));
    }

    /// Turns control pose `index` by `angle` radians about world axis `axis` through
    /// its origin.
    pub(super) fn rotate_control(&mut self, index: usize, axis: usize, angle: f64) {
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
    use std::sync::Arc;
    use std::time::Duration;

    use motion_core::nalgebra::Matrix4;

    use crate::app::{Action, ViewerApp};
    use crate::layers::{Layer, MotionKind};

    fn sampled(app: &ViewerApp) -> Vec<Matrix4<f64>> {
        let motion = &app.motion(MotionKind::BSpline).unwrap().design.motion;
        motion.sample(400).unwrap()
    }

    #[test]
    fn a_knot_inserted_into_a_closed_loop_keeps_the_motion_and_the_loop() {
        let mut app =
            ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}));
        app.apply(Action::SetLayer(Layer::BSpline, true));
        let mut design = app.settings.design.clone();
        design.curve.closed = true;
        app.apply(Action::SetDesign(design));
        assert!(app.wait_idle(Duration::from_secs(30)));
        let before = app
            .motion(MotionKind::BSpline)
            .unwrap()
            .design
            .motion
            .clone();
        let closure = before.closure();
        assert!(closure.is_some());
        let loop_points = before.curve().knots().loop_count();
        let frames = sampled(&app);
        // a breakpoint of the loop cannot go in again
        let breakpoint = before.curve().knots().as_slice()[before.degree() + 1];
        app.apply(Action::SetPlaybackU(breakpoint));
        let why = app.knot_insertion_blocked().unwrap();
        assert!(why.contains("breakpoint of the loop"), "{why}");
        app.apply(Action::SetPlaybackU(0.4321));
        assert_eq!(app.knot_insertion_blocked(), None);
        app.apply(Action::InsertKnot);
        assert!(app.wait_idle(Duration::from_secs(30)));
        let net = app.control_net().unwrap();
        assert_eq!(net.inserted, [0.4321]);
        let after = &app.motion(MotionKind::BSpline).unwrap().design.motion;
        assert_eq!(after.closure(), closure);
        assert_eq!(after.curve().knots().loop_count(), loop_points + 1);
        assert_eq!(app.refined_control_poses().len(), loop_points + 1);
        for (a, b) in frames.iter().zip(sampled(&app)) {
            assert!((a - b).amax() < 1e-12, "{}", (a - b).amax());
        }
        let status = app.status().unwrap();
        assert!(
            status.contains(&format!("{} control poses", loop_points + 1)),
            "{status}"
        );
        // moving the first control pose moves its repeated copy: still a loop
        app.apply(Action::MoveControl {
            index: 0,
            delta: [0.0, 0.5, 0.25],
        });
        assert!(app.wait_idle(Duration::from_secs(30)));
        let moved = &app.motion(MotionKind::BSpline).unwrap().design.motion;
        assert!(moved.is_closed());
        let (start, end) = (moved.pose_at(0.0).unwrap(), moved.pose_at(1.0).unwrap());
        assert!(start.approx_eq(&end, 1e-12));
        assert!((sampled(&app)[0] - frames[0]).amax() > 1e-3, "it moved");
    }
}
