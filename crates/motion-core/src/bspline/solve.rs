//! Global interpolation and least-squares approximation in R^8 (The NURBS Book,
//! sections 9.2.1 and 9.4.1), on banded systems.

use rayon::prelude::*;

use super::KnotVector;
use super::banded::SymmetricBand;
use super::basis::{BasisValues, Degree, basis_in, with_degree};
use super::{BasisPieces, SpanFinder};
use crate::{MotionError, Point8};

/// How the ends of an approximation are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Ends {
    /// `P_0 = X_0` and `P_n = X_m`: the curve starts and ends on the first and last data
    /// point (NURBS Book A9.7).
    #[default]
    Pinned,
    /// All control points minimise the squared error, the ends included.
    Free,
}

/// Data points per parallel work item, at least.
const CHUNK: usize = 1 << 14;

/// Control points of the curve on `knots` that passes through `data(k)` at `params[k]`:
/// solves `N P = X`, `N_(k,i) = N_(i,p)(params[k])`, in `O(n p^2)`.
///
/// `params` must be increasing in `[0, 1]`, one per control point.
///
/// # Errors
/// [`MotionError::TooFewPoses`] when `params` does not hold one parameter per control
/// point, [`MotionError::InvalidParameters`] for the first one that decreases or lies
/// outside `[0, 1]`, [`MotionError::SchoenbergWhitney`] when a control point's basis
/// function is zero at every parameter left for it (the system would be singular),
/// [`MotionError::Singular`] when the collocation matrix is nevertheless singular in
/// floating point.
///
/// ```
/// use motion_core::{Point8, bspline::{KnotVector, interpolate}};
/// let params = [0.0, 0.3, 0.7, 1.0];
/// let data = |k: usize| Point8::repeat(params[k] * params[k]);
/// let knots = KnotVector::try_new(vec![0., 0., 0., 0.5, 1., 1., 1.], 2, 4).unwrap();
/// let points = interpolate(&params, data, &knots).unwrap();
/// // a parabola is reproduced exactly by a quadratic spline
/// let curve = motion_core::bspline::BSplineCurve::new(knots, points, None).unwrap();
/// assert!((curve.point(0.5)[0] - 0.25).abs() < 1e-14);
/// ```
pub fn interpolate<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
) -> Result<Vec<Point8>, MotionError>
where
    F: Fn(usize) -> Point8 + Sync,
{
    let count = knots.control_count();
    if params.len() != count {
        return Err(MotionError::TooFewPoses {
            found: params.len(),
            needed: count,
            why: "to interpolate: one per control point",
        });
    }
    check_params(params)?;
    schoenberg_whitney(params, knots, 0..count)?;
    with_degree!(knots.degree(), d => solve_collocation(d, params, &data, knots))
}

