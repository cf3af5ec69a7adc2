//! The options of scoring an estimate against a ground truth (`motion-cli eval`),
//! declared once for the command line and, later, the viewer and Python.

use clap::{Args, ValueEnum};
use motion_core::design::Design;
use motion_core::eval::{
    AlignMethod, DEFAULT_T_MAX_DIFF, Delta, DeltaUnit, KittiOptions, Metric, PairOptions, Relation,
    ScoreOptions,
};
use motion_core::gaps::MaxGap;
use motion_core::nalgebra::Unit;
use motion_core::time::{Time, Timestamps};
use motion_core::{Method, MotionError};

use crate::{UpArgs, choice, parse_max_gap};

/// What to compute, how to pair and align, and the clock offset.
///
/// ```
/// use clap::Parser;
/// use motion_args::{AlignKind, EvalArgs};
/// use motion_core::eval::AlignMethod;
///
/// #[derive(Parser)]
/// struct Cli {
///     #[command(flatten)]
///     eval: EvalArgs,
/// }
///
/// let cli = Cli::parse_from(["eval", "--align", "sim3", "--metric", "rpe", "--delta", "2"]);
/// assert_eq!(cli.eval.align, AlignKind::Sim3);
/// let options = cli.eval.score_options().unwrap();
/// assert_eq!(options.align, AlignMethod::Sim3);
/// assert_eq!(options.metric.name(), "rpe");
/// ```
#[derive(Debug, Clone, PartialEq, Args)]
// not the struct's name: a command's own `EvalArgs` flattens this one
#[group(id = "eval_options")]
pub struct EvalArgs {
    /// What to compute: the absolute pose error, the relative pose error, or KITTI's drift.
    #[arg(long, value_name = "METRIC", value_enum, default_value_t = MetricKind::Ape)]
    pub metric: MetricKind,
    /// Which part of the error pose APE and RPE report.
    #[arg(long, value_name = "RELATION", value_parser = choice::<Relation>(), default_value = "trans")]
    pub relation: Relation,
    /// RPE: the distance between the two poses of a pair, in --delta-unit.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub delta: f64,
    /// RPE: the unit of --delta: frames, metres of path, degrees or radians of rotation.
    #[arg(long, value_name = "UNIT", value_enum, default_value_t = DeltaUnitArg::F)]
    pub delta_unit: DeltaUnitArg,
    /// RPE: a pair from every pose, instead of each pair starting where the last ended.
    #[arg(long)]
    pub all_pairs: bool,
    /// How to align each estimate to the ground truth before scoring it (posyaw: about
    /// --up's axis).
    #[arg(long, value_name = "ALIGN", value_enum, default_value_t = AlignKind::None)]
    pub align: AlignKind,
    /// The up axis of `posyaw`.
    #[command(flatten)]
    pub up: UpArgs,
    /// Align on the first N associated poses only (evo's --n_to_align).
    #[arg(long, value_name = "N")]
    pub align_first: Option<usize>,
    /// How estimate poses pair with ground-truth poses [default: spline when both files
    /// have times, else index].
    #[arg(long, value_name = "KIND", value_enum)]
    pub association: Option<AssociationKind>,
    /// Nearest association: the largest time difference of a pair, seconds.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_T_MAX_DIFF, allow_negative_numbers = true)]
    pub t_max_diff: f64,
    /// Spline association: the longest ground-truth step an estimate time may lie in
    /// (seconds; inf scores across every gap) [default: 10 median steps of the ground truth].
    #[arg(long, value_name = "S", value_parser = parse_max_gap, allow_negative_numbers = true)]
    pub max_gap: Option<MaxGap>,
    /// The estimate's clock offset d in seconds (its time s is the ground truth's s + d),
    /// or auto to estimate it, with its standard error [default: 0].
    #[arg(long, value_name = "S|auto", value_parser = parse_time_offset, allow_negative_numbers = true)]
    pub time_offset: Option<TimeOffsetArg>,
    /// --time-offset auto searches offsets from -S to S seconds.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub offset_range: f64,
}

impl EvalArgs {
    /// The metric, relation and alignment for motion-core's [`score`](motion_core::eval::score).
    ///
    /// # Errors
    /// [`MotionError::InvalidEvalParameter`] for `--align-first` without an alignment.
    pub fn score_options(&self) -> Result<ScoreOptions, MotionError> {
        let metric = match self.metric {
            MetricKind::Ape => Metric::Ape,
            MetricKind::Kitti => Metric::Kitti(KittiOptions::default()),
            MetricKind::Rpe => {
                let unit = match self.delta_unit {
                    DeltaUnitArg::F => DeltaUnit::Frames,
                    DeltaUnitArg::M => DeltaUnit::Meters,
                    DeltaUnitArg::Deg => DeltaUnit::Degrees,
                    DeltaUnitArg::Rad => DeltaUnit::Radians,
                };
                Metric::Rpe(PairOptions {
                    delta: Delta {
                        value: self.delta,
                        unit,
                    },
                    all_pairs: self.all_pairs,
                    ..PairOptions::frames(1)
                })
            }
        };
        let up = Unit::new_normalize(self.up.axis().up());
        let align = match self.align {
            AlignKind::None => AlignMethod::None,
            AlignKind::Origin => AlignMethod::Origin,
            AlignKind::Se3 => AlignMethod::Se3,
            AlignKind::Sim3 => AlignMethod::Sim3,
            AlignKind::Posyaw => AlignMethod::PosYaw { up },
        };
        if let (Some(n), AlignKind::None) = (self.align_first, self.align) {
            return Err(MotionError::InvalidEvalParameter {
                name: "the number of poses to align on",
                value: n as f64,
                expected: "there is no alignment to solve: give --align se3, sim3, posyaw or origin",
            });
        }
        Ok(ScoreOptions {
            metric,
            relation: self.relation,
            align,
            align_first: self.align_first,
        })
    }
}

