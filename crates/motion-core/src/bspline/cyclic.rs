//! Cyclic banded linear systems with eight right-hand sides: the systems of closed
//! (periodic) fits, whose band wraps around into the corners (docs/math.md §16). An
//! anti-periodic loop's corner entries carry the loop sign `-1`: they are entries like
//! any other here.
//!
//! The last `r` unknowns are split off as a border: the rest is an ordinary banded
//! system, eliminated in `O(n (lo + hi) (r + 8))`, and the `r x r` Schur complement is
//! solved densely with partial pivoting. Systems too small for a border are solved
//! densely outright.

use nalgebra::DMatrix;

use crate::{MotionError, Point8};

/// Pivots smaller than this, relative to the largest entry, count as singular.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// A square `n x n` matrix whose non-zeros lie on a cyclic band: entry `(i, j)` with
/// `(j - i) mod n` in `-lo..=hi`. Row `i` is stored at `i * (lo + hi + 1)`, entry
/// `(i, (i + d) mod n)` at offset `d + lo`.
#[derive(Debug, Clone)]
pub(crate) struct CyclicBand {
    n: usize,
    lo: usize,
    hi: usize,
    band: Vec<f64>,
}

impl CyclicBand {
    /// The zero matrix; `lo + hi < n` keeps every offset unambiguous.
    pub(crate) fn zeros(n: usize, lo: usize, hi: usize) -> Self {
        debug_assert!(lo + hi < n);
        Self {
            n,
            lo,
            hi,
            band: vec![0.0; n * (lo + hi + 1)],
        }
    }

    fn width(&self) -> usize {
        self.lo + self.hi + 1
    }

    /// The band offset of `(i, j)`, `None` off the band.
    #[inline]
    fn offset(&self, i: usize, j: usize) -> Option<usize> {
        let d = (j + self.n - i) % self.n;
        if d <= self.hi {
            Some(d + self.lo)
        } else if self.n - d <= self.lo {
            Some(self.lo - (self.n - d))
        } else {
            None
        }
    }

    /// Adds `value` to entry `(i, j)`, which must lie on the band.
    #[inline]
    pub(crate) fn add(&mut self, i: usize, j: usize, value: f64) {
        let w = self.width();
        let d = self
            .offset(i, j)
            .unwrap_or_else(|| unreachable!("({i}, {j}) lies off the cyclic band"));
        self.band[i * w + d] += value;
    }

    /// Entry `(i, j)`, zero off the band.
    #[inline]
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.offset(i, j)
            .map_or(0.0, |d| self.band[i * self.width() + d])
    }

    /// Solves `A x = b` in place. Elimination in the banded block does not pivot: the
    /// systems here are symmetric positive definite (normal equations) or contiguous
    /// blocks of B-spline collocation matrices, which are totally positive (de Boor and
    /// Pinkus, 1977); the dense Schur complement pivots. An anti-periodic loop's signed
    /// entries (where the band wraps) are checked against a dense LU in the tests.
    ///
    /// # Errors
    /// [`MotionError::Singular`] naming the unknown where elimination broke down.
    pub(crate) fn solve_in_place(&self, rhs: &mut [Point8]) -> Result<(), MotionError> {
        let (n, lo, hi) = (self.n, self.lo, self.hi);
        let r = lo.max(hi);
        // the banded block must hold more than its bandwidth, and pay for the border
        if n <= r + 2 * (lo + hi + 1) {
            return self.solve_dense(rhs);
        }
        let m = n - r;
        let mut block = Band::new(m, lo, hi);
        for i in 0..m {
            for j in i.saturating_sub(lo)..(i + hi + 1).min(m) {
                block.set(i, j, self.get(i, j));
            }
        }
        block.factor()?;
        // Y = A11^-1 A12 (r columns), Z = A11^-1 b1
        let mut y: Vec<Vec<f64>> = (0..r)
            .map(|c| (0..m).map(|i| self.get(i, m + c)).collect())
            .collect();
        for column in &mut y {
            block.solve(column);
        }
        let mut z = rhs[..m].to_vec();
        block.solve(&mut z);
        // S = A22 - A21 Y, t = b2 - A21 Z: A21's rows reach only the band's columns
        let mut s = DMatrix::<f64>::zeros(r, r);
        let mut t = DMatrix::<f64>::zeros(r, 8);
        for a in 0..r {
            let i = m + a;
            for b in 0..r {
                s[(a, b)] = self.get(i, m + b);
            }
            let mut ti = rhs[i];
            for j in self.row_columns(i).filter(|&j| j < m) {
                let v = self.get(i, j);
                for b in 0..r {
                    s[(a, b)] -= v * y[b][j];
                }
                ti -= z[j] * v;
            }
            for c in 0..8 {
                t[(a, c)] = ti[c];
            }
        }
        let x2 = solve_dense_matrix(s, t, m, self.scale())?;
        let x2: Vec<Point8> = (0..r).map(|b| row(&x2, b)).collect();
        for (j, zj) in z.iter_mut().enumerate() {
            for (xb, column) in x2.iter().zip(&y) {
                *zj -= xb * column[j];
            }
        }
        rhs[..m].copy_from_slice(&z);
        rhs[m..].copy_from_slice(&x2);
        Ok(())
    }

    /// The largest entry's magnitude.
    fn scale(&self) -> f64 {
        self.band.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// The columns on row `i`'s band.
    fn row_columns(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.width()).map(move |d| (i + self.n + d - self.lo) % self.n)
    }

    /// The whole matrix, densely: for systems too small for a border, and as the
    /// tests' reference.
    pub(crate) fn to_dense(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }

    fn solve_dense(&self, rhs: &mut [Point8]) -> Result<(), MotionError> {
        let b = DMatrix::from_fn(self.n, 8, |i, c| rhs[i][c]);
        let x = solve_dense_matrix(self.to_dense(), b, 0, self.scale())?;
        for (i, v) in rhs.iter_mut().enumerate() {
            *v = row(&x, i);
        }
        Ok(())
    }
}

