//! Smoothing (docs/math.md §11): penalised least squares in R^8,
//! `(N^T N + lambda G) P = N^T X`, and the choice of `lambda` by generalized
//! cross-validation, all on band matrices in `O(m p^2 + n p^2)` per `lambda`.

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use rayon::prelude::*;

use super::banded::SymmetricBand;
use super::basis::{BasisValues, Degree, basis_in, with_degree};
use super::penalty::roughness;
use super::solve::{check_params, normal_equations};
use super::{BasisPieces, Ends, KnotVector, SpanFinder, interpolate, least_squares};
use crate::{MotionError, Point8};

/// How much a fit is smoothed: the weight `lambda` of the roughness penalty
/// `integral_0^1 |C''(u)|^2 du` against the squared distances to the data. Serialised
/// as `"auto"` or `{"fixed": lambda}`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Smoothing {
    /// A given `lambda >= 0`, in the unit of `u` (which runs over `[0, 1]`); 0 is the plain
    /// fit.
    Fixed(f64),
    /// The `lambda` in `[1e-12, 1e6]` that minimises generalized cross-validation.
    Auto,
}

/// The range of `log10 lambda` that [`Smoothing::Auto`] searches.
pub const AUTO_LOG10_RANGE: (f64, f64) = (-12.0, 6.0);

impl FromStr for Smoothing {
    type Err = String;

    /// `auto` or a number. Only the syntax is checked here: a negative or non-finite
    /// weight is [`MotionError::InvalidSmoothing`] where it is used ([`smooth`],
    /// [`fit`](crate::design::fit)), so that a command line can say which option it was.
    ///
    /// ```
    /// use motion_core::bspline::Smoothing;
    /// assert_eq!("auto".parse(), Ok(Smoothing::Auto));
    /// assert_eq!("1e-3".parse(), Ok(Smoothing::Fixed(1e-3)));
    /// assert!("x".parse::<Smoothing>().unwrap_err().contains("not a number"));
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Smoothing::Auto);
        }
        s.parse::<f64>().map(Smoothing::Fixed).map_err(|_| {
            format!(
                "`{s}` is not a number: give a smoothing weight LAMBDA >= 0 (0 is the plain fit) or `auto`"
            )
        })
    }
}

impl fmt::Display for Smoothing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Smoothing::Fixed(v) => write!(f, "{v}"),
            Smoothing::Auto => f.write_str("auto"),
        }
    }
}

/// A smoothed fit: its control points and how it scores.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// The control points `P_0..P_n`.
    pub points: Vec<Point8>,
    /// The `lambda` used and its generalized cross-validation.
    pub score: SmoothingScore,
}

/// The `lambda` of a smoothed fit and the numbers of its generalized cross-validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingScore {
    /// The `lambda` used (the chosen one for [`Smoothing::Auto`]).
    pub lambda: f64,
    /// `GCV = m' RSS / (m' - tr H)^2`; `None` where `tr H = m'` (an interpolating fit,
    /// whose score is undefined).
    pub gcv: Option<f64>,
    /// `RSS`: the squared 8-d residuals of the data terms, summed, divided by 8.
    pub rss: f64,
    /// `tr H`, the trace of the hat matrix `N (N^T N + lambda G)^-1 N^T`: the effective
    /// number of free control points.
    pub trace: f64,
    /// `m'`, the number of data terms: all poses with free ends, all but the first and
    /// last with pinned ends.
    pub data_terms: usize,
}

