//! B-spline basis functions: span search and the non-zero basis functions and their
//! derivatives at one parameter (The NURBS Book, A2.1-A2.3).
//!
//! These work on any non-decreasing knot slice `u_0..u_(n+p+1)`, clamped or not, and
//! allocate nothing: scratch space lives on the stack, which bounds the degree by
//! [`MAX_DEGREE`].

pub use crate::limits::MAX_DEGREE;

/// Non-zero basis function values at one parameter: `N_(span-p+i, p)(u)` at index `i`.
pub type BasisValues = [f64; MAX_DEGREE + 1];

/// The span index `i` with `u_i <= u < u_(i+1)` (A2.1), for a curve of `n + 1`
/// control points and degree `p`; `u` at or beyond `u_(n+1)` lies in the last
/// non-empty span `n`, `u` at or before `u_p` in the first, `p`.
///
/// ```
/// use motion_core::bspline::basis::find_span;
/// let knots = [0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.];
/// assert_eq!(find_span(7, 2, 2.5, &knots), 4);
/// assert_eq!(find_span(7, 2, 5.0, &knots), 7);
/// assert_eq!(find_span(7, 2, 4.0, &knots), 7);
/// ```
///
/// # Panics
/// When `knots` holds fewer than `n + 2` values or `p > n`. This is the raw
/// building block; [`KnotVector::find_span`](super::KnotVector::find_span) checks
/// its shape once, when it is made, and cannot panic.
#[inline]
pub fn find_span(n: usize, p: usize, u: f64, knots: &[f64]) -> usize {
    if u >= knots[n + 1] {
        return n;
    }
    if u <= knots[p] {
        return p;
    }
    // Knots u_(p+1)..u_n that are <= u: each moves the span one to the right.
    p + knots[p + 1..=n].partition_point(|&k| k <= u)
}

/// The `p + 1` non-zero basis functions `N_(span-p..span, p)(u)` (A2.2), written to
/// `out[0..=p]`.
///
/// `span` must be a non-empty span (`u_span < u_(span+1)`), as [`find_span`] returns.
///
/// ```
/// use motion_core::bspline::basis::{basis_functions, BasisValues};
/// let knots = [0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.];
/// let mut n: BasisValues = Default::default();
/// basis_functions(4, 2.5, 2, &knots, &mut n);
/// assert_eq!(&n[..3], &[0.125, 0.75, 0.125]);
/// ```
///
/// # Panics
/// When `p > MAX_DEGREE`, `span < p - 1` or `knots` holds fewer than `span + p + 1`
/// values: the raw building block, for callers that hold a checked
/// [`KnotVector`](super::KnotVector) and its spans.
#[inline]
pub fn basis_functions(span: usize, u: f64, p: usize, knots: &[f64], out: &mut BasisValues) {
    basis_in(span, u, Dynamic(p), knots, out);
}

/// A degree known at compile time ([`Fixed`]) or only at run time ([`Dynamic`]): hot
/// loops are written once over `D: Degree` and, for the common degrees, compiled with
/// constant bounds so they unroll.
pub(crate) trait Degree: Copy + Send + Sync {
    fn get(self) -> usize;
}

/// A degree fixed at compile time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fixed<const P: usize>;

impl<const P: usize> Degree for Fixed<P> {
    #[inline(always)]
    fn get(self) -> usize {
        P
    }
}

/// A degree known only at run time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dynamic(pub(crate) usize);

impl Degree for Dynamic {
    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }
}

/// Runs `$body` with `$d` bound to the degree `$p` as a [`Degree`]: [`Fixed`] for 1 to 5,
/// [`Dynamic`] above.
macro_rules! with_degree {
    ($p:expr, $d:ident => $body:expr) => {
        match $p {
            1 => {
                let $d = $crate::bspline::basis::Fixed::<1>;
                $body
            }
            2 => {
                let $d = $crate::bspline::basis::Fixed::<2>;
                $body
            }
            3 => {
                let $d = $crate::bspline::basis::Fixed::<3>;
                $body
            }
            4 => {
                let $d = $crate::bspline::basis::Fixed::<4>;
                $body
            }
            5 => {
                let $d = $crate::bspline::basis::Fixed::<5>;
                $body
            }
            p => {
                let $d = $crate::bspline::basis::Dynamic(p);
                $body
            }
        }
    };
}
pub(crate) use with_degree;

