//! One module per command.

mod bspline;
mod convert;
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
use motion_io::{
    Export, GltfOptions, OutputFormat, SampleTimes, Sampling, TimeSpan, read_times,
    write_motion_with,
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

/// The times to sample at: those of the `--at` file (`clip` drops the ones outside
/// the trajectory, with one warning), or `t0 + k / rate`; `None` without either.
/// Both need time parameters (`span`); the file is read in the span's unit.
fn sample_times(
    at: Option<&Path>,
    rate: Option<f64>,
    clip: bool,
    span: Option<TimeSpan>,
    source: &Source,
) -> anyhow::Result<Option<SampleTimes>> {
    let option = match (at, rate) {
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
    let times = match (at, rate) {
        (Some(path), _) => {
            let name = path.display().to_string();
            let file = File::open(path).with_context(|| format!("--at {name}: cannot read it"))?;
            let times =
                read_times(file, span.unit()).map_err(|e| anyhow!(locate(&e, &name, None)))?;
            let sampled =
                SampleTimes::at(&times, span, clip).map_err(|e| anyhow!("--at {name}: {e}"))?;
            if sampled.dropped() > 0 {
                warn(&format!(
                    "--clip: dropped {} of the {} times of {name}, outside the trajectory's times",
                    sampled.dropped(),
                    times.len()
                ));
            }
            sampled
        }
        (None, Some(hz)) => SampleTimes::rate(span, hz).map_err(|e| anyhow!("--rate: {e}"))?,
        (None, None) => return Ok(None),
    };
    Ok(Some(times))
}

/// Samples the design and writes it where the output options say.
fn write(
    format: OutputFormat,
    design: &Design,
    residuals: Option<&Residuals>,
    time_span: Option<TimeSpan>,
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
    }
    let to_stdout = out.output.as_deref().is_none_or(|p| p.as_os_str() == "-");
    refuse_binary_on_terminal(format, to_stdout && std::io::stdout().is_terminal())?;
    if !(out.duration > 0.0 && out.duration.is_finite()) {
        return Err(source.error(motion_core::MotionError::InvalidDuration {
            value: out.duration,
        }));
    }
    motion_core::check_resolution(out.resolution).map_err(|e| source.error(e))?;
    let times = sample_times(
        out.times.at.as_deref(),
        out.times.rate,
        out.times.clip,
        time_span,
        source,
    )?;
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
        residuals,
        gltf: GltfOptions {
            duration: out.duration,
            up: out.up.axis(),
        },
    };
    let sampling = Sampling {
        accelerations: out.accelerations,
        axes: out.frame,
        times: times.as_ref(),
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
