//! One evaluation end to end: a ground-truth motion sampled at the estimate's times
//! (spline association), then alignment, metric and statistics (docs/math.md §14), so
//! that the command line, Python and the viewer score an estimate by the same code.

use super::align::{AlignMethod, Alignment, align};
use super::kitti::{KittiDrift, KittiOptions, kitti_drift};
use super::metric::{PairOptions, Relation, ape, rpe, rpe_pairs};
use super::stats::Stats;
use crate::gaps::{Gaps, Place};
use crate::time::{Time, TimeSpan};
use crate::{DerivativeOrder, Motion, MotionError, Pose};

/// The estimate's times scored against a ground-truth motion, and those excluded.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineAssociation {
    /// The estimate's indices scored, in the estimate's order.
    pub scored: Vec<usize>,
    /// The ground-truth motion's pose at each scored time.
    pub ground_truth: Vec<Pose>,
    /// Estimate times before the ground truth's first time or after its last.
    pub outside: usize,
    /// Estimate times strictly inside gaps of the ground truth's times.
    pub in_gaps: usize,
    /// How many different gaps those fell in.
    pub gaps_hit: usize,
}

/// `time` moved by `seconds`: in integer nanoseconds (rounded) for a nanosecond time,
/// so that an offset of 0 leaves it exactly as read.
pub fn shifted(time: Time, seconds: f64) -> Time {
    match time {
        Time::Seconds(s) => Time::Seconds(s + seconds),
        Time::Nanoseconds(ns) if seconds == 0.0 => Time::Nanoseconds(ns),
        Time::Nanoseconds(ns) => {
            Time::Nanoseconds(ns.saturating_add((seconds * 1e9).round() as i64))
        }
    }
}

/// Spline association (docs/math.md §14): estimate time `s_j` (already moved by the time
/// offset) is scored iff `tau_0 <= s_j <= tau_m` and the ground-truth step containing it
/// is no gap of `gaps` (a time equal to a ground-truth time is always scored); the
/// motion, fitted with time parameters over `span`, is sampled there. The times excluded
/// are counted, never silently dropped.
///
/// ```
/// use motion_core::design::{FitOptions, Parametrization, fit};
/// use motion_core::eval::associate_spline;
/// use motion_core::gaps::{Gaps, MaxGap};
/// use motion_core::time::{Time, TimeUnit, Timestamps};
/// use motion_core::Pose;
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let texts = ["0", "1", "2", "3", "20", "21", "22", "23"];
/// let times = Timestamps::parse_texts(texts, TimeUnit::Seconds).unwrap();
/// let poses: Vec<Pose> = times
///     .iter()
///     .map(|t| Pose::new(UnitQuaternion::identity(), Vector3::new(t.as_seconds(), 0.0, 0.0)))
///     .collect();
/// let options = FitOptions { params: Parametrization::Time, ..FitOptions::default() };
/// let design = fit(&poses, Some(&times), &options).unwrap();
/// let gaps = Gaps::of(&times, MaxGap::MedianSteps); // a 17 s gap
/// let at: Vec<Time> = [0.5, 3.0, 10.0, 22.5, 30.0].map(Time::Seconds).to_vec();
/// let a = associate_spline(&design.motion, &times.span().unwrap(), &gaps, &at).unwrap();
/// assert_eq!((a.scored.as_slice(), a.outside, a.in_gaps), ([0, 1, 3].as_slice(), 1, 1));
/// assert!((a.ground_truth[1].translation().x - 3.0).abs() < 1e-12);
/// ```
///
/// # Errors
/// [`MotionError::NoScoredTimes`] when no estimate time is scored; the motion's errors
/// where it cannot be evaluated.
pub fn associate_spline(
    motion: &Motion,
    span: &TimeSpan,
    gaps: &Gaps,
    estimate_times: &[Time],
) -> Result<SplineAssociation, MotionError> {
    let (mut scored, mut us) = (Vec::new(), Vec::new());
    let (mut outside, mut in_gaps) = (0, 0);
    let mut hit = Vec::new();
    for (j, &t) in estimate_times.iter().enumerate() {
        match gaps.classify(t) {
            Place::Inside => {
                scored.push(j);
                us.push(span.parameter(t).clamp(0.0, 1.0));
            }
            Place::Outside => outside += 1,
            Place::InGap(i) => {
                in_gaps += 1;
                hit.push(i);
            }
        }
    }
    hit.sort_unstable();
    hit.dedup();
    if scored.is_empty() {
        return Err(MotionError::NoScoredTimes {
            estimate: estimate_times.len(),
            outside,
            in_gaps,
            limit: gaps.limit_phrase(),
        });
    }
    let mut frames = Vec::with_capacity(us.len());
    motion.sample_at(&us, DerivativeOrder::Pose, &mut frames)?;
    Ok(SplineAssociation {
        scored,
        ground_truth: frames.into_iter().map(|f| f.pose).collect(),
        outside,
        in_gaps,
        gaps_hit: hit.len(),
    })
}

/// What to compute on associated poses.
#[derive(Debug, Clone, PartialEq)]
pub enum Metric {
    /// The absolute pose error of each pose.
    Ape,
    /// The relative pose error over pairs formed on the aligned estimate (evo's default).
    Rpe(PairOptions),
    /// The KITTI odometry drift.
    Kitti(KittiOptions),
}

impl Metric {
    /// The metric's name as the command line spells it: `ape`, `rpe`, `kitti`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Ape => "ape",
            Self::Rpe(_) => "rpe",
            Self::Kitti(_) => "kitti",
        }
    }
}

