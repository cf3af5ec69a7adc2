//! The three jobs of docs/math.md §4: the poses as control points, interpolation and
//! approximation (smoothed or not, §11); and the residuals of a fit.

mod knots;
mod params;
mod residuals;

use std::fmt;

pub use crate::parametrization::Parametrization;
pub use knots::{KnotPlacement, place_knots};
pub use params::{chord_lengths, fit_time_span, loop_parameters, loop_time_span, parameters};
pub use residuals::{Residual, ResidualSummary, Residuals, Tolerance};

use crate::bspline::basis::MAX_DEGREE;
use crate::bspline::{self, BSplineCurve, Closure, Ends, KnotVector};
pub use crate::bspline::{Smoothing, SmoothingScore};
use crate::space::{ImageSpace, Method, alignment_flips, auto_radius, check_radius};
use crate::time::Timestamps;
use crate::{KnotProblem, Motion, MotionError, Point8, Pose};

/// Which job made a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The poses are the control points.
    #[serde(rename = "bspline")]
    ControlPoints,
    /// As many control points as poses: the motion passes through every pose.
    Interpolation,
    /// Least squares: fewer control points than poses, or smoothing (`lambda > 0`) with
    /// any number.
    Approximation,
}

impl Mode {
    /// The name used in files: `bspline`, `interpolation` or `approximation`.
    pub fn name(self) -> &'static str {
        match self {
            Mode::ControlPoints => "bspline",
            Mode::Interpolation => "interpolation",
            Mode::Approximation => "approximation",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A designed motion and how it came about.
#[derive(Debug, Clone)]
pub struct Design {
    /// The motion.
    pub motion: Motion,
    /// The job that made it.
    pub mode: Mode,
    /// The data parameters `ubar_k` of the poses (fits only).
    pub params: Option<Vec<f64>>,
    /// Indices of the poses whose quaternion sign hemisphere alignment flipped.
    pub flipped: Vec<usize>,
    /// The smoothing weight and its generalized cross-validation score (smoothed fits
    /// only).
    pub smoothing: Option<SmoothingScore>,
}

impl Design {
    /// Per-pose residuals of a fit at its data parameters (`None` for control-point
    /// mode): translation error `|t(ubar_k) - t_k|` and rotation error in degrees.
    ///
    /// # Errors
    /// The inner result fails as [`Residuals::compute`] does.
    pub fn residuals(&self, poses: &[Pose]) -> Option<Result<Residuals, MotionError>> {
        self.params
            .as_ref()
            .map(|u| Residuals::compute(&self.motion, poses, u))
    }
}

/// The degree used when none is given: cubic, the lowest degree whose motions have
/// continuous accelerations.
pub const DEFAULT_DEGREE: usize = 3;

/// The degree used for `count` poses when none is given: [`DEFAULT_DEGREE`], or the
/// highest the poses allow when they are too few for it (at least 1).
///
/// ```
/// use motion_core::design::default_degree;
/// assert_eq!(default_degree(100), 3);
/// assert_eq!(default_degree(3), 2);
/// ```
pub fn default_degree(count: usize) -> usize {
    DEFAULT_DEGREE.min(max_degree(count)).max(1)
}

/// Options of the fit job (interpolation or approximation).
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Degree `p`, 1 to [`MAX_DEGREE`] and at most the number of poses minus one.
    pub degree: usize,
    /// Number of control points `n + 1`: the number of poses (interpolation, the
    /// default) or fewer (approximation), at least `degree + 1`.
    pub control_points: Option<usize>,
    /// The image space.
    pub method: Method,
    /// Data parameters.
    pub params: Parametrization,
    /// Knot placement.
    pub knots: KnotPlacement,
    /// End treatment of an approximation.
    pub ends: Ends,
    /// Hemisphere alignment of the quaternions.
    pub align: bool,
    /// A hyperspherical radius replacing the automatic one.
    pub radius: Option<f64>,
    /// Penalised least squares (docs/math.md §11) instead of the plain fit: a weight
    /// `lambda >= 0` on `integral |C''|^2` (0 is the plain fit), or one chosen by
    /// generalized cross-validation. Needs degree 2 or more.
    pub smoothing: Option<Smoothing>,
    /// A closed (periodic) motion (docs/math.md §16): through or near the poses and
    /// back to the first, every derivative up to `p - 1` continuous at the seam. Needs
    /// 3 poses or more and more control points than the degree; `ends` does not apply
    /// (a loop has none), given knots are refused; smoothing penalises the whole loop,
    /// the seam included (docs/math.md §16). Time parameters close
    /// the loop one median step after the last timestamp ([`fit_time_span`]).
    pub closed: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            degree: DEFAULT_DEGREE,
            control_points: None,
            method: Method::DualQuat,
            params: Parametrization::Chord,
            knots: KnotPlacement::Average,
            ends: Ends::Pinned,
            align: true,
            radius: None,
            smoothing: None,
            closed: false,
        }
    }
}

