use super::basis::find_span;
use crate::error::KnotProblem;
use crate::limits::MAX_DEGREE;

/// A clamped knot vector on `[0, 1]` that has checked itself: `n + p + 2` finite,
/// non-decreasing values, `p + 1` zeros first and `p + 1` ones last, no interior
/// value repeated more than `p` times.
///
/// ```
/// use motion_core::bspline::KnotVector;
/// let knots = KnotVector::clamped_uniform(2, 5).unwrap();
/// assert_eq!(knots.as_slice(), &[0., 0., 0., 1. / 3., 2. / 3., 1., 1., 1.]);
/// assert!(KnotVector::try_new(vec![0., 0., 0.5, 1., 1.], 1, 3).is_ok());
/// assert!(KnotVector::try_new(vec![0., 0., 0.5, 0.4, 1., 1.], 1, 4).is_err());
/// ```
///
/// A closed (periodic) vector, made by [`periodic`](Self::periodic), is not clamped:
/// see there.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVector {
    knots: Vec<f64>,
    degree: usize,
    /// Periodic knots: how the last `degree` control points repeat the first ones;
    /// `None` for clamped knots.
    closure: Option<Closure>,
}

/// How a closed loop's repeated control points repeat the first ones (docs/math.md
/// §16): `P_(N+i) = s P_i` with the loop sign `s = +1` or `-1`. The curve then has
/// `C(u + 1) = s C(u)`; both signs are the same pose, the image spaces being
/// homogeneous, so either way the motion closes with every derivative up to `p - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Closure {
    /// `P_(N+i) = P_i`: the loop's quaternions return to themselves.
    #[default]
    Periodic,
    /// `P_(N+i) = -P_i`: the quaternions return to their negatives, as on a loop
    /// whose orientation turns once round (an orbit, a circuit).
    AntiPeriodic,
}

impl Closure {
    /// The loop sign `s`: `1.0` or `-1.0`.
    pub fn sign(self) -> f64 {
        match self {
            Closure::Periodic => 1.0,
            Closure::AntiPeriodic => -1.0,
        }
    }

    /// The name used in files: `periodic` or `anti-periodic`.
    pub fn name(self) -> &'static str {
        match self {
            Closure::Periodic => "periodic",
            Closure::AntiPeriodic => "anti-periodic",
        }
    }
}

impl KnotVector {
    /// Clamped uniform knots for `control_points` control points of degree `degree`:
    /// interior `u_(p+j) = j / (n - p + 1)`, `j = 1..n-p`.
    ///
    /// Needs `1 <= degree <= MAX_DEGREE` and `control_points > degree`.
    ///
    /// # Errors
    /// [`KnotProblem::Shape`] for a degree outside `1..=MAX_DEGREE` or
    /// `control_points <= degree`; [`KnotProblem::TooLarge`] when the knots do not fit in
    /// memory.
    pub fn clamped_uniform(degree: usize, control_points: usize) -> Result<Self, KnotProblem> {
        check_shape(degree, control_points)?;
        let n = control_points - 1;
        let spans = (n - degree + 1) as f64;
        let mut knots = Vec::new();
        knots
            .try_reserve_exact(control_points.saturating_add(degree + 1))
            .map_err(|_| KnotProblem::TooLarge { control_points })?;
        knots.resize(degree + 1, 0.0);
        knots.extend((1..=n - degree).map(|j| j as f64 / spans));
        knots.extend(std::iter::repeat_n(1.0, degree + 1));
        Ok(Self {
            knots,
            degree,
            closure: None,
        })
    }

