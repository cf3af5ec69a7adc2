//! `fit` and `bspline`: the CLI's two jobs, options resolved by `motion_args`.

use motion_args::{
    ControlDesignArgs, CurveArgs, FitDesignArgs, Weights, resolve_control, resolve_fit,
};
use motion_core::Method;
use motion_core::bspline::Smoothing;
use motion_core::design::{
    KnotPlacement, Parametrization, Tolerance, control_motion, fit as core_fit, fit_time_span,
    fit_within, parse_weights,
};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::array::vector;
use crate::error::{at, core, error};
use crate::motion::{Fitted, Motion};
use crate::poses::poses_arg;

/// Fits a motion to poses: interpolation (`ctrl` = number of poses, the default) or
/// least-squares approximation with fewer control points, as `motion-cli fit` does.
///
/// `poses` is a `Trajectory`, an `(N, 4, 4)` array of matrices, or a tuple
/// `(quaternions (N, 4) x y z w, translations (N, 3))`; `times` (seconds, `(N,)`)
/// default to the trajectory's. The options are the CLI's, spelled the same:
/// `degree` (default 3, or the highest the poses allow), `ctrl`, `method` (`"dq"` or
/// `"polar"`), `params` (`"uniform"`, `"chord"`, `"centripetal"`, `"time"`; default
/// time with timestamps, else chord), `knots` (`"uniform"`, `"average"` (default) or
/// the whole clamped vector), `free_ends`, `align` (the CLI's `--no-align` is
/// `align=False`), `radius`, `tolerance` (`T` or `(T, DEG)`: the fewest control
/// points whose residuals stay within), `smooth` (a weight `lambda >= 0` on the
/// bending energy, or `"auto"` for the one generalized cross-validation chooses),
/// `closed` (a closed loop back to the first pose, periodic knots, every derivative
/// below the degree continuous at the seam; with times, the loop closes one median step
/// after the last; `smooth` penalises the whole loop; no `free_ends` or given knots).
///
/// >>> import numpy as np, rational_motion as rm
/// >>> q = np.array([[0, 0, 0, 1], [0, 0, 0.38, 0.92], [0, 0, 0.71, 0.71]])
/// >>> t = np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0.0]])
/// >>> m = rm.fit((q, t), degree=2)
/// >>> m.sample(100).shape
/// (101, 4, 4)
/// >>> bool(abs(m.at(1.0)[0, 3] - 2.0) < 1e-12)
/// True
///
/// Raises `MotionError` (a `ValueError`) for bad poses or options.
#[pyfunction]
#[pyo3(signature = (poses, times=None, *, degree=None, ctrl=None, method=None, params=None, knots=None, free_ends=false, align=true, radius=None, smooth=None, tolerance=None, closed=false))]
#[allow(clippy::too_many_arguments)]
pub fn fit(
    py: Python<'_>,
    poses: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    degree: Option<usize>,
    ctrl: Option<usize>,
    method: Option<&str>,
    params: Option<&str>,
    knots: Option<&Bound<'_, PyAny>>,
    free_ends: bool,
    align: bool,
    radius: Option<f64>,
    smooth: Option<&Bound<'_, PyAny>>,
    tolerance: Option<&Bound<'_, PyAny>>,
    closed: bool,
) -> PyResult<Motion> {
    let (poses, timestamps) = poses_arg(poses, times)?;
    let curve = CurveArgs {
        closed,
        ..curve_args(degree, method, knots, align, radius)?
    };
    let design = FitDesignArgs {
        ctrl,
        params: params
            .map(|p| p.parse::<Parametrization>().map_err(|e| at("params", e)))
            .transpose()?,
        free_ends,
        smooth: smooth.map(smooth_arg).transpose()?,
    };
    let tolerance = tolerance.map(tolerance_arg).transpose()?;
    if tolerance.is_some() && ctrl.is_some() {
        return Err(error(
            "tolerance: the tolerance chooses the number of control points: give ctrl or tolerance, not both",
        ));
    }
    let resolved = resolve_fit(&curve, &design, poses.len(), timestamps.is_some()).map_err(core)?;
    let options = resolved.options;
    let time_span = fit_time_span(&options, timestamps.as_ref());
    // a loop's span ends one step after its last time: its data times do not fill it
    let data_times = time_span
        .and(timestamps.clone())
        .filter(|_| !options.closed);
    let result = py.detach(|| match tolerance {
        Some(tolerance) => {
            fit_within(&poses, timestamps.as_ref(), &options, tolerance).map(|(d, r)| (d, Some(r)))
        }
        None => core_fit(&poses, timestamps.as_ref(), &options).map(|d| (d, None)),
    });
    let (design, residuals) = result.map_err(core)?;
    Ok(Motion::new(
        design,
        time_span,
        data_times,
        Fitted::new(poses, residuals),
        resolved.notes,
    ))
}

