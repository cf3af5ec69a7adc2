use rayon::prelude::*;

use crate::parametrization::Parametrization;
use crate::time::{Time, TimeSpan, Timestamps};
use crate::{MotionError, Pose};

/// The data parameters `ubar_0 = 0 <= .. <= ubar_m = 1` of the poses (docs/math.md §4).
///
/// `radius` weighs rotation against translation in chord lengths; `timestamps` are
/// needed for [`Parametrization::Time`].
///
/// ```
/// use motion_core::{Pose, design::{Parametrization, parameters}};
/// let at = |x: f64| Pose::try_from_xyzw([0., 0., 0., 1.], [x, 0., 0.]).unwrap();
/// let poses = [at(0.0), at(1.0), at(4.0)];
/// let u = parameters(&poses, Parametrization::Chord, 1.0, None).unwrap();
/// assert_eq!(u, vec![0.0, 0.25, 1.0]);
/// ```
///
/// # Errors
/// [`MotionError::TooFewPoses`] for fewer than 2 poses; for chord-like
/// parameters [`MotionError::NoMotion`] when all poses coincide; for time parameters
/// [`MotionError::MissingTimestamps`], [`MotionError::TimestampCount`],
/// [`MotionError::InvalidPose`] for a NaN or infinite timestamp and
/// [`MotionError::TimestampsNotIncreasing`].
pub fn parameters(
    poses: &[Pose],
    kind: Parametrization,
    radius: f64,
    timestamps: Option<&Timestamps>,
) -> Result<Vec<f64>, MotionError> {
    let m = poses.len().saturating_sub(1);
    if m == 0 {
        return Err(MotionError::TooFewPoses {
            found: poses.len(),
            needed: 2,
            why: "for parameters",
        });
    }
    if kind == Parametrization::Time {
        return time_parameters(poses.len(), timestamps);
    }
    if kind == Parametrization::Uniform {
        return Ok((0..=m)
            .map(|k| if k == m { 1.0 } else { k as f64 / m as f64 })
            .collect());
    }
    let mut steps = chord_lengths(poses, radius);
    if kind == Parametrization::Centripetal {
        steps.iter_mut().for_each(|d| *d = d.sqrt());
    }
    let total: f64 = steps.iter().sum();
    if !(total > 0.0) {
        return Err(MotionError::NoMotion { params: kind });
    }
    Ok(cumulative(&steps, total))
}

/// The data parameters `0 = ubar_0 < .. < ubar_m < 1` of the poses of a closed loop
/// (docs/math.md §16): as [`parameters`], but the step from the last pose back to the
/// first counts, so `ubar_k` is the share of the loop before pose `k`. With time
/// parameters that step is the median step between the timestamps
/// ([`loop_time_span`]).
///
/// ```
/// use motion_core::{Pose, design::{Parametrization, loop_parameters}};
/// let at = |x: f64, y: f64| Pose::try_from_xyzw([0., 0., 0., 1.], [x, y, 0.]).unwrap();
/// let square = [at(0., 0.), at(1., 0.), at(1., 1.), at(0., 1.)];
/// let u = loop_parameters(&square, Parametrization::Chord, 1.0, None).unwrap();
/// assert_eq!(u, vec![0.0, 0.25, 0.5, 0.75]);
/// ```
///
/// # Errors
/// [`MotionError::TooFewPoses`] for fewer than 3 poses; [`MotionError::NoMotion`] when
/// all poses coincide; for time parameters the errors of [`parameters`] and
/// [`MotionError::ClosedTimeParameters`] when the median step is zero.
pub fn loop_parameters(
    poses: &[Pose],
    kind: Parametrization,
    radius: f64,
    timestamps: Option<&Timestamps>,
) -> Result<Vec<f64>, MotionError> {
    let count = poses.len();
    if count < 3 {
        return Err(MotionError::TooFewPoses {
            found: count,
            needed: 3,
            why: "for a closed motion",
        });
    }
    let mut steps = match kind {
        Parametrization::Time => {
            // the checks of open time parameters: count, order, a span
            time_parameters(count, timestamps)?;
            let tau = timestamps.ok_or(MotionError::MissingTimestamps)?;
            let span = loop_time_span(tau).ok_or(MotionError::ClosedTimeParameters)?;
            return Ok(tau.iter().map(|t| span.parameter(t)).collect());
        }
        Parametrization::Uniform => vec![1.0; count],
        Parametrization::Chord | Parametrization::Centripetal => {
            let mut steps = chord_lengths(poses, radius);
            let closing = [poses[count - 1], poses[0]];
            steps.extend(chord_lengths(&closing, radius));
            steps
        }
    };
    if kind == Parametrization::Centripetal {
        steps.iter_mut().for_each(|d| *d = d.sqrt());
    }
    let total: f64 = steps.iter().sum();
    if !(total > 0.0) {
        return Err(MotionError::NoMotion { params: kind });
    }
    let mut sum = 0.0;
    Ok(steps[..count]
        .iter()
        .map(|d| {
            let u = sum / total;
            sum += d;
            u
        })
        .collect())
}