    /// Checks a user-given knot vector for `control_points` control points of degree
    /// `degree`.
    ///
    /// # Errors
    /// [`KnotProblem::Shape`] as for [`clamped_uniform`](Self::clamped_uniform);
    /// [`KnotProblem::Count`] unless there are `control_points + degree + 1` knots; then
    /// [`KnotProblem::NotFinite`], [`KnotProblem::Decreasing`],
    /// [`KnotProblem::NotClamped`] or [`KnotProblem::Multiplicity`] for the first knot
    /// that breaks the rules above.
    pub fn try_new(
        knots: Vec<f64>,
        degree: usize,
        control_points: usize,
    ) -> Result<Self, KnotProblem> {
        check_shape(degree, control_points)?;
        let expected = check_count(knots.len(), degree, control_points)?;
        if let Some((index, &value)) = knots.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(KnotProblem::NotFinite { index, value });
        }
        if let Some(index) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1]) {
            return Err(KnotProblem::Decreasing {
                index,
                value: knots[index],
                previous: knots[index - 1],
            });
        }
        let count = degree + 1;
        let clamp_fault = (0..count)
            .find(|&i| knots[i] != 0.0)
            .or_else(|| (expected - count..expected).find(|&i| knots[i] != 1.0));
        if let Some(index) = clamp_fault {
            return Err(KnotProblem::NotClamped {
                count,
                index,
                found: knots[index],
            });
        }
        // Runs of equal values: the ends may hold degree + 1, interior values degree.
        let mut start = 0;
        while start < expected {
            let value = knots[start];
            let end = start + knots[start..].iter().take_while(|&&k| k == value).count();
            let multiplicity = end - start;
            let max = if value == 0.0 || value == 1.0 {
                count
            } else {
                degree
            };
            if multiplicity > max {
                return Err(KnotProblem::Multiplicity {
                    value,
                    multiplicity,
                    max,
                });
            }
            start = end;
        }
        Ok(Self {
            knots,
            degree,
            closure: None,
        })
    }

    /// A periodic knot vector for a closed loop of `breakpoints.len()` distinct control
    /// points of degree `degree` (docs/math.md §16): the breakpoints
    /// `0 = b_0 < b_1 < .. < b_(N-1) < 1` extended with period 1,
    /// `u_(p+j) = b_(j mod N) + floor(j / N)` for `j = -p..=N+p`. The curve on it has
    /// `N + p` control points of which the last `p` repeat the first `p`
    /// (`P_(N+i) = P_i`, [`Closure::Periodic`]; [`with_closure`](Self::with_closure)
    /// negates them); its domain `[u_p, u_(N+p)]` is `[0, 1]`, and at `u = 1` it is
    /// back where it was at `u = 0`, with every derivative up to `p - 1`.
    ///
    /// ```
    /// use motion_core::bspline::KnotVector;
    /// let knots = KnotVector::periodic(2, &[0.0, 0.25, 0.5]).unwrap();
    /// assert!(knots.is_closed());
    /// assert_eq!(knots.as_slice(), &[-0.75, -0.5, 0.0, 0.25, 0.5, 1.0, 1.25, 1.5]);
    /// assert_eq!((knots.control_count(), knots.loop_count()), (5, 3));
    /// ```
    ///
    /// # Errors
    /// [`KnotProblem::Shape`] for a degree outside `1..=MAX_DEGREE` or no more
    /// breakpoints than the degree; [`KnotProblem::PeriodicBreakpoint`] for the first
    /// breakpoint that is not finite, does not start at 0, does not increase or reaches 1.
    pub fn periodic(degree: usize, breakpoints: &[f64]) -> Result<Self, KnotProblem> {
        let count = breakpoints.len();
        check_shape(degree, count)?;
        let fault = breakpoints.iter().enumerate().find(|&(i, &b)| {
            !b.is_finite()
                || b >= 1.0
                || if i == 0 {
                    b != 0.0
                } else {
                    b <= breakpoints[i - 1]
                }
        });
        if let Some((index, &value)) = fault {
            return Err(KnotProblem::PeriodicBreakpoint { index, value });
        }
        let mut knots = Vec::new();
        knots
            .try_reserve_exact(count + 2 * degree + 1)
            .map_err(|_| KnotProblem::TooLarge {
                control_points: count,
            })?;
        let (n, p) = (count as isize, degree as isize);
        knots.extend(
            (-p..=n + p).map(|j| breakpoints[j.rem_euclid(n) as usize] + j.div_euclid(n) as f64),
        );
        Ok(Self {
            knots,
            degree,
            closure: Some(Closure::Periodic),
        })
    }

    /// Periodic uniform knots for a closed loop of `loop_points` distinct control
    /// points: breakpoints `b_j = j / N` ([`periodic`](Self::periodic)).
    ///
    /// # Errors
    /// As [`periodic`](Self::periodic).
    pub fn periodic_uniform(degree: usize, loop_points: usize) -> Result<Self, KnotProblem> {
        let breakpoints: Vec<f64> = (0..loop_points)
            .map(|j| j as f64 / loop_points as f64)
            .collect();
        Self::periodic(degree, &breakpoints)
    }

    /// Checks a saved periodic knot vector (as [`periodic`](Self::periodic) writes it)
    /// for `control_points` control points (`N + p`, the repeated ones counted): it is
    /// rebuilt from its breakpoints `u_p..u_(N+p-1)` and must equal that rebuild to
    /// `1e-12`.
    ///
    /// # Errors
    /// [`KnotProblem::Count`] unless there are `control_points + degree + 1` knots,
    /// [`KnotProblem::Shape`] unless `control_points > 2 degree`; the errors of
    /// [`periodic`](Self::periodic) for the breakpoints, [`KnotProblem::NotPeriodic`]
    /// for the first other knot that is not their periodic extension.
    pub fn try_periodic(
        knots: &[f64],
        degree: usize,
        control_points: usize,
    ) -> Result<Self, KnotProblem> {
        check_count(knots.len(), degree, control_points)?;
        let loop_points = control_points.saturating_sub(degree);
        check_shape(degree, loop_points)?;
        let built = Self::periodic(degree, &knots[degree..degree + loop_points])?;
        if let Some((index, (&found, &want))) = knots
            .iter()
            .zip(&built.knots)
            .enumerate()
            .find(|(_, (a, b))| !((*a - *b).abs() <= 1e-12))
        {
            return Err(KnotProblem::NotPeriodic {
                index,
                found,
                expected: want,
            });
        }
        Ok(built)
    }

    /// Whether the vector is periodic ([`periodic`](Self::periodic)): the curve on it
    /// is a closed loop.
    pub fn is_closed(&self) -> bool {
        self.closure.is_some()
    }

    /// How a periodic vector's repeated control points repeat the first ones; `None`
    /// for clamped knots. [`periodic`](Self::periodic) makes [`Closure::Periodic`].
    pub fn closure(&self) -> Option<Closure> {
        self.closure
    }

    /// The same periodic knots with the repeated control points repeating as `closure`
    /// says.
    ///
    /// ```
    /// use motion_core::bspline::{Closure, KnotVector};
    /// let knots = KnotVector::periodic_uniform(2, 4).unwrap();
    /// let anti = knots.with_closure(Closure::AntiPeriodic).unwrap();
    /// assert_eq!(anti.closure(), Some(Closure::AntiPeriodic));
    /// assert_eq!(anti.as_slice(), KnotVector::periodic_uniform(2, 4).unwrap().as_slice());
    /// ```
    ///
    /// # Errors
    /// [`KnotProblem::NotPeriodicVector`] for clamped knots, which have no loop.
    pub fn with_closure(mut self, closure: Closure) -> Result<Self, KnotProblem> {
        if self.closure.is_none() {
            return Err(KnotProblem::NotPeriodicVector);
        }
        self.closure = Some(closure);
        Ok(self)
    }

    /// The degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The number of control points, `n + 1` (on a periodic vector the `p` repeated
    /// ones included).
    pub fn control_count(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// The number of distinct control points: [`control_count`](Self::control_count),
    /// less the `p` repeated ones on a periodic vector.
    pub fn loop_count(&self) -> usize {
        if self.is_closed() {
            self.control_count() - self.degree
        } else {
            self.control_count()
        }
    }

    /// The knots `u_0..u_(n+p+1)`.
    pub fn as_slice(&self) -> &[f64] {
        &self.knots
    }

    /// The knots, by value.
    pub fn into_vec(self) -> Vec<f64> {
        self.knots
    }

    /// The span of `u` (A2.1); `u = 1` is in the last non-empty span.
    #[inline]
    pub fn find_span(&self, u: f64) -> usize {
        find_span(self.control_count() - 1, self.degree, u, &self.knots)
    }

    /// The support `(u_i, u_(i+p+1))` of basis function `i`; `None` for `i` past the
    /// last control point.
    pub fn support(&self, i: usize) -> Option<(f64, f64)> {
        let end = self.knots.get(i.checked_add(self.degree + 1)?)?;
        Some((self.knots[i], *end))
    }
}

