//! `motion-cli sample`: a saved motion evaluated again from its curve, without fitting.

use super::write;
use crate::cli::SampleArgs;
use crate::input::MotionInput;

pub fn run(args: &SampleArgs) -> anyhow::Result<()> {
    let input = MotionInput::read(&args.motion)?;
    let saved = &input.saved;
    write(
        args.output.format(),
        &saved.design,
        saved.residuals.as_ref(),
        saved.time_span,
        &input.source(),
        &args.output,
    )
}
