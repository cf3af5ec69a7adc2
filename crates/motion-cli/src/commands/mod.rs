//! One module per command.

mod bspline;
mod convert;
mod eval;
mod fit;
mod imu;
mod info;
mod refine;
mod sample;

use std::io::{IsTerminal, Write};

use motion_core::design::{Design, Residuals};
use std::fs::File;
use std::path::Path;

use anyhow::{Context, anyhow};
use motion_core::MotionError;
use motion_core::gaps::{Gaps, MaxGap, seconds_text};
use motion_io::{
    Camera, Export, GltfOptions, OutputFormat, SampleTimes, Sampling, TimeSpan, Timestamps,
    read_times, write_motion_with,
};

use crate::cli::{Cli, Command, OutputArgs};
use crate::input::{Input, Source, locate, note, warn};
use crate::output::write_to;

/// Runs the command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Fit(args) => fit::run(&args),
        Command::Bspline(args) => bspline::run(&args),
        Command::Sample(args) => sample::run(&args),
        Command::Refine(args) => refine::run(&args),
        Command::Imu(args) => imu::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Convert(args) => convert::run(&args),
        Command::Completions { shell } => {
            // generated into memory: clap_complete panics on a closed pipe
            let mut script = Vec::new();
            clap_complete::generate(
                shell,
                &mut <Cli as clap::CommandFactory>::command(),
                "motion-cli",
                &mut script,
            );
            let mut out = std::io::stdout().lock();
            out.write_all(&script)?;
            out.flush()?;
            Ok(())
        }
    }
}

/// The options resolved against `input`'s poses: their error placed at the file or
/// option, their notes shown.
fn resolved<T>(
    resolved: Result<motion_args::Resolved<T>, MotionError>,
    input: &Input,
) -> anyhow::Result<T> {
    let resolved = resolved.map_err(|e| input.error(e))?;
    for n in &resolved.notes {
        note(n);
    }
    Ok(resolved.options)
}

/// Warns about quaternions whose sign alignment flipped.
fn warn_flips(design: &Design, input: &Input) {
    if design.flipped.is_empty() {
        return;
    }
    let shown: Vec<String> = design
        .flipped
        .iter()
        .take(5)
        .map(|&k| match input.trajectory.line_of(k) {
            Some(line) => format!("pose {k} (line {line})"),
            None => format!("pose {k}"),
        })
        .collect();
    let more = design.flipped.len().saturating_sub(shown.len());
    warn(&format!(
        "{}: hemisphere alignment flipped the sign of {} quaternion{}: {}{} (the same rotations; --no-align keeps signs)",
        input.name,
        design.flipped.len(),
        if design.flipped.len() == 1 { "" } else { "s" },
        shown.join(", "),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        }
    ));
}

/// How to sample at times: the `--at` file or the `--rate`, whether `--clip` drops
/// what cannot be sampled, and the gap rule with the data times it applies to (`None`
/// for a saved motion without them: no rule).
pub struct TimesRequest<'a> {
    /// `--at FILE`.
    pub at: Option<&'a Path>,
    /// `--at-topic` or `--at-tf`: which poses of an `--at` bag give the times.
    pub at_bag: motion_io::ReadOptions,
    /// `--rate HZ`.
    pub rate: Option<f64>,
    /// `--clip`.
    pub clip: bool,
    /// `--max-gap`, `None` for its default.
    pub max_gap: Option<MaxGap>,
    /// The data's times, for the gap rule.
    pub data: Option<&'a Timestamps>,
}

/// The times of the `--at` file at `path` in the span's unit: a times or pose file's,
/// or those of the bag's topic or chain that `bag` chooses (a ROS 2 bag directory
/// too).
fn at_times(
    path: &Path,
    bag: &motion_io::ReadOptions,
    span: TimeSpan,
) -> anyhow::Result<Timestamps> {
    let name = path.display().to_string();
    let place = |e: MotionError| anyhow!(locate(&e, &name, None));
    if bag.topic.is_none() && bag.tf.is_none() {
        let file = File::open(path).with_context(|| format!("--at {name}: cannot read it"))?;
        return read_times(file, span.unit()).map_err(|e| anyhow!(locate(&e, &name, None)));
    }
    let poses = motion_io::read_path(path, bag).map_err(place)?;
    let times = poses.timestamps.ok_or(MotionError::UntimedPoses {
        format: poses.format,
    });
    times.and_then(|t| t.to_unit(span.unit())).map_err(place)
}

