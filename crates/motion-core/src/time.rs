//! Timestamps as pose files write them: the exact text, its unit, and exact
//! differences (docs/math.md §8).
//!
//! TUM times are seconds, read as the nearest f64 and differenced in f64; EuRoC times
//! are integer nanoseconds (about 1.4e18, beyond f64's 2^53) and are differenced in
//! integers before any conversion to f64. Each time keeps the text it was read from, so
//! that a file's `1311868229.5760` is written back as `1311868229.5760`.

use std::fmt;

use crate::MotionError;

/// The unit of a file's timestamps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum TimeUnit {
    /// Seconds, any decimal number (TUM, JSON).
    #[serde(rename = "s")]
    Seconds,
    /// Integer nanoseconds (EuRoC).
    #[serde(rename = "ns")]
    Nanoseconds,
}

impl TimeUnit {
    /// The unit's symbol: `s` or `ns`.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Seconds => "s",
            Self::Nanoseconds => "ns",
        }
    }
}

impl fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// One time (or a difference of two) in its unit.
///
/// Ordering compares values of one unit; times of different units are not ordered.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub enum Time {
    /// Seconds.
    Seconds(f64),
    /// Integer nanoseconds.
    Nanoseconds(i64),
}

impl Time {
    /// Its unit.
    pub fn unit(self) -> TimeUnit {
        match self {
            Self::Seconds(_) => TimeUnit::Seconds,
            Self::Nanoseconds(_) => TimeUnit::Nanoseconds,
        }
    }

    /// The integer nanoseconds of this time (converted by [`Time::to_unit`]).
    pub fn nanoseconds(self) -> i64 {
        match self.to_unit(TimeUnit::Nanoseconds) {
            Self::Nanoseconds(ns) => ns,
            Self::Seconds(_) => 0,
        }
    }

    /// The nearest f64 number of seconds.
    pub fn as_seconds(self) -> f64 {
        match self {
            Self::Seconds(s) => s,
            Self::Nanoseconds(ns) => ns as f64 / 1e9,
        }
    }

    /// The same time in `unit`: nanoseconds become the nearest f64 seconds; seconds
    /// become the nanosecond nearest to the shortest decimal that reads back as the
    /// same f64 (so `1311868229.576` is `1311868229576000000` ns, not a neighbour f64
    /// multiplication would round to), saturating at the ends of i64.
    pub fn to_unit(self, unit: TimeUnit) -> Time {
        match (self, unit) {
            (Self::Seconds(s), TimeUnit::Nanoseconds) => Self::Nanoseconds(
                decimal_seconds_to_ns(&shortest_text(s)).unwrap_or(if s < 0.0 {
                    i64::MIN
                } else {
                    i64::MAX
                }),
            ),
            (Self::Nanoseconds(_), TimeUnit::Seconds) => Self::Seconds(self.as_seconds()),
            _ => self,
        }
    }

    /// `self - earlier` in f64 seconds, taken exactly in integers for nanoseconds
    /// before the one rounding to f64. `earlier` is converted to `self`'s unit first.
    pub fn seconds_since(self, earlier: Time) -> f64 {
        match (self, earlier.to_unit(self.unit())) {
            (Self::Nanoseconds(a), Self::Nanoseconds(b)) => (a as i128 - b as i128) as f64 / 1e9,
            (a, b) => a.as_seconds() - b.as_seconds(),
        }
    }
}

impl fmt::Display for Time {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Seconds(s) => write!(f, "{s} s"),
            Self::Nanoseconds(ns) => write!(f, "{ns} ns"),
        }
    }
}

/// The first and last time of a trajectory, which define time parameters
/// `u(tau) = (tau - tau_0) / (tau_m - tau_0)` (docs/math.md §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeSpan {
    /// `tau_0`.
    pub first: Time,
    /// `tau_m`.
    pub last: Time,
}

impl TimeSpan {
    /// The span's unit (that of `first`).
    pub fn unit(&self) -> TimeUnit {
        self.first.unit()
    }

    /// `tau_m - tau_0` in seconds.
    pub fn seconds(&self) -> f64 {
        self.last.seconds_since(self.first)
    }

