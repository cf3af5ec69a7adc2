//! Absolute and relative pose errors, and the pose pairs of the relative one
//! (docs/math.md §14).

use std::fmt;
use std::str::FromStr;

use nalgebra::{Isometry3, UnitQuaternion};

use super::align::same_count;
use super::isometry;
use crate::pose::rotation_angle;
use crate::{MotionError, Pose};

/// evo's default relative tolerance of the delta for all pairs (`--delta_tol`): a
/// pair's path length or angle may differ from the delta by this fraction of it.
pub const DEFAULT_REL_DELTA_TOL: f64 = 0.1;

/// Which number of an error pose `E_err` (rotation `R_err`, translation `t_err`) a
/// metric reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Relation {
    /// `|t_err|`, metres (evo's `trans_part`).
    Trans,
    /// `|R_err - I|_F`, no unit (evo's `rot_part`).
    Rot,
    /// `|E_err - I|_F` of the 4x4 matrix, no unit (evo's `full`).
    Full,
    /// The angle of `R_err` in degrees, in `[0, 180]` (evo's `angle_deg`).
    AngleDeg,
    /// The angle of `R_err` in radians, in `[0, pi]` (evo's `angle_rad`).
    AngleRad,
    /// The distance between positions (evo's `point_distance`): for the APE the aligned
    /// position's distance `|t_j - t_gt|`; for the RPE the difference of the two
    /// trajectories' distances between the pair's positions, `||dt_gt| - |dt_est||`.
    Point,
}

impl Relation {
    /// Every relation, in the order of [`Relation::name`]'s list.
    pub const ALL: [Relation; 6] = [
        Relation::Trans,
        Relation::Rot,
        Relation::Full,
        Relation::AngleDeg,
        Relation::AngleRad,
        Relation::Point,
    ];

    /// The relation's name: `trans`, `rot`, `full`, `angle-deg`, `angle-rad`, `point`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Trans => "trans",
            Self::Rot => "rot",
            Self::Full => "full",
            Self::AngleDeg => "angle-deg",
            Self::AngleRad => "angle-rad",
            Self::Point => "point",
        }
    }

    /// The unit of its errors: `m`, `deg`, `rad`, or empty for the matrix norms.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Trans | Self::Point => "m",
            Self::Rot | Self::Full => "",
            Self::AngleDeg => "deg",
            Self::AngleRad => "rad",
        }
    }
}

impl fmt::Display for Relation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Relation {
    type Err = MotionError;

    /// A relation by its [`name`](Relation::name), or by evo's (`trans_part`,
    /// `rot_part`, `angle_deg`, `angle_rad`, `point_distance`).
    ///
    /// ```
    /// use motion_core::eval::Relation;
    /// assert_eq!("angle-deg".parse::<Relation>().unwrap(), Relation::AngleDeg);
    /// assert_eq!("trans_part".parse::<Relation>().unwrap(), Relation::Trans);
    /// assert!("angle".parse::<Relation>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let evo = match s {
            "trans_part" => Some(Self::Trans),
            "rot_part" => Some(Self::Rot),
            "angle_deg" => Some(Self::AngleDeg),
            "angle_rad" => Some(Self::AngleRad),
            "point_distance" => Some(Self::Point),
            _ => None,
        };
        evo.or_else(|| Self::ALL.into_iter().find(|r| r.name() == s))
            .ok_or_else(|| MotionError::UnknownRelation {
                found: s.to_string(),
                expected: "trans, rot, full, angle-deg, angle-rad, point",
            })
    }
}

/// The error of `relation` for the error pose `g^-1 e`, whose rotation is `r` and whose
/// translation has length `t`.
fn of_error(relation: Relation, r: &UnitQuaternion<f64>, t: f64) -> f64 {
    // |R - I|_F^2 = 2 (3 - tr R) = 8 sin^2(theta / 2), and |sin(theta / 2)| is the
    // norm of the quaternion's vector part: exact for small angles, where the
    // matrix difference loses digits
    let rot = 8f64.sqrt() * r.imag().norm();
    match relation {
        Relation::Trans | Relation::Point => t,
        Relation::Rot => rot,
        Relation::Full => rot.hypot(t),
        Relation::AngleRad => rotation_angle(&UnitQuaternion::identity(), r),
        Relation::AngleDeg => rotation_angle(&UnitQuaternion::identity(), r).to_degrees(),
    }
}