/// `--metric`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MetricKind {
    /// Absolute pose error.
    Ape,
    /// Relative pose error.
    Rpe,
    /// KITTI odometry drift (segments of 100 to 800 m).
    Kitti,
}

/// `--delta-unit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DeltaUnitArg {
    /// Frames.
    F,
    /// Metres of path.
    M,
    /// Degrees of rotation.
    Deg,
    /// Radians of rotation.
    Rad,
}

/// `--align`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AlignKind {
    /// No alignment.
    None,
    /// The first poses made equal.
    Origin,
    /// Umeyama's rotation and translation.
    Se3,
    /// Umeyama's rotation, translation and scale.
    Sim3,
    /// A yaw about the up axis and a translation.
    Posyaw,
}

/// `--association`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AssociationKind {
    /// The ground truth's fit sampled at each estimate time.
    Spline,
    /// The nearest ground-truth time within --t-max-diff, as evo.
    Nearest,
    /// Pose j with pose j.
    Index,
}

impl AssociationKind {
    /// The name on command lines: `spline`, `nearest` or `index`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Spline => "spline",
            Self::Nearest => "nearest",
            Self::Index => "index",
        }
    }
}

/// Poses per control point of the ground truth's default fit when its times repeat
/// (interpolation needs distinct times).
pub const POSES_PER_CONTROL_POINT: usize = 4;

/// How many of the steps between consecutive `times` do not increase (repeats).
pub fn repeated_times(times: &Timestamps) -> usize {
    let stamps: Vec<Time> = times.iter().collect();
    stamps.windows(2).filter(|w| w[1] <= w[0]).count()
}

/// The control points of the ground truth's default fit of `poses` poses at `degree`
/// when its times repeat: one per [`POSES_PER_CONTROL_POINT`] poses, at least
/// `degree + 1`, at most `poses`.
pub fn approximating_control_points(poses: usize, degree: usize) -> usize {
    poses
        .div_ceil(POSES_PER_CONTROL_POINT)
        .max(degree + 1)
        .min(poses)
}

/// What the ground truth's fit of `poses` poses is, as eval reports it:
/// `dq, degree 3, 5240 control points (approximation), time parameters`.
pub fn describe_fit(design: &Design, method: Method, poses: usize) -> String {
    let ctrl = design.motion.curve().control_points().len();
    let kind = match (ctrl == poses, design.smoothing) {
        (_, Some(s)) => format!("smoothed, lambda {:e}", s.lambda),
        (true, None) => "interpolation".to_string(),
        (false, None) => "approximation".to_string(),
    };
    format!(
        "{}, degree {}, {ctrl} control points ({kind}), time parameters",
        method.name(),
        design.motion.degree()
    )
}

/// The alignment the time-offset search re-solves at each step: the one asked for,
/// SE(3) where that is none or the origin (which an offset cannot improve).
pub fn offset_alignment(align: AlignMethod) -> AlignMethod {
    match align {
        AlignMethod::Origin | AlignMethod::None => AlignMethod::Se3,
        other => other,
    }
}

/// `--time-offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeOffsetArg {
    /// A given offset, seconds.
    Seconds(f64),
    /// Estimated.
    Auto,
}

fn parse_time_offset(s: &str) -> Result<TimeOffsetArg, String> {
    if s.trim() == "auto" {
        return Ok(TimeOffsetArg::Auto);
    }
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .map(TimeOffsetArg::Seconds)
        .ok_or_else(|| {
            format!("`{s}` is neither a finite number of seconds nor auto: give e.g. 0.25 or auto")
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        eval: EvalArgs,
    }

    #[test]
    fn defaults_are_evos() {
        let cli = Cli::parse_from(["eval"]);
        let options = cli.eval.score_options().unwrap();
        assert_eq!(options.metric, Metric::Ape);
        assert_eq!(options.relation, Relation::Trans);
        assert_eq!(options.align, AlignMethod::None);
        assert_eq!(cli.eval.t_max_diff, 0.01);
        assert_eq!(cli.eval.association, None);
        assert_eq!(cli.eval.time_offset, None);
    }

    #[test]
    fn posyaw_turns_about_the_up_axis_and_align_first_needs_an_alignment() {
        let cli = Cli::parse_from(["eval", "--align", "posyaw", "--up", "-y"]);
        let AlignMethod::PosYaw { up } = cli.eval.score_options().unwrap().align else {
            panic!("posyaw")
        };
        assert_eq!(up.into_inner(), -motion_core::nalgebra::Vector3::y());
        let cli = Cli::parse_from(["eval", "--align-first", "5"]);
        assert!(cli.eval.score_options().is_err());
        let cli = Cli::parse_from(["eval", "--time-offset", "auto"]);
        assert_eq!(cli.eval.time_offset, Some(TimeOffsetArg::Auto));
        assert!(Cli::try_parse_from(["eval", "--time-offset", "soon"]).is_err());
    }
}
