//! `motion-cli eval`: estimates scored against a ground truth (docs/math.md §14).
//!
//! Everything is computed first and written last, so that an error leaves no output.

use anyhow::{anyhow, bail};
use motion_args::{
    AssociationKind, TimeOffsetArg, approximating_control_points, describe_fit, offset_alignment,
    repeated_times,
};
use motion_core::design::{Design, Parametrization, fit};
use motion_core::eval::{
    AlignMethod, Metric, MotionTimes, OffsetOptions, Relation, Score, ScoreOptions, Scores, Stats,
    associate_index, associate_nearest, associate_spline, estimate_time_offset, score, shifted,
};
use motion_core::gaps::Gaps;
use motion_core::time::{Time, TimeSpan, Timestamps};
use motion_core::{MotionError, Pose};
use serde_json::{Value, json};

use super::resolved;
use crate::cli::{EvalArgs, InputArgs, SummaryFormat};
use crate::input::{Input, note};
use crate::output::{check_destination, write_to};

pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let (ground_truth, estimates) = read_inputs(args)?;
    let options = score_options(args)?;
    let kinds: Vec<AssociationKind> = estimates
        .iter()
        .map(|e| association_kind(args, &ground_truth, e))
        .collect::<anyhow::Result<_>>()?;
    let needs_fit = kinds.contains(&AssociationKind::Spline)
        || args.eval.time_offset == Some(TimeOffsetArg::Auto);
    let gt_fit = match needs_fit {
        true => Some(ground_truth_fit(args, &ground_truth)?),
        false => None,
    };
    let results = estimates
        .iter()
        .zip(&kinds)
        .map(|(e, &kind)| evaluate(args, &options, &ground_truth, gt_fit.as_ref(), e, kind))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let format = args.format.unwrap_or_else(|| {
        match args
            .output
            .as_deref()
            .and_then(|p| p.extension())
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            true => SummaryFormat::Json,
            false => SummaryFormat::Text,
        }
    });
    let fit_text = gt_fit.as_ref().map(|f| f.description.as_str());
    let summary = match format {
        SummaryFormat::Text => text(&ground_truth, &results, fit_text, &options),
        SummaryFormat::Json => {
            let objects: Vec<Value> = results
                .iter()
                .map(|r| to_json(&ground_truth, r, fit_text, &options))
                .collect();
            let value = match objects.len() {
                1 => objects.into_iter().next().unwrap_or(Value::Null),
                _ => Value::Array(objects),
            };
            serde_json::to_string_pretty(&value)? + "\n"
        }
    };
    // the summary and the errors never replace an input
    for (option, path) in [("-o", &args.output), ("--errors", &args.errors)] {
        if let Some(path) = path
            && let Some(input) = estimates
                .iter()
                .find(|e| e.path().is_some_and(|p| same_file(p, path)))
        {
            bail!(
                "{option} {}: that is the estimate {}; choose another output file",
                path.display(),
                input.name
            );
        }
    }
    // the summary's file is checked before the errors table is written, so that a
    // refused -o leaves no table behind
    if let Some(path) = args.output.as_deref().filter(|p| p.as_os_str() != "-") {
        check_destination(path, ground_truth.path())?;
    }
    let errors_table = args.errors.as_ref().map(|_| errors_csv(&results, &options));
    if let (Some(path), Some(table)) = (args.errors.as_deref(), errors_table) {
        write_to(Some(path), ground_truth.path(), |w| {
            w.write_all(table.as_bytes())?;
            Ok(w.flush()?)
        })
        .map_err(|e| anyhow!("--errors: {e:#}"))?;
    }
    write_to(args.output.as_deref(), ground_truth.path(), |w| {
        w.write_all(summary.as_bytes())?;
        Ok(w.flush()?)
    })
}

/// Whether two paths name one existing file.
fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// The ground truth and the estimates, each bag's poses chosen by its side's
/// options: `--gt-topic`/`--gt-tf` for the ground truth, `--topic`/`--tf` for every
/// estimate.
fn read_inputs(args: &EvalArgs) -> anyhow::Result<(Input, Vec<Input>)> {
    let read = |file: &std::path::Path, topic: &Option<String>, tf: &Option<motion_io::TfChain>| {
        Input::read(&InputArgs {
            file: file.to_path_buf(),
            format: args.input,
            topic: topic.clone(),
            tf: tf.clone(),
        })
    };
    let ground_truth = read(&args.ground_truth, &args.gt_topic, &args.gt_tf)?;
    let estimates = args
        .estimates
        .iter()
        .map(|f| read(f, &args.topic, &args.tf))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok((ground_truth, estimates))
}

