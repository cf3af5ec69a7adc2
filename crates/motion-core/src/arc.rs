//! Frames at equal arc length (docs/math.md §16): the length of the body origin's path
//! by Gauss-Legendre quadrature of `|t'(u)|` per knot span, and its inverse `u(s)` by
//! safeguarded Newton; for a motion that does not translate, the rotation angle
//! (`|omega(u)|` integrated) instead.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{DerivativeOrder, Motion, MotionError};

/// Frames per parallel work item of [`ArcTable::parameters`].
const CHUNK: usize = 4096;

/// Gauss-Legendre points per piece.
const NODES: usize = 10;

/// Bisections of a knot span at most: beyond, a piece is kept as it is (only a kink of
/// `|t'|` where the body stops needs that many).
const MAX_DEPTH: u32 = 40;

/// The quadrature's error allowed, as a fraction of the whole length.
const QUADRATURE_TOLERANCE: f64 = 1e-14;

/// `u(s)` is solved to this fraction of the whole length.
const INVERSE_TOLERANCE: f64 = 1e-13;

/// A path shorter than this fraction of the motion's size (1 or its largest
/// translation, whichever is larger) counts as no translation; a rotation angle below
/// it (radians) as no turn.
const NEGLIGIBLE: f64 = 1e-12;

/// How frames are spaced along a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Spacing {
    /// Equal steps of the curve parameter: `u = k / N`.
    #[default]
    Uniform,
    /// Equal steps of arc length along the body origin's path (equal rotation angle
    /// for a motion that only turns): constant speed.
    Arc,
}

impl Spacing {
    /// Both, in the order the command line lists them.
    pub const ALL: [Spacing; 2] = [Spacing::Uniform, Spacing::Arc];

    /// The name used on command lines: `uniform` or `arc`.
    pub fn name(self) -> &'static str {
        match self {
            Spacing::Uniform => "uniform",
            Spacing::Arc => "arc",
        }
    }
}

/// What an [`ArcTable`] measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArcMeasure {
    /// The length of the body origin's path, in the poses' unit of length.
    Path,
    /// The rotation angle swept, radians (a motion that does not translate).
    Angle,
}

/// One piece of a knot span: the speed as a Legendre series in `x` in `[-1, 1]`,
/// `u = a + half (x + 1)`, and the arc length up to its start. The length from the
/// start is also kept as a polynomial in `x` (monomials: Horner, no divisions, where
/// `u(s)` solves it a million times).
#[derive(Debug, Clone)]
struct Piece {
    a: f64,
    half: f64,
    start: f64,
    /// The speed's Legendre coefficients, per unit `u`.
    coefficients: [f64; NODES],
    /// `S(x) - start = sum_i m_i x^i`, zero at `x = -1`.
    monomials: [f64; NODES + 1],
}

impl Piece {
    /// The piece of `[a, b]` from the speeds at its Gauss points.
    fn fit(a: f64, b: f64, speeds: &[f64; NODES], rule: &Rule) -> Self {
        let mut coefficients = [0.0; NODES];
        for (j, (&x, &w)) in rule.nodes.iter().zip(&rule.weights).enumerate() {
            let mut p = [0.0; NODES];
            legendre(x, &mut p);
            for (k, c) in coefficients.iter_mut().enumerate() {
                *c += (2 * k + 1) as f64 / 2.0 * w * speeds[j] * p[k];
            }
        }
        let half = (b - a) / 2.0;
        // the speed in monomials of x, then integrated from -1
        let mut speed = [0.0; NODES];
        for (k, c) in coefficients.iter().enumerate() {
            for (j, m) in rule.legendre_monomials[k].iter().enumerate() {
                speed[j] += c * m;
            }
        }
        let mut monomials = [0.0; NODES + 1];
        for (j, v) in speed.iter().enumerate() {
            let m = half * v / (j + 1) as f64;
            monomials[j + 1] = m;
            // minus the value at x = -1: (-1)^(j+1) m
            monomials[0] += if j % 2 == 0 { m } else { -m };
        }
        Self {
            a,
            half,
            start: 0.0,
            coefficients,
            monomials,
        }
    }

    /// The length of the whole piece (the Gauss-Legendre sum).
    fn length(&self) -> f64 {
        2.0 * self.half * self.coefficients[0]
    }

