//! The design options of rational-motion, declared once.
//!
//! `motion-cli` and `motion-viewer` take the same options, spelled the same, with the
//! same defaults: both flatten these [`clap::Args`] groups and turn them into
//! motion-core's option types by one resolve step ([`resolve_fit`],
//! [`resolve_control`]), in the spirit of ripgrep's low-level to high-level
//! arguments. The groups also (de)serialise, so the viewer persists exactly what the
//! command line sets.
//!
//! | group | options | used by |
//! |---|---|---|
//! | [`CurveArgs`] | `--degree`, `--method`, `--no-align`, `--radius`, `--knots` | every motion |
//! | [`FitDesignArgs`] | `--ctrl`, `--params`, `--free-ends`, `--smooth` | fits |
//! | [`ControlDesignArgs`] | `--weights` | the poses as control points |
//! | [`DesignArgs`] | all of the above | the viewer, which shows both jobs |
//! | [`UpArgs`] | `--up` | the viewer's view, the CLI's glTF output |
//! | [`InputFormatArgs`] | `--input-format` | reading a pose file |
//! | [`ToleranceArgs`] | `--tolerance` | fits that choose their control points (beside [`FitDesignArgs`]) |
//! | [`EvalArgs`] | `--metric`, `--relation`, `--delta`, `--align`, `--association`, `--time-offset`, .. | scoring an estimate against a ground truth |
//!
//! Every default is motion-core's ([`DEFAULT_DEGREE`](motion_core::design::DEFAULT_DEGREE),
//! [`Parametrization::default_for`], [`FitOptions::default`], ...); this crate only
//! decides which applies.
//!
//! An option that picks one of a core enum's values reads it with [`choice`]: the
//! possible values in `--help` and in clap's errors are the enum's own
//! [`Choice::ALL`], by [`Choice::name`], so no list of names is written twice.
//!
//! ```
//! use clap::Parser;
//! use motion_args::{CurveArgs, FitDesignArgs, ToleranceArgs, resolve_fit};
//!
//! #[derive(Parser)]
//! struct Cli {
//!     #[command(flatten)]
//!     curve: CurveArgs,
//!     #[command(flatten)]
//!     fit: FitDesignArgs,
//!     #[command(flatten)]
//!     tolerance: ToleranceArgs,
//! }
//!
//! let cli = Cli::parse_from(["fit", "--ctrl", "4", "--method", "polar"]);
//! let resolved = resolve_fit(&cli.curve, &cli.fit, 10, false).unwrap();
//! assert_eq!(resolved.options.degree, 3);
//! assert_eq!(resolved.options.control_points, Some(4));
//! assert_eq!(resolved.options.method, motion_core::Method::Polar);
//! assert!(resolved.notes.is_empty());
//! assert_eq!(cli.tolerance.tolerance, None);
//!
//! let cli = Cli::parse_from(["fit", "--tolerance", "0.01,0.5"]);
//! assert_eq!(cli.tolerance.tolerance.unwrap().rotation_deg, Some(0.5));
//! ```

mod eval;

pub use eval::{
    AlignKind, AssociationKind, DeltaUnitArg, EstimateReport, EvalArgs, EvalError, EvalInput,
    EvalOption, EvalProblem, EvalReport, Excluded, MetricKind, POSES_PER_CONTROL_POINT, Spelling,
    TimeOffset, TimeOffsetArg, approximating_control_points, describe_fit, evaluate,
    offset_alignment, repeated_times,
};

use std::ffi::OsStr;
use std::marker::PhantomData;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::error::ErrorKind;
use clap::{Arg, Args, Command};
use motion_core::arc::Spacing;
use motion_core::bspline::Ends;
use motion_core::design::{
    ControlOptions, FitOptions, KnotPlacement, Parametrization, Smoothing, Tolerance,
    default_degree, max_degree, parse_weights,
};
use motion_core::eval::Relation;
use motion_core::gaps::MaxGap;
use motion_core::{InputFormat, KnotProblem, Method, MotionError};
use motion_io::{Axes, CameraConvention, OutputFormat, UpAxis};
use serde::{Deserialize, Serialize};

