//! Saved motions: the JSON that [`write_motion`](crate::write_motion) writes with
//! [`OutputFormat::Json`](crate::OutputFormat::Json), read back to the very motion
//! that wrote it.
//!
//! The document is read in one streaming pass: the curve's keys into typed values,
//! `frames` and any key this version does not know skipped without building them, so
//! a file of a million frames costs no more memory than its curve. Every problem
//! names its JSON path (`knots[3]`, `control_points[2][5]`, `weights`).

use std::cell::RefCell;
use std::fmt;
use std::io::Read;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::{Time, TimeSpan, TimeUnit, Timestamps};
use motion_core::bspline::basis::MAX_DEGREE;
use motion_core::bspline::{BSplineCurve, Closure, KnotVector, check_weights};
use motion_core::design::{Design, Mode, Residual, Residuals};
use motion_core::space::check_radius;
use motion_core::{KnotProblem, MotionFileProblem, ParseProblem, WeightProblem};
use motion_core::{Method, Motion, MotionError, Point8};

/// The schema version of saved motions that this library writes and reads.
pub const MOTION_FILE_VERSION: u32 = 1;

/// A motion read back from its saved form, with what the run that wrote it recorded.
#[derive(Debug, Clone)]
pub struct SavedMotion {
    /// The motion, the job that made it and its data parameters; `flipped` is empty
    /// (no poses were aligned to read it).
    pub design: Design,
    /// `(tau_0, tau_m)` when the data parameters were times, in their unit.
    pub time_span: Option<TimeSpan>,
    /// The data's timestamps, in the span's unit, when the file records them (key
    /// `data_times`): what the gap rule of docs/math.md §8 needs. Files written before
    /// it have none.
    pub data_times: Option<Timestamps>,
    /// The fit's residuals, when the file has them.
    pub residuals: Option<Residuals>,
}

/// Reads a saved motion (see [`parse_motion`]).
///
/// # Errors
///
/// As [`parse_motion`], and [`MotionError::Io`] when reading fails.
pub fn read_motion<R: Read>(mut reader: R) -> Result<SavedMotion, MotionError> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes)?;
    parse_motion(&bytes)
}

/// Parses a saved motion: the JSON object that `--format json` writes, `"version": 1`.
///
/// Required keys: `version`, `mode`, `method`, `degree`, `radius`, `knots` (the whole
/// clamped vector), `control_points` (image points `P_i`, 8 numbers each) and
/// `weights`; optional: `closed` (`true` for a closed loop, docs/math.md §16: then
/// `knots` is the periodic vector, its breakpoints `knots[p..p+N]` extended with period
/// 1, and the last `p` control points and weights repeat the first), `closure`
/// (with `closed`: `"anti-periodic"` when the repeated control points are the first
/// ones negated, `P_(N+i) = -P_i`, as on a loop that turns once round; absent or
/// `"periodic"` when they repeat as they are), `params`, `time_span` (with `time_unit`), `data_times` (the data's
/// timestamps in `time_unit`, from `time_span`'s first to its last, one per data
/// parameter) and `residuals`. `frames` and any other
/// key (such as `smoothing`) are skipped: the motion is evaluated from its curve.
///
/// ```
/// use motion_core::{Pose, design::{control_motion, ControlOptions}};
/// use motion_io::{parse_motion, write_motion, Export, OutputFormat};
/// let poses = [Pose::identity(), Pose::try_from_xyzw([0., 0., 1., 1.], [1., 2., 0.]).unwrap()];
/// let design = control_motion(&poses, &ControlOptions { degree: 1, ..Default::default() }).unwrap();
/// let export = Export { design: &design, resolution: 4, velocities: false, time_span: None, data_times: None, residuals: None, gltf: Default::default() };
/// let mut json = Vec::new();
/// write_motion(OutputFormat::Json, &export, &mut json).unwrap();
/// let saved = parse_motion(&json).unwrap();
/// assert_eq!(saved.design.motion.sample(7).unwrap(), design.motion.sample(7).unwrap());
///
/// let e = parse_motion(br#"{"version": 1, "mode": "bspline"}"#).unwrap_err();
/// assert_eq!(e.to_string(), "method: missing: a saved motion needs the method, \"dq\" or \"polar\"");
/// ```
///
/// # Errors
///
/// [`MotionError::Parse`] (line and column) when the bytes are not JSON or not an
/// object; [`MotionError::MotionFile`] naming the JSON path of a missing key, a wrong
/// version, a value of the wrong kind or out of range (numbers beyond f64 included),
/// knots that do not make a clamped vector for the control points, or weights that
/// are not one positive number per control point.
pub fn parse_motion(bytes: &[u8]) -> Result<SavedMotion, MotionError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let failure = Failure::default();
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let fields = de
        .deserialize_map(Top { failure: &failure })
        .and_then(|f| de.end().map(|()| f))
        .map_err(|e| failure.into_error(e))?;
    fields.build()
}

/// The first place where a value failed, recorded by the innermost seed that saw it.
#[derive(Default)]
struct Failure(RefCell<Option<(String, Option<MotionFileProblem>)>>);

