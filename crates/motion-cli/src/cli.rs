//! The command line: every command, option and worked example.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use motion_args::{
    ControlDesignArgs, CurveArgs, FitDesignArgs, InputFormatArgs, ToleranceArgs, UpArgs, choice,
    parse_max_gap,
};
use motion_core::arc::Spacing;
use motion_core::gaps::MaxGap;
use motion_core::imu::ImuNoise;
use motion_core::{DEFAULT_RESOLUTION, InputFormat};
use motion_io::{Axes, CameraConvention, DEFAULT_DURATION, DEFAULT_FOV, OutputFormat, TfChain};

const EXAMPLES: &str = "\
Examples:
  motion-cli fit --degree 3 --ctrl 4 poses.txt        interpolate four poses, CSV to standard output
  motion-cli fit --ctrl 20 -o motion.json run.tum     approximate a trajectory with 20 control points
  motion-cli bspline --weights 1,3,1,1 poses.txt      the poses as weighted control points
  motion-cli info groundtruth.txt                     check a file before fitting
  motion-cli eval --align se3 gt.txt estimate.tum     score an estimate, as evo_ape --align";

const FIT_EXAMPLES: &str = "\
Examples:
  # interpolate the four bundled poses with a cubic dual-quaternion motion
  motion-cli fit --degree 3 --ctrl 4 assets/poses.txt

  # approximate a SLAM trajectory with 200 control points, polar method, as TUM for evo
  motion-cli fit --ctrl 200 --method polar --format tum -o smooth.tum groundtruth.txt

  # the fewest control points within 1 cm and 0.5 degrees, with the residual table
  motion-cli fit --tolerance 0.01,0.5 --report -o motion.json groundtruth.txt

  # smooth out noise, a control point per pose, the weight chosen by cross-validation
  motion-cli fit --smooth auto --report -o motion.json groundtruth.txt";

const BSPLINE_EXAMPLES: &str = "\
Examples:
  # the poses as control points of a quadratic motion, 50 steps
  motion-cli bspline --degree 2 --resolution 50 assets/poses.txt

  # pull the motion towards the second pose, with explicit knots
  motion-cli bspline --degree 2 --weights 1,4,1,1 --knots 0,0,0,0.3,1,1,1 assets/poses.txt";

const SAMPLE_EXAMPLES: &str = "\
Examples:
  # save a fit once, then sample it again at any resolution, without fitting
  motion-cli fit --ctrl 200 -o motion.json groundtruth.txt
  motion-cli sample --resolution 10000 --velocities motion.json

  # the saved motion as TUM, for evo
  motion-cli sample --format tum -o motion.tum motion.json";

const REFINE_EXAMPLES: &str = "\
Examples:
  # two more control points, the same motion: knots at u = 0.25 and 0.5
  motion-cli refine --insert 0.25,0.5 -o refined.json motion.json

  # a knot of multiplicity 2 at the middle, and the refined motion sampled as CSV
  motion-cli refine --insert 0.5,0.5 --format csv motion.json";

const IMU_EXAMPLES: &str = "\
Examples:
  # 200 Hz readings of a sensor on the ground truth, exact
  motion-cli imu --ctrl 2000 -o imu0.csv groundtruth.csv

  # with the noise of a typical MEMS IMU (Kalibr's imu.yaml), reproducible
  motion-cli imu --ctrl 2000 --noise 1.7e-4,2.0e-3,1.9e-5,3.0e-3 --seed 7 -o imu0.csv groundtruth.csv";

const EVAL_EXAMPLES: &str = "\
Examples:
  # the absolute trajectory error after a rigid alignment, as evo_ape -a
  motion-cli eval --align se3 groundtruth.txt estimate.tum

  # evo's own association (nearest time within 10 ms), the RPE over 1 m of path
  motion-cli eval --association nearest --metric rpe --delta 1 --delta-unit m gt.txt est.tum

  # the clock offset estimated, two estimates scored in one table, per-pose errors to a file
  motion-cli eval --align se3 --time-offset auto --errors errors.csv gt.txt orb.tum vins.tum

  # the errors over time and the trajectories from above, as a picture
  motion-cli eval --align se3 --plot eval.png gt.txt est.tum

  # ground truth and estimate from one bag: a topic of poses against a chain of /tf
  motion-cli eval --gt-topic /vicon/pose --tf odom:base_link --align se3 run.mcap run.mcap";

