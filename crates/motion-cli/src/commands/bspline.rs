//! `motion-cli bspline`: the poses as control points.

use motion_core::design::{ControlOptions, KnotPlacement, control_motion};

use super::{degree, warn_flips, write};
use crate::cli::BsplineArgs;
use crate::input::Input;

pub fn run(args: &BsplineArgs) -> anyhow::Result<()> {
    let knots = match &args.knots {
        None | Some(KnotPlacement::Uniform) => None,
        Some(KnotPlacement::Given(k)) => Some(k.clone()),
        Some(KnotPlacement::Average) => {
            anyhow::bail!(
                "--knots: average knots need data parameters, which only fit has; give uniform or v0,v1,..."
            )
        }
    };
    let input = Input::read(&args.input)?;
    let options = ControlOptions {
        degree: degree(&args.curve, &input),
        method: args.curve.method,
        knots,
        weights: args.weights.as_ref().map(|w| w.0.clone()),
        align: !args.curve.no_align,
        radius: args.curve.radius,
    };
    let design = control_motion(&input.trajectory.poses, &options).map_err(|e| input.error(e))?;
    warn_flips(&design, &input);
    write(&design, None, None, &input, &args.output)
}