impl Failure {
    /// Records `path` (and a typed problem) unless a deeper value already failed.
    fn record<E>(
        &self,
        path: impl FnOnce() -> String,
        problem: Option<MotionFileProblem>,
        e: E,
    ) -> E {
        let mut slot = self.0.borrow_mut();
        if slot.is_none() {
            *slot = Some((path(), problem));
        }
        e
    }

    /// The error of a failed pass: at the recorded path for a value of the wrong kind
    /// or range, at a line and column for anything that is not JSON.
    fn into_error(self, e: serde_json::Error) -> MotionError {
        let message = without_position(&e);
        let out_of_range = message.starts_with("number out of range");
        match self.0.into_inner() {
            Some((path, problem)) if e.is_data() || out_of_range => MotionError::MotionFile {
                path,
                problem: problem.unwrap_or_else(|| MotionFileProblem::Invalid {
                    message: if out_of_range {
                        "a number out of range of 64-bit floats: give finite numbers".into()
                    } else {
                        message
                    },
                }),
            },
            _ => MotionError::Parse {
                line: e.line().max(1),
                column: e.column().max(1),
                problem: ParseProblem::Json {
                    message: format!(
                        "{message}; a saved motion is the JSON that --format json writes, {EXAMPLE}"
                    ),
                },
            },
        }
    }
}

const EXAMPLE: &str = r#"{"version": 1, "mode": .., "method": .., "degree": .., "radius": .., "knots": [..], "control_points": [[8 numbers], ..], "weights": [..]}"#;

/// serde_json's message without its own " at line L column C".
fn without_position(e: &serde_json::Error) -> String {
    let message = e.to_string();
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message,
    }
}

/// The keys read, before they are checked against each other.
#[derive(Default)]
struct Fields {
    version: bool,
    mode: Option<String>,
    method: Option<String>,
    degree: Option<u64>,
    closed: Option<bool>,
    closure: Option<String>,
    radius: Option<f64>,
    knots: Option<Vec<f64>>,
    control_points: Option<Vec<Point8>>,
    weights: Option<Vec<f64>>,
    params: Option<Vec<f64>>,
    time_span: Option<Vec<serde_json::Number>>,
    time_unit: Option<TimeUnit>,
    data_times: Option<Vec<serde_json::Number>>,
    residuals: Option<Vec<Residual>>,
}

fn at(path: &str, problem: MotionFileProblem) -> MotionError {
    MotionError::MotionFile {
        path: path.to_string(),
        problem,
    }
}

fn invalid(path: &str, message: impl Into<String>) -> MotionError {
    at(
        path,
        MotionFileProblem::Invalid {
            message: message.into(),
        },
    )
}

fn required<T>(value: Option<T>, path: &str, expected: &'static str) -> Result<T, MotionError> {
    value.ok_or_else(|| at(path, MotionFileProblem::Missing { expected }))
}

