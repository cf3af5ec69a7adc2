//! The time offset between an estimate and a ground-truth motion (docs/math.md §14).

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::align::{AlignMethod, Alignment, align_posyaw, align_se3, align_sim3};
use crate::{DerivativeOrder, Frame, Motion, MotionError, Pose};

/// Gauss-Newton stops once a step is below this many seconds.
const STEP_TOLERANCE: f64 = 1e-10;

/// Below this fraction of `sum |v_j|^2` what is left of the velocities once the
/// alignment has absorbed what it can says nothing about the offset.
const OBSERVABLE: f64 = 1e-12;

/// How a motion's parameter maps to time: `u = (tau - start) / span`, seconds (time
/// parameters, docs/math.md §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionTimes {
    /// The time at `u = 0`.
    pub start: f64,
    /// The duration `T`, from `u = 0` to `u = 1`.
    pub span: f64,
}

/// How [`estimate_time_offset`] searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetOptions {
    /// The offsets searched, seconds: `[-1, 1]` by default.
    pub range: (f64, f64),
    /// The alignment re-solved at every offset: one of the least-squares alignments
    /// `none`, `se3`, `sim3`, `posyaw`.
    pub align: AlignMethod,
    /// Offsets of a first even grid over the range, from whose best Gauss-Newton starts.
    pub grid: usize,
    /// The most Gauss-Newton steps.
    pub max_iterations: usize,
}

impl Default for OffsetOptions {
    fn default() -> Self {
        Self {
            range: (-1.0, 1.0),
            align: AlignMethod::Se3,
            grid: 201,
            max_iterations: 50,
        }
    }
}

/// The estimated time offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeOffset {
    /// The offset `d`, seconds: the estimate's time `s` is the ground truth's `s + d`.
    pub offset: f64,
    /// Its standard error, seconds, from the residuals.
    pub std_error: f64,
    /// The aligned positions' root mean square residual at the offset, metres.
    pub rmse: f64,
    /// The alignment at the offset.
    pub alignment: Alignment,
    /// How many estimate poses were used: those inside the ground truth's time span
    /// for every offset of the range.
    pub poses: usize,
    /// Gauss-Newton steps taken.
    pub iterations: usize,
}

