//! The gap rule: where a fit to timestamped data may be sampled (docs/math.md §8).
//!
//! A spline fitted to poses at times `tau_0 <= .. <= tau_m` is defined on all of
//! `[tau_0, tau_m]`, but between two data times far apart (the motion capture lost the
//! body for 12 s) it only bridges: what it gives there is not the data's motion. A
//! requested time `s` is *inside* the data iff `tau_0 <= s <= tau_m` and the step
//! `[tau_k, tau_(k+1)]` containing it is at most `max_gap` long; a time equal to a data
//! time is always inside. Steps longer than `max_gap` are the *gaps*.
//!
//! Times are compared in the data's own unit: seconds as f64, integer nanoseconds as
//! integers (EuRoC stamps lie beyond 2^53, where f64 would lose them).

use crate::MotionError;
use crate::time::{Time, TimeSpan, TimeUnit, Timestamps};

/// The default limit is this many median steps of the data.
pub const DEFAULT_GAP_STEPS: u32 = 10;

/// The longest step between consecutive data times that still counts as covered.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum MaxGap {
    /// [`DEFAULT_GAP_STEPS`] times the median of the positive steps between
    /// consecutive data times (repeated timestamps, steps of zero, do not count, so
    /// that they cannot make every step a gap). Without a positive step, no limit.
    #[default]
    MedianSteps,
    /// A limit in seconds, positive; infinity turns the rule off.
    Seconds(f64),
}

impl MaxGap {
    /// No limit: every time within `[tau_0, tau_m]` is inside.
    pub const OFF: Self = Self::Seconds(f64::INFINITY);

    /// A limit of `seconds`.
    ///
    /// # Errors
    /// [`MotionError::InvalidMaxGap`] unless `seconds` is positive (infinity allowed).
    pub fn seconds(seconds: f64) -> Result<Self, MotionError> {
        if seconds > 0.0 {
            Ok(Self::Seconds(seconds))
        } else {
            Err(MotionError::InvalidMaxGap { value: seconds })
        }
    }

    /// `Some(seconds)` as [`MaxGap::seconds`], `None` the default of ten median steps.
    ///
    /// # Errors
    /// As [`MaxGap::seconds`].
    pub fn from_option(seconds: Option<f64>) -> Result<Self, MotionError> {
        seconds.map_or(Ok(Self::MedianSteps), Self::seconds)
    }
}

/// One gap: the step from data time `pose` to `pose + 1`, longer than the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// The 0-based index of the pose before the gap; the one after is `pose + 1`.
    pub pose: usize,
    /// Its time, `tau_pose`.
    pub start: Time,
    /// `tau_(pose+1)`.
    pub end: Time,
    /// `end - start` in seconds (taken in integers for nanoseconds).
    pub seconds: f64,
}

/// Where a time lies with respect to the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Place {
    /// Within `[tau_0, tau_m]` and not in a gap.
    Inside,
    /// Before `tau_0` or after `tau_m` (or not comparable: NaN, or no data times).
    Outside,
    /// Strictly between the two data times of a gap: the index in [`Gaps::gaps`].
    InGap(usize),
}

/// The gaps of a sequence of data times under a [`MaxGap`] rule.
///
/// ```
/// use motion_core::gaps::{Gaps, MaxGap, Place};
/// use motion_core::time::{Time, TimeUnit, Timestamps};
/// let times = Timestamps::parse_texts(["0", "1", "2", "3", "15", "16"], TimeUnit::Seconds).unwrap();
/// let gaps = Gaps::of(&times, MaxGap::MedianSteps); // 10 x the median step of 1 s
/// assert_eq!(gaps.limit_seconds(), 10.0);
/// assert_eq!(gaps.gaps().len(), 1);
/// assert_eq!((gaps.gaps()[0].pose, gaps.gaps()[0].seconds), (3, 12.0));
/// assert_eq!(gaps.classify(Time::Seconds(2.5)), Place::Inside);
/// assert_eq!(gaps.classify(Time::Seconds(9.0)), Place::InGap(0));
/// assert_eq!(gaps.classify(Time::Seconds(15.0)), Place::Inside); // a data time
/// assert_eq!(gaps.classify(Time::Seconds(16.5)), Place::Outside);
/// let off = Gaps::of(&times, MaxGap::OFF);
/// assert_eq!(off.classify(Time::Seconds(9.0)), Place::Inside);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Gaps {
    rule: MaxGap,
    span: Option<TimeSpan>,
    median_step: Option<f64>,
    limit_seconds: f64,
    gaps: Vec<Gap>,
    /// The texts of each gap's two data times, as the data has them.
    texts: Vec<(String, String)>,
}

