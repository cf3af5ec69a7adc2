//! Knot insertion (The NURBS Book, A5.1; A5.4 for several values in one sweep): more
//! control points, the same curve (docs/math.md §12).
//!
//! A rational curve is refined through its homogeneous control points
//! `(w_i P_i, w_i)` in R^9: insertion is linear there, so the refined homogeneous curve
//! is the old one, and so is its projection `C(u)` and the motion built on it.

use nalgebra::SVector;

use super::{BSplineCurve, Closure, KnotVector};
use crate::error::InsertProblem;
use crate::{MotionError, Point8};

/// A homogeneous control point `(w P, w)`.
type Homogeneous = SVector<f64, 9>;

/// A control point during insertion: homogeneous, and the original `P` while the
/// insertion has left it alone (so untouched control points keep their very bits).
#[derive(Debug, Clone, Copy)]
struct Control {
    h: Homogeneous,
    kept: Option<Point8>,
}

impl BSplineCurve {
    /// The same curve with the knots `values` inserted: one more control point and
    /// weight per value, the knot vector the old one with `values` added (in order).
    /// Equal values insert a knot several times. One value (once or repeated) goes
    /// through A5.1 on the homogeneous control points `(w_i P_i, w_i)`; several go
    /// through A5.4, the same insertions in one sweep, linear in the control points
    /// plus the values.
    ///
    /// ```
    /// use motion_core::{Point8, bspline::{BSplineCurve, KnotVector}};
    /// let knots = KnotVector::clamped_uniform(2, 3).unwrap();
    /// let points = (0..3).map(|i| Point8::repeat(i as f64 * i as f64)).collect();
    /// let curve = BSplineCurve::new(knots, points, Some(vec![1.0, 2.0, 1.0])).unwrap();
    /// let refined = curve.insert_knots(&[0.25, 0.5, 0.5]).unwrap();
    /// assert_eq!(refined.knots().as_slice(), &[0., 0., 0., 0.25, 0.5, 0.5, 1., 1., 1.]);
    /// assert_eq!(refined.control_points().len(), 6);
    /// assert!((refined.point(0.3) - curve.point(0.3)).amax() < 1e-14);
    /// ```
    ///
    /// On a closed loop (periodic knots, docs/math.md §16) each value becomes a new
    /// breakpoint: the result is the periodic curve on the breakpoints with `values`
    /// added, `N + values.len()` distinct control points and the last `p` again the
    /// loop sign times the first. The loop is unrolled over three periods and each
    /// value inserted in all three (docs/math.md §12), which is exact.
    ///
    /// ```
    /// use motion_core::{Point8, bspline::{BSplineCurve, KnotVector}};
    /// let knots = KnotVector::periodic_uniform(2, 4).unwrap();
    /// let mut points: Vec<Point8> = (0..4).map(|i| Point8::repeat((i * i) as f64)).collect();
    /// points.extend([points[0], points[1]]);
    /// let curve = BSplineCurve::new(knots, points, None).unwrap();
    /// let refined = curve.insert_knots(&[0.1, 0.6]).unwrap();
    /// let want = KnotVector::periodic(2, &[0.0, 0.1, 0.25, 0.5, 0.6, 0.75]).unwrap();
    /// assert_eq!(refined.knots(), &want);
    /// assert!((refined.point(0.9) - curve.point(0.9)).amax() < 1e-14);
    /// assert!(curve.insert_knots(&[0.5]).is_err()); // a breakpoint already
    /// ```
    ///
    /// # Errors
    ///
    /// [`MotionError::InsertKnot`] naming the first value that is not strictly inside
    /// `(0, 1)` ([`InsertProblem::Outside`]) or that would appear more often than the
    /// degree allows ([`InsertProblem::Multiplicity`]); on a closed loop, whose knots
    /// are simple, one that is a breakpoint already or given twice
    /// ([`InsertProblem::ClosedMultiplicity`]). Nothing is inserted then.
    pub fn insert_knots(&self, values: &[f64]) -> Result<BSplineCurve, MotionError> {
        if let Some(&value) = values.iter().find(|u| !(**u > 0.0 && **u < 1.0)) {
            return Err(MotionError::InsertKnot {
                value,
                problem: InsertProblem::Outside,
            });
        }
        if let Some(closure) = self.knots().closure() {
            return self.insert_periodic(values, closure);
        }
        let p = self.degree();
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        // check every value before inserting any
        let old = self.knots().as_slice();
        for run in sorted.chunk_by(|a, b| a == b) {
            let existing =
                old.partition_point(|&k| k <= run[0]) - old.partition_point(|&k| k < run[0]);
            if existing + run.len() > p {
                return Err(MotionError::InsertKnot {
                    value: run[0],
                    problem: InsertProblem::Multiplicity {
                        multiplicity: existing + run.len(),
                        existing,
                        max: p,
                    },
                });
            }
        }
        let points: Vec<Control> = self
            .control_points()
            .iter()
            .zip(self.weights())
            .map(|(x, &w)| Control {
                h: (x * w).push(w),
                kept: Some(*x),
            })
            .collect();
        let (knots, points) = match sorted.as_slice() {
            [] => (old.to_vec(), points),
            // one value, once or repeated: A5.1
            [u, ..] if sorted.iter().all(|v| v == u) => insert(old, p, &points, *u, sorted.len()),
            // several: all in one sweep (A5.4), linear in control points plus values
            _ => refine(old, p, &points, &sorted),
        };
        let weights: Vec<f64> = points.iter().map(|c| c.h[8]).collect();
        let points: Vec<Point8> = points
            .iter()
            .map(|c| c.kept.unwrap_or_else(|| c.h.fixed_rows::<8>(0) / c.h[8]))
            .collect();
        let count = points.len();
        BSplineCurve::new(KnotVector::try_new(knots, p, count)?, points, Some(weights))
    }

