//! `motion-cli eval`: estimates scored against a ground truth (docs/math.md §14).
//!
//! Everything is computed first and written last, so that an error leaves no output.

use anyhow::{anyhow, bail};
use motion_args::{
    AssociationKind, EstimateReport, EvalError, EvalInput, EvalReport, Spelling, evaluate,
};
use motion_core::eval::{AlignMethod, Metric, Relation, Scores, Stats};
use serde_json::{Value, json};

use crate::cli::{EvalArgs, InputArgs, SummaryFormat};
use crate::input::{Input, note};
use crate::output::{check_destination, write_to};
use crate::plot;

pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let (ground_truth, estimates) = read_inputs(args)?;
    fn named(i: &Input) -> EvalInput<'_> {
        EvalInput {
            name: &i.name,
            trajectory: &i.trajectory,
        }
    }
    let report = evaluate(
        &args.eval,
        &args.curve,
        &args.design,
        named(&ground_truth),
        &estimates.iter().map(named).collect::<Vec<_>>(),
        Spelling::Cli,
        &mut |n| note(&n),
    )
    .map_err(|e| match e {
        EvalError::Fit { source, .. } => ground_truth.error(*source),
        e => anyhow!(e.message(Spelling::Cli)),
    })?;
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
    let summary = match format {
        SummaryFormat::Text => text(&ground_truth, &report),
        SummaryFormat::Json => {
            let objects: Vec<Value> = report
                .estimates
                .iter()
                .map(|r| to_json(&ground_truth, r, &report))
                .collect();
            let value = match objects.len() {
                1 => objects.into_iter().next().unwrap_or(Value::Null),
                _ => Value::Array(objects),
            };
            serde_json::to_string_pretty(&value)? + "\n"
        }
    };
    let plot = match &args.plot {
        Some(file) => Some(plot_bytes(args, &ground_truth, &report, file.format)?),
        None => None,
    };
    // the summary, the errors and the plot never replace an input
    let plot_path = args.plot.as_ref().map(|p| p.path.clone());
    for (option, path) in [
        ("-o", &args.output),
        ("--errors", &args.errors),
        ("--plot", &plot_path),
    ] {
        if let Some(path) = path
            && let Some(input) = estimates
                .iter()
                // -o and --errors are checked against the ground truth by write_to
                .chain((option == "--plot").then_some(&ground_truth))
                .find(|e| e.path().is_some_and(|p| same_file(p, path)))
        {
            bail!(
                "{option} {}: that is the {} {}; choose another output file",
                path.display(),
                match std::ptr::eq(input, &ground_truth) {
                    true => "ground truth",
                    false => "estimate",
                },
                input.name
            );
        }
    }
    // the summary's file is checked before the errors table is written, so that a
    // refused -o leaves no table behind
    if let Some(path) = args.output.as_deref().filter(|p| p.as_os_str() != "-") {
        check_destination(path, ground_truth.path())?;
    }
    // a plot that cannot be written is found before anything is written; it is renamed
    // into place last
    let staged = match (plot_path.as_deref(), plot) {
        (Some(path), Some(bytes)) => Some(plot::stage(path, &bytes)?),
        _ => None,
    };
    let errors_table = args.errors.as_ref().map(|_| errors_csv(&report));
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
    })?;
    staged.map_or(Ok(()), plot::Staged::persist)
}

/// The `--plot` figure's bytes: the errors, and the trajectories seen down `--up`.
fn plot_bytes(
    args: &EvalArgs,
    ground_truth: &Input,
    report: &EvalReport,
    format: plot::PlotFormat,
) -> anyhow::Result<Vec<u8>> {
    let options = &report.options;
    let error = match options.metric {
        Metric::Kitti(_) => "translation drift (%)".to_string(),
        _ => {
            let unit = options.relation.unit();
            let unit = match unit.is_empty() {
                true => String::new(),
                false => format!(" ({unit})"),
            };
            format!(
                "{}, {}{unit}",
                options.metric.name().to_uppercase(),
                relation_title(options.relation)
            )
        }
    };
    let title = match options.metric {
        Metric::Kitti(_) => format!("KITTI drift, {}", align_title(&options.align)),
        _ => format!(
            "{} w.r.t. {}, {}",
            options.metric.name().to_uppercase(),
            relation_title(options.relation),
            align_title(&options.align)
        ),
    };
    let figure = plot::Figure::new(
        plot::Labels { title, error },
        &report.estimates,
        &ground_truth.trajectory.poses,
        args.eval.up.axis().up(),
    )?;
    figure.render(format)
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

fn association_text(r: &EstimateReport) -> String {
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

fn text(ground_truth: &Input, report: &EvalReport) -> String {
    let (results, options) = (&report.estimates, &report.options);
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
        if let (true, Some(fit)) = (r.fitted(), &report.fit) {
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
            out += &match (r.offset.seconds, r.offset.std) {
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

fn to_json(ground_truth: &Input, r: &EstimateReport, report: &EvalReport) -> Value {
    let options = &report.options;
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
        "time_offset": { "seconds": r.offset.seconds, "std": r.offset.std },
        "ground_truth_fit": report.fit.as_ref().filter(|_| r.fitted()),
        "stats": stats,
    })
}

/// One row per scored pose (RPE: per pair, at its second pose; KITTI: per segment),
/// every estimate in one table.
fn errors_csv(report: &EvalReport) -> String {
    let (results, options) = (&report.estimates, &report.options);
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