    /// The length from the piece's start to `x`, and the speed there per unit `x`.
    fn partial(&self, x: f64) -> (f64, f64) {
        let (value, slope, _) = self.partial_curved(x);
        (value, slope)
    }

    /// [`partial`](Self::partial) and half the second derivative per unit `x`.
    fn partial_curved(&self, x: f64) -> (f64, f64, f64) {
        let m = &self.monomials;
        let (mut value, mut slope, mut curvature) = (m[NODES], 0.0, 0.0);
        for i in (0..NODES).rev() {
            curvature = curvature * x + slope;
            slope = slope * x + value;
            value = value * x + m[i];
        }
        (value, slope, curvature)
    }
}

/// `P_0(x)..P_{NODES-1}(x)`.
fn legendre(x: f64, p: &mut [f64; NODES]) {
    p[0] = 1.0;
    p[1] = x;
    for k in 1..NODES - 1 {
        p[k + 1] = ((2 * k + 1) as f64 * x * p[k] - k as f64 * p[k - 1]) / (k + 1) as f64;
    }
}

/// Gauss-Legendre points and weights on `[-1, 1]`.
struct Rule {
    nodes: [f64; NODES],
    weights: [f64; NODES],
    /// `P_k(x) = sum_j legendre_monomials[k][j] x^j`.
    legendre_monomials: [[f64; NODES]; NODES],
}

impl Rule {
    /// The roots of `P_n` by Newton from Chebyshev guesses (converged to rounding).
    fn new() -> Self {
        let n = NODES;
        let mut nodes = [0.0; NODES];
        let mut weights = [0.0; NODES];
        for i in 0..n {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 1..n {
                    let p2 = ((2 * k + 1) as f64 * x * p1 - k as f64 * p0) / (k + 1) as f64;
                    (p0, p1) = (p1, p2);
                }
                derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            nodes[i] = x;
            weights[i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
        }
        // (k + 1) P_{k+1} = (2k + 1) x P_k - k P_{k-1}
        let mut legendre_monomials = [[0.0; NODES]; NODES];
        legendre_monomials[0][0] = 1.0;
        legendre_monomials[1][1] = 1.0;
        for k in 1..n - 1 {
            for j in 0..n {
                let shifted = if j > 0 {
                    legendre_monomials[k][j - 1]
                } else {
                    0.0
                };
                legendre_monomials[k + 1][j] = ((2 * k + 1) as f64 * shifted
                    - k as f64 * legendre_monomials[k - 1][j])
                    / (k + 1) as f64;
            }
        }
        Self {
            nodes,
            weights,
            legendre_monomials,
        }
    }
}

/// A motion's arc length as a function of `u`, and its inverse (docs/math.md §16).
///
/// ```
/// use motion_core::{Pose, Method};
/// use motion_core::arc::ArcMeasure;
/// use motion_core::design::{ControlOptions, control_motion};
/// let at = |x: f64| Pose::try_from_xyzw([0., 0., 0., 1.], [x, 0., 0.]).unwrap();
/// // a straight line, fast at the start: x(u) = 4 u - u^2 from 0 to 3
/// let motion = control_motion(&[at(0.), at(2.), at(3.)], &ControlOptions { degree: 2, method: Method::DualQuat, radius: Some(1.0), ..Default::default() }).unwrap().motion;
/// let table = motion.arc_table().unwrap();
/// assert_eq!(table.measure(), ArcMeasure::Path);
/// assert!((table.length() - 3.0).abs() < 1e-12);
/// let us = table.parameters(3).unwrap();
/// let x = motion.pose_at(us[1]).unwrap().translation().x;
/// assert!((x - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct ArcTable {
    pieces: Vec<Piece>,
    length: f64,
    measure: ArcMeasure,
}