impl Fields {
    /// Checks the keys against each other and builds the motion.
    fn build(self) -> Result<SavedMotion, MotionError> {
        if !self.version {
            return Err(at(
                "version",
                MotionFileProblem::Missing {
                    expected: "\"version\": 1 (files from before versioning: write them again)",
                },
            ));
        }
        let mode = required(
            self.mode,
            "mode",
            "the job, \"bspline\", \"interpolation\" or \"approximation\"",
        )?;
        let mode = [Mode::ControlPoints, Mode::Interpolation, Mode::Approximation]
            .into_iter()
            .find(|m| m.name() == mode)
            .ok_or_else(|| {
                invalid(
                    "mode",
                    format!("unknown mode \"{mode}\": choose \"bspline\", \"interpolation\" or \"approximation\""),
                )
            })?;
        let method = required(self.method, "method", "the method, \"dq\" or \"polar\"")?;
        let method: Method = method.parse().map_err(|e: String| invalid("method", e))?;
        let degree = required(self.degree, "degree", "the degree, an integer from 1")?;
        let degree = usize::try_from(degree)
            .ok()
            .filter(|d| (1..=MAX_DEGREE).contains(d))
            .ok_or_else(|| {
                invalid(
                    "degree",
                    format!("degree {degree} is out of range: choose 1 to {MAX_DEGREE}"),
                )
            })?;
        let radius = required(
            self.radius,
            "radius",
            "the hyperspherical radius, a positive number",
        )?;
        let space = check_radius(radius)
            .and_then(|r| method.space(r))
            .map_err(|_| {
                invalid(
                    "radius",
                    format!("radius {radius} is not a positive finite number"),
                )
            })?;
        let knots = required(self.knots, "knots", "the whole clamped knot vector")?;
        let points = required(
            self.control_points,
            "control_points",
            "the control points, arrays of 8 image coordinates",
        )?;
        let weights = required(self.weights, "weights", "one weight per control point")?;
        if points.len() <= degree {
            return Err(invalid(
                "control_points",
                format!(
                    "{} control points, but degree {degree} needs at least {}",
                    points.len(),
                    degree + 1
                ),
            ));
        }
        let count = points.len();
        let closed = self.closed.unwrap_or(false);
        let closure = match self.closure.as_deref() {
            None | Some("periodic") => Closure::Periodic,
            Some("anti-periodic") => Closure::AntiPeriodic,
            Some(other) => {
                return Err(invalid(
                    "closure",
                    format!("closure `{other}`: give \"periodic\" or \"anti-periodic\""),
                ));
            }
        };
        if self.closure.is_some() && !closed {
            return Err(invalid(
                "closure",
                "a closure belongs to a closed loop: add \"closed\": true or drop \"closure\""
                    .to_string(),
            ));
        }
        let knots = if closed {
            KnotVector::try_periodic(&knots, degree, count)
                .and_then(|knots| knots.with_closure(closure))
        } else {
            KnotVector::try_new(knots, degree, count)
        };
        let knots = knots.map_err(|problem| {
            let path = match problem {
                KnotProblem::NotFinite { index, .. }
                | KnotProblem::Decreasing { index, .. }
                | KnotProblem::NotPeriodic { index, .. }
                | KnotProblem::NotClamped { index, .. } => format!("knots[{index}]"),
                KnotProblem::PeriodicBreakpoint { index, .. } => {
                    format!("knots[{}]", index + degree)
                }
                _ => "knots".to_string(),
            };
            MotionError::MotionFile {
                path,
                problem: MotionFileProblem::Knots(problem),
            }
        })?;
        check_weights(&weights, count).map_err(|problem| {
            let path = match problem {
                WeightProblem::NotPositive { index, .. } => format!("weights[{index}]"),
                _ => "weights".to_string(),
            };
            MotionError::MotionFile {
                path,
                problem: MotionFileProblem::Weights(problem),
            }
        })?;
        if let Some(params) = &self.params
            && let Some(k) = (0..params.len()).find(|&k| {
                !(0.0..=1.0).contains(&params[k]) || (k > 0 && params[k] < params[k - 1])
            })
        {
            return Err(invalid(
                &format!("params[{k}]"),
                format!(
                    "data parameter {} must be within [0, 1] and not below the one before",
                    params[k]
                ),
            ));
        }
        let unit = self.time_unit.unwrap_or(TimeUnit::Seconds);
        let time = |n: &serde_json::Number| match unit {
            TimeUnit::Seconds => n.as_f64().filter(|v| v.is_finite()).map(Time::Seconds),
            TimeUnit::Nanoseconds => n.as_i64().map(Time::Nanoseconds),
        };
        let time_span = match self.time_span.as_deref() {
            None => None,
            Some([t0, t1]) => match (time(t0), time(t1)) {
                (Some(first), Some(last)) if first < last => Some(TimeSpan { first, last }),
                _ => {
                    return Err(invalid(
                        "time_span",
                        "give [first, last], the first and last timestamps, first < last \
                         (integers for time_unit \"ns\")",
                    ));
                }
            },
            Some(_) => {
                return Err(invalid(
                    "time_span",
                    "give [first, last], the first and last timestamps, first < last",
                ));
            }
        };
        let data_times = match self.data_times {
            None => None,
            Some(values) => Some(data_times(
                &values,
                unit,
                time_span,
                self.params.as_deref(),
            )?),
        };
        let residuals = match (self.residuals, &self.params) {
            (Some(r), Some(p)) if r.len() != p.len() => {
                return Err(invalid(
                    "residuals.per_pose",
                    format!(
                        "{} residuals for {} data parameters: give one per pose",
                        r.len(),
                        p.len()
                    ),
                ));
            }
            (r, _) => r.map(|per_pose| Residuals { per_pose }),
        };
        if closed {
            // the repeated control points (times the loop sign) and weights must repeat
            // exactly; negation is exact
            let loop_count = knots.loop_count();
            let sign = closure.sign();
            if let Some(i) = (0..degree).find(|&i| points[loop_count + i] != points[i] * sign) {
                let (what, how) = match closure {
                    Closure::Periodic => ("repeat its first", "equal"),
                    Closure::AntiPeriodic => ("repeat its first negated", "be minus"),
                };
                return Err(invalid(
                    &format!("control_points[{}]", loop_count + i),
                    format!(
                        "a closed motion's last {degree} control points {what}: \
                         control point {} must {how} control point {i}",
                        loop_count + i
                    ),
                ));
            }
            if let Some(i) = (0..degree).find(|&i| weights[loop_count + i] != weights[i]) {
                return Err(invalid(
                    &format!("weights[{}]", loop_count + i),
                    format!(
                        "a closed motion's last {degree} weights repeat its first: \
                         weight {} must equal weight {i}",
                        loop_count + i
                    ),
                ));
            }
        }
        let curve = BSplineCurve::new(knots, points, Some(weights))?;
        Ok(SavedMotion {
            design: Design {
                motion: Motion::new(curve, space.as_ref(), radius),
                mode,
                params: self.params,
                flipped: Vec::new(),
                smoothing: None,
            },
            time_span,
            data_times,
            residuals,
        })
    }
}

