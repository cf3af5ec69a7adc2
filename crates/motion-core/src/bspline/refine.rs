//! Knot insertion (The NURBS Book, A5.1; A5.4 for several values in one sweep): more
//! control points, the same curve (docs/math.md §12).
//!
//! A rational curve is refined through its homogeneous control points
//! `(w_i P_i, w_i)` in R^9: insertion is linear there, so the refined homogeneous curve
//! is the old one, and so is its projection `C(u)` and the motion built on it.

use nalgebra::SVector;

use super::{BSplineCurve, KnotVector};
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
    /// # Errors
    ///
    /// [`MotionError::InsertKnot`] naming the first value that is not strictly inside
    /// `(0, 1)` ([`InsertProblem::Outside`]) or that would appear more often than the
    /// degree allows ([`InsertProblem::Multiplicity`]); nothing is inserted then.
    pub fn insert_knots(&self, values: &[f64]) -> Result<BSplineCurve, MotionError> {
        if let Some(&value) = values.iter().find(|u| !(**u > 0.0 && **u < 1.0)) {
            return Err(MotionError::InsertKnot {
                value,
                problem: InsertProblem::Outside,
            });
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
    }
}