const INFO_EXAMPLES: &str = "\
Examples:
  motion-cli info assets/poses.txt
  motion-cli info --input-format kitti 00.txt
  motion-cli info run.mcap                      every topic: type, messages, which carry poses
  motion-cli info --topic /vrpn/pose run.mcap   that topic's trajectory
  motion-cli info --tf map:base_link run.mcap   the chain of /tf from map to base_link";

const CONVERT_EXAMPLES: &str = "\
Examples:
  # a bag's poses as TUM for evo, stamps exact to the nanosecond
  motion-cli convert --topic /vrpn/pose -o groundtruth.tum run.mcap

  # the robot's poses in the map frame, chained through /tf and /tf_static
  motion-cli convert --tf map:base_link -o base.tum run.mcap

  # a EuRoC ground truth as an MCAP bag of PoseStamped on /motion
  motion-cli convert -o groundtruth.mcap data.csv";

/// Design rational B-spline rigid-body motions from poses; write them as 4x4 matrices.
#[derive(Debug, Parser)]
#[command(name = "motion-cli", version, after_help = EXAMPLES, max_term_width = 100)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Interpolate the poses (--ctrl = number of poses, the default) or approximate them
    /// (fewer control points) with a rational B-spline motion.
    #[command(after_help = FIT_EXAMPLES)]
    Fit(FitArgs),
    /// The rational B-spline motion with the poses as its control points.
    #[command(after_help = BSPLINE_EXAMPLES)]
    Bspline(BsplineArgs),
    /// Evaluate a saved motion (the JSON of --format json) again, without fitting: the
    /// frames of the run that wrote it, or any other sampling.
    #[command(after_help = SAMPLE_EXAMPLES)]
    Sample(SampleArgs),
    /// Insert knots into a saved motion: one more control point each, the same motion
    /// (written as JSON unless --format or -o say otherwise).
    #[command(after_help = REFINE_EXAMPLES)]
    Refine(RefineArgs),
    /// Simulate an IMU riding on the fitted motion: gyroscope and accelerometer readings
    /// as EuRoC's imu0/data.csv.
    #[command(after_help = IMU_EXAMPLES)]
    Imu(ImuArgs),
    /// Score estimated trajectories against a ground truth: APE, RPE or KITTI drift
    /// after an alignment, as evo computes them.
    #[command(after_help = EVAL_EXAMPLES)]
    Eval(EvalArgs),
    /// Show what a pose file holds: format, pose count, radius, chord lengths; for a bag,
    /// every topic with its type and message count.
    #[command(after_help = INFO_EXAMPLES)]
    Info(InfoArgs),
    /// Write the poses of any input in another pose format, exactly and without fitting.
    #[command(after_help = CONVERT_EXAMPLES)]
    Convert(ConvertArgs),
    /// Print a shell completion script.
    #[command(
        after_help = "Example:\n  motion-cli completions bash > /etc/bash_completion.d/motion-cli"
    )]
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

/// Where the poses come from.
#[derive(Debug, Args)]
pub struct InputArgs {
    /// Pose file: seed, TUM, EuRoC, KITTI, JSON or an MCAP bag (detected); - reads
    /// standard input.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    #[command(flatten)]
    pub format: InputFormatArgs,
    /// Bags: read the poses of topic NAME (PoseStamped, PoseWithCovarianceStamped,
    /// TransformStamped, Odometry or Path) [default: the bag's only topic of poses].
    #[arg(long, value_name = "NAME")]
    pub topic: Option<String>,
    /// Bags: the poses of frame CHILD in frame PARENT, the transforms of /tf and
    /// /tf_static chained, at the stamps of the moving link nearest CHILD.
    #[arg(long, value_name = "PARENT:CHILD", conflicts_with = "topic")]
    pub tf: Option<TfChain>,
}