/// How [`score`] aligns and scores.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoreOptions {
    /// The metric.
    pub metric: Metric,
    /// The pose relation of APE and RPE (KITTI has its own two).
    pub relation: Relation,
    /// The alignment.
    pub align: AlignMethod,
    /// Align on the first this many associated poses (evo's `--n_to_align`), all when
    /// `None`.
    pub align_first: Option<usize>,
}

/// The numbers of a metric.
#[derive(Debug, Clone, PartialEq)]
pub enum Scores {
    /// APE or RPE: one error per pose (APE) or per pair (RPE), and their statistics.
    Errors {
        /// The errors.
        errors: Vec<f64>,
        /// The pairs `(i, j)` of associated poses the RPE errors are of; `None` for APE,
        /// whose error `j` is of pose `j`.
        pairs: Option<Vec<(usize, usize)>>,
        /// Their statistics.
        stats: Stats,
    },
    /// KITTI's drift.
    Kitti(KittiDrift),
}

/// An evaluation's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// The alignment applied to the estimate.
    pub alignment: Alignment,
    /// How many pose pairs it was solved on.
    pub aligned_on: usize,
    /// The aligned estimate, pose for pose with the ground truth.
    pub aligned: Vec<Pose>,
    /// The metric's numbers.
    pub scores: Scores,
}

/// Aligns `estimate` to `ground_truth` (associated pose for pose) and scores it
/// (docs/math.md §14), as evo's `evo_ape` and `evo_rpe` do with the same options.
///
/// ```
/// use motion_core::Pose;
/// use motion_core::eval::{AlignMethod, Metric, Relation, ScoreOptions, Scores, score};
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let gt: Vec<Pose> = (0..5).map(|k| Pose::new(UnitQuaternion::identity(), Vector3::new(k as f64, (k * k) as f64, 0.0))).collect();
/// let est: Vec<Pose> = gt.iter().map(|p| Pose::new(*p.rotation(), p.translation() + Vector3::new(0.0, 0.0, 0.5))).collect();
/// let options = ScoreOptions { metric: Metric::Ape, relation: Relation::Trans, align: AlignMethod::None, align_first: None };
/// let Scores::Errors { stats, .. } = score(&gt, &est, &options).unwrap().scores else { unreachable!() };
/// assert!((stats.rmse - 0.5).abs() < 1e-15);
/// ```
///
/// # Errors
/// The errors of [`align`], [`ape`], [`rpe_pairs`], [`rpe`] and [`kitti_drift`];
/// [`MotionError::TooFewPoses`] for no poses.
pub fn score(
    ground_truth: &[Pose],
    estimate: &[Pose],
    options: &ScoreOptions,
) -> Result<Score, MotionError> {
    if ground_truth.is_empty() || estimate.is_empty() {
        return Err(MotionError::TooFewPoses {
            found: 0,
            needed: 1,
            why: "to score an estimate",
        });
    }
    let alignment = align(&options.align, ground_truth, estimate, options.align_first)?;
    let aligned_on = options.align_first.unwrap_or(ground_truth.len());
    let aligned = alignment.apply_all(estimate);
    let errors = |errors: Vec<f64>, pairs| -> Result<Scores, MotionError> {
        let stats = Stats::new(&errors).ok_or(MotionError::TooFewPoses {
            found: 0,
            needed: 1,
            why: "to score an estimate",
        })?;
        Ok(Scores::Errors {
            errors,
            pairs,
            stats,
        })
    };
    let scores = match &options.metric {
        Metric::Ape => errors(ape(ground_truth, &aligned, options.relation)?, None)?,
        Metric::Rpe(pairing) => {
            let pairs = rpe_pairs(&aligned, pairing)?;
            let e = rpe(ground_truth, &aligned, &pairs, options.relation)?;
            errors(e, Some(pairs))?
        }
        Metric::Kitti(kitti) => Scores::Kitti(kitti_drift(ground_truth, &aligned, kitti)?),
    };
    Ok(Score {
        alignment,
        aligned_on,
        aligned,
        scores,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::testdata::evo_trajectory;

    #[test]
    fn se3_alignment_leaves_exactly_the_added_offset() {
        // a rigidly moved copy, then 3 cm along the body x axis: APE after se3 is the
        // residual of that shift once the rigid part is removed
        let gt = evo_trajectory(50).0;
        let frame = Pose::new(
            nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
            nalgebra::Vector3::new(4.0, -2.0, 1.0),
        );
        let est: Vec<Pose> = gt
            .iter()
            .map(|g| Alignment::rigid(&frame).apply(g))
            .collect();
        let options = ScoreOptions {
            metric: Metric::Ape,
            relation: Relation::Full,
            align: AlignMethod::Se3,
            align_first: None,
        };
        let s = score(&gt, &est, &options).unwrap();
        let Scores::Errors { stats, .. } = s.scores else {
            panic!("APE gives errors")
        };
        assert!(stats.max < 1e-9, "{}", stats.max);
        assert!(s.alignment.rotation.angle_to(&frame.rotation().inverse()) < 1e-12);
        assert_eq!(s.aligned_on, gt.len());
    }

    #[test]
    fn no_poses_is_an_error_not_a_panic() {
        let options = ScoreOptions {
            metric: Metric::Ape,
            relation: Relation::Trans,
            align: AlignMethod::None,
            align_first: None,
        };
        assert!(matches!(
            score(&[], &[], &options),
            Err(MotionError::TooFewPoses { .. })
        ));
    }
}
