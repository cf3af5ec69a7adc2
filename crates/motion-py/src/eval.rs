//! `evaluate`: an estimate scored against a ground truth as `motion-cli eval` scores
//! it (docs/math.md §14), options resolved by `motion_args` so the numbers are the CLI's.

use std::fs::File;
use std::io::BufReader;
use std::path::PathBuf;

use motion_args::{
    AlignKind, AssociationKind, DeltaUnitArg, EvalArgs, EvalError, EvalInput, EvalReport,
    FitDesignArgs, MetricKind, Spelling, TimeOffsetArg, UpArgs,
};
use motion_core::design::Parametrization;
use motion_core::eval::{DEFAULT_T_MAX_DIFF, Relation, Scores};
use motion_core::gaps::MaxGap;
use motion_io::{InputFormat, Trajectory as CoreTrajectory, UpAxis};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::array::{array, table};
use crate::design::{curve_args, smooth_arg};
use crate::error::{at, core, error, in_file};
use crate::poses::{Trajectory, poses_arg};

/// Scores the estimate `est` against the ground truth `gt` as `motion-cli eval` does:
/// associates their poses, aligns the estimate, computes the metric and sums it up.
///
/// `gt` and `est` are each a path to a pose file (read as `read_poses` reads it,
/// `input_format` the CLI's `--input-format`), a `Trajectory`, or poses as `fit` takes
/// them. The options are the CLI's, spelled with `_` for `-`: `metric` (`"ape"`,
/// `"rpe"`, `"kitti"`), `relation`, `delta`, `delta_unit` (`"f"`, `"m"`, `"deg"`,
/// `"rad"`), `all_pairs`, `align` (`"none"`, `"origin"`, `"se3"`, `"sim3"`,
/// `"posyaw"`), `up`, `align_first`, `association` (`"spline"`, `"nearest"`,
/// `"index"`; default spline when both have times, else index), `t_max_diff`,
/// `max_gap` (seconds, `inf` for none), `time_offset` (seconds or `"auto"`),
/// `offset_range`; and the design options of `fit` for the ground truth's fit
/// (`degree`, `ctrl`, `method`, `params`, `knots`, `free_ends`, `no_align`,
/// `radius`, `smooth`).
///
/// Returns a dict with the keys of the CLI's JSON summary (`metric`, `relation`,
/// `association`, `align`, `time_offset`, `ground_truth_fit`, `stats`), `align` with
/// the rotation as a `(3, 3)` array, and the per-pose numbers as arrays: `indices` (the
/// estimate's index of each associated pose), `times` (their times in seconds, or
/// `None`), `positions` (the aligned estimate's positions, `(m, 3)`), `errors` (one
/// per pose for APE, per pair for RPE, per segment for KITTI: its translation error in
/// percent) and `error_indices` (the estimate index of each error: the pose, the
/// pair's second pose, the segment's first); for KITTI also `segments`, `(k, 5)`: first
/// and last estimate index, length in metres, translation drift in percent and rotation
/// drift in degrees per 100 m, the rows of the CLI's `--errors` table. `notes` lists
/// what the ground truth's fit chose that the CLI notes on standard error (e.g. an
/// approximation where timestamps repeat).
///
/// >>> import numpy as np, rational_motion as rm
/// >>> k = np.arange(20.0)
/// >>> q = np.tile([0, 0, 0, 1.0], (20, 1))
/// >>> gt = rm.Trajectory((q, np.c_[np.cos(k / 3), np.sin(k / 3), k / 10]), k / 10)
/// >>> est = rm.Trajectory((q, np.c_[np.cos(k / 3) + 5, np.sin(k / 3), k / 10]), k / 10)
/// >>> r = rm.evaluate(gt, est, align="se3")
/// >>> r["association"]["kind"], r["stats"]["count"], r["errors"].shape
/// ('spline', 20, (20,))
/// >>> bool(r["stats"]["rmse"] < 1e-9), bool(abs(r["align"]["translation"][0] + 5) < 1e-9)
/// (True, True)
///
/// Raises `MotionError` (a `ValueError`) with the CLI's message, the keyword argument
/// in place of the option.
#[pyfunction]
#[pyo3(signature = (gt, est, *, metric="ape", relation="trans", delta=1.0, delta_unit="f", all_pairs=false, align="none", up=None, align_first=None, association=None, t_max_diff=DEFAULT_T_MAX_DIFF, max_gap=None, time_offset=None, offset_range=1.0, input_format=None, degree=None, ctrl=None, method=None, params=None, knots=None, free_ends=false, no_align=false, radius=None, smooth=None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    gt: &Bound<'py, PyAny>,
    est: &Bound<'py, PyAny>,
    metric: &str,
    relation: &str,
    delta: f64,
    delta_unit: &str,
    all_pairs: bool,
    align: &str,
    up: Option<&str>,
    align_first: Option<usize>,
    association: Option<&str>,
    t_max_diff: f64,
    max_gap: Option<f64>,
    time_offset: Option<&Bound<'py, PyAny>>,
    offset_range: f64,
    input_format: Option<&str>,
    degree: Option<usize>,
    ctrl: Option<usize>,
    method: Option<&str>,
    params: Option<&str>,
    knots: Option<&Bound<'py, PyAny>>,
    free_ends: bool,
    no_align: bool,
    radius: Option<f64>,
    smooth: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let eval = EvalArgs {
        metric: pick(
            "metric",
            metric,
            &[
                ("ape", MetricKind::Ape),
                ("rpe", MetricKind::Rpe),
                ("kitti", MetricKind::Kitti),
            ],
        )?,
        relation: relation
            .parse::<Relation>()
            .map_err(|e| at("relation", e))?,
        delta,
        delta_unit: pick(
            "delta_unit",
            delta_unit,
            &[
                ("f", DeltaUnitArg::F),
                ("m", DeltaUnitArg::M),
                ("deg", DeltaUnitArg::Deg),
                ("rad", DeltaUnitArg::Rad),
            ],
        )?,
        all_pairs,
        align: pick(
            "align",
            align,
            &[
                ("none", AlignKind::None),
                ("origin", AlignKind::Origin),
                ("se3", AlignKind::Se3),
                ("sim3", AlignKind::Sim3),
                ("posyaw", AlignKind::Posyaw),
            ],
        )?,
        up: UpArgs {
            up: up
                .map(|u| u.parse::<UpAxis>().map_err(|e| at("up", e)))
                .transpose()?,
        },
        align_first,
        association: association
            .map(|a| {
                pick(
                    "association",
                    a,
                    &[
                        ("spline", AssociationKind::Spline),
                        ("nearest", AssociationKind::Nearest),
                        ("index", AssociationKind::Index),
                    ],
                )
            })
            .transpose()?,
        t_max_diff,
        max_gap: max_gap
            .map(|s| MaxGap::seconds(s).map_err(|e| at("max_gap", e)))
            .transpose()?,
        time_offset: time_offset.map(time_offset_arg).transpose()?,
        offset_range,
    };
    let curve = curve_args(degree, method, knots, !no_align, radius)?;
    let design = FitDesignArgs {
        ctrl,
        params: params
            .map(|p| p.parse::<Parametrization>().map_err(|e| at("params", e)))
            .transpose()?,
        free_ends,
        smooth: smooth.map(smooth_arg).transpose()?,
    };
    let format = input_format
        .map(|f| f.parse::<InputFormat>().map_err(|e| at("input_format", e)))
        .transpose()?;
    let ground_truth = input(py, gt, "gt", format)?;
    let estimate = input(py, est, "est", format)?;
    let mut notes = Vec::new();
    let report = py
        .detach(|| {
            motion_args::evaluate(
                &eval,
                &curve,
                &design,
                ground_truth.named(),
                &[estimate.named()],
                Spelling::Python,
                &mut |n| notes.push(n),
            )
        })
        .map_err(|e| match e {
            EvalError::Fit { source, .. } => core(*source),
            e => error(e.message(Spelling::Python)),
        })?;
    result(py, &report, &notes)
}