/// What to write, and where.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// Number of steps: frames are written at u = 0, 1/N, .., 1 (or at equal arc length,
    /// --spacing arc).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_RESOLUTION)]
    pub resolution: usize,
    /// Output format [default: from the -o file's extension, else csv]; glb and gltf write
    /// a glTF 2.0 animation (binary, or JSON with the buffer embedded), usda a USD stage.
    #[arg(long, value_name = "FORMAT", value_parser = choice::<OutputFormat>())]
    pub format: Option<OutputFormat>,
    /// Write to FILE (atomically: a temporary beside it, then a rename) instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Append velocities vx,vy,vz (body origin) and wx,wy,wz (angular), per unit u
    /// (per second with --params time).
    #[arg(long)]
    pub velocities: bool,
    /// glTF and USD: seconds from u = 0 to u = 1 when the parameters are not times (with time
    /// parameters the keys are at the poses' own seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_DURATION, allow_negative_numbers = true)]
    pub duration: f64,
    /// glTF and USD: which way is up in the poses (glTF is written in its y-up axes, USD
    /// declares the axis).
    #[command(flatten)]
    pub up: UpArgs,
    /// How frames are spaced: uniform in u, or arc at equal arc length of the body
    /// origin's path (equal rotation angle for a motion that only turns): glTF and USD
    /// keys then at constant speed.
    #[arg(long, value_name = "SPACING", default_value = "uniform", value_parser = choice::<Spacing>(), conflicts_with_all = ["at", "rate"])]
    pub spacing: Spacing,
    /// glTF and USD: animate a camera instead of the axes, looking along the body's +z
    /// with -y up (opencv: SLAM and TUM camera poses) or along -z with +y up (opengl).
    #[arg(long, value_name = "CONVENTION", value_parser = choice::<CameraConvention>())]
    pub camera: Option<CameraConvention>,
    /// The camera's vertical field of view in degrees, in (0, 180).
    #[arg(long, value_name = "DEG", default_value_t = DEFAULT_FOV, allow_negative_numbers = true, requires = "camera")]
    pub fov: f64,
    /// Append accelerations ax,ay,az (body origin) and alphax,alphay,alphaz (angular),
    /// after the velocities; per unit u squared (per second squared with --params time).
    #[arg(long)]
    pub accelerations: bool,
    /// The axes of velocities and accelerations: world, or body (R^T applied).
    #[arg(long, value_name = "AXES", default_value = "world", value_parser = choice::<Axes>())]
    pub frame: Axes,
    #[command(flatten)]
    pub times: TimesArgs,
}

/// Sampling at given times instead of the resolution's grid.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("sampled").args(["at", "rate"])))]
pub struct TimesArgs {
    /// Sample at the times of FILE (any timestamped pose file, or one time per line in
    /// the input's unit), in its order; needs time parameters.
    #[arg(long, value_name = "FILE", conflicts_with = "rate")]
    pub at: Option<PathBuf>,
    /// Sample at t0 + k/HZ while <= the last time; needs time parameters.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// Drop times outside the trajectory or in its gaps (with one warning each) instead
    /// of failing.
    #[arg(long, requires = "sampled")]
    pub clip: bool,
    /// The longest step between two data times that --at and --rate may sample in
    /// (seconds; inf samples across every gap) [default: 10 median steps of the data].
    #[arg(long, value_name = "S", value_parser = parse_max_gap, allow_negative_numbers = true, requires = "sampled")]
    pub max_gap: Option<MaxGap>,
}

impl OutputArgs {
    /// The format asked for, else the one the output file's extension names, else CSV.
    pub fn format(&self) -> OutputFormat {
        self.format_or(OutputFormat::Csv)
    }

