//! The options of scoring an estimate against a ground truth (`motion-cli eval`),
//! declared once for the command line and, later, the viewer and Python.

use clap::{Args, ValueEnum};
use motion_core::design::{Design, Parametrization, fit};
use motion_core::eval::{
    AlignMethod, DEFAULT_T_MAX_DIFF, Delta, DeltaUnit, KittiOptions, Metric, MotionTimes,
    OffsetOptions, PairOptions, Relation, Score, ScoreOptions, associate_index, associate_nearest,
    associate_spline, estimate_time_offset, score, shifted,
};
use motion_core::gaps::{Gaps, MaxGap};
use motion_core::nalgebra::Unit;
use motion_core::time::{Time, TimeSpan, Timestamps};
use motion_core::{Method, MotionError, Pose};
use motion_io::Trajectory;

use crate::{CurveArgs, FitDesignArgs, UpArgs, choice, parse_max_gap, resolve_fit};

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

/// How an evaluation's messages spell its options: `--align-first` and
/// `--association index` on the command line, `align_first` and
/// `association="index"` in Python.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spelling {
    /// `--t-max-diff`, `--association index`.
    Cli,
    /// `t_max_diff`, `association="index"`.
    Python,
}

impl Spelling {
    /// The option `name` (as the CLI spells it, without `--`).
    pub fn option(self, name: &str) -> String {
        match self {
            Self::Cli => format!("--{name}"),
            Self::Python => name.replace('-', "_"),
        }
    }

    /// The option `name` with the choice `value`.
    pub fn choice(self, name: &str, value: &str) -> String {
        match self {
            Self::Cli => format!("--{name} {value}"),
            Self::Python => format!("{}=\"{value}\"", name.replace('-', "_")),
        }
    }

    /// The option `name` with the number `value`.
    pub fn number(self, name: &str, value: f64) -> String {
        format!("{} {value}", self.option(name))
    }
}

/// The option an evaluation's error is placed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EvalOption {
    /// `--delta`.
    Delta,
    /// `--align-first`.
    AlignFirst,
    /// `--align ALIGN`.
    Align(&'static str),
    /// `--association KIND`.
    Association(AssociationKind),
    /// `--metric kitti`.
    Kitti,
}

impl EvalOption {
    fn spell(self, s: Spelling) -> String {
        match self {
            Self::Delta => s.option("delta"),
            Self::AlignFirst => s.option("align-first"),
            Self::Align(a) => s.choice("align", a),
            Self::Association(k) => s.choice("association", k.name()),
            Self::Kitti => s.choice("metric", "kitti"),
        }
    }
}

/// Why an evaluation failed. [`EvalError::message`] says it with the options spelled
/// for the command line or Python; `Display` is the command line's.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// The ground truth's fit options or poses: the front end places it (an option, or
    /// a line of the file `name`).
    #[error("{name}: {source}")]
    Fit {
        /// The ground truth's name.
        name: String,
        /// What the fit said (boxed: the error stays small on the happy path).
        source: Box<MotionError>,
    },
    /// Anything else, placed at an option where one decides it.
    #[error("{}", .0.message(Spelling::Cli))]
    Options(Box<EvalProblem>),
}

impl From<EvalProblem> for EvalError {
    fn from(p: EvalProblem) -> Self {
        Self::Options(Box::new(p))
    }
}

impl EvalError {
    /// The message with the options spelled as `spelling` spells them; for
    /// [`EvalError::Fit`] `name: error`.
    pub fn message(&self, spelling: Spelling) -> String {
        match self {
            Self::Fit { .. } => self.to_string(),
            Self::Options(p) => p.message(spelling),
        }
    }
}