    /// The curve parameter of time `tau`: `(tau - tau_0) / (tau_m - tau_0)`, the
    /// difference taken in the span's unit (integers for nanoseconds), at most 1.
    /// Data parameters are computed by this very function, so sampling at a pose's own
    /// time returns that pose. A time outside the span gives `u` outside `[0, 1]`; a
    /// span of zero length gives NaN.
    ///
    /// ```
    /// use motion_core::time::{Time, TimeSpan};
    /// let span = TimeSpan { first: Time::Nanoseconds(1_403_636_579_758_555_392), last: Time::Nanoseconds(1_403_636_579_768_555_392) };
    /// assert_eq!(span.parameter(Time::Nanoseconds(1_403_636_579_761_055_392)), 0.25);
    /// assert_eq!(span.parameter(span.last), 1.0);
    /// ```
    pub fn parameter(&self, tau: Time) -> f64 {
        let unit = self.unit();
        let (tau, last) = (tau.to_unit(unit), self.last.to_unit(unit));
        let (elapsed, total) = match (tau, last, self.first) {
            (Time::Nanoseconds(t), Time::Nanoseconds(l), Time::Nanoseconds(f)) => (
                (t as i128 - f as i128) as f64,
                (l as i128 - f as i128) as f64,
            ),
            (t, l, f) => (
                t.as_seconds() - f.as_seconds(),
                l.as_seconds() - f.as_seconds(),
            ),
        };
        (elapsed / total).min(1.0)
    }

    /// Whether `tau_0 <= tau <= tau_m`, compared in the span's unit.
    pub fn contains(&self, tau: Time) -> bool {
        let unit = self.unit();
        let tau = tau.to_unit(unit);
        self.first <= tau && tau <= self.last.to_unit(unit)
    }

    /// The time at parameter `u`: `tau_0 + u (tau_m - tau_0)`, rounded to the nearest
    /// nanosecond for nanosecond spans (`u` 0 and 1 give the ends exactly).
    pub fn time_at(&self, u: f64) -> Time {
        match (self.first, self.last.to_unit(self.unit())) {
            (Time::Nanoseconds(f), Time::Nanoseconds(l)) => {
                let offset = (u * (l as i128 - f as i128) as f64).round() as i128;
                Time::Nanoseconds(
                    (f as i128 + offset).clamp(i64::MIN as i128, i64::MAX as i128) as i64,
                )
            }
            (_, l) if u == 1.0 => l,
            (f, l) => Time::Seconds(f.as_seconds() + u * (l.as_seconds() - f.as_seconds())),
        }
    }
}

/// Per-pose timestamps: values in one unit, and the text each was read from, kept in
/// one buffer (no allocation per time).
///
/// ```
/// use motion_core::time::{Time, TimeUnit, Timestamps};
/// let t = Timestamps::parse_texts(["1311868229.5760", "1311868229.6"], TimeUnit::Seconds).unwrap();
/// assert_eq!(t.text(0), "1311868229.5760");
/// assert_eq!(t.get(1), Some(Time::Seconds(1311868229.6)));
/// let ns = Timestamps::from_nanoseconds(vec![1_403_636_579_758_555_392, 1_403_636_579_763_555_584]);
/// assert_eq!(ns.text(1), "1403636579763555584");
/// assert_eq!(ns.seconds_since_first(1), 0.005000192); // exact difference, one rounding
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Timestamps {
    values: Values,
    /// The texts, back to back.
    text: String,
    /// The end of text `k` in `text`; it starts where text `k - 1` ends.
    ends: Vec<usize>,
}

#[derive(Debug, Clone, PartialEq)]
enum Values {
    Seconds(Vec<f64>),
    Nanoseconds(Vec<i64>),
}

impl Timestamps {
    /// Times in seconds, their texts the shortest that read back to the same f64.
    ///
    /// # Errors
    /// [`MotionError::InvalidPose`] for a NaN or infinite time (indexed by its pose).
    pub fn from_seconds(values: Vec<f64>) -> Result<Self, MotionError> {
        if let Some(index) = values.iter().position(|t| !t.is_finite()) {
            return Err(MotionError::InvalidPose {
                index,
                problem: crate::error::PoseProblem::NonFinite { part: "timestamp" },
            });
        }
        let mut builder = TimestampsBuilder::default();
        let mut text = String::new();
        for &v in &values {
            text.clear();
            push_shortest(if v == 0.0 { 0.0 } else { v }, &mut text);
            builder.push_text(&text);
        }
        Ok(Self {
            values: Values::Seconds(values),
            text: builder.text,
            ends: builder.ends,
        })
    }