/// The motion with the poses as its control points, as `motion-cli bspline` makes it.
///
/// Options as the CLI's: `degree`, `method`, `knots` (`"uniform"`, the default, or the
/// whole clamped vector), `weights` (one positive weight per pose, a sequence or
/// `"w0,w1,..."`), `align`, `radius`, `closed` (the poses as the distinct control
/// points of a closed loop, on periodic uniform knots).
///
/// >>> import numpy as np, rational_motion as rm
/// >>> q = np.array([[0, 0, 0, 1], [0, 0, 0.38, 0.92], [0, 0, 0.71, 0.71]])
/// >>> t = np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0.0]])
/// >>> rm.bspline((q, t), degree=2, weights=[1, 4, 1]).control_points.shape
/// (3, 8)
#[pyfunction]
#[pyo3(signature = (poses, *, degree=None, method=None, knots=None, weights=None, align=true, radius=None, closed=false))]
#[allow(clippy::too_many_arguments)]
pub fn bspline(
    py: Python<'_>,
    poses: &Bound<'_, PyAny>,
    degree: Option<usize>,
    method: Option<&str>,
    knots: Option<&Bound<'_, PyAny>>,
    weights: Option<&Bound<'_, PyAny>>,
    align: bool,
    radius: Option<f64>,
    closed: bool,
) -> PyResult<Motion> {
    let (poses, _) = poses_arg(poses, None)?;
    let curve = CurveArgs {
        closed,
        ..curve_args(degree, method, knots, align, radius)?
    };
    let weights = weights
        .map(|w| -> PyResult<Weights> {
            if let Ok(s) = w.cast::<PyString>() {
                return parse_weights(&s.to_cow()?)
                    .map(Weights)
                    .map_err(|e| at("weights", e));
            }
            let (values, _) = vector(w, "weights")?;
            Ok(Weights(values))
        })
        .transpose()?;
    let resolved =
        resolve_control(&curve, &ControlDesignArgs { weights }, poses.len()).map_err(core)?;
    let design = py
        .detach(|| control_motion(&poses, &resolved.options))
        .map_err(core)?;
    Ok(Motion::new(
        design,
        None,
        None,
        Fitted::none(),
        resolved.notes,
    ))
}

/// The options every motion shares.
pub(crate) fn curve_args(
    degree: Option<usize>,
    method: Option<&str>,
    knots: Option<&Bound<'_, PyAny>>,
    align: bool,
    radius: Option<f64>,
) -> PyResult<CurveArgs> {
    Ok(CurveArgs {
        degree,
        method: method
            .map(|m| m.parse::<Method>().map_err(|e| at("method", e)))
            .transpose()?,
        no_align: !align,
        radius,
        knots: knots.map(knots_arg).transpose()?,
        closed: false,
    })
}

/// `"auto"` or a number `lambda >= 0` (the CLI's `--smooth LAMBDA|auto`).
pub(crate) fn smooth_arg(smooth: &Bound<'_, PyAny>) -> PyResult<Smoothing> {
    if let Ok(s) = smooth.cast::<PyString>() {
        return s
            .to_cow()?
            .parse::<Smoothing>()
            .map_err(|e| at("smooth", e));
    }
    let lambda: f64 = smooth
        .extract()
        .map_err(|_| at("smooth", "give a number lambda >= 0 or \"auto\""))?;
    Ok(Smoothing::Fixed(lambda))
}

/// `"uniform"`, `"average"`, `"v0,v1,..."` or a sequence of numbers.
fn knots_arg(knots: &Bound<'_, PyAny>) -> PyResult<KnotPlacement> {
    if let Ok(s) = knots.cast::<PyString>() {
        return s
            .to_cow()?
            .parse::<KnotPlacement>()
            .map_err(|e| at("knots", e));
    }
    let (values, _) = vector(knots, "knots")?;
    Ok(KnotPlacement::Given(values))
}

/// `T` or `(T, DEG)`, each a number >= 0 (the CLI's `--tolerance T[,DEG]`).
fn tolerance_arg(tolerance: &Bound<'_, PyAny>) -> PyResult<Tolerance> {
    let (values, _) = vector(tolerance, "tolerance")?;
    if values.is_empty() || values.len() > 2 {
        return Err(at("tolerance", "give T or (T, DEG), e.g. (0.01, 0.5)"));
    }
    for (v, what) in values.iter().zip(["length tolerance", "angle tolerance"]) {
        if !(v.is_finite() && *v >= 0.0) {
            return Err(at(
                "tolerance",
                format!("{what} `{v}` must be a number >= 0; give T or (T, DEG), e.g. (0.01, 0.5)"),
            ));
        }
    }
    Ok(Tolerance {
        translation: values[0],
        rotation_deg: values.get(1).copied(),
    })
}
