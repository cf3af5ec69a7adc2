use super::KnotVector;
use super::basis::{BasisValues, basis_derivatives, basis_functions};
use crate::error::WeightProblem;
use crate::{MotionError, Point8};

/// A rational B-spline curve in R^8:
/// `C(u) = sum w_i N_(i,p)(u) P_i / sum w_i N_(i,p)(u)` on a clamped knot vector.
///
/// ```
/// use motion_core::{Point8, bspline::{BSplineCurve, KnotVector}};
/// let knots = KnotVector::clamped_uniform(1, 2).unwrap();
/// let (a, b) = (Point8::repeat(0.0), Point8::repeat(2.0));
/// let curve = BSplineCurve::new(knots, vec![a, b], None).unwrap();
/// assert_eq!(curve.point(0.25), Point8::repeat(0.5));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineCurve {
    knots: KnotVector,
    points: Vec<Point8>,
    weights: Vec<f64>,
}

impl BSplineCurve {
    /// A curve from knots, control points and optional weights (default 1); one
    /// weight per control point, each positive and finite.
    ///
    /// # Errors
    /// [`MotionError::Knots`] with [`KnotProblem::Count`](crate::KnotProblem::Count)
    /// unless there is one control point per basis function of `knots`;
    /// [`MotionError::Weights`] unless there is one positive finite weight per control
    /// point.
    pub fn new(
        knots: KnotVector,
        points: Vec<Point8>,
        weights: Option<Vec<f64>>,
    ) -> Result<Self, MotionError> {
        let expected = knots.control_count();
        if points.len() != expected {
            return Err(crate::error::KnotProblem::Count {
                found: knots.as_slice().len(),
                expected: points.len() + knots.degree() + 1,
                control_points: points.len(),
                degree: knots.degree(),
            }
            .into());
        }
        let weights = match weights {
            None => vec![1.0; expected],
            Some(w) => {
                check_weights(&w, expected)?;
                w
            }
        };
        Ok(Self {
            knots,
            points,
            weights,
        })
    }

    /// The degree `p`.
    pub fn degree(&self) -> usize {
        self.knots.degree()
    }

    /// The knot vector.
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// The control points `P_0..P_n`.
    pub fn control_points(&self) -> &[Point8] {
        &self.points
    }

    /// The weights `w_0..w_n`.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The curve point `C(u)`, `u` clamped to `[0, 1]`.
    pub fn point(&self, u: f64) -> Point8 {
        let (numerator, denominator) = self.homogeneous(u.clamp(0.0, 1.0));
        numerator / denominator
    }

    /// The weighted sums `(sum w_i N_i P_i, sum w_i N_i)` at `u`.
    fn homogeneous(&self, u: f64) -> (Point8, f64) {
        let p = self.degree();
        let span = self.knots.find_span(u);
        let mut n: BasisValues = Default::default();
        basis_functions(span, u, p, self.knots.as_slice(), &mut n);
        let mut numerator = Point8::zeros();
        let mut denominator = 0.0;
        for (i, &b) in n[..=p].iter().enumerate() {
            let c = span - p + i;
            let bw = b * self.weights[c];
            numerator += self.points[c] * bw;
            denominator += bw;
        }
        (numerator, denominator)
    }

    /// The first derivative `C'(u)` (The NURBS Book, eq. 4.8), `u` clamped to `[0, 1]`.
    pub fn derivative(&self, u: f64) -> Point8 {
        let u = u.clamp(0.0, 1.0);
        let p = self.degree();
        let span = self.knots.find_span(u);
        let d = basis_derivatives(span, u, p, 1, self.knots.as_slice());
        let (mut a, mut a1, mut w, mut w1) = (Point8::zeros(), Point8::zeros(), 0.0, 0.0);
        for i in 0..=p {
            let c = span - p + i;
            let pw = self.points[c] * self.weights[c];
            a += pw * d[0][i];
            a1 += pw * d[1][i];
            w += self.weights[c] * d[0][i];
            w1 += self.weights[c] * d[1][i];
        }
        (a1 - (a / w) * w1) / w
    }
}

/// Checks one positive finite weight per control point (what
/// [`BSplineCurve::new`] requires).
///
/// # Errors
/// [`WeightProblem::Count`] when there are not `expected` weights,
/// [`WeightProblem::NotPositive`] for the first weight that is not positive and finite.
pub fn check_weights(weights: &[f64], expected: usize) -> Result<(), WeightProblem> {
    if weights.len() != expected {
        return Err(WeightProblem::Count {
            found: weights.len(),
            expected,
        });
    }
    match weights
        .iter()
        .enumerate()
        .find(|(_, w)| !(w.is_finite() && **w > 0.0))
    {
        Some((index, &value)) => Err(WeightProblem::NotPositive { index, value }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(weights: Option<Vec<f64>>) -> BSplineCurve {
        let knots = KnotVector::try_new(vec![0., 0., 0., 0.4, 1., 1., 1.], 2, 4).unwrap();
        let points = (0..4)
            .map(|i| Point8::from_fn(|r, _| ((i * 8 + r) as f64 * 0.37).sin()))
            .collect();
        BSplineCurve::new(knots, points, weights).unwrap()
    }

    #[test]
    fn ends_are_the_end_control_points() {
        let c = curve(Some(vec![1., 2., 0.5, 3.]));
        assert!((c.point(0.0) - c.control_points()[0]).amax() < 1e-15);
        assert!((c.point(1.0) - c.control_points()[3]).amax() < 1e-15);
    }

    #[test]
    fn derivative_matches_finite_differences() {
        let c = curve(Some(vec![1., 2., 0.5, 3.]));
        for &u in &[0.1, 0.3, 0.55, 0.9] {
            let h = 1e-6;
            let fd = (c.point(u + h) - c.point(u - h)) / (2.0 * h);
            assert!((c.derivative(u) - fd).amax() < 1e-7, "u = {u}");
        }
    }

    #[test]
    fn weights_are_checked() {
        let knots = KnotVector::clamped_uniform(1, 2).unwrap();
        let pts = vec![Point8::zeros(); 2];
        let err = BSplineCurve::new(knots.clone(), pts.clone(), Some(vec![1.0])).unwrap_err();
        assert!(matches!(
            err,
            MotionError::Weights(WeightProblem::Count {
                found: 1,
                expected: 2
            })
        ));
        let err = BSplineCurve::new(knots, pts, Some(vec![1.0, 0.0])).unwrap_err();
        assert!(matches!(
            err,
            MotionError::Weights(WeightProblem::NotPositive { index: 1, .. })
        ));
    }
}
