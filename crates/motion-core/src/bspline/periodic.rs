//! Interpolation and least squares on a periodic knot vector (docs/math.md §16): the
//! unknowns are the `N` distinct control points of the loop, the basis functions of the
//! repeated ones `P_(N+i) = s P_i` fold onto them, times the loop sign `s`
//! ([`Closure`](super::Closure)), and the systems become cyclic banded with the
//! wrapped (corner) entries signed.

use super::KnotVector;
use super::banded::SymmetricBand;
use super::basis::{BasisValues, basis_functions};
use super::cyclic::CyclicBand;
use super::solve::normal_equations;
use crate::{MotionError, Point8};

/// Checks parameters of a closed fit: in `[0, 1)`, non-decreasing, strictly increasing
/// when `strict`.
pub(crate) fn check_loop_params(params: &[f64], strict: bool) -> Result<(), MotionError> {
    let bad = params.iter().enumerate().find(|&(k, &u)| {
        !(0.0..1.0).contains(&u)
            || (k > 0
                && if strict {
                    u <= params[k - 1]
                } else {
                    u < params[k - 1]
                })
    });
    match bad {
        Some((index, &value)) => Err(MotionError::InvalidParameters { index, value }),
        None => Ok(()),
    }
}

/// Checks data for a least-squares fit (plain or smoothed) on periodic `knots`: at
/// least one parameter per distinct control point (`why` says for what), non-decreasing
/// in `[0, 1)`.
pub(crate) fn check_loop_data(
    params: &[f64],
    knots: &KnotVector,
    why: &'static str,
) -> Result<(), MotionError> {
    if !knots.is_closed() {
        return Err(crate::KnotProblem::NotPeriodicVector.into());
    }
    let n = knots.loop_count();
    if params.len() < n {
        return Err(MotionError::TooFewPoses {
            found: params.len(),
            needed: n,
            why,
        });
    }
    check_loop_params(params, false)
}

/// The loop sign `s` of periodic `knots`.
pub(crate) fn loop_sign(knots: &KnotVector) -> f64 {
    knots.closure().unwrap_or_default().sign()
}

/// Calls `f(column, value)` for the `p + 1` basis functions non-zero at `u`, their
/// columns folded onto the loop's `N` control points: a basis function of a repeated
/// control point `P_(N+i) = s P_i` counts `s` times for `P_i`.
pub(crate) fn folded_row(knots: &KnotVector, u: f64, mut f: impl FnMut(usize, f64)) {
    let p = knots.degree();
    let n = knots.loop_count();
    let s = loop_sign(knots);
    let span = knots.find_span(u);
    let mut basis: BasisValues = Default::default();
    basis_functions(span, u, p, knots.as_slice(), &mut basis);
    for (i, &b) in basis[..=p].iter().enumerate() {
        let c = span - p + i;
        f(c % n, if c >= n { s * b } else { b });
    }
}

/// The loop's `N` control points, followed by the `p` repeated ones `s P_i`.
pub(crate) fn wrapped(mut points: Vec<Point8>, p: usize, s: f64) -> Vec<Point8> {
    points.extend_from_within(..p);
    let n = points.len() - p;
    for x in &mut points[n..] {
        *x *= s;
    }
    points
}