    /// The format asked for, else the one the output file's extension names, else
    /// `default`.
    pub fn format_or(&self, default: OutputFormat) -> OutputFormat {
        self.format
            .or_else(|| self.output.as_deref().and_then(OutputFormat::from_path))
            .unwrap_or(default)
    }
}

/// `motion-cli fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub curve: CurveArgs,
    #[command(flatten)]
    pub design: FitDesignArgs,
    #[command(flatten)]
    pub tolerance: ToleranceArgs,
    /// Print the residual table to standard error.
    #[arg(long)]
    pub report: bool,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `motion-cli bspline`.
#[derive(Debug, Args)]
pub struct BsplineArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub curve: CurveArgs,
    #[command(flatten)]
    pub design: ControlDesignArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `motion-cli sample`.
#[derive(Debug, Args)]
pub struct SampleArgs {
    /// A saved motion, the JSON that --format json writes; - reads standard input.
    #[arg(value_name = "MOTION.json")]
    pub motion: PathBuf,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `motion-cli refine`.
#[derive(Debug, Args)]
pub struct RefineArgs {
    /// A saved motion, the JSON that --format json writes; - reads standard input.
    #[arg(value_name = "MOTION.json")]
    pub motion: PathBuf,
    /// Knots to insert, u1,u2,..: each strictly inside (0, 1); a value given twice is
    /// inserted twice (at most the degree times in all).
    #[arg(long, value_name = "U1,U2,..", required = true, value_parser = parse_knots, allow_hyphen_values = true)]
    pub insert: Knots,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `motion-cli imu`.
#[derive(Debug, Args)]
pub struct ImuArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub curve: CurveArgs,
    #[command(flatten)]
    pub design: FitDesignArgs,
    /// Sample at the times of FILE (any timestamped pose file, or one time per line in
    /// the input's unit) instead of at a rate.
    #[arg(long, value_name = "FILE", conflicts_with = "rate")]
    pub at: Option<PathBuf>,
    /// Samples per second, from the first time while <= the last.
    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        default_value_t = 200.0
    )]
    pub rate: f64,
    /// Drop times outside the trajectory or in its gaps (with one warning each) instead
    /// of failing.
    #[arg(long)]
    pub clip: bool,
    /// The longest step between two data times that the IMU may sample in (seconds;
    /// inf samples across every gap) [default: 10 median steps of the data].
    #[arg(long, value_name = "S", value_parser = parse_max_gap, allow_negative_numbers = true)]
    pub max_gap: Option<MaxGap>,
    /// Gravity in the world frame, m/s^2.
    #[arg(long, value_name = "GX,GY,GZ", allow_hyphen_values = true, value_parser = parse_gravity, default_value = "0,0,-9.81")]
    pub gravity: [f64; 3],
    /// Noise of Kalibr's imu.yaml: gyro and accelerometer noise densities, gyro and
    /// accelerometer bias random walks.
    #[arg(long, value_name = "SG,SA,SBG,SBA", value_parser = parse_noise)]
    pub noise: Option<ImuNoise>,
    /// Seed of the noise: one seed, one sequence of readings.
    #[arg(long, value_name = "N", default_value_t = 0, requires = "noise")]
    pub seed: u64,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// `motion-cli info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Hyperspherical radius for the chord lengths [default: the automatic one].
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub radius: Option<f64>,
}