/// Control points of the curve on `knots` that minimises
/// `sum_k |X_k - C(params[k])|^2 + lambda integral_0^1 |C''(u)|^2 du` over the data
/// terms of [`least_squares`] (all with [`Ends::Free`]; with [`Ends::Pinned`],
/// `P_0 = X_0`, `P_n = X_m` and the interior terms), with `lambda` given or chosen by
/// generalized cross-validation; `O(m p^2 + n p^2)` per `lambda`, no dense matrix.
///
/// `params` must be non-decreasing in `[0, 1]` (repeated values are fine), starting
/// at 0 and ending at 1 when pinned; any number of control points up to the number of
/// data points (as many is a smoothing spline). `lambda = 0` is exactly the plain fit
/// ([`interpolate`] for as many control points as data, else [`least_squares`]).
///
/// ```
/// use motion_core::{Point8, bspline::{Ends, KnotVector, Smoothing, smooth}};
/// let params: Vec<f64> = (0..=200).map(|k| k as f64 / 200.0).collect();
/// // a line plus a wiggle: heavy smoothing leaves the line
/// let data = |k: usize| Point8::repeat(1.0 + params[k] + 0.01 * (90.0 * params[k]).sin());
/// let knots = KnotVector::clamped_uniform(3, 40).unwrap();
/// let heavy = smooth(&params, data, &knots, Ends::Free, Smoothing::Fixed(1e5)).unwrap();
/// assert!((heavy.points[0][0] - 1.0).abs() < 1e-3 && (heavy.points[39][0] - 2.0).abs() < 1e-3);
/// let auto = smooth(&params, data, &knots, Ends::Free, Smoothing::Auto).unwrap();
/// assert!(auto.score.lambda > 0.0 && auto.score.gcv.is_some());
/// ```
///
/// # Errors
/// [`MotionError::SmoothingDegree`] for degree 1, [`MotionError::InvalidSmoothing`] for a
/// negative or non-finite `lambda`, [`MotionError::TooFewPoses`] for fewer than 2 data
/// points or more control points than data, [`MotionError::InvalidParameters`], and
/// [`MotionError::Singular`] for data at fewer than two distinct parameters,
/// [`MotionError::SmoothingSingular`] where `lambda` is too large for double precision
/// (a huge `lambda` only approaches the least-squares line); `lambda = 0` fails as the
/// plain fit does.
pub fn smooth<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
    ends: Ends,
    smoothing: Smoothing,
) -> Result<Smoothed, MotionError>
where
    F: Fn(usize) -> Point8 + Sync,
{
    check_smoothing(knots.degree(), smoothing)?;
    let m = params.len();
    let count = knots.control_count();
    if m < 2 || count > m {
        return Err(MotionError::TooFewPoses {
            found: m,
            needed: count.max(2),
            why: "to smooth: at least one per control point",
        });
    }
    check_params(params)?;
    if params[0] == params[m - 1] {
        // every curve through the data's one parameter with the data's slope ties
        return Err(MotionError::Singular { control_point: 0 });
    }
    let problem = Problem::new(params, &data, knots, ends);
    match smoothing {
        Smoothing::Fixed(0.0) => {
            let points = if count == m {
                interpolate(params, &data, knots)?
            } else {
                least_squares(params, &data, knots, ends)?
            };
            // at lambda = 0, H projects onto the free control points: tr H is their number
            let trace = problem.free.len() as f64;
            let rss = problem.rss(&points);
            Ok(problem.outcome(points, 0.0, rss, trace))
        }
        Smoothing::Fixed(lambda) => problem.evaluate(lambda),
        Smoothing::Auto => problem.auto(),
    }
}

/// Checks that `smoothing` can smooth a curve of degree `degree`.
///
/// # Errors
/// [`MotionError::SmoothingDegree`] below degree 2, [`MotionError::InvalidSmoothing`] for
/// a negative or non-finite `lambda`.
pub(crate) fn check_smoothing(degree: usize, smoothing: Smoothing) -> Result<(), MotionError> {
    if degree < 2 {
        return Err(MotionError::SmoothingDegree { degree });
    }
    match smoothing {
        Smoothing::Fixed(lambda) if !(lambda.is_finite() && lambda >= 0.0) => {
            Err(MotionError::InvalidSmoothing { lambda })
        }
        _ => Ok(()),
    }
}

/// The parts of the normal equations that do not depend on `lambda`, restricted to the
/// free control points; the pinned ones' columns moved to the right-hand side.
struct Problem<'a, F> {
    fitted: Fitted<'a, F>,
    free: Range<usize>,
    terms: Range<usize>,
    /// `N^T N` on the free control points.
    gram: SymmetricBand,
    /// `G` on the free control points.
    rough: SymmetricBand,
    /// `N^T X` minus the pinned columns of `N^T N` times the pinned points.
    rhs_data: Vec<Point8>,
    /// Minus the pinned columns of `G` times the pinned points.
    rhs_rough: Vec<Point8>,
    /// `P_0` and `P_n` when pinned.
    pinned: Option<(Point8, Point8)>,
}