    /// Times a pose parser assembled: the values in `unit` (the other unit's vector
    /// is empty), their texts back to back in `text`, text `k` ending at `ends[k]`.
    /// Nothing is checked: the parser has read each value from its text, and `ends`
    /// rises to `text.len()` at char boundaries (else [`Timestamps::text`] panics).
    pub fn from_parsed(
        unit: TimeUnit,
        seconds: Vec<f64>,
        nanoseconds: Vec<i64>,
        text: String,
        ends: Vec<usize>,
    ) -> Self {
        Self {
            values: match unit {
                TimeUnit::Seconds => Values::Seconds(seconds),
                TimeUnit::Nanoseconds => Values::Nanoseconds(nanoseconds),
            },
            text,
            ends,
        }
    }

    /// Times in integer nanoseconds, their texts the decimal integers.
    pub fn from_nanoseconds(values: Vec<i64>) -> Self {
        let mut builder = TimestampsBuilder::default();
        for &v in &values {
            builder.push_integer(v);
        }
        Self {
            values: Values::Nanoseconds(values),
            text: builder.text,
            ends: builder.ends,
        }
    }

    /// Times parsed from their texts in `unit`, each text kept as given.
    ///
    /// # Errors
    /// [`MotionError::InvalidTime`] naming the index of the first text that is not a
    /// finite number (seconds) or a non-negative integer (nanoseconds).
    pub fn parse_texts<'a>(
        texts: impl IntoIterator<Item = &'a str>,
        unit: TimeUnit,
    ) -> Result<Self, MotionError> {
        let mut builder = TimestampsBuilder::new(unit);
        for (index, text) in texts.into_iter().enumerate() {
            builder
                .push(text)
                .map_err(|problem| MotionError::InvalidTime { index, problem })?;
        }
        Ok(builder.finish())
    }

    /// How many times.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Their unit.
    pub fn unit(&self) -> TimeUnit {
        match self.values {
            Values::Seconds(_) => TimeUnit::Seconds,
            Values::Nanoseconds(_) => TimeUnit::Nanoseconds,
        }
    }

    /// Time `k`.
    pub fn get(&self, k: usize) -> Option<Time> {
        match &self.values {
            Values::Seconds(v) => v.get(k).map(|&s| Time::Seconds(s)),
            Values::Nanoseconds(v) => v.get(k).map(|&ns| Time::Nanoseconds(ns)),
        }
    }

    /// The text time `k` was read from (or formatted as). Panics when `k >= len()`.
    pub fn text(&self, k: usize) -> &str {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        &self.text[start..self.ends[k]]
    }

    /// All times, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Time> + '_ {
        (0..self.len()).map(|k| self.get(k).unwrap_or(Time::Seconds(f64::NAN)))
    }

    /// All times as f64 seconds (nearest; lossy for nanoseconds near 1.4e18).
    pub fn to_seconds(&self) -> Vec<f64> {
        match &self.values {
            Values::Seconds(v) => v.clone(),
            Values::Nanoseconds(v) => v.iter().map(|&ns| ns as f64 / 1e9).collect(),
        }
    }

    /// The nanosecond values, when that is the unit.
    pub fn nanoseconds(&self) -> Option<&[i64]> {
        match &self.values {
            Values::Nanoseconds(v) => Some(v),
            Values::Seconds(_) => None,
        }
    }

    /// The second values, when that is the unit.
    pub fn seconds(&self) -> Option<&[f64]> {
        match &self.values {
            Values::Seconds(v) => Some(v),
            Values::Nanoseconds(_) => None,
        }
    }

    /// `tau_k - tau_0` in seconds, the difference exact in integers for nanoseconds.
    /// Panics when `k >= len()`.
    pub fn seconds_since_first(&self, k: usize) -> f64 {
        match &self.values {
            Values::Seconds(v) => v[k] - v[0],
            Values::Nanoseconds(v) => (v[k] as i128 - v[0] as i128) as f64 / 1e9,
        }
    }

    /// The first and last time, `None` when empty.
    pub fn span(&self) -> Option<TimeSpan> {
        Some(TimeSpan {
            first: self.get(0)?,
            last: self.get(self.len().checked_sub(1)?)?,
        })
    }

    /// The same instants in `unit`, converted exactly from the decimal text: seconds
    /// become integer nanoseconds (rounded to the nearest, ties away from zero, when the
    /// text has more than nine decimals), nanoseconds become decimal seconds
    /// (`1403636579758555392` -> `1403636579.758555392`).
    ///
    /// # Errors
    /// [`MotionError::InvalidTime`] for a second count beyond the nanoseconds of i64, or
    /// negative.
    ///
    /// ```
    /// use motion_core::time::{TimeUnit, Timestamps};
    /// let s = Timestamps::parse_texts(["1403636579.758555392", "0.5"], TimeUnit::Seconds).unwrap();
    /// let ns = s.to_unit(TimeUnit::Nanoseconds).unwrap();
    /// assert_eq!(ns.nanoseconds(), Some(&[1_403_636_579_758_555_392, 500_000_000][..]));
    /// assert_eq!(ns.to_unit(TimeUnit::Seconds).unwrap().text(0), "1403636579.758555392");
    /// ```
    pub fn to_unit(&self, unit: TimeUnit) -> Result<Self, MotionError> {
        if unit == self.unit() {
            return Ok(self.clone());
        }
        let mut builder = TimestampsBuilder::new(unit);
        let mut scratch = String::new();
        for k in 0..self.len() {
            let text = self.text(k);
            let converted = match unit {
                TimeUnit::Nanoseconds => {
                    let ns = decimal_seconds_to_ns(text)
                        .filter(|ns| *ns >= 0)
                        .ok_or_else(|| MotionError::InvalidTime {
                            index: k,
                            problem: TimeProblem::NotNanoseconds {
                                found: text.to_string(),
                            },
                        })?;
                    builder.push_nanoseconds(ns);
                    continue;
                }
                TimeUnit::Seconds => {
                    scratch.clear();
                    ns_to_decimal_seconds(self.nanoseconds().map_or(0, |v| v[k]), &mut scratch);
                    scratch.as_str()
                }
            };
            builder
                .push(converted)
                .map_err(|problem| MotionError::InvalidTime { index: k, problem })?;
        }
        Ok(builder.finish())
    }
}