impl ArcTable {
    /// The table of `motion`.
    ///
    /// # Errors
    /// [`MotionError::NoArcLength`] for a motion that neither moves nor turns,
    /// [`MotionError::VanishingRealPart`] where its rotation is undefined.
    pub fn new(motion: &Motion) -> Result<Self, MotionError> {
        let rule = Rule::new();
        let knots = motion.curve().knots().as_slice();
        let spans: Vec<(f64, f64)> = knots
            .windows(2)
            .map(|w| (w[0], w[1]))
            .filter(|&(a, b)| b > a && a >= 0.0 && b <= 1.0)
            .collect();
        // a first estimate of both measures, one rule per span, to choose and scale
        let rough: Vec<(f64, f64, f64)> = spans
            .par_iter()
            .map(|&(a, b)| {
                let mut sum = (0.0, 0.0, 0.0);
                for (&x, &w) in rule.nodes.iter().zip(&rule.weights) {
                    let u = a + (b - a) / 2.0 * (x + 1.0);
                    let f = motion.frame_at(u, DerivativeOrder::Velocity)?;
                    let v = f.velocity.unwrap_or_default();
                    sum.0 += w * (b - a) / 2.0 * v.linear.norm();
                    sum.1 += w * (b - a) / 2.0 * v.angular.norm();
                    sum.2 = f64::max(sum.2, f.pose.translation().norm());
                }
                Ok(sum)
            })
            .collect::<Result<_, MotionError>>()?;
        let path: f64 = rough.iter().map(|r| r.0).sum();
        let angle: f64 = rough.iter().map(|r| r.1).sum();
        let size = rough.iter().map(|r| r.2).fold(1.0, f64::max);
        let measure = if path > NEGLIGIBLE * size {
            ArcMeasure::Path
        } else if angle > NEGLIGIBLE {
            ArcMeasure::Angle
        } else {
            return Err(MotionError::NoArcLength {
                length: path,
                angle,
            });
        };
        let estimate = match measure {
            ArcMeasure::Path => path,
            ArcMeasure::Angle => angle,
        };
        let speed = |u: f64| -> Result<f64, MotionError> {
            let v = motion.velocity_at(u)?;
            Ok(match measure {
                ArcMeasure::Path => v.linear.norm(),
                ArcMeasure::Angle => v.angular.norm(),
            })
        };
        let fit = |a: f64, b: f64| -> Result<Piece, MotionError> {
            let mut speeds = [0.0; NODES];
            for (s, &x) in speeds.iter_mut().zip(&rule.nodes) {
                *s = speed(a + (b - a) / 2.0 * (x + 1.0))?;
            }
            Ok(Piece::fit(a, b, &speeds, &rule))
        };
        // per unit u of the span, so the errors of all pieces add to the tolerance
        let tolerance = QUADRATURE_TOLERANCE * estimate;
        let per_span: Vec<Vec<Piece>> = spans
            .par_iter()
            .map(|&(a, b)| {
                let mut pieces = Vec::new();
                let mut stack = vec![(fit(a, b)?, 0u32)];
                while let Some((piece, depth)) = stack.pop() {
                    let (a, b) = (piece.a, piece.a + 2.0 * piece.half);
                    let mid = a + piece.half;
                    let (left, right) = (fit(a, mid)?, fit(mid, b)?);
                    let whole = (left.length() + right.length() - piece.length()).abs();
                    let partial = (piece.partial(0.0).0 - left.length()).abs();
                    if whole + partial <= tolerance * (b - a) || depth >= MAX_DEPTH {
                        // the halves, each more accurate than the piece that passed
                        pieces.push(left);
                        pieces.push(right);
                    } else {
                        // right pushed first: pieces come out in order of u
                        stack.push((right, depth + 1));
                        stack.push((left, depth + 1));
                    }
                }
                Ok(pieces)
            })
            .collect::<Result<_, MotionError>>()?;
        let mut pieces: Vec<Piece> = per_span.into_iter().flatten().collect();
        let mut length = 0.0;
        for p in &mut pieces {
            p.start = length;
            length += p.length();
        }
        Ok(Self {
            pieces,
            length,
            measure,
        })
    }

    /// The whole length `L`: of the path, or the angle in radians.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// How many pieces the quadrature cut the knot spans into.
    pub fn pieces(&self) -> usize {
        self.pieces.len()
    }

    /// What the table measures.
    pub fn measure(&self) -> ArcMeasure {
        self.measure
    }