/// The `data_times` array as timestamps: numbers of `unit` (integers for `ns`), not
/// decreasing, from the span's first time to its last, one per data parameter.
fn data_times(
    values: &[serde_json::Number],
    unit: TimeUnit,
    span: Option<TimeSpan>,
    params: Option<&[f64]>,
) -> Result<Timestamps, MotionError> {
    let Some(span) = span else {
        return Err(invalid(
            "data_times",
            "data times need \"time_span\": give both, or neither",
        ));
    };
    let mut times = Vec::with_capacity(values.len());
    for (k, n) in values.iter().enumerate() {
        let t = match unit {
            TimeUnit::Seconds => n.as_f64().filter(|v| v.is_finite()).map(Time::Seconds),
            TimeUnit::Nanoseconds => n.as_i64().filter(|v| *v >= 0).map(Time::Nanoseconds),
        };
        let t = t.filter(|t| times.last().is_none_or(|before| before <= t));
        let Some(t) = t else {
            return Err(invalid(
                &format!("data_times[{k}]"),
                format!(
                    "data time {n} must be a time in {unit} (an integer for \"ns\") and not below the one before"
                ),
            ));
        };
        times.push(t);
    }
    if times.first() != Some(&span.first) || times.last() != Some(&span.last) {
        return Err(invalid(
            "data_times",
            "the data times must run from the first time of \"time_span\" to its last",
        ));
    }
    if let Some(params) = params.filter(|p| p.len() != times.len()) {
        return Err(invalid(
            "data_times",
            format!(
                "{} data times for {} data parameters: give one per pose",
                times.len(),
                params.len()
            ),
        ));
    }
    match unit {
        TimeUnit::Nanoseconds => Ok(Timestamps::from_nanoseconds(
            times.iter().map(|t| t.nanoseconds()).collect(),
        )),
        TimeUnit::Seconds => {
            Timestamps::from_seconds(times.iter().map(|t| t.as_seconds()).collect())
        }
    }
}

/// The top-level object.
struct Top<'a> {
    failure: &'a Failure,
}

impl<'de> Visitor<'de> for Top<'_> {
    type Value = Fields;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Fields, A::Error> {
        let failure = self.failure;
        let mut f = Fields::default();
        while let Some(key) = map.next_key::<String>()? {
            let key = key.as_str();
            let fail = |e: A::Error| failure.record(|| key.to_string(), None, e);
            let seen = match key {
                "version" => {
                    let v: serde_json::Value = map.next_value().map_err(fail)?;
                    if v.as_u64() != Some(u64::from(MOTION_FILE_VERSION)) {
                        let problem = MotionFileProblem::Version {
                            found: v.to_string(),
                            supported: MOTION_FILE_VERSION,
                        };
                        return Err(failure.record(
                            || key.to_string(),
                            Some(problem),
                            de::Error::custom("unsupported version"),
                        ));
                    }
                    std::mem::replace(&mut f.version, true)
                }
                "mode" => f.mode.replace(map.next_value().map_err(fail)?).is_some(),
                "method" => f.method.replace(map.next_value().map_err(fail)?).is_some(),
                "degree" => f.degree.replace(map.next_value().map_err(fail)?).is_some(),
                "closed" => f.closed.replace(map.next_value().map_err(fail)?).is_some(),
                "closure" => f.closure.replace(map.next_value().map_err(fail)?).is_some(),
                "radius" => f.radius.replace(map.next_value().map_err(fail)?).is_some(),
                "knots" | "weights" | "params" => {
                    let seed = Numbers { key, failure };
                    let values = Some(map.next_value_seed(seed).map_err(fail)?);
                    let slot = match key {
                        "knots" => &mut f.knots,
                        "weights" => &mut f.weights,
                        _ => &mut f.params,
                    };
                    std::mem::replace(slot, values).is_some()
                }
                // exact: nanoseconds beyond 2^53 stay integers
                "time_span" => f
                    .time_span
                    .replace(map.next_value().map_err(fail)?)
                    .is_some(),
                "time_unit" => f
                    .time_unit
                    .replace(map.next_value().map_err(fail)?)
                    .is_some(),
                "data_times" => f
                    .data_times
                    .replace(map.next_value().map_err(fail)?)
                    .is_some(),
                "control_points" => {
                    let seed = Points { failure };
                    let points = map.next_value_seed(seed).map_err(fail)?;
                    f.control_points.replace(points).is_some()
                }
                "residuals" => {
                    let r: ResidualsIn = map.next_value().map_err(fail)?;
                    f.residuals.replace(r.per_pose).is_some()
                }
                _ => {
                    map.next_value::<IgnoredAny>()?;
                    false
                }
            };
            if seen {
                return Err(fail(de::Error::custom(format!(
                    "`{key}` appears twice: give each key once"
                ))));
            }
        }
        Ok(f)
    }
}

/// The part of `residuals` that is data; maxima and RMS follow from it.
#[derive(serde::Deserialize)]
struct ResidualsIn {
    per_pose: Vec<Residual>,
}

/// An array of numbers under a top-level key; a bad element fails at `key[i]`.
struct Numbers<'a> {
    key: &'a str,
    failure: &'a Failure,
}