/// The value of `choices` named `given`, else an error listing them.
fn pick<T: Copy>(argument: &str, given: &str, choices: &[(&str, T)]) -> PyResult<T> {
    choices
        .iter()
        .find(|(name, _)| *name == given)
        .map(|&(_, value)| value)
        .ok_or_else(|| {
            let names: Vec<String> = choices.iter().map(|(n, _)| format!("\"{n}\"")).collect();
            at(
                argument,
                format!("`{given}` is not one of {}", names.join(", ")),
            )
        })
}

/// Seconds or `"auto"` (the CLI's `--time-offset S|auto`).
fn time_offset_arg(offset: &Bound<'_, PyAny>) -> PyResult<TimeOffsetArg> {
    const HINT: &str = "give e.g. 0.25 or \"auto\"";
    if let Ok(s) = offset.cast::<PyString>() {
        return match s.to_cow()?.trim() {
            "auto" => Ok(TimeOffsetArg::Auto),
            other => Err(at(
                "time_offset",
                format!("`{other}` is neither a finite number of seconds nor auto: {HINT}"),
            )),
        };
    }
    match offset.extract::<f64>() {
        Ok(d) if d.is_finite() => Ok(TimeOffsetArg::Seconds(d)),
        Ok(d) => Err(at(
            "time_offset",
            format!("`{d}` is neither a finite number of seconds nor auto: {HINT}"),
        )),
        Err(_) => Err(at("time_offset", HINT)),
    }
}