impl Gaps {
    /// The steps of `times` longer than `max_gap`, compared in the times' unit: for
    /// nanoseconds, integer steps against the limit in integer nanoseconds (a limit
    /// in seconds converted through its shortest decimal, ten median steps exactly).
    /// Times need not increase: a step that does not is never a gap.
    pub fn of(times: &Timestamps, max_gap: MaxGap) -> Self {
        let span = times.span();
        let (median_step, limit_seconds, gaps) = match times.nanoseconds() {
            Some(ns) => {
                let steps: Vec<i128> = ns
                    .windows(2)
                    .map(|w| i128::from(w[1]) - i128::from(w[0]))
                    .collect();
                let median = median_i128(&steps);
                let steps_limit = i128::from(DEFAULT_GAP_STEPS);
                // twice the median: exact for an even count too
                let limit = match max_gap {
                    MaxGap::MedianSteps => median.map(|twice| steps_limit * twice / 2),
                    MaxGap::Seconds(s) if s.is_finite() => {
                        Some(i128::from(Time::Seconds(s).nanoseconds()))
                    }
                    MaxGap::Seconds(_) => None,
                };
                let gaps = match limit {
                    None => Vec::new(),
                    Some(limit) => (0..steps.len())
                        .filter(|&k| steps[k] > limit)
                        .map(|k| Gap {
                            pose: k,
                            start: Time::Nanoseconds(ns[k]),
                            end: Time::Nanoseconds(ns[k + 1]),
                            seconds: steps[k] as f64 / 1e9,
                        })
                        .collect(),
                };
                let seconds = |twice: i128| twice as f64 / 2e9;
                let limit_seconds = match max_gap {
                    MaxGap::Seconds(s) => s,
                    MaxGap::MedianSteps => limit.map_or(f64::INFINITY, |l| l as f64 / 1e9),
                };
                (median.map(seconds), limit_seconds, gaps)
            }
            None => {
                let s = times.seconds().unwrap_or_default();
                let steps: Vec<f64> = s.windows(2).map(|w| w[1] - w[0]).collect();
                let median = median_f64(&steps);
                let limit = match max_gap {
                    MaxGap::MedianSteps => {
                        median.map_or(f64::INFINITY, |m| f64::from(DEFAULT_GAP_STEPS) * m)
                    }
                    MaxGap::Seconds(limit) => limit,
                };
                let gaps = (0..steps.len())
                    .filter(|&k| steps[k] > limit)
                    .map(|k| Gap {
                        pose: k,
                        start: Time::Seconds(s[k]),
                        end: Time::Seconds(s[k + 1]),
                        seconds: steps[k],
                    })
                    .collect();
                (median, limit, gaps)
            }
        };
        let texts = gaps
            .iter()
            .map(|g| {
                let text = |k: usize| times.text(k).to_string();
                (text(g.pose), text(g.pose + 1))
            })
            .collect();
        Self {
            rule: max_gap,
            span,
            median_step,
            limit_seconds,
            gaps,
            texts,
        }
    }

    /// The rule these gaps were found under.
    pub fn rule(&self) -> MaxGap {
        self.rule
    }

    /// The limit in seconds: infinite when the rule is off or the data has no
    /// positive step.
    pub fn limit_seconds(&self) -> f64 {
        self.limit_seconds
    }