    /// Knot insertion into a closed loop (docs/math.md §12): the periodic curve on the
    /// loop's breakpoints `b` and the (checked, sorted) `values` `T`, the same curve.
    ///
    /// The loop is unrolled over three periods, the knots `u_(p+j) = b_(j mod N) +
    /// floor(j / N)` for `j = -N-p..=2N+p` and the control points `S^floor(i/N) H_(i mod
    /// N)` for `i = -N..2N+p` (homogeneous, `S = diag(s, .., s, 1)` with the loop sign
    /// `s`): one clamp-free B-spline that is the loop on `(-1, 2)`. Inserting `t - 1, t,
    /// t + 1` for each `t` (A5.4) leaves the same curve there on knots that equal the
    /// periodic ones of `b' = b ∪ T` from `b'_(N'-p) - 1` to `b'_p + 1`, so the middle
    /// period's `N' + p` control points, each fixed by the curve on its own
    /// support, are the periodic representation; its last `p` are `S` times the first
    /// to rounding (they are set so exactly).
    fn insert_periodic(
        &self,
        values: &[f64],
        closure: Closure,
    ) -> Result<BSplineCurve, MotionError> {
        let p = self.degree();
        let n = self.knots().loop_count();
        let breakpoints = &self.knots().as_slice()[p..p + n];
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        if sorted.is_empty() {
            return Ok(self.clone());
        }
        let mut merged: Vec<f64> = breakpoints.iter().chain(&sorted).copied().collect();
        merged.sort_by(f64::total_cmp);
        // simple knots: no value twice or on a breakpoint, nor one a period on or back
        // (where `v +- 1` may round onto a neighbour's copy)
        let clash = merged.windows(2).position(|w| {
            !(w[0] < w[1]) || !(w[0] + 1.0 < w[1] + 1.0) || !(w[0] - 1.0 < w[1] - 1.0)
        });
        if let Some(k) = clash {
            let (a, b) = (merged[k], merged[k + 1]);
            let is_old = |v: f64| breakpoints.binary_search_by(|x| x.total_cmp(&v)).is_ok();
            // name the value asked for; an old pair only clashes a period on by rounding
            let value = if is_old(b) && !is_old(a) { a } else { b };
            let existing = a != b || is_old(value);
            let below = breakpoints
                .iter()
                .rev()
                .find(|&&x| x < value)
                .copied()
                .unwrap_or(0.0);
            let above = breakpoints
                .iter()
                .find(|&&x| x > value)
                .copied()
                .unwrap_or(1.0);
            return Err(MotionError::InsertKnot {
                value,
                problem: InsertProblem::ClosedMultiplicity {
                    existing,
                    beside: [(below + value) / 2.0, (value + above) / 2.0],
                },
            });
        }
        let middle = unrolled_insertion(self, closure.sign(), &sorted);
        let loop_points = merged.len();
        let s = closure.sign();
        let mut points: Vec<Point8> = middle[..loop_points]
            .iter()
            .map(|c| c.kept.unwrap_or_else(|| c.h.fixed_rows::<8>(0) / c.h[8]))
            .collect();
        let mut weights: Vec<f64> = middle[..loop_points].iter().map(|c| c.h[8]).collect();
        for i in 0..p {
            points.push(points[i] * s);
            weights.push(weights[i]);
        }
        let knots = KnotVector::periodic(p, &merged)?.with_closure(closure)?;
        BSplineCurve::new(knots, points, Some(weights))
    }
}