/// Options of the control-point job.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlOptions {
    /// Degree `p`, 1 to [`MAX_DEGREE`] and at most the number of poses minus one.
    pub degree: usize,
    /// The image space.
    pub method: Method,
    /// Knot placement: clamped uniform (the default) or a given vector;
    /// [`KnotPlacement::Average`] is refused, there being no data parameters.
    pub knots: KnotPlacement,
    /// One weight per pose (default 1).
    pub weights: Option<Vec<f64>>,
    /// Hemisphere alignment of the quaternions.
    pub align: bool,
    /// A hyperspherical radius replacing the automatic one.
    pub radius: Option<f64>,
    /// A closed (periodic) motion: the poses are the loop's distinct control points
    /// on periodic uniform knots (docs/math.md §16). Needs 3 poses or more, more than
    /// the degree; given knots are refused.
    pub closed: bool,
}

impl Default for ControlOptions {
    fn default() -> Self {
        Self {
            degree: DEFAULT_DEGREE,
            method: Method::DualQuat,
            knots: KnotPlacement::Uniform,
            weights: None,
            align: true,
            radius: None,
            closed: false,
        }
    }
}

/// Parses weights written `w0,w1,...` (as on command lines); checking them against the
/// poses is [`control_motion`]'s job.
///
/// ```
/// use motion_core::design::parse_weights;
/// assert_eq!(parse_weights("1, 2.5,3"), Ok(vec![1.0, 2.5, 3.0]));
/// assert_eq!(parse_weights("1,x").unwrap_err(), "weight w1 is `x`: give numbers w0,w1,...");
/// ```
///
/// # Errors
/// A message naming the first entry that is not a number. Signs and sizes are
/// checked later, against the poses.
pub fn parse_weights(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .enumerate()
        .map(|(i, v)| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| format!("weight w{i} is `{}`: give numbers w0,w1,...", v.trim()))
        })
        .collect()
}

/// The highest degree `count` poses allow: `count - 1`, at most [`MAX_DEGREE`].
pub fn max_degree(count: usize) -> usize {
    count.saturating_sub(1).min(MAX_DEGREE)
}

/// Checks the pose count and the degree, with messages that say what to change.
fn check_degree(count: usize, degree: usize, why: &'static str) -> Result<(), MotionError> {
    if count < 2 {
        return Err(MotionError::TooFewPoses {
            found: count,
            needed: 2,
            why,
        });
    }
    let max = max_degree(count);
    if degree == 0 || degree > max {
        let why = if max < MAX_DEGREE {
            " (one less than the number of poses)"
        } else {
            " (the library's limit)"
        };
        return Err(MotionError::DegreeOutOfRange { degree, max, why });
    }
    Ok(())
}

/// Checks that `ctrl` control points of degree `p` fit `count` poses: more than `p`,
/// at most one per pose.
fn check_control_count(ctrl: usize, p: usize, count: usize) -> Result<(), MotionError> {
    if ctrl <= p || ctrl > count {
        return Err(MotionError::ControlCountOutOfRange {
            ctrl,
            degree: p,
            poses: count,
            min: p + 1,
            max: count,
        });
    }
    Ok(())
}

/// The radius in effect: the user's (checked) or the automatic one.
fn radius(poses: &[Pose], given: Option<f64>) -> Result<f64, MotionError> {
    given.map_or_else(|| Ok(auto_radius(poses)), check_radius)
}

/// The aligned image of every pose, as a function of its index.
fn image<'a>(
    space: &'a dyn ImageSpace,
    poses: &'a [Pose],
    flips: &'a [bool],
) -> impl Fn(usize) -> Point8 + Sync + 'a {
    move |k| {
        let x = space.to_image(&poses[k]);
        if flips[k] { -x } else { x }
    }
}