impl<'de> DeserializeSeed<'de> for Numbers<'_> {
    type Value = Vec<f64>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<f64>, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Numbers<'_> {
    type Value = Vec<f64>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
        let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 16));
        loop {
            let i = values.len();
            let next = seq.next_element::<f64>().map_err(|e| {
                self.failure
                    .record(|| format!("{}[{i}]", self.key), None, e)
            })?;
            match next {
                Some(v) => values.push(v),
                None => return Ok(values),
            }
        }
    }
}

/// `control_points`: arrays of 8 numbers.
struct Points<'a> {
    failure: &'a Failure,
}

impl<'de> DeserializeSeed<'de> for Points<'_> {
    type Value = Vec<Point8>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<Point8>, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Points<'_> {
    type Value = Vec<Point8>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of control points, each an array of 8 numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<Point8>, A::Error> {
        let mut points = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 16));
        loop {
            let index = points.len();
            let seed = Point {
                index,
                failure: self.failure,
            };
            let next = seq.next_element_seed(seed).map_err(|e| {
                self.failure
                    .record(|| format!("control_points[{index}]"), None, e)
            })?;
            match next {
                Some(p) => points.push(p),
                None => return Ok(points),
            }
        }
    }
}

/// One control point: exactly 8 numbers.
struct Point<'a> {
    index: usize,
    failure: &'a Failure,
}