    /// The arc length from `u = 0` to `u` (clamped to `[0, 1]`).
    pub fn length_at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let i = self.pieces.partition_point(|p| p.a <= u).saturating_sub(1);
        match self.pieces.get(i) {
            Some(p) => p.start + p.partial(((u - p.a) / p.half - 1.0).clamp(-1.0, 1.0)).0,
            None => 0.0,
        }
    }

    /// The parameter `u` where the arc length reaches `s` (clamped to `[0, L]`): Newton
    /// on the piece's length, kept inside its bracket by bisection, to `1e-13 L`.
    pub fn parameter_at(&self, s: f64) -> f64 {
        if !(s > 0.0) {
            return 0.0;
        }
        if s >= self.length {
            return 1.0;
        }
        let i = self
            .pieces
            .partition_point(|p| p.start <= s)
            .saturating_sub(1);
        self.solve(i, s, None).0
    }

    /// `u(s)` in piece `i`, whose length range holds `s`, from `guess` (in `x`) or the
    /// linear guess; with the solution's `x` and the slope there.
    fn solve(&self, i: usize, s: f64, guess: Option<f64>) -> (f64, f64, f64) {
        let Some(p) = self.pieces.get(i) else {
            return (0.0, -1.0, 0.0);
        };
        let target = s - p.start;
        let tolerance = INVERSE_TOLERANCE * self.length;
        let (mut lo, mut hi) = (-1.0_f64, 1.0_f64);
        // the linear guess
        let mut x = match (guess, p.length() > 0.0) {
            (Some(g), _) => g.clamp(-1.0, 1.0),
            (None, true) => (2.0 * target / p.length() - 1.0).clamp(-1.0, 1.0),
            (None, false) => 0.0,
        };
        let mut slope = 0.0;
        for _ in 0..100 {
            let (value, curvature);
            (value, slope, curvature) = p.partial_curved(x);
            let f = value - target;
            if f.abs() <= tolerance {
                break;
            }
            if f < 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            let newton = x - f / slope;
            let inside = slope > 0.0 && newton > lo && newton < hi;
            x = match inside {
                true => newton,
                false => (lo + hi) / 2.0,
            };
            // a short step from a close guess: its residual, |S''| step^2 / 2 to the
            // next order, is known without evaluating again
            let step = f / slope;
            if inside && step.abs() < 1e-3 && curvature.abs() * step * step <= tolerance / 8.0 {
                break;
            }
            if hi - lo <= f64::EPSILON {
                break;
            }
        }
        ((p.a + p.half * (x + 1.0)).clamp(0.0, 1.0), x, slope)
    }

    /// The parameters of `resolution + 1` frames at `s_k = k L / resolution`, from
    /// `u = 0` to `u = 1`, computed in parallel.
    ///
    /// # Errors
    /// [`MotionError::InvalidResolution`] as for [`Motion::sample`].
    pub fn parameters(&self, resolution: usize) -> Result<Vec<f64>, MotionError> {
        crate::check_resolution(resolution)?;
        let n = resolution as f64;
        let mut us = vec![0.0; resolution + 1];
        // sorted targets: one search per chunk, then the pieces walked in order
        us.par_chunks_mut(CHUNK).enumerate().for_each(|(c, chunk)| {
            // the piece, and the last solution in it: the next guess steps on by the
            // slope there (one Newton step fewer than the linear guess)
            let mut last: Option<(usize, f64, f64, f64)> = None;
            for (j, u) in chunk.iter_mut().enumerate() {
                let k = c * CHUNK + j;
                let s = k as f64 * self.length / n;
                *u = match k {
                    0 => 0.0,
                    k if k == resolution => 1.0,
                    _ if !(s < self.length) => 1.0,
                    _ => {
                        let mut at = match last {
                            Some((at, ..)) => at,
                            None => self
                                .pieces
                                .partition_point(|p| p.start <= s)
                                .saturating_sub(1),
                        };
                        while self.pieces.get(at + 1).is_some_and(|p| p.start <= s) {
                            at += 1;
                        }
                        let guess = last
                            .filter(|&(piece, _, _, slope)| piece == at && slope > 0.0)
                            .map(|(_, x, previous, slope)| x + (s - previous) / slope);
                        let (u, x, slope) = self.solve(at, s, guess);
                        last = Some((at, x, s, slope));
                        u
                    }
                };
            }
        });
        Ok(us)
    }
}

