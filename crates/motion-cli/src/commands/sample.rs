//! `motion-cli sample`: a saved motion evaluated again from its curve, without fitting.

use super::write;
use crate::cli::SampleArgs;
use crate::input::{MotionInput, note};

pub fn run(args: &SampleArgs) -> anyhow::Result<()> {
    let input = MotionInput::read(&args.motion)?;
    let saved = &input.saved;
    let times = &args.output.times;
    let at_times = times.at.is_some() || times.rate.is_some();
    if at_times && saved.time_span.is_some() && saved.data_times.is_none() {
        note(&format!(
            "{}: the motion has no data times (written before they were saved): \
             times in gaps of its data are not checked; fit it again to check them",
            input.name
        ));
    }
    write(
        args.output.format(),
        &saved.design,
        saved.residuals.as_ref(),
        saved.time_span,
        saved.data_times.as_ref(),
        &input.source(),
        &args.output,
    )
}
