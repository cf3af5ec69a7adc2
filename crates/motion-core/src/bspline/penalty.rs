//! The roughness penalty of smoothing (docs/math.md §11): the band matrix
//! `G_ij = integral_0^1 N_i''(u) N_j''(u) du`, exact by Gauss-Legendre quadrature.

use rayon::prelude::*;

use super::KnotVector;
use super::banded::SymmetricBand;
use super::basis::{BasisValues, Degree, Dynamic, MAX_DEGREE, basis_in, with_degree};

/// Spans per parallel work item, at least.
const CHUNK: usize = 1 << 13;

/// Gauss-Legendre nodes and weights on `[-1, 1]` for `q >= 1` nodes, exact for
/// polynomials of degree `2q - 1`: Newton's method on the Legendre polynomial `P_q`
/// (three-term recurrence) from Chebyshev-like starting points.
pub(crate) fn gauss_legendre(q: usize) -> Vec<(f64, f64)> {
    // P_q(x) and P_q'(x)
    let legendre = |x: f64| {
        let (mut p0, mut p1) = (1.0, x);
        for k in 2..=q {
            let k = k as f64;
            let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
            p0 = p1;
            p1 = p2;
        }
        (p1, q as f64 * (x * p1 - p0) / (x * x - 1.0))
    };
    (0..q)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (q as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (value, slope) = legendre(x);
                let step = value / slope;
                x -= step;
                if step.abs() <= 1e-16 {
                    break;
                }
            }
            let (_, slope) = legendre(x);
            (x, 2.0 / ((1.0 - x * x) * slope * slope))
        })
        .collect()
}

/// `G_ij = integral_0^1 N_i'' N_j'' du` over all control points, bandwidth `p`
/// (`p >= 2`). On each non-empty span `N_i''` is a polynomial of degree `p - 2`, so the
/// products have degree `2p - 4` and `p - 1` Gauss-Legendre nodes per span (exact to
/// degree `2p - 3`) give the integral exactly. Spans in parallel chunks.
pub(crate) fn roughness(knots: &KnotVector) -> SymmetricBand {
    let p = knots.degree();
    let count = knots.control_count();
    let nodes = gauss_legendre(p.saturating_sub(1).max(1));
    let spans: Vec<usize> = (p..count).collect();
    let chunk = CHUNK.max(spans.len().div_ceil(4 * rayon::current_num_threads()));
    let parts: Vec<(usize, SymmetricBand)> = spans
        .par_chunks(chunk)
        .map(|spans| with_degree!(p, d => span_share(d, knots, spans, &nodes)))
        .collect();
    let mut g = SymmetricBand::zeros(count, p);
    for (first_row, part) in parts {
        g.add_rows(first_row, &part);
    }
    g
}

/// `1 / (b - a)`, or 0 for an empty interval: the convention `0 / 0 = 0` of the
/// derivative formula, whose zero denominators only meet zero basis functions.
#[inline(always)]
fn reciprocal(a: f64, b: f64) -> f64 {
    if b > a { 1.0 / (b - a) } else { 0.0 }
}

/// The share of spans `spans` (consecutive) in `G`: rows `spans[0] - p..`.
///
/// On span `s` the second derivatives `N_(s-p..=s, p)''` are a fixed linear map `C`
/// (`(p + 1) x (p - 1)`, from the knots alone) of the degree `p - 2` basis values
/// `N_(s-p+2..=s, p-2)`: the derivative formula (NURBS Book eq. 2.9),
/// `N_(i,k)' = k (N_(i,k-1) / (u_(i+k) - u_i) - N_(i+1,k-1) / (u_(i+k+1) - u_(i+1)))`,
/// applied for `k = p - 1` and `k = p`. `C` comes once per span, then each node costs
/// one degree `p - 2` recurrence and `(p + 1)(p - 1)` multiply-adds.
#[inline(always)]
fn span_share<D: Degree>(
    d: D,
    knots: &KnotVector,
    spans: &[usize],
    nodes: &[(f64, f64)],
) -> (usize, SymmetricBand) {
    let p = d.get();
    let q = p - 2;
    let w = p + 1;
    let k = knots.as_slice();
    let first_row = spans[0] - p;
    let mut g = SymmetricBand::zeros(spans.len() + p, p);
    // c[j][r]: the weight of N_(s-q+r, q) in N_(s-p+j, p)''
    let mut c = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    let mut first = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    let (mut low, mut second): (BasisValues, BasisValues) = Default::default();
    for &s in spans {
        let h = k[s + 1] - k[s];
        if h <= 0.0 {
            continue; // empty span: no integral
        }
        // first[j][r]: the weight of N_(s-q+r, q) in N_(s-p+1+j, p-1)'
        for (j, row) in first.iter_mut().enumerate().take(p) {
            let i = s - p + 1 + j;
            let (a, b) = (
                reciprocal(k[i], k[i + p - 1]),
                reciprocal(k[i + 1], k[i + p]),
            );
            row[..=q].fill(0.0);
            if j >= 1 {
                row[j - 1] += (p - 1) as f64 * a;
            }
            if j <= q {
                row[j] -= (p - 1) as f64 * b;
            }
        }
        for (j, row) in c.iter_mut().enumerate().take(w) {
            let i = s - p + j;
            let (a, b) = (
                reciprocal(k[i], k[i + p]),
                reciprocal(k[i + 1], k[i + p + 1]),
            );
            for r in 0..=q {
                let left = if j >= 1 { first[j - 1][r] } else { 0.0 };
                let right = if j < p { first[j][r] } else { 0.0 };
                row[r] = p as f64 * (left * a - right * b);
            }
        }
        let base = s - p - first_row;
        for &(x, weight) in nodes {
            let u = k[s] + 0.5 * h * (1.0 + x);
            basis_in(s, u, Dynamic(q), k, &mut low);
            for (v, row) in second.iter_mut().zip(&c).take(w) {
                *v = row[..=q].iter().zip(&low).map(|(c, n)| c * n).sum();
            }
            let scale = 0.5 * h * weight;
            for a in 0..=p {
                let row = &mut g.band[(base + a) * w..(base + a) * w + a + 1];
                for b in 0..=a {
                    row[a - b] += scale * second[a] * second[b];
                }
            }
        }
    }
    (first_row, g)
}

