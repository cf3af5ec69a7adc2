//! The piecewise polynomial form of a B-spline curve: on each non-empty knot span
//! `[u_s, u_(s+1))`, `C(u) = sum_k c_(s,k) (u - u_s)^k`, so a point costs `p` fused
//! multiply-adds per coordinate (Horner) instead of the `O(p^2)` basis recurrence and
//! its chain of divisions. The coefficients come once per span from the derivatives
//! at its start (A2.3): `c_(s,k) = C^(k)(u_s) / k!`.

use super::KnotVector;
use super::basis::{BasisValues, Degree, Derivatives, MAX_DERIVATIVE};
use crate::Point8;

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Pieces {
    p: usize,
    /// `p + 1` coefficients per span `s = p..=n`, span-major.
    coefficients: Vec<Point8>,
}

/// Calls `f(s, b)` for every non-empty span `s`, with `b[k][i]` the Taylor coefficient
/// `N^(k)_(s-p+i)(u_s) / k!` of its basis functions at the span start.
fn for_each_span(knots: &KnotVector, mut f: impl FnMut(usize, &[BasisValues; MAX_DERIVATIVE + 1])) {
    let p = knots.degree();
    let k = knots.as_slice();
    let mut scratch = Derivatives::new();
    for s in p..knots.control_count() {
        if k[s] == k[s + 1] {
            continue; // empty span: never evaluated
        }
        scratch.compute(s, k[s], p, p, k);
        let mut factorial = 1.0;
        for order in 1..=p {
            factorial *= order as f64;
            for v in &mut scratch.ders[order][..=p] {
                *v /= factorial;
            }
        }
        f(s, &scratch.ders);
    }
}

impl Pieces {
    /// The pieces of the polynomial curve with control points `points` on `knots`.
    pub(crate) fn new(knots: &KnotVector, points: &[Point8]) -> Self {
        let p = knots.degree();
        let spans = knots.control_count() - p;
        let mut coefficients = vec![Point8::zeros(); spans * (p + 1)];
        for_each_span(knots, |s, b| {
            for order in 0..=p {
                let mut c = Point8::zeros();
                for i in 0..=p {
                    c += points[s - p + i] * b[order][i];
                }
                coefficients[(s - p) * (p + 1) + order] = c;
            }
        });
        Self { p, coefficients }
    }

    /// `C(u)` on span `span`, which must be the span of `u`.
    #[inline(always)]
    pub(crate) fn point<D: Degree>(&self, d: D, span: usize, u: f64, knots: &[f64]) -> Point8 {
        let p = d.get();
        let c = &self.coefficients[(span - p) * (p + 1)..(span - p + 1) * (p + 1)];
        let t = u - knots[span];
        let mut h = c[p];
        for k in (0..p).rev() {
            h = h * t + c[k];
        }
        h
    }

    /// `C(u)` and `C'(u)` on span `span`.
    #[inline]
    pub(crate) fn point_and_derivative<D: Degree>(
        &self,
        d: D,
        span: usize,
        u: f64,
        knots: &[f64],
    ) -> (Point8, Point8) {
        let p = d.get();
        debug_assert_eq!(p, self.p);
        let c = &self.coefficients[(span - p) * (p + 1)..(span - p + 1) * (p + 1)];
        let t = u - knots[span];
        let (mut h, mut h1) = (c[p], Point8::zeros());
        for k in (0..p).rev() {
            h1 = h1 * t + h;
            h = h * t + c[k];
        }
        (h, h1)
    }

    /// `C(u)`, `C'(u)` and `C''(u)` on span `span`, by Horner's scheme carried to the
    /// second derivative (`q2` accumulates `C''/2`).
    #[inline]
    pub(crate) fn point_and_two_derivatives<D: Degree>(
        &self,
        d: D,
        span: usize,
        u: f64,
        knots: &[f64],
    ) -> [Point8; 3] {
        let p = d.get();
        debug_assert_eq!(p, self.p);
        let c = &self.coefficients[(span - p) * (p + 1)..(span - p + 1) * (p + 1)];
        let t = u - knots[span];
        let (mut h, mut h1, mut q2) = (c[p], Point8::zeros(), Point8::zeros());
        for k in (0..p).rev() {
            q2 = q2 * t + h1;
            h1 = h1 * t + h;
            h = h * t + c[k];
        }
        [h, h1, q2 * 2.0]
    }
}