/// Solves `N P = X`, `N_(k,i) = N_(i,p)(params[k])`, in one pass over the data: rows
/// enter a ring of band rows a block at a time (their basis values computed together,
/// so the recurrence's divisions overlap), elimination follows `p` rows behind, and
/// only the upper factor is kept for back substitution. Gaussian elimination without
/// pivoting is stable here: collocation matrices are totally positive (de Boor and
/// Pinkus, 1977), and Schoenberg-Whitney (checked before) keeps each row within the
/// band `k-p..=k+p`. Single-threaded, it beat a parallel build of the whole band on
/// this project's machine: the band's page faults cost more than its rows.
fn solve_collocation<D: Degree, F>(
    d: D,
    params: &[f64],
    data: &F,
    knots: &KnotVector,
) -> Result<Vec<Point8>, MotionError>
where
    F: Fn(usize) -> Point8,
{
    const PIVOT_TOLERANCE: f64 = 1e-12;
    const BLOCK: usize = 256;
    const RING: usize = 2 * BLOCK;
    let p = d.get();
    let (w, up) = (2 * p + 1, p + 1);
    let n = params.len();
    let k = knots.as_slice();
    let last = knots.control_count() - 1;
    // row r in slot r % RING, column c at offset c - r + p
    let mut ring = vec![0.0; RING * w];
    // per row: the reciprocal pivot, then the p entries right of the diagonal
    let mut upper = vec![0.0; n * up];
    let mut x: Vec<Point8> = Vec::with_capacity(n);
    let mut basis: BasisValues = Default::default();
    let (mut span, mut inserted, mut pivot) = (p, 0, 0);
    while pivot < n {
        while inserted < n && inserted + BLOCK <= pivot + RING {
            let end = (inserted + BLOCK).min(n);
            for r in inserted..end {
                let u = params[r];
                while span < last && u >= k[span + 1] {
                    span += 1;
                }
                basis_in(span, u, d, k, &mut basis);
                let slot = &mut ring[(r % RING) * w..(r % RING + 1) * w];
                slot.fill(0.0);
                let offset = span - r;
                slot[offset..offset + up].copy_from_slice(&basis[..up]);
            }
            x.extend((inserted..end).map(data));
            inserted = end;
        }
        // pivots whose p rows below are in the ring
        let limit = if inserted == n { n } else { inserted - p };
        while pivot < limit {
            let at = (pivot % RING) * w;
            let value = ring[at + p];
            let scale = ring[at..at + w].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if value.abs() <= PIVOT_TOLERANCE * scale.max(f64::MIN_POSITIVE) || !value.is_finite() {
                return Err(MotionError::Singular {
                    control_point: pivot,
                });
            }
            let inverse = 1.0 / value;
            upper[pivot * up] = inverse;
            upper[pivot * up + 1..(pivot + 1) * up].copy_from_slice(&ring[at + p + 1..at + w]);
            let xr = x[pivot];
            for i in 1..=p.min(n - 1 - pivot) {
                let below = ((pivot + i) % RING) * w + p - i;
                let factor = ring[below] * inverse;
                if factor != 0.0 {
                    for j in 1..=p {
                        ring[below + j] -= factor * ring[at + p + j];
                    }
                    x[pivot + i] -= xr * factor;
                }
            }
            pivot += 1;
        }
    }
    for row in (0..n).rev() {
        let u = &upper[row * up..(row + 1) * up];
        let mut v = x[row];
        for j in 1..=p.min(n - 1 - row) {
            v -= x[row + j] * u[j];
        }
        x[row] = v * u[0];
    }
    Ok(x)
}

/// Control points of the curve on `knots` that fits `data(k)` at `params[k]` in the
/// least-squares sense, through the banded normal equations `(N^T N) P = N^T X`
/// (NURBS Book eq. 9.63-9.67), in `O(m p^2 + n p^2)`; no dense matrix is formed.
///
/// With [`Ends::Pinned`] the first and last control points are the first and last
/// data points and the rest minimise the error over the interior data. `params` must
/// be non-decreasing in `[0, 1]`, starting at 0 and ending at 1 when pinned.
///
/// # Errors
/// [`MotionError::TooFewPoses`] for fewer than 2 parameters,
/// [`MotionError::InvalidParameters`] for the first one that decreases or lies outside
/// `[0, 1]`, [`MotionError::SchoenbergWhitney`] when some free control point has no
/// parameter of its own inside its basis function's support (too few data for the
/// knots), [`MotionError::Singular`] when the normal equations are nevertheless not
/// positive definite in floating point.
///
/// ```
/// use motion_core::{Point8, bspline::{Ends, KnotVector, least_squares}};
/// let params: Vec<f64> = (0..=50).map(|k| k as f64 / 50.0).collect();
/// let data = |k: usize| Point8::repeat(1.0 + 2.0 * params[k]);
/// let knots = KnotVector::clamped_uniform(3, 5).unwrap();
/// let points = least_squares(&params, data, &knots, Ends::Free).unwrap();
/// // a line is reproduced: its control points lie on it, at the Greville abscissae
/// assert!((points[0][0] - 1.0).abs() < 1e-12 && (points[4][0] - 3.0).abs() < 1e-12);
/// ```
pub fn least_squares<F>(
    params: &[f64],
    data: F,
    knots: &KnotVector,
    ends: Ends,
) -> Result<Vec<Point8>, MotionError>
where
    F: Fn(usize) -> Point8 + Sync,
{
    let count = knots.control_count();
    let m = params.len();
    if m < 2 {
        return Err(MotionError::TooFewPoses {
            found: m,
            needed: 2,
            why: "to approximate",
        });
    }
    check_params(params)?;
    let n = count - 1;
    let free = match ends {
        Ends::Pinned => 1..n,
        Ends::Free => 0..count,
    };
    schoenberg_whitney(params, knots, free.clone())?;
    let (mut gram, mut rhs) = normal_equations(params, &data, knots);
    if ends == Ends::Pinned {
        let (first, last) = (data(0), data(m - 1));
        let p = knots.degree();
        for i in free.clone() {
            if i <= p {
                rhs[i] -= first * gram.get(i, 0);
            }
            if n - i <= p {
                rhs[i] -= last * gram.get(n, i);
            }
        }
        gram = gram.sub(free.clone());
        let mut interior = rhs[free.clone()].to_vec();
        if !interior.is_empty() {
            gram.solve_in_place(&mut interior, 1)?;
        }
        rhs[1..n].copy_from_slice(&interior);
        rhs[0] = first;
        rhs[n] = last;
    } else {
        gram.solve_in_place(&mut rhs, 0)?;
    }
    Ok(rhs)
}