/// The times to sample at: those of the `--at` file, or `t0 + k / rate`; `None`
/// without either. Times outside the trajectory (`--at`) or in its gaps
/// (docs/math.md §8) are an error unless `clip` drops them, with one warning each.
/// Both need time parameters (`span`); the file is read in the span's unit.
fn sample_times(
    request: &TimesRequest,
    span: Option<TimeSpan>,
    source: &Source,
) -> anyhow::Result<Option<SampleTimes>> {
    let (at, clip) = (request.at, request.clip);
    let option = match (at, request.rate) {
        (Some(_), _) => "--at",
        (None, Some(_)) => "--rate",
        (None, None) => return Ok(None),
    };
    let Some(span) = span else {
        let untimed = source.trajectory.is_some_and(|t| t.timestamps.is_none());
        let e = match untimed {
            true => MotionError::MissingTimestamps,
            false => MotionError::NeedsTimeParameters { what: option },
        };
        return Err(anyhow!("{option}: {}: {e}", source.name));
    };
    let (sampled, given, (prefix, of_times)) = match (at, request.rate) {
        (Some(path), _) => {
            let name = path.display().to_string();
            let times = at_times(path, &request.at_bag, span)?;
            let sampled =
                SampleTimes::at(&times, span, clip).map_err(|e| anyhow!("--at {name}: {e}"))?;
            if sampled.dropped() > 0 {
                warn(&format!(
                    "--clip: dropped {} of the {} times of {name}, outside the trajectory's times",
                    sampled.dropped(),
                    times.len()
                ));
            }
            (
                sampled,
                times.len(),
                (format!("--at {name}"), format!("of {name}")),
            )
        }
        (None, Some(hz)) => {
            let sampled = SampleTimes::rate(span, hz).map_err(|e| anyhow!("--rate: {e}"))?;
            let given = sampled.len();
            (
                sampled,
                given,
                ("--rate".to_string(), format!("at {hz} Hz")),
            )
        }
        (None, None) => return Ok(None),
    };
    let Some(data) = request.data else {
        return Ok(Some(sampled));
    };
    let rule = request.max_gap.unwrap_or_default();
    let gaps = Gaps::of(data, rule);
    let lines = |pose: usize| {
        source
            .trajectory
            .and_then(|t| Some((t.line_of(pose)?, t.line_of(pose + 1)?)))
    };
    let sampled = sampled.excluding_gaps(&gaps, clip).map_err(|mut e| {
        if let MotionError::TimesInGap(g) = &mut e {
            g.place = lines(g.pose).map(|(a, b)| format!("lines {a} and {b} of {}", source.name));
        }
        anyhow!("{prefix}: {e}")
    })?;
    if let Some(hits) = sampled.in_gaps() {
        let gap = gaps.gaps()[hits.longest];
        let between = match lines(gap.pose) {
            Some((a, b)) => format!("between lines {a} and {b} of {}", source.name),
            None => {
                let (start, end) = gaps.texts(hits.longest).unwrap_or_default();
                format!("between {start} and {end} {}", gap.unit())
            }
        };
        warn(&format!(
            "--clip: dropped {} of the {given} times {} in {} gap{} of the data longer than {}; the longest {} s, {between}",
            hits.times,
            of_times,
            hits.gaps,
            if hits.gaps == 1 { "" } else { "s" },
            gaps.limit_phrase(),
            seconds_text(gap.seconds),
        ));
    }
    Ok(Some(sampled))
}

