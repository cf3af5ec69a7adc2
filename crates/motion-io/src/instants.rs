//! The instants a motion is sampled at, from a list of times or a rate
//! (docs/math.md §8).

use crate::{Time, TimeSpan, TimeUnit, Timestamps};
use motion_core::MAX_RESOLUTION;
use motion_core::MotionError;
use motion_core::gaps::{GapHits, Gaps, Place};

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
    /// The gaps that times were dropped in, by [`excluding_gaps`](Self::excluding_gaps).
    in_gaps: Option<GapHits>,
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
            in_gaps: None,
        })
    }

    /// These times without those in the gaps of the data (the gap rule of
    /// docs/math.md §8): a time strictly inside a gap of `gaps` is an error unless
    /// `clip` drops it ([`in_gaps`](Self::in_gaps) says how many, in how many gaps,
    /// the longest, for the one warning a caller shows). A time equal to a data time
    /// is never in a gap. [`dropped`](Self::dropped) and
    /// [`kept_indices`](Self::kept_indices) still count and index the times first
    /// given.
    ///
    /// ```
    /// use motion_core::gaps::{Gaps, MaxGap};
    /// use motion_io::{SampleTimes, TimeUnit, Timestamps};
    /// let data = Timestamps::parse_texts(["0", "1", "2", "3", "15", "16"], TimeUnit::Seconds).unwrap();
    /// let gaps = Gaps::of(&data, MaxGap::MedianSteps); // one gap, 3 to 15 s
    /// let span = data.span().unwrap();
    /// let at = Timestamps::parse_texts(["2.5", "4", "9", "15", "20"], TimeUnit::Seconds).unwrap();
    /// let e = SampleTimes::at(&at, span, true).unwrap().excluding_gaps(&gaps, false).unwrap_err();
    /// assert!(e.to_string().starts_with("time 4 is in a gap of the data: 12 s between its times 3 and 15 (poses 3 and 4)"));
    /// let kept = SampleTimes::at(&at, span, true).unwrap().excluding_gaps(&gaps, true).unwrap();
    /// assert_eq!(kept.kept_indices().collect::<Vec<_>>(), [0, 3]);
    /// assert_eq!((kept.dropped(), kept.in_gaps().unwrap().times), (1, 2));
    /// ```
    ///
    /// # Errors
    /// [`MotionError::TimesInGap`] naming the first time in a gap, its gap and how many
    /// times are in gaps (with `clip` too when no time is left).
    pub fn excluding_gaps(self, gaps: &Gaps, clip: bool) -> Result<Self, MotionError> {
        let places: Vec<Option<usize>> = (0..self.len())
            .map(|k| match self.times.get(k).map(|t| gaps.classify(t)) {
                Some(Place::InGap(g)) => Some(g),
                _ => None,
            })
            .collect();
        let in_gap: Vec<usize> = (0..places.len()).filter(|&k| places[k].is_some()).collect();
        let Some((first, g)) = places
            .iter()
            .enumerate()
            .find_map(|(k, g)| Some((k, (*g)?)))
        else {
            return Ok(self);
        };
        if !clip || in_gap.len() == self.len() {
            // `classify` gives indices into `gaps()`
            if let Some(e) = gaps.times_in_gap(g, self.times.text(first), in_gap.len(), self.len())
            {
                return Err(MotionError::TimesInGap(Box::new(e)));
            }
        }
        let mut hit: Vec<usize> = places.iter().flatten().copied().collect();
        hit.dedup(); // times in order meet each gap in a run; unordered ones may repeat
        hit.sort_unstable();
        hit.dedup();
        let length = |g: usize| gaps.gaps()[g].seconds;
        let longest = hit
            .iter()
            .copied()
            .reduce(|a, b| if length(b) > length(a) { b } else { a });
        let keep: Vec<usize> = (0..places.len()).filter(|&k| places[k].is_none()).collect();
        let texts: Vec<&str> = keep.iter().map(|&k| self.times.text(k)).collect();
        let times = Timestamps::parse_texts(texts, self.times.unit())?;
        let us = keep.iter().map(|&k| self.us[k]).collect();
        let original: Vec<usize> = self.kept_indices().collect();
        Ok(Self {
            times,
            us,
            dropped: self.dropped,
            kept: Some(keep.iter().map(|&k| original[k]).collect()),
            in_gaps: longest.map(|longest| GapHits {
                times: in_gap.len(),
                gaps: hit.len(),
                longest,
            }),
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
            in_gaps: None,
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

    /// The times dropped in gaps of the data, when
    /// [`excluding_gaps`](Self::excluding_gaps) dropped any.
    pub fn in_gaps(&self) -> Option<&GapHits> {
        self.in_gaps.as_ref()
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
    fn gaps_drop_after_the_span_and_keep_the_original_indices() {
        use motion_core::gaps::MaxGap;
        // data 0..3 and 15, 16: one gap (3, 15); two gaps under a 1.5 s limit
        let data =
            Timestamps::parse_texts(["0", "1", "2", "3", "15", "16"], TimeUnit::Seconds).unwrap();
        let span = data.span().unwrap();
        let at = Timestamps::parse_texts(["-1", "9", "1", "15", "4", "20", "3"], TimeUnit::Seconds)
            .unwrap();
        let gaps = Gaps::of(&data, MaxGap::MedianSteps);
        let s = SampleTimes::at(&at, span, true).unwrap();
        let s = s.excluding_gaps(&gaps, true).unwrap();
        assert_eq!(s.kept_indices().collect::<Vec<_>>(), [2, 3, 6]);
        assert_eq!(s.parameters(), &[1.0 / 16.0, 15.0 / 16.0, 3.0 / 16.0]);
        assert_eq!(s.dropped(), 2);
        let hits = s.in_gaps().unwrap();
        assert_eq!((hits.times, hits.gaps, hits.longest), (2, 1, 0));
        // every time in a gap: an error even with clip
        let inside = Timestamps::parse_texts(["5", "6"], TimeUnit::Seconds).unwrap();
        let e = SampleTimes::at(&inside, span, false)
            .unwrap()
            .excluding_gaps(&gaps, true)
            .unwrap_err();
        assert!(
            matches!(&e, MotionError::TimesInGap(g) if g.first == "5" && (g.pose, g.count, g.total) == (3, 2, 2)),
            "{e}"
        );
        // the longest of the gaps met, and how many there were
        let tight = Gaps::of(&data, MaxGap::seconds(0.5).unwrap());
        let at = Timestamps::parse_texts(["0.5", "9", "15.5", "2"], TimeUnit::Seconds).unwrap();
        let s = SampleTimes::at(&at, span, false).unwrap();
        let s = s.excluding_gaps(&tight, true).unwrap();
        assert_eq!(s.kept_indices().collect::<Vec<_>>(), [3]);
        let hits = s.in_gaps().unwrap();
        assert_eq!((hits.times, hits.gaps), (3, 3));
        assert_eq!(tight.gaps()[hits.longest].pose, 3);
        // no gap met: unchanged
        let none = SampleTimes::rate(span, 4.0).unwrap();
        let same = none
            .clone()
            .excluding_gaps(&Gaps::of(&data, MaxGap::OFF), false);
        assert_eq!(same.unwrap(), none);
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