/// The absolute pose error of each estimate pose against the ground-truth pose of the
/// same index, by `relation`: with `R_err = R_gt^T R_j` and `E_err = G_j^-1 E_j`
/// (docs/math.md §14). Align the estimate first ([`super::align`]).
///
/// ```
/// use motion_core::Pose;
/// use motion_core::eval::{Relation, ape};
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let gt = [Pose::identity()];
/// let est = [Pose::new(UnitQuaternion::from_euler_angles(0.0, 0.0, 0.1), Vector3::new(3.0, 4.0, 0.0))];
/// assert_eq!(ape(&gt, &est, Relation::Trans).unwrap(), [5.0]);
/// assert!((ape(&gt, &est, Relation::AngleRad).unwrap()[0] - 0.1).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] when the lists differ in length.
pub fn ape(
    ground_truth: &[Pose],
    estimate: &[Pose],
    relation: Relation,
) -> Result<Vec<f64>, MotionError> {
    same_count(
        ground_truth.len(),
        estimate.len(),
        "the absolute pose error",
    )?;
    Ok(ground_truth
        .iter()
        .zip(estimate)
        .map(|(g, e)| {
            let r = g.rotation().inverse() * e.rotation();
            of_error(relation, &r, (e.translation() - g.translation()).norm())
        })
        .collect())
}

/// The relative pose error over the pairs `(i, j)` (from [`rpe_pairs`]), by
/// `relation`, on `E_err = (G_i^-1 G_j)^-1 (E_i^-1 E_j)` (docs/math.md §14). Scale and
/// rigid motion of the whole estimate leave it unchanged except for the scale: align
/// with `sim3` for estimates of unknown scale.
///
/// ```
/// use motion_core::Pose;
/// use motion_core::eval::{Delta, PairOptions, Relation, rpe, rpe_pairs};
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let line = |step: f64| -> Vec<Pose> {
///     (0..5).map(|k| Pose::new(UnitQuaternion::identity(), Vector3::new(step * k as f64, 0.0, 0.0))).collect()
/// };
/// let (gt, est) = (line(1.0), line(1.1)); // 10 cm too far per frame
/// let pairs = rpe_pairs(&gt, &PairOptions::frames(2)).unwrap();
/// assert_eq!(pairs, [(0, 2), (2, 4)]);
/// let errors = rpe(&gt, &est, &pairs, Relation::Trans).unwrap();
/// assert!(errors.iter().all(|e| (e - 0.2).abs() < 1e-12));
/// ```
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] when the lists differ in length,
/// [`MotionError::InvalidEvalParameter`] for a pair with an index past the poses.
pub fn rpe(
    ground_truth: &[Pose],
    estimate: &[Pose],
    pairs: &[(usize, usize)],
    relation: Relation,
) -> Result<Vec<f64>, MotionError> {
    same_count(
        ground_truth.len(),
        estimate.len(),
        "the relative pose error",
    )?;
    let relative = |poses: &[Pose], i: usize, j: usize| -> Isometry3<f64> {
        isometry(&poses[i]).inv_mul(&isometry(&poses[j]))
    };
    pairs
        .iter()
        .map(|&(i, j)| {
            if i.max(j) >= ground_truth.len() {
                return Err(MotionError::InvalidEvalParameter {
                    name: "a pose index of an RPE pair",
                    value: i.max(j) as f64,
                    expected: "give pairs of indices of the associated poses",
                });
            }
            let (g, e) = (relative(ground_truth, i, j), relative(estimate, i, j));
            if relation == Relation::Point {
                let gap = g.translation.vector.norm() - e.translation.vector.norm();
                return Ok(gap.abs());
            }
            let error = g.inv_mul(&e);
            Ok(of_error(
                relation,
                &error.rotation,
                error.translation.vector.norm(),
            ))
        })
        .collect()
}

