//! The instants a motion is sampled at, from a list of times or a rate
//! (docs/math.md §8).

use crate::{Time, TimeSpan, TimeUnit, Timestamps};
use motion_core::MAX_RESOLUTION;
use motion_core::MotionError;

/// Times to sample a time-parametrised motion at, each with its curve parameter
/// `u = (tau - tau_0) / (tau_m - tau_0)`, computed by [`TimeSpan::parameter`], the
/// formula of the data parameters: sampling at a pose's own time returns that pose.
///
/// ```
/// use motion_io::{SampleTimes, Time, TimeSpan, TimeUnit, Timestamps};
/// let span = TimeSpan { first: Time::Seconds(10.0), last: Time::Seconds(14.0) };
/// let at = Timestamps::parse_texts(["11.0", "9.0", "10.50", "11.0"], TimeUnit::Seconds).unwrap();
/// assert!(SampleTimes::at(&at, span, false).is_err()); // 9.0 is before the trajectory
/// let clipped = SampleTimes::at(&at, span, true).unwrap();
/// assert_eq!(clipped.parameters(), &[0.25, 0.125, 0.25]);
/// assert_eq!((clipped.dropped(), clipped.times().text(1)), (1, "10.50"));
/// let rate = SampleTimes::rate(span, 2.0).unwrap();
/// assert_eq!(rate.len(), 9); // 10, 10.5, .., 14
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTimes {
    times: Timestamps,
    us: Vec<f64>,
    dropped: usize,
    /// The index in the given times of each time kept, when some were dropped.
    kept: Option<Vec<usize>>,
}

impl SampleTimes {
    /// The times of `times` (in their order, repeats kept) within `span`. A time
    /// outside is an error unless `clip` drops it ([`dropped`](Self::dropped) counts
    /// them, for the one warning a caller shows).
    ///
    /// # Errors
    /// [`MotionError::TimesOutside`] naming the first time outside and how many are
    /// (with `clip` too when no time is left); [`MotionError::InvalidTime`] when
    /// `times` cannot be expressed in the span's unit.
    pub fn at(times: &Timestamps, span: TimeSpan, clip: bool) -> Result<Self, MotionError> {
        let outside: Vec<usize> = (0..times.len())
            .filter(|&k| times.get(k).is_none_or(|t| !span.contains(t)))
            .collect();
        let error = || MotionError::TimesOutside {
            first: times.text(outside[0]).to_string(),
            count: outside.len(),
            total: times.len(),
            start: span_text(span.first),
            end: span_text(span.last),
        };
        if !outside.is_empty() && (!clip || outside.len() == times.len()) {
            return Err(error());
        }
        let (kept_times, kept) = if outside.is_empty() {
            (times.clone(), None)
        } else {
            let mut skip = outside.iter().peekable();
            let kept: Vec<usize> = (0..times.len())
                .filter(|&k| {
                    if skip.peek() == Some(&&k) {
                        skip.next();
                        false
                    } else {
                        true
                    }
                })
                .collect();
            let texts: Vec<&str> = kept.iter().map(|&k| times.text(k)).collect();
            (Timestamps::parse_texts(texts, times.unit())?, Some(kept))
        };
        let us = kept_times.iter().map(|t| span.parameter(t)).collect();
        Ok(Self {
            times: kept_times,
            us,
            dropped: outside.len(),
            kept,
        })
    }

