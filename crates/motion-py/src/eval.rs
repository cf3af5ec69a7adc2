//! `evaluate`: an estimate scored against a ground truth as `motion-cli eval` scores
//! it (docs/math.md §14), options resolved by `motion_args` so the numbers are the CLI's.

use std::fs::File;
use std::io::BufReader;
use std::path::PathBuf;

use motion_args::{
    AlignKind, AssociationKind, DeltaUnitArg, EvalArgs, FitDesignArgs, MetricKind, TimeOffsetArg,
    UpArgs, approximating_control_points, describe_fit, offset_alignment, repeated_times,
    resolve_fit,
};
use motion_core::design::{Design, Parametrization, fit};
use motion_core::eval::{
    DEFAULT_T_MAX_DIFF, MotionTimes, OffsetOptions, Relation, Score, ScoreOptions, Scores,
    associate_index, associate_nearest, associate_spline, estimate_time_offset, score, shifted,
};
use motion_core::gaps::{Gaps, MaxGap};
use motion_core::time::{Time, TimeSpan};
use motion_core::{MotionError as CoreError, Pose};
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
    let options = eval.score_options().map_err(|e| at("align_first", e))?;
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
    let kind = association_kind(&eval, &ground_truth, &estimate)?;
    let needs_fit =
        kind == AssociationKind::Spline || eval.time_offset == Some(TimeOffsetArg::Auto);
    let gt_fit = match needs_fit {
        true => Some(ground_truth_fit(py, &curve, &design, &eval, &ground_truth)?),
        false => None,
    };
    let evaluated = py
        .detach(|| {
            run(
                &eval,
                &options,
                &ground_truth,
                gt_fit.as_ref(),
                &estimate,
                kind,
            )
        })
        .map_err(error)?;
    result(py, &evaluated, &estimate, &options, gt_fit.as_ref())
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

/// The association asked for, else spline when both have times, else index (the CLI's).
fn association_kind(
    eval: &EvalArgs,
    ground_truth: &Input,
    estimate: &Input,
) -> PyResult<AssociationKind> {
    let timed = |i: &Input| i.trajectory.timestamps.is_some();
    let kind = match eval.association {
        Some(kind) => kind,
        None if timed(ground_truth) && timed(estimate) => AssociationKind::Spline,
        None => AssociationKind::Index,
    };
    if kind != AssociationKind::Index {
        for input in [ground_truth, estimate] {
            if !timed(input) {
                return Err(error(format!(
                    "association=\"{}\": {} has no timestamps ({} format); pair pose j with pose j by association=\"index\"",
                    kind.name(),
                    input.name,
                    input.trajectory.format.name()
                )));
            }
        }
    } else if eval.time_offset.is_some() {
        return Err(error(
            "time_offset: index association pairs poses by position, so there are no times to offset; give association=\"spline\" or \"nearest\"",
        ));
    }
    Ok(kind)
}

/// The ground truth's fit, the span of its times, its gaps and what the CLI says of it.
struct GroundTruthFit {
    design: Design,
    /// What the resolved options chose, as the CLI notes it on standard error.
    notes: Vec<String>,
    span: TimeSpan,
    gaps: Gaps,
    description: String,
}

/// The ground truth fitted as the CLI fits it: time parameters, interpolation unless
/// times repeat (then one control point per [`motion_args::POSES_PER_CONTROL_POINT`] poses).
fn ground_truth_fit(
    py: Python<'_>,
    curve: &motion_args::CurveArgs,
    design: &FitDesignArgs,
    eval: &EvalArgs,
    input: &Input,
) -> PyResult<GroundTruthFit> {
    let t = &input.trajectory;
    let Some(times) = t.timestamps.as_ref() else {
        return Err(error(format!(
            "{}: the ground truth has no timestamps, which spline association and time_offset=\"auto\" need",
            input.name
        )));
    };
    let n = t.poses.len();
    let resolved = resolve_fit(curve, design, n, true).map_err(core)?;
    let mut notes = resolved.notes;
    let mut options = resolved.options;
    if options.params != Parametrization::Time {
        return Err(error(format!(
            "params=\"{}\": the ground truth's fit is sampled at the estimate's times, which needs params=\"time\"",
            options.params.name()
        )));
    }
    let repeated = repeated_times(times);
    if repeated > 0 && design.ctrl.is_none() && options.smoothing.is_none() {
        let ctrl = approximating_control_points(n, options.degree);
        options.control_points = Some(ctrl);
        notes.push(format!(
            "{}: {repeated} timestamp{} repeat{}, which interpolation cannot fit: the ground truth is approximated with {ctrl} control points (choose with ctrl or smooth)",
            input.name,
            if repeated == 1 { "" } else { "s" },
            if repeated == 1 { "s" } else { "" },
        ));
    }
    let fitted = py
        .detach(|| fit(&t.poses, Some(times), &options))
        .map_err(core)?;
    let description = describe_fit(&fitted, options.method, n);
    let span = times
        .span()
        .ok_or_else(|| error(format!("{}: the ground truth has no time span", input.name)))?;
    let gaps = Gaps::of(times, eval.max_gap.unwrap_or_default());
    Ok(GroundTruthFit {
        design: fitted,
        notes,
        span,
        gaps,
        description,
    })
}

