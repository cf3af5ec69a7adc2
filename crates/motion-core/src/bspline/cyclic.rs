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

use super::banded::{BandCholesky, SymmetricBand};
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

impl CyclicBand {
    /// `self + lambda * other`, both of one size and band.
    pub(crate) fn plus_scaled(&self, lambda: f64, other: &Self) -> Self {
        debug_assert!(self.n == other.n && self.lo == other.lo && self.hi == other.hi);
        Self {
            band: super::banded::plus_scaled(&self.band, lambda, &other.band),
            ..*self
        }
    }

    /// The Cholesky factorisation of a symmetric positive definite cyclic band
    /// (`lo = hi`, or a full matrix): see [`CyclicCholesky`].
    ///
    /// # Errors
    /// [`MotionError::Singular`] naming the unknown whose pivot vanished (relative to its
    /// diagonal, as the banded Cholesky of open fits judges it).
    pub(crate) fn cholesky(&self) -> Result<CyclicCholesky, MotionError> {
        let n = self.n;
        let p = self.lo.max(self.hi);
        if self.lo != self.hi || n <= p + 2 * (2 * p + 1) {
            // too small for a border: one dense factor, its inverse whole
            let mut full = SymmetricBand::zeros(n, n - 1);
            for i in 0..n {
                for j in 0..=i {
                    full.add(i, j, self.get(i, j));
                }
            }
            let block = full.cholesky(0)?;
            let block_inverse = block.inverse_band();
            return Ok(CyclicCholesky {
                n,
                m: n,
                block,
                block_inverse,
                y: Vec::new(),
                w: Vec::new(),
                s_inverse: SymmetricBand::zeros(0, 0),
            });
        }
        // the last p unknowns are the border; the block 0..m holds no corner
        let m = n - p;
        let w = self.width();
        let mut a11 = SymmetricBand::zeros(m, p);
        for i in 0..m {
            // (i, i - d) sits at offset p - d of row i
            for d in 0..=p.min(i) {
                a11.band[i * (p + 1) + d] = self.band[i * w + p - d];
            }
        }
        let block = a11.cholesky(0)?;
        let block_inverse = block.inverse_band();
        // Y = A11^-1 A12, row-major m x p, its columns solved eight at a time
        let mut y = vec![0.0; m * p];
        let mut columns = vec![Point8::zeros(); m];
        // A12's rows are non-zero only where the band reaches the border: the first p
        // (through the corner) and the last p of the block
        let reaching = || (0..p).chain(m - p..m);
        for first in (0..p).step_by(8) {
            let width = (p - first).min(8);
            columns.fill(Point8::zeros());
            for i in reaching() {
                for c in 0..width {
                    columns[i][c] = self.get(i, m + first + c);
                }
            }
            block.solve_in_place(&mut columns);
            for (i, x) in columns.iter().enumerate() {
                y[i * p + first..i * p + first + width].copy_from_slice(&x.as_slice()[..width]);
            }
        }
        // S = A22 - A12^T Y
        let mut s = SymmetricBand::zeros(p, p - 1);
        for a in 0..p {
            for b in 0..=a {
                let mut v = self.get(m + a, m + b);
                for i in reaching() {
                    v -= self.get(i, m + a) * y[i * p + b];
                }
                s.add(a, b, v);
            }
        }
        let s_inverse = s.cholesky(m)?.inverse_band();
        // W = Y S^-1
        let mut w = vec![0.0; m * p];
        for i in 0..m {
            for b in 0..p {
                w[i * p + b] = (0..p)
                    .map(|a| y[i * p + a] * s_inverse.get(a.max(b), a.min(b)))
                    .sum();
            }
        }
        Ok(CyclicCholesky {
            n,
            m,
            block,
            block_inverse,
            y,
            w,
            s_inverse,
        })
    }
}

/// A symmetric positive definite cyclic band `A` of bandwidth `p`, factored by its
/// border (the last `r = p` unknowns): the banded block `A11` by banded Cholesky,
/// `Y = A11^-1 A12`, and the border's Schur complement `S = A22 - A12^T Y` densely.
/// Then (docs/math.md §16, smoothing a loop)
///
/// ```text
///          [ A11^-1 + Y S^-1 Y^T   -Y S^-1 ]
/// A^-1  =  [                               ]
///          [ -S^-1 Y^T               S^-1  ]
/// ```
///
/// so a solve costs `O(n p)` and the entries of `A^-1` on the cyclic band come from the
/// band of `A11^-1` (as for open fits) plus `O(p)` products each: `O(n p^2)` in all,
/// without forming `A^-1`. A system too small for a border is one dense factor.
pub(crate) struct CyclicCholesky {
    n: usize,
    /// Unknowns `0..m` form the banded block, `m..n` the border (`m = n`: dense).
    m: usize,
    block: BandCholesky,
    /// The band of `A11^-1` (all of it when dense).
    block_inverse: SymmetricBand,
    /// `Y`, row-major `m x r`.
    y: Vec<f64>,
    /// `W = Y S^-1`, row-major `m x r`.
    w: Vec<f64>,
    /// `S^-1`, whole (`r x r`, bandwidth `r - 1`).
    s_inverse: SymmetricBand,
}

impl CyclicCholesky {
    fn border(&self) -> usize {
        self.n - self.m
    }