/// The `N + p` control points (the last `p` repeating the first, times the loop sign
/// of `knots`) of the closed curve on the periodic `knots` that passes through `data(k)` at `params[k]`: solves the
/// cyclic banded collocation system in `O(N p^2)` (docs/math.md §16).
///
/// `params` must increase strictly in `[0, 1)`, one per distinct control point.
///
/// ```
/// use motion_core::{Point8, bspline::{BSplineCurve, KnotVector, interpolate_closed}};
/// let params = [0.0, 0.2, 0.45, 0.7];
/// let circle = |u: f64| Point8::from_fn(|r, _| if r == 0 { (6.283 * u).cos() } else { (6.283 * u).sin() });
/// let knots = KnotVector::periodic(3, &params).unwrap();
/// let points = interpolate_closed(&params, |k| circle(params[k]), &knots).unwrap();
/// let curve = BSplineCurve::new(knots, points, None).unwrap();
/// assert!((curve.point(0.45) - circle(0.45)).amax() < 1e-12);
/// assert!((curve.point(1.0) - curve.point(0.0)).amax() < 1e-12);
/// ```
///
/// # Errors
/// [`KnotProblem::NotPeriodicVector`](crate::KnotProblem::NotPeriodicVector) for clamped
/// knots; [`MotionError::TooFewPoses`] unless there is one parameter per distinct
/// control point, [`MotionError::InvalidParameters`] for the first parameter outside `[0, 1)`
/// or not increasing, [`MotionError::Singular`] when the system is singular.
pub fn interpolate_closed<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
) -> Result<Vec<Point8>, MotionError>
where
    F: Fn(usize) -> Point8,
{
    if !knots.is_closed() {
        return Err(crate::KnotProblem::NotPeriodicVector.into());
    }
    let n = knots.loop_count();
    if params.len() != n {
        return Err(MotionError::TooFewPoses {
            found: params.len(),
            needed: n,
            why: "to interpolate a closed loop: one per distinct control point",
        });
    }
    check_loop_params(params, true)?;
    // Unknowns are renumbered so that each row's largest entry sits on the diagonal:
    // with the diagonal off the band's middle, the banded block would be a poorly
    // conditioned corner of a well conditioned system.
    let short = |c: usize, k: usize| -> isize {
        let d = (c + n - k) % n;
        if d > n / 2 {
            d as isize - n as isize
        } else {
            d as isize
        }
    };
    let mut peaks: Vec<isize> = params
        .iter()
        .enumerate()
        .map(|(k, &u)| {
            let mut best = (f64::NEG_INFINITY, 0);
            folded_row(knots, u, |c, v| {
                if v > best.0 {
                    best = (v, short(c, k));
                }
            });
            best.1
        })
        .collect();
    peaks.sort_unstable();
    let shift = peaks[n / 2].rem_euclid(n as isize) as usize;
    let column = |c: usize| (c + n - shift) % n;
    // the band's reach below and above the diagonal, offsets taken the short way round
    let (mut lo, mut hi) = (0usize, 0usize);
    for (k, &u) in params.iter().enumerate() {
        folded_row(knots, u, |c, _| {
            let d = short(column(c), k);
            if d < 0 {
                lo = lo.max(d.unsigned_abs());
            } else {
                hi = hi.max(d as usize);
            }
        });
    }
    if lo + hi >= n {
        (lo, hi) = (0, n - 1);
    }
    let mut a = CyclicBand::zeros(n, lo, hi);
    for (k, &u) in params.iter().enumerate() {
        folded_row(knots, u, |c, v| a.add(k, column(c), v));
    }
    let mut y: Vec<Point8> = (0..n).map(data).collect();
    a.solve_in_place(&mut y)?;
    let x = (0..n).map(|c| y[column(c)]).collect();
    Ok(wrapped(x, knots.degree(), loop_sign(knots)))
}

/// The `N + p` control points (the last `p` repeating the first, times the loop sign
/// of `knots`) of the closed curve on the periodic `knots` that fits `data(k)` at `params[k]` in the least-squares
/// sense: the normal equations `(N^T N) P = N^T X` on the folded basis are cyclic
/// banded, of bandwidth `p` (docs/math.md §16). A loop has no ends to pin.
///
/// `params` must be non-decreasing in `[0, 1)`.
///
/// # Errors
/// [`KnotProblem::NotPeriodicVector`](crate::KnotProblem::NotPeriodicVector) for clamped
/// knots; [`MotionError::TooFewPoses`] for fewer parameters than distinct control points,
/// [`MotionError::InvalidParameters`] for the first parameter outside `[0, 1)` or
/// decreasing, [`MotionError::Singular`] when some control point has too little data
/// (the normal equations are singular).
pub fn least_squares_closed<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
) -> Result<Vec<Point8>, MotionError>
where
    F: Fn(usize) -> Point8 + Sync,
{
    check_loop_data(
        params,
        knots,
        "to approximate a closed loop: at least one per distinct control point",
    )?;
    let (gram, mut rhs) = folded_normal_equations(params, data, knots);
    gram.solve_in_place(&mut rhs)?;
    Ok(wrapped(rhs, knots.degree(), loop_sign(knots)))
}

/// The band of a loop's `N x N` symmetric matrices: `p` each side, or the whole matrix
/// when the loop is too short for the band not to meet itself.
pub(crate) fn loop_band(knots: &KnotVector) -> CyclicBand {
    let (n, p) = (knots.loop_count(), knots.degree());
    let (lo, hi) = if 2 * p < n { (p, p) } else { (0, n - 1) };
    CyclicBand::zeros(n, lo, hi)
}

/// `N^T N` and `N^T X` on the folded basis of periodic `knots` (its loop's `N`
/// distinct control points, the corners signed): the open fits' normal equations on
/// the unrolled `N + p` control points (parallel, tabulated), folded.
pub(crate) fn folded_normal_equations<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
) -> (CyclicBand, Vec<Point8>)
where
    F: Fn(usize) -> Point8 + Sync,
{
    let (gram, rhs) = normal_equations(params, &data, knots);
    (fold_band(knots, &gram), fold_points(knots, &rhs))
}