    /// The times `tau_0 + k / hz`, `k = 0, 1, ..` while `<= tau_m`, in the span's unit:
    /// seconds as f64 sums, nanoseconds as exact integers `tau_0 + round(k 1e9 / hz)`.
    ///
    /// # Errors
    /// [`MotionError::InvalidRate`] unless `hz` is positive and finite;
    /// [`MotionError::TooLarge`] for more than 2^32 samples.
    pub fn rate(span: TimeSpan, hz: f64) -> Result<Self, MotionError> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(MotionError::InvalidRate { value: hz });
        }
        let count = (span.seconds() * hz).floor() + 1.0;
        if !(count <= MAX_RESOLUTION as f64) {
            return Err(MotionError::TooLarge {
                count: if count.is_finite() {
                    count as usize
                } else {
                    usize::MAX
                },
                what: "samples",
                change: "lower the rate",
            });
        }
        let times = match (span.first, span.last.to_unit(span.unit())) {
            (Time::Nanoseconds(first), Time::Nanoseconds(last)) => {
                let step = 1e9 / hz;
                let values: Vec<i64> = (0..)
                    .map(|k: u64| first.saturating_add((k as f64 * step).round() as i64))
                    .take_while(|&t| t <= last)
                    .collect();
                Timestamps::from_nanoseconds(values)
            }
            (first, last) => {
                let (first, last) = (first.as_seconds(), last.as_seconds());
                let values: Vec<f64> = (0..)
                    .map(|k: u64| first + k as f64 / hz)
                    .take_while(|&t| t <= last)
                    .collect();
                Timestamps::from_seconds(values)?
            }
        };
        let us = times.iter().map(|t| span.parameter(t)).collect();
        Ok(Self {
            times,
            us,
            dropped: 0,
            kept: None,
        })
    }

    /// The times kept, with their texts.
    pub fn times(&self) -> &Timestamps {
        &self.times
    }

    /// The curve parameter of each time.
    pub fn parameters(&self) -> &[f64] {
        &self.us
    }

    /// How many times were outside the span and dropped.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// The index in the times given to [`at`](Self::at) of each time kept, in order
    /// (`0..len` when none was dropped, and for [`rate`](Self::rate)): what pairs
    /// other per-time data, such as an estimate's poses, with the samples.
    ///
    /// ```
    /// use motion_io::{SampleTimes, Time, TimeSpan, TimeUnit, Timestamps};
    /// let span = TimeSpan { first: Time::Seconds(1.0), last: Time::Seconds(3.0) };
    /// let at = Timestamps::parse_texts(["0.5", "1.5", "9", "2"], TimeUnit::Seconds).unwrap();
    /// let kept: Vec<usize> = SampleTimes::at(&at, span, true).unwrap().kept_indices().collect();
    /// assert_eq!(kept, [1, 3]);
    /// let every: Vec<usize> = SampleTimes::rate(span, 1.0).unwrap().kept_indices().collect();
    /// assert_eq!(every, [0, 1, 2]);
    /// ```
    pub fn kept_indices(&self) -> impl Iterator<Item = usize> + '_ {
        let all = self.kept.is_none().then_some(0..self.len());
        self.kept
            .iter()
            .flatten()
            .copied()
            .chain(all.into_iter().flatten())
    }

    /// How many times there are.
    pub fn len(&self) -> usize {
        self.us.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.us.is_empty()
    }

    /// The times in `unit` (exact conversions of their texts), for writers whose format
    /// has another unit.
    ///
    /// # Errors
    /// As [`Timestamps::to_unit`].
    pub fn times_in(&self, unit: TimeUnit) -> Result<Timestamps, MotionError> {
        self.times.to_unit(unit)
    }
}

fn span_text(t: Time) -> String {
    match t {
        Time::Seconds(s) => ryu::Buffer::new().format(s).to_string(),
        Time::Nanoseconds(ns) => ns.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seconds(a: f64, b: f64) -> TimeSpan {
        TimeSpan {
            first: Time::Seconds(a),
            last: Time::Seconds(b),
        }
    }

    #[test]
    fn outside_times_are_named_and_counted() {
        let at =
            Timestamps::parse_texts(["1.5", "0.5", "3", "2.5", "9"], TimeUnit::Seconds).unwrap();
        let err = SampleTimes::at(&at, seconds(1.0, 3.0), false).unwrap_err();
        assert!(
            matches!(&err, MotionError::TimesOutside { first, count: 2, total: 5, .. } if first == "0.5"),
            "{err}"
        );
        let clipped = SampleTimes::at(&at, seconds(1.0, 3.0), true).unwrap();
        assert_eq!(clipped.parameters(), &[0.25, 1.0, 0.75]);
        assert_eq!(clipped.times().text(1), "3");
        let none = Timestamps::parse_texts(["5", "6"], TimeUnit::Seconds).unwrap();
        assert!(SampleTimes::at(&none, seconds(1.0, 3.0), true).is_err());
    }

    #[test]
    fn nanosecond_rates_are_exact_integers() {
        let first = 1_403_636_579_758_555_392_i64;
        let span = TimeSpan {
            first: Time::Nanoseconds(first),
            last: Time::Nanoseconds(first + 1_000_000_000),
        };
        let s = SampleTimes::rate(span, 200.0).unwrap();
        assert_eq!(s.len(), 201);
        let ns = s.times().nanoseconds().unwrap();
        assert_eq!(ns[1] - ns[0], 5_000_000);
        assert_eq!(ns[200], first + 1_000_000_000);
        assert_eq!(s.parameters()[200], 1.0);
        assert_eq!(s.parameters()[100], 0.5);
        // times in seconds from a nanosecond file convert exactly
        let at = Timestamps::parse_texts(["1403636579.758555392"], TimeUnit::Seconds).unwrap();
        let at = at.to_unit(TimeUnit::Nanoseconds).unwrap();
        assert_eq!(
            SampleTimes::at(&at, span, false).unwrap().parameters(),
            &[0.0]
        );
    }

    #[test]
    fn bad_rates_are_errors() {
        for hz in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                SampleTimes::rate(seconds(0.0, 1.0), hz),
                Err(MotionError::InvalidRate { .. })
            ));
        }
        assert!(matches!(
            SampleTimes::rate(seconds(0.0, 1e9), 1e9),
            Err(MotionError::TooLarge { .. })
        ));
        let s = SampleTimes::rate(seconds(2.0, 3.0), 3.0).unwrap();
        assert_eq!(
            s.times().seconds().unwrap(),
            &[2.0, 2.0 + 1.0 / 3.0, 2.0 + 2.0 / 3.0, 3.0]
        );
    }
}