/// One estimate, scored.
struct Evaluated {
    kind: AssociationKind,
    /// Outside the ground truth's times, in its gaps, in how many gaps, unmatched.
    excluded: [usize; 4],
    /// The estimate's index of each associated pose.
    indices: Vec<usize>,
    /// The offset in seconds, and its standard error when estimated.
    offset: (f64, Option<f64>),
    score: Score,
}

/// Offset, association and score, without the GIL; the error is the message.
fn run(
    eval: &EvalArgs,
    options: &ScoreOptions,
    ground_truth: &Input,
    gt_fit: Option<&GroundTruthFit>,
    estimate: &Input,
    kind: AssociationKind,
) -> Result<Evaluated, String> {
    let est = &estimate.trajectory;
    let gt = &ground_truth.trajectory;
    let name = &estimate.name;
    let offset = match (eval.time_offset, gt_fit, est.timestamps.as_ref()) {
        (None, ..) => (0.0, None),
        (Some(TimeOffsetArg::Seconds(d)), ..) => (d, None),
        (Some(TimeOffsetArg::Auto), Some(f), Some(times)) => {
            let r = eval.offset_range;
            if !(r > 0.0 && r.is_finite()) {
                return Err(format!(
                    "offset_range {r}: give a positive finite number of seconds, e.g. 1"
                ));
            }
            let align = offset_alignment(options.align);
            let motion_times = MotionTimes {
                start: f.span.first.as_seconds(),
                span: f.span.seconds(),
            };
            let found = estimate_time_offset(
                &f.design.motion,
                &motion_times,
                &times.to_seconds(),
                &est.poses,
                &OffsetOptions {
                    range: (-r, r),
                    align,
                    ..OffsetOptions::default()
                },
            )
            .map_err(|e| match e {
                CoreError::TooFewPoses { .. } => format!(
                    "offset_range {r}: {name}: {e}; a smaller range keeps more of the estimate inside the ground truth's times"
                ),
                e => format!("time_offset=\"auto\": {name}: {e}"),
            })?;
            (found.offset, Some(found.std_error))
        }
        (Some(TimeOffsetArg::Auto), ..) => {
            return Err(format!(
                "time_offset=\"auto\": {name} and the ground truth need timestamps"
            ));
        }
    };
    let mut excluded = [0; 4];
    let (gt_poses, indices): (Vec<Pose>, Vec<usize>) = match kind {
        AssociationKind::Spline => {
            let (Some(f), Some(times)) = (gt_fit, est.timestamps.as_ref()) else {
                return Err("association=\"spline\": both need timestamps".to_string());
            };
            let at: Vec<Time> = times.iter().map(|t| shifted(t, offset.0)).collect();
            let a = associate_spline(&f.design.motion, &f.span, &f.gaps, &at)
                .map_err(|e| place(e, name, options))?;
            excluded[..3].copy_from_slice(&[a.outside, a.in_gaps, a.gaps_hit]);
            (a.ground_truth, a.scored)
        }
        AssociationKind::Nearest => {
            let (Some(gt_times), Some(est_times)) = (&gt.timestamps, &est.timestamps) else {
                return Err("association=\"nearest\": both need timestamps".to_string());
            };
            let est_seconds: Vec<f64> = est_times
                .to_seconds()
                .into_iter()
                .map(|s| s + offset.0)
                .collect();
            let pairs = associate_nearest(&gt_times.to_seconds(), &est_seconds, eval.t_max_diff)
                .map_err(|e| match e {
                    CoreError::InvalidEvalParameter { .. } => format!("t_max_diff: {e}"),
                    e => place(e, name, options),
                })?;
            // a longer estimate's poses can pair twice: count each once
            let mut used: Vec<usize> = pairs.iter().map(|p| p.1).collect();
            used.sort_unstable();
            used.dedup();
            excluded[3] = est.poses.len() - used.len();
            pairs.iter().map(|&(g, e)| (gt.poses[g], e)).unzip()
        }
        AssociationKind::Index => {
            let pairs = associate_index(gt.poses.len(), est.poses.len())
                .map_err(|e| place(e, name, options))?;
            pairs.iter().map(|&(g, e)| (gt.poses[g], e)).unzip()
        }
    };
    let est_poses: Vec<Pose> = indices.iter().map(|&j| est.poses[j]).collect();
    let score = score(&gt_poses, &est_poses, options).map_err(|e| place(e, name, options))?;
    Ok(Evaluated {
        kind,
        excluded,
        indices,
        offset,
        score,
    })
}

