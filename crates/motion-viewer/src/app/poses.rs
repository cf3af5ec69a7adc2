//! Inserting and deleting data poses: a pose inserted after the selected one lies on
//! the shown motion halfway (in parameter) to the next pose; the selected pose is
//! deleted while the design keeps enough poses. The motions follow through the new
//! pose version.

use std::sync::Arc;

use motion_args::Weights;
use motion_core::Pose;
use motion_io::Time;

use super::ViewerApp;
use super::compute::MotionResult;
use crate::error::ViewerError;
use crate::layers::MotionKind;

/// Where a pose inserted after pose `index` goes: on a motion, or past the last pose.
#[derive(Debug, Clone, PartialEq)]
pub enum Insertion {
    /// On motion `kind` at parameter `u`, halfway between the parameters of the
    /// selected pose and the next.
    OnMotion {
        /// The motion.
        kind: MotionKind,
        /// The curve parameter.
        u: f64,
        /// The pose there.
        pose: Pose,
    },
    /// After the last pose: the last step repeated, `P_n = P_(n-1) P_(n-2)^-1 P_(n-1)`
    /// (the displacement from the second-last pose to the last, once more).
    Extended(Pose),
}

impl Insertion {
    /// The new pose.
    pub fn pose(&self) -> Pose {
        match self {
            Insertion::OnMotion { pose, .. } | Insertion::Extended(pose) => *pose,
        }
    }
}

/// `a` followed by `b` as maps `x -> R x + t`: `(a b)(x) = a(b(x))`.
fn compose(a: &Pose, b: &Pose) -> Pose {
    Pose::new(
        a.rotation() * b.rotation(),
        a.rotation() * b.translation() + a.translation(),
    )
}

/// The inverse map.
fn inverse(a: &Pose) -> Pose {
    let r = a.rotation().inverse();
    Pose::new(r, -(r * a.translation()))
}

/// `pose` with the quaternion sign nearest `like`'s, so alignment sees no flip.
fn signed_like(pose: Pose, like: &Pose) -> Pose {
    if pose.rotation().coords.dot(&like.rotation().coords) < 0.0 {
        pose.with_flipped_sign()
    } else {
        pose
    }
}

/// The time halfway between `a` and `b` (`b - a` past `b` for `ahead`), in their unit.
fn time_between(a: Time, b: Time, ahead: bool) -> Time {
    match (a, b) {
        (Time::Nanoseconds(a), Time::Nanoseconds(b)) => {
            let (a, b) = (i128::from(a), i128::from(b));
            let t = if ahead { 2 * b - a } else { a + (b - a) / 2 };
            Time::Nanoseconds(t.clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64)
        }
        (a, b) => {
            let (a, b) = (a.as_seconds(), b.as_seconds());
            Time::Seconds(if ahead { 2.0 * b - a } else { 0.5 * (a + b) })
        }
    }
}

impl ViewerApp {
    /// The motion a pose is inserted on: the played one if it is shown, then the
    /// fits, then the poses as control points (while not refined).
    fn insertion_motion(&self) -> Option<(MotionKind, &Arc<MotionResult>)> {
        let order = [
            self.settings.playback,
            MotionKind::DualQuat,
            MotionKind::Polar,
            MotionKind::BSpline,
        ];
        order.into_iter().find_map(|k| {
            let usable = k != MotionKind::BSpline || self.net.is_none();
            self.motion(k).filter(|_| usable).map(|r| (k, r))
        })
    }

    /// The curve parameter of data pose `index` on `result`'s motion: its fitted
    /// parameter, or for the poses as control points its Greville abscissa.
    fn parameter_of(result: &MotionResult, index: usize) -> Option<f64> {
        if let Some(params) = &result.design.params {
            return params.get(index).copied();
        }
        let knots = result.design.motion.curve().knots();
        let (p, k) = (knots.degree(), knots.as_slice());
        (index < knots.control_count() && p > 0)
            .then(|| k[index + 1..=index + p].iter().sum::<f64>() / p as f64)
    }

    /// Where a pose inserted after the selected one goes, or why none can be.
    ///
    /// # Errors
    /// [`ViewerError::PoseList`] saying why (no data pose selected, no motion shown or
    /// computed yet, a single pose).
    pub fn insertion(&self) -> Result<Insertion, ViewerError> {
        let refuse = |why: &str| Err(ViewerError::PoseList(why.to_owned()));
        let Some(index) = self.selected.filter(|&i| i < self.doc.poses.len()) else {
            return refuse("select a data pose to insert one after it");
        };
        let poses = &self.doc.poses;
        if index + 1 == poses.len() {
            if index == 0 {
                return refuse("a single pose has no step to continue");
            }
            let (prev, last) = (&poses[index - 1], &poses[index]);
            let step = compose(&inverse(prev), last);
            return Ok(Insertion::Extended(signed_like(compose(last, &step), last)));
        }
        let Some((kind, result)) = self.insertion_motion() else {
            return refuse("show a motion to insert a pose on it");
        };
        if result.spec != self.spec(kind) {
            return refuse("the motion is still being computed; insert once it is drawn");
        }
        let (Some(a), Some(b)) = (
            Self::parameter_of(result, index),
            Self::parameter_of(result, index + 1),
        ) else {
            return refuse("the motion has no parameters for these poses");
        };
        let u = 0.5 * (a + b);
        let pose = result.design.motion.pose_at(u)?;
        Ok(Insertion::OnMotion {
            kind,
            u,
            pose: signed_like(pose, &poses[index]),
        })
    }