fn flips(poses: &[Pose], align: bool) -> Vec<bool> {
    if align {
        alignment_flips(poses)
    } else {
        vec![false; poses.len()]
    }
}

fn flipped(flips: &[bool]) -> Vec<usize> {
    flips
        .iter()
        .enumerate()
        .filter(|(_, f)| **f)
        .map(|(i, _)| i)
        .collect()
}

/// Interpolates (`control_points` = number of poses) or approximates (fewer) the
/// poses with a B-spline motion (docs/math.md §4).
///
/// ```
/// use motion_core::{Pose, design::{fit, FitOptions}};
/// let poses: Vec<Pose> = (0..6)
///     .map(|k| {
///         let a = 0.3 * k as f64;
///         Pose::try_from_xyzw([0., 0., (a / 2.).sin(), (a / 2.).cos()], [a.cos(), a.sin(), 0.1 * a]).unwrap()
///     })
///     .collect();
/// let design = fit(&poses, None, &FitOptions::default()).unwrap();
/// let residuals = design.residuals(&poses).unwrap().unwrap();
/// assert!(residuals.max_translation() < 1e-12); // interpolation hits every pose
///
/// let options = FitOptions { control_points: Some(4), ..FitOptions::default() };
/// let approx = fit(&poses, None, &options).unwrap();
/// assert_eq!(approx.motion.curve().control_points().len(), 4);
/// ```
///
/// # Errors
/// [`MotionError::TooFewPoses`] for fewer than 2 poses,
/// [`MotionError::DegreeOutOfRange`], [`MotionError::ControlCountOutOfRange`],
/// [`MotionError::InvalidRadius`]; the errors of [`parameters`] and
/// [`place_knots`]; [`MotionError::CoincidentPoses`] when interpolating poses whose
/// parameters repeat; [`MotionError::SchoenbergWhitney`] or
/// [`MotionError::Singular`] when the knots leave a control point without data.
pub fn fit(
    poses: &[Pose],
    timestamps: Option<&Timestamps>,
    options: &FitOptions,
) -> Result<Design, MotionError> {
    if options.closed {
        return fit_closed(poses, timestamps, options);
    }
    let count = poses.len();
    check_degree(count, options.degree, "to fit a motion")?;
    let p = options.degree;
    let ctrl = options.control_points.unwrap_or(count);
    check_control_count(ctrl, p, count)?;
    check_smoothing(p, options.smoothing)?;
    let radius = radius(poses, options.radius)?;
    let params = parameters(poses, options.params, radius, timestamps)?;
    // smoothing with lambda > 0 is a least-squares fit whatever the count: repeated
    // parameters are fine there
    let smoothed = options.smoothing.filter(|s| *s != Smoothing::Fixed(0.0));
    let interpolating = ctrl == count && smoothed.is_none();
    if interpolating {
        check_increasing(&params, timestamps, options.params)?;
    }
    let knots = place_knots(&params, p, ctrl, &options.knots)?;
    let space = options.method.space(radius)?;
    let flips = flips(poses, options.align);
    let data = image(space.as_ref(), poses, &flips);
    let (points, smoothing) = match options.smoothing {
        Some(smoothing) => {
            let fit = bspline::smooth(&params, data, &knots, options.ends, smoothing)?;
            (fit.points, Some(fit.score))
        }
        None if interpolating => (bspline::interpolate(&params, data, &knots)?, None),
        None => (
            bspline::least_squares(&params, data, &knots, options.ends)?,
            None,
        ),
    };
    let curve = BSplineCurve::new(knots, points, None)?;
    Ok(fitted(
        Motion::new(curve, space.as_ref(), radius),
        interpolating,
        params,
        &flips,
        smoothing,
    ))
}