/// The unit of an RPE delta.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DeltaUnit {
    /// Poses: `j = i + delta`.
    Frames,
    /// Metres of path along the trajectory.
    Meters,
    /// Degrees of rotation.
    Degrees,
    /// Radians of rotation.
    Radians,
}

impl DeltaUnit {
    /// The unit as evo writes it: `frames`, `m`, `deg`, `rad`.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Frames => "frames",
            Self::Meters => "m",
            Self::Degrees => "deg",
            Self::Radians => "rad",
        }
    }
}

/// The distance between the poses of an RPE pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delta {
    /// How far: a whole number of frames, or a positive length or angle.
    pub value: f64,
    /// In what.
    pub unit: DeltaUnit,
}

/// How [`rpe_pairs`] forms the pairs of poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairOptions {
    /// The distance between a pair's poses.
    pub delta: Delta,
    /// Every pose starts a pair (evo's `--all_pairs`), instead of each pair starting
    /// where the one before ended.
    pub all_pairs: bool,
    /// For all pairs in metres or angles: how far a pair's distance may be from the
    /// delta, as a fraction of it (evo's `--delta_tol`).
    pub rel_tol: f64,
}

impl PairOptions {
    /// Consecutive pairs `delta` frames apart (evo's default is 1).
    pub fn frames(delta: usize) -> Self {
        Self {
            delta: Delta {
                value: delta as f64,
                unit: DeltaUnit::Frames,
            },
            all_pairs: false,
            rel_tol: DEFAULT_REL_DELTA_TOL,
        }
    }
}

/// The pose pairs `(i, j)`, `i < j`, of the relative pose error, formed on `poses` as
/// evo 1.38 forms them (docs/math.md §14). The caller picks whose poses: the ground
/// truth's (evo's `--pairs_from_reference`), or the aligned estimate's (evo's default).
///
/// - Frames, consecutive: `(0, d), (d, 2d), ..` while `j < n`; all pairs: `(i, i + d)`
///   for every `i`.
/// - Metres or an angle, consecutive: from `i = 0`, `j` is the first pose where the
///   path length (or the rotation angle between neighbours) summed from `i` reaches the
///   delta; the next pair starts at `j`.
/// - Metres, all pairs: for each `i`, the `j > i` whose summed path length from `i` is
///   nearest the delta (the first of equally near ones), if within `rel_tol * delta`.
/// - An angle, all pairs: every `(i, j)` whose direct rotation angle `angle(R_i^T R_j)`
///   is within `rel_tol * delta` of the delta. This compares every pair: `n^2 / 2` angles.
///
/// # Errors
/// [`MotionError::InvalidEvalParameter`] for a delta that is not positive and finite,
/// frames that are not a whole number, an angle above 180 degrees for all pairs (no
/// two rotations are further apart), or a negative tolerance;
/// [`MotionError::NoPosePairs`] when no pair forms (a delta longer than the trajectory).
pub fn rpe_pairs(
    poses: &[Pose],
    options: &PairOptions,
) -> Result<Vec<(usize, usize)>, MotionError> {
    let Delta { value, unit } = options.delta;
    let invalid = |name, value, expected| MotionError::InvalidEvalParameter {
        name,
        value,
        expected,
    };
    if !(value > 0.0 && value.is_finite()) {
        return Err(invalid(
            "the RPE delta",
            value,
            "give a positive finite delta",
        ));
    }
    if !(options.rel_tol >= 0.0 && options.rel_tol.is_finite()) {
        return Err(invalid(
            "the RPE delta tolerance",
            options.rel_tol,
            "give a finite fraction of the delta >= 0, e.g. 0.1",
        ));
    }
    let n = poses.len();
    let angle = |a: &Pose, b: &Pose| rotation_angle(a.rotation(), b.rotation());
    let (pairs, extent) = match unit {
        DeltaUnit::Frames => {
            if value.fract() != 0.0 || value > usize::MAX as f64 {
                return Err(invalid(
                    "the RPE delta in frames",
                    value,
                    "give a whole number of frames, 1 or more",
                ));
            }
            let d = value as usize;
            let starts: Box<dyn Iterator<Item = usize>> = if options.all_pairs {
                Box::new(0..n)
            } else {
                Box::new((0..n).step_by(d))
            };
            let pairs = starts
                .filter(|&i| i.checked_add(d).is_some_and(|j| j < n))
                .map(|i| (i, i + d))
                .collect();
            (pairs, n.saturating_sub(1) as f64)
        }
        DeltaUnit::Meters => {
            let steps: Vec<f64> = poses
                .windows(2)
                .map(|w| (w[1].translation() - w[0].translation()).norm())
                .collect();
            let pairs = if options.all_pairs {
                nearest_pairs(&steps, value, options.rel_tol * value)
            } else {
                consecutive_pairs(&steps, value)
            };
            (pairs, steps.iter().sum())
        }
        DeltaUnit::Degrees | DeltaUnit::Radians => {
            let delta = if unit == DeltaUnit::Degrees {
                value.to_radians()
            } else {
                value
            };
            let steps: Vec<f64> = poses.windows(2).map(|w| angle(&w[0], &w[1])).collect();
            let pairs = if options.all_pairs {
                if delta > std::f64::consts::PI {
                    return Err(invalid(
                        "the RPE delta angle for all pairs",
                        value,
                        "give at most 180 degrees (pi radians): no two rotations are further apart",
                    ));
                }
                let tol = options.rel_tol * delta;
                let mut pairs = Vec::new();
                for i in 0..n {
                    for j in i + 1..n {
                        if (angle(&poses[i], &poses[j]) - delta).abs() <= tol {
                            pairs.push((i, j));
                        }
                    }
                }
                pairs
            } else {
                consecutive_pairs(&steps, delta)
            };
            let total: f64 = steps.iter().sum();
            (
                pairs,
                if unit == DeltaUnit::Degrees {
                    total.to_degrees()
                } else {
                    total
                },
            )
        }
    };
    if pairs.is_empty() {
        return Err(MotionError::NoPosePairs {
            delta: value,
            unit: unit.symbol(),
            poses: n,
            extent,
            all_pairs: options.all_pairs,
        });
    }
    Ok(pairs)
}