    /// The limit as messages write it: `10 median steps (0.0999 s)`, `--max-gap 0.5 s`,
    /// or `no limit`.
    pub fn limit_phrase(&self) -> String {
        match self.rule {
            MaxGap::Seconds(s) if s.is_infinite() => "no limit (--max-gap inf)".to_string(),
            MaxGap::Seconds(s) => format!("--max-gap {s} s"),
            MaxGap::MedianSteps if self.limit_seconds.is_infinite() => {
                format!("{DEFAULT_GAP_STEPS} median steps (no positive step: no limit)")
            }
            MaxGap::MedianSteps => format!(
                "{DEFAULT_GAP_STEPS} median steps ({} s)",
                seconds_text(self.limit_seconds)
            ),
        }
    }

    /// The median of the positive steps between consecutive data times, in seconds.
    pub fn median_step(&self) -> Option<f64> {
        self.median_step
    }

    /// The gaps, in time order.
    pub fn gaps(&self) -> &[Gap] {
        &self.gaps
    }

    /// The texts of gap `i`'s two data times, as the data wrote them; `None` when
    /// there is no gap `i`.
    pub fn texts(&self, i: usize) -> Option<(&str, &str)> {
        self.texts.get(i).map(|(a, b)| (a.as_str(), b.as_str()))
    }

    /// The longest gap (the first of equal ones).
    pub fn longest(&self) -> Option<&Gap> {
        self.gaps
            .iter()
            .reduce(|a, b| if b.seconds > a.seconds { b } else { a })
    }

    /// The error for sampling at times of which `count` of `total` lie in gaps, the
    /// first, `first` (as written), in gap `i`; `None` when there is no gap `i`. The
    /// caller places the gap's poses in its file ([`TimesInGap::place`]).
    pub fn times_in_gap(
        &self,
        i: usize,
        first: &str,
        count: usize,
        total: usize,
    ) -> Option<TimesInGap> {
        let gap = self.gaps.get(i)?;
        let (start, end) = self.texts(i)?;
        Some(TimesInGap {
            first: first.to_string(),
            pose: gap.pose,
            place: None,
            start: start.to_string(),
            end: end.to_string(),
            length: gap.seconds,
            limit: self.limit_phrase(),
            count,
            total,
        })
    }

    /// Where `time` lies: outside `[tau_0, tau_m]`, strictly inside a gap, or inside.
    /// `time` is converted to the data's unit first ([`Time::to_unit`]); a gap's own
    /// ends are data times and so inside. Binary search: `O(log gaps)`.
    pub fn classify(&self, time: Time) -> Place {
        let Some(span) = self.span else {
            return Place::Outside;
        };
        let t = time.to_unit(span.unit());
        if !(span.first <= t && t <= span.last) {
            return Place::Outside;
        }
        let i = self.gaps.partition_point(|g| g.end <= t);
        match self.gaps.get(i) {
            Some(g) if g.start < t => Place::InGap(i),
            _ => Place::Inside,
        }
    }
}

/// The gaps a sampling met: how many times fell in gaps, in how many, the longest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapHits {
    /// How many times fell strictly inside gaps.
    pub times: usize,
    /// In how many different gaps.
    pub gaps: usize,
    /// The longest of those gaps, its index in [`Gaps::gaps`].
    pub longest: usize,
}

/// Times to sample at in a gap of the data: the first, its gap, how many
/// ([`MotionError::TimesInGap`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
#[error(
    "time {first} is in a gap of the data: {} s between its times {start} and {end} (poses {pose} and {}{}), \
     longer than {limit} ({count} of {total} times are in gaps): the motion only bridges a gap; \
     drop those times, clip them (--clip), or allow longer gaps (--max-gap S, or --max-gap inf)",
    seconds_text(*length), pose + 1, place.as_ref().map_or_else(String::new, |p| format!("; {p}"))
)]
pub struct TimesInGap {
    /// The first time in a gap, as written.
    pub first: String,
    /// The 0-based index of the data pose before its gap.
    pub pose: usize,
    /// Where the gap's two poses are, when a caller knows: `lines 9001 and 9002 of gt.txt`.
    pub place: Option<String>,
    /// The data time before the gap, as the data wrote it.
    pub start: String,
    /// The data time after it.
    pub end: String,
    /// The gap's length, seconds.
    pub length: f64,
    /// The limit, as [`Gaps::limit_phrase`] writes it.
    pub limit: String,
    /// How many times are in gaps.
    pub count: usize,
    /// How many times there are.
    pub total: usize,
}

