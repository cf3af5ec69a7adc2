//! Smoothing a closed loop (docs/math.md §16): §11's penalised least squares on the
//! folded basis of periodic knots. `N^T N` and the penalty `G` fold as the loop's
//! normal equations do (corners signed by the loop sign), and the cyclic banded
//! `K = N^T N + lambda G` is factored by its border (`CyclicCholesky`), which also
//! gives the band of `K^-1` for `tr H`: `O(m p^2 + N p^2)` per `lambda`, as for open fits.

use super::super::KnotVector;
use super::super::cyclic::CyclicBand;
use super::super::penalty::roughness;
use super::super::periodic::{
    check_loop_data, fold_band, folded_normal_equations, interpolate_closed, least_squares_closed,
    loop_sign, wrapped,
};
use super::{Fitted, Smoothed, Smoothing, check_smoothing, scored, search, too_heavy};
use crate::{MotionError, Point8};

/// Control points (`N + p`, the last `p` repeating the first times the loop sign) of
/// the closed curve on periodic `knots` that minimises
/// `sum_k |X_k - C(params[k])|^2 + lambda integral_0^1 |C''(u)|^2 du` over all data
/// terms (a loop has no ends to pin), with `lambda` given or chosen by generalized
/// cross-validation; `O(m p^2 + N p^2)` per `lambda`. The penalty runs round the whole
/// loop, the seam included. `lambda = 0` is the plain closed fit
/// ([`interpolate_closed`] for as many distinct control points as data, else
/// [`least_squares_closed`]).
///
/// `params` must be non-decreasing in `[0, 1)` (repeated values are fine for
/// `lambda > 0`), at least one per distinct control point.
///
/// ```
/// use motion_core::{Point8, bspline::{KnotVector, Smoothing, smooth_closed}};
/// let params: Vec<f64> = (0..200).map(|k| k as f64 / 200.0).collect();
/// // a circle plus a wiggle: smoothing keeps the circle
/// let data = |k: usize| {
///     let a = std::f64::consts::TAU * params[k];
///     Point8::from_fn(|r, _| match r { 0 => a.cos(), 1 => a.sin(), _ => 0.02 * (40.0 * a).sin() })
/// };
/// let knots = KnotVector::periodic_uniform(3, 40).unwrap();
/// let fit = smooth_closed(&params, data, &knots, Smoothing::Auto).unwrap();
/// assert!(fit.score.lambda > 0.0 && fit.score.trace < 40.0);
/// assert_eq!(fit.points[40..], fit.points[..3]);
/// ```
///
/// # Errors
/// [`MotionError::SmoothingDegree`] for degree 1, [`MotionError::InvalidSmoothing`] for
/// a negative or non-finite `lambda`, [`KnotProblem::NotPeriodicVector`](crate::KnotProblem::NotPeriodicVector)
/// for clamped knots, [`MotionError::TooFewPoses`] for fewer data than distinct control
/// points, [`MotionError::InvalidParameters`] for the first parameter outside `[0, 1)` or
/// decreasing, [`MotionError::SmoothingSingular`] where `lambda` is too large for double
/// precision; `lambda = 0` fails as the plain closed fit does.
pub fn smooth_closed<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
    smoothing: Smoothing,
) -> Result<Smoothed, MotionError>
where
    F: Fn(usize) -> Point8 + Sync,
{
    check_smoothing(knots.degree(), smoothing)?;
    check_loop_data(
        params,
        knots,
        "to smooth a closed loop: at least one per distinct control point",
    )?;
    let (n, m) = (knots.loop_count(), params.len());
    match smoothing {
        Smoothing::Fixed(0.0) => {
            let points = if m == n {
                interpolate_closed(params, &data, knots)?
            } else {
                least_squares_closed(params, &data, knots)?
            };
            let rss = Fitted::new(params, &data, knots).rss(0..m, &points);
            // at lambda = 0, H projects onto the loop's N control points
            Ok(scored(points, 0.0, rss, n as f64, m))
        }
        Smoothing::Fixed(lambda) => LoopProblem::new(params, &data, knots).evaluate(lambda),
        Smoothing::Auto => {
            let problem = LoopProblem::new(params, &data, knots);
            search(|lambda| problem.evaluate(lambda), 0)
        }
    }
}