/// The offset `d` in `options.range` that minimises the aligned translational APE
/// `sum_j |p(s_j + d) - A x_j|^2` of the estimate positions `x_j` at times `s_j`
/// against the ground-truth motion's positions `p`, with the alignment `A` re-solved at
/// every `d` (docs/math.md §14).
///
/// The best offset of an even grid over the range starts Gauss-Newton on `d`, whose
/// Jacobian is the ground truth's analytic velocity `p'(s_j + d)`; each step is halved
/// until the cost does not grow. The standard error is `sqrt(sigma^2 / c)`, with
/// `sigma^2 = sum |r_j|^2 / (3 n - 1 - k)` (`k` the alignment's parameters) and `c` what
/// is left of `sum |p'_j|^2` once the alignment's own linearised directions are
/// projected out.
///
/// ```
/// use motion_core::{Method, Pose};
/// use motion_core::design::{ControlOptions, control_motion};
/// use motion_core::eval::{MotionTimes, OffsetOptions, estimate_time_offset};
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let at = |x: f64, y: f64, z: f64| Pose::new(UnitQuaternion::identity(), Vector3::new(x, y, z));
/// let control = [at(0., 0., 0.), at(4., 1., 0.), at(5., 6., 1.), at(0., 8., 0.), at(-3., 3., 2.)];
/// let options = ControlOptions { degree: 3, method: Method::DualQuat, radius: Some(1.0), ..Default::default() };
/// let truth = control_motion(&control, &options).unwrap().motion;
/// let times = MotionTimes { start: 0.0, span: 10.0 };
/// // the estimate's clock runs 0.25 s behind
/// let stamps: Vec<f64> = (0..81).map(|k| 1.0 + 0.1 * k as f64).collect();
/// let poses: Vec<Pose> = stamps.iter().map(|s| truth.pose_at((s + 0.25) / 10.0).unwrap()).collect();
/// let found = estimate_time_offset(&truth, &times, &stamps, &poses, &OffsetOptions::default()).unwrap();
/// assert!((found.offset - 0.25).abs() < 1e-6);
/// ```
///
/// # Errors
/// [`MotionError::InvalidEvalParameter`] for a range, span or time that is not finite
/// (or a range whose ends are reversed, a span not positive, a grid below 2);
/// [`MotionError::PoseCountMismatch`] for a time count unlike the pose count;
/// [`MotionError::TooFewPoses`] when too few estimate times stay inside the ground
/// truth's span for every offset; [`MotionError::TimeOffset`] for the origin
/// alignment, or where the offset is not observable (the ground truth stands still, or
/// moves in a way the alignment mimics, such as a straight line at constant speed); the
/// alignment's errors; the motion's errors where it cannot be evaluated.
pub fn estimate_time_offset(
    ground_truth: &Motion,
    times: &MotionTimes,
    estimate_times: &[f64],
    estimate: &[Pose],
    options: &OffsetOptions,
) -> Result<TimeOffset, MotionError> {
    let invalid = |name, value, expected| MotionError::InvalidEvalParameter {
        name,
        value,
        expected,
    };
    let (lo, hi) = options.range;
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(invalid(
            "the start of the offset range",
            lo,
            "give a finite range of seconds whose start is at most its end, e.g. -1 to 1",
        ));
    }
    if !(times.span > 0.0 && times.span.is_finite() && times.start.is_finite()) {
        return Err(invalid(
            "the ground truth's time span",
            times.span,
            "give a finite start and a positive finite span in seconds",
        ));
    }
    if options.grid < 2 {
        return Err(invalid(
            "the number of grid offsets",
            options.grid as f64,
            "give 2 or more",
        ));
    }
    super::align::same_count(estimate_times.len(), estimate.len(), "the time offset")?;
    if let Some(&s) = estimate_times.iter().find(|s| !s.is_finite()) {
        return Err(invalid(
            "an estimate time",
            s,
            "give finite times in seconds",
        ));
    }
    let (needed, parameters) = match options.align {
        AlignMethod::None => (1, 0),
        AlignMethod::Se3 => (3, 6),
        AlignMethod::Sim3 => (3, 7),
        AlignMethod::PosYaw { .. } => (2, 4),
        AlignMethod::Origin => {
            return Err(MotionError::TimeOffset {
                problem: "the origin alignment is no least-squares fit to re-solve at each offset; \
                          use none, se3, sim3 or posyaw",
            });
        }
    };
    let end = times.start + times.span;
    let used: Vec<usize> = (0..estimate.len())
        .filter(|&j| estimate_times[j] + lo >= times.start && estimate_times[j] + hi <= end)
        .collect();
    // (with these counts the 3 n residuals also outnumber the 1 + k parameters)
    if used.len() < needed {
        return Err(MotionError::TooFewPoses {
            found: used.len(),
            needed,
            why: "at times inside the ground truth's span for every offset of the range",
        });
    }
    let x: Vec<Vector3<f64>> = used.iter().map(|&j| *estimate[j].translation()).collect();
    // the ground truth's positions (and velocities per second) at the times s_j + d
    let sample = |d: f64, order: DerivativeOrder| -> Result<Vec<Frame>, MotionError> {
        let us: Vec<f64> = used
            .iter()
            .map(|&j| ((estimate_times[j] + d - times.start) / times.span).clamp(0.0, 1.0))
            .collect();
        let mut frames = Vec::with_capacity(us.len());
        ground_truth.sample_at(&us, order, &mut frames)?;
        Ok(frames.iter().map(|f| f.per_time(times.span)).collect())
    };
    let fit = |y: &[Vector3<f64>]| -> Result<Alignment, MotionError> {
        match options.align {
            AlignMethod::Se3 => align_se3(y, &x),
            AlignMethod::Sim3 => align_sim3(y, &x),
            AlignMethod::PosYaw { up } => align_posyaw(y, &x, &up),
            _ => Ok(Alignment::identity()),
        }
    };
    let positions = |frames: &[Frame]| -> Vec<Vector3<f64>> {
        frames.iter().map(|f| *f.pose.translation()).collect()
    };
    let residuals = |y: &[Vector3<f64>], a: &Alignment| -> Vec<Vector3<f64>> {
        y.iter()
            .zip(&x)
            .map(|(y, x)| y - a.apply_point(x))
            .collect()
    };
    let cost = |d: f64| -> Result<f64, MotionError> {
        let y = positions(&sample(d, DerivativeOrder::Pose)?);
        let a = fit(&y)?;
        Ok(residuals(&y, &a).iter().map(|r| r.norm_squared()).sum())
    };

    let mut d = lo;
    let mut best = f64::INFINITY;
    for k in 0..options.grid {
        let at = lo + (hi - lo) * k as f64 / (options.grid - 1) as f64;
        let c = cost(at)?;
        if c < best {
            (d, best) = (at, c);
        }
    }
    let mut iterations = 0;
    while iterations < options.max_iterations {
        iterations += 1;
        let frames = sample(d, DerivativeOrder::Velocity)?;
        let y = positions(&frames);
        let a = fit(&y)?;
        let terms = projected(&frames, &residuals(&y, &a), &x, &a, &options.align)?;
        let mut step = -terms.gradient / terms.curvature;
        let mut accepted = false;
        for _ in 0..30 {
            let next = (d + step).clamp(lo, hi);
            let c = cost(next)?;
            if c <= best {
                (step, best, d) = (next - d, c, next);
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted || step.abs() < STEP_TOLERANCE {
            break;
        }
    }

    let frames = sample(d, DerivativeOrder::Velocity)?;
    let y = positions(&frames);
    let alignment = fit(&y)?;
    let r = residuals(&y, &alignment);
    let terms = projected(&frames, &r, &x, &alignment, &options.align)?;
    let sse: f64 = r.iter().map(|r| r.norm_squared()).sum();
    let k = 1 + parameters;
    let freedom = 3 * used.len() - k;
    let sigma2 = sse / freedom as f64;
    Ok(TimeOffset {
        offset: d,
        std_error: (sigma2 / terms.curvature).sqrt(),
        rmse: (sse / used.len() as f64).sqrt(),
        alignment,
        poses: used.len(),
        iterations,
    })
}

/// The offset's gradient and curvature of the linearised cost, the alignment's
/// parameters eliminated (the Schur complement of its block).
struct Projected {
    /// `g_d - H_da H_aa^-1 g_a`, with `g = J^T r`.
    gradient: f64,
    /// `H_dd - H_da H_aa^-1 H_ad`, with `H = J^T J`.
    curvature: f64,
}

/// [`Projected`] for the residuals `r_j = p(s_j + d) - A x_j`. Their derivatives: by `d`
/// the ground truth's velocity; a small rotation `w` (about the origin) and shift `tau`
/// of the alignment change `A x_j` by `w x z_j + tau` (`z_j = A x_j`), a step of its
/// log scale by `z_j - t`.
fn projected(
    frames: &[Frame],
    residuals: &[Vector3<f64>],
    x: &[Vector3<f64>],
    alignment: &Alignment,
    method: &AlignMethod,
) -> Result<Projected, MotionError> {
    let parameters = match method {
        AlignMethod::Se3 => 6,
        AlignMethod::Sim3 => 7,
        AlignMethod::PosYaw { .. } => 4,
        _ => 0,
    };
    let k = 1 + parameters;
    let mut normal = DMatrix::<f64>::zeros(k, k);
    let mut gradient = DMatrix::<f64>::zeros(k, 1);
    let mut jacobian = DMatrix::<f64>::zeros(3, k);
    for ((f, r), x) in frames.iter().zip(residuals).zip(x) {
        let z = alignment.apply_point(x);
        let cross = z.cross_matrix();
        jacobian.set_column(0, &f.velocity.unwrap_or_default().linear);
        match method {
            AlignMethod::Se3 | AlignMethod::Sim3 => {
                jacobian.view_mut((0, 1), (3, 3)).copy_from(&cross);
                jacobian
                    .view_mut((0, 4), (3, 3))
                    .copy_from(&(-Matrix3::identity()));
                if parameters == 7 {
                    jacobian.set_column(7, &(alignment.translation - z));
                }
            }
            AlignMethod::PosYaw { up } => {
                jacobian.set_column(1, &(cross * up.into_inner()));
                jacobian
                    .view_mut((0, 2), (3, 3))
                    .copy_from(&(-Matrix3::identity()));
            }
            _ => {}
        }
        normal += jacobian.transpose() * &jacobian;
        gradient += jacobian.transpose() * r;
    }
    let velocity = normal[(0, 0)];
    if !(velocity > 0.0) {
        return Err(still());
    }
    let (gradient, curvature) = if parameters == 0 {
        (gradient[(0, 0)], velocity)
    } else {
        let coupling = normal.view((1, 0), (parameters, 1)).clone_owned();
        let own = normal.view((1, 1), (parameters, parameters)).clone_owned();
        let Some(cholesky) = own.cholesky() else {
            return Err(unobservable());
        };
        let g_a = gradient.view((1, 0), (parameters, 1)).clone_owned();
        let solved = cholesky.solve(&coupling);
        (
            gradient[(0, 0)] - (solved.transpose() * g_a)[(0, 0)],
            velocity - (coupling.transpose() * solved)[(0, 0)],
        )
    };
    if !(curvature > OBSERVABLE * velocity) {
        return Err(unobservable());
    }
    Ok(Projected {
        gradient,
        curvature,
    })
}

fn still() -> MotionError {
    MotionError::TimeOffset {
        problem: "the ground truth does not move at these times, so no offset changes the error",
    }
}

fn unobservable() -> MotionError {
    MotionError::TimeOffset {
        problem: "the alignment mimics any change of the offset (the ground truth moves at \
                  constant velocity along these times, say); evaluate a stretch where it turns \
                  or changes speed, or give the offset",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Method;
    use crate::design::{ControlOptions, control_motion};
    use crate::eval::testdata::SplitMix;
    use nalgebra::UnitQuaternion;

    /// A 20 s ground truth that turns and climbs: a cubic B-spline of eight poses.
    fn ground_truth() -> Motion {
        let at = |x: f64, y: f64, z: f64, yaw: f64| {
            Pose::new(
                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
                Vector3::new(x, y, z),
            )
        };
        let control = [
            at(0.0, 0.0, 0.0, 0.0),
            at(6.0, 1.0, 0.5, 0.4),
            at(9.0, 7.0, 1.0, 1.2),
            at(4.0, 12.0, 1.0, 2.0),
            at(-3.0, 10.0, 2.0, 2.8),
            at(-6.0, 3.0, 1.5, 3.5),
            at(-2.0, -3.0, 0.5, 4.3),
            at(5.0, -4.0, 0.0, 5.0),
        ];
        let options = ControlOptions {
            degree: 3,
            method: Method::DualQuat,
            radius: Some(1.0),
            ..Default::default()
        };
        control_motion(&control, &options).unwrap().motion
    }

    /// The estimate: the ground truth resampled at times shifted by `offset`, with 3 mm
    /// of noise on each coordinate,
    /// seen from a frame turned by `rotation`.
    fn estimate(
        truth: &Motion,
        offset: f64,
        rotation: UnitQuaternion<f64>,
        rng: &mut SplitMix,
    ) -> (Vec<f64>, Vec<Pose>) {
        let frame = Alignment {
            rotation,
            translation: Vector3::new(3.0, -1.0, 2.0),
            scale: 1.0,
        };
        let stamps: Vec<f64> = (0..600).map(|k| 1.0 + 0.03 * k as f64).collect();
        let poses = stamps
            .iter()
            .map(|s| {
                let p = truth.pose_at((s + offset) / 20.0).unwrap();
                let noise = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.003;
                frame.apply(&Pose::new(*p.rotation(), p.translation() + noise))
            })
            .collect();
        (stamps, poses)
    }

    /// A known offset comes back from noisy resampled positions to within 1 ms, and the
    /// standard error describes the spread of the estimates over noise draws.
    #[test]
    fn recovers_a_known_offset_from_noisy_shifted_samples() {
        let truth = ground_truth();
        let times = MotionTimes {
            start: 0.0,
            span: 20.0,
        };
        let mut rng = SplitMix(3);
        let mut found = Vec::new();
        for (k, offset) in [0.137, -0.62, 0.004, 0.9, -0.2, -0.85]
            .into_iter()
            .enumerate()
        {
            // se3 undoes any frame; posyaw a frame turned about the up axis only
            let (align, rotation) = if k % 2 == 0 {
                (
                    AlignMethod::Se3,
                    UnitQuaternion::from_euler_angles(0.1, -0.2, 0.9),
                )
            } else {
                let up = Vector3::z_axis();
                (
                    AlignMethod::PosYaw { up },
                    UnitQuaternion::from_axis_angle(&up, 0.9),
                )
            };
            let (stamps, poses) = estimate(&truth, offset, rotation, &mut rng);
            // a grid of 50 ms finds the basin (the motion changes over seconds)
            let options = OffsetOptions {
                align,
                grid: 41,
                ..OffsetOptions::default()
            };
            let result = estimate_time_offset(&truth, &times, &stamps, &poses, &options).unwrap();
            assert!(
                (result.offset - offset).abs() < 1e-3,
                "{offset}: {result:?}"
            );
            assert!(
                result.std_error > 0.0 && result.std_error < 1e-3,
                "{result:?}"
            );
            // the residuals are the noise: 3 mm a coordinate
            assert!(
                (result.rmse - 0.003 * 3f64.sqrt()).abs() < 0.001,
                "{result:?}"
            );
            assert!(result.iterations < 10, "{result:?}");
            assert_eq!(result.poses, 600, "every time stays inside [0, 20] s");
            found.push(((result.offset - offset) / result.std_error, result));
        }
        // errors in units of the standard error are about standard normal
        let rms = (found.iter().map(|(z, _)| z * z).sum::<f64>() / found.len() as f64).sqrt();
        assert!(rms > 0.3 && rms < 2.5, "errors over standard errors: {rms}");
    }

    #[test]
    fn an_unobservable_offset_and_bad_input_are_errors() {
        // a straight line at constant speed: a shift in time is a shift in space
        let at = |x: f64| Pose::new(UnitQuaternion::identity(), Vector3::new(x, 0.5 * x, 0.0));
        let line = control_motion(
            &[at(0.0), at(10.0)],
            &ControlOptions {
                degree: 1,
                method: Method::DualQuat,
                radius: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap()
        .motion;
        let times = MotionTimes {
            start: 0.0,
            span: 10.0,
        };
        let stamps: Vec<f64> = (0..50).map(|k| 2.0 + 0.1 * k as f64).collect();
        let poses: Vec<Pose> = stamps
            .iter()
            .map(|s| line.pose_at(s / 10.0).unwrap())
            .collect();
        // (se3 would refuse the collinear positions; a yaw and a shift fit them)
        let posyaw = OffsetOptions {
            align: AlignMethod::PosYaw {
                up: Vector3::z_axis(),
            },
            ..OffsetOptions::default()
        };
        let err = estimate_time_offset(&line, &times, &stamps, &poses, &posyaw).unwrap_err();
        assert!(matches!(err, MotionError::TimeOffset { .. }), "{err}");
        assert!(err.to_string().contains("constant velocity"), "{err}");
        let origin = OffsetOptions {
            align: AlignMethod::Origin,
            ..OffsetOptions::default()
        };
        assert!(matches!(
            estimate_time_offset(&line, &times, &stamps, &poses, &origin),
            Err(MotionError::TimeOffset { .. })
        ));
        let reversed = OffsetOptions {
            range: (1.0, -1.0),
            ..OffsetOptions::default()
        };
        assert!(matches!(
            estimate_time_offset(&line, &times, &stamps, &poses, &reversed),
            Err(MotionError::InvalidEvalParameter { .. })
        ));
        // a range as long as the trajectory leaves no time inside it for every offset
        let wide = OffsetOptions {
            range: (-6.0, 6.0),
            ..OffsetOptions::default()
        };
        assert!(matches!(
            estimate_time_offset(&line, &times, &stamps, &poses, &wide),
            Err(MotionError::TooFewPoses { found: 0, .. })
        ));
        assert!(matches!(
            estimate_time_offset(
                &line,
                &times,
                &stamps[1..],
                &poses,
                &OffsetOptions::default()
            ),
            Err(MotionError::PoseCountMismatch { .. })
        ));
    }
}