/// What is wrong with a time's text.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TimeProblem {
    /// Not a finite decimal number of seconds.
    NotSeconds {
        /// The text.
        found: String,
    },
    /// Not a non-negative integer number of nanoseconds within i64.
    NotNanoseconds {
        /// The text.
        found: String,
    },
}

impl fmt::Display for TimeProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotSeconds { found } => write!(
                f,
                "`{found}` is not a time in seconds: give a finite decimal number"
            ),
            Self::NotNanoseconds { found } => write!(
                f,
                "`{found}` is not a time in nanoseconds: give a non-negative integer below 2^63 (EuRoC timestamps are integer nanoseconds)"
            ),
        }
    }
}

/// Collects times and their texts (what parsers fill, piece by piece).
#[derive(Debug, Default)]
pub struct TimestampsBuilder {
    seconds: Vec<f64>,
    nanoseconds: Vec<i64>,
    nanos: bool,
    text: String,
    ends: Vec<usize>,
}

impl TimestampsBuilder {
    /// An empty builder of times in `unit`.
    pub fn new(unit: TimeUnit) -> Self {
        Self {
            nanos: unit == TimeUnit::Nanoseconds,
            ..Self::default()
        }
    }

    fn push_text(&mut self, text: &str) {
        self.text.push_str(text);
        self.ends.push(self.text.len());
    }

    /// Adds the decimal text of `value` (and no value).
    fn push_integer(&mut self, value: i64) {
        use std::fmt::Write;
        let _ = write!(self.text, "{value}");
        self.ends.push(self.text.len());
    }

    /// Adds a time in seconds whose value was already parsed from `text`.
    pub fn push_seconds(&mut self, value: f64, text: &str) {
        self.seconds.push(value);
        self.push_text(text);
    }

    fn push_nanoseconds(&mut self, value: i64) {
        self.nanoseconds.push(value);
        self.push_integer(value);
    }

    /// Adds a time in nanoseconds whose value was already parsed from `text`.
    pub fn push_nanoseconds_text(&mut self, value: i64, text: &str) {
        self.nanoseconds.push(value);
        self.push_text(text);
    }

