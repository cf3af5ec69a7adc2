//! Evaluating an estimated trajectory against a ground truth (docs/math.md §14).
//!
//! The estimate's poses `E_j` and the ground truth's `G_j` are first paired
//! ([`associate_nearest`] by time, [`associate_index`] by position in the list), then the
//! estimate is aligned to the ground truth ([`align`]: Umeyama's SE(3) or Sim(3), a yaw
//! about an up axis, the first poses made equal), and then scored: the absolute pose
//! error of each pose ([`ape`]), the relative pose error over pairs of poses ([`rpe`],
//! pairs by [`rpe_pairs`]), or the KITTI odometry drift ([`kitti_drift`]). [`Stats`]
//! sums a list of errors up. [`estimate_time_offset`] finds the offset between the
//! estimate's clock and a ground-truth motion's. [`associate_spline`] pairs the
//! estimate's times with a ground-truth motion's poses, and [`score`] aligns and scores
//! in one call: the pipeline the command line's `eval` runs.
//!
//! Where this does evo's job (nearest-time or index association, the alignments
//! `se3`, `sim3`, `origin`, APE and RPE), it gives evo 1.38's numbers: the tests
//! compare against numbers evo printed for a trajectory they generate.
//!
//! All functions take the ground truth first, then the estimate. Times are seconds.
//!
//! ```
//! use motion_core::Pose;
//! use motion_core::eval::{AlignMethod, Relation, Stats, align, ape};
//! use motion_core::nalgebra::{UnitQuaternion, Vector3};
//! let ground_truth: Vec<Pose> = (0..10)
//!     .map(|k| {
//!         let k = k as f64;
//!         Pose::new(UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3 * k), Vector3::new(k.cos(), k.sin(), 0.1 * k))
//!     })
//!     .collect();
//! // the estimate: the same motion seen from a frame turned and shifted
//! let frame = Pose::new(UnitQuaternion::from_euler_angles(0.2, -0.1, 1.0), Vector3::new(5.0, 1.0, 0.0));
//! let estimate: Vec<Pose> = ground_truth
//!     .iter()
//!     .map(|g| motion_core::eval::Alignment::rigid(&frame).apply(g))
//!     .collect();
//! let alignment = align(&AlignMethod::Se3, &ground_truth, &estimate, None).unwrap();
//! let aligned = alignment.apply_all(&estimate);
//! let errors = ape(&ground_truth, &aligned, Relation::Trans).unwrap();
//! let stats = Stats::new(&errors).unwrap();
//! assert!(stats.rmse < 1e-12 && stats.count == 10);
//! ```

mod align;
mod associate;
mod kitti;
mod metric;
mod offset;
mod pipeline;
mod stats;

pub use align::{AlignMethod, Alignment, align, align_origin, align_posyaw, align_se3, align_sim3};
pub use associate::{DEFAULT_T_MAX_DIFF, associate_index, associate_nearest};
pub use kitti::{KittiDrift, KittiLength, KittiOptions, KittiSegment, kitti_drift};
pub use metric::{
    DEFAULT_REL_DELTA_TOL, Delta, DeltaUnit, PairOptions, Relation, ape, rpe, rpe_pairs,
};
pub use offset::{MotionTimes, OffsetOptions, TimeOffset, estimate_time_offset};
pub use pipeline::{
    Metric, Score, ScoreOptions, Scores, SplineAssociation, associate_spline, score, shifted,
};
pub use stats::Stats;

use nalgebra::{Isometry3, Translation3};

use crate::Pose;

/// A pose as an nalgebra isometry, for composing and inverting.
fn isometry(pose: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(*pose.translation()), *pose.rotation())
}

#[cfg(test)]
mod evo_reference;
#[cfg(test)]
mod testdata;