impl<'a, F> Problem<'a, F>
where
    F: Fn(usize) -> Point8 + Sync,
{
    fn new(params: &'a [f64], data: &'a F, knots: &'a KnotVector, ends: Ends) -> Self {
        let m = params.len();
        let count = knots.control_count();
        let (n, p) = (count - 1, knots.degree());
        let (gram, mut rhs_data) = normal_equations(params, data, knots);
        let rough = roughness(knots);
        let mut rhs_rough = vec![Point8::zeros(); count];
        let (free, terms, pinned) = match ends {
            Ends::Free => (0..count, 0..m, None),
            Ends::Pinned => {
                let (first, last) = (data(0), data(m - 1));
                for i in 1..n {
                    if i <= p {
                        rhs_data[i] -= first * gram.get(i, 0);
                        rhs_rough[i] -= first * rough.get(i, 0);
                    }
                    if n - i <= p {
                        rhs_data[i] -= last * gram.get(n, i);
                        rhs_rough[i] -= last * rough.get(n, i);
                    }
                }
                (1..n, 1..m - 1, Some((first, last)))
            }
        };
        Self {
            fitted: Fitted::new(params, data, knots),
            gram: gram.sub(free.clone()),
            rough: rough.sub(free.clone()),
            rhs_data: rhs_data[free.clone()].to_vec(),
            rhs_rough: rhs_rough[free.clone()].to_vec(),
            free,
            terms,
            pinned,
        }
    }

    /// The fit at `lambda > 0` with its score.
    fn evaluate(&self, lambda: f64) -> Result<Smoothed, MotionError> {
        let factor = self
            .gram
            .plus_scaled(lambda, &self.rough)
            .cholesky(self.free.start)
            .map_err(|e| too_heavy(e, lambda))?;
        let mut free: Vec<Point8> = self
            .rhs_data
            .iter()
            .zip(&self.rhs_rough)
            .map(|(a, b)| a + b * lambda)
            .collect();
        factor.solve_in_place(&mut free);
        // tr H = tr(N (A^-1) N^T) = tr(A^-1 N^T N): both banded, only the band of A^-1 counts
        let trace = factor.inverse_band().trace_of_product(&self.gram);
        let points = match self.pinned {
            Some((first, last)) => {
                let mut all = Vec::with_capacity(free.len() + 2);
                all.push(first);
                all.extend(free);
                all.push(last);
                all
            }
            None => free,
        };
        let rss = self.rss(&points);
        Ok(self.outcome(points, lambda, rss, trace))
    }

    fn outcome(&self, points: Vec<Point8>, lambda: f64, rss: f64, trace: f64) -> Smoothed {
        scored(points, lambda, rss, trace, self.terms.len())
    }

    /// `RSS` over the data terms.
    fn rss(&self, points: &[Point8]) -> f64 {
        self.fitted.rss(self.terms.clone(), points)
    }

    /// The fit at the `lambda` of least GCV ([`search`]).
    fn auto(&self) -> Result<Smoothed, MotionError> {
        search(|lambda| self.evaluate(lambda), self.free.start)
    }
}

/// A fit's data and a fast way to its curve at the data's parameters.
struct Fitted<'a, F> {
    params: &'a [f64],
    data: &'a F,
    knots: &'a KnotVector,
    finder: SpanFinder<'a>,
    table: Option<BasisPieces>,
}

impl<'a, F> Fitted<'a, F>
where
    F: Fn(usize) -> Point8 + Sync,
{
    fn new(params: &'a [f64], data: &'a F, knots: &'a KnotVector) -> Self {
        Self {
            params,
            data,
            knots,
            finder: SpanFinder::new(knots),
            // with many points per span, tabulated basis pieces beat the recurrence
            table: (params.len() >= 4 * knots.control_count()).then(|| BasisPieces::new(knots)),
        }
    }

    /// `RSS`: the squared 8-d residuals of the data `terms` against the curve of all
    /// `points` (on a loop the `N + p` unrolled ones), divided by 8; chunks in
    /// parallel, summed in order so the result does not depend on the thread count.
    fn rss(&self, terms: Range<usize>, points: &[Point8]) -> f64 {
        let p = self.knots.degree();
        let start = terms.start;
        let terms = &self.params[terms];
        let chunk = (1 << 14).max(terms.len().div_ceil(4 * rayon::current_num_threads()));
        let parts: Vec<f64> = terms
            .par_chunks(chunk.max(1))
            .enumerate()
            .map(|(c, us)| with_degree!(p, d => self.rss_share(d, us, start + c * chunk, points)))
            .collect();
        parts.iter().sum::<f64>() / 8.0
    }

    #[inline(always)]
    fn rss_share<D: Degree>(&self, d: D, us: &[f64], start: usize, points: &[Point8]) -> f64 {
        let p = d.get();
        let k = self.knots.as_slice();
        let last = self.knots.control_count() - 1;
        let mut n: BasisValues = Default::default();
        let mut span = self.finder.span(us[0]);
        let mut sum = 0.0;
        for (i, &u) in us.iter().enumerate() {
            while span < last && u >= k[span + 1] {
                span += 1;
            }
            match &self.table {
                Some(table) => table.values(d, span, u, k, &mut n),
                None => basis_in(span, u, d, k, &mut n),
            }
            let mut r = (self.data)(start + i);
            for a in 0..=p {
                r -= points[span - p + a] * n[a];
            }
            sum += r.norm_squared();
        }
        sum
    }
}

