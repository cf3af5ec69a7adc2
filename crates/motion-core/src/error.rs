//! The one error type of the library.
//!
//! Every message says what is wrong and what to change. Indices of poses,
//! control points, knots and weights are 0-based, as in docs/math.md
//! (`X_0..X_m`, `P_0..P_n`, `w0,w1,..`); file positions are 1-based lines and
//! columns.

use crate::format::InputFormat;
use crate::limits::{MAX_DEGREE, MAX_RESOLUTION, MIN_QUATERNION_NORM, ROTATION_TOLERANCE};
use crate::parametrization::Parametrization;

/// Everything that can go wrong in motion-core.
///
/// No input, however bad, panics the library: it returns one of these.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// A file could not be read as poses.
    #[error("line {line}, column {column}: {problem}")]
    Parse {
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column (in characters) where the offending text starts.
        column: usize,
        /// What is wrong there.
        problem: ParseProblem,
    },
    /// The input holds no poses at all.
    #[error("the input holds no poses: {expected}")]
    Empty {
        /// What a valid file of the expected format looks like.
        expected: &'static str,
    },
    /// The input is not text.
    #[error("the input is not text (byte {offset} is {byte:#04x}): expected a text file of poses")]
    Binary {
        /// 0-based byte offset of the first byte that cannot be text.
        offset: usize,
        /// That byte.
        byte: u8,
    },
    /// A pose given through the API is unusable.
    #[error("pose {index}: {problem}")]
    InvalidPose {
        /// 0-based index of the pose.
        index: usize,
        /// What is wrong with it.
        problem: PoseProblem,
    },
    /// Fewer poses than the job needs.
    #[error("{found} pose{s} given, but at least {needed} are needed {why}", s = if *found == 1 { "" } else { "s" })]
    TooFewPoses {
        /// How many poses were given.
        found: usize,
        /// How many are needed.
        needed: usize,
        /// For what.
        why: &'static str,
    },
    /// The degree is not one the data allows.
    #[error("degree {degree} is out of range: choose a degree from 1 to {max}{why}")]
    DegreeOutOfRange {
        /// The degree asked for.
        degree: usize,
        /// The highest degree allowed here.
        max: usize,
        /// Why the maximum is what it is.
        why: &'static str,
    },
    /// The number of control points is not one the degree and data allow.
    #[error(
        "{ctrl} control points are out of range: with degree {degree} and {poses} poses choose {min} to {max} \
         ({max} interpolates, fewer approximate)"
    )]
    ControlCountOutOfRange {
        /// The count asked for.
        ctrl: usize,
        /// The degree in use.
        degree: usize,
        /// The number of poses.
        poses: usize,
        /// The smallest count allowed (`degree + 1`).
        min: usize,
        /// The largest count allowed (the number of poses).
        max: usize,
    },
    /// Two consecutive poses are equal, which makes chord-like parameters repeat.
    #[error(
        "poses {first} and {second} coincide, so {params} parameters repeat and interpolation is singular: \
         remove the duplicate pose, use fewer control points, or use uniform parameters"
    )]
    CoincidentPoses {
        /// 0-based index of the first of the two poses.
        first: usize,
        /// 0-based index of the second.
        second: usize,
        /// The parametrization that failed.
        params: Parametrization,
    },
    /// All poses are equal, so chord-like parameters have no length to share out.
    #[error("all poses coincide, so {params} parameters are undefined: use uniform parameters")]
    NoMotion {
        /// The parametrization that failed.
        params: Parametrization,
    },
    /// Time parameters were asked for, but the input has no timestamps.
    #[error(
        "time parameters need timestamps, and this input has none: use a TUM or EuRoC file or other parameters"
    )]
    MissingTimestamps,
    /// The number of timestamps differs from the number of poses.
    #[error("{found} timestamps for {poses} poses: give one timestamp per pose")]
    TimestampCount {
        /// Number of timestamps.
        found: usize,
        /// Number of poses.
        poses: usize,
    },
    /// Timestamps must not decrease.
    #[error(
        "timestamps must not decrease for time parameters: pose {index} has {time} after {previous}; \
         sort the poses or use other parameters"
    )]
    TimestampsNotIncreasing {
        /// 0-based index of the pose whose timestamp is smaller than the previous one.
        index: usize,
        /// The previous pose's timestamp, as written.
        previous: String,
        /// This pose's timestamp, as written.
        time: String,
    },
    /// Two consecutive poses share a timestamp: with time parameters, interpolation
    /// through both is singular (approximation and smoothing accept them).
    #[error(
        "poses {first} and {second} have the same timestamp {time}, so interpolation with time parameters is singular: \
         drop one of them, use fewer control points (approximation accepts repeated times), or use other parameters"
    )]
    RepeatedTimestamp {
        /// 0-based index of the first of the two poses.
        first: usize,
        /// 0-based index of the second.
        second: usize,
        /// The timestamp, as written.
        time: String,
    },
    /// Every timestamp is the same, so time parameters have no span to divide by.
    #[error(
        "all timestamps are equal ({time}), so time parameters are undefined: use other parameters"
    )]
    NoTimeSpan {
        /// The one timestamp, as written.
        time: String,
    },
    /// A times file that is a pose file without timestamps.
    #[error(
        "this {format} pose file carries no timestamps: give a TUM, EuRoC or JSON file with times, or one time per line"
    )]
    UntimedPoses {
        /// The format read.
        format: InputFormat,
    },
    /// A time given through the API (or in a list of times) is unusable.
    #[error("time {index}: {problem}")]
    InvalidTime {
        /// 0-based index of the time.
        index: usize,
        /// What is wrong with it.
        problem: crate::time::TimeProblem,
    },
    /// A knot vector is unusable.
    #[error("{kind}{0}", kind = if matches!(.0, KnotProblem::AverageWithoutData) { "" } else { "bad knot vector: " })]
    Knots(#[from] KnotProblem),
    /// Weights are unusable.
    #[error("bad weights: {0}")]
    Weights(#[from] WeightProblem),
    /// The hyperspherical radius must be positive and finite.
    #[error("the hyperspherical radius must be a positive finite number, found {value}")]
    InvalidRadius {
        /// The radius given.
        value: f64,
    },
    /// Sampling needs at least one step, and at most [`MAX_RESOLUTION`].
    #[error(
        "resolution {value} is out of range: choose at least 1 and at most {MAX_RESOLUTION} \
         (frames are written at u = 0, 1/r, .., 1)"
    )]
    InvalidResolution {
        /// The resolution given.
        value: usize,
    },
    /// A curve parameter outside `[0, 1]` (or NaN).
    #[error("parameter u = {u} is outside the curve's range: choose u from 0 to 1")]
    ParameterOutOfRange {
        /// The parameter given.
        u: f64,
    },
    /// Data parameters must be finite, non-decreasing and within `[0, 1]`.
    #[error(
        "data parameter {index} is {value}: parameters must be finite, non-decreasing and within [0, 1]"
    )]
    InvalidParameters {
        /// 0-based index of the offending parameter.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The Schoenberg-Whitney condition fails: some control point has no data to pin it.
    #[error(
        "control point {control_point} has no data parameter inside its knot span ({start}, {end}) \
         (Schoenberg-Whitney condition): use fewer control points, average knots, or other parameters"
    )]
    SchoenbergWhitney {
        /// 0-based index of the control point that has no data.
        control_point: usize,
        /// Start of its support.
        start: f64,
        /// End of its support.
        end: f64,
    },
    /// The linear system of a fit is (numerically) singular.
    #[error(
        "the fit's linear system is singular at control point {control_point}: \
         use fewer control points or other parameters or knots"
    )]
    Singular {
        /// 0-based index of the control point where elimination broke down.
        control_point: usize,
    },
    /// Smoothing needs a second derivative.
    #[error(
        "smoothing penalises the second derivative, which degree {degree} does not have: \
         use degree 2 or more, or drop the smoothing"
    )]
    SmoothingDegree {
        /// The degree asked for.
        degree: usize,
    },
    /// The smoothing weight is negative or not finite.
    #[error(
        "the smoothing weight {lambda} is not allowed: give a finite LAMBDA >= 0 (0 is the plain fit) or `auto`"
    )]
    InvalidSmoothing {
        /// The weight given.
        lambda: f64,
    },
    /// A residual tolerance and smoothing were both asked for.
    #[error(
        "a tolerance and smoothing do not combine: the tolerance picks the control-point count \
         of a plain fit from its residuals, while smoothing trades residuals for smoothness at a \
         given count; drop one of them"
    )]
    ToleranceWithSmoothing,
    /// The smoothing system cannot be solved in double precision.
    #[error(
        "the smoothing system with lambda {lambda:e} is singular at control point {control_point} \
         in double precision: use a smaller LAMBDA (a very large one only approaches a straight \
         line, or a loop's mean) or fewer control points"
    )]
    SmoothingSingular {
        /// The smoothing weight.
        lambda: f64,
        /// 0-based index of the control point where elimination broke down.
        control_point: usize,
    },
    /// The rotation part of the curve vanishes, so no rotation is defined there.
    #[error(
        "the curve's rotation part vanishes at u = {u}: no rotation is defined there; \
         keep hemisphere alignment on or change the control points"
    )]
    VanishingRealPart {
        /// The curve parameter where it vanishes.
        u: f64,
    },
    /// A result too large to hold in memory.
    #[error("{count} {what} do not fit in memory: {change}")]
    TooLarge {
        /// How many items were asked for.
        count: usize,
        /// What they are ("frames", ...).
        what: &'static str,
        /// What to change.
        change: &'static str,
    },
    /// A saved motion (the JSON that `--format json` writes) cannot be read back: the
    /// problem is at `path`, a JSON path such as `knots[3]` or `control_points[2][5]`.
    #[error("{path}: {problem}")]
    MotionFile {
        /// Where in the document: a top-level key, with indices into arrays.
        path: String,
        /// What is wrong there.
        problem: MotionFileProblem,
    },
    /// A closed motion asked for with free ends, which a loop does not have.
    #[error("--closed and --free-ends do not combine: a loop has no ends; drop --free-ends")]
    ClosedFreeEnds,
    /// A closed motion asked for with a given knot vector.
    #[error(
        "--closed places its own periodic knots (uniform or average): drop the given knot vector"
    )]
    ClosedGivenKnots,
    /// A closed motion with time parameters whose closing step would be empty.
    #[error(
        "--closed with time parameters closes the loop one median step after the last \
         timestamp, but the median step between the timestamps is zero: \
         use --params chord, centripetal or uniform"
    )]
    ClosedTimeParameters,
    /// The last pose of a loop repeats the first.
    #[error(
        "pose {last} repeats pose 0, so the closing step of the loop has no length: \
         leave the last pose out, --closed joins it back to the first"
    )]
    LoopRepeatsStart {
        /// 0-based index of the last pose.
        last: usize,
    },
    /// The closing step of a loop, from its last pose back to the first, turns by 180
    /// degrees: neither sign of the loop is the shorter way back (docs/math.md §16).
    #[error(
        "the loop's closing step from pose {last} back to pose {first} turns by 180 degrees, \
         so it has no shorter direction to close in: drop --closed, or give poses whose \
         closing step turns less"
    )]
    ClosedHemisphere {
        /// 0-based index of the last pose.
        last: usize,
        /// 0-based index of the first pose.
        first: usize,
    },
    /// A knot cannot be inserted into a motion.
    #[error("cannot insert knot {value}: {problem}")]
    InsertKnot {
        /// The knot value asked for.
        value: f64,
        /// Why not.
        problem: InsertProblem,
    },
    /// A parameter of the IMU noise model is negative, NaN or infinite.
    #[error(
        "IMU noise {name} is {value}: give noise densities and random walks as finite numbers >= 0 \
         (sigma_g rad/s/sqrt(Hz), sigma_a m/s^2/sqrt(Hz), sigma_bg rad/s^2/sqrt(Hz), sigma_ba m/s^3/sqrt(Hz))"
    )]
    InvalidImuNoise {
        /// Which parameter: `sigma_g`, `sigma_a`, `sigma_bg` or `sigma_ba`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Gravity must be a finite vector.
    #[error("gravity ({x}, {y}, {z}) is not finite: give three finite numbers in m/s^2")]
    InvalidGravity {
        /// Its x component.
        x: f64,
        /// Its y component.
        y: f64,
        /// Its z component.
        z: f64,
    },
    /// A noisy IMU needs at least two samples at increasing times, to know each step `dt`.
    #[error(
        "IMU sample {index}: {why}, but noise needs at least two samples at strictly increasing times \
         (each step dt scales it): sort the times and drop repeats, or sample at a rate"
    )]
    ImuNoiseSteps {
        /// 0-based index of the sample.
        index: usize,
        /// What is wrong with it.
        why: &'static str,
    },
    /// Times to sample at lie outside the trajectory: no extrapolation.
    #[error(
        "time {first} is outside the trajectory's times [{start}, {end}] ({count} of {total} times are): \
         sampling does not extrapolate; drop those times, or clip them (--clip)"
    )]
    TimesOutside {
        /// The first time outside, as written.
        first: String,
        /// How many times are outside.
        count: usize,
        /// How many times there are.
        total: usize,
        /// The trajectory's first time.
        start: String,
        /// Its last time.
        end: String,
    },
    /// Times to sample at lie in gaps of the data (docs/math.md §8): the motion bridges
    /// a gap there, what it gives is not the data's motion.
    #[error("{0}")]
    TimesInGap(Box<crate::gaps::TimesInGap>),
    /// A gap limit must be positive (infinity turns the rule off).
    #[error(
        "the largest gap {value} s is not a positive number of seconds: give a limit above 0, \
         e.g. 0.5, or inf to sample across every gap"
    )]
    InvalidMaxGap {
        /// The limit given.
        value: f64,
    },
    /// A sampling rate must be positive and finite.
    #[error("rate {value} Hz: give a positive finite number of samples per second")]
    InvalidRate {
        /// The rate given.
        value: f64,
    },
    /// Sampling at times needs a motion whose parameter is time.
    #[error(
        "{what} needs time parameters: fit a timestamped input (TUM, EuRoC, JSON with times) with --params time"
    )]
    NeedsTimeParameters {
        /// What asked: `--at`, `--rate`, `the IMU`.
        what: &'static str,
    },
    /// Rates per second need a time span of positive length.
    #[error("the time span is {seconds} s: rates per second need a positive finite span")]
    InvalidTimeSpan {
        /// The span, in seconds.
        seconds: f64,
    },
    /// Arc-length spacing of a motion that neither moves nor turns (docs/math.md §16).
    #[error(
        "the motion neither moves nor turns (path length {length:e}, rotation angle {angle:e} rad): \
         there is no arc length to space frames by; space them uniformly in u instead"
    )]
    NoArcLength {
        /// The length of the body origin's path.
        length: f64,
        /// The rotation angle swept, radians.
        angle: f64,
    },
    /// A camera's vertical field of view outside `(0, 180)` degrees.
    #[error(
        "the field of view {degrees} degrees is not between 0 and 180 (both excluded): give e.g. 50"
    )]
    InvalidFieldOfView {
        /// The field of view given, degrees.
        degrees: f64,
    },
    /// An animation's duration must be a positive finite number of seconds.
    #[error(
        "the duration {value} s is not a positive number of seconds: give a duration above 0, e.g. 5"
    )]
    InvalidDuration {
        /// The duration given.
        value: f64,
    },
    /// glTF key times must be finite, start at 0 or later and strictly increase in single
    /// precision, the precision glTF stores them in.
    #[error(
        "animation `{animation}`: key {index} at {time} s {problem}: glTF key times must start at 0 or \
         later and strictly increase at single precision; sample fewer frames or over a longer time"
    )]
    InvalidKeyTime {
        /// The animation's name.
        animation: String,
        /// 0-based index of the key.
        index: usize,
        /// Its time in seconds.
        time: f64,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// Reading or writing failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// A ROS bag that cannot be read as poses.
    #[error("{0}")]
    Bag(#[from] BagProblem),
    /// Two trajectories that pair pose for pose differ in length.
    #[error(
        "the ground truth has {ground_truth} poses and the estimate {estimate}, but {what} pairs pose j \
         with pose j: give equally many (associate by time when both have timestamps)"
    )]
    PoseCountMismatch {
        /// Poses of the ground truth.
        ground_truth: usize,
        /// Poses of the estimate.
        estimate: usize,
        /// What pairs them: an alignment, a metric or the association.
        what: &'static str,
    },
    /// The positions do not determine the alignment asked for.
    #[error(
        "{method} alignment is degenerate: {problem}; align on more poses that spread out \
         in space, or choose another alignment"
    )]
    DegenerateAlignment {
        /// The alignment: `se3`, `sim3` or `posyaw`.
        method: &'static str,
        /// What is wrong with the positions.
        problem: &'static str,
    },
    /// A parameter of an evaluation is out of its range.
    #[error("{name} is {value}: {expected}")]
    InvalidEvalParameter {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What values it takes.
        expected: &'static str,
    },
    /// The relative pose error's delta forms no pair of poses.
    #[error(
        "the RPE delta {delta} {unit} forms no pair of poses: the trajectory's {poses} poses span \
         {extent} {unit}{}; use a smaller delta",
        if *all_pairs { " and none is within the tolerance of the delta, or a larger tolerance" } else { "" }
    )]
    NoPosePairs {
        /// The delta asked for.
        delta: f64,
        /// Its unit: `frames`, `m`, `deg` or `rad`.
        unit: &'static str,
        /// The number of poses.
        poses: usize,
        /// How far the whole trajectory reaches in that unit (frames, path length, or
        /// the rotation angle summed along it).
        extent: f64,
        /// Whether all pairs were asked for.
        all_pairs: bool,
    },
    /// No estimate time is near a ground-truth time.
    #[error(
        "no estimate time is within {t_max_diff} s of a ground-truth time ({estimate} estimate \
         and {ground_truth} ground-truth times): check the time offset and the units, or allow a \
         larger time difference"
    )]
    NoAssociation {
        /// Ground-truth times given.
        ground_truth: usize,
        /// Estimate times given.
        estimate: usize,
        /// The largest time difference allowed, in seconds.
        t_max_diff: f64,
    },
    /// No KITTI segment fits in the ground truth's path.
    #[error(
        "no KITTI segment fits: the ground truth's path is {path_length} m long, no longer than \
         the shortest segment length {shortest} m (measured from every {step}th frame); evaluate \
         a longer trajectory or give shorter segment lengths"
    )]
    NoKittiSegment {
        /// The ground truth's path length, in metres.
        path_length: f64,
        /// The shortest segment length asked for, in metres.
        shortest: f64,
        /// The frame step between segment starts.
        step: usize,
    },
    /// A name that is no pose relation.
    #[error("unknown pose relation `{found}`: choose one of {expected}")]
    UnknownRelation {
        /// The name given.
        found: String,
        /// The names accepted.
        expected: &'static str,
    },
    /// Spline association scored no estimate time.
    #[error(
        "none of the {estimate} estimate times can be scored: {outside} lie outside the ground \
         truth's times and {in_gaps} in its gaps (steps longer than {limit}); check the time \
         offset and the units, or allow longer gaps"
    )]
    NoScoredTimes {
        /// Estimate times given.
        estimate: usize,
        /// Those before the ground truth's first time or after its last.
        outside: usize,
        /// Those inside its gaps.
        in_gaps: usize,
        /// The gap limit, as [`crate::gaps::Gaps::limit_phrase`] writes it.
        limit: String,
    },
    /// The time offset between an estimate and a ground truth cannot be estimated.
    #[error("cannot estimate the time offset: {problem}")]
    TimeOffset {
        /// Why not, and what to change.
        problem: &'static str,
    },
}

