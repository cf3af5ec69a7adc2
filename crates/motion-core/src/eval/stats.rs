//! The summary statistics of a list of errors (docs/math.md §14).

/// The statistics evo reports for a list of errors `e_1..e_n`.
///
/// `rmse = sqrt(sse / n)` with `sse = sum e_j^2`; `std` is the population standard
/// deviation (divided by `n`, numpy's default); `median` is numpy's: the middle value,
/// or the mean of the two middle values for an even count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Root mean square.
    pub rmse: f64,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Smallest error.
    pub min: f64,
    /// Largest error.
    pub max: f64,
    /// Sum of squares.
    pub sse: f64,
    /// Number of errors.
    pub count: usize,
}

impl Stats {
    /// The statistics of `errors`, `None` when there are none (there is no mean of no
    /// numbers). NaNs are not expected (the metrics never make them) and would sort last.
    ///
    /// ```
    /// use motion_core::eval::Stats;
    /// let s = Stats::new(&[3.0, 1.0, 4.0, 2.0]).unwrap();
    /// assert_eq!((s.mean, s.median, s.min, s.max, s.sse, s.count), (2.5, 2.5, 1.0, 4.0, 30.0, 4));
    /// assert_eq!(s.rmse, 7.5f64.sqrt());
    /// assert_eq!(s.std, 1.25f64.sqrt());
    /// ```
    pub fn new(errors: &[f64]) -> Option<Self> {
        if errors.is_empty() {
            return None;
        }
        let n = errors.len() as f64;
        let mean = errors.iter().sum::<f64>() / n;
        let sse = errors.iter().map(|e| e * e).sum::<f64>();
        let variance = errors.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / n;
        let mut sorted = errors.to_vec();
        sorted.sort_by(f64::total_cmp);
        let half = sorted.len() / 2;
        let median = if sorted.len() % 2 == 1 {
            sorted[half]
        } else {
            (sorted[half - 1] + sorted[half]) / 2.0
        };
        Some(Self {
            rmse: (sse / n).sqrt(),
            mean,
            median,
            std: variance.sqrt(),
            min: sorted[0],
            max: sorted[sorted.len() - 1],
            sse,
            count: errors.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_values() {
        // odd count: the middle value; std of 1, 2, 6 about the mean 3: sqrt(14 / 3)
        let s = Stats::new(&[6.0, 1.0, 2.0]).unwrap();
        assert_eq!(
            (s.mean, s.median, s.min, s.max, s.sse, s.count),
            (3.0, 2.0, 1.0, 6.0, 41.0, 3)
        );
        assert!((s.std - (14.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((s.rmse - (41.0f64 / 3.0).sqrt()).abs() < 1e-15);
        // one value: no spread
        let s = Stats::new(&[0.5]).unwrap();
        assert_eq!(
            (s.rmse, s.mean, s.median, s.std, s.min, s.max, s.sse),
            (0.5, 0.5, 0.5, 0.0, 0.5, 0.5, 0.25)
        );
        // even count: the mean of the two middle values, however they are ordered
        let s = Stats::new(&[10.0, 0.0, 7.0, 1.0, 3.0, 100.0]).unwrap();
        assert_eq!(s.median, 5.0);
        assert_eq!(Stats::new(&[]), None);
    }
}