fn row(m: &DMatrix<f64>, i: usize) -> Point8 {
    Point8::from_fn(|c, _| m[(i, c)])
}

/// `A x = b` by LU with partial pivoting; `offset` is the index of `A`'s first unknown
/// among all, for the error; pivots are small relative to `scale`, the whole system's
/// largest entry.
fn solve_dense_matrix(
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    offset: usize,
    scale: f64,
) -> Result<DMatrix<f64>, MotionError> {
    let scale = scale.max(f64::MIN_POSITIVE);
    let lu = a.lu();
    let u = lu.u();
    if let Some(k) = (0..u.nrows()).find(|&k| !(u[(k, k)].abs() > PIVOT_TOLERANCE * scale)) {
        return Err(MotionError::Singular {
            control_point: offset + k,
        });
    }
    lu.solve(&b).ok_or(MotionError::Singular {
        control_point: offset,
    })
}

/// An ordinary banded matrix (`lo` below, `hi` above the diagonal), factored in place
/// as `L U` without pivoting.
struct Band {
    n: usize,
    lo: usize,
    hi: usize,
    /// row `i`, column `j` at `i * w + j - i + lo`
    band: Vec<f64>,
}

impl Band {
    fn new(n: usize, lo: usize, hi: usize) -> Self {
        Self {
            n,
            lo,
            hi,
            band: vec![0.0; n * (lo + hi + 1)],
        }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> usize {
        i * (self.lo + self.hi + 1) + j + self.lo - i
    }

    fn set(&mut self, i: usize, j: usize, value: f64) {
        let k = self.at(i, j);
        self.band[k] = value;
    }

    fn factor(&mut self) -> Result<(), MotionError> {
        let (n, lo, hi) = (self.n, self.lo, self.hi);
        let scale = self.band.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..n {
            let pivot = self.band[self.at(k, k)];
            if !(pivot.abs() > PIVOT_TOLERANCE * scale) {
                return Err(MotionError::Singular { control_point: k });
            }
            for i in k + 1..(k + lo + 1).min(n) {
                let ik = self.at(i, k);
                let factor = self.band[ik] / pivot;
                self.band[ik] = factor;
                if factor != 0.0 {
                    for j in k + 1..(k + hi + 1).min(n) {
                        let (ij, kj) = (self.at(i, j), self.at(k, j));
                        self.band[ij] -= factor * self.band[kj];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `L U x = b` in place, after [`factor`](Self::factor).
    fn solve<T>(&self, x: &mut [T])
    where
        T: Copy + std::ops::SubAssign + std::ops::Mul<f64, Output = T> + std::ops::DivAssign<f64>,
    {
        let (n, lo, hi) = (self.n, self.lo, self.hi);
        for i in 0..n {
            for j in i.saturating_sub(lo)..i {
                let v = x[j] * self.band[self.at(i, j)];
                x[i] -= v;
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..(i + hi + 1).min(n) {
                let v = x[j] * self.band[self.at(i, j)];
                x[i] -= v;
            }
            x[i] /= self.band[self.at(i, i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cyclic band with a dominant diagonal and random off-diagonal entries,
    /// corners included.
    fn random(n: usize, lo: usize, hi: usize, seed: u64) -> CyclicBand {
        let mut a = CyclicBand::zeros(n, lo, hi);
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for i in 0..n {
            for d in 0..=lo + hi {
                let j = (i + n + d - lo) % n;
                let v = if i == j { 3.0 + next() } else { next() };
                a.add(i, j, v);
            }
        }
        a
    }

    #[test]
    fn agrees_with_dense_lu_with_and_without_a_border() {
        for (n, lo, hi) in [
            (5, 1, 1),
            (12, 1, 2),
            (40, 2, 2),
            (41, 3, 1),
            (200, 3, 3),
            (97, 0, 3),
        ] {
            let a = random(n, lo, hi, n as u64);
            let b: Vec<Point8> = (0..n)
                .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.7).sin()))
                .collect();
            let mut x = b.clone();
            a.solve_in_place(&mut x).unwrap();
            let dense = a.to_dense().lu();
            for c in 0..8 {
                let column = nalgebra::DVector::from_fn(n, |i, _| b[i][c]);
                let want = dense.solve(&column).unwrap();
                for i in 0..n {
                    assert!(
                        (x[i][c] - want[i]).abs() < 1e-12,
                        "n {n} lo {lo} hi {hi}: x[{i}][{c}] {} vs {}",
                        x[i][c],
                        want[i]
                    );
                }
            }
        }
    }

    #[test]
    fn a_singular_system_is_refused() {
        // every row sums to zero: the constants are in the null space
        let n = 30;
        let mut a = CyclicBand::zeros(n, 1, 1);
        for i in 0..n {
            a.add(i, (i + n - 1) % n, -1.0);
            a.add(i, i, 2.0);
            a.add(i, (i + 1) % n, -1.0);
        }
        let mut x = vec![Point8::repeat(1.0); n];
        assert!(matches!(
            a.solve_in_place(&mut x),
            Err(MotionError::Singular { .. })
        ));
    }
}