/// What is wrong at one place of a saved motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionFileProblem {
    /// A required key is absent.
    #[error("missing: a saved motion needs {expected}")]
    Missing {
        /// What belongs there.
        expected: &'static str,
    },
    /// The schema version is not one this library reads.
    #[error(
        "version {found} is not one this program reads: it reads version {supported} \
         (write the motion again with this program's --format json)"
    )]
    Version {
        /// The version found, as written.
        found: String,
        /// The version this library reads and writes.
        supported: u32,
    },
    /// A value of the wrong kind or out of range.
    #[error("{message}")]
    Invalid {
        /// What is wrong and what is expected.
        message: String,
    },
    /// The knots do not make a clamped knot vector for the control points.
    #[error("{0}")]
    Knots(KnotProblem),
    /// The weights do not fit the control points.
    #[error("{0}")]
    Weights(WeightProblem),
}

/// Why a knot cannot be inserted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InsertProblem {
    /// A closed (periodic) motion's knots are simple, each breakpoint once
    /// (docs/math.md §16): the value is a breakpoint already (or its copy a period on
    /// rounds to one), or it is given more than once.
    #[error(
        "a closed motion's knots are simple (each breakpoint once), and it {}",
        simple_knot(*existing, *beside)
    )]
    ClosedMultiplicity {
        /// Whether the loop holds the value already (else it was given twice).
        existing: bool,
        /// Values to choose instead: the midpoints between the value and the nearest
        /// breakpoints below and above it (1, the seam, when none is above).
        beside: [f64; 2],
    },
    /// Only interior knots can be inserted (the ends are already clamped).
    #[error("knots are inserted strictly inside (0, 1); choose values between 0 and 1")]
    Outside,
    /// The knot would repeat more often than the degree allows.
    #[error(
        "it would appear {multiplicity} times, at most {max} allowed (the degree){}",
        held(*existing)
    )]
    Multiplicity {
        /// How often the value would appear after insertion.
        multiplicity: usize,
        /// How often it appears before.
        existing: usize,
        /// The degree, the most an interior knot may appear.
        max: usize,
    },
}