impl KnotVector {
    /// The Greville abscissa of control point `i`, `(u_(i+1) + .. + u_(i+p)) / p`: the
    /// average of the `p` knots inside its basis function's support, where that
    /// control point shapes the curve most. A knot vector has degree `p >= 1` (degree
    /// 0 is refused when it is made), so the average is always defined. `None` for `i`
    /// past the last control point.
    ///
    /// ```
    /// use motion_core::bspline::KnotVector;
    /// let knots = KnotVector::clamped_uniform(2, 4).unwrap(); // 0,0,0,.5,1,1,1
    /// assert_eq!(knots.greville(1), Some(0.25));
    /// assert_eq!(knots.greville(4), None);
    /// ```
    pub fn greville(&self, i: usize) -> Option<f64> {
        let p = self.degree;
        let inner = self.knots.get(i.checked_add(1)?..=i.checked_add(p)?)?;
        (i < self.control_count()).then(|| inner.iter().sum::<f64>() / p as f64)
    }

    /// The control point whose [Greville abscissa](Self::greville) is nearest `u`
    /// (the first of equally near ones); on a periodic vector a repeated control point
    /// counts as its original (`P_(N+i) = P_i`: index `i`).
    ///
    /// ```
    /// use motion_core::bspline::KnotVector;
    /// let knots = KnotVector::clamped_uniform(2, 4).unwrap(); // abscissae 0, .25, .75, 1
    /// assert_eq!(knots.nearest_greville(0.6), 2);
    /// ```
    pub fn nearest_greville(&self, u: f64) -> usize {
        let distance = |i: usize| self.greville(i).map_or(f64::INFINITY, |g| (g - u).abs());
        let nearest = (0..self.control_count())
            .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
            .unwrap_or(0);
        nearest % self.loop_count()
    }
}