/// `N^T N` and `N^T X`, accumulated over chunks of the data in parallel. Each chunk
/// touches only the rows its parameters reach, so memory stays `O(n p)` per worker.
pub(crate) fn normal_equations<F>(
    params: &[f64],
    data: &F,
    knots: &KnotVector,
) -> (SymmetricBand, Vec<Point8>)
where
    F: Fn(usize) -> Point8 + Sync,
{
    let count = knots.control_count();
    let p = knots.degree();
    let finder = SpanFinder::new(knots);
    // with many points per span, tabulated basis pieces beat the recurrence's divisions
    let table = (params.len() >= 4 * count).then(|| BasisPieces::new(knots));
    let chunk = CHUNK.max(params.len().div_ceil(4 * rayon::current_num_threads()));
    let parts: Vec<(usize, SymmetricBand, Vec<Point8>)> = params
        .par_chunks(chunk)
        .enumerate()
        .map(|(c, us)| with_degree!(p, d => accumulate(d, us, c * chunk, data, knots, &finder, table.as_ref())))
        .collect();
    let mut gram = SymmetricBand::zeros(count, p);
    let mut rhs = vec![Point8::zeros(); count];
    for (first_row, part, part_rhs) in parts {
        for (r, x) in part_rhs.iter().enumerate() {
            rhs[first_row + r] += x;
        }
        gram.add_rows(first_row, &part);
    }
    (gram, rhs)
}

/// One chunk's share of the normal equations: data `start..start + us.len()`.
#[inline(always)]
fn accumulate<D: Degree, F>(
    d: D,
    us: &[f64],
    start: usize,
    data: &F,
    knots: &KnotVector,
    finder: &SpanFinder,
    table: Option<&BasisPieces>,
) -> (usize, SymmetricBand, Vec<Point8>)
where
    F: Fn(usize) -> Point8 + Sync,
{
    let p = d.get();
    let w = p + 1;
    let k = knots.as_slice();
    let last = knots.control_count() - 1;
    let first_row = finder.span(us[0]) - p;
    let rows = finder.span(us[us.len() - 1]) + 1 - first_row;
    let mut gram = SymmetricBand::zeros(rows, p);
    let mut rhs = vec![Point8::zeros(); rows];
    let mut n: BasisValues = Default::default();
    let mut span = first_row + p;
    for (i, &u) in us.iter().enumerate() {
        while span < last && u >= k[span + 1] {
            span += 1;
        }
        match table {
            Some(table) => table.values(d, span, u, k, &mut n),
            None => basis_in(span, u, d, k, &mut n),
        }
        let x = data(start + i);
        let base = span - p - first_row;
        for a in 0..=p {
            rhs[base + a] += x * n[a];
            let row = &mut gram.band[(base + a) * w..(base + a) * w + a + 1];
            for b in 0..=a {
                // entry (base+a, base+b) sits at offset a-b of row base+a
                row[a - b] += n[a] * n[b];
            }
        }
    }
    (first_row, gram, rhs)
}

/// Parameters must be finite, in `[0, 1]` and non-decreasing.
/// Data parameters must be finite, non-decreasing and within `[0, 1]`.
pub(crate) fn check_params(params: &[f64]) -> Result<(), MotionError> {
    let mut previous = 0.0;
    for (index, &u) in params.iter().enumerate() {
        if !(previous..=1.0).contains(&u) {
            return Err(MotionError::InvalidParameters { index, value: u });
        }
        previous = u;
    }
    Ok(())
}