/// The end of [`InsertProblem::ClosedMultiplicity`]'s message.
fn simple_knot(existing: bool, [a, b]: [f64; 2]) -> String {
    if existing {
        format!(
            "is a breakpoint already: choose values strictly between breakpoints, such as {a} or {b} beside it"
        )
    } else {
        format!(
            "is given more than once: give it once, and for another knot near it a value such as {a} or {b}"
        )
    }
}

/// ", of which the knot vector holds N already", when it holds any.
fn held(existing: usize) -> String {
    match existing {
        0 => String::new(),
        1 => ", and the knot vector holds it once already".into(),
        n => format!(", and the knot vector holds it {n} times already"),
    }
}

/// What is wrong with a pose's numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PoseProblem {
    /// The rotation quaternion is (nearly) zero: its norm is below [`MIN_QUATERNION_NORM`].
    #[error(
        "the rotation quaternion has norm {norm:e}, below {MIN_QUATERNION_NORM:e}: \
         give a non-zero quaternion x y z w"
    )]
    ZeroQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// A number is NaN or infinite.
    #[error("the {part} holds a NaN or infinite number: give finite numbers")]
    NonFinite {
        /// Which part: "rotation", "translation" or "timestamp".
        part: &'static str,
    },
}

/// What is wrong with a ROS bag read as poses (docs/math.md §15).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BagProblem {
    /// The file does not start with the MCAP magic bytes.
    #[error("byte 0: not an MCAP file (it does not start with the MCAP magic `\\x89MCAP0\\r\\n`)")]
    BadMagic,
    /// The file ends in the middle of a record: it was cut short.
    #[error("the MCAP file ends in the middle of a record at byte {length}: it is truncated")]
    Truncated {
        /// The file's length in bytes.
        length: u64,
    },
    /// The MCAP container (records, chunks, their CRCs) cannot be read.
    #[error("the MCAP file cannot be read: {message}")]
    Container {
        /// The MCAP reader's message.
        message: String,
    },
    /// `--topic` names a topic the bag does not have.
    #[error("the bag has no topic `{topic}`: choose one of {candidates}")]
    NoSuchTopic {
        /// The topic asked for.
        topic: String,
        /// The topics that carry poses, or `(none)`.
        candidates: String,
    },
    /// `--topic` names a topic whose type carries no poses.
    #[error(
        "topic `{topic}` is of type {found}, which carries no poses: choose one of {candidates}"
    )]
    NotPoses {
        /// The topic asked for.
        topic: String,
        /// Its type.
        found: String,
        /// The topics that carry poses, or `(none)`.
        candidates: String,
    },
    /// No topic of the bag carries poses.
    #[error(
        "the bag has no topic of geometry_msgs/msg/PoseStamped, PoseWithCovarianceStamped, \
         TransformStamped, nav_msgs/msg/Odometry or nav_msgs/msg/Path; its topics: {topics}"
    )]
    NoPoseTopic {
        /// Every topic with its type, or `(none)`.
        topics: String,
    },
    /// Several topics carry poses and none was chosen.
    #[error("the bag has several topics of poses: choose one with --topic: {candidates}")]
    SeveralPoseTopics {
        /// The topics that carry poses, with their types.
        candidates: String,
    },
    /// The topic's schema is not the message definition the reader decodes.
    #[error(
        "topic `{topic}`: the schema of {message_type} differs from ROS 2's at field `{field}`: {difference}"
    )]
    SchemaDiffers {
        /// The topic.
        topic: String,
        /// Its type.
        message_type: String,
        /// The first field that differs (a dotted path).
        field: String,
        /// How it differs.
        difference: String,
    },
    /// The topic's messages or schema are in an encoding the reader does not decode.
    #[error("topic `{topic}`: {what} encoding is `{found}`, expected `{expected}`")]
    Encoding {
        /// The topic.
        topic: String,
        /// `message` or `schema`.
        what: &'static str,
        /// The encoding in the file.
        found: String,
        /// The one the reader decodes.
        expected: &'static str,
    },
    /// A message cannot be decoded as its type.
    #[error(
        "topic `{topic}`: message {index} (log time {log_time} ns) is not a valid {message_type}: {problem}"
    )]
    Message {
        /// The topic.
        topic: String,
        /// 0-based index of the message on its topic.
        index: usize,
        /// Its log time in nanoseconds, to find it with other tools.
        log_time: u64,
        /// Its type.
        message_type: String,
        /// What is wrong.
        problem: String,
    },
    /// The topic has no messages.
    #[error("topic `{topic}` has no messages")]
    NoMessages {
        /// The topic.
        topic: String,
    },
    /// A topic was chosen for a file that has none.
    #[error(
        "--topic {topic} chooses a topic of a bag, but this is not a bag (MCAP, .db3 or ROS 1)"
    )]
    TopicOfText {
        /// The topic asked for.
        topic: String,
    },
    /// The file does not start as the format forced (`--input-format`) does.
    #[error("byte 0: not a {format} (it does not start with `{magic}`)")]
    WrongMagic {
        /// What was expected, e.g. `ROS 1 bag`.
        format: &'static str,
        /// The magic bytes expected, escaped.
        magic: &'static str,
    },
    /// A SQLite file that rosbag2 did not write: it lacks the `topics` or `messages`
    /// table.
    #[error(
        "a SQLite file without the {missing} table: not a rosbag2 .db3 bag (its tables: {tables})"
    )]
    NotDb3Bag {
        /// The table that is missing.
        missing: &'static str,
        /// The tables it has, or `(none)`.
        tables: String,
    },
    /// SQLite cannot read a `.db3` bag.
    #[error("the .db3 bag cannot be read: {message}")]
    Db3 {
        /// SQLite's message.
        message: String,
    },
    /// A ROS 1 bag whose index (the records after its chunks) is not where its header
    /// says.
    #[error("the ROS 1 bag's header puts its index at byte {index_pos}, but {why}: {advice}")]
    Ros1Index {
        /// Where the header says the index starts.
        index_pos: u64,
        /// Why that is wrong.
        why: String,
        /// What to do.
        advice: &'static str,
    },
    /// A record of a ROS 1 bag cannot be read.
    #[error("the ROS 1 bag cannot be read: {place}: {message}")]
    Ros1 {
        /// Which record: `the bag header`, `chunk 3 (at byte 4117)`, ...
        place: String,
        /// What is wrong.
        message: String,
    },
    /// A bag format that is read but not written.
    #[error("{format} bags are read, not written: write mcap (ROS 2's bag format) instead")]
    NotWritten {
        /// The format asked for.
        format: crate::InputFormat,
    },
    /// A time that a ROS 2 stamp (`int32` seconds, not before 1970 for MCAP log times)
    /// cannot hold.
    #[error(
        "pose {index}: time {nanoseconds} ns does not fit a ROS 2 stamp: give times from 0 to 2^31 s"
    )]
    StampOutOfRange {
        /// 0-based index of the pose.
        index: usize,
        /// Its time in nanoseconds.
        nanoseconds: i64,
    },
    /// A file of a ROS 2 bag directory cannot be read.
    #[error("{file}: {problem}")]
    InFile {
        /// The bag file.
        file: String,
        /// What is wrong in it.
        problem: Box<BagProblem>,
    },
    /// A ROS 2 bag directory whose `metadata.yaml` cannot be used.
    #[error("{path}: {problem}")]
    Metadata {
        /// The file.
        path: String,
        /// What is wrong.
        problem: String,
    },
    /// A `--tf PARENT:CHILD` chain that cannot be read.
    #[error(transparent)]
    Tf(Box<TfProblem>),
}