/// The basis functions themselves as polynomial pieces: on span `s`,
/// `N_(s-p+i)(u) = sum_k b_(s,k,i) (u - u_s)^k`. For fits with many data points per span
/// this evaluates all `p + 1` values with `p (p + 1)` independent multiply-adds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BasisPieces {
    p: usize,
    /// `(p + 1)^2` coefficients per span, `[k][i]` within a span.
    coefficients: Vec<f64>,
}

impl BasisPieces {
    pub(crate) fn new(knots: &KnotVector) -> Self {
        let p = knots.degree();
        let w = p + 1;
        let mut coefficients = vec![0.0; (knots.control_count() - p) * w * w];
        for_each_span(knots, |s, b| {
            for order in 0..=p {
                coefficients[(s - p) * w * w + order * w..(s - p) * w * w + order * w + w]
                    .copy_from_slice(&b[order][..w]);
            }
        });
        Self { p, coefficients }
    }

    /// The `p + 1` non-zero basis functions at `u` on span `span`, into `out[0..=p]`.
    #[inline(always)]
    pub(crate) fn values<D: Degree>(
        &self,
        d: D,
        span: usize,
        u: f64,
        knots: &[f64],
        out: &mut BasisValues,
    ) {
        let p = d.get();
        let w = p + 1;
        let c = &self.coefficients[(span - p) * w * w..(span - p + 1) * w * w];
        let t = u - knots[span];
        out[..w].copy_from_slice(&c[p * w..p * w + w]);
        for order in (0..p).rev() {
            for i in 0..w {
                out[i] = out[i] * t + c[order * w + i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::basis::Dynamic;
    use super::*;
    use crate::bspline::BSplineCurve;

    #[test]
    fn basis_pieces_agree_with_the_recurrence() {
        let knots = KnotVector::try_new(vec![0., 0., 0., 0., 0.2, 0.2, 0.55, 1., 1., 1., 1.], 3, 7)
            .unwrap();
        let table = BasisPieces::new(&knots);
        for z in 0..=300 {
            let u = z as f64 / 300.0;
            let span = knots.find_span(u);
            let (mut a, mut b): (BasisValues, BasisValues) = Default::default();
            table.values(Dynamic(3), span, u, knots.as_slice(), &mut a);
            crate::bspline::basis::basis_functions(span, u, 3, knots.as_slice(), &mut b);
            for i in 0..4 {
                assert!(
                    (a[i] - b[i]).abs() < 1e-14,
                    "u = {u}, i = {i}: {} vs {}",
                    a[i],
                    b[i]
                );
            }
        }
        assert_eq!(table.p, 3);
    }

    #[test]
    fn pieces_agree_with_de_boor_and_its_derivative() {
        let knots = KnotVector::try_new(vec![0., 0., 0., 0., 0.2, 0.2, 0.55, 1., 1., 1., 1.], 3, 7)
            .unwrap();
        let points: Vec<Point8> = (0..7)
            .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.77).sin()))
            .collect();
        let curve = BSplineCurve::new(knots.clone(), points.clone(), None).unwrap();
        let pieces = Pieces::new(&knots, &points);
        for z in 0..=200 {
            let u = z as f64 / 200.0;
            let span = knots.find_span(u);
            let (h, h1) = pieces.point_and_derivative(Dynamic(3), span, u, knots.as_slice());
            assert!((h - curve.point(u)).amax() < 1e-14, "u = {u}");
            assert_eq!(h, pieces.point(Dynamic(3), span, u, knots.as_slice()));
            assert!((h1 - curve.derivative(u)).amax() < 1e-12, "u = {u}");
            let [g, g1, g2] =
                pieces.point_and_two_derivatives(Dynamic(3), span, u, knots.as_slice());
            assert!(
                (g - h).amax() < 1e-15 && (g1 - h1).amax() < 1e-13,
                "u = {u}"
            );
            // the second derivative against the basis derivatives (A2.3)
            let d = crate::bspline::basis::basis_derivatives(span, u, 3, 2, knots.as_slice());
            let mut expected = Point8::zeros();
            for i in 0..=3 {
                expected += points[span - 3 + i] * d[2][i];
            }
            assert!((g2 - expected).amax() < 1e-10, "u = {u}");
        }
    }
}