/// The time span of a closed loop's time parameters (docs/math.md §16): from `tau_0`
/// to `tau_m` plus the closing step, the median step between consecutive timestamps
/// (in their unit, exact for nanoseconds), so that `u = 1` comes one typical step after
/// the last pose. `None` for fewer than 2 timestamps or a median step that is not
/// positive.
///
/// ```
/// use motion_core::design::loop_time_span;
/// use motion_core::time::{Time, Timestamps};
/// let tau = Timestamps::from_seconds(vec![10.0, 11.0, 13.0, 14.0]).unwrap();
/// assert_eq!(loop_time_span(&tau).unwrap().last, Time::Seconds(15.0));
/// ```
pub fn loop_time_span(timestamps: &Timestamps) -> Option<TimeSpan> {
    let count = timestamps.len();
    if count < 2 {
        return None;
    }
    let first = timestamps.get(0)?;
    let last = match (timestamps.nanoseconds(), timestamps.seconds()) {
        (Some(ns), _) => {
            let mut steps: Vec<i64> = ns.windows(2).map(|w| w[1] - w[0]).collect();
            steps.sort_unstable();
            let step = steps[steps.len() / 2];
            (step > 0).then(|| Time::Nanoseconds(ns[count - 1] + step))?
        }
        (_, Some(s)) => {
            let mut steps: Vec<f64> = s.windows(2).map(|w| w[1] - w[0]).collect();
            steps.sort_unstable_by(f64::total_cmp);
            let step = steps[steps.len() / 2];
            (step > 0.0).then(|| Time::Seconds(s[count - 1] + step))?
        }
        _ => return None,
    };
    Some(TimeSpan { first, last })
}

/// The time span that maps times to `u` for a fit with `options` on poses with
/// `timestamps`: `None` unless the fit has time parameters; for a closed fit the
/// loop's ([`loop_time_span`]), else the timestamps' own.
pub fn fit_time_span(
    options: &crate::design::FitOptions,
    timestamps: Option<&Timestamps>,
) -> Option<TimeSpan> {
    let tau = timestamps.filter(|_| options.params == Parametrization::Time)?;
    if options.closed {
        loop_time_span(tau)
    } else {
        tau.span()
    }
}

/// The chord lengths between consecutive poses,
/// `d_k = sqrt(|t_k - t_(k-1)|^2 + (R theta_k)^2)`, `theta_k` the angle of the relative
/// rotation (docs/math.md §4).
///
/// ```
/// use motion_core::{Pose, design::chord_lengths};
/// let a = Pose::identity();
/// let b = Pose::try_from_xyzw([0., 0., 0., 1.], [3., 4., 0.]).unwrap();
/// assert_eq!(chord_lengths(&[a, b], 10.0), vec![5.0]);
/// ```
pub fn chord_lengths(poses: &[Pose], radius: f64) -> Vec<f64> {
    poses
        .par_windows(2)
        .with_min_len(1 << 14)
        .map(|w| {
            ((w[1].translation() - w[0].translation()).norm_squared()
                + (radius * w[0].angle_to(&w[1])).powi(2))
            .sqrt()
        })
        .collect()
}

/// `0, d_1/sum, (d_1+d_2)/sum, .., 1`.
fn cumulative(steps: &[f64], total: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(steps.len() + 1);
    out.push(0.0);
    let mut sum = 0.0;
    for d in &steps[..steps.len() - 1] {
        sum += d;
        out.push((sum / total).min(1.0));
    }
    out.push(1.0);
    out
}