/// The problems of [`EvalError::Options`].
#[derive(Debug)]
#[non_exhaustive]
pub enum EvalProblem {
    /// `--align-first` without an alignment.
    AlignFirst(MotionError),
    /// Time association asked for a file without times.
    Untimed {
        /// The association asked for.
        association: AssociationKind,
        /// The file without times.
        name: String,
        /// Its format's name.
        format: &'static str,
    },
    /// A time offset with index association.
    OffsetWithoutTimes,
    /// Spline association or `--time-offset auto` with an untimed ground truth.
    GroundTruthUntimed(String),
    /// `--params` other than time for the ground truth's fit.
    Params(&'static str),
    /// `--closed` for the ground truth's fit.
    Closed,
    /// A ground truth without a time span.
    NoTimeSpan(String),
    /// `--offset-range` not a positive finite number.
    OffsetRange(f64),
    /// The offset search kept too few poses inside the ground truth's times.
    OffsetTooFewPoses {
        /// `--offset-range`.
        range: f64,
        /// The estimate.
        estimate: String,
        /// What the search said.
        source: MotionError,
    },
    /// The offset search failed otherwise.
    OffsetSearch {
        /// The estimate.
        estimate: String,
        /// What the search said.
        source: MotionError,
    },
    /// `--time-offset auto` on an untimed estimate.
    OffsetNeedsTimes(String),
    /// `--t-max-diff` not a positive number.
    TMaxDiff(MotionError),
    /// Association, alignment or metric failed, placed at the option that decides it.
    Score {
        /// The option, where one decides it.
        option: Option<EvalOption>,
        /// The estimate.
        estimate: String,
        /// What motion-core said.
        source: MotionError,
    },
}

impl EvalProblem {
    /// The message with the options spelled as `s` spells them.
    pub fn message(&self, s: Spelling) -> String {
        match self {
            Self::AlignFirst(e) => format!("{}: {e}", s.option("align-first")),
            Self::Untimed {
                association,
                name,
                format,
            } => format!(
                "{}: {name} has no timestamps ({format} format); pair pose j with pose j by {}",
                s.choice("association", association.name()),
                s.choice("association", "index"),
            ),
            Self::OffsetWithoutTimes => format!(
                "{}: index association pairs poses by position, so there are no times to offset; give {}",
                s.option("time-offset"),
                match s {
                    Spelling::Cli => "--association spline or nearest",
                    Spelling::Python => "association=\"spline\" or \"nearest\"",
                }
            ),
            Self::GroundTruthUntimed(name) => format!(
                "{name}: the ground truth has no timestamps, which spline association and {} need",
                s.choice("time-offset", "auto")
            ),
            Self::Params(p) => format!(
                "{}: the ground truth's fit is sampled at the estimate's times, which needs {}",
                s.choice("params", p),
                s.choice("params", "time")
            ),
            Self::Closed => format!(
                "{}: the ground truth is scored over its own time span, which a closed loop runs past; drop {}",
                s.option("closed"),
                s.option("closed")
            ),
            Self::NoTimeSpan(name) => format!("{name}: the ground truth has no time span"),
            Self::OffsetRange(r) => format!(
                "{}: give a positive finite number of seconds, e.g. 1",
                s.number("offset-range", *r)
            ),
            Self::OffsetTooFewPoses {
                range,
                estimate,
                source,
            } => format!(
                "{}: {estimate}: {source}; a smaller range keeps more of the estimate inside the ground truth's times",
                s.number("offset-range", *range)
            ),
            Self::OffsetSearch { estimate, source } => {
                format!("{}: {estimate}: {source}", s.choice("time-offset", "auto"))
            }
            Self::OffsetNeedsTimes(estimate) => format!(
                "{}: {estimate} and the ground truth need timestamps",
                s.choice("time-offset", "auto")
            ),
            Self::TMaxDiff(e) => format!("{}: {e}", s.option("t-max-diff")),
            Self::Score {
                option: Some(o),
                estimate,
                source,
            } => format!("{}: {estimate}: {source}", o.spell(s)),
            Self::Score {
                option: None,
                estimate,
                source,
            } => format!("{estimate}: {source}"),
        }
    }
}

/// One file's poses and the name messages give it.
#[derive(Debug, Clone, Copy)]
pub struct EvalInput<'a> {
    /// The name in messages: the path, or `gt` / `est` in Python.
    pub name: &'a str,
    /// The poses.
    pub trajectory: &'a Trajectory,
}