/// What is wrong with a `--tf PARENT:CHILD` chain of a bag's `/tf` and `/tf_static`
/// (docs/math.md §15).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TfProblem {
    /// The chain is not written `PARENT:CHILD`.
    #[error("--tf `{given}`: {why}: give PARENT:CHILD, two frame names, e.g. world:base_link")]
    Syntax {
        /// What was given.
        given: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// Both a topic and a chain were chosen.
    #[error("--topic {topic} and --tf {chain} both choose the poses: give one of them")]
    TopicAndChain {
        /// The topic.
        topic: String,
        /// The chain, `PARENT:CHILD`.
        chain: String,
    },
    /// A chain was asked of a file that is not a bag.
    #[error("--tf {chain} chains the transforms of a bag, but this is not an MCAP file")]
    ChainOfText {
        /// The chain, `PARENT:CHILD`.
        chain: String,
    },
    /// The bag has no `/tf` or `/tf_static`.
    #[error(
        "the bag has no /tf or /tf_static topic to chain --tf {chain} from; its topics: {topics}"
    )]
    NoTfTopics {
        /// The chain, `PARENT:CHILD`.
        chain: String,
        /// Every topic with its type, or `(none)`.
        topics: String,
    },
    /// `/tf` or `/tf_static` is of another type than `tf2_msgs/msg/TFMessage`.
    #[error("topic `{topic}` is of type {found}, expected tf2_msgs/msg/TFMessage")]
    NotTfMessage {
        /// The topic.
        topic: String,
        /// Its type.
        found: String,
    },
    /// A frame of the chain is in no transform.
    #[error("frame `{frame}` is in no transform of /tf or /tf_static; its frames: {frames}")]
    UnknownFrame {
        /// The frame asked for.
        frame: String,
        /// Every frame the transforms name, or `(none)`.
        frames: String,
    },
    /// The two frames are in different trees.
    #[error(
        "no chain of transforms joins `{parent}` and `{child}`: the root of `{parent}`'s tree is \
         `{parent_root}`, that of `{child}`'s is `{child_root}`"
    )]
    NoChain {
        /// The chain's first frame.
        parent: String,
        /// Its last frame.
        child: String,
        /// The root (a frame without a parent) above `parent`.
        parent_root: String,
        /// The root above `child`.
        child_root: String,
    },
    /// Following parents from a frame comes back to it.
    #[error("the transforms form a loop through frame `{frame}`: a tf tree has none")]
    Loop {
        /// A frame on the loop.
        frame: String,
    },
    /// No stamp of the dynamic link nearest the child lies within another dynamic
    /// link's stamps: every pose would be dropped.
    #[error(
        "--tf {chain}: no stamp of {driver} ({stamps}) lies within the stamps of {link} ({range}): \
         every pose of the chain would be dropped"
    )]
    NoCommonStamps {
        /// The chain, `PARENT:CHILD`.
        chain: String,
        /// The link whose stamps are the poses', `parent -> child`.
        driver: String,
        /// Its stamps' range in nanoseconds.
        stamps: String,
        /// The link none of them falls within.
        link: String,
        /// Its stamps' range in nanoseconds.
        range: String,
    },
}