/// The ground truth's fit, the span of its time parameters, and its gaps.
struct GroundTruthFit {
    design: Design,
    span: TimeSpan,
    gaps: Gaps,
    /// What the output says about it: `dq, degree 3, 250 control points (interpolation),
    /// time parameters`.
    description: String,
}

/// What was excluded from one estimate, and why.
#[derive(Debug, Default)]
struct Excluded {
    /// Outside the ground truth's times (spline).
    outside: usize,
    /// Inside gaps of the ground truth (spline), and in how many gaps.
    in_gaps: usize,
    gaps_hit: usize,
    /// Without a ground-truth time within --t-max-diff (nearest).
    unmatched: usize,
}

/// One estimate, scored.
struct Evaluated {
    name: String,
    poses: usize,
    association: AssociationKind,
    excluded: Excluded,
    /// The estimate's index of each associated pose.
    indices: Vec<usize>,
    /// The estimate's timestamps, for the errors table.
    times: Option<Timestamps>,
    /// The offset in seconds, and its standard error when estimated.
    offset: (f64, Option<f64>),
    score: Score,
}

/// The metric and alignment; the one error is about `--align-first`.
fn score_options(args: &EvalArgs) -> anyhow::Result<ScoreOptions> {
    args.eval
        .score_options()
        .map_err(|e| anyhow!("--align-first: {e}"))
}

/// The association asked for, else spline when both files have times, else index.
fn association_kind(
    args: &EvalArgs,
    ground_truth: &Input,
    estimate: &Input,
) -> anyhow::Result<AssociationKind> {
    let timed = |i: &Input| i.trajectory.timestamps.is_some();
    let kind = match args.eval.association {
        Some(kind) => kind,
        None if timed(ground_truth) && timed(estimate) => AssociationKind::Spline,
        None => AssociationKind::Index,
    };
    if kind != AssociationKind::Index {
        for input in [ground_truth, estimate] {
            if !timed(input) {
                bail!(
                    "--association {}: {} has no timestamps ({} format); pair pose j with pose j by --association index",
                    kind.name(),
                    input.name,
                    input.trajectory.format.name()
                );
            }
        }
    } else if args.eval.time_offset.is_some() {
        bail!(
            "--time-offset: index association pairs poses by position, so there are no times to offset; give --association spline or nearest"
        );
    }
    Ok(kind)
}

/// Fits the ground truth with the design options of `fit`, time parameters required.
/// By default it interpolates; where times repeat (interpolation needs distinct ones)
/// it approximates with one control point per [`motion_args::POSES_PER_CONTROL_POINT`] poses.
fn ground_truth_fit(args: &EvalArgs, input: &Input) -> anyhow::Result<GroundTruthFit> {
    let t = &input.trajectory;
    let Some(times) = t.timestamps.as_ref() else {
        bail!(
            "{}: the ground truth has no timestamps, which spline association and --time-offset auto need",
            input.name
        );
    };
    let n = t.poses.len();
    let mut options = resolved(
        motion_args::resolve_fit(&args.curve, &args.design, n, true),
        input,
    )?;
    if options.params != Parametrization::Time {
        bail!(
            "--params {}: the ground truth's fit is sampled at the estimate's times, which needs --params time",
            options.params.name()
        );
    }
    let repeated = repeated_times(times);
    if repeated > 0 && args.design.ctrl.is_none() && options.smoothing.is_none() {
        let ctrl = approximating_control_points(n, options.degree);
        options.control_points = Some(ctrl);
        note(&format!(
            "{}: {repeated} timestamp{} repeat{}, which interpolation cannot fit: the ground truth is approximated with {ctrl} control points (choose with --ctrl or --smooth)",
            input.name,
            if repeated == 1 { "" } else { "s" },
            if repeated == 1 { "s" } else { "" },
        ));
    }
    let design = fit(&t.poses, Some(times), &options).map_err(|e| input.error(e))?;
    let description = describe_fit(&design, options.method, n);
    let span = times
        .span()
        .ok_or_else(|| anyhow!("{}: the ground truth has no time span", input.name))?;
    let gaps = Gaps::of(times, args.eval.max_gap.unwrap_or_default());
    Ok(GroundTruthFit {
        design,
        span,
        gaps,
        description,
    })
}