/// `motion-cli eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The ground truth: any pose file (seed, TUM, EuRoC, KITTI, JSON) or an MCAP bag
    /// with one topic of poses.
    #[arg(value_name = "GROUNDTRUTH")]
    pub ground_truth: PathBuf,
    /// One or more estimates, each scored against the ground truth.
    #[arg(value_name = "ESTIMATE", required = true)]
    pub estimates: Vec<PathBuf>,
    #[command(flatten)]
    pub input: InputFormatArgs,
    /// Bags: the estimates' topic of poses [default: each bag's only topic of poses].
    #[arg(long, value_name = "NAME")]
    pub topic: Option<String>,
    /// Bags: the estimates as the chain of /tf and /tf_static from PARENT to CHILD.
    #[arg(long, value_name = "PARENT:CHILD", conflicts_with = "topic")]
    pub tf: Option<TfChain>,
    /// Bags: the ground truth's topic of poses [default: its only topic of poses].
    #[arg(long, value_name = "NAME")]
    pub gt_topic: Option<String>,
    /// Bags: the ground truth as the chain of /tf and /tf_static from PARENT to CHILD.
    #[arg(long, value_name = "PARENT:CHILD", conflicts_with = "gt_topic")]
    pub gt_tf: Option<TfChain>,
    /// The ground truth's fit for spline association and --time-offset auto.
    #[command(flatten)]
    pub curve: CurveArgs,
    #[command(flatten)]
    pub design: FitDesignArgs,
    #[command(flatten)]
    pub eval: motion_args::EvalArgs,
    /// The summary's format [default: from the -o file's extension, else text].
    #[arg(long, value_name = "FORMAT", value_enum)]
    pub format: Option<SummaryFormat>,
    /// Write the summary to FILE (atomically) instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write one CSV row per scored pose (RPE: per pair; KITTI: per segment) to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub errors: Option<PathBuf>,
    /// Draw the errors against time with their rmse, median and mean, and the trajectories
    /// from above coloured by error, into one 1200x800 PNG or SVG (by the extension).
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = crate::plot::parse_plot_file)]
    pub plot: Option<crate::plot::PlotFile>,
}

/// `--format` of eval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SummaryFormat {
    /// evo's summary.
    Text,
    /// One object per estimate (an array for several).
    Json,
}

/// `motion-cli convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Output format [default: from the -o file's extension: .tum, .csv (EuRoC), .json,
    /// .mcap; else tum].
    #[arg(long, value_name = "FORMAT", value_parser = choice::<InputFormat>())]
    pub format: Option<InputFormat>,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// MCAP output: the topic of the poses.
    #[arg(long, value_name = "NAME", default_value = motion_io::bag::DEFAULT_TOPIC)]
    pub output_topic: String,
    /// MCAP output: every message's header.frame_id.
    #[arg(long, value_name = "ID", default_value = motion_io::bag::DEFAULT_FRAME_ID)]
    pub frame_id: String,
}

/// Knot values to insert (a newtype: clap treats `Vec` as repeated values).
#[derive(Debug, Clone, PartialEq)]
pub struct Knots(pub Vec<f64>);

fn parse_knots(s: &str) -> Result<Knots, String> {
    s.split(',')
        .map(|v| {
            v.trim().parse::<f64>().map_err(|_| {
                format!(
                    "`{}` is not a number: give knots u1,u2,.. in (0, 1)",
                    v.trim()
                )
            })
        })
        .collect::<Result<_, _>>()
        .map(Knots)
}

/// `n` comma-separated finite numbers.
fn numbers<const N: usize>(s: &str, what: &str) -> Result<[f64; N], String> {
    let values: Vec<&str> = s.split(',').map(str::trim).collect();
    if values.len() != N {
        return Err(format!(
            "found {} value{}, expected {N}: give {what}",
            values.len(),
            if values.len() == 1 { "" } else { "s" }
        ));
    }
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(&values) {
        *o = v
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{v}` is not a finite number: give {what}"))?;
    }
    Ok(out)
}

fn parse_gravity(s: &str) -> Result<[f64; 3], String> {
    numbers::<3>(s, "gx,gy,gz in m/s^2, e.g. 0,0,-9.81")
}

fn parse_noise(s: &str) -> Result<ImuNoise, String> {
    let sigmas = numbers::<4>(
        s,
        "sigma_g,sigma_a,sigma_bg,sigma_ba, e.g. 1.7e-4,2e-3,1.9e-5,3e-3",
    )?;
    ImuNoise::try_new(sigmas).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn command_line_is_consistent() {
        Cli::command().debug_assert();
    }
}