/// Smoothing needs a second derivative and a weight `>= 0`.
/// Checks that the data parameters of a fit that puts its knots at (or between) them
/// increase: the first repeat is [`MotionError::RepeatedTimestamp`] where time
/// parameters repeat a timestamp, else [`MotionError::CoincidentPoses`].
fn check_increasing(
    params: &[f64],
    timestamps: Option<&Timestamps>,
    parametrization: Parametrization,
) -> Result<(), MotionError> {
    let Some(k) = (1..params.len()).find(|&k| params[k] <= params[k - 1]) else {
        return Ok(());
    };
    if let Some(tau) = timestamps.filter(|_| parametrization == Parametrization::Time)
        && tau.get(k) == tau.get(k - 1)
    {
        return Err(MotionError::RepeatedTimestamp {
            first: k - 1,
            second: k,
            time: tau.text(k).to_string(),
        });
    }
    Err(MotionError::CoincidentPoses {
        first: k - 1,
        second: k,
        params: parametrization,
    })
}

/// The design of a fit (interpolation or approximation) at data parameters `params`.
fn fitted(
    motion: Motion,
    interpolating: bool,
    params: Vec<f64>,
    flips: &[bool],
    smoothing: Option<SmoothingScore>,
) -> Design {
    Design {
        motion,
        mode: if interpolating {
            Mode::Interpolation
        } else {
            Mode::Approximation
        },
        params: Some(params),
        flipped: flipped(flips),
        smoothing,
    }
}

fn check_smoothing(degree: usize, smoothing: Option<Smoothing>) -> Result<(), MotionError> {
    smoothing.map_or(Ok(()), |s| bspline::check_smoothing(degree, s))
}

/// The B-spline motion with the (aligned) poses as control points (docs/math.md §4).
///
/// ```
/// use motion_core::{Pose, design::{control_motion, ControlOptions}};
/// let poses: Vec<Pose> = (0..4)
///     .map(|k| Pose::try_from_xyzw([0., 0., 0., 1.], [k as f64, (k * k) as f64, 0.]).unwrap())
///     .collect();
/// let options = ControlOptions { degree: 2, weights: Some(vec![1., 4., 1., 1.]), ..Default::default() };
/// let design = control_motion(&poses, &options).unwrap();
/// assert!(design.motion.pose_at(0.0).unwrap().approx_eq(&poses[0], 1e-12));
/// ```
///
/// # Errors
/// [`MotionError::TooFewPoses`], [`MotionError::DegreeOutOfRange`],
/// [`MotionError::InvalidRadius`], [`MotionError::Knots`] for unusable `knots` and
/// [`MotionError::Weights`] for unusable `weights`.
pub fn control_motion(poses: &[Pose], options: &ControlOptions) -> Result<Design, MotionError> {
    if options.closed {
        return control_loop(poses, options);
    }
    check_degree(poses.len(), options.degree, "for a B-spline motion")?;
    let radius = radius(poses, options.radius)?;
    let space = options.method.space(radius)?;
    let knots = match &options.knots {
        KnotPlacement::Given(k) => KnotVector::try_new(k.clone(), options.degree, poses.len())?,
        KnotPlacement::Uniform => KnotVector::clamped_uniform(options.degree, poses.len())?,
        KnotPlacement::Average => return Err(KnotProblem::AverageWithoutData.into()),
    };
    if let Some(w) = &options.weights {
        bspline::check_weights(w, poses.len())?;
    }
    let flips = flips(poses, options.align);
    let data = image(space.as_ref(), poses, &flips);
    let points = (0..poses.len()).map(data).collect();
    let curve = BSplineCurve::new(knots, points, options.weights.clone())?;
    Ok(Design {
        motion: Motion::new(curve, space.as_ref(), radius),
        mode: Mode::ControlPoints,
        params: None,
        flipped: flipped(&flips),
        smoothing: None,
    })
}

/// Checks a loop of `count` poses and `ctrl` distinct control points of `degree`:
/// at least 3 poses, `degree < ctrl`.
fn check_loop(count: usize, ctrl: usize, degree: usize) -> Result<(), MotionError> {
    if count < 3 {
        return Err(MotionError::TooFewPoses {
            found: count,
            needed: 3,
            why: "for a closed motion",
        });
    }
    let max = ctrl.saturating_sub(1).min(MAX_DEGREE);
    if degree == 0 || degree > max {
        let why = if max < MAX_DEGREE {
            " (one less than the loop's distinct control points)"
        } else {
            " (the library's limit)"
        };
        return Err(MotionError::DegreeOutOfRange { degree, max, why });
    }
    Ok(())
}