/// The middle period's `N' + p` homogeneous control points after inserting `t - 1, t,
/// t + 1` for each of the sorted `values` into `curve`'s loop unrolled over three
/// periods with loop sign `s` ([`BSplineCurve::insert_periodic`]). Copies a period on
/// or back that leave `(-1, 2)` are not inserted: only `1 - 2^-53` gets there (its
/// copy rounds to 2), and its copy lies beyond the knots the middle period uses.
fn unrolled_insertion(curve: &BSplineCurve, s: f64, values: &[f64]) -> Vec<Control> {
    let p = curve.degree() as isize;
    let n = curve.knots().loop_count() as isize;
    let breakpoints = &curve.knots().as_slice()[p as usize..(p + n) as usize];
    let period = |j: isize| breakpoints[j.rem_euclid(n) as usize] + j.div_euclid(n) as f64;
    let knots: Vec<f64> = (-n - p..=2 * n + p).map(period).collect();
    let points: Vec<Control> = (-n..2 * n + p)
        .map(|i| {
            let at = i.rem_euclid(n) as usize;
            // S^floor(i/N): the sign on the point, none on the weight
            let sign = if i.div_euclid(n).rem_euclid(2) == 1 {
                s
            } else {
                1.0
            };
            let (x, w) = (curve.control_points()[at] * sign, curve.weights()[at]);
            Control {
                h: (x * w).push(w),
                kept: Some(x),
            }
        })
        .collect();
    let mut shifted: Vec<f64> = values
        .iter()
        .flat_map(|&t| [t - 1.0, t, t + 1.0])
        .filter(|&u| u > -1.0 && u < 2.0)
        .collect();
    shifted.sort_by(f64::total_cmp);
    let (_, refined) = refine(&knots, p as usize, &points, &shifted);
    // knot 0 moves from position N + p by the values inserted below it (each t - 1)
    let start = (n as usize) + values.len();
    refined[start..start + n as usize + values.len() + p as usize].to_vec()
}

/// A5.1: inserts `u` (strictly inside the knot range, already `s` times in `knots`,
/// `s + r <= p`) `r` times into the curve of degree `p` with homogeneous control
/// points `pw`.
fn insert(knots: &[f64], p: usize, pw: &[Control], u: f64, r: usize) -> (Vec<f64>, Vec<Control>) {
    let np = pw.len() - 1;
    // the span with u_k <= u < u_(k+1), and the multiplicity s = how many u_i == u
    let k = knots.partition_point(|&x| x <= u) - 1;
    let s = knots[..=k].iter().rev().take_while(|&&x| x == u).count();
    let mut uq = Vec::with_capacity(knots.len() + r);
    uq.extend_from_slice(&knots[..=k]);
    uq.extend(std::iter::repeat_n(u, r));
    uq.extend_from_slice(&knots[k + 1..]);
    let blended = |h: Homogeneous| Control { h, kept: None };
    let mut qw = vec![blended(Homogeneous::zeros()); np + 1 + r];
    qw[..=k - p].copy_from_slice(&pw[..=k - p]);
    qw[k - s + r..].copy_from_slice(&pw[k - s..]);
    // the p - s + 1 control points the new knots affect, blended r times
    let mut rw: Vec<Homogeneous> = pw[k - p..=k - s].iter().map(|c| c.h).collect();
    let mut l = k - p;
    for j in 1..=r {
        l = k - p + j;
        for i in 0..=p - j - s {
            let alpha = (u - knots[l + i]) / (knots[i + k + 1] - knots[l + i]);
            rw[i] = rw[i + 1] * alpha + rw[i] * (1.0 - alpha);
        }
        qw[l] = blended(rw[0]);
        qw[k + r - j - s] = blended(rw[p - j - s]);
    }
    for i in l + 1..k - s {
        qw[i] = blended(rw[i - l]);
    }
    (uq, qw)
}