/// An evaluation's error placed at the keyword argument that decides it, as the CLI
/// places it at the option.
fn place(e: CoreError, estimate: &str, options: &ScoreOptions) -> String {
    let argument = match &e {
        CoreError::NoPosePairs { .. } => "delta".to_string(),
        CoreError::InvalidEvalParameter { name, .. } if name.contains("RPE") => "delta".to_string(),
        CoreError::InvalidEvalParameter { name, .. } if name.contains("align") => {
            "align_first".to_string()
        }
        CoreError::DegenerateAlignment { .. } | CoreError::TooFewPoses { .. } => {
            format!("align=\"{}\"", options.align.name())
        }
        CoreError::PoseCountMismatch { what, .. } if what.contains("association") => {
            "association=\"index\"".to_string()
        }
        CoreError::NoAssociation { .. } => "association=\"nearest\"".to_string(),
        CoreError::NoScoredTimes { .. } => "association=\"spline\"".to_string(),
        CoreError::NoKittiSegment { .. } => "metric=\"kitti\"".to_string(),
        _ => return format!("{estimate}: {e}"),
    };
    format!("{argument}: {estimate}: {e}")
}

/// The result dict: the CLI's JSON summary's keys, and the per-pose arrays.
fn result<'py>(
    py: Python<'py>,
    r: &Evaluated,
    estimate: &Input,
    options: &ScoreOptions,
    gt_fit: Option<&GroundTruthFit>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("metric", options.metric.name())?;
    out.set_item("relation", options.relation.name())?;

    let association = PyDict::new(py);
    association.set_item("kind", r.kind.name())?;
    association.set_item("poses", estimate.trajectory.poses.len())?;
    association.set_item("scored", r.indices.len())?;
    let excluded = PyDict::new(py);
    for (key, n) in ["outside", "in_gaps", "gaps", "unmatched"]
        .iter()
        .zip(r.excluded)
    {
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
    offset.set_item("seconds", r.offset.0)?;
    offset.set_item("std", r.offset.1)?;
    out.set_item("time_offset", offset)?;
    let fitted = r.kind == AssociationKind::Spline || r.offset.1.is_some();
    out.set_item(
        "ground_truth_fit",
        gt_fit.filter(|_| fitted).map(|f| f.description.as_str()),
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
    let notes: Vec<&str> = gt_fit
        .map(|f| f.notes.iter().map(String::as_str).collect())
        .unwrap_or_default();
    out.set_item("notes", notes)?;
    let n = errors.len();
    out.set_item("errors", array(py, errors, &[n])?)?;
    let error_indices: Vec<f64> = at_pose.iter().map(|&k| r.indices[k] as f64).collect();
    let indices: Vec<f64> = r.indices.iter().map(|&j| j as f64).collect();
    let m = indices.len();
    out.set_item("error_indices", int_array(py, error_indices)?)?;
    out.set_item("indices", int_array(py, indices)?)?;
    let times = estimate
        .trajectory
        .timestamps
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