/// `G` by composite Simpson on each span with second derivatives from A2.3 at
/// every node: an independent quadrature, exact for `p <= 3` and close above.
#[cfg(test)]
pub(crate) fn simpson_roughness(knots: &KnotVector) -> nalgebra::DMatrix<f64> {
    let p = knots.degree();
    let count = knots.control_count();
    let k = knots.as_slice();
    let mut g = nalgebra::DMatrix::zeros(count, count);
    let steps = 1000;
    for s in p..count {
        let (a, b) = (k[s], k[s + 1]);
        if b <= a {
            continue;
        }
        let h = (b - a) / steps as f64;
        for z in 0..=steps {
            let u = a + z as f64 * h;
            let weight = h / 3.0
                * if z == 0 || z == steps {
                    1.0
                } else if z % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
            let d = crate::bspline::basis::basis_derivatives(s, u, p, 2, k);
            for i in 0..=p {
                for j in 0..=p {
                    g[(s - p + i, s - p + j)] += weight * d[2][i] * d[2][j];
                }
            }
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_its_degree_exactly() {
        for q in 1..=14 {
            let rule = gauss_legendre(q);
            for degree in 0..2 * q {
                let got: f64 = rule.iter().map(|&(x, w)| w * x.powi(degree as i32)).sum();
                let exact = if degree % 2 == 1 {
                    0.0
                } else {
                    2.0 / (degree + 1) as f64
                };
                assert!(
                    (got - exact).abs() < 1e-13,
                    "q = {q}, x^{degree}: {got} vs {exact}"
                );
            }
        }
        // and not beyond: x^(2q) is not exact
        let rule = gauss_legendre(2);
        let got: f64 = rule.iter().map(|&(x, w)| w * x.powi(4)).sum();
        assert!((got - 0.4).abs() > 1e-3);
    }

    #[test]
    fn roughness_matches_an_independent_quadrature() {
        let cases = [
            KnotVector::clamped_uniform(2, 9).unwrap(),
            KnotVector::clamped_uniform(3, 12).unwrap(),
            KnotVector::try_new(
                vec![0., 0., 0., 0., 0.1, 0.1, 0.35, 0.6, 0.9, 1., 1., 1., 1.],
                3,
                9,
            )
            .unwrap(),
            KnotVector::try_new(
                vec![
                    0., 0., 0., 0., 0., 0., 0.2, 0.45, 0.5, 1., 1., 1., 1., 1., 1.,
                ],
                5,
                9,
            )
            .unwrap(),
        ];
        for knots in cases {
            let p = knots.degree();
            let band = roughness(&knots);
            let dense = simpson_roughness(&knots);
            let scale = dense.amax();
            for i in 0..knots.control_count() {
                for j in 0..knots.control_count() {
                    let got = if i.abs_diff(j) > p {
                        0.0
                    } else {
                        band.get(i.max(j), i.min(j))
                    };
                    assert!(
                        (got - dense[(i, j)]).abs() <= 1e-9 * scale,
                        "p = {p}, ({i}, {j}): {got} vs {}",
                        dense[(i, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn roughness_of_a_parabola_is_its_exact_integral() {
        // control points c_i at the Greville abscissae of u^2 give C(u) = u^2, C'' = 2:
        // integral |C''|^2 = 4, whatever the knots
        let knots =
            KnotVector::try_new(vec![0., 0., 0., 0., 0.3, 0.4, 0.8, 1., 1., 1., 1.], 3, 7).unwrap();
        let g = roughness(&knots);
        let k = knots.as_slice();
        // u^2 in the basis: c_i = sum_(a<b) u_(i+a) u_(i+b) / C(p, 2) (blossom)
        let c: Vec<f64> = (0..7)
            .map(|i| (k[i + 1] * k[i + 2] + k[i + 1] * k[i + 3] + k[i + 2] * k[i + 3]) / 3.0)
            .collect();
        let mut energy = 0.0;
        for i in 0..7usize {
            for j in i.saturating_sub(3)..=i {
                let v = g.get(i, j) * c[i] * c[j];
                energy += if i == j { v } else { 2.0 * v };
            }
        }
        assert!((energy - 4.0).abs() < 1e-12, "{energy}");
    }
}