/// What was excluded from one estimate, and why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Excluded {
    /// Outside the ground truth's times (spline).
    pub outside: usize,
    /// Inside gaps of the ground truth (spline).
    pub in_gaps: usize,
    /// In how many different gaps those lie.
    pub gaps_hit: usize,
    /// Without a ground-truth time within `--t-max-diff` (nearest).
    pub unmatched: usize,
}

/// The clock offset an estimate was scored at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeOffset {
    /// Seconds added to the estimate's times.
    pub seconds: f64,
    /// Its standard error when it was estimated (`--time-offset auto`).
    pub std: Option<f64>,
}

/// One estimate, scored.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateReport {
    /// Its name in messages.
    pub name: String,
    /// How many poses it has.
    pub poses: usize,
    /// How its poses were paired with the ground truth's.
    pub association: AssociationKind,
    /// What was not scored.
    pub excluded: Excluded,
    /// The estimate's index of each associated pose.
    pub indices: Vec<usize>,
    /// The ground truth's pose associated with each of those.
    pub ground_truth: Vec<Pose>,
    /// The estimate's timestamps, as read (`None` for an untimed file).
    pub times: Option<Timestamps>,
    /// The offset it was scored at.
    pub offset: TimeOffset,
    /// Alignment, aligned poses and the metric's numbers.
    pub score: Score,
}

impl EstimateReport {
    /// Whether the ground truth's fit scored it (spline association) or found its
    /// time offset.
    pub fn fitted(&self) -> bool {
        self.association == AssociationKind::Spline || self.offset.std.is_some()
    }
}

/// Every estimate scored against one ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalReport {
    /// The metric, relation and alignment used.
    pub options: ScoreOptions,
    /// The ground truth's fit as the output describes it (`dq, degree 3, 250 control
    /// points (interpolation), time parameters`), when there is one.
    pub fit: Option<String>,
    /// One report per estimate, in the order given.
    pub estimates: Vec<EstimateReport>,
}

/// The ground truth's fit, the span of its time parameters, and its gaps.
struct GroundTruthFit {
    design: Design,
    span: TimeSpan,
    gaps: Gaps,
    description: String,
}

