//! One module per command.

mod bspline;
mod fit;
mod info;

use std::io::Write;

use motion_core::design::{Design, Residuals};
use motion_core::io::{Export, OutputFormat, TimeSpan, write_motion};

use crate::cli::{Cli, Command, OutputArgs};
use crate::input::{Input, note, warn};
use crate::output::write_to;

/// Runs the command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Fit(args) => fit::run(&args),
        Command::Bspline(args) => bspline::run(&args),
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

/// Samples the design and writes it where the output options say.
fn write(
    design: &Design,
    residuals: Option<&Residuals>,
    time_span: Option<TimeSpan>,
    input: &Input,
    out: &OutputArgs,
) -> anyhow::Result<()> {
    let format = out.format();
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
    motion_core::check_resolution(out.resolution).map_err(|e| input.error(e))?;
    let export = Export {
        design,
        resolution: out.resolution,
        velocities: out.velocities,
        time_span,
        residuals,
        gltf: Default::default(),
    };
    write_to(out.output.as_deref(), input.path(), |w| {
        write_motion(format, &export, w).map_err(|e| input.error(e))
    })
}