/// A closing step with `|q_m . q_0|` below this turns by 180 degrees to within
/// `2e-9` rad: neither sign of the loop is the shorter way back (docs/math.md §16).
const HALF_TURN_DOT: f64 = 1e-9;

/// Hemisphere alignment of a loop (docs/math.md §16): the flips of [`flips`], and the
/// closure that aligns the closing step from the last pose back to the first as every
/// other step is aligned: [`Closure::AntiPeriodic`] when the aligned `q_m . q_0 < 0`
/// (the orientation turned an odd number of times round). Without alignment the loop
/// is periodic, its signs as given.
fn loop_flips(poses: &[Pose], align: bool) -> Result<(Vec<bool>, Closure), MotionError> {
    let flips = flips(poses, align);
    if !align {
        return Ok((flips, Closure::Periodic));
    }
    let last = poses.len() - 1;
    let raw = poses[last]
        .rotation()
        .coords
        .dot(&poses[0].rotation().coords);
    if !(raw.abs() >= HALF_TURN_DOT) {
        return Err(MotionError::ClosedHemisphere { last, first: 0 });
    }
    let closure = if (raw < 0.0) != flips[last] {
        Closure::AntiPeriodic
    } else {
        Closure::Periodic
    };
    Ok((flips, closure))
}

/// The breakpoints of a closed fit's periodic knots (docs/math.md §16): uniform, or
/// averaged from the loop parameters `params` (`m + 1` of them, all in `[0, 1)`) for
/// `ctrl` distinct control points. Interpolation (`ctrl = m + 1`) puts them at the
/// parameters for odd degrees and at 0 and the midpoints of consecutive parameters for
/// even ones, so that each span holds one parameter; approximation interpolates the
/// parameters, extended by `ubar_(m+1) = 1`, at `j (m + 1) / ctrl`.
fn loop_breakpoints(
    params: &[f64],
    degree: usize,
    ctrl: usize,
    placement: &KnotPlacement,
) -> Result<KnotVector, MotionError> {
    let count = params.len();
    let at = |k: usize| params.get(k).copied().unwrap_or(1.0);
    let breakpoints: Vec<f64> = match placement {
        KnotPlacement::Given(_) => return Err(MotionError::ClosedGivenKnots),
        KnotPlacement::Uniform => (0..ctrl).map(|j| j as f64 / ctrl as f64).collect(),
        KnotPlacement::Average if ctrl == count && degree.is_multiple_of(2) => std::iter::once(0.0)
            .chain(params.windows(2).map(|w| 0.5 * (w[0] + w[1])))
            .collect(),
        KnotPlacement::Average => {
            let d = count as f64 / ctrl as f64;
            (0..ctrl)
                .map(|j| {
                    let jd = j as f64 * d;
                    let i = (jd.floor() as usize).min(count - 1);
                    let a = jd - i as f64;
                    (1.0 - a) * at(i) + a * at(i + 1)
                })
                .collect()
        }
    };
    Ok(KnotVector::periodic(degree, &breakpoints)?)
}

/// [`fit`] with [`FitOptions::closed`]: interpolation or least squares on periodic
/// knots (docs/math.md §16).
fn fit_closed(
    poses: &[Pose],
    timestamps: Option<&Timestamps>,
    options: &FitOptions,
) -> Result<Design, MotionError> {
    let count = poses.len();
    let p = options.degree;
    let ctrl = options.control_points.unwrap_or(count);
    check_loop(count, count, p)?;
    check_control_count(ctrl, p, count)?;
    check_smoothing(p, options.smoothing)?;
    if matches!(options.knots, KnotPlacement::Given(_)) {
        return Err(MotionError::ClosedGivenKnots);
    }
    let radius = radius(poses, options.radius)?;
    let params = loop_parameters(poses, options.params, radius, timestamps)?;
    let smoothed = options.smoothing.filter(|s| *s != Smoothing::Fixed(0.0));
    let interpolating = ctrl == count && smoothed.is_none();
    // as many control points as poses put the breakpoints at (or between) the
    // parameters, smoothed or not: they must increase
    if ctrl == count {
        check_increasing(&params, timestamps, options.params)?;
    }
    let chord_like = matches!(
        options.params,
        Parametrization::Chord | Parametrization::Centripetal
    );
    if chord_like && poses[count - 1].approx_eq(&poses[0], 0.0) {
        return Err(MotionError::LoopRepeatsStart { last: count - 1 });
    }
    let space = options.method.space(radius)?;
    let (flips, closure) = loop_flips(poses, options.align)?;
    let knots = loop_breakpoints(&params, p, ctrl, &options.knots)?.with_closure(closure)?;
    let data = image(space.as_ref(), poses, &flips);
    let (points, smoothing) = match options.smoothing {
        Some(smoothing) => {
            let fit = bspline::smooth_closed(&params, data, &knots, smoothing)?;
            (fit.points, Some(fit.score))
        }
        None if interpolating => (bspline::interpolate_closed(&params, data, &knots)?, None),
        None => (bspline::least_squares_closed(&params, data, &knots)?, None),
    };
    let curve = BSplineCurve::new(knots, points, None)?;
    Ok(fitted(
        Motion::new(curve, space.as_ref(), radius),
        interpolating,
        params,
        &flips,
        smoothing,
    ))
}

