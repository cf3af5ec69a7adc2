//! `motion-cli imu`: the readings of a synthetic IMU riding on the fitted motion.

use anyhow::anyhow;
use motion_core::MotionError;
use motion_core::design::{Parametrization, fit, fit_time_span};
use motion_core::imu::{ImuOptions, simulate};
use motion_core::nalgebra::Vector3;
use motion_io::{TimeUnit, write_imu};

use super::{TimesRequest, resolved, sample_times, warn_flips};
use crate::cli::ImuArgs;
use crate::input::Input;
use crate::output::write_to;

pub fn run(args: &ImuArgs) -> anyhow::Result<()> {
    let input = Input::read(&args.input)?;
    let t = &input.trajectory;
    let source = input.source();
    if t.time_span().is_none() {
        return Err(input.error(MotionError::MissingTimestamps));
    }
    let options = resolved(
        motion_args::resolve_fit(&args.curve, &args.design, t.poses.len(), true),
        &input,
    )?;
    if options.params != Parametrization::Time {
        return Err(anyhow!(
            "--params {}: {}",
            options.params,
            MotionError::NeedsTimeParameters { what: "the IMU" }
        ));
    }
    // a closed loop's span runs one median step past the last time
    let span = fit_time_span(&options, t.timestamps.as_ref())
        .ok_or_else(|| input.error(MotionError::ClosedTimeParameters))?;
    let design = fit(&t.poses, t.timestamps.as_ref(), &options).map_err(|e| input.error(e))?;
    warn_flips(&design, &input);
    let request = TimesRequest {
        at: args.at.as_deref(),
        rate: args.at.is_none().then_some(args.rate),
        clip: args.clip,
        max_gap: args.max_gap,
        data: t.timestamps.as_ref().filter(|_| !options.closed),
    };
    let times = sample_times(&request, Some(span), &source)?
        .ok_or_else(|| anyhow!("--rate: give a rate or --at FILE"))?;
    let imu = ImuOptions {
        gravity: Vector3::from(args.gravity),
        noise: args.noise,
        seed: args.seed,
    };
    let readings = simulate(&design.motion, times.parameters(), span.seconds(), &imu)
        .map_err(|e| input.error(e))?;
    let stamps = times
        .times_in(TimeUnit::Nanoseconds)
        .map_err(|e| input.error(e))?;
    let ns = stamps.nanoseconds().unwrap_or_default();
    write_to(args.output.as_deref(), source.path, |w| {
        write_imu(ns, &readings, w).map_err(|e| input.error(e))
    })
}
