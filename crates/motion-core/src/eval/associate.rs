//! Pairing the estimate's poses with the ground truth's (docs/math.md §14).

use crate::MotionError;

/// evo's default largest time difference of an association (`--t_max_diff`): 10 ms.
pub const DEFAULT_T_MAX_DIFF: f64 = 0.01;

/// Pairs `(ground_truth_index, estimate_index)` by nearest time, as evo 1.38
/// associates (`--t_max_diff`): each time of the shorter list (the estimate's when
/// both are equally long) takes the time of the other list nearest it, if the two are
/// at most `t_max_diff` apart; of equally near times the first in its list. A time of
/// the longer list may so be taken more than once; the pairs come in the order of the
/// shorter list. Times are seconds; apply a time offset `d` (the estimate's time `s`
/// is the ground truth's `s + d`) by adding it to the estimate's times first.
///
/// ```
/// use motion_core::eval::associate_nearest;
/// let gt = [0.0, 0.1, 0.2, 0.3];
/// let est = [0.004, 0.2, 0.295];
/// assert_eq!(associate_nearest(&gt, &est, 0.01).unwrap(), [(0, 0), (2, 1), (3, 2)]);
/// ```
///
/// # Errors
/// [`MotionError::InvalidEvalParameter`] for a `t_max_diff` that is negative or not
/// finite, or a time that is not finite; [`MotionError::NoAssociation`] when no pair
/// is within `t_max_diff`.
pub fn associate_nearest(
    ground_truth_times: &[f64],
    estimate_times: &[f64],
    t_max_diff: f64,
) -> Result<Vec<(usize, usize)>, MotionError> {
    if !(t_max_diff >= 0.0 && t_max_diff.is_finite()) {
        return Err(MotionError::InvalidEvalParameter {
            name: "the largest time difference",
            value: t_max_diff,
            expected: "give a finite number of seconds >= 0, e.g. 0.01",
        });
    }
    for times in [ground_truth_times, estimate_times] {
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(MotionError::InvalidEvalParameter {
                name: "a time to associate",
                value: *t,
                expected: "give finite times in seconds",
            });
        }
    }
    let estimate_is_longer = estimate_times.len() > ground_truth_times.len();
    let (short, long) = if estimate_is_longer {
        (ground_truth_times, estimate_times)
    } else {
        (estimate_times, ground_truth_times)
    };
    // the long list's indices by time (stable: equal times keep their order), so that
    // the nearest time is a binary search away
    let mut order: Vec<usize> = (0..long.len()).collect();
    order.sort_by(|&a, &b| long[a].total_cmp(&long[b]));
    let mut pairs = Vec::new();
    for (s, &time) in short.iter().enumerate() {
        let k = order.partition_point(|&i| long[i] < time);
        // the last time below `time` and the first at or above it, each the first in
        // the list of its equal times
        let first_of = |k: usize| -> usize {
            let value = long[order[k]];
            let start = order[..k].partition_point(|&i| long[i] < value);
            order[start..=k].iter().copied().min().unwrap_or(order[k])
        };
        let candidates = [k.checked_sub(1), (k < order.len()).then_some(k)];
        let nearest = candidates
            .into_iter()
            .flatten()
            .map(first_of)
            .map(|i| ((long[i] - time).abs(), i))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if let Some((gap, l)) = nearest
            && gap <= t_max_diff
        {
            pairs.push(if estimate_is_longer { (s, l) } else { (l, s) });
        }
    }
    if pairs.is_empty() {
        return Err(MotionError::NoAssociation {
            ground_truth: ground_truth_times.len(),
            estimate: estimate_times.len(),
            t_max_diff,
        });
    }
    Ok(pairs)
}