/// The parts of a loop's normal equations that do not depend on `lambda`.
struct LoopProblem<'a, F> {
    fitted: Fitted<'a, F>,
    /// `N^T N` on the folded basis.
    gram: CyclicBand,
    /// `G` on the folded basis.
    rough: CyclicBand,
    /// `N^T X`.
    rhs: Vec<Point8>,
}

impl<'a, F> LoopProblem<'a, F>
where
    F: Fn(usize) -> Point8 + Sync,
{
    fn new(params: &'a [f64], data: &'a F, knots: &'a KnotVector) -> Self {
        let (gram, rhs) = folded_normal_equations(params, data, knots);
        Self {
            fitted: Fitted::new(params, data, knots),
            gram,
            rough: folded_roughness(knots),
            rhs,
        }
    }

    /// The fit at `lambda > 0` with its score.
    fn evaluate(&self, lambda: f64) -> Result<Smoothed, MotionError> {
        let factor = self
            .gram
            .plus_scaled(lambda, &self.rough)
            .cholesky()
            .map_err(|e| too_heavy(e, lambda))?;
        let mut points = self.rhs.clone();
        factor.solve_in_place(&mut points);
        // tr H = tr(K^-1 N^T N): only K^-1's entries on N^T N's cyclic band count
        let trace = factor.trace_of_inverse_times(&self.gram);
        let knots = self.fitted.knots;
        let points = wrapped(points, knots.degree(), loop_sign(knots));
        let rss = self.rss(&points);
        Ok(scored(points, lambda, rss, trace, self.fitted.params.len()))
    }

    /// `RSS` over all data, of the `N + p` (wrapped) control points.
    fn rss(&self, points: &[Point8]) -> f64 {
        self.fitted.rss(0..self.fitted.params.len(), points)
    }
}

