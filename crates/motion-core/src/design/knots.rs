use std::fmt;

use crate::bspline::{KnotVector, check_params};
use crate::limits::MAX_DEGREE;
use crate::{KnotProblem, MotionError};

/// How the knots of a motion are placed (docs/math.md §4).
///
/// Written as on command lines (`uniform`, `average`, `v0,v1,...`), also in serde.
/// Fits default to [`Average`](Self::Average); the control-point job, which has no
/// data parameters, to [`Uniform`](Self::Uniform) and refuses `Average`.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum KnotPlacement {
    /// Clamped uniform.
    Uniform,
    /// Averaged from the data parameters: NURBS Book eq. 9.8 for interpolation, the
    /// symmetric form of eq. 9.68-9.69 for approximation.
    #[default]
    Average,
    /// The whole knot vector, given by the user (checked).
    Given(Vec<f64>),
}

impl fmt::Display for KnotPlacement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Uniform => f.write_str("uniform"),
            Self::Average => f.write_str("average"),
            Self::Given(k) => {
                for (i, v) in k.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{v}")?;
                }
                Ok(())
            }
        }
    }
}

impl From<KnotPlacement> for String {
    fn from(k: KnotPlacement) -> String {
        k.to_string()
    }
}

impl TryFrom<String> for KnotPlacement {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl std::str::FromStr for KnotPlacement {
    type Err = String;
    /// `uniform`, `average`, or comma-separated numbers `v0,v1,...`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "uniform" => Ok(Self::Uniform),
            "average" => Ok(Self::Average),
            _ => s
                .split(',')
                .enumerate()
                .map(|(i, v)| {
                    v.trim().parse::<f64>().map_err(|_| {
                        format!(
                            "knot {i} is `{}`: give uniform, average, or numbers v0,v1,...",
                            v.trim()
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Self::Given),
        }
    }
}

/// The knot vector for `control_points` control points of degree `degree` over the
/// data parameters `params` (`m + 1` of them).
///
/// ```
/// use motion_core::design::{KnotPlacement, place_knots};
/// // NURBS Book Ex. 9.1
/// let u = [0.0, 5.0 / 17.0, 9.0 / 17.0, 14.0 / 17.0, 1.0];
/// let knots = place_knots(&u, 3, 5, &KnotPlacement::Average).unwrap();
/// assert!((knots.as_slice()[4] - 28.0 / 51.0).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`KnotProblem::Shape`](crate::KnotProblem::Shape) for a degree outside
/// `1..=MAX_DEGREE` or `control_points <= degree`; for averaged knots
/// [`MotionError::ControlCountOutOfRange`] with more control points than parameters,
/// and [`MotionError::InvalidParameters`] for parameters that are not finite,
/// non-decreasing and within `[0, 1]`; the checks of [`KnotVector::try_new`] for given
/// knots.
pub fn place_knots(
    params: &[f64],
    degree: usize,
    control_points: usize,
    placement: &KnotPlacement,
) -> Result<KnotVector, MotionError> {
    match placement {
        KnotPlacement::Given(k) => Ok(KnotVector::try_new(k.clone(), degree, control_points)?),
        KnotPlacement::Uniform => Ok(KnotVector::clamped_uniform(degree, control_points)?),
        KnotPlacement::Average => averaged(params, degree, control_points),
    }
}

/// Knots averaged from the data parameters, after checking that the shape and the
/// parameters allow them.
fn averaged(
    params: &[f64],
    degree: usize,
    control_points: usize,
) -> Result<KnotVector, MotionError> {
    if degree == 0 || degree > MAX_DEGREE || control_points <= degree {
        return Err(KnotProblem::Shape {
            degree,
            control_points,
        }
        .into());
    }
    if control_points > params.len() {
        return Err(MotionError::ControlCountOutOfRange {
            ctrl: control_points,
            degree,
            poses: params.len(),
            min: degree + 1,
            max: params.len(),
        });
    }
    check_params(params)?;
    // from here 1 <= p < n + 1 <= m + 1: every index below is in range
    let p = degree;
    let n = control_points - 1;
    let m = params.len() - 1;
    let mut knots = vec![0.0; p + 1];
    if n == m {
        // u_(j+p) = (1/p) sum_(i=j)^(j+p-1) ubar_i, as a sliding window
        let mut sum: f64 = params[1..p].iter().sum();
        knots.extend((1..=n - p).map(|j| {
            sum += params[j + p - 1];
            let v = sum / p as f64;
            sum -= params[j];
            v
        }));
    } else {
        let d = m as f64 / (n - p + 1) as f64;
        knots.extend((1..=n - p).map(|j| {
            let jd = j as f64 * d;
            let i = (jd.floor() as usize).min(m - 1);
            let a = jd - i as f64;
            (1.0 - a) * params[i] + a * params[i + 1]
        }));
    }
    knots.extend(std::iter::repeat_n(1.0, p + 1));
    Ok(KnotVector::try_new(knots, degree, control_points)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nurbs_book_example_9_1_knots() {
        let u = [0.0, 5.0 / 17.0, 9.0 / 17.0, 14.0 / 17.0, 1.0];
        let k = place_knots(&u, 3, 5, &KnotPlacement::Average).unwrap();
        let expected = [0., 0., 0., 0., 28. / 51., 1., 1., 1., 1.];
        for (a, b) in k.as_slice().iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn averaged_approximation_knots_are_uniform_for_uniform_parameters() {
        let m = 20;
        let u: Vec<f64> = (0..=m).map(|k| k as f64 / m as f64).collect();
        let k = place_knots(&u, 3, 8, &KnotPlacement::Average).unwrap();
        let uniform = KnotVector::clamped_uniform(3, 8).unwrap();
        for (a, b) in k.as_slice().iter().zip(uniform.as_slice()) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    #[test]
    fn averaged_approximation_knots_are_symmetric() {
        // parameters symmetric about 1/2 give knots symmetric about 1/2
        let u = [0.0, 0.05, 0.2, 0.45, 0.55, 0.8, 0.95, 1.0];
        let k = place_knots(&u, 2, 5, &KnotPlacement::Average).unwrap();
        let s = k.as_slice();
        for i in 0..s.len() {
            assert!((s[i] + s[s.len() - 1 - i] - 1.0).abs() < 1e-14, "{s:?}");
        }
    }

    #[test]
    fn parses_placements() {
        assert_eq!(
            "average".parse::<KnotPlacement>(),
            Ok(KnotPlacement::Average)
        );
        assert_eq!(
            "0,0,1,1".parse::<KnotPlacement>(),
            Ok(KnotPlacement::Given(vec![0., 0., 1., 1.]))
        );
        assert!(
            "0,x,1"
                .parse::<KnotPlacement>()
                .unwrap_err()
                .contains("knot 1 is `x`")
        );
    }
}
