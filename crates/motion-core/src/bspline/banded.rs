//! Banded linear solves with eight right-hand sides (one per coordinate of R^8),
//! `O(n p^2)` in time and `O(n p)` in memory.

use super::basis::{Degree, with_degree};
use crate::{MotionError, Point8};

/// Pivots smaller than this, relative to the row's scale, count as singular.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// A symmetric positive (semi-)definite matrix of bandwidth `p`, lower band stored
/// row by row: row `i` holds columns `i-p..=i` at offsets `i - j`.
#[derive(Debug, Clone)]
pub(crate) struct SymmetricBand {
    pub(crate) n: usize,
    pub(crate) p: usize,
    pub(crate) band: Vec<f64>,
}

impl SymmetricBand {
    pub(crate) fn zeros(n: usize, p: usize) -> Self {
        Self {
            n,
            p,
            band: vec![0.0; n * (p + 1)],
        }
    }

    /// Entry `(i, j)` for `j <= i <= j + p`.
    #[inline]
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.band[i * (self.p + 1) + i - j]
    }

    /// Adds to entry `(i, j)` for `j <= i <= j + p`.
    pub(crate) fn add(&mut self, i: usize, j: usize, value: f64) {
        self.band[i * (self.p + 1) + i - j] += value;
    }

    /// The block of rows and columns `range`.
    pub(crate) fn sub(&self, range: std::ops::Range<usize>) -> Self {
        let (p, s) = (self.p, range.start);
        let mut out = Self::zeros(range.len(), p);
        for i in range {
            for d in 0..=p.min(i - s) {
                out.band[(i - s) * (p + 1) + d] = self.band[i * (p + 1) + d];
            }
        }
        out
    }

    /// Solves `A x = b` in place by banded Cholesky factorisation. `offset` is added to
    /// row numbers in errors (the index of row 0 among all control points).
    pub(crate) fn solve_in_place(
        self,
        rhs: &mut [Point8],
        offset: usize,
    ) -> Result<(), MotionError> {
        self.cholesky(offset)?.solve_in_place(rhs);
        Ok(())
    }

    /// Adds `part`, whose row 0 is row `first_row` here, into this matrix.
    pub(crate) fn add_rows(&mut self, first_row: usize, part: &Self) {
        let w = self.p + 1;
        for (g, v) in self.band[first_row * w..(first_row + part.n) * w]
            .iter_mut()
            .zip(&part.band)
        {
            *g += v;
        }
    }

    /// `self + lambda * other`, both of one size and bandwidth.
    pub(crate) fn plus_scaled(&self, lambda: f64, other: &Self) -> Self {
        debug_assert!(self.n == other.n && self.p == other.p);
        Self {
            n: self.n,
            p: self.p,
            band: plus_scaled(&self.band, lambda, &other.band),
        }
    }

    /// `trace(self * other)` for symmetric band matrices of one size and bandwidth:
    /// `sum_ij a_ij b_ij`, each off-diagonal pair counted twice.
    pub(crate) fn trace_of_product(&self, other: &Self) -> f64 {
        let w = self.p + 1;
        self.band
            .chunks_exact(w)
            .zip(other.band.chunks_exact(w))
            .map(|(a, b)| {
                a[0] * b[0] + 2.0 * a[1..].iter().zip(&b[1..]).map(|(x, y)| x * y).sum::<f64>()
            })
            .sum()
    }

    /// The banded Cholesky factor `L` (`A = L L^T`), in `O(n p^2)`. `offset` is added to
    /// row numbers in errors (the index of row 0 among all control points).
    pub(crate) fn cholesky(self, offset: usize) -> Result<BandCholesky, MotionError> {
        with_degree!(self.p, d => self.cholesky_in(d, offset))
    }

    #[inline(always)]
    fn cholesky_in<D: Degree>(mut self, d: D, offset: usize) -> Result<BandCholesky, MotionError> {
        let (n, p) = (self.n, d.get());
        let w = p + 1;
        let l = &mut self.band;
        for j in 0..n {
            let diag = l[j * w];
            let mut s = diag;
            for k in j.saturating_sub(p)..j {
                let v = l[j * w + j - k];
                s -= v * v;
            }
            if !(s > PIVOT_TOLERANCE * diag) || !s.is_finite() {
                return Err(MotionError::Singular {
                    control_point: j + offset,
                });
            }
            let d = s.sqrt();
            l[j * w] = d;
            for i in j + 1..=(j + p).min(n - 1) {
                let mut s = l[i * w + i - j];
                for k in i.saturating_sub(p)..j {
                    s -= l[i * w + i - k] * l[j * w + j - k];
                }
                l[i * w + i - j] = s / d;
            }
        }
        Ok(BandCholesky(self))
    }
}

/// `a + lambda * b`, entry by entry: two band matrices' stores of one shape.
pub(crate) fn plus_scaled(a: &[f64], lambda: f64, b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(a, b)| a + lambda * b).collect()
}

/// The lower Cholesky factor `L` of a symmetric positive definite band matrix, stored
/// as [`SymmetricBand`] stores its lower band.
#[derive(Debug, Clone)]
pub(crate) struct BandCholesky(SymmetricBand);

impl BandCholesky {
    /// Solves `L L^T x = b` in place.
    pub(crate) fn solve_in_place(&self, rhs: &mut [Point8]) {
        with_degree!(self.0.p, d => self.solve_in(d, rhs))
    }

