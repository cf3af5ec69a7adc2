//! The drift of the KITTI odometry benchmark (docs/math.md §14).

use super::align::same_count;
use super::isometry;
use crate::{MotionError, Pose};

/// The segments [`kitti_drift`] measures.
#[derive(Debug, Clone, PartialEq)]
pub struct KittiOptions {
    /// Segment lengths in metres of the ground truth's path; the devkit's are
    /// 100, 200, .., 800.
    pub lengths: Vec<f64>,
    /// A segment starts at every `step`-th frame; the devkit's step is 10.
    pub step: usize,
}

impl Default for KittiOptions {
    /// The devkit's: lengths 100 to 800 m, a segment from every 10th frame.
    fn default() -> Self {
        Self {
            lengths: (1..=8).map(|k| 100.0 * k as f64).collect(),
            step: 10,
        }
    }
}

/// One segment's errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KittiSegment {
    /// Its first frame `f`.
    pub first: usize,
    /// Its last frame `l`: the first whose path distance from `f` exceeds the length.
    pub last: usize,
    /// Its length `L`, metres.
    pub length: f64,
    /// `|t_err| / L`, metres per metre.
    pub translation: f64,
    /// `acos(clamp((tr R_err - 1) / 2)) / L`, radians per metre.
    pub rotation: f64,
}

/// The mean errors of the segments of one length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KittiLength {
    /// The length, metres.
    pub length: f64,
    /// How many segments of it fit.
    pub segments: usize,
    /// Their mean translational error, percent.
    pub translation_percent: f64,
    /// Their mean rotational error, degrees per 100 m.
    pub rotation_deg_per_100m: f64,
}

/// The KITTI drift of an estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct KittiDrift {
    /// The mean translational error of all segments, percent (the benchmark's number).
    pub translation_percent: f64,
    /// The mean rotational error of all segments, degrees per 100 m.
    pub rotation_deg_per_100m: f64,
    /// How many segments there are, of all lengths.
    pub segments: usize,
    /// The means per length, in the order of the lengths asked for; lengths no segment
    /// reaches are left out.
    pub per_length: Vec<KittiLength>,
    /// Every segment, by first frame, then length.
    pub all: Vec<KittiSegment>,
}