/// What is wrong with a line of an input file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParseProblem {
    /// Text where a number was expected.
    #[error("expected a number, found `{found}`")]
    NotANumber {
        /// The text found.
        found: String,
    },
    /// A NaN or infinity literal.
    #[error("`{found}` is not a finite number: give a finite number")]
    NotFinite {
        /// The text found.
        found: String,
    },
    /// A number beyond the range of f64.
    #[error("`{found}` is too large for a 64-bit float")]
    TooLarge {
        /// The text found.
        found: String,
    },
    /// A line with the wrong number of values for its format.
    #[error(
        "found {found} value{s} on this line, expected {expected} like the lines before it ({format} format)",
        s = if *found == 1 { "" } else { "s" }
    )]
    WrongWidth {
        /// Values found on the line.
        found: usize,
        /// Values the format needs.
        expected: usize,
        /// The format.
        format: InputFormat,
    },
    /// The first line's width matches no format.
    #[error(
        "found {found} value{s} on the first line, expected 4 (seed: `x y z w` rows), \
         8 (TUM: `timestamp tx ty tz qx qy qz qw`), 12 (KITTI: a row-major 3x4 matrix) \
         or EuRoC's comma-separated `timestamp,px,py,pz,qw,qx,qy,qz,..` after a `#timestamp,..` header",
        s = if *found == 1 { "" } else { "s" }
    )]
    UnknownWidth {
        /// Values found on the line.
        found: usize,
    },
    /// A line too long to be a line of poses.
    #[error(
        "this line is longer than {limit} bytes: expected short lines of numbers (is this a pose file?)"
    )]
    LineTooLong {
        /// The longest line accepted, in bytes.
        limit: usize,
    },
    /// The seed format needs as many translation rows as rotation rows.
    #[error(
        "the seed format needs N rotation rows then N translation rows, but the file has {rows} rows (an odd number)"
    )]
    OddRowCount {
        /// Rows found.
        rows: usize,
    },
    /// The fourth value of a seed translation row must be 0.
    #[error("the fourth value of a translation row (`x y z 0`) must be 0, found {found}")]
    TranslationW {
        /// The value found.
        found: f64,
    },
    /// The numbers of a pose are unusable (a zero quaternion, say).
    #[error(transparent)]
    Pose(#[from] PoseProblem),
    /// A KITTI rotation block that is not a rotation.
    #[error(
        "the 3x3 block is not a rotation (|R^T R - I| = {deviation:.2e}, det = {determinant:.6}): \
         give an orthonormal rotation with determinant 1 (tolerance {ROTATION_TOLERANCE:e})"
    )]
    NotARotation {
        /// Largest entry of `R^T R - I`.
        deviation: f64,
        /// Its determinant.
        determinant: f64,
    },
    /// A EuRoC line with fewer than its eight columns.
    #[error(
        "found {found} value{s} on this line, expected at least {expected} \
         (euroc format: `timestamp,px,py,pz,qw,qx,qy,qz`, further columns ignored)",
        s = if *found == 1 { "" } else { "s" }
    )]
    TooFewColumns {
        /// Values found on the line.
        found: usize,
        /// Values the format needs at least.
        expected: usize,
    },
    /// A times file line with more than one value.
    #[error(
        "found {found} values on this line: a times file holds one time per line (or is a TUM or EuRoC pose file)"
    )]
    OneTimePerLine {
        /// Values found on the line.
        found: usize,
    },
    /// A timestamp that is not one of its format's unit.
    #[error("{0}")]
    Time(crate::time::TimeProblem),
    /// Malformed JSON, or JSON of the wrong shape.
    #[error("{message}")]
    Json {
        /// serde_json's description.
        message: String,
    },
}