/// Twice the median of the positive values, `None` without one (twice: exact in
/// integers for an even count).
fn median_i128(values: &[i128]) -> Option<i128> {
    let mut positive: Vec<i128> = values.iter().copied().filter(|&v| v > 0).collect();
    positive.sort_unstable();
    let n = positive.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(2 * positive[n / 2]),
        _ => Some(positive[n / 2 - 1] + positive[n / 2]),
    }
}

/// The median of the positive values, `None` without one.
fn median_f64(values: &[f64]) -> Option<f64> {
    let mut positive: Vec<f64> = values.iter().copied().filter(|&v| v > 0.0).collect();
    positive.sort_unstable_by(f64::total_cmp);
    let n = positive.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(positive[n / 2]),
        _ => Some((positive[n / 2 - 1] + positive[n / 2]) / 2.0),
    }
}

/// `seconds` with four significant digits (at least one decimal below 1000 s), for
/// messages: steps of TUM times differenced in f64 carry rounding noise.
pub fn seconds_text(seconds: f64) -> String {
    if !seconds.is_finite() || seconds == 0.0 {
        return format!("{seconds}");
    }
    let magnitude = seconds.abs().log10().floor() as i32;
    let decimals = (3 - magnitude).clamp(0, 12) as usize;
    let text = format!("{seconds:.decimals$}");
    // 12.40 -> 12.4, 3.000 -> 3
    match text.contains('.') {
        true => text.trim_end_matches('0').trim_end_matches('.').to_string(),
        false => text,
    }
}