/// `ubar_k = u(tau_k)` by [`crate::time::TimeSpan::parameter`], the formula samples at
/// given times use too. Equal consecutive times are allowed (two data terms at one
/// parameter); decreasing ones are not.
fn time_parameters(count: usize, timestamps: Option<&Timestamps>) -> Result<Vec<f64>, MotionError> {
    let tau = timestamps.ok_or(MotionError::MissingTimestamps)?;
    if tau.len() != count {
        return Err(MotionError::TimestampCount {
            found: tau.len(),
            poses: count,
        });
    }
    let decreasing = match (tau.seconds(), tau.nanoseconds()) {
        (Some(s), _) => (1..count).find(|&k| !(s[k] >= s[k - 1])),
        (_, Some(ns)) => (1..count).find(|&k| ns[k] < ns[k - 1]),
        _ => None,
    };
    if let Some(k) = decreasing {
        return Err(MotionError::TimestampsNotIncreasing {
            index: k,
            previous: tau.text(k - 1).to_string(),
            time: tau.text(k).to_string(),
        });
    }
    let span = tau.span().ok_or(MotionError::MissingTimestamps)?;
    if span.first == span.last {
        return Err(MotionError::NoTimeSpan {
            time: tau.text(0).to_string(),
        });
    }
    Ok(tau.iter().map(|t| span.parameter(t)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nurbs_book_example_9_1_chord_parameters() {
        let pts = [(0., 0.), (3., 4.), (-1., 4.), (-4., 0.), (-4., -3.)];
        let poses: Vec<Pose> = pts
            .iter()
            .map(|&(x, y)| Pose::try_from_xyzw([0., 0., 0., 1.], [x, y, 0.]).unwrap())
            .collect();
        let u = parameters(&poses, Parametrization::Chord, 1.0, None).unwrap();
        let expected = [0.0, 5.0 / 17.0, 9.0 / 17.0, 14.0 / 17.0, 1.0];
        for (a, b) in u.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn chord_weighs_rotation_by_radius() {
        let half = 0.25f64; // rotation by 0.5 rad
        let a = Pose::identity();
        let b = Pose::try_from_xyzw([0., 0., half.sin(), half.cos()], [0., 0., 0.]).unwrap();
        let c = Pose::try_from_xyzw([0., 0., half.sin(), half.cos()], [3., 0., 0.]).unwrap();
        // d_1 = R * 0.5 = 1 with R = 2, d_2 = 3
        let u = parameters(&[a, b, c], Parametrization::Chord, 2.0, None).unwrap();
        assert!((u[1] - 0.25).abs() < 1e-15);
        let u = parameters(&[a, b, c], Parametrization::Centripetal, 2.0, None).unwrap();
        assert!((u[1] - 1.0 / (1.0 + 3f64.sqrt())).abs() < 1e-15);
    }

    #[test]
    fn time_parameters_allow_equal_but_not_decreasing_timestamps() {
        let poses = [Pose::identity(); 3];
        let time = |values: &[f64]| {
            parameters(
                &poses,
                Parametrization::Time,
                1.0,
                Some(&Timestamps::from_seconds(values.to_vec()).unwrap()),
            )
        };
        assert_eq!(time(&[10.0, 11.0, 14.0]).unwrap(), vec![0.0, 0.25, 1.0]);
        assert_eq!(time(&[10.0, 10.0, 14.0]).unwrap(), vec![0.0, 0.0, 1.0]);
        let err = time(&[10.0, 9.5, 14.0]).unwrap_err();
        assert!(matches!(
            &err,
            MotionError::TimestampsNotIncreasing { index: 1, previous, time } if previous == "10.0" && time == "9.5"
        ));
        assert!(matches!(
            time(&[3.0, 3.0, 3.0]).unwrap_err(),
            MotionError::NoTimeSpan { .. }
        ));
        let err = parameters(&poses, Parametrization::Time, 1.0, None).unwrap_err();
        assert!(matches!(err, MotionError::MissingTimestamps));
    }

    #[test]
    fn nanosecond_time_parameters_difference_in_integers() {
        // 1.4e18 ns: consecutive stamps 1 ns apart are one f64 apart only after differencing
        let base = 1_403_636_579_758_555_392i64;
        let ns = Timestamps::from_nanoseconds(vec![base, base + 1, base + 3, base + 4]);
        let u = parameters(
            &[Pose::identity(); 4],
            Parametrization::Time,
            1.0,
            Some(&ns),
        )
        .unwrap();
        assert_eq!(u, vec![0.0, 0.25, 0.75, 1.0]);
    }

    #[test]
    fn all_equal_poses_have_no_chord_length() {
        let poses = [Pose::identity(); 4];
        assert!(matches!(
            parameters(&poses, Parametrization::Chord, 1.0, None),
            Err(MotionError::NoMotion {
                params: Parametrization::Chord
            })
        ));
        assert_eq!(
            parameters(&poses, Parametrization::Uniform, 1.0, None).unwrap(),
            vec![0.0, 1. / 3., 2. / 3., 1.0]
        );
    }
}