/// What is wrong with a knot vector.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KnotProblem {
    /// Averaged knots asked for where there are no data parameters to average.
    #[error("average knots need data parameters, which only fit has; give uniform or v0,v1,...")]
    AverageWithoutData,
    /// Wrong number of knots.
    #[error(
        "{found} knots given, but {control_points} control points of degree {degree} need {expected} \
         (control points + degree + 1)"
    )]
    Count {
        /// Knots given.
        found: usize,
        /// Knots needed.
        expected: usize,
        /// Number of control points.
        control_points: usize,
        /// The degree.
        degree: usize,
    },
    /// A knot is NaN or infinite.
    #[error("knot {index} is {value}: give finite numbers")]
    NotFinite {
        /// 0-based index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Knots decrease somewhere.
    #[error("knot {index} ({value}) is smaller than knot {} ({previous}): knots must not decrease", index - 1)]
    Decreasing {
        /// 0-based index of the smaller knot.
        index: usize,
        /// Its value.
        value: f64,
        /// The knot before it.
        previous: f64,
    },
    /// The vector is not clamped to `[0, 1]`.
    #[error(
        "the vector is not clamped: it must start with {count} zeros and end with {count} ones \
         (degree + 1 each), found {found} at knot {index}"
    )]
    NotClamped {
        /// degree + 1.
        count: usize,
        /// 0-based index of the first offending knot.
        index: usize,
        /// Its value.
        found: f64,
    },
    /// A degree outside `1..=MAX_DEGREE`, or no more control points than the degree.
    #[error(
        "degree {degree} with {control_points} control points: choose a degree from 1 to {MAX_DEGREE} \
         and more control points than the degree"
    )]
    Shape {
        /// The degree.
        degree: usize,
        /// Number of control points.
        control_points: usize,
    },
    /// More knots than fit in memory.
    #[error("{control_points} control points need more knots than fit in memory: use fewer")]
    TooLarge {
        /// Number of control points.
        control_points: usize,
    },
    /// A knot value repeats more often than the degree allows.
    #[error(
        "knot value {value} appears {multiplicity} times, at most {max} allowed \
         (degree + 1 at the ends, the degree inside)"
    )]
    Multiplicity {
        /// The knot value.
        value: f64,
        /// How often it appears.
        multiplicity: usize,
        /// How often it may appear.
        max: usize,
    },
    /// The breakpoints of a periodic (closed) knot vector do not start at 0 and rise
    /// strictly below 1.
    #[error(
        "breakpoint {index} of the closed loop is {value}: a loop's breakpoints start at 0 \
         and increase strictly, staying below 1"
    )]
    PeriodicBreakpoint {
        /// 0-based index of the first offending breakpoint.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A closed fit was given a clamped knot vector.
    #[error("a closed loop is fitted on periodic knots: make them with KnotVector::periodic")]
    NotPeriodicVector,
    /// A saved periodic knot vector is not the periodic extension of its breakpoints.
    #[error(
        "knot {index} is {found}, but a closed loop's knots repeat with period 1: expected {expected}"
    )]
    NotPeriodic {
        /// 0-based index of the first offending knot.
        index: usize,
        /// Its value.
        found: f64,
        /// The periodic extension's value there.
        expected: f64,
    },
}

/// What is wrong with a list of weights.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WeightProblem {
    /// Not one weight per control point.
    #[error(
        "{found} weights given for {expected} control points: give one weight per control point"
    )]
    Count {
        /// Weights given.
        found: usize,
        /// Control points.
        expected: usize,
    },
    /// A weight that is zero, negative or not finite.
    #[error("weight w{index} is {value}: weights must be positive finite numbers")]
    NotPositive {
        /// 0-based index.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = MotionError> = std::result::Result<T, E>;

impl From<TfProblem> for BagProblem {
    fn from(p: TfProblem) -> Self {
        Self::Tf(Box::new(p))
    }
}