    #[inline(always)]
    fn solve_in<D: Degree>(&self, d: D, rhs: &mut [Point8]) {
        let (n, p, band) = (self.0.n, d.get(), &self.0.band);
        let (w, l) = (p + 1, band);
        // L y = b
        for i in 0..n {
            let mut y = rhs[i];
            for k in i.saturating_sub(p)..i {
                y -= rhs[k] * l[i * w + i - k];
            }
            rhs[i] = y / l[i * w];
        }
        // L^T x = y
        for i in (0..n).rev() {
            let mut x = rhs[i];
            for k in i + 1..=(i + p).min(n - 1) {
                x -= rhs[k] * l[k * w + k - i];
            }
            rhs[i] = x / l[i * w];
        }
    }

    /// The band `|i - j| <= p` of the inverse `S = A^-1`, in `O(n p^2)` without forming
    /// `S` (Hutchinson and de Hoog 1985; Takahashi et al. 1973). With `A = L L^T` and
    /// `l_kj = L_kj / L_jj`, `S` satisfies `L^T S = D^-1 L^-1` (`D = diag(L_jj^2)`), whose
    /// upper triangle reads, for `j >= i`:
    /// `S_ij = delta_ij / L_ii^2 - sum_(k=i+1)^(i+p) l_ki S_kj`.
    /// Rows go from last to first; every `S_kj` needed lies inside the band.
    pub(crate) fn inverse_band(&self) -> SymmetricBand {
        with_degree!(self.0.p, d => self.inverse_in(d))
    }

    #[inline(always)]
    fn inverse_in<D: Degree>(&self, d: D) -> SymmetricBand {
        let (n, p, band) = (self.0.n, d.get(), &self.0.band);
        let w = p + 1;
        let l = band;
        let mut s = SymmetricBand::zeros(n, p);
        // S_(a,b) for |a - b| <= p, read from the lower band
        let at = |a: usize, b: usize| if a >= b { a * w + a - b } else { b * w + b - a };
        let mut ratios = vec![0.0; w];
        for i in (0..n).rev() {
            let last = (i + p).min(n - 1);
            let d = l[i * w];
            for k in i + 1..=last {
                ratios[k - i] = l[k * w + k - i] / d;
            }
            for j in (i + 1..=last).rev() {
                let mut v = 0.0;
                for k in i + 1..=last {
                    v -= ratios[k - i] * s.band[at(k, j)];
                }
                s.band[j * w + j - i] = v;
            }
            let mut v = 1.0 / (d * d);
            for k in i + 1..=last {
                v -= ratios[k - i] * s.band[k * w + k - i];
            }
            s.band[i * w] = v;
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn rhs(n: usize) -> Vec<Point8> {
        (0..n)
            .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64).cos()))
            .collect()
    }

    #[test]
    fn band_cholesky_matches_dense_solve_and_detects_singularity() {
        let (n, p) = (8, 3);
        let mut band = SymmetricBand::zeros(n, p);
        let mut dense = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in i.saturating_sub(p)..=i {
                let v = if i == j {
                    5.0 + i as f64
                } else {
                    0.7 / (1 + i - j) as f64
                };
                band.add(i, j, v);
                dense[(i, j)] = v;
                dense[(j, i)] = v;
            }
        }
        let mut b = rhs(n);
        let dense_sol: Vec<Vec<f64>> = (0..8)
            .map(|c| {
                dense
                    .clone()
                    .cholesky()
                    .unwrap()
                    .solve(&nalgebra::DVector::from_fn(n, |i, _| b[i][c]))
                    .iter()
                    .copied()
                    .collect()
            })
            .collect();
        band.solve_in_place(&mut b, 0).unwrap();
        for i in 0..n {
            for c in 0..8 {
                assert!((b[i][c] - dense_sol[c][i]).abs() < 1e-12);
            }
        }
        let mut singular = SymmetricBand::zeros(3, 1);
        singular.add(0, 0, 1.0);
        singular.add(1, 0, 1.0);
        singular.add(1, 1, 1.0);
        singular.add(2, 2, 1.0);
        let err = singular.solve_in_place(&mut rhs(3), 4).unwrap_err();
        assert!(matches!(err, MotionError::Singular { control_point: 5 }));
    }

    #[test]
    fn inverse_band_matches_the_dense_inverse() {
        for (n, p) in [(1, 2), (5, 1), (12, 3), (20, 5), (9, 8)] {
            let mut band = SymmetricBand::zeros(n, p);
            let mut dense = DMatrix::zeros(n, n);
            for i in 0..n {
                for j in i.saturating_sub(p)..=i {
                    let v = if i == j {
                        3.0 + (i as f64).sin()
                    } else {
                        0.4 * ((i * 7 + j) as f64).cos()
                    };
                    band.add(i, j, v);
                    dense[(i, j)] = v;
                    dense[(j, i)] = v;
                }
            }
            let inverse = dense.clone().try_inverse().unwrap();
            let got = band.clone().cholesky(0).unwrap().inverse_band();
            for i in 0..n {
                for j in i.saturating_sub(p)..=i {
                    assert!(
                        (got.get(i, j) - inverse[(i, j)]).abs() < 1e-12,
                        "n = {n}, p = {p}, ({i}, {j})"
                    );
                }
            }
            // trace(S A) = n
            assert!((got.trace_of_product(&band) - n as f64).abs() < 1e-12);
            let twice = band.plus_scaled(1.0, &band);
            assert!((twice.get(n - 1, n - 1) - 2.0 * dense[(n - 1, n - 1)]).abs() < 1e-15);
        }
    }
}
