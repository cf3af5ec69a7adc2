//! `motion-cli refine`: knots inserted into a saved motion, the same motion on more
//! control points (docs/math.md §12).

use motion_io::OutputFormat;

use super::write;
use crate::cli::RefineArgs;
use crate::input::{MotionInput, Source, note};

pub fn run(args: &RefineArgs) -> anyhow::Result<()> {
    let MotionInput { name, path, saved } = MotionInput::read(&args.motion)?;
    let source = Source {
        name: &name,
        path: path.as_deref(),
        trajectory: None,
    };
    let mut design = saved.design;
    let before = design.motion.curve().control_points().len();
    design.motion = design
        .motion
        .insert_knots(&args.insert.0)
        .map_err(|e| source.error(e))?;
    let after = design.motion.curve().control_points().len();
    let count = args.insert.0.len();
    note(&format!(
        "{count} knot{} inserted: {before} -> {after} control points, the same motion",
        if count == 1 { "" } else { "s" }
    ));
    // a refined motion is one to keep: JSON unless asked otherwise
    write(
        args.output.format_or(OutputFormat::Json),
        &design,
        saved.residuals.as_ref(),
        saved.time_span,
        saved.data_times.as_ref(),
        &source,
        &args.output,
    )
}