/// A2.2 for any [`Degree`].
#[inline(always)]
pub(crate) fn basis_in<D: Degree>(span: usize, u: f64, d: D, knots: &[f64], out: &mut BasisValues) {
    let p = d.get();
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    out[0] = 1.0;
    for j in 1..=p {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = out[r] / (right[r + 1] + left[j - r]);
            out[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        out[j] = saved;
    }
}

/// The highest derivative order [`basis_derivatives`] computes: all that are non-zero.
pub const MAX_DERIVATIVE: usize = MAX_DEGREE;

/// The non-zero basis functions and their derivatives up to `order` (at most
/// [`MAX_DERIVATIVE`]) (A2.3): `out[k][i]` is the `k`-th derivative of
/// `N_(span-p+i, p)` at `u`. Derivatives above the degree are zero.
///
/// ```
/// use motion_core::bspline::basis::basis_derivatives;
/// let knots = [0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.];
/// let d = basis_derivatives(4, 2.5, 2, 1, &knots);
/// assert_eq!(&d[0][..3], &[0.125, 0.75, 0.125]);
/// assert_eq!(&d[1][..3], &[-0.5, 0.0, 0.5]);
/// ```
///
/// # Panics
/// As [`basis_functions`].
pub fn basis_derivatives(
    span: usize,
    u: f64,
    p: usize,
    order: usize,
    knots: &[f64],
) -> [BasisValues; MAX_DERIVATIVE + 1] {
    let mut scratch = Derivatives::new();
    scratch.compute(span, u, p, order, knots);
    scratch.ders
}

const M: usize = MAX_DEGREE + 1;

/// A2.3 with its scratch space kept between calls, for loops over many spans: only
/// the `(p + 1)^2` entries in use are touched.
#[derive(Debug, Clone)]
pub(crate) struct Derivatives {
    /// `ders[k][i]`: the `k`-th derivative of `N_(span-p+i, p)`, after [`compute`](Self::compute).
    pub(crate) ders: [BasisValues; MAX_DERIVATIVE + 1],
    ndu: [[f64; M]; M],
    a: [[f64; M]; 2],
}

impl Derivatives {
    pub(crate) fn new() -> Self {
        Self {
            ders: [[0.0; M]; MAX_DERIVATIVE + 1],
            ndu: [[0.0; M]; M],
            a: [[0.0; M]; 2],
        }
    }

    pub(crate) fn compute(&mut self, span: usize, u: f64, p: usize, order: usize, knots: &[f64]) {
        let Self { ders, ndu, a } = self;
        let mut left = [0.0; M];
        let mut right = [0.0; M];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = u - knots[span + 1 - j];
            right[j] = knots[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                // lower triangle: knot differences; upper: basis functions
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        let order = order.min(MAX_DERIVATIVE);
        for row in ders.iter_mut().take(order + 1) {
            row[..=p].fill(0.0);
        }
        for j in 0..=p {
            ders[0][j] = ndu[j][p];
        }
        let order = order.min(p);
        for row in a.iter_mut() {
            row[..=p].fill(0.0);
        }
        for r in 0..=p {
            let (mut s1, mut s2) = (0, 1);
            a[0][0] = 1.0;
            for k in 1..=order {
                let mut d = 0.0;
                let rk = r as isize - k as isize;
                let pk = p - k;
                if rk >= 0 {
                    let rk = rk as usize;
                    a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
                    d = a[s2][0] * ndu[rk][pk];
                }
                let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
                let j2 = if r as isize - 1 <= pk as isize {
                    k - 1
                } else {
                    p - r
                };
                for j in j1..=j2 {
                    let c = (rk + j as isize) as usize;
                    a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][c];
                    d += a[s2][j] * ndu[c][pk];
                }
                if r <= pk {
                    a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                    d += a[s2][k] * ndu[r][pk];
                }
                ders[k][r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut factor = p as f64;
        for k in 1..=order {
            for v in &mut ders[k][..=p] {
                *v *= factor;
            }
            factor *= (p - k) as f64;
        }
    }
}