/// A5.4: inserts the sorted values `x` (each strictly inside the knot range, none
/// beyond multiplicity `p`) into the curve of degree `p` with homogeneous control
/// points `pw`, in one sweep from the right: the same curve as A5.1 value by value.
fn refine(knots: &[f64], p: usize, pw: &[Control], x: &[f64]) -> (Vec<f64>, Vec<Control>) {
    let n = pw.len() - 1;
    let m = n + p + 1;
    let r = x.len() - 1;
    let span = |u: f64| knots.partition_point(|&k| k <= u) - 1;
    let a = span(x[0]);
    let b = span(x[r]) + 1;
    let mut qw = vec![pw[0]; n + r + 2];
    let mut ubar = vec![0.0; m + r + 2];
    qw[..=a - p].copy_from_slice(&pw[..=a - p]);
    qw[b + r..].copy_from_slice(&pw[b - 1..]);
    ubar[..=a].copy_from_slice(&knots[..=a]);
    ubar[b + p + r + 1..].copy_from_slice(&knots[b + p..]);
    let mut i = b + p - 1;
    let mut k = b + p + r;
    for j in (0..=r).rev() {
        while x[j] <= knots[i] && i > a {
            qw[k - p - 1] = pw[i - p - 1];
            ubar[k] = knots[i];
            k -= 1;
            i -= 1;
        }
        qw[k - p - 1] = qw[k - p];
        for l in 1..=p {
            let ind = k - p + l;
            let alpha = ubar[k + l] - x[j];
            if alpha == 0.0 {
                qw[ind - 1] = qw[ind];
            } else {
                let alpha = alpha / (ubar[k + l] - knots[i + l - p]);
                qw[ind - 1] = Control {
                    h: qw[ind - 1].h * alpha + qw[ind].h * (1.0 - alpha),
                    kept: None,
                };
            }
        }
        ubar[k] = x[j];
        k -= 1;
    }
    (ubar, qw)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::Method;
    use crate::design::{ControlOptions, KnotPlacement, control_motion};
    use crate::error::InsertProblem;

    /// A curve of `count` control points of degree `p` on `knots` (or uniform ones),
    /// with unequal weights.
    fn curve(p: usize, count: usize, knots: Option<Vec<f64>>) -> BSplineCurve {
        let knots = match knots {
            Some(k) => KnotVector::try_new(k, p, count).unwrap(),
            None => KnotVector::clamped_uniform(p, count).unwrap(),
        };
        let points = (0..count)
            .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.61).sin() + 0.2 * r as f64))
            .collect();
        let weights = (0..count)
            .map(|i| 1.0 + 0.7 * (i as f64 * 1.3).cos().abs())
            .collect();
        BSplineCurve::new(knots, points, Some(weights)).unwrap()
    }

    /// `N_(i,p)(u)` for every `i`, by the Cox-de Boor recursion over the whole knot
    /// vector (0/0 = 0), with `u = 1` in the last non-empty span: an evaluation that
    /// shares nothing with A2.2 or A5.1.
    fn dense_basis(knots: &[f64], p: usize, u: f64) -> Vec<f64> {
        let m = knots.len() - 1;
        let last = (0..m).rev().find(|&i| knots[i] < knots[i + 1]).unwrap();
        let mut n: Vec<f64> = (0..m)
            .map(|i| {
                let inside = knots[i] <= u && u < knots[i + 1];
                f64::from(u8::from(inside || (u == 1.0 && i == last)))
            })
            .collect();
        for d in 1..=p {
            let ratio = |num: f64, den: f64| if den == 0.0 { 0.0 } else { num / den };
            n = (0..m - d)
                .map(|i| {
                    ratio(u - knots[i], knots[i + d] - knots[i]) * n[i]
                        + ratio(knots[i + d + 1] - u, knots[i + d + 1] - knots[i + 1]) * n[i + 1]
                })
                .collect();
        }
        n
    }

    /// `C(u)` by the dense basis.
    fn dense_point(c: &BSplineCurve, u: f64) -> Point8 {
        let n = dense_basis(c.knots().as_slice(), c.degree(), u);
        let (mut num, mut den) = (Point8::zeros(), 0.0);
        for (i, (x, w)) in c.control_points().iter().zip(c.weights()).enumerate() {
            num += x * (w * n[i]);
            den += w * n[i];
        }
        num / den
    }

    fn grid() -> impl Iterator<Item = f64> {
        (0..=200).map(|z| z as f64 / 200.0)
    }

    #[test]
    fn refined_curve_is_the_old_one_by_the_dense_basis() {
        for p in 1..=5 {
            let c = curve(p, p + 4, None);
            let refined = c
                .insert_knots(&[0.13, 0.45, 0.45, 0.77, 0.999])
                .unwrap_or_else(|e| {
                    // degree 1 allows a knot once
                    assert!(p == 1, "{e}");
                    c.insert_knots(&[0.13, 0.45, 0.77, 0.999]).unwrap()
                });
            for u in grid() {
                let (a, b) = (dense_point(&c, u), dense_point(&refined, u));
                assert!((a - b).amax() < 1e-12, "p = {p}, u = {u}");
                assert!((refined.point(u) - a).amax() < 1e-12, "p = {p}, u = {u}");
            }
        }
    }

    #[test]
    fn one_insertion_is_boehms_formula() {
        // Q_i = a_i P_i + (1 - a_i) P_(i-1), a_i = (u - u_i) / (u_(i+p) - u_i) on
        // k-p+1..=k, 1 before, 0 after; on the homogeneous points.
        let c = curve(
            3,
            7,
            Some(vec![0., 0., 0., 0., 0.2, 0.45, 0.45, 1., 1., 1., 1.]),
        );
        for u in [0.1, 0.2, 0.3, 0.45, 0.6] {
            let refined = c.insert_knots(&[u]).unwrap();
            let (knots, p) = (c.knots().as_slice(), 3);
            let k = (0..knots.len() - 1)
                .find(|&i| knots[i] <= u && u < knots[i + 1])
                .unwrap();
            let h: Vec<Homogeneous> = c
                .control_points()
                .iter()
                .zip(c.weights())
                .map(|(x, &w)| (x * w).push(w))
                .collect();
            for i in 0..=h.len() {
                let a = if i + p <= k {
                    1.0
                } else if i > k {
                    0.0
                } else {
                    (u - knots[i]) / (knots[i + p] - knots[i])
                };
                let expected = if i == 0 {
                    h[0]
                } else if i == h.len() {
                    h[i - 1]
                } else {
                    h[i] * a + h[i - 1] * (1.0 - a)
                };
                let w = refined.weights()[i];
                let got = (refined.control_points()[i] * w).push(w);
                assert!((got - expected).amax() < 1e-14, "u = {u}, Q_{i}");
            }
        }
    }

    #[test]
    fn knots_are_the_old_ones_with_the_values_added() {
        let c = curve(3, 6, None);
        let values = [0.9, 1.0 / 3.0, 0.1, 0.1];
        let refined = c.insert_knots(&values).unwrap();
        let mut expected = c.knots().as_slice().to_vec();
        expected.extend(values);
        expected.sort_by(f64::total_cmp);
        assert_eq!(refined.knots().as_slice(), &expected[..]);
        assert_eq!(refined.control_points().len(), 6 + values.len());
        assert_eq!(refined.weights().len(), 6 + values.len());
    }

    #[test]
    fn repeated_insertion_agrees_with_one_call() {
        let c = curve(4, 7, None);
        let once = c.insert_knots(&[0.4, 0.4, 0.4]).unwrap();
        let mut stepwise = c.clone();
        for _ in 0..3 {
            stepwise = stepwise.insert_knots(&[0.4]).unwrap();
        }
        assert_eq!(once.knots(), stepwise.knots());
        for (a, b) in once.control_points().iter().zip(stepwise.control_points()) {
            assert!((a - b).amax() < 1e-13);
        }
    }

    #[test]
    fn one_sweep_agrees_with_one_value_at_a_time() {
        // A5.4 over many values against A5.1 value by value, with repeats and values
        // on existing knots, at both ends of the range
        for p in 1..=5 {
            let c = curve(p, 3 * p + 4, None);
            let mut values: Vec<f64> = (1..40).map(|i| (i as f64 * 0.618).fract()).collect();
            values.extend([1e-9, 1.0 - 1e-9]);
            if p > 1 {
                // 0.5 is a knot already
                values.extend([0.3, 0.3, 0.5]);
            }
            let swept = c.insert_knots(&values).unwrap();
            let mut stepwise = c.clone();
            for v in &values {
                stepwise = stepwise.insert_knots(&[*v]).unwrap();
            }
            assert_eq!(swept.knots(), stepwise.knots(), "p = {p}");
            for (x, y) in swept.control_points().iter().zip(stepwise.control_points()) {
                assert!((x - y).amax() < 1e-12, "p = {p}");
            }
            for (x, y) in swept.weights().iter().zip(stepwise.weights()) {
                assert!((x - y).abs() < 1e-12, "p = {p}");
            }
            for u in grid() {
                assert!(
                    (swept.point(u) - dense_point(&c, u)).amax() < 1e-12,
                    "p = {p}"
                );
            }
        }
    }

    #[test]
    fn a_knot_of_multiplicity_p_makes_the_curve_pass_through_a_control_point() {
        let p = 3;
        let c = curve(p, 6, None);
        let u = 0.37;
        let refined = c.insert_knots(&[u; 3]).unwrap();
        // with u_(k-p+1) = .. = u_k = u, C(u) = P_(k-p)
        let k = refined
            .knots()
            .as_slice()
            .iter()
            .rposition(|&x| x == u)
            .unwrap();
        let point = refined.control_points()[k - p];
        assert!((point - c.point(u)).amax() < 1e-13);
    }

    #[test]
    fn multiplicity_is_limited_to_the_degree() {
        let c = curve(2, 5, Some(vec![0., 0., 0., 0.3, 0.6, 1., 1., 1.]));
        assert!(c.insert_knots(&[0.3]).is_ok());
        let e = c.insert_knots(&[0.5, 0.3, 0.3]).unwrap_err();
        assert!(
            matches!(
                e,
                MotionError::InsertKnot {
                    value: 0.3,
                    problem: InsertProblem::Multiplicity {
                        multiplicity: 3,
                        existing: 1,
                        max: 2
                    }
                }
            ),
            "{e}"
        );
        assert!(c.insert_knots(&[0.5, 0.5]).is_ok());
        assert!(c.insert_knots(&[0.5, 0.5, 0.5]).is_err());
    }

    #[test]
    fn values_outside_the_open_interval_are_refused() {
        let c = curve(2, 4, None);
        for value in [0.0, 1.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
            let e = c.insert_knots(&[0.5, value]).unwrap_err();
            match e {
                MotionError::InsertKnot {
                    value: v,
                    problem: InsertProblem::Outside,
                } => assert!(v.to_bits() == value.to_bits()),
                other => panic!("{other}"),
            }
        }
        assert_eq!(c.insert_knots(&[]).unwrap(), c);
    }

    #[test]
    fn refined_motion_samples_the_same_matrices() {
        let poses: Vec<crate::Pose> = (0..7)
            .map(|k| {
                let a = 0.5 * k as f64;
                crate::Pose::try_from_xyzw(
                    [0.2 * a.sin(), 0.1, (a / 2.).sin(), (a / 2.).cos()],
                    [a.cos() * 3.0, a.sin(), 0.4 * a],
                )
                .unwrap()
            })
            .collect();
        for method in Method::ALL {
            let weights = Some(vec![1.0, 2.0, 0.5, 1.5, 1.0, 3.0, 0.8]);
            let m = control_motion(
                &poses,
                &ControlOptions {
                    degree: 3,
                    method,
                    radius: Some(4.0),
                    knots: KnotPlacement::Uniform,
                    weights,
                    align: false,
                    closed: false,
                },
            )
            .unwrap()
            .motion;
            let refined = m.insert_knots(&[0.05, 0.5, 0.5, 0.6, 0.93]).unwrap();
            assert_eq!(refined.curve().control_points().len(), 12);
            let (a, b) = (m.sample(1000).unwrap(), refined.sample(1000).unwrap());
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).amax() < 1e-12, "{method}");
            }
        }
    }

    /// A closed loop of degree `p` with `n` distinct control points on uneven
    /// breakpoints, the last `p` the loop sign times the first; unequal weights when
    /// `rational`.
    fn loop_curve(p: usize, n: usize, closure: Closure, rational: bool) -> BSplineCurve {
        let breakpoints: Vec<f64> = (0..n)
            .map(|j| (j as f64 + 0.35 * (j as f64 * 1.7).sin()) / n as f64)
            .collect();
        let knots = KnotVector::periodic(p, &breakpoints)
            .unwrap()
            .with_closure(closure)
            .unwrap();
        let mut points: Vec<Point8> = (0..n)
            .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.61).sin() + 0.2 * r as f64))
            .collect();
        let mut weights: Vec<f64> = (0..n)
            .map(|i| match rational {
                true => 1.0 + 0.7 * (i as f64 * 1.3).cos().abs(),
                false => 1.0,
            })
            .collect();
        for i in 0..p {
            points.push(points[i] * closure.sign());
            weights.push(weights[i]);
        }
        BSplineCurve::new(knots, points, Some(weights)).unwrap()
    }

    /// `C(u)` of a closed loop by the Cox-de Boor recursion over all its knots, which
    /// reach `p` past either end of `[0, 1]`, so `u = 1` needs no special span.
    fn dense_loop_point(c: &BSplineCurve, u: f64) -> Point8 {
        let n = dense_loop_basis(c.knots().as_slice(), c.degree(), u);
        let (mut num, mut den) = (Point8::zeros(), 0.0);
        for (i, (x, w)) in c.control_points().iter().zip(c.weights()).enumerate() {
            num += x * (w * n[i]);
            den += w * n[i];
        }
        num / den
    }

    /// Checks `refined` is `c` with `values` inserted into its loop: the same curve by
    /// an independent evaluation, the periodic knots of the merged breakpoints, the
    /// repeated control points exactly the loop sign times the first, and no seam.
    fn check_closed_refinement(
        c: &BSplineCurve,
        values: &[f64],
        refined: &BSplineCurve,
        what: &str,
    ) {
        let (p, n) = (c.degree(), c.knots().loop_count());
        let closure = c.knots().closure().unwrap();
        let s = closure.sign();
        let mut merged = c.knots().as_slice()[p..p + n].to_vec();
        merged.extend(values);
        merged.sort_by(f64::total_cmp);
        let want = KnotVector::periodic(p, &merged)
            .unwrap()
            .with_closure(closure)
            .unwrap();
        assert_eq!(refined.knots(), &want, "{what}");
        let n2 = n + values.len();
        assert_eq!(refined.control_points().len(), n2 + p, "{what}");
        for i in 0..p {
            assert_eq!(
                refined.control_points()[n2 + i],
                refined.control_points()[i] * s,
                "{what}"
            );
            assert_eq!(refined.weights()[n2 + i], refined.weights()[i], "{what}");
        }
        for u in grid() {
            let d = (refined.point(u) - dense_loop_point(c, u)).amax();
            assert!(d < 1e-12, "{what}, u = {u}: {d}");
        }
        let seam = (refined.point(1.0) - refined.point(0.0) * s).amax();
        assert!(seam < 1e-12, "{what}: seam {seam}");
        if p >= 2 {
            let slope = (refined.derivative(1.0) - refined.derivative(0.0) * s).amax();
            let scale = refined.derivative(0.0).amax().max(1.0);
            assert!(slope < 1e-11 * scale, "{what}: seam slope {slope}");
        }
        // before being set exactly, the unrolled insertion's repeated points were
        // already the loop sign times the first, to rounding
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let middle = unrolled_insertion(c, s, &sorted);
        let sign = Homogeneous::from_fn(|r, _| if r < 8 { s } else { 1.0 });
        for i in 0..p {
            let d = (middle[n2 + i].h - middle[i].h.component_mul(&sign)).amax();
            assert!(d < 1e-12, "{what}: repeated point {i} off by {d}");
        }
    }

    #[test]
    fn closed_loops_refine_to_the_periodic_curve_on_the_merged_breakpoints() {
        let sets: [&[f64]; 5] = [
            &[0.4321],
            &[0.0007],
            &[0.9993],
            &[0.0007, 0.123456, 0.4321, 0.77, 0.9993],
            &[0.9993, 0.31, 0.0007, 0.6],
        ];
        for p in 1..=5 {
            for n in [p + 1, p + 2, 7, 13, 30].into_iter().filter(|&n| n > p) {
                for closure in [Closure::Periodic, Closure::AntiPeriodic] {
                    for rational in [false, true] {
                        let c = loop_curve(p, n, closure, rational);
                        for values in sets {
                            let what = format!(
                                "p {p}, N {n}, {closure:?}, rational {rational}, {values:?}"
                            );
                            let refined = c.insert_knots(values).unwrap();
                            check_closed_refinement(&c, values, &refined, &what);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn closed_refinement_keeps_untouched_points_and_agrees_one_value_at_a_time() {
        let c = loop_curve(3, 12, Closure::AntiPeriodic, true);
        let values = [0.05, 0.52, 0.97];
        let swept = c.insert_knots(&values).unwrap();
        let mut stepwise = c.clone();
        for v in values {
            stepwise = stepwise.insert_knots(&[v]).unwrap();
        }
        assert_eq!(swept.knots(), stepwise.knots());
        for (a, b) in swept.control_points().iter().zip(stepwise.control_points()) {
            assert!((a - b).amax() < 1e-13);
        }
        // one value in the middle touches p points: the others keep their bits
        let one = c.insert_knots(&[0.52]).unwrap();
        let old = c.control_points();
        let new = one.control_points();
        let k = c.knots().as_slice().partition_point(|&x| x <= 0.52) - 1;
        assert_eq!(&new[..=k - 3], &old[..=k - 3]);
        assert_eq!(&new[k + 1..], &old[k..]);
        assert!(new[k - 2] != old[k - 2]);
    }

    #[test]
    fn one_closed_insertion_is_the_least_squares_refit_on_the_refined_knots() {
        // an independent reference: the old loop's homogeneous curve sampled densely
        // and fitted on the refined periodic knots (folded basis, SVD)
        use nalgebra::{DMatrix, DVector};
        for (p, n, closure) in [
            (1, 4, Closure::Periodic),
            (2, 5, Closure::AntiPeriodic),
            (3, 9, Closure::AntiPeriodic),
            (5, 6, Closure::Periodic),
        ] {
            let c = loop_curve(p, n, closure, true);
            for t in [0.011, 0.5005, 0.989] {
                let refined = c.insert_knots(&[t]).unwrap();
                let knots = refined.knots().as_slice();
                let (n2, s) = (n + 1, closure.sign());
                let params: Vec<f64> = (0..500).map(|k| (k as f64 + 0.5) / 500.0).collect();
                let basis = |u: f64| dense_loop_basis(knots, p, u);
                let fold = |sign: f64| {
                    DMatrix::from_fn(params.len(), n2, |r, i| {
                        let b = basis(params[r]);
                        b[i] + if i < p { sign * b[n2 + i] } else { 0.0 }
                    })
                };
                let (points_basis, weight_basis) =
                    (fold(s).svd(true, true), fold(1.0).svd(true, true));
                let old = |u: f64| {
                    let b = dense_loop_basis(c.knots().as_slice(), p, u);
                    c.control_points()
                        .iter()
                        .zip(c.weights())
                        .zip(b)
                        .fold(Homogeneous::zeros(), |acc, ((x, &w), b)| {
                            acc + (x * w).push(w) * b
                        })
                };
                let samples: Vec<Homogeneous> = params.iter().map(|&u| old(u)).collect();
                for r in 0..9 {
                    let rhs = DVector::from_fn(params.len(), |k, _| samples[k][r]);
                    let fit = match r {
                        8 => weight_basis.solve(&rhs, 1e-14),
                        _ => points_basis.solve(&rhs, 1e-14),
                    }
                    .unwrap();
                    for i in 0..n2 {
                        let w = refined.weights()[i];
                        let got = if r == 8 {
                            w
                        } else {
                            refined.control_points()[i][r] * w
                        };
                        let d = (got - fit[i]).abs();
                        assert!(d < 1e-10, "p {p}, t {t}, H_{i}[{r}]: {d}");
                    }
                }
            }
        }
    }

    /// Every `N_(i,p)(u)` on a closed loop's knots (the plain half-open recursion).
    fn dense_loop_basis(knots: &[f64], p: usize, u: f64) -> Vec<f64> {
        let mut n: Vec<f64> = (0..knots.len() - 1)
            .map(|i| f64::from(u8::from(knots[i] <= u && u < knots[i + 1])))
            .collect();
        for d in 1..=p {
            n = (0..n.len() - 1)
                .map(|i| {
                    (u - knots[i]) / (knots[i + d] - knots[i]) * n[i]
                        + (knots[i + d + 1] - u) / (knots[i + d + 1] - knots[i + 1]) * n[i + 1]
                })
                .collect();
        }
        n
    }

    #[test]
    fn closed_loops_refuse_repeated_knots_and_the_seam() {
        let c = loop_curve(3, 8, Closure::Periodic, true);
        let b = c.knots().as_slice()[3 + 2];
        let simple = |e: MotionError| match e {
            MotionError::InsertKnot {
                value,
                problem: InsertProblem::ClosedMultiplicity { existing, beside },
            } => (value, existing, beside),
            other => panic!("{other}"),
        };
        let (value, existing, beside) = simple(c.insert_knots(&[0.5, b]).unwrap_err());
        assert_eq!((value, existing), (b, true));
        let neighbours = &c.knots().as_slice()[3 + 1..=3 + 3];
        assert_eq!(
            beside,
            [(neighbours[0] + b) / 2.0, (b + neighbours[2]) / 2.0]
        );
        let e = c.insert_knots(&[b]).unwrap_err();
        assert!(
            e.to_string().contains("knots are simple")
                && e.to_string().contains("is a breakpoint already"),
            "{e}"
        );
        let (value, existing, _) = simple(c.insert_knots(&[0.3, 0.61, 0.3]).unwrap_err());
        assert_eq!((value, existing), (0.3, false));
        assert!(
            c.insert_knots(&[0.61, 0.61])
                .unwrap_err()
                .to_string()
                .contains("given more than once")
        );
        // 1e-17 is not 0, but one period on it rounds onto the seam's knot 1
        let (value, existing, _) = simple(c.insert_knots(&[1e-17]).unwrap_err());
        assert_eq!((value, existing), (1e-17, true));
        for value in [0.0, 1.0, -0.25, 1.5, f64::NAN] {
            let e = c.insert_knots(&[0.5, value]).unwrap_err();
            assert!(
                matches!(
                    e,
                    MotionError::InsertKnot {
                        problem: InsertProblem::Outside,
                        ..
                    }
                ),
                "{e}"
            );
        }
        assert_eq!(c.insert_knots(&[]).unwrap(), c);
        // the last double below 1: its copy a period on rounds to 2, the unrolled end
        let last = 1.0 - f64::EPSILON / 2.0;
        let refined = c.insert_knots(&[last]).unwrap();
        check_closed_refinement(&c, &[last], &refined, "1 - 2^-53");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        #[test]
        fn any_insertion_keeps_the_curve(
            p in 1usize..=6,
            extra in 0usize..5,
            values in proptest::collection::vec(0.001f64..0.999, 1..6),
        ) {
            let c = curve(p, p + 1 + extra, None);
            // keep the request within the multiplicity limit
            let mut kept: Vec<f64> = Vec::new();
            for v in values {
                let v = (v * 8.0).round() / 8.0; // hits existing knots now and then
                let existing = c.knots().as_slice().iter().filter(|&&k| k == v).count();
                if v > 0.0 && v < 1.0 && existing + kept.iter().filter(|&&k| k == v).count() < p {
                    kept.push(v);
                }
            }
            let refined = c.insert_knots(&kept).unwrap();
            prop_assert_eq!(refined.control_points().len(), c.control_points().len() + kept.len());
            for u in grid().step_by(7) {
                prop_assert!((refined.point(u) - dense_point(&c, u)).amax() < 1e-12);
            }
        }

        #[test]
        fn any_closed_insertion_keeps_the_loop(
            p in 1usize..=5,
            extra in 1usize..25,
            anti in proptest::bool::ANY,
            rational in proptest::bool::ANY,
            values in proptest::collection::vec(0.0001f64..0.9999, 1..8),
        ) {
            let closure = if anti { Closure::AntiPeriodic } else { Closure::Periodic };
            let c = loop_curve(p, p + extra, closure, rational);
            // distinct values off the breakpoints (simple knots)
            let mut kept: Vec<f64> = Vec::new();
            for v in values {
                let near = |x: &f64| (x - v).abs() < 1e-6;
                if !c.knots().as_slice().iter().any(near) && !kept.iter().any(near) {
                    kept.push(v);
                }
            }
            let refined = c.insert_knots(&kept).unwrap();
            check_closed_refinement(&c, &kept, &refined, &format!("{kept:?}"));
        }
    }
}