/// The Schoenberg-Whitney condition for the control points `points`: there must be
/// increasing parameters `t_i`, one per control point, with `N_i(t_i) != 0`. Greedy:
/// giving each control point the first usable parameter leaves the most for the rest.
fn schoenberg_whitney(
    params: &[f64],
    knots: &KnotVector,
    points: std::ops::Range<usize>,
) -> Result<(), MotionError> {
    let n = knots.control_count() - 1;
    let mut k = 0;
    let mut last = f64::NEG_INFINITY;
    for i in points {
        // `points` lie within 0..=n, the control points
        let Some((start, end)) = knots.support(i) else {
            break;
        };
        loop {
            let Some(&t) = params.get(k) else {
                return Err(MotionError::SchoenbergWhitney {
                    control_point: i,
                    start,
                    end,
                });
            };
            // N_0(0) = 1 and N_n(1) = 1 on clamped knots; elsewhere the support is open.
            let after_start = t > start || (i == 0 && t == 0.0);
            let before_end = t < end || (i == n && t == 1.0);
            if t <= last || !after_start {
                k += 1;
                continue;
            }
            if !before_end {
                return Err(MotionError::SchoenbergWhitney {
                    control_point: i,
                    start,
                    end,
                });
            }
            last = t;
            k += 1;
            break;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bspline::basis::basis_functions;

    fn spline_data(params: &[f64], knots: &KnotVector, points: &[Point8]) -> Vec<Point8> {
        let curve = super::super::BSplineCurve::new(knots.clone(), points.to_vec(), None).unwrap();
        params.iter().map(|&u| curve.point(u)).collect()
    }

    fn some_points(count: usize) -> Vec<Point8> {
        (0..count)
            .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.61).sin()))
            .collect()
    }

    #[test]
    fn interpolation_reproduces_a_spline() {
        let knots =
            KnotVector::try_new(vec![0., 0., 0., 0., 0.3, 0.55, 1., 1., 1., 1.], 3, 6).unwrap();
        let truth = some_points(6);
        let params = [0.0, 0.1, 0.35, 0.5, 0.8, 1.0];
        let data = spline_data(&params, &knots, &truth);
        let got = interpolate(&params, |k| data[k], &knots).unwrap();
        for (a, b) in got.iter().zip(&truth) {
            assert!((a - b).amax() < 1e-12);
        }
    }

    #[test]
    fn collocation_solve_matches_a_dense_solve() {
        for p in 1..=7 {
            let n = 40;
            let params: Vec<f64> = (0..n)
                .map(|k| (k as f64 / (n - 1) as f64).powf(1.5))
                .collect();
            let knots =
                crate::design::place_knots(&params, p, n, &crate::design::KnotPlacement::Average)
                    .unwrap();
            let data: Vec<Point8> = (0..n)
                .map(|k| Point8::from_fn(|r, _| ((k * 8 + r) as f64 * 0.3).cos()))
                .collect();
            let got = interpolate(&params, |k| data[k], &knots).unwrap();
            let mut dense = nalgebra::DMatrix::zeros(n, n);
            for (row, &u) in params.iter().enumerate() {
                let span = knots.find_span(u);
                let mut b: BasisValues = Default::default();
                basis_functions(span, u, p, knots.as_slice(), &mut b);
                for i in 0..=p {
                    dense[(row, span - p + i)] = b[i];
                }
            }
            let lu = dense.lu();
            for c in 0..8 {
                let sol = lu
                    .solve(&nalgebra::DVector::from_fn(n, |k, _| data[k][c]))
                    .unwrap();
                for k in 0..n {
                    assert!(
                        (sol[k] - got[k][c]).abs() < 1e-10,
                        "p = {p}, row {k}: {} vs {}",
                        sol[k],
                        got[k][c]
                    );
                }
            }
        }
    }

    #[test]
    fn interpolation_across_many_ring_blocks_hits_the_data() {
        for p in [1, 3, 6] {
            let n = 1337;
            let params: Vec<f64> = (0..n)
                .map(|k| ((k as f64 / (n - 1) as f64) * 1.3).sin() / 1.3f64.sin())
                .collect();
            let knots =
                crate::design::place_knots(&params, p, n, &crate::design::KnotPlacement::Average)
                    .unwrap();
            let data = |k: usize| Point8::from_fn(|r, _| (params[k] * (r + 1) as f64 * 9.0).sin());
            let points = interpolate(&params, data, &knots).unwrap();
            let curve = super::super::BSplineCurve::new(knots, points, None).unwrap();
            for k in (0..n).step_by(7) {
                assert!(
                    (curve.point(params[k]) - data(k)).amax() < 1e-10,
                    "p = {p}, k = {k}"
                );
            }
        }
    }

    #[test]
    fn least_squares_reproduces_a_spline_both_ways() {
        let knots = KnotVector::try_new(vec![0., 0., 0., 0.4, 0.7, 1., 1., 1.], 2, 5).unwrap();
        let truth = some_points(5);
        let params: Vec<f64> = (0..=40).map(|k| (k as f64 / 40.0).powf(1.3)).collect();
        let data = spline_data(&params, &knots, &truth);
        for ends in [Ends::Pinned, Ends::Free] {
            let got = least_squares(&params, |k| data[k], &knots, ends).unwrap();
            for (a, b) in got.iter().zip(&truth) {
                assert!((a - b).amax() < 1e-12, "{ends:?}");
            }
        }
    }

    #[test]
    fn least_squares_matches_dense_normal_equations() {
        let knots = KnotVector::clamped_uniform(3, 7).unwrap();
        let params: Vec<f64> = (0..=30).map(|k| k as f64 / 30.0).collect();
        let data: Vec<Point8> = params
            .iter()
            .map(|&u| Point8::from_fn(|r, _| (u * (r + 1) as f64 * 3.0).sin()))
            .collect();
        let got = least_squares(&params, |k| data[k], &knots, Ends::Free).unwrap();
        // dense reference with nalgebra
        let mut nmat = nalgebra::DMatrix::zeros(params.len(), 7);
        for (k, &u) in params.iter().enumerate() {
            let span = knots.find_span(u);
            let mut b: BasisValues = Default::default();
            basis_functions(span, u, 3, knots.as_slice(), &mut b);
            for i in 0..=3 {
                nmat[(k, span - 3 + i)] = b[i];
            }
        }
        let ntn = nmat.transpose() * &nmat;
        for c in 0..8 {
            let x = nalgebra::DVector::from_fn(params.len(), |k, _| data[k][c]);
            let sol = ntn
                .clone()
                .cholesky()
                .unwrap()
                .solve(&(nmat.transpose() * x));
            for i in 0..7 {
                assert!((sol[i] - got[i][c]).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn schoenberg_whitney_names_the_starved_control_point() {
        // uniform knots for 6 control points, but all data in [0, 0.3]
        let knots = KnotVector::clamped_uniform(2, 6).unwrap();
        let params = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 1.0];
        let err = least_squares(&params, |_| Point8::zeros(), &knots, Ends::Free).unwrap_err();
        assert!(
            matches!(
                err,
                MotionError::SchoenbergWhitney {
                    control_point: 4,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn parameters_are_checked() {
        let knots = KnotVector::clamped_uniform(1, 3).unwrap();
        let err = interpolate(&[0.0, 0.6, 0.5], |_| Point8::zeros(), &knots).unwrap_err();
        assert!(matches!(
            err,
            MotionError::InvalidParameters { index: 2, .. }
        ));
        let err = interpolate(&[0.0, f64::NAN, 1.0], |_| Point8::zeros(), &knots).unwrap_err();
        assert!(matches!(
            err,
            MotionError::InvalidParameters { index: 1, .. }
        ));
    }

    #[test]
    fn parallel_accumulation_matches_serial_on_many_points() {
        let m = 3 * CHUNK + 17;
        let params: Vec<f64> = (0..m).map(|k| k as f64 / (m - 1) as f64).collect();
        let data = |k: usize| Point8::from_fn(|r, _| (params[k] * (r + 2) as f64).cos());
        let knots = KnotVector::clamped_uniform(3, 40).unwrap();
        let (gram, rhs) = normal_equations(&params, &data, &knots);
        let (mut g2, mut r2) = (SymmetricBand::zeros(40, 3), vec![Point8::zeros(); 40]);
        let mut b: BasisValues = Default::default();
        for (k, &u) in params.iter().enumerate() {
            let span = knots.find_span(u);
            basis_functions(span, u, 3, knots.as_slice(), &mut b);
            for i in 0..=3 {
                r2[span - 3 + i] += data(k) * b[i];
                for j in 0..=i {
                    g2.add(span - 3 + i, span - 3 + j, b[i] * b[j]);
                }
            }
        }
        for (a, b) in gram.band.iter().zip(&g2.band) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0));
        }
        for (a, b) in rhs.iter().zip(&r2) {
            assert!((a - b).amax() < 1e-9);
        }
    }
}