fn evaluate(
    args: &EvalArgs,
    options: &ScoreOptions,
    ground_truth: &Input,
    gt_fit: Option<&GroundTruthFit>,
    estimate: &Input,
    kind: AssociationKind,
) -> anyhow::Result<Evaluated> {
    let est = &estimate.trajectory;
    let gt = &ground_truth.trajectory;
    let offset = match (args.eval.time_offset, gt_fit, est.timestamps.as_ref()) {
        (None, ..) => (0.0, None),
        (Some(TimeOffsetArg::Seconds(d)), ..) => (d, None),
        (Some(TimeOffsetArg::Auto), Some(f), Some(times)) => {
            let r = args.eval.offset_range;
            if !(r > 0.0 && r.is_finite()) {
                bail!("--offset-range {r}: give a positive finite number of seconds, e.g. 1");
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
                MotionError::TooFewPoses { .. } => anyhow!(
                    "--offset-range {r}: {}: {e}; a smaller range keeps more of the estimate inside the ground truth's times",
                    estimate.name
                ),
                e => anyhow!("--time-offset auto: {}: {e}", estimate.name),
            })?;
            (found.offset, Some(found.std_error))
        }
        (Some(TimeOffsetArg::Auto), ..) => bail!(
            "--time-offset auto: {} and the ground truth need timestamps",
            estimate.name
        ),
    };
    let mut excluded = Excluded::default();
    let (gt_poses, indices): (Vec<Pose>, Vec<usize>) = match kind {
        AssociationKind::Spline => {
            let (Some(f), Some(times)) = (gt_fit, est.timestamps.as_ref()) else {
                bail!("--association spline: both files need timestamps");
            };
            let at: Vec<Time> = times.iter().map(|t| shifted(t, offset.0)).collect();
            let a = associate_spline(&f.design.motion, &f.span, &f.gaps, &at)
                .map_err(|e| place(e, &estimate.name, options))?;
            excluded.outside = a.outside;
            excluded.in_gaps = a.in_gaps;
            excluded.gaps_hit = a.gaps_hit;
            (a.ground_truth, a.scored)
        }
        AssociationKind::Nearest => {
            let (Some(gt_times), Some(est_times)) = (&gt.timestamps, &est.timestamps) else {
                bail!("--association nearest: both files need timestamps");
            };
            let est_seconds: Vec<f64> = est_times
                .to_seconds()
                .into_iter()
                .map(|s| s + offset.0)
                .collect();
            let pairs =
                associate_nearest(&gt_times.to_seconds(), &est_seconds, args.eval.t_max_diff)
                    .map_err(|e| match e {
                        MotionError::InvalidEvalParameter { .. } => anyhow!("--t-max-diff: {e}"),
                        e => place(e, &estimate.name, options),
                    })?;
            // a longer estimate's poses can pair twice: count each once
            let mut used: Vec<usize> = pairs.iter().map(|p| p.1).collect();
            used.sort_unstable();
            used.dedup();
            excluded.unmatched = est.poses.len() - used.len();
            pairs.iter().map(|&(g, e)| (gt.poses[g], e)).unzip()
        }
        AssociationKind::Index => {
            let pairs = associate_index(gt.poses.len(), est.poses.len())
                .map_err(|e| place(e, &estimate.name, options))?;
            pairs.iter().map(|&(g, e)| (gt.poses[g], e)).unzip()
        }
    };
    let est_poses: Vec<Pose> = indices.iter().map(|&j| est.poses[j]).collect();
    let score =
        score(&gt_poses, &est_poses, options).map_err(|e| place(e, &estimate.name, options))?;
    Ok(Evaluated {
        name: estimate.name.clone(),
        poses: est.poses.len(),
        association: kind,
        excluded,
        indices,
        times: est.timestamps.clone(),
        offset,
        score,
    })
}

/// An evaluation's error placed at the option that decides it.
fn place(e: MotionError, estimate: &str, options: &ScoreOptions) -> anyhow::Error {
    let option = match &e {
        MotionError::NoPosePairs { .. } => "--delta".to_string(),
        MotionError::InvalidEvalParameter { name, .. } if name.contains("RPE") => {
            "--delta".to_string()
        }
        MotionError::InvalidEvalParameter { name, .. } if name.contains("align") => {
            "--align-first".to_string()
        }
        MotionError::DegenerateAlignment { .. } | MotionError::TooFewPoses { .. } => {
            format!("--align {}", options.align.name())
        }
        MotionError::PoseCountMismatch { what, .. } if what.contains("association") => {
            "--association index".to_string()
        }
        MotionError::NoAssociation { .. } => "--association nearest".to_string(),
        MotionError::NoScoredTimes { .. } => "--association spline".to_string(),
        MotionError::NoKittiSegment { .. } => "--metric kitti".to_string(),
        _ => return anyhow!("{estimate}: {e}"),
    };
    anyhow!("{option}: {estimate}: {e}")
}