    /// Inserts a pose after the selected one (see [`ViewerApp::insertion`]) and
    /// selects it; an inserted pose gets the time halfway between its neighbours'
    /// (past the last: the last time step once more), and a weight the mean of its
    /// neighbours'.
    ///
    /// # Errors
    /// The message to show: why no pose can be inserted now.
    pub(super) fn insert_pose_after_selected(&mut self) -> Result<String, ViewerError> {
        let insertion = self.insertion()?;
        let Some(index) = self.selected else {
            return Err(ViewerError::PoseList("no pose selected".to_owned()));
        };
        let count = self.doc.poses.len();
        let extend = index + 1 == count;
        let time = self.doc.timestamps().and_then(|t| {
            let (a, b) = if extend {
                (t.get(index.checked_sub(1)?)?, t.get(index)?)
            } else {
                (t.get(index)?, t.get(index + 1)?)
            };
            Some(time_between(a, b, extend))
        });
        self.doc
            .insert_pose(index + 1, insertion.pose(), time)
            .map_err(ViewerError::PoseList)?;
        if let Some(Weights(w)) = &mut self.settings.design.control.weights
            && w.len() == count
        {
            let next = if extend { w[index] } else { w[index + 1] };
            w.insert(index + 1, 0.5 * (w[index] + next));
        }
        self.settings.fit_to(count + 1);
        self.selected = Some(index + 1);
        self.euler = None;
        Ok(match insertion {
            Insertion::OnMotion { kind, u, .. } => format!(
                "inserted pose {} on the {} motion at u = {u:.4}",
                index + 1,
                kind.label()
            ),
            Insertion::Extended(_) => format!(
                "inserted pose {} after the last, one more step like the last",
                index + 1
            ),
        })
    }

    /// Why the selected pose cannot be deleted now, if it cannot.
    pub fn deletion_blocked(&self) -> Option<String> {
        let count = self.doc.poses.len();
        if self.selected.is_none_or(|i| i >= count) {
            return Some("select a data pose to delete it".to_owned());
        }
        // a degree set by the user stays: it needs degree + 1 poses
        let least = self
            .settings
            .design
            .curve
            .degree
            .map_or(2, |d| d + 1)
            .max(2);
        (count <= least).then(|| match self.settings.design.curve.degree {
            Some(d) if d + 1 > 2 => {
                format!("degree {d} needs at least {least} poses: lower the degree to delete more")
            }
            _ => format!("a motion needs at least {least} poses"),
        })
    }

    /// Deletes the selected pose (with its time and weight) and selects the one after
    /// it (or the new last).
    ///
    /// # Errors
    /// The message to show: why it cannot be deleted ([`ViewerApp::deletion_blocked`]).
    pub(super) fn delete_selected_pose(&mut self) -> Result<String, ViewerError> {
        if let Some(why) = self.deletion_blocked() {
            return Err(ViewerError::PoseList(why));
        }
        let Some(index) = self.selected else {
            return Err(ViewerError::PoseList("no pose selected".to_owned()));
        };
        let count = self.doc.poses.len();
        if !self.doc.remove_pose(index) {
            return Err(ViewerError::PoseList(format!("no pose {index}")));
        }
        if let Some(Weights(w)) = &mut self.settings.design.control.weights
            && w.len() == count
        {
            w.remove(index);
        }
        self.settings.fit_to(count - 1);
        self.selected = Some(index.min(count - 2));
        self.euler = None;
        Ok(format!("deleted pose {index}: {} poses", count - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn the_extension_repeats_the_last_step() {
        let a = Pose::new(
            UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
            Vector3::new(1.0, 2.0, 3.0),
        );
        let step = Pose::new(
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4),
            Vector3::new(0.5, 0.0, 0.0),
        );
        let b = compose(&a, &step);
        let c = compose(&b, &compose(&inverse(&a), &b));
        // c = a step step: the step from b to c is the step from a to b
        assert!(c.approx_eq(&compose(&b, &step), 1e-12));
        assert!(compose(&a, &inverse(&a)).approx_eq(&Pose::identity(), 1e-12));
        assert_eq!(
            time_between(Time::Nanoseconds(10), Time::Nanoseconds(13), false),
            Time::Nanoseconds(11)
        );
        assert_eq!(
            time_between(Time::Seconds(1.0), Time::Seconds(1.5), true),
            Time::Seconds(2.0)
        );
    }
}