/// [`control_motion`] with [`ControlOptions::closed`]: the poses are the loop's
/// distinct control points, on periodic uniform knots.
fn control_loop(poses: &[Pose], options: &ControlOptions) -> Result<Design, MotionError> {
    let count = poses.len();
    let p = options.degree;
    check_loop(count, count, p)?;
    match &options.knots {
        KnotPlacement::Uniform => {}
        KnotPlacement::Given(_) => return Err(MotionError::ClosedGivenKnots),
        KnotPlacement::Average => return Err(KnotProblem::AverageWithoutData.into()),
    }
    let radius = radius(poses, options.radius)?;
    let space = options.method.space(radius)?;
    let (flips, closure) = loop_flips(poses, options.align)?;
    let knots = KnotVector::periodic_uniform(p, count)?.with_closure(closure)?;
    let weights = match &options.weights {
        Some(w) => {
            bspline::check_weights(w, count)?;
            let mut w = w.clone();
            w.extend_from_within(..p);
            Some(w)
        }
        None => None,
    };
    let data = image(space.as_ref(), poses, &flips);
    let s = closure.sign();
    let points = (0..count + p)
        .map(|k| {
            if k < count {
                data(k)
            } else {
                data(k - count) * s
            }
        })
        .collect();
    let curve = BSplineCurve::new(knots, points, weights)?;
    Ok(Design {
        motion: Motion::new(curve, space.as_ref(), radius),
        mode: Mode::ControlPoints,
        params: None,
        flipped: flipped(&flips),
        smoothing: None,
    })
}

/// The fit with the fewest control points whose residuals stay within `tolerance`,
/// found by bisection between `degree + 1` and the number of poses (interpolation);
/// with its residuals. Residuals are not strictly monotonic in the count, so this is
/// the smallest count bisection finds, not a proven minimum. Counts whose fit fails
/// (a singular system) count as not within.
///
/// # Errors
/// As [`fit`] with as many control points as poses: counts below that which fail
/// only count as not within `tolerance`. [`MotionError::ToleranceWithSmoothing`] when
/// `options` ask for smoothing, which a tolerance cannot be combined with.
pub fn fit_within(
    poses: &[Pose],
    timestamps: Option<&Timestamps>,
    options: &FitOptions,
    tolerance: Tolerance,
) -> Result<(Design, Residuals), MotionError> {
    if options.smoothing.is_some() {
        return Err(MotionError::ToleranceWithSmoothing);
    }
    check_degree(poses.len(), options.degree, "to fit a motion")?;
    let attempt = |ctrl: usize| -> Result<(Design, Residuals), MotionError> {
        let design = fit(
            poses,
            timestamps,
            &FitOptions {
                control_points: Some(ctrl),
                ..options.clone()
            },
        )?;
        let residuals = Residuals::compute(
            &design.motion,
            poses,
            design.params.as_deref().unwrap_or_default(),
        )?;
        Ok((design, residuals))
    };
    let (mut lo, mut hi) = (options.degree + 1, poses.len());
    let mut best = attempt(hi)?;
    if best.1.within(tolerance) {
        // bisect: `hi` is within, counts below `lo` are not known to be
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            match attempt(mid) {
                Ok(found) if found.1.within(tolerance) => {
                    hi = mid;
                    best = found;
                }
                _ => lo = mid + 1,
            }
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod closed_tests;
