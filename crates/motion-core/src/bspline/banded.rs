//! Banded linear solves with eight right-hand sides (one per coordinate of R^8),
//! `O(n p^2)` in time and `O(n p)` in memory.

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
    #[cfg(test)]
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
        mut self,
        rhs: &mut [Point8],
        offset: usize,
    ) -> Result<(), MotionError> {
        let (n, p) = (self.n, self.p);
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
        Ok(())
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
}