/// A value an option chooses from a fixed list, named as on the command line.
///
/// Implemented for motion-core's enums from their own `ALL` and `name()`; [`choice`]
/// turns it into clap's value parser.
pub trait Choice: Copy + Send + Sync + 'static {
    /// Every value, in the order `--help` and clap's errors list them.
    const ALL: &'static [Self];

    /// The value's name on the command line.
    fn name(self) -> &'static str;
}

macro_rules! choice_from_core {
    ($($t:ty),* $(,)?) => {$(
        impl Choice for $t {
            const ALL: &'static [Self] = &<$t>::ALL;

            fn name(self) -> &'static str {
                <$t>::name(self)
            }
        }
    )*};
}

choice_from_core!(
    Method,
    Parametrization,
    InputFormat,
    OutputFormat,
    UpAxis,
    Axes,
    Relation,
    Spacing,
    CameraConvention
);

/// clap's value parser for a [`Choice`]: exactly the names of [`Choice::ALL`], listed
/// in that order as the possible values of `--help`, shell completions and the error
/// for any other value.
///
/// ```
/// use clap::Parser;
/// use motion_args::choice;
/// use motion_core::Method;
///
/// #[derive(Debug, Parser)]
/// struct Cli {
///     #[arg(long, value_parser = choice::<Method>())]
///     method: Method,
/// }
///
/// assert_eq!(Cli::parse_from(["cli", "--method", "polar"]).method, Method::Polar);
/// let e = Cli::try_parse_from(["cli", "--method", "euler"]).unwrap_err();
/// assert!(e.to_string().contains("[possible values: dq, polar]"));
/// ```
pub fn choice<T: Choice>() -> ChoiceParser<T> {
    ChoiceParser(PhantomData)
}

/// The value parser [`choice`] returns.
#[derive(Debug)]
pub struct ChoiceParser<T>(PhantomData<fn() -> T>);

impl<T> Clone for ChoiceParser<T> {
    fn clone(&self) -> Self {
        ChoiceParser(PhantomData)
    }
}

impl<T: Choice> ChoiceParser<T> {
    /// clap's own parser of the names, for its checks and messages.
    fn names() -> PossibleValuesParser {
        PossibleValuesParser::new(T::ALL.iter().map(|c| c.name()))
    }
}

impl<T: Choice> TypedValueParser for ChoiceParser<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &Command, arg: Option<&Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let name = Self::names().parse_ref(cmd, arg, value)?;
        T::ALL
            .iter()
            .copied()
            .find(|c| c.name() == name)
            // not reached: `names` accepts exactly these
            .ok_or_else(|| clap::Error::new(ErrorKind::InvalidValue).with_cmd(cmd))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            T::ALL.iter().map(|c| PossibleValue::new(c.name())),
        ))
    }
}

/// Options every motion shares: degree, image space, alignment, radius, knots.
#[derive(Debug, Clone, PartialEq, Default, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct CurveArgs {
    /// Degree of the B-spline [default: 3, or the highest the poses allow].
    #[arg(long, value_name = "N")]
    pub degree: Option<usize>,
    /// Image space: dual quaternions or their polar decomposition [default: dq].
    #[arg(long, value_name = "METHOD", value_parser = choice::<Method>())]
    pub method: Option<Method>,
    /// Keep the quaternions' signs as given (no hemisphere alignment).
    #[arg(long)]
    pub no_align: bool,
    /// Hyperspherical radius R > 0 [default: 24 L / pi, L the largest translation component].
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub radius: Option<f64>,
    /// Knots: uniform, average, or the whole clamped vector v0,v1,... (control points +
    /// degree + 1 values) [default: average for fits, uniform for the poses as control points].
    #[arg(long, value_name = "KNOTS", allow_hyphen_values = true)]
    pub knots: Option<KnotPlacement>,
    /// A closed loop: periodic knots, the motion returns to the first pose with every
    /// derivative below the degree continuous (3 poses or more; no --free-ends or given
    /// knots; --smooth penalises the whole loop; time parameters close the loop one median
    /// step after the last time).
    #[arg(long)]
    pub closed: bool,
}