/// `G_ij = integral_0^1 N_i'' N_j'' du` on the folded basis: §11's penalty over the
/// domain `[0, 1]` of the `N + p` basis functions, folded.
fn folded_roughness(knots: &KnotVector) -> CyclicBand {
    fold_band(knots, &roughness(knots))
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::*;
    use crate::bspline::basis::basis_derivatives;
    use crate::bspline::periodic::tests::loop_params;
    use crate::bspline::{BSplineCurve, Closure};

    /// A smooth loop in R^8 with a sign `s` per turn (`C(u + 1) = s C(u)`), plus a
    /// wiggle.
    fn noisy(u: f64, k: usize, s: f64) -> Point8 {
        let a = std::f64::consts::TAU * u;
        let turn = if s < 0.0 { 0.5 * a } else { a };
        Point8::from_fn(|r, _| {
            let clean = match r % 3 {
                0 => (turn + r as f64).cos(),
                1 => (turn + r as f64).sin(),
                _ => (2.0 * a + r as f64).sin() * if s < 0.0 { (0.5 * a).cos() } else { 1.0 },
            };
            clean + 0.03 * ((k * 8 + r) as f64 * 1.37).sin()
        })
    }

    fn closure(s: f64) -> Closure {
        if s < 0.0 {
            Closure::AntiPeriodic
        } else {
            Closure::Periodic
        }
    }

    /// The loop's folded collocation matrix from unit curves (each unrolled control
    /// point alone), as the tests of `periodic.rs` build it.
    fn collocation(params: &[f64], knots: &KnotVector, s: f64) -> DMatrix<f64> {
        let (n, p) = (knots.loop_count(), knots.degree());
        let mut a = DMatrix::<f64>::zeros(params.len(), n);
        for c in 0..n + p {
            let mut points = vec![Point8::zeros(); n + p];
            points[c][0] = 1.0;
            let unit = BSplineCurve::new(knots.clone(), points, None).unwrap();
            for (k, &u) in params.iter().enumerate() {
                a[(k, c % n)] += if c >= n { s } else { 1.0 } * unit.point(u)[0];
            }
        }
        a
    }

    /// The folded penalty by composite Simpson (64 panels a span) on second
    /// derivatives from A2.3: independent of Gauss-Legendre and of the folding code.
    fn dense_penalty(knots: &KnotVector, s: f64) -> DMatrix<f64> {
        let (n, p) = (knots.loop_count(), knots.degree());
        let k = knots.as_slice();
        let mut g = DMatrix::<f64>::zeros(n, n);
        for span in p..n + p {
            let (a, b) = (k[span], k[span + 1]);
            let panels = 64;
            let h = (b - a) / panels as f64;
            for q in 0..=2 * panels {
                let weight = match q {
                    0 => 1.0,
                    q if q == 2 * panels => 1.0,
                    q if q % 2 == 1 => 4.0,
                    _ => 2.0,
                } * h
                    / 6.0;
                let u = a + q as f64 * h / 2.0;
                let d = basis_derivatives(span, u, p, 2, k);
                for i in 0..=p {
                    for j in 0..=p {
                        let (ci, cj) = (span - p + i, span - p + j);
                        let si = if ci >= n { s } else { 1.0 };
                        let sj = if cj >= n { s } else { 1.0 };
                        g[(ci % n, cj % n)] += weight * si * sj * d[2][i] * d[2][j];
                    }
                }
            }
        }
        g
    }

    #[test]
    fn fixed_lambda_agrees_with_the_dense_normal_equations_and_hat_matrix() {
        for s in [1.0, -1.0] {
            for p in 2..=5 {
                // loops too short for a border (dense) and long enough
                for n in [p + 1, 2 * p + 1, 12, 37] {
                    let m = 3 * n + 5;
                    let params = loop_params(m, 0.3 * p as f64 + n as f64);
                    let knots = KnotVector::periodic_uniform(p, n)
                        .unwrap()
                        .with_closure(closure(s))
                        .unwrap();
                    let data = |k: usize| noisy(params[k], k, s);
                    let a = collocation(&params, &knots, s);
                    let g = dense_penalty(&knots, s);
                    for lambda in [1e-6, 1e-3, 0.1] {
                        let got =
                            smooth_closed(&params, data, &knots, Smoothing::Fixed(lambda)).unwrap();
                        let k = a.transpose() * &a + &g * lambda;
                        let inverse = k.clone().try_inverse().unwrap();
                        let hat = &a * &inverse * a.transpose();
                        let mut rss = 0.0;
                        for c in 0..8 {
                            let x = DVector::from_fn(m, |k, _| data(k)[c]);
                            let want = &inverse * (a.transpose() * &x);
                            for i in 0..n {
                                let e = (got.points[i][c] - want[i]).abs();
                                assert!(
                                    e < 1e-8,
                                    "s {s} p {p} n {n} lambda {lambda}: [{i}][{c}] {e}"
                                );
                            }
                            rss += (&x - &hat * &x).norm_squared();
                        }
                        let trace = hat.trace();
                        let e = (got.score.trace - trace).abs();
                        assert!(
                            e < 1e-8 * trace,
                            "s {s} p {p} n {n}: tr H {} vs {trace}",
                            got.score.trace
                        );
                        let e = (got.score.rss - rss / 8.0).abs();
                        assert!(e < 1e-8 * rss, "s {s} p {p} n {n}: rss");
                        for i in 0..p {
                            assert_eq!(got.points[n + i], got.points[i] * s);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_folded_penalty_is_the_loops_bending_energy() {
        // P^T G P = integral_0^1 |C''|^2 for the curve of P: the seam's spans included
        for s in [1.0, -1.0] {
            for p in [2, 3, 4] {
                let n = 9;
                let knots = KnotVector::periodic(p, &loop_params(n, 1.0))
                    .unwrap()
                    .with_closure(closure(s))
                    .unwrap();
                let g = folded_roughness(&knots).to_dense();
                let reference = dense_penalty(&knots, s);
                let e = (&g - &reference).amax();
                assert!(e < 1e-6 * reference.amax(), "s {s} p {p}: G off by {e}");
                // the symmetric penalty, entry by entry
                assert!((&g - g.transpose()).amax() < 1e-12 * g.amax());
            }
        }
    }

    #[test]
    fn zero_lambda_is_the_plain_closed_fit_and_a_large_one_flattens_the_loop() {
        let (p, n) = (3, 10);
        let params = loop_params(60, 0.2);
        let knots = KnotVector::periodic_uniform(p, n).unwrap();
        let data = |k: usize| noisy(params[k], k, 1.0);
        let plain = least_squares_closed(&params, data, &knots).unwrap();
        let zero = smooth_closed(&params, data, &knots, Smoothing::Fixed(0.0)).unwrap();
        assert_eq!(zero.points, plain);
        assert_eq!(zero.score.trace, n as f64);
        // a periodic loop's penalty vanishes only on constants: heavy smoothing leaves
        // the data's mean
        let heavy = smooth_closed(&params, data, &knots, Smoothing::Fixed(1e8)).unwrap();
        let mean = (0..params.len()).map(data).sum::<Point8>() / params.len() as f64;
        for x in &heavy.points {
            assert!((x - mean).amax() < 1e-4, "{}", (x - mean).amax());
        }
        assert!(
            (heavy.score.trace - 1.0).abs() < 1e-3,
            "{}",
            heavy.score.trace
        );
    }

    #[test]
    fn auto_finds_the_least_gcv_and_the_loop_stays_smooth_at_the_seam() {
        for s in [1.0, -1.0] {
            let (p, n) = (3, 60);
            let params = loop_params(240, 0.7);
            let knots = KnotVector::periodic_uniform(p, n)
                .unwrap()
                .with_closure(closure(s))
                .unwrap();
            let data = |k: usize| noisy(params[k], k, s);
            let auto = smooth_closed(&params, data, &knots, Smoothing::Auto).unwrap();
            let best = auto.score.gcv.unwrap();
            // a fine grid over the searched range finds nothing better than 1e-4
            let (lo, hi) = crate::bspline::AUTO_LOG10_RANGE;
            for i in 0..=360 {
                let x = lo + (hi - lo) * i as f64 / 360.0;
                if let Ok(fit) =
                    smooth_closed(&params, data, &knots, Smoothing::Fixed(10f64.powf(x)))
                    && let Some(gcv) = fit.score.gcv
                {
                    assert!(
                        best <= gcv * (1.0 + 1e-4),
                        "s {s}: 10^{x} scores {gcv} < {best}"
                    );
                }
            }
            assert!(auto.score.trace > 3.0 && auto.score.trace < n as f64 - 1.0);
            let curve = BSplineCurve::new(knots.clone(), auto.points, None).unwrap();
            assert!((curve.point(1.0) - curve.point(0.0) * s).amax() < 1e-12);
            assert!((curve.derivative(1.0) - curve.derivative(0.0) * s).amax() < 1e-9);
        }
    }

    #[test]
    fn bad_input_is_named() {
        let knots = KnotVector::periodic_uniform(3, 8).unwrap();
        let params = loop_params(20, 0.0);
        let data = |_| Point8::zeros();
        let linear = KnotVector::periodic_uniform(1, 8).unwrap();
        assert!(matches!(
            smooth_closed(&params, data, &linear, Smoothing::Auto),
            Err(MotionError::SmoothingDegree { degree: 1 })
        ));
        assert!(matches!(
            smooth_closed(&params, data, &knots, Smoothing::Fixed(-1.0)),
            Err(MotionError::InvalidSmoothing { .. })
        ));
        assert!(matches!(
            smooth_closed(&params[..5], data, &knots, Smoothing::Auto),
            Err(MotionError::TooFewPoses {
                found: 5,
                needed: 8,
                ..
            })
        ));
        // a periodic loop's penalty leaves the constants free: beyond double precision
        let knots_40 = KnotVector::periodic_uniform(3, 40).unwrap();
        let many = loop_params(100, 0.0);
        let err = smooth_closed(
            &many,
            |k| noisy(many[k], k, 1.0),
            &knots_40,
            Smoothing::Fixed(1e300),
        );
        assert!(
            matches!(err, Err(MotionError::SmoothingSingular { .. })),
            "{err:?}"
        );
        assert!(
            err.unwrap_err()
                .to_string()
                .contains("lambda 1e300 is singular")
        );
        let mut bad = params.clone();
        bad[19] = 1.0;
        assert!(matches!(
            smooth_closed(&bad, data, &knots, Smoothing::Auto),
            Err(MotionError::InvalidParameters { index: 19, .. })
        ));
        let clamped = KnotVector::clamped_uniform(3, 8).unwrap();
        assert!(matches!(
            smooth_closed(&params, data, &clamped, Smoothing::Auto),
            Err(MotionError::Knots(crate::KnotProblem::NotPeriodicVector))
        ));
    }
}