/// Constant-time span search for many parameters: a table of the span at each cell of
/// a uniform grid over `[0, 1]`, finer than the knots, then a short walk.
#[derive(Debug, Clone)]
pub(crate) struct SpanFinder<'a> {
    knots: &'a [f64],
    /// The last control point index, `n`.
    n: usize,
    p: usize,
    cells: Vec<u32>,
    scale: f64,
}

impl<'a> SpanFinder<'a> {
    /// The most steps a lookup walks before it bisects instead.
    const WALK: usize = 8;

    pub(crate) fn new(knots: &'a KnotVector) -> Self {
        let n = knots.control_count() - 1;
        let p = knots.degree;
        let count = (2 * (n + 1)).max(16);
        let scale = count as f64;
        let mut cells = Vec::with_capacity(count);
        let mut span = p;
        for c in 0..count {
            let u = c as f64 / scale;
            while span < n && u >= knots.knots[span + 1] {
                span += 1;
            }
            cells.push(span as u32);
        }
        Self {
            knots: &knots.knots,
            n,
            p,
            cells,
            scale,
        }
    }

    /// The span of `u` in `[0, 1]`, as [`find_span`] gives it.
    #[inline]
    pub(crate) fn span(&self, u: f64) -> usize {
        let c = ((u * self.scale) as usize).min(self.cells.len() - 1);
        let mut span = self.cells[c] as usize;
        // u * scale may round up into the next cell
        while span > self.p && self.knots[span] > u {
            span -= 1;
        }
        for _ in 0..Self::WALK {
            if span >= self.n || u < self.knots[span + 1] {
                return span;
            }
            span += 1;
        }
        find_span(self.n, self.p, u, self.knots)
    }
}