/// Options of the fits: control-point count, data parameters, end treatment.
#[derive(Debug, Clone, PartialEq, Default, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct FitDesignArgs {
    /// Number of control points: the number of poses interpolates, fewer approximate
    /// [default: the number of poses].
    #[arg(long, value_name = "N")]
    pub ctrl: Option<usize>,
    /// Data parameters [default: chord, or time when the input has timestamps].
    #[arg(long, value_name = "KIND", value_parser = choice::<Parametrization>())]
    pub params: Option<Parametrization>,
    /// Let the ends of an approximation move too (default: pinned to the first and last pose).
    #[arg(long)]
    pub free_ends: bool,
    /// Smooth: penalised least squares with weight LAMBDA >= 0 on the integral of |C''|^2
    /// (0 is the plain fit), or `auto` for the LAMBDA that minimises generalized
    /// cross-validation. Any --ctrl up to the number of poses; degree 2 or more.
    #[arg(long, value_name = "LAMBDA|auto", allow_hyphen_values = true)]
    pub smooth: Option<Smoothing>,
}

/// Options of the motion with the poses as control points.
#[derive(Debug, Clone, PartialEq, Default, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct ControlDesignArgs {
    /// One weight per pose, w0,w1,... (positive; default all 1).
    #[arg(long, value_name = "W0,W1,..", value_parser = parse_weight_list, allow_hyphen_values = true)]
    pub weights: Option<Weights>,
}

/// Every design option: what the viewer takes, which shows fits and the control-point
/// motion side by side.
#[derive(Debug, Clone, PartialEq, Default, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct DesignArgs {
    /// Options every motion shares.
    #[command(flatten)]
    pub curve: CurveArgs,
    /// Options of the fits.
    #[command(flatten)]
    pub fit: FitDesignArgs,
    /// Options of the control-point motion.
    #[command(flatten)]
    pub control: ControlDesignArgs,
}

impl DesignArgs {
    /// The fit options in effect; see [`resolve_fit`].
    ///
    /// # Errors
    /// As [`resolve_fit`].
    pub fn resolve_fit(
        &self,
        count: usize,
        has_timestamps: bool,
    ) -> Result<Resolved<FitOptions>, MotionError> {
        resolve_fit(&self.curve, &self.fit, count, has_timestamps)
    }

    /// The control-point options in effect; see [`resolve_control`].
    ///
    /// # Errors
    /// As [`resolve_control`].
    pub fn resolve_control(&self, count: usize) -> Result<Resolved<ControlOptions>, MotionError> {
        resolve_control(&self.curve, &self.control, count)
    }
}

/// Which world axis points up in the poses, for the viewer's view and glTF output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct UpArgs {
    /// Which world axis points up in the poses: z, y, or -y (camera frames such as
    /// KITTI's) [default: z].
    #[arg(long, value_name = "z|y|-y", allow_hyphen_values = true, value_parser = choice::<UpAxis>())]
    pub up: Option<UpAxis>,
}

impl UpArgs {
    /// The axis given, else `+z`.
    pub fn axis(self) -> UpAxis {
        self.up.unwrap_or_default()
    }
}

/// The format of a pose file, when it is not to be detected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Args)]
pub struct InputFormatArgs {
    /// Read FILE in this format instead of detecting it.
    #[arg(long, value_name = "FORMAT", value_parser = choice::<InputFormat>())]
    pub input_format: Option<InputFormat>,
}

/// The residuals a fit must stay within, choosing its number of control points.
///
/// Flatten it beside [`FitDesignArgs`]: `--tolerance` conflicts with its `--ctrl`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Args)]
pub struct ToleranceArgs {
    /// Choose the fewest control points whose residuals stay within T length units and DEG
    /// degrees, and report the count chosen.
    #[arg(long, value_name = "T[,DEG]", value_parser = parse_tolerance, allow_hyphen_values = true, conflicts_with = "ctrl")]
    pub tolerance: Option<Tolerance>,
}