    /// Parses and adds one text in the builder's unit.
    ///
    /// # Errors
    /// [`TimeProblem::NotNanoseconds`] for a nanosecond text that is not a
    /// non-negative integer within i64, [`TimeProblem::NotSeconds`] for a second text
    /// that is not a finite decimal number.
    pub fn push(&mut self, text: &str) -> Result<(), TimeProblem> {
        if self.nanos {
            let ns = parse_nanoseconds(text).ok_or_else(|| TimeProblem::NotNanoseconds {
                found: text.to_string(),
            })?;
            self.push_nanoseconds_text(ns, text);
        } else {
            let s = parse_seconds(text).ok_or_else(|| TimeProblem::NotSeconds {
                found: text.to_string(),
            })?;
            self.push_seconds(s, text);
        }
        Ok(())
    }

    /// The times, in the unit of what was pushed (the builder's own when empty).
    pub fn finish(self) -> Timestamps {
        let nanos = self.nanos || !self.nanoseconds.is_empty();
        Timestamps {
            values: if nanos {
                Values::Nanoseconds(self.nanoseconds)
            } else {
                Values::Seconds(self.seconds)
            },
            text: self.text,
            ends: self.ends,
        }
    }
}

/// A finite decimal number.
fn parse_seconds(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A non-negative decimal integer within i64 (a leading `+` allowed), as nanosecond
/// timestamps are written.
pub fn parse_nanoseconds(text: &str) -> Option<i64> {
    let digits = text.strip_prefix('+').unwrap_or(text);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse::<i64>().ok()
}

/// Decimal seconds (`[+-]digits[.digits][e[+-]digits]`) as nanoseconds, rounded to the
/// nearest, ties away from zero; `None` when not a number or beyond i64.
fn decimal_seconds_to_ns(text: &str) -> Option<i64> {
    let (negative, rest) = match text.as_bytes().first()? {
        b'-' => (true, &text[1..]),
        b'+' => (false, &text[1..]),
        _ => (false, text),
    };
    let (mantissa, exponent) = match rest.find(['e', 'E']) {
        Some(i) => (&rest[..i], rest[i + 1..].parse::<i32>().ok()?),
        None => (rest, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    if int.is_empty() && frac.is_empty()
        || !int.bytes().chain(frac.bytes()).all(|b| b.is_ascii_digit())
    {
        return None;
    }
    // value in ns = D * 10^shift, D the digits without leading zeros
    let digits: Vec<u8> = int
        .bytes()
        .chain(frac.bytes())
        .skip_while(|&b| b == b'0')
        .map(|b| b - b'0')
        .collect();
    let shift = i64::from(exponent) + 9 - i64::try_from(frac.len()).ok()?;
    let dropped = usize::try_from(-shift).unwrap_or(0);
    let keep = digits.len().saturating_sub(dropped);
    if keep > 20 {
        return None;
    }
    let mut value: i128 = 0;
    for &d in &digits[..keep] {
        value = value * 10 + i128::from(d);
    }
    for _ in 0..shift.max(0) {
        value = value.checked_mul(10)?;
        if value > i128::from(i64::MAX) {
            return None;
        }
    }
    // the first dropped digit rounds (zero when the dropped part starts with zeros)
    let round = dropped > 0 && dropped <= digits.len() && digits[keep] >= 5;
    value += i128::from(round);
    i64::try_from(if negative { -value } else { value }).ok()
}

/// The shortest decimal that reads back as `v`, as [`push_shortest`] writes it.
fn shortest_text(v: f64) -> String {
    let mut text = String::new();
    push_shortest(v, &mut text);
    text
}

/// Appends the shortest decimal that reads back as the same f64 as `v`, laid out as
/// the ryu crate lays it out (`2.0`, `12.34`, `0.001234`, `1e30`, `1.234e-7`): these
/// texts are written back to pose files, so their form is part of the output. Rust's
/// `{:e}` gives the same shortest digits; only the layout is chosen here. NaN and
/// infinities are written as `{}` writes them.
fn push_shortest(v: f64, out: &mut String) {
    use std::fmt::Write;
    if !v.is_finite() {
        let _ = write!(out, "{v}");
        return;
    }
    if v.is_sign_negative() {
        out.push('-');
    }
    if v == 0.0 {
        out.push_str("0.0");
        return;
    }
    // |v| = 0.digits * 10^kk
    let (digits, kk) = shortest_digits(v.abs());
    let length = digits.len() as i32;
    let zeros = |out: &mut String, n: i32| out.extend((0..n).map(|_| '0'));
    if length <= kk && kk <= 16 {
        out.push_str(&digits);
        zeros(out, kk - length);
        out.push_str(".0");
    } else if 0 < kk && kk <= 16 {
        let (int, frac) = digits.split_at(kk as usize);
        let _ = write!(out, "{int}.{frac}");
    } else if -5 < kk && kk <= 0 {
        out.push_str("0.");
        zeros(out, -kk);
        out.push_str(&digits);
    } else {
        let (first, rest) = digits.split_at(1);
        let point = if rest.is_empty() { "" } else { "." };
        let _ = write!(out, "{first}{point}{rest}e{}", kk - 1);
    }
}

/// The digits of `v` (positive, finite) in scientific notation with `precision`
/// digits after the point (`None`: the shortest that read back as `v`), and the power
/// `kk` with `10^(kk - 1) <= v < 10^kk` (that of the digits, after rounding).
fn scientific_digits(v: f64, precision: Option<usize>) -> (String, i32) {
    let text = match precision {
        None => format!("{v:e}"),
        Some(p) => format!("{v:.p$e}"),
    };
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let digits = mantissa.chars().filter(char::is_ascii_digit).collect();
    (digits, exponent.parse::<i32>().unwrap_or(0) + 1)
}

/// The shortest digits that read back as `v` (positive, finite), with their `kk` as
/// [`scientific_digits`] gives it. Where two candidates are equally near `v`, ryu
/// takes the one whose last digit is even and std's `{:e}` the upper one; this takes
/// ryu's. Two candidates can both be nearest only when they are at most an ulp apart,
/// so with 16 digits or more: only those are checked, cheaply first.
fn shortest_digits(v: f64) -> (String, i32) {
    let (digits, kk) = scientific_digits(v, None);
    let n = digits.len();
    if n < 16 {
        return (digits, kk);
    }
    // a tie is exactly halfway: the digit after the candidates' last is 5, then zeros
    let is_half = |more: &str| more.starts_with('5') && more[1..].bytes().all(|b| b == b'0');
    let (near, near_kk) = scientific_digits(v, Some(n + 2));
    if near_kk != kk || !is_half(&near[n..]) {
        return (digits, kk);
    }
    // the exact decimal of an f64 has at most 767 significant digits
    let (exact, exact_kk) = scientific_digits(v, Some(800));
    if exact_kk != kk || !is_half(&exact[n..]) {
        return (digits, kk);
    }
    let lower = &exact[..n];
    let lower_is_even = lower
        .bytes()
        .last()
        .is_some_and(|d| (d - b'0').is_multiple_of(2));
    if lower_is_even && digits != lower {
        return (lower.to_string(), kk);
    }
    (digits, kk)
}

/// Appends `ns` as decimal seconds to `out`, trailing zeros of the fraction dropped
/// (one digit kept): `1500000000` is `1.5`, exactly (no f64 in between).
pub fn ns_to_decimal_seconds(ns: i64, out: &mut String) {
    use std::fmt::Write;
    let sign = if ns < 0 { "-" } else { "" };
    let abs = ns.unsigned_abs();
    let mut frac = format!("{:09}", abs % 1_000_000_000);
    while frac.len() > 1 && frac.ends_with('0') {
        frac.pop();
    }
    let _ = write!(out, "{sign}{}.{frac}", abs / 1_000_000_000);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_seconds_convert_exactly() {
        let cases = [
            ("1403636579.758555392", Some(1_403_636_579_758_555_392)),
            ("1311868229.5760", Some(1_311_868_229_576_000_000)),
            ("0.5", Some(500_000_000)),
            (".5", Some(500_000_000)),
            ("5.", Some(5_000_000_000)),
            ("1e-9", Some(1)),
            ("1.5e3", Some(1_500_000_000_000)),
            ("0.0000000004", Some(0)),
            ("0.0000000005", Some(1)),
            ("0.00000000049999", Some(0)),
            ("-2.25", Some(-2_250_000_000)),
            ("1e10", None),
            ("9223372036.854775807", Some(i64::MAX)),
            ("9223372036.854775808", None),
            ("x", None),
            ("", None),
            (".", None),
        ];
        for (text, expected) in cases {
            assert_eq!(decimal_seconds_to_ns(text), expected, "{text}");
        }
        // the same rounding as the nearest f64 times 1e9, where f64 is exact enough
        for k in 0..2000u32 {
            let s = f64::from(k) * 0.001_234_567;
            let text = format!("{s}");
            let ns = decimal_seconds_to_ns(&text).unwrap();
            assert!((ns as f64 - s * 1e9).abs() <= 1.0, "{text}");
        }
    }

    #[test]
    fn nanoseconds_format_as_seconds_and_back() {
        for ns in [
            0i64,
            1,
            999_999_999,
            1_000_000_000,
            1_403_636_579_758_555_392,
            i64::MAX,
        ] {
            let mut s = String::new();
            ns_to_decimal_seconds(ns, &mut s);
            assert_eq!(decimal_seconds_to_ns(&s), Some(ns), "{s}");
        }
        let mut s = String::new();
        ns_to_decimal_seconds(1_500_000_000, &mut s);
        assert_eq!(s, "1.5");
    }

    #[test]
    fn shortest_texts_are_those_of_ryu() {
        let mut text = String::new();
        let mut check = |v: f64| {
            text.clear();
            push_shortest(v, &mut text);
            assert_eq!(text, ryu::Buffer::new().format(v), "{v:e}");
            assert!(!v.is_finite() || text.parse::<f64>() == Ok(v), "{text}");
        };
        for v in [
            0.0,
            -0.0,
            1.0,
            2.0,
            -2.5,
            0.1,
            12.34,
            1311868229.576,
            1e15,
            1e16,
            1.5e16,
            123456789012345680.0,
            1e17,
            0.001,
            0.0001,
            0.00001,
            1.234e-5,
            1.234e-4,
            1e-7,
            1e30,
            1.234e33,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NAN,
        ] {
            check(v);
        }
        // ties: two 17-digit candidates equally near (quarter steps below 2^51)
        for k in 0..4000 {
            check(2_233_224_387_589_640.0 + f64::from(k) * 0.25);
            check(1e-300 * (1.0 + f64::from(k) * f64::EPSILON));
        }
        // every binade, and random bit patterns (a fixed xorshift)
        let mut bits = 0x9e37_79b9_7f4a_7c15_u64;
        for e in 0..2047u64 {
            check(f64::from_bits(e << 52 | (bits >> 12)));
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
        }
        for _ in 0..100_000 {
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            check(f64::from_bits(bits));
        }
    }

    #[test]
    fn parameters_use_exact_nanosecond_differences() {
        // 2^60 + small steps: f64 of the absolute times could not tell them apart
        let base = 1i64 << 60;
        let span = TimeSpan {
            first: Time::Nanoseconds(base),
            last: Time::Nanoseconds(base + 4),
        };
        assert_eq!(span.parameter(Time::Nanoseconds(base + 1)), 0.25);
        assert_eq!(span.parameter(Time::Nanoseconds(base + 3)), 0.75);
        assert!(span.parameter(Time::Nanoseconds(base - 1)) < 0.0);
        assert!(!span.contains(Time::Nanoseconds(base + 5)));
        assert!(span.contains(Time::Nanoseconds(base + 4)));
        assert_eq!(span.time_at(0.75), Time::Nanoseconds(base + 3));
        assert_eq!(span.seconds(), 4e-9);
        let s = TimeSpan {
            first: Time::Seconds(10.0),
            last: Time::Seconds(14.0),
        };
        assert_eq!(s.parameter(Time::Seconds(11.0)), 0.25);
        assert_eq!(s.time_at(1.0), Time::Seconds(14.0));
    }

    #[test]
    fn texts_are_kept_and_checked() {
        let t = Timestamps::parse_texts(["1", "+2", "003"], TimeUnit::Nanoseconds).unwrap();
        assert_eq!((t.text(0), t.text(1), t.text(2)), ("1", "+2", "003"));
        assert_eq!(t.nanoseconds(), Some(&[1, 2, 3][..]));
        for bad in ["1.5", "-1", "9223372036854775808", "", "1e3"] {
            let e = Timestamps::parse_texts(["0", bad], TimeUnit::Nanoseconds).unwrap_err();
            assert!(
                matches!(e, MotionError::InvalidTime { index: 1, .. }),
                "{bad}"
            );
        }
        assert!(Timestamps::parse_texts(["NaN"], TimeUnit::Seconds).is_err());
        assert!(Timestamps::from_seconds(vec![0.0, f64::INFINITY]).is_err());
        let s = Timestamps::from_seconds(vec![0.1, 2.0]).unwrap();
        assert_eq!((s.text(0), s.text(1)), ("0.1", "2.0"));
        assert!(
            s.to_unit(TimeUnit::Nanoseconds).unwrap().nanoseconds()
                == Some(&[100_000_000, 2_000_000_000][..])
        );
    }
}
