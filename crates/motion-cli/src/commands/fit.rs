//! `motion-cli fit`: interpolation or approximation.

use motion_core::bspline::AUTO_LOG10_RANGE;
use motion_core::design::{Residuals, Smoothing, SmoothingScore, fit, fit_time_span, fit_within};
use motion_io::OutputFormat;

use super::{resolved, warn_flips, write};
use crate::cli::FitArgs;
use crate::input::{Input, note, warn};
use crate::report;

pub fn run(args: &FitArgs) -> anyhow::Result<()> {
    let input = Input::read(&args.input)?;
    let t = &input.trajectory;
    let options = resolved(
        motion_args::resolve_fit(
            &args.curve,
            &args.design,
            t.poses.len(),
            t.timestamps.is_some(),
        ),
        &input,
    )?;
    let timestamps = t.timestamps.as_ref();
    let (design, residuals) = match args.tolerance.tolerance {
        Some(tolerance) => {
            let (design, residuals) = fit_within(&t.poses, timestamps, &options, tolerance)
                .map_err(|e| input.error(e))?;
            let ctrl = design.motion.curve().knots().loop_count();
            let within = residuals.within(tolerance);
            note(&format!(
                "{ctrl} control points{}: max residuals {:.6} and {:.4} degrees",
                if within {
                    " keep the residuals within the tolerance"
                } else {
                    " (interpolation) and still not within the tolerance"
                },
                residuals.max_translation(),
                residuals.max_rotation_deg()
            ));
            (design, Some(residuals))
        }
        None => {
            let design = fit(&t.poses, timestamps, &options).map_err(|e| input.error(e))?;
            if let (Some(smoothing), Some(score)) = (options.smoothing, design.smoothing) {
                note_smoothing(smoothing, &score);
            }
            // residuals cost an evaluation per pose: only for the table and JSON
            let needs_residuals = args.report || args.output.format() == OutputFormat::Json;
            let residuals: Option<Residuals> = match needs_residuals {
                true => design
                    .residuals(&t.poses)
                    .transpose()
                    .map_err(|e| input.error(e))?,
                false => None,
            };
            (design, residuals)
        }
    };
    warn_flips(&design, &input);
    if args.report
        && let Some(r) = &residuals
    {
        report::residuals(&design, r, &input);
    }
    let time_span = fit_time_span(&options, t.timestamps.as_ref());
    // a loop's span ends one step after its last time: its data times do not fill it
    let data_times = t.timestamps.as_ref().filter(|_| !options.closed);
    write(
        args.output.format(),
        &design,
        residuals.as_ref(),
        time_span,
        data_times,
        &input.source(),
        &args.output,
    )
}

/// The weight used and its score: `GCV = m' RSS / (m' - tr H)^2` (docs/math.md §11).
fn note_smoothing(smoothing: Smoothing, score: &SmoothingScore) {
    let gcv = match score.gcv {
        Some(gcv) => format!(
            "GCV {gcv:.6e}, tr H {:.2} of {} data terms",
            score.trace, score.data_terms
        ),
        None => "no GCV score: the fit interpolates".to_string(),
    };
    match smoothing {
        Smoothing::Auto => {
            note(&format!(
                "--smooth auto chose lambda {:.6e} ({gcv})",
                score.lambda
            ));
            // a choice at the edge of the search is where GCV was still falling
            let (lo, hi) = AUTO_LOG10_RANGE;
            let at = score.lambda.log10();
            if at - lo < 0.01 {
                warn(&format!(
                    "--smooth auto: GCV still falls at the smallest lambda searched (1e{lo}): \
                     the data asks for less smoothing; try --smooth with a smaller LAMBDA"
                ));
            } else if hi - at < 0.01 {
                warn(&format!(
                    "--smooth auto: GCV still falls at the largest lambda searched (1e{hi}): \
                     the data asks for more smoothing; try --smooth with a larger LAMBDA or fewer --ctrl"
                ));
            }
        }
        Smoothing::Fixed(_) => note(&format!("--smooth lambda {:e} ({gcv})", score.lambda)),
    }
}