/// The drift of `estimate` against `ground_truth` (index-associated poses) as the KITTI
/// odometry devkit computes it: from every `step`-th frame `f` and each length `L`, the
/// first frame `l` whose ground-truth path distance from `f` exceeds `L`; with
/// `E_err = (E_f^-1 E_l)^-1 (G_f^-1 G_l)`, the errors `|t_err| / L` and
/// `acos(clamp((tr R_err - 1) / 2)) / L`, averaged over all segments (docs/math.md §14).
///
/// ```
/// use motion_core::Pose;
/// use motion_core::eval::{KittiOptions, kitti_drift};
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// // a straight drive, 1 m a frame, that the estimate makes 2 % too long
/// let line = |scale: f64| -> Vec<Pose> {
///     (0..1000).map(|k| Pose::new(UnitQuaternion::identity(), Vector3::new(scale * k as f64, 0.0, 0.0))).collect()
/// };
/// let drift = kitti_drift(&line(1.0), &line(1.02), &KittiOptions::default()).unwrap();
/// // each segment ends on the first frame past L, 1 m further: 2 % of L + 1, over L
/// assert!((drift.translation_percent - 2.0).abs() < 0.01);
/// assert_eq!(drift.rotation_deg_per_100m, 0.0);
/// ```
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] when the lists differ in length,
/// [`MotionError::InvalidEvalParameter`] for a length that is not positive and finite,
/// no lengths, or a step of 0; [`MotionError::NoKittiSegment`] when no segment fits (the
/// path is no longer than the shortest length).
pub fn kitti_drift(
    ground_truth: &[Pose],
    estimate: &[Pose],
    options: &KittiOptions,
) -> Result<KittiDrift, MotionError> {
    same_count(ground_truth.len(), estimate.len(), "the KITTI drift")?;
    if let Some(&bad) = options
        .lengths
        .iter()
        .find(|l| !(**l > 0.0 && l.is_finite()))
    {
        return Err(MotionError::InvalidEvalParameter {
            name: "a KITTI segment length",
            value: bad,
            expected: "give positive finite lengths in metres, e.g. 100",
        });
    }
    if options.lengths.is_empty() || options.step == 0 {
        return Err(MotionError::InvalidEvalParameter {
            name: if options.step == 0 {
                "the KITTI frame step"
            } else {
                "the number of KITTI segment lengths"
            },
            value: 0.0,
            expected: "give at least one length and a step of 1 or more frames",
        });
    }
    // the ground truth's path distance of each frame from the first
    let mut distance = Vec::with_capacity(ground_truth.len());
    let mut sum = 0.0;
    for (k, pose) in ground_truth.iter().enumerate() {
        if k > 0 {
            sum += (pose.translation() - ground_truth[k - 1].translation()).norm();
        }
        distance.push(sum);
    }
    let mut all = Vec::new();
    for first in (0..ground_truth.len()).step_by(options.step) {
        for &length in &options.lengths {
            // the first frame past the length (distances grow along the path)
            let target = distance[first] + length;
            let last = first + distance[first..].partition_point(|&d| d <= target);
            if last >= ground_truth.len() {
                continue;
            }
            let delta_gt = isometry(&ground_truth[first]).inv_mul(&isometry(&ground_truth[last]));
            let delta_est = isometry(&estimate[first]).inv_mul(&isometry(&estimate[last]));
            let error = delta_est.inv_mul(&delta_gt);
            let trace = error.rotation.to_rotation_matrix().matrix().trace();
            let angle = (0.5 * (trace - 1.0)).clamp(-1.0, 1.0).acos();
            all.push(KittiSegment {
                first,
                last,
                length,
                translation: error.translation.vector.norm() / length,
                rotation: angle / length,
            });
        }
    }
    if all.is_empty() {
        return Err(MotionError::NoKittiSegment {
            path_length: sum,
            shortest: options
                .lengths
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
            step: options.step,
        });
    }
    let summary = |segments: &[&KittiSegment]| -> (f64, f64) {
        let n = segments.len() as f64;
        let t = segments.iter().map(|s| s.translation).sum::<f64>() / n;
        let r = segments.iter().map(|s| s.rotation).sum::<f64>() / n;
        (100.0 * t, 100.0 * r.to_degrees())
    };
    let per_length = options
        .lengths
        .iter()
        .filter_map(|&length| {
            let of: Vec<&KittiSegment> = all.iter().filter(|s| s.length == length).collect();
            (!of.is_empty()).then(|| {
                let (t, r) = summary(&of);
                KittiLength {
                    length,
                    segments: of.len(),
                    translation_percent: t,
                    rotation_deg_per_100m: r,
                }
            })
        })
        .collect();
    let (translation_percent, rotation_deg_per_100m) = summary(&all.iter().collect::<Vec<_>>());
    Ok(KittiDrift {
        translation_percent,
        rotation_deg_per_100m,
        segments: all.len(),
        per_length,
        all,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    fn line(n: usize, step: f64) -> Vec<Pose> {
        (0..n)
            .map(|k| {
                Pose::new(
                    UnitQuaternion::identity(),
                    Vector3::new(step * k as f64, 0.0, 0.0),
                )
            })
            .collect()
    }

    /// A straight line at 1 m a frame, with the estimate 3 % too long: a segment of
    /// length `L` ends on the first frame past it, `L + 1` m on, so its error is
    /// `3 % (L + 1) / L` exactly, and the segments are those the devkit counts.
    #[test]
    fn a_scale_error_is_that_percent() {
        let n = 1000;
        let drift = kitti_drift(&line(n, 1.0), &line(n, 1.03), &KittiOptions::default()).unwrap();
        assert_eq!(drift.rotation_deg_per_100m, 0.0);
        // a segment of L m from frame f ends at frame f + L + 1 (the first past L)
        assert!(
            drift
                .all
                .iter()
                .all(|s| s.last == s.first + s.length as usize + 1)
        );
        // from f = 0, 10, .., the segment of L fits while f + L + 1 <= 999
        for (k, per) in drift.per_length.iter().enumerate() {
            let length = 100 * (k + 1);
            let expected = (0..n).step_by(10).filter(|f| f + length + 1 < n).count();
            assert_eq!(per.segments, expected, "{length} m");
            assert!(
                (per.translation_percent - 3.0 * (length + 1) as f64 / length as f64).abs() < 1e-9
            );
        }
        assert_eq!(
            drift.segments,
            drift.per_length.iter().map(|p| p.segments).sum::<usize>()
        );
        let weighted: f64 = drift
            .per_length
            .iter()
            .map(|p| p.segments as f64 * p.translation_percent)
            .sum();
        let overall = weighted / drift.segments as f64;
        assert!(
            (drift.translation_percent - overall).abs() < 1e-12,
            "{}",
            drift.translation_percent
        );
    }

    /// The ground truth drives straight while the estimate turns 0.001 rad a metre
    /// more about z (a yaw-rate error): a segment over `m` frames has rotation error
    /// `0.001 m`, so `0.001 m / L` rad per metre.
    #[test]
    fn a_yaw_rate_error_gives_that_rotation_drift() {
        let n = 900;
        let gt = line(n, 1.0);
        let est: Vec<Pose> = gt
            .iter()
            .enumerate()
            .map(|(k, g)| {
                Pose::new(
                    UnitQuaternion::from_euler_angles(0.0, 0.0, 0.001 * k as f64),
                    *g.translation(),
                )
            })
            .collect();
        let drift = kitti_drift(&gt, &est, &KittiOptions::default()).unwrap();
        for s in &drift.all {
            let frames = (s.last - s.first) as f64;
            assert!(
                (s.rotation - 0.001 * frames / s.length).abs() < 1e-12,
                "{s:?}"
            );
        }
        let mean: f64 = drift
            .all
            .iter()
            .map(|s| 0.001 * (s.last - s.first) as f64 / s.length)
            .sum::<f64>()
            / drift.segments as f64;
        assert!((drift.rotation_deg_per_100m - 100.0 * mean.to_degrees()).abs() < 1e-9);
        // about 0.001 rad/m = 5.73 deg per 100 m
        assert!(
            (drift.rotation_deg_per_100m - 5.7296).abs() < 0.05,
            "{}",
            drift.rotation_deg_per_100m
        );
    }

    #[test]
    fn a_path_shorter_than_the_segments_is_an_error() {
        let err =
            kitti_drift(&line(50, 1.0), &line(50, 1.0), &KittiOptions::default()).unwrap_err();
        assert!(
            matches!(err, MotionError::NoKittiSegment { step: 10, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("49 m long"), "{err}");
        // exactly 100 m is not past 100 m
        assert!(kitti_drift(&line(101, 1.0), &line(101, 1.0), &KittiOptions::default()).is_err());
        assert!(kitti_drift(&line(102, 1.0), &line(102, 1.0), &KittiOptions::default()).is_ok());
        let bad = KittiOptions {
            lengths: vec![100.0, -1.0],
            step: 10,
        };
        assert!(matches!(
            kitti_drift(&line(5, 1.0), &line(5, 1.0), &bad),
            Err(MotionError::InvalidEvalParameter { .. })
        ));
        let bad = KittiOptions {
            lengths: vec![1.0],
            step: 0,
        };
        assert!(matches!(
            kitti_drift(&line(5, 1.0), &line(5, 1.0), &bad),
            Err(MotionError::InvalidEvalParameter { .. })
        ));
        assert!(matches!(
            kitti_drift(&line(5, 1.0), &line(4, 1.0), &bad),
            Err(MotionError::PoseCountMismatch { .. })
        ));
    }
}