/// A list of weights (a newtype: clap reads a `Vec` as repeated values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Weights(pub Vec<f64>);

/// Options resolved against the poses they are for, with the notes to show the user
/// about choices made for them (such as a lower default degree).
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved<T> {
    /// The options for motion-core.
    pub options: T,
    /// Notes for the user, one sentence each, without a `note:` prefix.
    pub notes: Vec<String>,
}

impl CurveArgs {
    /// The degree for `count` poses: the one given, else
    /// [`default_degree`](motion_core::design::default_degree), with a note when that
    /// is below 3 because the poses are few. A given degree is not checked here: the
    /// job's error says what range to choose from.
    pub fn degree_for(&self, count: usize) -> (usize, Option<String>) {
        match self.degree {
            Some(d) => (d, None),
            None => {
                let d = default_degree(count);
                let note = (count >= 2 && d < motion_core::design::DEFAULT_DEGREE).then(|| {
                    format!(
                        "{count} poses allow degree {} at most; using degree {d} (choose with --degree)",
                        max_degree(count)
                    )
                });
                (d, note)
            }
        }
    }
}

/// The fit options for `count` poses (`has_timestamps`: whether they carry times).
///
/// Defaults: [`resolve`](CurveArgs::degree_for)d degree, interpolation, dual
/// quaternions, time parameters with timestamps and chord otherwise, average knots,
/// pinned ends, alignment on, the automatic radius, no smoothing.
///
/// # Errors
/// None today: every value is checked by the fit itself, which places its error at
/// the option. The `Result` leaves room for options checked against the poses.
pub fn resolve_fit(
    curve: &CurveArgs,
    fit: &FitDesignArgs,
    count: usize,
    has_timestamps: bool,
) -> Result<Resolved<FitOptions>, MotionError> {
    let (degree, note) = curve.degree_for(count);
    let defaults = FitOptions::default();
    if curve.closed && fit.free_ends {
        return Err(MotionError::ClosedFreeEnds);
    }
    Ok(Resolved {
        options: FitOptions {
            degree,
            control_points: fit.ctrl,
            method: curve.method.unwrap_or(defaults.method),
            params: fit
                .params
                .unwrap_or_else(|| Parametrization::default_for(has_timestamps)),
            knots: curve.knots.clone().unwrap_or(defaults.knots),
            ends: if fit.free_ends {
                Ends::Free
            } else {
                defaults.ends
            },
            align: !curve.no_align,
            radius: curve.radius,
            smoothing: fit.smooth,
            closed: curve.closed,
        },
        notes: note.into_iter().collect(),
    })
}

/// The control-point options for `count` poses.
///
/// # Errors
/// [`MotionError::Knots`] for `--knots average`, which needs data parameters that
/// only fits have.
pub fn resolve_control(
    curve: &CurveArgs,
    control: &ControlDesignArgs,
    count: usize,
) -> Result<Resolved<ControlOptions>, MotionError> {
    let (degree, note) = curve.degree_for(count);
    let defaults = ControlOptions::default();
    let knots = curve.knots.clone().unwrap_or(defaults.knots);
    if knots == KnotPlacement::Average {
        return Err(KnotProblem::AverageWithoutData.into());
    }
    Ok(Resolved {
        options: ControlOptions {
            degree,
            method: curve.method.unwrap_or(defaults.method),
            knots,
            weights: control.weights.as_ref().map(|w| w.0.clone()),
            align: !curve.no_align,
            radius: curve.radius,
            closed: curve.closed,
        },
        notes: note.into_iter().collect(),
    })
}