/// The poses of `gt` or `est`, with the name messages use: the path, or the argument.
struct Input {
    name: String,
    trajectory: CoreTrajectory,
}

impl Input {
    fn named(&self) -> EvalInput<'_> {
        EvalInput {
            name: &self.name,
            trajectory: &self.trajectory,
        }
    }
}

fn input(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    argument: &str,
    format: Option<InputFormat>,
) -> PyResult<Input> {
    if let Ok(t) = obj.cast::<Trajectory>() {
        return Ok(Input {
            name: argument.to_string(),
            trajectory: t.get().inner.clone(),
        });
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        let name = path.display().to_string();
        let file = File::open(&path).map_err(|e| error(format!("{name}: cannot open: {e}")))?;
        let trajectory = py
            .detach(|| motion_io::read_poses(BufReader::new(file), format))
            .map_err(|e| in_file(e, &name))?;
        return Ok(Input { name, trajectory });
    }
    let (poses, timestamps) = poses_arg(obj, None).map_err(|e| {
        error(format!(
            "{argument}: give a path, a Trajectory or poses as fit takes them ({})",
            e.value(obj.py())
        ))
    })?;
    Ok(Input {
        name: argument.to_string(),
        trajectory: CoreTrajectory::from_poses(poses, timestamps),
    })
}