impl<'de> DeserializeSeed<'de> for Point<'_> {
    type Value = Point8;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Point8, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Point<'_> {
    type Value = Point8;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a control point, an array of 8 image coordinates")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Point8, A::Error> {
        let i = self.index;
        let mut p = Point8::zeros();
        for j in 0..8 {
            let fail = |e: A::Error| {
                self.failure
                    .record(|| format!("control_points[{i}][{j}]"), None, e)
            };
            match seq.next_element::<f64>().map_err(fail)? {
                Some(v) => p[j] = v,
                None => return Err(de::Error::invalid_length(j, &self)),
            }
        }
        match seq.next_element::<IgnoredAny>()? {
            None => Ok(p),
            Some(_) => Err(de::Error::custom(
                "more than 8 numbers: a control point has 8 image coordinates",
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Export, OutputFormat, Timestamps, write_motion};
    use motion_core::Pose;
    use motion_core::design::{ControlOptions, FitOptions, Parametrization, control_motion, fit};

    fn poses() -> Vec<Pose> {
        (0..9)
            .map(|k| {
                let a = 0.37 * k as f64;
                Pose::try_from_xyzw(
                    [0.3 * a.sin(), -0.1 * a, (a / 2.).sin(), (a / 2.).cos()],
                    [3.0 * a.cos(), a.sin(), 0.7 * a],
                )
                .unwrap()
            })
            .collect()
    }

    fn saved(
        design: &Design,
        time_span: Option<TimeSpan>,
        residuals: Option<&Residuals>,
    ) -> Vec<u8> {
        saved_with(design, time_span, None, residuals)
    }

    fn saved_with(
        design: &Design,
        time_span: Option<TimeSpan>,
        data_times: Option<&Timestamps>,
        residuals: Option<&Residuals>,
    ) -> Vec<u8> {
        let export = Export {
            design,
            resolution: 10,
            velocities: false,
            time_span,
            data_times,
            residuals,
            gltf: Default::default(),
        };
        let mut out = Vec::new();
        write_motion(OutputFormat::Json, &export, &mut out).unwrap();
        out
    }

    /// A written fit with time parameters, as text to edit.
    fn text() -> String {
        let poses = poses();
        let times: Vec<f64> = (0..poses.len())
            .map(|k| 100.0 + 0.1 * (k * k) as f64)
            .collect();
        let options = FitOptions {
            control_points: Some(6),
            method: Method::Polar,
            params: Parametrization::Time,
            ..FitOptions::default()
        };
        let times = Timestamps::from_seconds(times).unwrap();
        let design = fit(&poses, Some(&times), &options).unwrap();
        let residuals = design.residuals(&poses).unwrap().unwrap();
        let json = saved_with(&design, times.span(), Some(&times), Some(&residuals));
        String::from_utf8(json).unwrap()
    }

    fn error(text: &str) -> (String, String) {
        match parse_motion(text.as_bytes()).unwrap_err() {
            MotionError::MotionFile { path, problem } => (path, problem.to_string()),
            other => panic!("not a motion-file error: {other}"),
        }
    }

    /// `text` with the value of top-level `key` replaced by `value`.
    fn with(text: &str, key: &str, value: &str) -> String {
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        // spliced as text: the value may be JSON that serde_json refuses (1e999)
        v[key] = serde_json::json!("@value@");
        v.to_string().replace("\"@value@\"", value)
    }

    fn without(text: &str, key: &str) -> String {
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        v.as_object_mut().unwrap().remove(key);
        v.to_string()
    }

    #[test]
    fn every_job_reads_back_to_the_same_bits() {
        let poses = poses();
        let weights = Some((0..poses.len()).map(|k| 0.5 + 0.37 * k as f64).collect());
        let designs = [
            fit(&poses, None, &FitOptions::default()).unwrap(),
            fit(
                &poses,
                None,
                &FitOptions {
                    control_points: Some(5),
                    degree: 4,
                    method: Method::Polar,
                    radius: Some(std::f64::consts::PI),
                    ..FitOptions::default()
                },
            )
            .unwrap(),
            control_motion(
                &poses,
                &ControlOptions {
                    degree: 2,
                    weights,
                    method: Method::Polar,
                    ..Default::default()
                },
            )
            .unwrap(),
        ];
        for design in &designs {
            let back = parse_motion(&saved(design, None, None)).unwrap();
            let (a, b) = (design.motion.curve(), back.design.motion.curve());
            assert_eq!(a, b, "{}", design.mode);
            assert_eq!(back.design.mode, design.mode);
            assert_eq!(back.design.params, design.params);
            assert_eq!(
                back.design.motion.radius().to_bits(),
                design.motion.radius().to_bits()
            );
            // the same frames, bit for bit (zero signs aside: files write 0 for -0)
            let (fa, fb) = (
                design.motion.sample(333).unwrap(),
                back.design.motion.sample(333).unwrap(),
            );
            assert_eq!(fa, fb);
        }
    }

    #[test]
    fn closed_motions_read_back_closed_and_broken_loops_are_named() {
        let poses = poses();
        let designs = [
            fit(
                &poses,
                None,
                &FitOptions {
                    closed: true,
                    ..FitOptions::default()
                },
            )
            .unwrap(),
            control_motion(
                &poses,
                &ControlOptions {
                    degree: 2,
                    closed: true,
                    ..Default::default()
                },
            )
            .unwrap(),
        ];
        for design in &designs {
            let json = saved(design, None, None);
            let text = String::from_utf8(json.clone()).unwrap();
            assert!(text.contains("\"closed\":true"), "{}", design.mode);
            let back = parse_motion(&json).unwrap();
            assert!(back.design.motion.is_closed());
            assert_eq!(back.design.motion.curve(), design.motion.curve());
            assert_eq!(
                design.motion.sample(101).unwrap(),
                back.design.motion.sample(101).unwrap()
            );
        }
        let text = String::from_utf8(saved(&designs[0], None, None)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        // a knot off the period
        v["knots"][12] = serde_json::json!(7.5);
        let (path, message) = error(&v.to_string());
        assert_eq!(path, "knots[12]");
        assert!(message.contains("period 1"), "{message}");
        // a repeated control point that does not repeat
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["control_points"][9][0] = serde_json::json!(123.0);
        let (path, message) = error(&v.to_string());
        assert_eq!(path, "control_points[9]");
        assert!(message.contains("must equal control point 0"), "{message}");
        // without the key, periodic knots are not clamped
        let (path, _) = error(&without(&text, "closed"));
        assert_eq!(path, "knots[0]");
    }

    #[test]
    fn an_anti_periodic_loop_reads_back_bit_identical_and_its_sign_is_checked() {
        // one full turn about z round a circle: the quaternion comes back negated
        let orbit: Vec<Pose> = (0..9)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 9.0;
                let (s, c) = (0.5 * a).sin_cos();
                Pose::try_from_xyzw([0.1, 0.0, s, c], [4.0 * a.cos(), 4.0 * a.sin(), 1.0]).unwrap()
            })
            .collect();
        for method in Method::ALL {
            let options = FitOptions {
                closed: true,
                method,
                ..FitOptions::default()
            };
            let design = fit(&orbit, None, &options).unwrap();
            assert_eq!(design.motion.closure(), Some(Closure::AntiPeriodic));
            let text = String::from_utf8(saved(&design, None, None)).unwrap();
            assert!(text.contains("\"closure\":\"anti-periodic\""), "{text}");
            let back = parse_motion(text.as_bytes()).unwrap();
            assert_eq!(back.design.motion.closure(), Some(Closure::AntiPeriodic));
            assert_eq!(back.design.motion.curve(), design.motion.curve());
            assert_eq!(
                design.motion.sample(101).unwrap(),
                back.design.motion.sample(101).unwrap()
            );
            // without the sign, the repeated control points do not repeat
            let (path, message) = error(&without(&text, "closure"));
            assert_eq!(path, "control_points[9]");
            assert!(message.contains("must equal control point 0"), "{message}");
            let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
            v["control_points"][10][3] = serde_json::json!(0.5);
            let (path, message) = error(&v.to_string());
            assert_eq!(path, "control_points[10]");
            assert!(
                message.contains("must be minus control point 1"),
                "{message}"
            );
            v["closure"] = serde_json::json!("twisted");
            let (path, message) = error(&v.to_string());
            assert_eq!(path, "closure");
            assert!(message.contains("anti-periodic"), "{message}");
        }
        // a closure without a loop
        let open = fit(&orbit, None, &FitOptions::default()).unwrap();
        let text = String::from_utf8(saved(&open, None, None)).unwrap();
        assert!(!text.contains("closure"));
        let with = text.replacen('{', "{\"closure\":\"periodic\",", 1);
        let (path, message) = error(&with);
        assert_eq!(path, "closure");
        assert!(message.contains("\"closed\": true"), "{message}");
    }

    #[test]
    fn thousands_of_seventeen_digit_numbers_read_back_exactly() {
        // serde_json parses floats exactly only with its float_roundtrip feature
        let poses: Vec<Pose> = (0..3000)
            .map(|k| {
                let a = k as f64 * 0.7310585786300049;
                Pose::try_from_xyzw(
                    [a.sin(), (1.3 * a).cos(), (0.7 * a).sin(), 1.1],
                    [a.cos() * 1e3, a.sin() / 7.0, (a * a).sqrt()],
                )
                .unwrap()
            })
            .collect();
        let options = ControlOptions {
            degree: 5,
            align: false,
            weights: Some((0..3000).map(|k| 1.0 + (k as f64).sqrt() / 3.0).collect()),
            ..Default::default()
        };
        let design = control_motion(&poses, &options).unwrap();
        let back = parse_motion(&saved(&design, None, None)).unwrap();
        let (a, b) = (design.motion.curve(), back.design.motion.curve());
        let weights = a.weights().iter().zip(b.weights()).filter(|(x, y)| x != y);
        assert_eq!(weights.count(), 0, "weights that changed");
        let coordinates = a
            .control_points()
            .iter()
            .zip(b.control_points())
            .flat_map(|(x, y)| x.iter().zip(y.iter()).filter(|(x, y)| x != y));
        assert_eq!(coordinates.count(), 0, "coordinates that changed");
    }

    #[test]
    fn time_span_and_residuals_come_back() {
        let text = text();
        let back = parse_motion(text.as_bytes()).unwrap();
        assert_eq!(
            back.time_span,
            Some(TimeSpan {
                first: Time::Seconds(100.0),
                last: Time::Seconds(106.4)
            })
        );
        assert_eq!(back.residuals.as_ref().unwrap().per_pose.len(), 9);
        assert_eq!(back.design.mode, Mode::Approximation);
        // and write again to the same text
        let data = back.data_times.as_ref();
        let again = saved_with(&back.design, back.time_span, data, back.residuals.as_ref());
        assert_eq!(String::from_utf8(again).unwrap(), text);
    }

    #[test]
    fn data_times_come_back_exactly_and_are_checked() {
        let text = text();
        let back = parse_motion(text.as_bytes()).unwrap();
        let data = back.data_times.unwrap();
        assert_eq!(data.len(), 9);
        assert_eq!(data.seconds().unwrap()[3], 100.0 + 0.1 * 9.0);
        // older files have none
        let old = parse_motion(without(&text, "data_times").as_bytes()).unwrap();
        assert!(old.data_times.is_none());
        // nanoseconds beyond 2^53 stay exact integers
        let poses = poses();
        let base = 1_403_636_579_758_555_392_i64;
        let ns = Timestamps::from_nanoseconds((0..9).map(|k| base + k * 5_000_001).collect());
        let options = FitOptions {
            params: Parametrization::Time,
            ..FitOptions::default()
        };
        let design = fit(&poses, Some(&ns), &options).unwrap();
        let json = saved_with(&design, ns.span(), Some(&ns), None);
        let back = parse_motion(&json).unwrap().data_times.unwrap();
        assert_eq!(back.nanoseconds(), ns.nanoseconds());
        let cases = [
            ("[100, 100.1]", "data_times", "from the first time"),
            (
                "[100, 100.1, 100.4, 100.2, 101.6, 102.5, 103.6, 104.9, 106.4]",
                "data_times[3]",
                "not below the one before",
            ),
            ("[100, \"x\"]", "data_times", "invalid type"),
            (
                "[100, 106.4]",
                "data_times",
                "2 data times for 9 data parameters",
            ),
        ];
        for (value, path, message) in cases {
            let (p, m) = error(&with(&text, "data_times", value));
            assert_eq!(p, path, "{value}: {m}");
            assert!(m.contains(message), "{value}: {m}");
        }
        // times that would not read back are not written
        let other = Timestamps::from_nanoseconds((0..8).map(|k| base + k).collect());
        let json = saved_with(&design, ns.span(), Some(&other), None);
        assert!(parse_motion(&json).unwrap().data_times.is_none());
        let (p, m) = error(&without(&text, "time_span"));
        assert_eq!(p, "data_times");
        assert!(m.contains("data times need \"time_span\""), "{m}");
    }

    #[test]
    fn unknown_keys_and_frames_are_skipped() {
        let text = with(&text(), "smoothing", r#"{"lambda": 0.5, "gcv": 1e-3}"#);
        let text = with(&text, "frames", r#"[{"anything": [1, 2, {"x": null}]}]"#);
        assert!(parse_motion(text.as_bytes()).is_ok());
        let text = without(&without(&text, "frames"), "residuals");
        assert!(parse_motion(text.as_bytes()).unwrap().residuals.is_none());
    }

    #[test]
    fn not_json_is_placed_at_a_line_and_column() {
        let e = parse_motion(b"{\"version\": 1,\n  \"mode\": x}").unwrap_err();
        assert!(
            matches!(
                e,
                MotionError::Parse {
                    line: 2,
                    column: 11,
                    ..
                }
            ),
            "{e}"
        );
        let text = text();
        let e = parse_motion(&text.as_bytes()[..text.len() / 2]).unwrap_err();
        assert!(matches!(e, MotionError::Parse { .. }), "{e}");
        assert!(e.to_string().contains("EOF"), "{e}");
        let e = parse_motion(b"[1, 2]").unwrap_err();
        assert!(
            e.to_string()
                .contains("expected a JSON object; a saved motion is"),
            "{e}"
        );
        assert!(matches!(parse_motion(b""), Err(MotionError::Parse { .. })));
    }

    #[test]
    fn version_is_checked_first() {
        let text = text();
        assert!(text.starts_with("{\"version\":1,"));
        for bad in ["2", "\"1\"", "1.5", "null"] {
            let (path, message) = error(&with(&text, "version", bad));
            assert_eq!(path, "version");
            assert!(
                message.contains(&format!("version {bad} is not")),
                "{message}"
            );
        }
        // a later version's file fails on its version, whatever else it holds
        let (path, _) = error(r#"{"version": 2, "knots": "elsewhere"}"#);
        assert_eq!(path, "version");
        let (path, message) = error(&without(&text, "version"));
        assert_eq!(
            (path.as_str(), message.starts_with("missing")),
            ("version", true)
        );
    }

    #[test]
    fn each_missing_key_is_named() {
        let text = text();
        for key in [
            "mode",
            "method",
            "degree",
            "radius",
            "knots",
            "control_points",
            "weights",
        ] {
            let (path, message) = error(&without(&text, key));
            assert_eq!(path, key);
            assert!(
                message.starts_with("missing: a saved motion needs"),
                "{message}"
            );
        }
    }

    #[test]
    fn bad_values_are_named_by_their_path() {
        let text = text();
        let cases = [
            (
                "knots",
                "[0, 0, 0, 0, 0.5, \"x\"]",
                "knots[5]",
                "invalid type: string",
            ),
            (
                "knots",
                "[0, 0, 0, 0, 0.5, 1e999]",
                "knots[5]",
                "out of range",
            ),
            (
                "knots",
                "[0, 0, 0, 0, 0.6, 0.5, 1, 1, 1, 1]",
                "knots[5]",
                "must not decrease",
            ),
            (
                "knots",
                "[0, 0, 0, 0, 0.5, 1, 1, 1, 1]",
                "knots",
                "9 knots given, but 6 control points",
            ),
            (
                "knots",
                "[0, 0, 0, 0.1, 0.5, 0.6, 1, 1, 1, 1]",
                "knots[3]",
                "not clamped",
            ),
            ("knots", "{}", "knots", "expected an array of numbers"),
            (
                "weights",
                "[1, 1, 1, 0, 1, 1]",
                "weights[3]",
                "weight w3 is 0",
            ),
            ("weights", "[1, 1, -2, 1, 1, 1]", "weights[2]", "positive"),
            (
                "weights",
                "[1, 1]",
                "weights",
                "2 weights given for 6 control points",
            ),
            ("degree", "0", "degree", "out of range"),
            ("degree", "2.5", "degree", "invalid type"),
            ("degree", "99", "degree", "out of range"),
            ("radius", "-1", "radius", "positive"),
            ("method", "\"quat\"", "method", "choose dq or polar"),
            ("mode", "\"fit\"", "mode", "unknown mode"),
            ("params", "[0, 0.5, 0.4]", "params[2]", "not below"),
            ("time_span", "[1, 1]", "time_span", "first < last"),
            ("time_unit", "\"ns\"", "time_span", "integers for time_unit"),
            (
                "control_points",
                "[[1, 2, 3]]",
                "control_points[0]",
                "invalid length 3",
            ),
            ("control_points", "7", "control_points", "invalid type"),
        ];
        for (key, value, want_path, want) in cases {
            let (path, message) = error(&with(&text, key, value));
            assert_eq!(path, want_path, "{key} = {value}: {message}");
            assert!(message.contains(want), "{key} = {value}: {message}");
        }
    }

    #[test]
    fn control_point_coordinates_are_named() {
        let text = text();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["control_points"][2][5] = serde_json::json!("five");
        let (path, message) = error(&v.to_string());
        assert_eq!(path, "control_points[2][5]");
        assert!(message.contains("expected f64"), "{message}");
        v["control_points"][2] = serde_json::json!([0, 1, 2, 3, 4, 5, 6, 7, 8]);
        let (path, message) = error(&v.to_string());
        assert_eq!(path, "control_points[2]");
        assert!(message.contains("more than 8"), "{message}");
        // one control point fewer: the knots no longer agree
        v["control_points"][2] = serde_json::json!([0, 1, 2, 3, 4, 5, 6, 7]);
        v["control_points"].as_array_mut().unwrap().truncate(5);
        let (path, message) = error(&v.to_string());
        assert_eq!(path, "knots");
        assert!(
            message.contains("10 knots given, but 5 control points"),
            "{message}"
        );
    }

    #[test]
    fn duplicate_keys_are_refused() {
        let text = text();
        let doubled = text.replacen("\"degree\":3,", "\"degree\":3,\"degree\":2,", 1);
        let (path, message) = error(&doubled);
        assert_eq!(path, "degree");
        assert!(message.contains("appears twice"), "{message}");
    }
}
