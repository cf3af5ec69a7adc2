//! `motion-cli bspline`: the poses as control points.

use motion_core::design::control_motion;

use super::{resolved, warn_flips, write};
use crate::cli::BsplineArgs;
use crate::input::Input;

pub fn run(args: &BsplineArgs) -> anyhow::Result<()> {
    let input = Input::read(&args.input)?;
    let count = input.trajectory.poses.len();
    let options = resolved(
        motion_args::resolve_control(&args.curve, &args.design, count),
        &input,
    )?;
    let design = control_motion(&input.trajectory.poses, &options).map_err(|e| input.error(e))?;
    warn_flips(&design, &input);
    write(
        args.output.format(),
        &design,
        None,
        None,
        None,
        &input.source(),
        &args.output,
    )
}