/// The result dict: the CLI's JSON summary's keys, and the per-pose arrays.
fn result<'py>(
    py: Python<'py>,
    report: &EvalReport,
    notes: &[String],
) -> PyResult<Bound<'py, PyDict>> {
    let options = &report.options;
    let Some(r) = report.estimates.first() else {
        return Err(error("no estimate was scored"));
    };
    let out = PyDict::new(py);
    out.set_item("metric", options.metric.name())?;
    out.set_item("relation", options.relation.name())?;

    let association = PyDict::new(py);
    association.set_item("kind", r.association.name())?;
    association.set_item("poses", r.poses)?;
    association.set_item("scored", r.indices.len())?;
    let excluded = PyDict::new(py);
    let e = &r.excluded;
    for (key, n) in [
        ("outside", e.outside),
        ("in_gaps", e.in_gaps),
        ("gaps", e.gaps_hit),
        ("unmatched", e.unmatched),
    ] {
        excluded.set_item(key, n)?;
    }
    association.set_item("excluded", excluded)?;
    out.set_item("association", association)?;

    let a = &r.score.alignment;
    let m = a.rotation.to_rotation_matrix();
    let rows: Vec<f64> = (0..3)
        .flat_map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
        .collect();
    let alignment = PyDict::new(py);
    alignment.set_item("kind", options.align.name())?;
    alignment.set_item("poses", r.score.aligned_on)?;
    alignment.set_item("rotation", array(py, rows, &[3, 3])?)?;
    alignment.set_item(
        "translation",
        array(py, a.translation.iter().copied().collect(), &[3])?,
    )?;
    alignment.set_item("scale", a.scale)?;
    out.set_item("align", alignment)?;

    let offset = PyDict::new(py);
    offset.set_item("seconds", r.offset.seconds)?;
    offset.set_item("std", r.offset.std)?;
    out.set_item("time_offset", offset)?;
    out.set_item(
        "ground_truth_fit",
        report.fit.as_deref().filter(|_| r.fitted()),
    )?;

    let stats = PyDict::new(py);
    let (errors, at_pose): (Vec<f64>, Vec<usize>) = match &r.score.scores {
        Scores::Errors {
            errors,
            pairs,
            stats: s,
        } => {
            for (key, value) in [
                ("rmse", s.rmse),
                ("mean", s.mean),
                ("median", s.median),
                ("std", s.std),
                ("min", s.min),
                ("max", s.max),
                ("sse", s.sse),
            ] {
                stats.set_item(key, value)?;
            }
            stats.set_item("count", s.count)?;
            let at: Vec<usize> = (0..errors.len())
                .map(|n| pairs.as_ref().map_or(n, |p| p[n].1))
                .collect();
            (errors.clone(), at)
        }
        Scores::Kitti(k) => {
            stats.set_item("translation_percent", k.translation_percent)?;
            stats.set_item("rotation_deg_per_100m", k.rotation_deg_per_100m)?;
            stats.set_item("segments", k.segments)?;
            k.all
                .iter()
                .map(|s| (100.0 * s.translation, s.first))
                .unzip()
        }
    };
    out.set_item("stats", stats)?;
    if let Scores::Kitti(k) = &r.score.scores {
        // the CLI's --errors table: first, last (estimate indices), length, drifts
        let rows: Vec<f64> = k
            .all
            .iter()
            .flat_map(|s| {
                [
                    r.indices[s.first] as f64,
                    r.indices[s.last] as f64,
                    s.length,
                    100.0 * s.translation,
                    100.0 * s.rotation.to_degrees(),
                ]
            })
            .collect();
        let n = k.all.len();
        out.set_item("segments", array(py, rows, &[n, 5])?)?;
    }
    out.set_item("notes", notes)?;
    let n = errors.len();
    out.set_item("errors", array(py, errors, &[n])?)?;
    let error_indices: Vec<f64> = at_pose.iter().map(|&k| r.indices[k] as f64).collect();
    let indices: Vec<f64> = r.indices.iter().map(|&j| j as f64).collect();
    let m = indices.len();
    out.set_item("error_indices", int_array(py, error_indices)?)?;
    out.set_item("indices", int_array(py, indices)?)?;
    let times = r
        .times
        .as_ref()
        .map(|t| {
            let seconds = t.to_seconds();
            let at: Vec<f64> = r.indices.iter().map(|&j| seconds[j]).collect();
            array(py, at, &[m])
        })
        .transpose()?;
    out.set_item("times", times)?;
    let positions: Vec<f64> = r
        .score
        .aligned
        .iter()
        .flat_map(|p| p.translation().iter().copied().collect::<Vec<_>>())
        .collect();
    out.set_item("positions", table_or_empty(py, positions, m)?)?;
    Ok(out)
}

/// Indices as an int64 array.
fn int_array<'py>(py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    let n = values.len();
    array(py, values, &[n])?.call_method1("astype", ("int64",))
}

/// `(m, 3)` positions, `(0, 3)` for none.
fn table_or_empty<'py>(py: Python<'py>, values: Vec<f64>, m: usize) -> PyResult<Bound<'py, PyAny>> {
    match m {
        0 => array(py, values, &[0, 3]),
        _ => table(py, values, 3),
    }
}