/// Samples the design and writes it where the output options say; `data_times`, the
/// times of the data a time-parameter fit was made from, are what the gap rule
/// applies to and what a saved motion records.
fn write(
    format: OutputFormat,
    design: &Design,
    residuals: Option<&Residuals>,
    time_span: Option<TimeSpan>,
    data_times: Option<&Timestamps>,
    source: &Source,
    out: &OutputArgs,
) -> anyhow::Result<()> {
    for (asked, option, what) in [
        (out.velocities, "--velocities", "velocity"),
        (out.accelerations, "--accelerations", "acceleration"),
    ] {
        if asked
            && matches!(
                format,
                OutputFormat::Tum | OutputFormat::Euroc | OutputFormat::Mcap
            )
        {
            anyhow::bail!(
                "{option}: {} output has no {what} columns; use --format csv or json",
                match format {
                    OutputFormat::Tum => "TUM",
                    OutputFormat::Euroc => "EuRoC",
                    _ => "MCAP (PoseStamped)",
                }
            );
        }
        if asked && matches!(format, OutputFormat::Glb | OutputFormat::Gltf) {
            anyhow::bail!(
                "{option}: glTF output animates poses only; use --format csv or json for derivatives"
            );
        }
        if asked && format == OutputFormat::Usda {
            anyhow::bail!(
                "{option}: USD output animates poses only; use --format csv or json for derivatives"
            );
        }
    }
    let animated = matches!(
        format,
        OutputFormat::Glb | OutputFormat::Gltf | OutputFormat::Usda
    );
    if out.camera.is_some() && !animated {
        anyhow::bail!(
            "--camera: {format} output has no camera; use --format glb, gltf or usda (or -o FILE.glb)"
        );
    }
    let camera = out
        .camera
        .map(|c| Camera::try_new(c, out.fov))
        .transpose()
        .map_err(|e| source.error(e))?;
    let to_stdout = out.output.as_deref().is_none_or(|p| p.as_os_str() == "-");
    refuse_binary_on_terminal(format, to_stdout && std::io::stdout().is_terminal())?;
    if !(out.duration > 0.0 && out.duration.is_finite()) {
        return Err(source.error(motion_core::MotionError::InvalidDuration {
            value: out.duration,
        }));
    }
    motion_core::check_resolution(out.resolution).map_err(|e| source.error(e))?;
    let request = TimesRequest {
        at: out.times.at.as_deref(),
        at_bag: out.times.at_bag.read_options(),
        rate: out.times.rate,
        clip: out.times.clip,
        max_gap: out.times.max_gap,
        data: data_times,
    };
    let times = sample_times(&request, time_span, source)?;
    let degree = design.motion.degree();
    if out.accelerations && degree <= 2 {
        note(&format!(
            "degree {degree}: accelerations jump at the knots (the motion is C^{} there); \
             a sample on a knot takes the right-hand limit",
            degree - 1
        ));
    }
    let export = Export {
        design,
        resolution: out.resolution,
        velocities: out.velocities,
        time_span,
        data_times: time_span.and(data_times),
        residuals,
        gltf: GltfOptions {
            duration: out.duration,
            up: out.up.axis(),
            camera,
        },
    };
    let sampling = Sampling {
        accelerations: out.accelerations,
        axes: out.frame,
        times: times.as_ref(),
        spacing: out.spacing,
    };
    write_to(out.output.as_deref(), source.path, |w| {
        write_motion_with(format, &export, &sampling, w).map_err(|e| source.error(e))
    })
}

/// Binary output is refused where it would land on a terminal (garbage on the screen, a
/// terminal left in a strange state): `to_terminal` is whether standard output is one
/// and is where the output goes.
fn refuse_binary_on_terminal(format: OutputFormat, to_terminal: bool) -> anyhow::Result<()> {
    if format.is_binary() && to_terminal {
        anyhow::bail!(
            "--format {format}: binary output is not written to a terminal; give -o FILE.{format}, \
             pipe it into a file, or use --format gltf for text"
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_output_is_refused_only_on_a_terminal() {
        let refused = refuse_binary_on_terminal(OutputFormat::Glb, true).unwrap_err();
        assert!(
            refused
                .to_string()
                .starts_with("--format glb: binary output is not written to a terminal")
        );
        assert!(refuse_binary_on_terminal(OutputFormat::Glb, false).is_ok());
        assert!(refuse_binary_on_terminal(OutputFormat::Mcap, true).is_err());
        for format in OutputFormat::ALL
            .into_iter()
            .filter(|f| !matches!(f, OutputFormat::Glb | OutputFormat::Mcap))
        {
            assert!(refuse_binary_on_terminal(format, true).is_ok(), "{format}");
        }
    }
}
