//! One module per command.

mod bspline;
mod fit;
mod info;
mod refine;
mod sample;

use std::io::{IsTerminal, Write};

use motion_core::design::{Design, Residuals};
use motion_core::io::{Export, GltfOptions, OutputFormat, TimeSpan, write_motion};

use crate::cli::{Cli, Command, OutputArgs};
use crate::input::{Input, Source, note, warn};
use crate::output::write_to;

/// Runs the command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Fit(args) => fit::run(&args),
        Command::Bspline(args) => bspline::run(&args),
        Command::Sample(args) => sample::run(&args),
        Command::Refine(args) => refine::run(&args),
        Command::Info(args) => info::run(&args),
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

/// Shows the notes of resolving the options.
fn notes(notes: &[String]) {
    for n in notes {
        note(n);
    }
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

/// Samples the design and writes it in `format` where the output options say: the one
/// way every command writes a motion. `source` places errors and is never overwritten.
fn write(
    format: OutputFormat,
    design: &Design,
    residuals: Option<&Residuals>,
    time_span: Option<TimeSpan>,
    source: &Source,
    out: &OutputArgs,
) -> anyhow::Result<()> {
    if out.velocities && matches!(format, OutputFormat::Tum | OutputFormat::Euroc) {
        anyhow::bail!(
            "--velocities: {} output has no velocity columns; use --format csv or json",
            if format == OutputFormat::Tum {
                "TUM"
            } else {
                "EuRoC"
            }
        );
    }
    if out.velocities && matches!(format, OutputFormat::Glb | OutputFormat::Gltf) {
        anyhow::bail!(
            "--velocities: glTF output animates poses only; use --format csv or json for velocities"
        );
    }
    let to_stdout = out.output.as_deref().is_none_or(|p| p.as_os_str() == "-");
    refuse_binary_on_terminal(format, to_stdout && std::io::stdout().is_terminal())?;
    if !(out.duration > 0.0 && out.duration.is_finite()) {
        return Err(source.error(motion_core::MotionError::InvalidDuration {
            value: out.duration,
        }));
    }
    motion_core::check_resolution(out.resolution).map_err(|e| source.error(e))?;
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
    write_to(out.output.as_deref(), source.path, |w| {
        write_motion(format, &export, w).map_err(|e| source.error(e))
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
        for format in OutputFormat::ALL
            .into_iter()
            .filter(|f| *f != OutputFormat::Glb)
        {
            assert!(refuse_binary_on_terminal(format, true).is_ok(), "{format}");
        }
    }
}