/// Consecutive pairs: from `i = 0`, the first `j` where the steps summed from `i`
/// reach `delta`; then on from `j`.
fn consecutive_pairs(steps: &[f64], delta: f64) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    let (mut start, mut run) = (0, 0.0);
    for (k, step) in steps.iter().enumerate() {
        run += step;
        if run >= delta {
            pairs.push((start, k + 1));
            (start, run) = (k + 1, 0.0);
        }
    }
    pairs
}

/// All pairs: for each `i`, the `j > i` whose distance `d_j - d_i` (`d` the summed
/// steps from the first pose) is nearest `delta`, the first of equals, if within `tol`.
fn nearest_pairs(steps: &[f64], delta: f64, tol: f64) -> Vec<(usize, usize)> {
    let mut distances = Vec::with_capacity(steps.len() + 1);
    distances.push(0.0);
    let mut sum = 0.0;
    for step in steps {
        sum += step;
        distances.push(sum);
    }
    let mut pairs = Vec::new();
    for i in 0..distances.len().saturating_sub(1) {
        // d_j - d_i grows with j: the nearest is at the crossing of delta, or beside it
        let after = &distances[i + 1..];
        let k = after.partition_point(|d| d - distances[i] < delta);
        let gap = |k: usize| (after[k] - distances[i] - delta).abs();
        let mut best = k.min(after.len() - 1);
        if k > 0 && gap(k - 1) <= gap(best) {
            best = k - 1;
        }
        // the first of equal distances (poses that do not move)
        while best > 0 && after[best - 1] == after[best] {
            best -= 1;
        }
        if gap(best) <= tol {
            pairs.push((i, i + 1 + best));
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::evo_reference::{APE, Align, RPE};
    use crate::eval::testdata::evo_trajectory;
    use crate::eval::{AlignMethod, Stats, align};
    use nalgebra::Vector3;

    fn aligned(gt: &[Pose], est: &[Pose], how: Align) -> Vec<Pose> {
        let (method, first) = match how {
            Align::None => (AlignMethod::None, None),
            Align::Se3 => (AlignMethod::Se3, None),
            Align::Sim3 => (AlignMethod::Sim3, None),
            Align::Origin => (AlignMethod::Origin, None),
            Align::Se3First10 => (AlignMethod::Se3, Some(10)),
        };
        align(&method, gt, est, first).unwrap().apply_all(est)
    }

    fn assert_stats(errors: &[f64], expected: &[f64; 7], count: usize, what: &str) {
        let s = Stats::new(errors).unwrap();
        let got = [s.rmse, s.mean, s.median, s.std, s.min, s.max, s.sse];
        assert_eq!(s.count, count, "{what}: count");
        for (name, (g, e)) in ["rmse", "mean", "median", "std", "min", "max", "sse"]
            .iter()
            .zip(got.iter().zip(expected))
        {
            assert!(
                (g - e).abs() <= 1e-9 * e.abs().max(1.0),
                "{what}: {name} {g} vs evo {e}"
            );
        }
    }

    /// APE for every relation and alignment gives the numbers evo 1.38.1 printed.
    #[test]
    fn ape_matches_evo() {
        let (gt, est) = evo_trajectory(40);
        for (relation, how, expected, count) in APE {
            let errors = ape(&gt, &aligned(&gt, &est, *how), *relation).unwrap();
            assert_stats(
                &errors,
                expected,
                *count,
                &format!("APE {relation} {how:?}"),
            );
        }
    }

    /// RPE for every relation, pairs in frames, metres and angles, consecutive and all,
    /// from either trajectory, unaligned and after sim3, gives evo 1.38.1's numbers and
    /// counts.
    #[test]
    fn rpe_matches_evo() {
        let (gt, est) = evo_trajectory(40);
        for (relation, unit, delta, all_pairs, from_gt, how, expected, count) in RPE {
            let est = aligned(&gt, &est, *how);
            let options = PairOptions {
                delta: Delta {
                    value: *delta,
                    unit: *unit,
                },
                all_pairs: *all_pairs,
                rel_tol: DEFAULT_REL_DELTA_TOL,
            };
            let pairs = rpe_pairs(if *from_gt { &gt } else { &est }, &options).unwrap();
            let errors = rpe(&gt, &est, &pairs, *relation).unwrap();
            let what =
                format!("RPE {relation} {delta} {unit:?} all {all_pairs} gt {from_gt} {how:?}");
            assert_stats(&errors, expected, *count, &what);
        }
    }

    fn straight(n: usize, step: f64, yaw_rate: f64) -> Vec<Pose> {
        (0..n)
            .map(|k| {
                let k = k as f64;
                Pose::new(
                    UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_rate * k),
                    Vector3::new(step * k, 0.0, 0.0),
                )
            })
            .collect()
    }

    /// A constant-velocity estimate 2 % too fast, turning 0.01 rad a frame too much:
    /// every relation of every delta-frame pair is known in closed form.
    #[test]
    fn rpe_of_a_constant_velocity_error_is_closed_form() {
        let gt = straight(21, 1.0, 0.0);
        let est: Vec<Pose> = (0..21)
            .map(|k| {
                let k = k as f64;
                Pose::new(
                    UnitQuaternion::from_euler_angles(0.0, 0.0, 0.01 * k),
                    Vector3::new(1.02 * k, 0.0, 0.0),
                )
            })
            .collect();
        let pairs = rpe_pairs(&gt, &PairOptions::frames(4)).unwrap();
        assert_eq!(pairs, [(0, 4), (4, 8), (8, 12), (12, 16), (16, 20)]);
        // E_err = (G_i^-1 G_j)^-1 (E_i^-1 E_j): rotation 0.04 rad, translation
        // R(-0.01 i)^T ... = the estimate's step back in the ground truth's frame
        for &(i, j) in &pairs {
            let theta = 0.04;
            let (ci, si) = ((0.01 * i as f64).cos(), (0.01 * i as f64).sin());
            // E_i^-1 E_j translation: R_i^T (t_j - t_i) = (4.08 ci, -4.08 si, 0)
            let d = Vector3::new(4.08 * ci, -4.08 * si, 0.0);
            let t_err = d - Vector3::new(4.0, 0.0, 0.0);
            let got = |r| rpe(&gt, &est, &[(i, j)], r).unwrap()[0];
            assert!((got(Relation::Trans) - t_err.norm()).abs() < 1e-12);
            assert!((got(Relation::AngleRad) - theta).abs() < 1e-12);
            assert!((got(Relation::AngleDeg) - theta.to_degrees()).abs() < 1e-10);
            // |R - I|_F^2 = 2 (3 - tr R) = 4 (1 - cos theta)
            let rot = (4.0 * (1.0 - theta.cos())).sqrt();
            assert!((got(Relation::Rot) - rot).abs() < 1e-12);
            assert!((got(Relation::Full) - rot.hypot(t_err.norm())).abs() < 1e-12);
            assert!((got(Relation::Point) - 0.08).abs() < 1e-12);
        }
        // all pairs: every start
        let all = rpe_pairs(
            &gt,
            &PairOptions {
                all_pairs: true,
                ..PairOptions::frames(4)
            },
        )
        .unwrap();
        assert_eq!(all.len(), 17);
        assert_eq!(all[16], (16, 20));
    }

    #[test]
    fn pairs_in_metres_and_angles() {
        // 1 m a frame, 0.1 rad a frame
        let poses = straight(11, 1.0, 0.1);
        let by = |value, unit, all_pairs| {
            rpe_pairs(
                &poses,
                &PairOptions {
                    delta: Delta { value, unit },
                    all_pairs,
                    rel_tol: 0.1,
                },
            )
        };
        assert_eq!(
            by(2.5, DeltaUnit::Meters, false).unwrap(),
            [(0, 3), (3, 6), (6, 9)]
        );
        // 2.9 m: 3 m is within 0.29, 2 m is not
        assert_eq!(by(2.9, DeltaUnit::Meters, true).unwrap().len(), 8);
        assert!(matches!(
            by(2.5, DeltaUnit::Meters, true),
            Err(MotionError::NoPosePairs { .. })
        ));
        assert_eq!(
            by(0.25, DeltaUnit::Radians, false).unwrap(),
            [(0, 3), (3, 6), (6, 9)]
        );
        assert_eq!(
            by(0.3f64.to_degrees(), DeltaUnit::Degrees, true).unwrap(),
            (0..8).map(|i| (i, i + 3)).collect::<Vec<_>>()
        );
        let err = by(200.0, DeltaUnit::Degrees, true).unwrap_err();
        assert!(
            matches!(err, MotionError::InvalidEvalParameter { .. }),
            "{err}"
        );
    }

    #[test]
    fn deltas_longer_than_the_trajectory_or_invalid_are_errors() {
        let poses = straight(5, 1.0, 0.0);
        let err = rpe_pairs(&poses, &PairOptions::frames(5)).unwrap_err();
        assert!(
            matches!(err, MotionError::NoPosePairs { poses: 5, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("span 4 frames"), "{err}");
        let metres = PairOptions {
            delta: Delta {
                value: 4.5,
                unit: DeltaUnit::Meters,
            },
            ..PairOptions::frames(1)
        };
        let err = rpe_pairs(&poses, &metres).unwrap_err();
        assert!(err.to_string().contains("span 4 m"), "{err}");
        for value in [0.0, -1.0, f64::NAN, 1.5] {
            let options = PairOptions {
                delta: Delta {
                    value,
                    unit: DeltaUnit::Frames,
                },
                ..PairOptions::frames(1)
            };
            assert!(matches!(
                rpe_pairs(&poses, &options),
                Err(MotionError::InvalidEvalParameter { .. })
            ));
        }
        assert!(matches!(
            rpe(&poses, &poses, &[(0, 5)], Relation::Trans),
            Err(MotionError::InvalidEvalParameter { .. })
        ));
        assert!(matches!(
            ape(&poses, &poses[1..], Relation::Trans),
            Err(MotionError::PoseCountMismatch { .. })
        ));
    }

    #[test]
    fn relation_names_round_trip() {
        for r in Relation::ALL {
            assert_eq!(r.name().parse::<Relation>().unwrap(), r);
        }
        let err = "trans-part".parse::<Relation>().unwrap_err();
        assert!(err.to_string().contains("angle-deg"), "{err}");
    }
}