/// The relation as evo's summary heads it.
fn relation_title(relation: Relation) -> &'static str {
    match relation {
        Relation::Trans => "translation part",
        Relation::Rot => "rotation part",
        Relation::Full => "full transformation",
        Relation::AngleDeg => "rotation angle in degrees",
        Relation::AngleRad => "rotation angle in radians",
        Relation::Point => "point distance",
    }
}

fn align_title(method: &AlignMethod) -> &'static str {
    match method {
        AlignMethod::None => "no alignment",
        AlignMethod::Se3 => "SE(3) Umeyama alignment",
        AlignMethod::Sim3 => "Sim(3) Umeyama alignment",
        AlignMethod::PosYaw { .. } => "position and yaw alignment",
        AlignMethod::Origin => "origin alignment",
    }
}

fn association_text(r: &Evaluated) -> String {
    let scored = r.indices.len();
    let mut text = format!(
        "association: {}, {scored} of {} estimate poses scored",
        r.association.name(),
        r.poses
    );
    let e = &r.excluded;
    let mut why = Vec::new();
    if e.outside > 0 {
        why.push(format!("{} outside the ground truth's times", e.outside));
    }
    if e.in_gaps > 0 {
        why.push(format!(
            "{} in {} gap{} of the ground truth",
            e.in_gaps,
            e.gaps_hit,
            if e.gaps_hit == 1 { "" } else { "s" }
        ));
    }
    if e.unmatched > 0 {
        why.push(format!(
            "{} without a ground-truth time within --t-max-diff",
            e.unmatched
        ));
    }
    if !why.is_empty() {
        text += &format!("; excluded: {}", why.join(", "));
    }
    text
}

fn text(
    ground_truth: &Input,
    results: &[Evaluated],
    fit: Option<&str>,
    options: &ScoreOptions,
) -> String {
    let mut out = String::new();
    for r in results {
        let a = &r.score.alignment;
        out += &format!(
            "compared: {} ({} poses) against {} ({} poses)\n",
            r.name,
            r.poses,
            ground_truth.name,
            ground_truth.trajectory.poses.len()
        );
        out += &association_text(r);
        out += "\n";
        if let (true, Some(fit)) = (fitted(r), fit) {
            out += &format!("ground truth fit: {fit}\n");
        }
        let t = a.translation;
        out += &format!(
            "alignment: {} on {} poses: rotation {:.6} deg, translation ({:.6}, {:.6}, {:.6}), scale {:.6}\n",
            options.align.name(),
            r.score.aligned_on,
            a.rotation.angle().to_degrees(),
            t.x,
            t.y,
            t.z,
            a.scale
        );
        if r.association != AssociationKind::Index {
            out += &match r.offset {
                (d, Some(std)) => format!("time offset: {d:.6} s, std {std:.6} s (estimated)\n"),
                (d, None) => format!("time offset: {d} s\n"),
            };
        }
        match &r.score.scores {
            Scores::Errors { stats, .. } => {
                let unit = options.relation.unit();
                out += &format!(
                    "{} w.r.t. {}{}\n(with {})\n\n",
                    options.metric.name().to_uppercase(),
                    relation_title(options.relation),
                    if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" ({unit})")
                    },
                    align_title(&options.align)
                );
                for (label, value) in stat_rows(stats) {
                    out += &format!("{label:>10}\t{value:.6}\n");
                }
            }
            Scores::Kitti(k) => {
                out += &format!(
                    "KITTI drift over {} segments\n(with {})\n\n",
                    k.segments,
                    align_title(&options.align)
                );
                for l in &k.per_length {
                    out += &format!(
                        "{:>8} m\t{:.6} %\t{:.6} deg/100m\t({} segments)\n",
                        l.length, l.translation_percent, l.rotation_deg_per_100m, l.segments
                    );
                }
                out += &format!(
                    "{:>10}\t{:.6} %\t{:.6} deg/100m\n",
                    "all", k.translation_percent, k.rotation_deg_per_100m
                );
            }
        }
        out += "\n";
    }
    if results.len() > 1 {
        // one row per estimate, as evo_res tabulates results
        out += match options.metric {
            Metric::Kitti(_) => "estimate\ttranslation_percent\trotation_deg_per_100m\tsegments\n",
            _ => "estimate\trmse\tmean\tmedian\tstd\tmin\tmax\tsse\tcount\n",
        };
        for r in results {
            out += &match &r.score.scores {
                Scores::Errors { stats: s, .. } => format!(
                    "{}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{}\n",
                    r.name, s.rmse, s.mean, s.median, s.std, s.min, s.max, s.sse, s.count
                ),
                Scores::Kitti(k) => format!(
                    "{}\t{:.6}\t{:.6}\t{}\n",
                    r.name, k.translation_percent, k.rotation_deg_per_100m, k.segments
                ),
            };
        }
    }
    out
}