/// Pairs pose `j` with pose `j` (for poses without times, such as KITTI's).
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] when the counts differ.
pub fn associate_index(
    ground_truth_len: usize,
    estimate_len: usize,
) -> Result<Vec<(usize, usize)>, MotionError> {
    super::align::same_count(ground_truth_len, estimate_len, "index association")?;
    Ok((0..ground_truth_len).map(|j| (j, j)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each case is what evo 1.38.1's `sync.associate_trajectories` kept (checked there
    /// with the ground truth as its first trajectory, the estimate as its second).
    #[test]
    fn follows_evos_rule() {
        // ground-truth times, estimate times, t_max_diff, the pairs evo kept
        type Case<'a> = (&'a [f64], &'a [f64], f64, &'a [(usize, usize)]);
        let cases: &[Case] = &[
            // an estimate time 20 ms away is dropped
            (
                &[0.0, 1.0, 2.0, 3.0],
                &[0.005, 1.02, 2.0, 2.004, 3.0],
                0.01,
                &[(0, 0), (2, 2), (3, 4)],
            ),
            // the shorter estimate's times each take a ground-truth time, one twice
            (
                &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
                &[1.0, 1.001, 3.0],
                0.01,
                &[(1, 0), (1, 1), (3, 2)],
            ),
            (
                &[1.0, 1.001, 3.0],
                &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
                0.01,
                &[(0, 1), (1, 1), (2, 3)],
            ),
            // equally long: the estimate's times choose; a difference of exactly the limit counts
            (
                &[0.0, 1.0, 2.0],
                &[0.5, 1.5, 2.5],
                0.5,
                &[(0, 0), (1, 1), (2, 2)],
            ),
            (
                &[0.0, 0.004, 1.0],
                &[0.003, 0.5, 1.0],
                0.01,
                &[(1, 0), (2, 2)],
            ),
            (
                &[0.003, 0.5, 1.0],
                &[0.0, 0.004, 1.0],
                0.01,
                &[(0, 0), (0, 1), (2, 2)],
            ),
            // of two equally near times the earlier
            (&[0.0, 0.01, 0.02], &[0.005, 0.015], 0.01, &[(0, 0), (1, 1)]),
            // ground-truth times out of order
            (
                &[3.0, 2.0, 1.0, 0.0],
                &[0.0, 1.0, 2.0],
                0.01,
                &[(3, 0), (2, 1), (1, 2)],
            ),
        ];
        for (gt, est, max, expected) in cases {
            assert_eq!(
                associate_nearest(gt, est, *max).unwrap(),
                *expected,
                "{gt:?} {est:?}"
            );
        }
    }

    #[test]
    fn repeated_times_take_the_first() {
        assert_eq!(
            associate_nearest(&[0.0, 1.0, 1.0, 2.0], &[1.0, 2.0], 0.01).unwrap(),
            [(1, 0), (3, 1)]
        );
        assert_eq!(
            associate_nearest(&[2.0, 1.0, 1.0, 0.0], &[1.0, 7.0], 0.01).unwrap(),
            [(1, 0)]
        );
    }

    #[test]
    fn bad_input_and_no_match_are_errors() {
        let err = associate_nearest(&[0.0, 1.0, 2.0], &[5.0, 6.0], 0.01).unwrap_err();
        assert!(
            matches!(
                err,
                MotionError::NoAssociation {
                    ground_truth: 3,
                    estimate: 2,
                    ..
                }
            ),
            "{err}"
        );
        assert!(matches!(
            associate_nearest(&[0.0], &[0.0], -1.0),
            Err(MotionError::InvalidEvalParameter { .. })
        ));
        assert!(matches!(
            associate_nearest(&[0.0], &[f64::NAN], 0.1),
            Err(MotionError::InvalidEvalParameter { .. })
        ));
        assert_eq!(associate_index(3, 3).unwrap(), [(0, 0), (1, 1), (2, 2)]);
        let err = associate_index(3, 4).unwrap_err();
        assert!(
            err.to_string().contains("3 poses and the estimate 4"),
            "{err}"
        );
    }
}