/// The loop's `N x N` matrix of a symmetric band `unrolled` over the `N + p` unrolled
/// control points: row and column `N + i` added onto `i`, times the loop sign.
pub(crate) fn fold_band(knots: &KnotVector, unrolled: &SymmetricBand) -> CyclicBand {
    let (n, p) = (knots.loop_count(), knots.degree());
    let fold = fold_index(knots);
    let mut out = loop_band(knots);
    for i in 0..n + p {
        for j in i.saturating_sub(p)..=i {
            let ((a, sa), (b, sb)) = (fold(i), fold(j));
            let v = sa * sb * unrolled.get(i, j);
            out.add(a, b, v);
            if i != j {
                out.add(b, a, v);
            }
        }
    }
    out
}

/// The loop's `N` entries of a vector over the `N + p` unrolled control points.
fn fold_points(knots: &KnotVector, unrolled: &[Point8]) -> Vec<Point8> {
    let fold = fold_index(knots);
    let mut out = vec![Point8::zeros(); knots.loop_count()];
    for (i, x) in unrolled.iter().enumerate() {
        let (a, s) = fold(i);
        out[a] += x * s;
    }
    out
}

/// Unrolled control point `i` as (its loop point, the sign it carries).
fn fold_index(knots: &KnotVector) -> impl Fn(usize) -> (usize, f64) {
    let n = knots.loop_count();
    let s = loop_sign(knots);
    move |i| (i % n, if i >= n { s } else { 1.0 })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::bspline::BSplineCurve;
    use nalgebra::DMatrix;

    fn point(k: usize, salt: f64) -> Point8 {
        Point8::from_fn(|r, _| ((k * 8 + r) as f64 * 0.37 + salt).sin())
    }

    /// Increasing random-looking parameters in `[0, 1)`, the first 0.
    pub(crate) fn loop_params(count: usize, seed: f64) -> Vec<f64> {
        let steps: Vec<f64> = (0..count)
            .map(|k| 1.0 + 0.8 * ((k as f64 + seed) * 2.1).sin())
            .collect();
        let total: f64 = steps.iter().sum();
        let mut sum = 0.0;
        steps
            .iter()
            .map(|d| {
                let u = sum / total;
                sum += d;
                u
            })
            .collect()
    }

    /// The interpolation breakpoints docs/math.md §16 gives: the parameters for odd
    /// degrees, 0 and the midpoints for even ones.
    fn breakpoints(params: &[f64], p: usize) -> Vec<f64> {
        if p % 2 == 1 {
            params.to_vec()
        } else {
            std::iter::once(0.0)
                .chain(params.windows(2).map(|w| 0.5 * (w[0] + w[1])))
                .collect()
        }
    }

    #[test]
    fn interpolation_hits_every_point_and_closes_smoothly() {
        for p in 1..=5 {
            for count in [p + 1, p + 2, 9, 40, 131] {
                if count < 3 {
                    continue;
                }
                let params = loop_params(count, p as f64);
                let knots = KnotVector::periodic(p, &breakpoints(&params, p)).unwrap();
                let points = interpolate_closed(&params, |k| point(k, 0.0), &knots).unwrap();
                assert_eq!(points.len(), count + p);
                let curve = BSplineCurve::new(knots, points, None).unwrap();
                for (k, &u) in params.iter().enumerate() {
                    let e = (curve.point(u) - point(k, 0.0)).amax();
                    assert!(e < 1e-10, "p {p} count {count} k {k}: {e}");
                }
                let e = (curve.point(1.0) - curve.point(0.0)).amax();
                assert!(e < 1e-12, "p {p} count {count}: seam {e}");
            }
        }
    }

    #[test]
    fn least_squares_agrees_with_dense_least_squares() {
        let p = 3;
        let count = 11;
        let params = loop_params(60, 0.4);
        let knots = KnotVector::periodic_uniform(p, count).unwrap();
        let got = least_squares_closed(&params, |k| point(k, 1.0), &knots).unwrap();
        // the folded collocation matrix, then least squares by SVD
        let mut a = DMatrix::<f64>::zeros(params.len(), count);
        for (k, &u) in params.iter().enumerate() {
            folded_row(&knots, u, |c, v| a[(k, c)] += v);
        }
        let svd = a.svd(true, true);
        for c in 0..8 {
            let b = nalgebra::DVector::from_fn(params.len(), |k, _| point(k, 1.0)[c]);
            let want = svd.solve(&b, 1e-14).unwrap();
            for i in 0..count {
                assert!((got[i][c] - want[i]).abs() < 1e-10, "{i} {c}");
            }
        }
        for i in 0..p {
            assert_eq!(got[count + i], got[i]);
        }
    }

    /// The signed collocation matrix built from the unrolled basis: column `c` of the
    /// `N + p` control points goes to `c mod N`, times `s` when `c >= N`.
    fn signed_collocation(params: &[f64], knots: &KnotVector, s: f64) -> DMatrix<f64> {
        let (n, p) = (knots.loop_count(), knots.degree());
        let mut a = DMatrix::<f64>::zeros(params.len(), n);
        for (k, &u) in params.iter().enumerate() {
            for c in 0..n + p {
                // the basis function of control point c alone: the curve of the unit point
                let mut points = vec![Point8::zeros(); n + p];
                points[c][0] = 1.0;
                let unit = BSplineCurve::new(knots.clone(), points, None).unwrap();
                a[(k, c % n)] += if c >= n { s } else { 1.0 } * unit.point(u)[0];
            }
        }
        a
    }

    #[test]
    fn an_anti_periodic_loop_interpolates_and_changes_sign_at_the_seam() {
        for p in 1..=5 {
            for count in [p + 1, p + 2, 9, 40, 131] {
                if count < 3 {
                    continue;
                }
                let params = loop_params(count, 0.3 * p as f64);
                let knots = KnotVector::periodic(p, &breakpoints(&params, p))
                    .unwrap()
                    .with_closure(super::super::Closure::AntiPeriodic)
                    .unwrap();
                let points = interpolate_closed(&params, |k| point(k, 2.0), &knots).unwrap();
                for i in 0..p {
                    assert_eq!(points[count + i], -points[i], "p {p} count {count}");
                }
                // the same signed system, solved densely
                if count <= 40 {
                    let lu = signed_collocation(&params, &knots, -1.0).lu();
                    for c in 0..8 {
                        let b = nalgebra::DVector::from_fn(count, |k, _| point(k, 2.0)[c]);
                        let want = lu.solve(&b).unwrap();
                        for i in 0..count {
                            let e = (points[i][c] - want[i]).abs();
                            assert!(e < 1e-10, "p {p} count {count} [{i}][{c}]: {e}");
                        }
                    }
                }
                let curve = BSplineCurve::new(knots, points, None).unwrap();
                for (k, &u) in params.iter().enumerate() {
                    let e = (curve.point(u) - point(k, 2.0)).amax();
                    assert!(e < 1e-10, "p {p} count {count} k {k}: {e}");
                }
                let e = (curve.point(1.0) + curve.point(0.0)).amax();
                assert!(e < 1e-12, "p {p} count {count}: seam {e}");
                if p >= 2 {
                    let e = (curve.derivative(1.0) + curve.derivative(0.0)).amax();
                    assert!(e < 1e-9, "p {p} count {count}: seam derivative {e}");
                }
            }
        }
    }

    #[test]
    fn anti_periodic_least_squares_agrees_with_dense_least_squares() {
        for p in [2, 3, 4] {
            let count = 11;
            let params = loop_params(60, 0.1 * p as f64);
            let knots = KnotVector::periodic_uniform(p, count)
                .unwrap()
                .with_closure(super::super::Closure::AntiPeriodic)
                .unwrap();
            let got = least_squares_closed(&params, |k| point(k, 1.5), &knots).unwrap();
            let svd = signed_collocation(&params, &knots, -1.0).svd(true, true);
            for c in 0..8 {
                let b = nalgebra::DVector::from_fn(params.len(), |k, _| point(k, 1.5)[c]);
                let want = svd.solve(&b, 1e-14).unwrap();
                for i in 0..count {
                    assert!((got[i][c] - want[i]).abs() < 1e-10, "p {p}: {i} {c}");
                }
            }
            for i in 0..p {
                assert_eq!(got[count + i], -got[i]);
            }
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let clamped = KnotVector::clamped_uniform(2, 4).unwrap();
        let err = interpolate_closed(&[0.0, 0.2, 0.4, 0.9], |_| Point8::zeros(), &clamped);
        assert!(matches!(
            err,
            Err(MotionError::Knots(crate::KnotProblem::NotPeriodicVector))
        ));
        let knots = KnotVector::periodic_uniform(2, 4).unwrap();
        let err = interpolate_closed(&[0.0, 0.5, 0.4, 0.9], |_| Point8::zeros(), &knots);
        assert!(matches!(
            err,
            Err(MotionError::InvalidParameters { index: 2, .. })
        ));
        let err = least_squares_closed(&[0.0, 0.5, 0.7, 1.0], |_| Point8::zeros(), &knots);
        assert!(matches!(
            err,
            Err(MotionError::InvalidParameters { index: 3, .. })
        ));
    }
}