/// Scores each of `estimates` against `ground_truth` as `motion-cli eval` and Python's
/// `evaluate` do (docs/math.md §14): association (asked for, else spline when both have
/// times, else index), the ground truth's fit where spline association or
/// `--time-offset auto` needs it, the offset, alignment, metric and statistics. What the
/// fit's options chose goes to `note`, one sentence each, as it is decided, the options
/// named as `spelling` spells them.
///
/// # Errors
/// [`EvalError`], placed at the option or file that decides it.
pub fn evaluate(
    eval: &EvalArgs,
    curve: &CurveArgs,
    design: &FitDesignArgs,
    ground_truth: EvalInput<'_>,
    estimates: &[EvalInput<'_>],
    spelling: Spelling,
    note: &mut dyn FnMut(String),
) -> Result<EvalReport, EvalError> {
    let options = eval.score_options().map_err(EvalProblem::AlignFirst)?;
    let kinds: Vec<AssociationKind> = estimates
        .iter()
        .map(|e| association_kind(eval, ground_truth, *e))
        .collect::<Result<_, _>>()?;
    let needs_fit =
        kinds.contains(&AssociationKind::Spline) || eval.time_offset == Some(TimeOffsetArg::Auto);
    let gt_fit = match needs_fit {
        true => Some(ground_truth_fit(
            eval,
            curve,
            design,
            ground_truth,
            spelling,
            note,
        )?),
        false => None,
    };
    let reports = estimates
        .iter()
        .zip(&kinds)
        .map(|(e, &kind)| evaluate_one(eval, &options, ground_truth, gt_fit.as_ref(), *e, kind))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(EvalReport {
        options,
        fit: gt_fit.map(|f| f.description),
        estimates: reports,
    })
}

/// The association asked for, else spline when both files have times, else index.
fn association_kind(
    eval: &EvalArgs,
    ground_truth: EvalInput<'_>,
    estimate: EvalInput<'_>,
) -> Result<AssociationKind, EvalError> {
    let timed = |i: EvalInput<'_>| i.trajectory.timestamps.is_some();
    let kind = match eval.association {
        Some(kind) => kind,
        None if timed(ground_truth) && timed(estimate) => AssociationKind::Spline,
        None => AssociationKind::Index,
    };
    if kind != AssociationKind::Index {
        for input in [ground_truth, estimate] {
            if !timed(input) {
                return Err(EvalProblem::Untimed {
                    association: kind,
                    name: input.name.to_string(),
                    format: input.trajectory.format.name(),
                }
                .into());
            }
        }
    } else if eval.time_offset.is_some() {
        return Err(EvalProblem::OffsetWithoutTimes.into());
    }
    Ok(kind)
}

/// Fits the ground truth with the design options of `fit`, time parameters required.
/// By default it interpolates; where times repeat (interpolation needs distinct ones)
/// it approximates with one control point per [`POSES_PER_CONTROL_POINT`] poses.
fn ground_truth_fit(
    eval: &EvalArgs,
    curve: &CurveArgs,
    design: &FitDesignArgs,
    input: EvalInput<'_>,
    spelling: Spelling,
    note: &mut dyn FnMut(String),
) -> Result<GroundTruthFit, EvalError> {
    let t = input.trajectory;
    let problem = |p: EvalProblem| EvalError::from(p);
    let Some(times) = t.timestamps.as_ref() else {
        return Err(problem(EvalProblem::GroundTruthUntimed(
            input.name.to_string(),
        )));
    };
    let fit_error = |source| EvalError::Fit {
        name: input.name.to_string(),
        source: Box::new(source),
    };
    let n = t.poses.len();
    let resolved = resolve_fit(curve, design, n, true).map_err(fit_error)?;
    resolved.notes.into_iter().for_each(&mut *note);
    let mut options = resolved.options;
    if options.params != Parametrization::Time {
        return Err(problem(EvalProblem::Params(options.params.name())));
    }
    if options.closed {
        return Err(problem(EvalProblem::Closed));
    }
    let repeated = repeated_times(times);
    if repeated > 0 && design.ctrl.is_none() && options.smoothing.is_none() {
        let ctrl = approximating_control_points(n, options.degree);
        options.control_points = Some(ctrl);
        note(format!(
            "{}: {repeated} timestamp{} repeat{}, which interpolation cannot fit: the ground truth is approximated with {ctrl} control points (choose with {} or {})",
            input.name,
            if repeated == 1 { "" } else { "s" },
            if repeated == 1 { "s" } else { "" },
            spelling.option("ctrl"),
            spelling.option("smooth"),
        ));
    }
    let fitted = fit(&t.poses, Some(times), &options).map_err(fit_error)?;
    let description = describe_fit(&fitted, options.method, n);
    let span = times
        .span()
        .ok_or_else(|| problem(EvalProblem::NoTimeSpan(input.name.to_string())))?;
    let gaps = Gaps::of(times, eval.max_gap.unwrap_or_default());
    Ok(GroundTruthFit {
        design: fitted,
        span,
        gaps,
        description,
    })
}

/// Offset, association and score of one estimate.
fn evaluate_one(
    eval: &EvalArgs,
    options: &ScoreOptions,
    ground_truth: EvalInput<'_>,
    gt_fit: Option<&GroundTruthFit>,
    estimate: EvalInput<'_>,
    kind: AssociationKind,
) -> Result<EstimateReport, EvalError> {
    let est = estimate.trajectory;
    let gt = ground_truth.trajectory;
    let name = estimate.name;
    let place = |e| place(e, name, options);
    let offset = match (eval.time_offset, gt_fit, est.timestamps.as_ref()) {
        (None, ..) => TimeOffset {
            seconds: 0.0,
            std: None,
        },
        (Some(TimeOffsetArg::Seconds(d)), ..) => TimeOffset {
            seconds: d,
            std: None,
        },
        (Some(TimeOffsetArg::Auto), Some(f), Some(times)) => {
            let r = eval.offset_range;
            if !(r > 0.0 && r.is_finite()) {
                return Err(EvalProblem::OffsetRange(r).into());
            }
            let motion_times = MotionTimes {
                start: f.span.first.as_seconds(),
                span: f.span.seconds(),
            };
            let found = estimate_time_offset(
                &f.design.motion,
                &motion_times,
                &times.to_seconds(),
                &est.poses,
                &OffsetOptions {
                    range: (-r, r),
                    align: offset_alignment(options.align),
                    ..OffsetOptions::default()
                },
            )
            .map_err(|source| match source {
                MotionError::TooFewPoses { .. } => EvalProblem::OffsetTooFewPoses {
                    range: r,
                    estimate: name.to_string(),
                    source,
                },
                source => EvalProblem::OffsetSearch {
                    estimate: name.to_string(),
                    source,
                },
            })?;
            TimeOffset {
                seconds: found.offset,
                std: Some(found.std_error),
            }
        }
        (Some(TimeOffsetArg::Auto), ..) => {
            return Err(EvalProblem::OffsetNeedsTimes(name.to_string()).into());
        }
    };
    let mut excluded = Excluded::default();
    let times = (gt_fit, &gt.timestamps, &est.timestamps);
    let (gt_poses, indices): (Vec<Pose>, Vec<usize>) = match (kind, times) {
        (AssociationKind::Spline, (Some(f), _, Some(times))) => {
            let at: Vec<Time> = times.iter().map(|t| shifted(t, offset.seconds)).collect();
            let a = associate_spline(&f.design.motion, &f.span, &f.gaps, &at).map_err(place)?;
            excluded.outside = a.outside;
            excluded.in_gaps = a.in_gaps;
            excluded.gaps_hit = a.gaps_hit;
            (a.ground_truth, a.scored)
        }
        (AssociationKind::Nearest, (_, Some(gt_times), Some(est_times))) => {
            let est_seconds: Vec<f64> = est_times
                .to_seconds()
                .into_iter()
                .map(|s| s + offset.seconds)
                .collect();
            let pairs = associate_nearest(&gt_times.to_seconds(), &est_seconds, eval.t_max_diff)
                .map_err(|e| match e {
                    MotionError::InvalidEvalParameter { .. } => EvalProblem::TMaxDiff(e).into(),
                    e => place(e),
                })?;
            // a longer estimate's poses can pair twice: count each once
            let mut used: Vec<usize> = pairs.iter().map(|p| p.1).collect();
            used.sort_unstable();
            used.dedup();
            excluded.unmatched = est.poses.len() - used.len();
            pairs.iter().map(|&(g, e)| (gt.poses[g], e)).unzip()
        }
        (AssociationKind::Index, ..) => {
            let pairs = associate_index(gt.poses.len(), est.poses.len()).map_err(place)?;
            pairs.iter().map(|&(g, e)| (gt.poses[g], e)).unzip()
        }
        // association_kind checked the times, and a spline association has a fit
        (kind, ..) => {
            return Err(EvalProblem::Untimed {
                association: kind,
                name: name.to_string(),
                format: est.format.name(),
            }
            .into());
        }
    };
    let est_poses: Vec<Pose> = indices.iter().map(|&j| est.poses[j]).collect();
    let score = score(&gt_poses, &est_poses, options).map_err(place)?;
    Ok(EstimateReport {
        name: name.to_string(),
        poses: est.poses.len(),
        association: kind,
        excluded,
        indices,
        ground_truth: gt_poses,
        times: est.timestamps.clone(),
        offset,
        score,
    })
}

/// An evaluation's error placed at the option that decides it.
fn place(source: MotionError, estimate: &str, options: &ScoreOptions) -> EvalError {
    let option = match &source {
        MotionError::NoPosePairs { .. } => Some(EvalOption::Delta),
        MotionError::InvalidEvalParameter { name, .. } if name.contains("RPE") => {
            Some(EvalOption::Delta)
        }
        MotionError::InvalidEvalParameter { name, .. } if name.contains("align") => {
            Some(EvalOption::AlignFirst)
        }
        MotionError::DegenerateAlignment { .. } | MotionError::TooFewPoses { .. } => {
            Some(EvalOption::Align(options.align.name()))
        }
        MotionError::PoseCountMismatch { what, .. } if what.contains("association") => {
            Some(EvalOption::Association(AssociationKind::Index))
        }
        MotionError::NoAssociation { .. } => {
            Some(EvalOption::Association(AssociationKind::Nearest))
        }
        MotionError::NoScoredTimes { .. } => Some(EvalOption::Association(AssociationKind::Spline)),
        MotionError::NoKittiSegment { .. } => Some(EvalOption::Kitti),
        _ => None,
    };
    EvalProblem::Score {
        option,
        estimate: estimate.to_string(),
        source,
    }
    .into()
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
    use motion_core::eval::Scores;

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

    #[test]
    fn errors_spell_the_options_for_the_command_line_and_python() {
        let p = EvalError::from(EvalProblem::OffsetRange(-2.0));
        assert_eq!(
            p.to_string(),
            "--offset-range -2: give a positive finite number of seconds, e.g. 1"
        );
        assert!(p.message(Spelling::Python).starts_with("offset_range -2: "));
        let untimed = EvalError::from(EvalProblem::Untimed {
            association: AssociationKind::Nearest,
            name: "est".into(),
            format: "kitti",
        });
        assert_eq!(
            untimed.message(Spelling::Python),
            "association=\"nearest\": est has no timestamps (kitti format); pair pose j with pose j by association=\"index\""
        );
    }

    #[test]
    fn evaluate_scores_every_estimate_and_places_a_bad_option() {
        use motion_core::nalgebra::{UnitQuaternion, Vector3};
        let poses = |dx: f64| -> Vec<Pose> {
            (0..8)
                .map(|k| {
                    let k = f64::from(k);
                    Pose::new(UnitQuaternion::identity(), Vector3::new(k + dx, k * k, 0.0))
                })
                .collect()
        };
        let gt = Trajectory::from_poses(poses(0.0), None);
        let est = Trajectory::from_poses(poses(0.25), None);
        let input = |name, trajectory| EvalInput { name, trajectory };
        let cli = Cli::parse_from(["eval"]);
        let (curve, design) = (CurveArgs::default(), FitDesignArgs::default());
        let mut notes = Vec::new();
        let report = evaluate(
            &cli.eval,
            &curve,
            &design,
            input("gt", &gt),
            &[input("a", &est), input("b", &gt)],
            Spelling::Cli,
            &mut |n| notes.push(n),
        )
        .unwrap();
        assert_eq!(report.fit, None, "index association fits nothing");
        let rmse: Vec<f64> = report
            .estimates
            .iter()
            .map(|r| match &r.score.scores {
                Scores::Errors { stats, .. } => stats.rmse,
                Scores::Kitti(_) => f64::NAN,
            })
            .collect();
        assert!((rmse[0] - 0.25).abs() < 1e-12 && rmse[1] == 0.0, "{rmse:?}");
        assert_eq!(report.estimates[0].association, AssociationKind::Index);
        assert_eq!(report.estimates[0].indices, (0..8).collect::<Vec<_>>());
        let cli = Cli::parse_from(["eval", "--time-offset", "0.5"]);
        let e = evaluate(
            &cli.eval,
            &curve,
            &design,
            input("gt", &gt),
            &[input("a", &est)],
            Spelling::Python,
            &mut |n| notes.push(n),
        )
        .unwrap_err();
        assert!(
            e.message(Spelling::Python)
                .starts_with("time_offset: index association"),
            "{e}"
        );
        assert!(notes.is_empty(), "{notes:?}");
    }
}