impl Motion {
    /// The arc-length table of the motion (docs/math.md §16).
    ///
    /// # Errors
    /// As [`ArcTable::new`].
    pub fn arc_table(&self) -> Result<ArcTable, MotionError> {
        ArcTable::new(self)
    }

    /// The parameters `u_0 = 0 .. u_N = 1` of `resolution + 1` frames spaced as asked:
    /// `k / N`, or at equal arc length.
    ///
    /// # Errors
    /// [`MotionError::InvalidResolution`]; for [`Spacing::Arc`], those of
    /// [`ArcTable::new`].
    pub fn spaced_parameters(
        &self,
        resolution: usize,
        spacing: Spacing,
    ) -> Result<Vec<f64>, MotionError> {
        match spacing {
            Spacing::Uniform => {
                crate::check_resolution(resolution)?;
                let n = resolution as f64;
                Ok((0..=resolution)
                    .map(|k| match k {
                        k if k == resolution => 1.0,
                        k => k as f64 / n,
                    })
                    .collect())
            }
            Spacing::Arc => self.arc_table()?.parameters(resolution),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pose;
    use crate::bspline::BSplineCurve;
    use crate::design::{ControlOptions, FitOptions, control_motion, fit};
    use crate::space::Method;
    use nalgebra::{UnitQuaternion, Vector3};
    use std::f64::consts::PI;

    fn control(poses: &[Pose], degree: usize) -> Motion {
        control_motion(
            poses,
            &ControlOptions {
                degree,
                method: Method::DualQuat,
                radius: Some(1.0),
                ..Default::default()
            },
        )
        .unwrap()
        .motion
    }

    fn about_z(angle: f64, t: Vector3<f64>) -> Pose {
        Pose::new(UnitQuaternion::from_euler_angles(0.0, 0.0, angle), t)
    }

    /// The length from `u0` to `u1` as polylines of `m` and `2m` chords, extrapolated
    /// (Richardson): independent of the table.
    fn polyline(motion: &Motion, u0: f64, u1: f64, m: usize) -> f64 {
        let chords = |m: usize| {
            let points: Vec<Vector3<f64>> = (0..=m)
                .map(|i| {
                    let u = u0 + (u1 - u0) * i as f64 / m as f64;
                    *motion.pose_at(u).unwrap().translation()
                })
                .collect();
            points.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>()
        };
        (4.0 * chords(2 * m) - chords(m)) / 3.0
    }

    #[test]
    fn gauss_legendre_integrates_degree_19_exactly() {
        let rule = Rule::new();
        let sum: f64 = rule.weights.iter().sum();
        assert!((sum - 2.0).abs() < 1e-14);
        // int_{-1}^1 x^18 = 2 / 19
        let x18: f64 = rule
            .nodes
            .iter()
            .zip(&rule.weights)
            .map(|(x, w)| w * x.powi(18))
            .sum();
        assert!((x18 - 2.0 / 19.0).abs() < 1e-14, "{x18}");
    }

    #[test]
    fn straight_line_at_uneven_speed_gets_even_steps() {
        // the quadratic Bezier 0, 2, 3: x(u) = 4u - u^2, fast, then slow
        let at = |x: f64| Pose::new(UnitQuaternion::identity(), Vector3::new(x, 0.0, 0.0));
        let motion = control(&[at(0.0), at(2.0), at(3.0)], 2);
        let table = motion.arc_table().unwrap();
        assert_eq!(table.measure(), ArcMeasure::Path);
        assert!((table.length() - 3.0).abs() < 1e-12, "{}", table.length());
        let us = table.parameters(30).unwrap();
        for (k, &u) in us.iter().enumerate() {
            let x = motion.pose_at(u).unwrap().translation().x;
            assert!((x - k as f64 * 0.1).abs() < 1e-12, "frame {k}: x {x}");
        }
        // uniform u is not even here: the test could fail
        let x = motion.pose_at(0.5).unwrap().translation().x;
        assert!((x - 1.5).abs() > 0.1);
    }

    #[test]
    fn circle_has_length_two_pi_r_and_equal_angles() {
        let r = 2.5;
        let poses: Vec<Pose> = (0..4)
            .map(|k| {
                let angle = k as f64 * 2.0 * PI / 3.0;
                about_z(angle, Vector3::new(r * angle.cos(), r * angle.sin(), 0.0))
            })
            .collect();
        let motion = control(&poses, 1);
        let table = motion.arc_table().unwrap();
        assert!(
            (table.length() - 2.0 * PI * r).abs() < 1e-12 * 2.0 * PI * r,
            "{} against {}",
            table.length(),
            2.0 * PI * r
        );
        let n = 24;
        let us = table.parameters(n).unwrap();
        for (k, &u) in us.iter().enumerate() {
            let t = *motion.pose_at(u).unwrap().translation();
            assert!((t.norm() - r).abs() < 1e-12);
            let angle = t.y.atan2(t.x).rem_euclid(2.0 * PI);
            let want = (k as f64 * 2.0 * PI / n as f64).rem_euclid(2.0 * PI);
            let diff = (angle - want + PI).rem_euclid(2.0 * PI) - PI;
            assert!(diff.abs() < 1e-11, "frame {k}: angle {angle}, want {want}");
        }
    }

    #[test]
    fn steps_of_a_fit_are_equal_by_an_independent_integration() {
        let poses: Vec<Pose> = (0..12)
            .map(|k| {
                let s = k as f64 * 0.5;
                let q = UnitQuaternion::from_euler_angles(0.3 * s.sin(), 0.2 * s, 0.5 * s);
                Pose::new(q, Vector3::new(s.cos() * 3.0, s * s * 0.2, (2.0 * s).sin()))
            })
            .collect();
        for method in Method::ALL {
            let options = FitOptions {
                degree: 3,
                method,
                ..Default::default()
            };
            let motion = fit(&poses, None, &options).unwrap().motion;
            let table = motion.arc_table().unwrap();
            let total = polyline(&motion, 0.0, 1.0, 20_000);
            assert!(
                (table.length() - total).abs() < 1e-9 * total,
                "{method}: {} against {total}",
                table.length()
            );
            let n = 40;
            let us = table.parameters(n).unwrap();
            for (k, w) in us.windows(2).enumerate() {
                let step = polyline(&motion, w[0], w[1], 400);
                assert!(
                    (step - total / n as f64).abs() < 1e-9 * total,
                    "{method} step {k}: {step} against {}",
                    total / n as f64
                );
            }
        }
    }

    #[test]
    fn a_pure_rotation_is_spaced_by_angle() {
        let motion = control(&[Pose::identity(), about_z(PI / 2.0, Vector3::zeros())], 1);
        let table = motion.arc_table().unwrap();
        assert_eq!(table.measure(), ArcMeasure::Angle);
        assert!((table.length() - PI / 2.0).abs() < 1e-13);
        let us = table.parameters(9).unwrap();
        for (k, &u) in us.iter().enumerate() {
            let angle = motion.pose_at(u).unwrap().rotation().angle();
            assert!((angle - k as f64 * PI / 18.0).abs() < 1e-12, "frame {k}");
        }
    }

    #[test]
    fn a_motion_that_neither_moves_nor_turns_has_no_arc_length() {
        let space = Method::DualQuat.space(1.0).unwrap();
        let p = space.to_image(&Pose::identity());
        let curve = BSplineCurve::new(
            crate::bspline::KnotVector::clamped_uniform(1, 2).unwrap(),
            vec![p, p],
            None,
        )
        .unwrap();
        let motion = Motion::new(curve, space.as_ref(), 1.0);
        let e = motion.arc_table().unwrap_err();
        assert!(matches!(e, MotionError::NoArcLength { .. }), "{e}");
        assert!(e.to_string().contains("neither moves nor turns"));
        assert!(motion.spaced_parameters(4, Spacing::Uniform).is_ok());
    }

    #[test]
    fn uniform_spacing_is_k_over_n() {
        let at = |x: f64| Pose::new(UnitQuaternion::identity(), Vector3::new(x, 0.0, 0.0));
        let motion = control(&[at(0.0), at(1.0)], 1);
        let us = motion.spaced_parameters(4, Spacing::Uniform).unwrap();
        assert_eq!(us, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(motion.spaced_parameters(0, Spacing::Arc).is_err());
    }
}