impl Gap {
    /// The unit of its times.
    pub fn unit(&self) -> TimeUnit {
        self.start.unit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn secs(texts: &[&str]) -> Timestamps {
        Timestamps::parse_texts(texts.iter().copied(), TimeUnit::Seconds).unwrap()
    }

    #[test]
    fn the_limit_is_inclusive() {
        // steps 1, 1, 1, 10, 10.5, 1: median 1, limit 10
        let t = secs(&["0", "1", "2", "3", "13", "23.5", "24.5"]);
        let g = Gaps::of(&t, MaxGap::MedianSteps);
        assert_eq!(g.median_step(), Some(1.0));
        assert_eq!(g.limit_seconds(), 10.0);
        // the step of exactly 10 s is inside, 10.5 s is a gap
        assert_eq!(g.gaps().len(), 1);
        assert_eq!((g.gaps()[0].pose, g.gaps()[0].seconds), (4, 10.5));
        assert_eq!(g.classify(Time::Seconds(8.0)), Place::Inside);
        assert_eq!(g.classify(Time::Seconds(13.000001)), Place::InGap(0));
        assert_eq!(g.classify(Time::Seconds(23.499999)), Place::InGap(0));
        // a gap's ends are data times: inside
        assert_eq!(g.classify(Time::Seconds(13.0)), Place::Inside);
        assert_eq!(g.classify(Time::Seconds(23.5)), Place::Inside);
        assert_eq!(g.classify(Time::Seconds(-0.1)), Place::Outside);
        assert_eq!(g.classify(Time::Seconds(24.6)), Place::Outside);
        assert_eq!(g.classify(Time::Seconds(f64::NAN)), Place::Outside);
        // an explicit limit just below and just above a step
        let below = Gaps::of(&t, MaxGap::seconds(9.999).unwrap());
        assert_eq!(below.gaps().len(), 2);
        assert_eq!(below.classify(Time::Seconds(8.0)), Place::InGap(0));
        assert_eq!(below.classify(Time::Seconds(20.0)), Place::InGap(1));
        assert_eq!(below.longest().unwrap().pose, 4);
        let above = Gaps::of(&t, MaxGap::seconds(10.5).unwrap());
        assert!(above.gaps().is_empty());
        assert!(Gaps::of(&t, MaxGap::OFF).gaps().is_empty());
    }

    #[test]
    fn repeated_timestamps_do_not_make_every_step_a_gap() {
        // most steps are zero: the median of the positive ones (2) counts
        let t = secs(&["0", "0", "0", "2", "2", "2", "4", "4", "30"]);
        let g = Gaps::of(&t, MaxGap::MedianSteps);
        assert_eq!(g.median_step(), Some(2.0));
        assert_eq!(g.limit_seconds(), 20.0);
        assert_eq!(g.gaps().len(), 1);
        assert_eq!(g.gaps()[0].pose, 7);
        // no positive step at all: no limit
        let same = Gaps::of(&secs(&["5", "5"]), MaxGap::MedianSteps);
        assert_eq!(same.median_step(), None);
        assert!(same.limit_seconds().is_infinite() && same.gaps().is_empty());
        assert_eq!(same.classify(Time::Seconds(5.0)), Place::Inside);
    }

    #[test]
    fn nanoseconds_beyond_f64_compare_exactly() {
        // 2^60 + steps of 10 ns, one of 101 ns: the limit is 100 ns
        let base = 1i64 << 60;
        let ns: Vec<i64> = [0, 10, 20, 30, 131, 141].iter().map(|d| base + d).collect();
        let t = Timestamps::from_nanoseconds(ns);
        let g = Gaps::of(&t, MaxGap::MedianSteps);
        assert_eq!(g.median_step(), Some(10e-9));
        assert_eq!(g.gaps().len(), 1);
        assert_eq!(g.gaps()[0].pose, 3);
        assert_eq!(g.gaps()[0].seconds, 101e-9);
        // one nanosecond from each end: in the gap; the ends themselves: inside
        assert_eq!(g.classify(Time::Nanoseconds(base + 31)), Place::InGap(0));
        assert_eq!(g.classify(Time::Nanoseconds(base + 130)), Place::InGap(0));
        assert_eq!(g.classify(Time::Nanoseconds(base + 30)), Place::Inside);
        assert_eq!(g.classify(Time::Nanoseconds(base + 131)), Place::Inside);
        // a limit in seconds converts exactly: 101 ns is inside 1.01e-7 s
        let exact = Gaps::of(&t, MaxGap::seconds(1.01e-7).unwrap());
        assert!(exact.gaps().is_empty());
        let just_below = Gaps::of(&t, MaxGap::seconds(1.00e-7).unwrap());
        assert_eq!(just_below.gaps().len(), 1);
        // steps 10, 11, 200: the middle one
        let odd = Timestamps::from_nanoseconds(vec![base, base + 10, base + 21, base + 221]);
        assert_eq!(
            Gaps::of(&odd, MaxGap::MedianSteps).median_step(),
            Some(11e-9)
        );
        // an even count: the mean of the middle two, exactly
        let even = Timestamps::from_nanoseconds(vec![0, 10, 21, 221, 231]);
        let g = Gaps::of(&even, MaxGap::MedianSteps);
        // steps 10, 11, 200, 10: median 10.5, limit 105
        assert_eq!(g.limit_seconds(), 105e-9);
        assert_eq!(g.gaps().len(), 1);
    }

    #[test]
    fn bad_limits_are_refused() {
        for bad in [0.0, -1.0, f64::NAN, f64::NEG_INFINITY] {
            assert!(matches!(
                MaxGap::seconds(bad),
                Err(MotionError::InvalidMaxGap { .. })
            ));
        }
        assert_eq!(MaxGap::seconds(f64::INFINITY).unwrap(), MaxGap::OFF);
        assert_eq!(MaxGap::from_option(None).unwrap(), MaxGap::MedianSteps);
    }

    #[test]
    fn seconds_read_well() {
        assert_eq!(seconds_text(12.400000000001), "12.4");
        assert_eq!(seconds_text(0.099_900_1), "0.0999");
        assert_eq!(seconds_text(3.0), "3");
        assert_eq!(seconds_text(1234.56), "1235");
        assert_eq!(seconds_text(f64::INFINITY), "inf");
    }
}