/// A `--max-gap` value: seconds, `inf` allowed; zero, negative and NaN refused.
///
/// # Errors
/// What is wrong and what to give, for clap to show.
pub fn parse_max_gap(s: &str) -> Result<MaxGap, String> {
    let value = s.trim().parse::<f64>().map_err(|_| {
        format!("`{s}` is not a number: give the largest gap in seconds, e.g. 0.5, or inf")
    })?;
    MaxGap::seconds(value).map_err(|e| e.to_string())
}

fn parse_weight_list(s: &str) -> Result<Weights, String> {
    parse_weights(s).map(Weights)
}

/// `T` or `T,DEG`, both numbers >= 0.
fn parse_tolerance(s: &str) -> Result<Tolerance, String> {
    let mut parts = s.split(',');
    let number = |v: Option<&str>, what: &str| -> Result<Option<f64>, String> {
        match v.map(str::trim) {
            None => Ok(None),
            Some(v) => match v.parse::<f64>() {
                Ok(x) if x.is_finite() && x >= 0.0 => Ok(Some(x)),
                _ => Err(format!(
                    "{what} `{v}` must be a number >= 0; give T or T,DEG, e.g. 0.01,0.5"
                )),
            },
        }
    };
    let translation = number(parts.next(), "length tolerance")?.unwrap_or(0.0);
    let rotation_deg = number(parts.next(), "angle tolerance")?;
    if parts.next().is_some() {
        return Err("give at most two numbers: T or T,DEG".into());
    }
    Ok(Tolerance {
        translation,
        rotation_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, Parser};

    #[derive(Debug, Parser)]
    struct Viewer {
        #[command(flatten)]
        design: DesignArgs,
    }

    fn parse(args: &[&str]) -> DesignArgs {
        Viewer::try_parse_from(std::iter::once("test").chain(args.iter().copied()))
            .unwrap()
            .design
    }

    #[test]
    fn options_are_consistent() {
        Viewer::command().debug_assert();
    }

    #[test]
    fn defaults_come_from_core() {
        let d = DesignArgs::default();
        let fit = d.resolve_fit(10, false).unwrap().options;
        assert_eq!(fit, FitOptions::default());
        let with_time = d.resolve_fit(10, true).unwrap().options;
        assert_eq!(with_time.params, Parametrization::Time);
        let control = d.resolve_control(10).unwrap().options;
        assert_eq!(control, ControlOptions::default());
    }

    #[test]
    fn every_option_reaches_the_options() {
        let d = parse(&[
            "--degree",
            "2",
            "--ctrl",
            "5",
            "--method",
            "polar",
            "--params",
            "centripetal",
            "--knots",
            "uniform",
            "--free-ends",
            "--no-align",
            "--radius",
            "12.5",
            "--weights",
            "1,2,3,4",
            "--smooth",
            "auto",
        ]);
        let fit = d.resolve_fit(8, true).unwrap().options;
        assert_eq!(
            fit,
            FitOptions {
                degree: 2,
                control_points: Some(5),
                method: Method::Polar,
                params: Parametrization::Centripetal,
                knots: KnotPlacement::Uniform,
                ends: Ends::Free,
                align: false,
                radius: Some(12.5),
                smoothing: Some(Smoothing::Auto),
                closed: false,
            }
        );
        assert_eq!(
            parse(&["--smooth", "1e-3"]).fit.smooth,
            Some(Smoothing::Fixed(1e-3))
        );
        let control = d.resolve_control(4).unwrap().options;
        assert_eq!(
            control,
            ControlOptions {
                degree: 2,
                method: Method::Polar,
                knots: KnotPlacement::Uniform,
                weights: Some(vec![1.0, 2.0, 3.0, 4.0]),
                align: false,
                radius: Some(12.5),
                closed: false,
            }
        );
    }

    #[test]
    fn closed_reaches_both_jobs() {
        let d = parse(&["--closed"]);
        let fit = d.resolve_fit(8, true).unwrap().options;
        assert!(fit.closed);
        assert_eq!(fit.params, Parametrization::Time);
        assert!(d.resolve_control(8).unwrap().options.closed);
        let given = parse(&["--closed", "--params", "uniform"]);
        assert_eq!(
            given.resolve_fit(8, true).unwrap().options.params,
            Parametrization::Uniform
        );
        let e = parse(&["--closed", "--free-ends"])
            .resolve_fit(8, false)
            .unwrap_err();
        assert!(matches!(e, MotionError::ClosedFreeEnds), "{e}");
    }

    #[test]
    fn few_poses_lower_the_default_degree_with_a_note() {
        let r = DesignArgs::default().resolve_fit(3, false).unwrap();
        assert_eq!(r.options.degree, 2);
        assert_eq!(
            r.notes,
            ["3 poses allow degree 2 at most; using degree 2 (choose with --degree)"]
        );
        // a given degree is the user's: no note, checked by the job
        let r = parse(&["--degree", "3"]).resolve_fit(3, false).unwrap();
        assert_eq!((r.options.degree, r.notes.len()), (3, 0));
    }

    #[test]
    fn knots_default_per_job_and_average_needs_data() {
        let d = parse(&["--knots", "average"]);
        assert_eq!(
            d.resolve_fit(5, false).unwrap().options.knots,
            KnotPlacement::Average
        );
        let e = d.resolve_control(5).unwrap_err();
        assert!(e.to_string().contains("only fit has"), "{e}");
        let d = parse(&["--knots", "0,0,0,0,1,1,1,1"]);
        let expected = KnotPlacement::Given(vec![0., 0., 0., 0., 1., 1., 1., 1.]);
        assert_eq!(d.resolve_fit(4, false).unwrap().options.knots, expected);
        assert_eq!(d.resolve_control(4).unwrap().options.knots, expected);
    }

    #[test]
    fn bad_values_are_reported_by_name() {
        let e = Viewer::try_parse_from(["test", "--method", "euler"]).unwrap_err();
        assert!(e.to_string().contains("dq, polar"), "{e}");
        let e = Viewer::try_parse_from(["test", "--weights", "1,a"]).unwrap_err();
        assert!(e.to_string().contains("w1"), "{e}");
        let e = Viewer::try_parse_from(["test", "--knots", "0,x"]).unwrap_err();
        assert!(e.to_string().contains("knot 1 is `x`"), "{e}");
        let e = Viewer::try_parse_from(["test", "--smooth", "lots"]).unwrap_err();
        assert!(e.to_string().contains("`lots` is not a number"), "{e}");
    }

    /// The possible values a [`choice`] option shows, and that each parses back and
    /// anything else is refused with that list.
    fn check_choice<T: Choice + PartialEq + std::fmt::Debug>(expected: &[&str]) {
        let cmd = || {
            Command::new("test").arg(
                Arg::new("x")
                    .long("x")
                    .allow_hyphen_values(true)
                    .value_parser(choice::<T>()),
            )
        };
        let cmd_once = cmd();
        let arg = cmd_once.get_arguments().next().unwrap();
        let shown: Vec<String> = arg
            .get_possible_values()
            .iter()
            .map(|p| p.get_name().to_owned())
            .collect();
        let all: Vec<&str> = T::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(shown, all);
        // as --help listed them when the lists were written by hand
        assert_eq!(all, expected);
        for &c in T::ALL {
            let m = cmd()
                .try_get_matches_from(["test", "--x", c.name()])
                .unwrap();
            assert_eq!(m.get_one::<T>("x"), Some(&c));
        }
        for bad in ["nope", "", "DQ"] {
            let e = cmd()
                .try_get_matches_from(["test", "--x", bad])
                .unwrap_err();
            assert_eq!(e.kind(), ErrorKind::InvalidValue, "{e}");
            let list = format!("[possible values: {}]", expected.join(", "));
            assert!(e.to_string().contains(&list), "{e}");
        }
    }

    #[test]
    fn choices_are_the_enums_own_names_in_order() {
        check_choice::<Method>(&["dq", "polar"]);
        check_choice::<Parametrization>(&["uniform", "chord", "centripetal", "time"]);
        check_choice::<InputFormat>(&[
            "seed", "tum", "euroc", "kitti", "json", "mcap", "rosbag2", "rosbag1",
        ]);
        check_choice::<OutputFormat>(&[
            "csv", "json", "tum", "euroc", "mcap", "glb", "gltf", "usda",
        ]);
        check_choice::<UpAxis>(&["z", "y", "-y"]);
        check_choice::<Axes>(&["world", "body"]);
        check_choice::<Spacing>(&["uniform", "arc"]);
        check_choice::<CameraConvention>(&["opencv", "opengl"]);
    }

    #[test]
    fn choices_suggest_a_near_name() {
        let e = Viewer::try_parse_from(["test", "--params", "cord"]).unwrap_err();
        assert!(e.to_string().contains("'chord'"), "{e}");
    }

    #[derive(Debug, Parser)]
    struct Fit {
        #[command(flatten)]
        fit: FitDesignArgs,
        #[command(flatten)]
        tolerance: ToleranceArgs,
        #[command(flatten)]
        input: InputFormatArgs,
    }

    #[test]
    fn fit_options_are_consistent() {
        Fit::command().debug_assert();
    }

    #[test]
    fn input_format_parses() {
        let f = Fit::try_parse_from(["test", "--input-format", "euroc"]).unwrap();
        assert_eq!(f.input.input_format, Some(InputFormat::Euroc));
        let f = Fit::try_parse_from(["test"]).unwrap();
        assert_eq!(f.input.input_format, None);
        let e = Fit::try_parse_from(["test", "--input-format", "csv"]).unwrap_err();
        assert!(
            e.to_string().contains(
                "[possible values: seed, tum, euroc, kitti, json, mcap, rosbag2, rosbag1]"
            ),
            "{e}"
        );
    }

    #[test]
    fn tolerance_parses() {
        assert_eq!(
            parse_tolerance("0.01,0.5"),
            Ok(Tolerance {
                translation: 0.01,
                rotation_deg: Some(0.5)
            })
        );
        assert_eq!(
            parse_tolerance("2"),
            Ok(Tolerance {
                translation: 2.0,
                rotation_deg: None
            })
        );
        assert_eq!(
            parse_tolerance(" 0 , 1e-1 "),
            Ok(Tolerance {
                translation: 0.0,
                rotation_deg: Some(0.1)
            })
        );
        let e = parse_tolerance("-1").unwrap_err();
        assert!(
            e.contains("length tolerance `-1` must be a number >= 0"),
            "{e}"
        );
        let e = parse_tolerance("1,nan").unwrap_err();
        assert!(e.contains("angle tolerance `nan`"), "{e}");
        assert!(parse_tolerance("1,2,3").is_err());
        assert!(parse_tolerance("").is_err());
    }

    #[test]
    fn tolerance_reaches_the_args_and_excludes_ctrl() {
        let f = Fit::try_parse_from(["test", "--tolerance", "-1"]).unwrap_err();
        assert!(f.to_string().contains("must be a number >= 0"), "{f}");
        let f = Fit::try_parse_from(["test", "--tolerance", "0.5"]).unwrap();
        assert_eq!(
            f.tolerance.tolerance,
            Some(Tolerance {
                translation: 0.5,
                rotation_deg: None
            })
        );
        let e = Fit::try_parse_from(["test", "--tolerance", "0.5", "--ctrl", "4"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ArgumentConflict, "{e}");
    }

    #[test]
    fn settings_round_trip_through_serde() {
        let d = parse(&[
            "--degree",
            "2",
            "--knots",
            "0,0,0,1,1,1",
            "--weights",
            "1,2",
            "--smooth",
            "0.5",
        ]);
        let json = serde_json::to_string(&d).unwrap();
        assert_eq!(serde_json::from_str::<DesignArgs>(&json).unwrap(), d);
        // persisted settings from before a field existed still load
        let old: DesignArgs = serde_json::from_str(r#"{"curve": {"degree": 4}}"#).unwrap();
        assert_eq!(old.curve.degree, Some(4));
    }
}