    /// Solves `A x = b` in place: `x2 = S^-1 (b2 - Y^T b1)`, `x1 = A11^-1 b1 - Y x2`.
    pub(crate) fn solve_in_place(&self, rhs: &mut [Point8]) {
        let (m, r) = (self.m, self.border());
        let (b1, b2) = rhs.split_at_mut(m);
        let mut t: Vec<Point8> = b2.to_vec();
        for (i, b) in b1.iter().enumerate() {
            for (a, ta) in t.iter_mut().enumerate() {
                *ta -= b * self.y[i * r + a];
            }
        }
        self.block.solve_in_place(b1);
        for (a, x) in b2.iter_mut().enumerate() {
            *x = (0..r).fold(Point8::zeros(), |sum, b| {
                sum + t[b] * self.s_inverse.get(a.max(b), a.min(b))
            });
        }
        for (i, x) in b1.iter_mut().enumerate() {
            for (a, xa) in b2.iter().enumerate() {
                *x -= xa * self.y[i * r + a];
            }
        }
    }

    /// Entry `(i, j)` of `A^-1`, for `(i, j)` on the cyclic band.
    fn inverse_entry(&self, i: usize, j: usize) -> f64 {
        let (m, r) = (self.m, self.border());
        match (i < m, j < m) {
            (true, true) => {
                let band = self.block_inverse.get(i.max(j), i.min(j));
                let low_rank: f64 = (0..r).map(|a| self.w[i * r + a] * self.y[j * r + a]).sum();
                band + low_rank
            }
            (true, false) => -self.w[i * r + j - m],
            (false, true) => -self.w[j * r + i - m],
            (false, false) => {
                let (a, b) = (i - m, j - m);
                self.s_inverse.get(a.max(b), a.min(b))
            }
        }
    }

    /// `trace(A^-1 B)` for a symmetric `B` on `A`'s cyclic band (or within it):
    /// `sum_ij (A^-1)_ij B_ij` over `B`'s band.
    pub(crate) fn trace_of_inverse_times(&self, b: &CyclicBand) -> f64 {
        debug_assert_eq!(b.n, self.n);
        let row = |i: usize| {
            b.row_columns(i)
                .map(|j| b.get(i, j) * self.inverse_entry(i, j))
                .sum::<f64>()
        };
        let (n, m, r) = (self.n, self.m, self.border());
        if m == n || b.lo != r || b.hi != r {
            return (0..n).map(row).sum();
        }
        // the block's rows straight from `B`'s store: the offset search of `get` would
        // cost more than the products
        let w = b.width();
        let mut sum = 0.0;
        for i in 0..m {
            for (k, &bij) in b.band[i * w..(i + 1) * w].iter().enumerate() {
                let j = (i as isize + k as isize - r as isize).rem_euclid(n as isize) as usize;
                sum += bij * self.inverse_entry(i, j);
            }
        }
        sum + (m..n).map(row).sum::<f64>()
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

    /// Numbers in `[-0.5, 0.5)` from a linear congruential generator seeded `seed`.
    fn numbers(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// A cyclic band with a dominant diagonal and random off-diagonal entries,
    /// corners included.
    fn random(n: usize, lo: usize, hi: usize, seed: u64) -> CyclicBand {
        let mut a = CyclicBand::zeros(n, lo, hi);
        let mut next = numbers(seed);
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

    /// A symmetric cyclic band of bandwidth `p` with a dominant diagonal, corners
    /// included: positive definite.
    fn random_symmetric(n: usize, p: usize, seed: u64) -> CyclicBand {
        let full = 2 * p >= n;
        let (lo, hi) = if full { (0, n - 1) } else { (p, p) };
        let mut a = CyclicBand::zeros(n, lo, hi);
        let mut next = numbers(seed);
        for i in 0..n {
            a.add(i, i, 2.0 * p as f64 + 1.0 + next());
            for d in 1..=p {
                let (j, v) = ((i + d) % n, next());
                a.add(i, j, v);
                a.add(j, i, v);
            }
        }
        a
    }

    #[test]
    fn cyclic_cholesky_solves_and_inverts_on_the_band_as_dense_algebra_does() {
        for (n, p) in [
            (5, 2),
            (7, 3),
            (16, 2),
            (17, 3),
            (40, 2),
            (41, 3),
            (120, 5),
            (300, 4),
        ] {
            let a = random_symmetric(n, p, (n * 31 + p) as u64);
            let dense = a.to_dense();
            let inverse = dense.clone().try_inverse().unwrap();
            let factor = a.cholesky().unwrap();
            let b: Vec<Point8> = (0..n)
                .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.3).cos()))
                .collect();
            let mut x = b.clone();
            factor.solve_in_place(&mut x);
            for c in 0..8 {
                let column = nalgebra::DVector::from_fn(n, |i, _| b[i][c]);
                let want = &inverse * column;
                for i in 0..n {
                    let e = (x[i][c] - want[i]).abs();
                    assert!(e < 1e-12, "n {n} p {p}: x[{i}][{c}] off by {e}");
                }
            }
            for i in 0..n {
                for j in a.row_columns(i) {
                    let e = (factor.inverse_entry(i, j) - inverse[(i, j)]).abs();
                    assert!(e < 1e-13, "n {n} p {p}: inverse ({i}, {j}) off by {e}");
                }
            }
            // tr(A^-1 B) for another matrix on the band
            let other = random_symmetric(n, p, 7 + n as u64);
            let want = (&inverse * other.to_dense()).trace();
            let got = factor.trace_of_inverse_times(&other);
            assert!(
                (got - want).abs() < 1e-11 * want.abs(),
                "n {n} p {p}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn cyclic_cholesky_refuses_an_indefinite_matrix() {
        let mut a = random_symmetric(60, 3, 5);
        a.add(20, 20, -100.0);
        assert!(matches!(
            a.cholesky(),
            Err(MotionError::Singular { control_point: 20 })
        ));
        let mut corner = random_symmetric(60, 3, 6);
        corner.add(58, 58, -100.0);
        assert!(matches!(
            corner.cholesky(),
            Err(MotionError::Singular { .. })
        ));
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