/// Checks that there are `control_points + degree + 1` knots; returns that count.
fn check_count(found: usize, degree: usize, control_points: usize) -> Result<usize, KnotProblem> {
    let expected = control_points.saturating_add(degree + 1);
    if found != expected {
        return Err(KnotProblem::Count {
            found,
            expected,
            control_points,
            degree,
        });
    }
    Ok(expected)
}

fn check_shape(degree: usize, control_points: usize) -> Result<(), KnotProblem> {
    if degree == 0 || degree > MAX_DEGREE || control_points <= degree {
        return Err(KnotProblem::Shape {
            degree,
            control_points,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_uniform_is_the_formula_of_math_section_3() {
        let k = KnotVector::clamped_uniform(3, 4).unwrap();
        assert_eq!(k.as_slice(), &[0., 0., 0., 0., 1., 1., 1., 1.]);
        let k = KnotVector::clamped_uniform(1, 5).unwrap();
        assert_eq!(k.as_slice(), &[0., 0., 0.25, 0.5, 0.75, 1., 1.]);
        assert_eq!(k.control_count(), 5);
    }

    #[test]
    fn rejects_each_fault_with_its_problem() {
        assert_eq!(
            KnotVector::try_new(vec![0., 0., 1., 1.], 1, 3),
            Err(KnotProblem::Count {
                found: 4,
                expected: 5,
                control_points: 3,
                degree: 1
            })
        );
        assert!(matches!(
            KnotVector::try_new(vec![0., 0., f64::NAN, 1., 1.], 1, 3),
            Err(KnotProblem::NotFinite { index: 2, .. })
        ));
        assert_eq!(
            KnotVector::try_new(vec![0., 0., 0.6, 0.5, 1., 1.], 1, 4),
            Err(KnotProblem::Decreasing {
                index: 3,
                value: 0.5,
                previous: 0.6
            })
        );
        assert_eq!(
            KnotVector::try_new(vec![0., 0.1, 0.5, 1., 1.], 1, 3),
            Err(KnotProblem::NotClamped {
                count: 2,
                index: 1,
                found: 0.1
            })
        );
        assert_eq!(
            KnotVector::try_new(vec![0., 0., 0.5, 1., 2.], 1, 3),
            Err(KnotProblem::NotClamped {
                count: 2,
                index: 4,
                found: 2.
            })
        );
        assert_eq!(
            KnotVector::try_new(vec![0., 0., 0.5, 0.5, 1., 1.], 1, 4),
            Err(KnotProblem::Multiplicity {
                value: 0.5,
                multiplicity: 2,
                max: 1
            })
        );
        assert_eq!(
            KnotVector::try_new(vec![0., 0., 0., 1., 1.], 1, 3),
            Err(KnotProblem::Multiplicity {
                value: 0.,
                multiplicity: 3,
                max: 2
            })
        );
    }

    #[test]
    fn span_finder_agrees_with_bisection() {
        // clustered knots, some cells hold many of them
        let mut knots = vec![0.0; 4];
        knots.extend((1..40).map(|i| 0.3 + i as f64 * 1e-4));
        knots.extend([0.5, 0.50000001, 0.9]);
        knots.extend([1.0; 4]);
        let count = knots.len() - 4;
        let k = KnotVector::try_new(knots, 3, count).unwrap();
        let finder = SpanFinder::new(&k);
        for i in 0..=20_000 {
            let u = i as f64 / 20_000.0;
            assert_eq!(finder.span(u), k.find_span(u), "u = {u}");
        }
        for &u in k.as_slice() {
            assert_eq!(finder.span(u), k.find_span(u), "u = {u}");
        }
    }

    #[test]
    fn greville_abscissae_of_clamped_uniform_knots() {
        // degree p, n + 1 points, spans s = n - p + 1: the interior abscissae are
        // (j + .. + j + p - 1) / (p s) for control point j, clamped to [0, 1]
        for (p, count) in [(1, 5), (2, 6), (3, 7), (4, 5)] {
            let k = KnotVector::clamped_uniform(p, count).unwrap();
            let spans = (count - p) as f64;
            for i in 0..count {
                let knot = |j: usize| (j.saturating_sub(p) as f64 / spans).min(1.0);
                let want = (i + 1..=i + p).map(knot).sum::<f64>() / p as f64;
                let got = k.greville(i).unwrap();
                assert!((got - want).abs() < 1e-15, "p {p} i {i}: {got} vs {want}");
            }
            assert_eq!(k.greville(0), Some(0.0));
            assert_eq!(k.greville(count - 1), Some(1.0));
            assert_eq!(k.greville(count), None);
            assert_eq!(k.greville(usize::MAX), None);
        }
        // degree 1: the abscissae are the interior knots themselves
        let k = KnotVector::clamped_uniform(1, 5).unwrap();
        let g: Vec<f64> = (0..5).map(|i| k.greville(i).unwrap()).collect();
        assert_eq!(g, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn degree_zero_cannot_be_made_so_greville_never_divides_by_zero() {
        assert!(matches!(
            KnotVector::clamped_uniform(0, 3),
            Err(KnotProblem::Shape { degree: 0, .. })
        ));
        assert!(matches!(
            KnotVector::try_new(vec![0., 0.5, 1., 1.], 0, 3),
            Err(KnotProblem::Shape { degree: 0, .. })
        ));
    }

    #[test]
    fn the_nearest_greville_abscissa_wins() {
        // degree 2 on 0,0,0,.3,.5,1,1,1: abscissae 0, .15, .4, .75, 1
        let k = KnotVector::try_new(vec![0., 0., 0., 0.3, 0.5, 1., 1., 1.], 2, 5).unwrap();
        let want = [
            (0.0, 0),
            (0.07, 0),
            (0.2, 1),
            (0.45, 2),
            (0.8, 3),
            (0.9, 4),
            (1.0, 4),
        ];
        for (u, i) in want {
            assert_eq!(k.nearest_greville(u), i, "u = {u}");
        }
    }

    #[test]
    fn periodic_knots_repeat_with_period_one_and_read_back() {
        let k = KnotVector::periodic(3, &[0.0, 0.1, 0.35, 0.6, 0.8]).unwrap();
        let s = k.as_slice();
        assert_eq!(s.len(), 5 + 2 * 3 + 1);
        for i in 0..s.len() - 5 {
            assert!((s[i + 5] - s[i] - 1.0).abs() < 1e-15, "{s:?}");
        }
        assert_eq!((s[3], s[8]), (0.0, 1.0));
        assert_eq!(KnotVector::try_periodic(s, 3, 8), Ok(k.clone()));
        let mut off = s.to_vec();
        off[10] += 1e-6;
        assert!(matches!(
            KnotVector::try_periodic(&off, 3, 8),
            Err(KnotProblem::NotPeriodic { index: 10, .. })
        ));
        for bad in [
            &[0.1, 0.5, 0.7, 0.9][..],
            &[0.0, 0.5, 0.5, 0.9],
            &[0.0, 0.5, 1.0, 0.7],
        ] {
            assert!(matches!(
                KnotVector::periodic(2, bad),
                Err(KnotProblem::PeriodicBreakpoint { .. })
            ));
        }
        assert!(matches!(
            KnotVector::periodic_uniform(3, 3),
            Err(KnotProblem::Shape { .. })
        ));
        // abscissae (i - 1) / 6 for uniform cubic knots on six points: P_7 = P_1 sits
        // at u = 1 and counts as P_1
        let u = KnotVector::periodic_uniform(3, 6).unwrap();
        assert_eq!(u.greville(7), Some(1.0));
        assert_eq!(u.nearest_greville(0.999), 1);
        assert_eq!(u.nearest_greville(0.5), 4);
    }

    #[test]
    fn span_of_one_is_the_last_non_empty_span() {
        let k = KnotVector::clamped_uniform(2, 5).unwrap();
        assert_eq!(k.find_span(1.0), 4);
        assert_eq!(k.find_span(0.0), 2);
        assert_eq!(k.find_span(0.5), 3);
    }
}
