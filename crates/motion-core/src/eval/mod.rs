//! Evaluating an estimated trajectory against a ground truth (docs/math.md §14).
//!
//! The estimate's poses `E_j` and the ground truth's `G_j` are first paired
//! ([`associate_nearest`] by time, [`associate_index`] by position in the list), then the
//! estimate is aligned to the ground truth ([`align`]: Umeyama's SE(3) or Sim(3), a yaw
//! about an up axis, the first poses made equal), and then scored: the absolute pose
//! error of each pose ([`ape`]), the relative pose error over pairs of poses ([`rpe`],
//! pairs by [`rpe_pairs`]), or the KITTI odometry drift ([`kitti_drift`]). [`Stats`]
//! sums a list of errors up.
//!
//! Where this does evo's job (nearest-time or index association, the alignments
//! `se3`, `sim3`, `origin`, APE and RPE), it gives evo 1.38's numbers: the tests
//! compare against numbers evo printed for a trajectory they generate.
//!
//! All functions take the ground truth first, then the estimate. Times are seconds.
//!

mod align;
mod stats;

pub use align::{AlignMethod, Alignment, align, align_origin, align_posyaw, align_se3, align_sim3};
pub use stats::Stats;

#[cfg(test)]
mod testdata;