/// A singular penalised system is `lambda`'s fault: too heavy for double precision.
fn too_heavy(e: MotionError, lambda: f64) -> MotionError {
    match e {
        MotionError::Singular { control_point } => MotionError::SmoothingSingular {
            lambda,
            control_point,
        },
        e => e,
    }
}

/// A fit's score: `GCV = m' RSS / (m' - tr H)^2` over `terms` data terms, undefined
/// where `tr H` reaches `m'` (an interpolating fit).
fn scored(points: Vec<Point8>, lambda: f64, rss: f64, trace: f64, terms: usize) -> Smoothed {
    let m = terms as f64;
    let gap = m - trace;
    // tr H reaches m' only for an interpolating fit; allow for its rounding
    let gcv = (gap > 1e-9 * m).then(|| m * rss / (gap * gap));
    Smoothed {
        points,
        score: SmoothingScore {
            lambda,
            gcv,
            rss,
            trace,
            data_terms: terms,
        },
    }
}

/// The `lambda` that minimises GCV over `log10 lambda` in [`AUTO_LOG10_RANGE`], each
/// fit made by `evaluate`: a grid of whole decades finds the best basin, Brent's method
/// (golden sections and parabolas) refines it to 1e-3 decades. Values of `lambda` whose
/// system is singular or whose score is undefined count as worst; when all do, the
/// first failure is the error (`first_free` names the control point otherwise).
fn search(
    evaluate: impl Fn(f64) -> Result<Smoothed, MotionError>,
    first_free: usize,
) -> Result<Smoothed, MotionError> {
    let (lo, hi) = AUTO_LOG10_RANGE;
    let mut best: Option<(f64, Smoothed)> = None;
    let mut failure = None;
    let mut score = |x: f64| -> f64 {
        match evaluate(10f64.powf(x)) {
            Ok(fit) => {
                let s = fit.score.gcv.unwrap_or(f64::INFINITY);
                if best.as_ref().is_none_or(|(b, _)| s < *b) {
                    best = Some((s, fit));
                }
                s
            }
            Err(e) => {
                failure.get_or_insert(e);
                f64::INFINITY
            }
        }
    };
    let steps = (hi - lo).round() as usize;
    let grid: Vec<(f64, f64)> = (0..=steps)
        .map(|i| {
            let x = lo + i as f64;
            (x, score(x))
        })
        .collect();
    let (at, &(x, fx)) = grid
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .expect("the grid is not empty");
    if fx.is_finite() {
        let a = grid[at.saturating_sub(1)].0;
        let b = grid[(at + 1).min(steps)].0;
        brent(&mut score, a, b, x, fx, 1e-3);
    }
    match best {
        Some((_, fit)) if fit.score.gcv.is_some() => Ok(fit),
        _ => Err(failure.unwrap_or(MotionError::SmoothingSingular {
            lambda: 10f64.powf(hi),
            control_point: first_free,
        })),
    }
}

/// Brent's minimisation on `[a, b]` from a point `x` inside with `f(x) = fx`, to an
/// absolute tolerance `tol` in `x` (Brent 1973, ch. 5): parabolic steps where they
/// behave, golden sections where not. Returns the best point found.
fn brent(
    f: &mut impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    x: f64,
    fx: f64,
    tol: f64,
) -> (f64, f64) {
    const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 - sqrt 5) / 2
    let (mut x, mut fx) = (x, fx);
    let (mut w, mut fw, mut v, mut fv) = (x, fx, x, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (a + b);
        if (x - mid).abs() <= 2.0 * tol - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            // parabola through x, w, v
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut s = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                s = -s;
            }
            q = q.abs();
            if s.abs() < (0.5 * q * e).abs() && s > q * (a - x) && s < q * (b - x) {
                e = d;
                d = s / q;
                let u = x + d;
                if u - a < 2.0 * tol || b - u < 2.0 * tol {
                    d = if x < mid { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < mid { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

mod closed;
pub use closed::smooth_closed;

#[cfg(test)]
mod tests;