/// Whether the ground truth's fit scored this estimate (spline association) or found
/// its time offset.
fn fitted(r: &Evaluated) -> bool {
    r.association == AssociationKind::Spline || r.offset.1.is_some()
}

/// The statistics in evo's order.
fn stat_rows(s: &Stats) -> [(&'static str, f64); 7] {
    [
        ("max", s.max),
        ("mean", s.mean),
        ("median", s.median),
        ("min", s.min),
        ("rmse", s.rmse),
        ("sse", s.sse),
        ("std", s.std),
    ]
}

fn to_json(
    ground_truth: &Input,
    r: &Evaluated,
    fit: Option<&str>,
    options: &ScoreOptions,
) -> Value {
    let a = &r.score.alignment;
    let m = a.rotation.to_rotation_matrix();
    let rows: Vec<[f64; 3]> = (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect();
    let stats = match &r.score.scores {
        Scores::Errors { stats: s, .. } => json!({
            "rmse": s.rmse, "mean": s.mean, "median": s.median, "std": s.std,
            "min": s.min, "max": s.max, "sse": s.sse, "count": s.count,
        }),
        Scores::Kitti(k) => json!({
            "translation_percent": k.translation_percent,
            "rotation_deg_per_100m": k.rotation_deg_per_100m,
            "segments": k.segments,
        }),
    };
    let e = &r.excluded;
    json!({
        "ground_truth": ground_truth.name,
        "estimate": r.name,
        "metric": options.metric.name(),
        "relation": options.relation.name(),
        "association": {
            "kind": r.association.name(),
            "poses": r.poses,
            "scored": r.indices.len(),
            "excluded": {
                "outside": e.outside,
                "in_gaps": e.in_gaps,
                "gaps": e.gaps_hit,
                "unmatched": e.unmatched,
            },
        },
        "align": {
            "kind": options.align.name(),
            "poses": r.score.aligned_on,
            "rotation": rows,
            "translation": [a.translation.x, a.translation.y, a.translation.z],
            "scale": a.scale,
        },
        "time_offset": { "seconds": r.offset.0, "std": r.offset.1 },
        "ground_truth_fit": if fitted(r) { fit } else { None },
        "stats": stats,
    })
}

/// One row per scored pose (RPE: per pair, at its second pose; KITTI: per segment),
/// every estimate in one table.
fn errors_csv(results: &[Evaluated], options: &ScoreOptions) -> String {
    let timed = results.iter().all(|r| r.times.is_some());
    let mut out = match (&options.metric, timed) {
        (Metric::Kitti(_), _) => {
            "estimate,first,last,length,translation_percent,rotation_deg_per_100m\n".to_string()
        }
        (_, true) => "estimate,time,error,x,y,z\n".to_string(),
        (_, false) => "estimate,index,error,x,y,z\n".to_string(),
    };
    for r in results {
        let label = |k: usize| {
            let j = r.indices[k];
            match (&r.times, timed) {
                (Some(t), true) => t.text(j).to_string(),
                _ => j.to_string(),
            }
        };
        match &r.score.scores {
            Scores::Errors { errors, pairs, .. } => {
                for (n, error) in errors.iter().enumerate() {
                    let k = pairs.as_ref().map_or(n, |p| p[n].1);
                    let x = r.score.aligned[k].translation();
                    out += &format!("{},{},{error},{},{},{}\n", r.name, label(k), x.x, x.y, x.z);
                }
            }
            Scores::Kitti(k) => {
                for s in &k.all {
                    out += &format!(
                        "{},{},{},{},{},{}\n",
                        r.name,
                        label(s.first),
                        label(s.last),
                        s.length,
                        100.0 * s.translation,
                        100.0 * s.rotation.to_degrees()
                    );
                }
            }
        }
    }
    out
}
