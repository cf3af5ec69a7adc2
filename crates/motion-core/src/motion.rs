//! A rational B-spline motion: a curve in an image space, mapped to SE(3).

use std::ops::Range;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DualQuaternion, Matrix4, Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;

use crate::bspline::basis::{BasisValues, Degree, Derivatives, Dynamic, basis_in, with_degree};
use crate::bspline::{BSplineCurve, Closure, Pieces, SpanFinder};
use crate::space::{ImageSpace, Method, Point8, quat};
use crate::{MAX_RESOLUTION, MotionError, Pose};

/// `|A|` below this fraction of the largest control point's makes the rotation undefined.
const VANISHING: f64 = 1e-9;

/// Frames per parallel work item when sampling.
const SAMPLE_CHUNK: usize = 4096;

/// A rigid-body motion: a rational B-spline curve `C(u)` in an image space, and the
/// rational map of docs/math.md §5 to SE(3). With `C(u)` in dual-quaternion
/// coordinates `(A, B)`, the pose at `u` has rotation `R(A/|A|)` and translation
/// `t = 2 vec(B A*) / (A . A)`: every body point moves on a rational curve of degree
/// `2p`.
///
/// The map is invariant to scaling `(A, B)`, so the motion evaluates the polynomial
/// curve of weighted control points `w_i L(P_i)` (`L` the space's linear map to
/// dual-quaternion coordinates): the rational denominator never changes the motion,
/// while the weights do, through the numerator.
///
/// ```
/// use motion_core::{Motion, Pose, Method};
/// use motion_core::design::{ControlOptions, control_motion};
/// let a = Pose::identity();
/// let b = Pose::try_from_xyzw([0., 0., 1., 1.], [2., 0., 0.]).unwrap();
/// let motion = control_motion(&[a, b], &ControlOptions { degree: 1, method: Method::DualQuat, radius: Some(1.0), ..Default::default() }).unwrap().motion;
/// let end = motion.pose_at(1.0).unwrap();
/// assert!(end.approx_eq(&b, 1e-12));
/// let frames = motion.sample(10).unwrap(); // 11 matrices at u = 0, 0.1, .., 1
/// assert_eq!(frames.len(), 11);
/// ```
#[derive(Debug, Clone)]
pub struct Motion {
    method: Method,
    radius: f64,
    curve: BSplineCurve,
    /// Control points of the homogeneous curve, `w_i L(P_i)` in dual-quaternion
    /// coordinates.
    homogeneous: Vec<Point8>,
    /// The homogeneous curve as polynomial pieces, built on the first dense sampling.
    pieces: OnceLock<Pieces>,
    /// `|A|` below which the rotation counts as undefined.
    vanishing: f64,
}

/// The velocity of a moving body at one instant, in world coordinates, per unit of the
/// curve parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Velocity {
    /// The velocity of the body's origin, `t'(u)`.
    pub linear: Vector3<f64>,
    /// The angular velocity `omega`, with `R'(u) = [omega]x R(u)`.
    pub angular: Vector3<f64>,
}

impl Velocity {
    /// Per second instead of per unit `u`, for a parameter `u = (tau - tau_0) / span`
    /// (time parameters, docs/math.md §9): divided by `span`.
    pub fn per_time(self, span: f64) -> Self {
        Self {
            linear: self.linear / span,
            angular: self.angular / span,
        }
    }

    /// In the body frame of `pose`: `R^T v` and `R^T omega` (docs/math.md §9).
    pub fn in_body(self, pose: &Pose) -> Self {
        let r = pose.rotation();
        Self {
            linear: r.inverse_transform_vector(&self.linear),
            angular: r.inverse_transform_vector(&self.angular),
        }
    }
}

/// The acceleration of a moving body at one instant, in world coordinates, per unit of
/// the curve parameter `u` squared (docs/math.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Acceleration {
    /// The acceleration of the body's origin, `t''(u)`.
    pub linear: Vector3<f64>,
    /// The angular acceleration `alpha = omega'(u)`.
    pub angular: Vector3<f64>,
}

impl Acceleration {
    /// Per second squared instead of per unit `u` squared, for a parameter
    /// `u = (tau - tau_0) / span`: divided by `span^2`.
    pub fn per_time(self, span: f64) -> Self {
        let s = 1.0 / (span * span);
        Self {
            linear: self.linear * s,
            angular: self.angular * s,
        }
    }

    /// In the body frame of `pose`: `R^T t''` (what an accelerometer sees before
    /// gravity) and `R^T alpha` (docs/math.md §9).
    pub fn in_body(self, pose: &Pose) -> Self {
        let r = pose.rotation();
        Self {
            linear: r.inverse_transform_vector(&self.linear),
            angular: r.inverse_transform_vector(&self.angular),
        }
    }
}

/// Which derivatives a sampled [`Frame`] carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum DerivativeOrder {
    /// The pose alone.
    #[default]
    Pose,
    /// The pose and its velocity.
    Velocity,
    /// The pose, its velocity and its acceleration.
    Acceleration,
}

/// One sampled frame of a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The curve parameter.
    pub u: f64,
    /// The pose of the body.
    pub pose: Pose,
    /// Its velocity, when asked for.
    pub velocity: Option<Velocity>,
    /// Its acceleration, when asked for.
    pub acceleration: Option<Acceleration>,
}

impl Frame {
    /// Derivatives per second instead of per unit `u`, for `u = (tau - tau_0) / span`.
    pub fn per_time(self, span: f64) -> Self {
        Self {
            velocity: self.velocity.map(|v| v.per_time(span)),
            acceleration: self.acceleration.map(|a| a.per_time(span)),
            ..self
        }
    }

    /// Derivatives in the body frame (`R^T` applied to all four vectors).
    pub fn in_body(self) -> Self {
        Self {
            velocity: self.velocity.map(|v| v.in_body(&self.pose)),
            acceleration: self.acceleration.map(|a| a.in_body(&self.pose)),
            ..self
        }
    }
}

impl Motion {
    /// The motion of `curve`, a curve in `space`. `radius` is recorded for output.
    pub fn new(curve: BSplineCurve, space: &dyn ImageSpace, radius: f64) -> Self {
        let homogeneous: Vec<Point8> = curve
            .control_points()
            .iter()
            .zip(curve.weights())
            .map(|(p, &w)| space.to_dual(p) * w)
            .collect();
        let scale = homogeneous
            .iter()
            .map(|h| h.fixed_rows::<4>(0).norm())
            .fold(0.0, f64::max);
        Self {
            method: space.method(),
            radius,
            curve,
            homogeneous,
            pieces: OnceLock::new(),
            vanishing: VANISHING * scale,
        }
    }

    /// The same motion on a finer knot vector: the knots `values` inserted into the
    /// curve (A5.1 on the homogeneous control points, docs/math.md §12), one more
    /// control point and weight per value. Every frame stays the same to rounding. A
    /// closed motion stays closed, with the same closure ([`BSplineCurve::insert_knots`]).
    ///
    /// ```
    /// use motion_core::{Motion, Pose, Method};
    /// use motion_core::design::{ControlOptions, control_motion};
    /// let b = Pose::try_from_xyzw([0., 0., 1., 1.], [2., 0., 0.]).unwrap();
    /// let c = Pose::try_from_xyzw([0., 1., 1., 1.], [2., 3., 0.]).unwrap();
    /// let motion = control_motion(&[Pose::identity(), b, c], &ControlOptions { degree: 2, method: Method::DualQuat, radius: Some(1.0), ..Default::default() }).unwrap().motion;
    /// let refined = motion.insert_knots(&[0.5]).unwrap();
    /// assert_eq!(refined.curve().control_points().len(), 4);
    /// assert!(refined.pose_at(0.3).unwrap().approx_eq(&motion.pose_at(0.3).unwrap(), 1e-12));
    /// ```
    ///
    /// # Errors
    ///
    /// [`MotionError::InsertKnot`] for a value outside `(0, 1)` or one that would appear
    /// more often than the degree; on a closed motion, whose knots are simple, for a
    /// value that is a breakpoint already or given twice.
    pub fn insert_knots(&self, values: &[f64]) -> Result<Self, MotionError> {
        let curve = self.curve.insert_knots(values)?;
        let space = self.method.space(self.radius)?;
        Ok(Self::new(curve, space.as_ref(), self.radius))
    }

    /// The same motion with control point `index` moved by the rigid displacement `by`
    /// (`p -> R p + tau`, world coordinates), its weight and every other control point
    /// kept: [`ImageSpace::displaced`], the product `M h` of docs/math.md §12. The
    /// control pose `index` becomes `by` after the old one exactly; `None` for an
    /// `index` past the last control point.
    ///
    /// ```
    /// use motion_core::{Motion, Pose, Method};
    /// use motion_core::design::{ControlOptions, control_motion};
    /// use motion_core::nalgebra::{UnitQuaternion, Vector3};
    /// let b = Pose::try_from_xyzw([0., 0., 1., 1.], [2., 0., 0.]).unwrap();
    /// let motion = control_motion(&[Pose::identity(), b], &ControlOptions { degree: 1, method: Method::Polar, radius: Some(3.0), ..Default::default() }).unwrap().motion;
    /// let up = Pose::new(UnitQuaternion::identity(), Vector3::new(0., 0., 1.));
    /// let moved = motion.with_control_displaced(1, &up).unwrap();
    /// let want = Pose::new(*b.rotation(), Vector3::new(2., 0., 1.));
    /// assert!(moved.control_poses()[1].unwrap().approx_eq(&want, 1e-12));
    /// assert!(moved.pose_at(1.0).unwrap().approx_eq(&want, 1e-12));
    /// assert!(motion.with_control_displaced(2, &up).is_none());
    /// ```
    /// On a closed motion `index` counts the loop's distinct control points, and the
    /// repeated copy moves with its original (times the loop sign, [`Closure`]), so the
    /// loop stays closed.
    pub fn with_control_displaced(&self, index: usize, by: &Pose) -> Option<Self> {
        let space = self.method.space(self.radius).ok()?;
        let mut points = self.curve.control_points().to_vec();
        let knots = self.curve.knots();
        if index >= knots.loop_count() {
            return None;
        }
        let point = points.get_mut(index)?;
        *point = space.displaced(point, by);
        let moved = *point;
        if let Some(copy) = points
            .get_mut(index + knots.loop_count())
            .filter(|_| knots.is_closed())
        {
            *copy = moved * self.closure().unwrap_or_default().sign();
        }
        let curve = BSplineCurve::new(
            self.curve.knots().clone(),
            points,
            Some(self.curve.weights().to_vec()),
        )
        .ok()?;
        Some(Self::new(curve, space.as_ref(), self.radius))
    }

    /// Whether the motion is a closed loop (periodic knots, docs/math.md §16): the
    /// frame at `u = 1` is the frame at `u = 0`, and so is every derivative up to
    /// `p - 1`.
    pub fn is_closed(&self) -> bool {
        self.curve.knots().is_closed()
    }

    /// How a closed motion's repeated control points repeat the first ones
    /// (docs/math.md §16): [`Closure::AntiPeriodic`] on a loop whose quaternions come
    /// back negated, as when the orientation turns once round; `None` for an open
    /// motion. Either way the motion returns to its first pose.
    pub fn closure(&self) -> Option<Closure> {
        self.curve.knots().closure()
    }

    /// The method of the image space.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The hyperspherical radius in effect.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The curve in image space: knots, control points (image coordinates) and weights.
    pub fn curve(&self) -> &BSplineCurve {
        &self.curve
    }

    /// The degree of the curve.
    pub fn degree(&self) -> usize {
        self.curve.degree()
    }

    /// The curve point at `u` in dual-quaternion coordinates, scaled by the rational
    /// denominator (the map to SE(3) ignores scale).
    ///
    /// # Errors
    /// [`MotionError::ParameterOutOfRange`] for `u` outside `[0, 1]` (or NaN).
    pub fn dual_at(&self, u: f64) -> Result<DualQuaternion<f64>, MotionError> {
        check_u(u)?;
        let span = self.curve.knots().find_span(u);
        let h = self.point_in_span(span, u);
        Ok(DualQuaternion::from_real_and_dual(quat(&h, 0), quat(&h, 1)))
    }

    /// The pose at `u` in `[0, 1]`.
    ///
    /// # Errors
    /// [`MotionError::ParameterOutOfRange`] for `u` outside `[0, 1]` (or NaN),
    /// [`MotionError::VanishingRealPart`] where the rotation is undefined.
    pub fn pose_at(&self, u: f64) -> Result<Pose, MotionError> {
        check_u(u)?;
        let span = self.curve.knots().find_span(u);
        self.pose_from(&self.point_in_span(span, u), u)
    }

    /// The 4x4 matrix `[[R, t], [0 0 0 1]]` at `u` in `[0, 1]`.
    ///
    /// # Errors
    /// As [`pose_at`](Self::pose_at).
    pub fn matrix_at(&self, u: f64) -> Result<Matrix4<f64>, MotionError> {
        Ok(self.pose_at(u)?.to_matrix())
    }

    /// The control points as poses, through the same rational map as the curve: for the
    /// control-point job, the (aligned) input poses; for a fit, where its control
    /// points sit in SE(3). `None` where a control point's rotation part vanishes.
    ///
    /// ```
    /// use motion_core::{Motion, Pose, Method};
    /// use motion_core::design::{ControlOptions, control_motion};
    /// let b = Pose::try_from_xyzw([0., 0., 1., 1.], [2., 0., 0.]).unwrap();
    /// let motion = control_motion(&[Pose::identity(), b], &ControlOptions { degree: 1, method: Method::Polar, radius: Some(3.0), ..Default::default() }).unwrap().motion;
    /// assert!(motion.control_poses()[1].unwrap().approx_eq(&b, 1e-12));
    /// ```
    /// On a closed motion, the loop's distinct control points only.
    pub fn control_poses(&self) -> Vec<Option<Pose>> {
        self.homogeneous[..self.curve.knots().loop_count()]
            .iter()
            .map(|h| self.pose_from(h, f64::NAN).ok())
            .collect()
    }

    /// The velocity at `u`: the linear velocity of the body origin and the angular
    /// velocity, per unit `u`, from the derivative basis functions (A2.3).
    ///
    /// ```
    /// use motion_core::{Motion, Pose, Method};
    /// use motion_core::design::{ControlOptions, control_motion};
    /// let b = Pose::try_from_xyzw([0., 0., 0., 1.], [2., 0., 0.]).unwrap();
    /// let motion = control_motion(&[Pose::identity(), b], &ControlOptions { degree: 1, method: Method::DualQuat, radius: Some(1.0), ..Default::default() }).unwrap().motion;
    /// let v = motion.velocity_at(0.5).unwrap();
    /// assert!((v.linear.x - 2.0).abs() < 1e-12 && v.angular.norm() < 1e-12);
    /// ```
    ///
    /// # Errors
    /// As [`pose_at`](Self::pose_at).
    pub fn velocity_at(&self, u: f64) -> Result<Velocity, MotionError> {
        Ok(self
            .frame_at(u, DerivativeOrder::Velocity)?
            .velocity
            .unwrap_or_default())
    }

    /// The acceleration at `u`: the linear acceleration `t''` of the body origin and the
    /// angular acceleration `alpha = omega'`, per unit `u` squared, from the second
    /// derivatives of the basis functions (docs/math.md §9). At a knot this is the
    /// right-hand limit (the left-hand one at `u = 1`): for degree `p <= 2` the
    /// acceleration jumps there.
    ///
    /// ```
    /// use motion_core::{Motion, Pose, Method};
    /// use motion_core::design::{ControlOptions, control_motion};
    /// let at = |x: f64, y: f64| Pose::try_from_xyzw([0., 0., 0., 1.], [x, y, 0.]).unwrap();
    /// // control points of the parabola t(u) = (2u, 4u^2, 0): t'' = (0, 8, 0)
    /// let motion = control_motion(&[at(0., 0.), at(1., 0.), at(2., 4.)], &ControlOptions { degree: 2, method: Method::DualQuat, radius: Some(1.0), ..Default::default() }).unwrap().motion;
    /// let a = motion.acceleration_at(0.3).unwrap();
    /// assert!((a.linear - motion_core::nalgebra::Vector3::new(0., 8., 0.)).amax() < 1e-12);
    /// ```
    ///
    /// # Errors
    /// [`MotionError::ParameterOutOfRange`] for `u` outside `[0, 1]`,
    /// [`MotionError::VanishingRealPart`] where the rotation is undefined.
    pub fn acceleration_at(&self, u: f64) -> Result<Acceleration, MotionError> {
        Ok(self
            .frame_at(u, DerivativeOrder::Acceleration)?
            .acceleration
            .unwrap_or_default())
    }

    /// The frame at `u` with the derivatives `order` asks for, per unit `u`, in world
    /// coordinates.
    ///
    /// # Errors
    /// As [`acceleration_at`](Self::acceleration_at).
    pub fn frame_at(&self, u: f64, order: DerivativeOrder) -> Result<Frame, MotionError> {
        check_u(u)?;
        let span = self.curve.knots().find_span(u);
        self.frame_in_span(Dynamic(self.degree()), span, u, order, None)
    }

    /// Frames at the parameters `us` (each in `[0, 1]`, in any order, repeats allowed),
    /// appended to `out` in the order of `us`, with the derivatives `order` asks for,
    /// computed in parallel. Nothing is allocated per frame; within a chunk the span
    /// search walks on from the previous parameter, so sorted parameters cost no search.
    ///
    /// ```
    /// use motion_core::{DerivativeOrder, Motion, Pose, Method};
    /// use motion_core::design::{ControlOptions, control_motion};
    /// let b = Pose::try_from_xyzw([0., 0., 0., 1.], [2., 0., 0.]).unwrap();
    /// let motion = control_motion(&[Pose::identity(), b], &ControlOptions { degree: 1, method: Method::DualQuat, radius: Some(1.0), ..Default::default() }).unwrap().motion;
    /// let mut frames = Vec::new();
    /// motion.sample_at(&[0.75, 0.25, 0.25], DerivativeOrder::Velocity, &mut frames).unwrap();
    /// assert_eq!(frames[0].pose.translation().x, 1.5);
    /// assert_eq!(frames[2].velocity.unwrap().linear.x, 2.0);
    /// ```
    ///
    /// # Errors
    /// For the first parameter (in the order of `us`) that fails:
    /// [`MotionError::ParameterOutOfRange`] outside `[0, 1]`,
    /// [`MotionError::VanishingRealPart`] where the rotation is undefined. `out` is
    /// then as it was.
    pub fn sample_at(
        &self,
        us: &[f64],
        order: DerivativeOrder,
        out: &mut Vec<Frame>,
    ) -> Result<(), MotionError> {
        let sampler = self.sampler(us.len());
        let start = out.len();
        // the lowest index that failed, if any
        let failed = AtomicUsize::new(usize::MAX);
        with_degree!(self.degree(), d => out.par_extend(
            us.par_iter()
                .enumerate()
                .with_min_len(SAMPLE_CHUNK)
                // each work item walks its spans on from the last one
                .map_init(
                    || self.degree(),
                    |span, (i, &u)| {
                        sampler
                            .span(*span, u)
                            .and_then(|s| {
                                *span = s;
                                self.frame_in_span(d, s, u, order, sampler.pieces)
                            })
                            .unwrap_or_else(|_| {
                                failed.fetch_min(i, Ordering::Relaxed);
                                Frame {
                                    u,
                                    pose: Pose::identity(),
                                    velocity: None,
                                    acceleration: None,
                                }
                            })
                    },
                ),
        ));
        match failed.into_inner() {
            usize::MAX => Ok(()),
            i => {
                out.truncate(start);
                // the same evaluation again, for its error
                let mut scratch = Vec::new();
                Err(sampler
                    .frames_at(&us[i..=i], order, &mut scratch)
                    .err()
                    .unwrap_or(MotionError::ParameterOutOfRange { u: us[i] }))
            }
        }
    }

    /// A sampler for about `frames` frames in all: it decides once whether polynomial
    /// pieces pay (and builds them), so that callers sampling in chunks, on several
    /// threads, share that decision.
    pub fn sampler(&self, frames: usize) -> Sampler<'_> {
        Sampler {
            motion: self,
            pieces: self.pieces_for(frames),
        }
    }

    /// The `resolution + 1` frames at `u = z / resolution`, `z = 0..=resolution`, as
    /// matrices, computed in parallel.
    ///
    /// # Errors
    /// [`MotionError::InvalidResolution`], [`MotionError::TooLarge`] when the frames
    /// do not fit in memory, [`MotionError::VanishingRealPart`] at the first frame whose
    /// rotation is undefined.
    pub fn sample(&self, resolution: usize) -> Result<Vec<Matrix4<f64>>, MotionError> {
        let mut frames = Vec::new();
        self.sample_into(resolution, &mut frames)?;
        Ok(frames)
    }

    /// [`sample`](Self::sample) into `out`, replacing its contents: a caller that samples
    /// again and again (a viewer, a benchmark) reuses the buffer and its memory.
    ///
    /// # Errors
    /// As [`sample`](Self::sample); `out` is left empty.
    pub fn sample_into(
        &self,
        resolution: usize,
        out: &mut Vec<Matrix4<f64>>,
    ) -> Result<(), MotionError> {
        check_resolution(resolution)?;
        let finder = SpanFinder::new(self.curve.knots());
        let pieces = self.pieces_for(resolution + 1);
        // the first frame whose rotation vanishes, if any
        let failed = AtomicUsize::new(usize::MAX);
        out.clear();
        reserve(out, resolution + 1)?;
        with_degree!(self.degree(), d => out.par_extend(
            (0..resolution + 1).into_par_iter().with_min_len(SAMPLE_CHUNK).map(|z| {
                let u = parameter(z, resolution);
                let h = self.point_with(d, finder.span(u), u, pieces);
                matrix_from_dual(&h, self.vanishing).unwrap_or_else(|| {
                    failed.fetch_min(z, Ordering::Relaxed);
                    Matrix4::zeros()
                })
            }),
        ));
        match failed.into_inner() {
            usize::MAX => Ok(()),
            z => {
                out.clear();
                Err(MotionError::VanishingRealPart {
                    u: parameter(z, resolution),
                })
            }
        }
    }

    /// Frames `range` (indices `z`) of the sampling at `resolution`, appended to `out`,
    /// with the derivatives `order` asks for. Span search is incremental, nothing is
    /// allocated per frame.
    ///
    /// # Errors
    /// [`MotionError::InvalidResolution`]; [`MotionError::ParameterOutOfRange`], before
    /// any frame is written, when `range` reaches past frame `resolution`;
    /// [`MotionError::VanishingRealPart`] where the rotation is undefined.
    pub fn sample_range(
        &self,
        resolution: usize,
        range: Range<usize>,
        order: DerivativeOrder,
        out: &mut Vec<Frame>,
    ) -> Result<(), MotionError> {
        check_resolution(resolution)?;
        if !range.is_empty() && range.end > resolution + 1 {
            // refused before any frame is written: the first index past the end
            let z = range.start.max(resolution + 1);
            return Err(MotionError::ParameterOutOfRange {
                u: parameter(z, resolution),
            });
        }
        self.sampler(resolution + 1)
            .frames(range.map(|z| parameter(z, resolution)), order, out)
    }

    /// The polynomial pieces, when sampling `frames` frames pays for building them (two
    /// frames per span at least); `None` to evaluate by the basis recurrence.
    fn pieces_for(&self, frames: usize) -> Option<&Pieces> {
        let spans = self.curve.knots().control_count() - self.degree();
        (frames >= 2 * spans).then(|| {
            self.pieces
                .get_or_init(|| Pieces::new(self.curve.knots(), &self.homogeneous))
        })
    }

    /// `sum N_i(u) H_i` over the span, by the basis recurrence.
    #[inline]
    fn point_in_span(&self, span: usize, u: f64) -> Point8 {
        self.point_with(Dynamic(self.degree()), span, u, None)
    }

    #[inline(always)]
    fn point_with<D: Degree>(&self, d: D, span: usize, u: f64, pieces: Option<&Pieces>) -> Point8 {
        let knots = self.curve.knots().as_slice();
        if let Some(pieces) = pieces {
            return pieces.point(d, span, u, knots);
        }
        let p = d.get();
        let mut n: BasisValues = Default::default();
        basis_in(span, u, d, knots, &mut n);
        let control = &self.homogeneous[span - p..=span];
        let mut h = control[0] * n[0];
        for i in 1..=p {
            h += control[i] * n[i];
        }
        h
    }

    /// The rational map: rotation `A/|A|`, translation `2 vec(B A*) / (A . A)`.
    #[inline]
    fn pose_from(&self, h: &Point8, u: f64) -> Result<Pose, MotionError> {
        let (a, b) = (quat(h, 0), quat(h, 1));
        let norm = a.norm();
        if !(norm > self.vanishing) {
            return Err(MotionError::VanishingRealPart { u });
        }
        let t = vec_mul_conj(&b, &a) * (2.0 / (norm * norm));
        Ok(Pose::new(UnitQuaternion::new_unchecked(a / norm), t))
    }

    /// `C`, `C'` and `C''` (as far as `order` needs) on `span`.
    #[inline]
    fn derivatives_in_span<D: Degree>(
        &self,
        d: D,
        span: usize,
        u: f64,
        order: DerivativeOrder,
        pieces: Option<&Pieces>,
    ) -> [Point8; 3] {
        let (p, knots) = (d.get(), self.curve.knots().as_slice());
        match (pieces, order) {
            (Some(pieces), DerivativeOrder::Pose) => [
                pieces.point(d, span, u, knots),
                Point8::zeros(),
                Point8::zeros(),
            ],
            (Some(pieces), DerivativeOrder::Velocity) => {
                let (h, h1) = pieces.point_and_derivative(d, span, u, knots);
                [h, h1, Point8::zeros()]
            }
            (Some(pieces), DerivativeOrder::Acceleration) => {
                pieces.point_and_two_derivatives(d, span, u, knots)
            }
            (None, DerivativeOrder::Pose) => [
                self.point_with(d, span, u, None),
                Point8::zeros(),
                Point8::zeros(),
            ],
            (None, _) => {
                let mut ders = Derivatives::new();
                ders.compute(span, u, p, order as usize, knots);
                let control = &self.homogeneous[span - p..=span];
                let mut h = [Point8::zeros(); 3];
                for (k, hk) in h.iter_mut().enumerate().take(order as usize + 1) {
                    for i in 0..=p {
                        *hk += control[i] * ders.ders[k][i];
                    }
                }
                h
            }
        }
    }

    /// The frame at `u` on `span`, `span` the span of `u`.
    #[inline(always)]
    fn frame_in_span<D: Degree>(
        &self,
        d: D,
        span: usize,
        u: f64,
        order: DerivativeOrder,
        pieces: Option<&Pieces>,
    ) -> Result<Frame, MotionError> {
        let [h, h1, h2] = self.derivatives_in_span(d, span, u, order, pieces);
        let pose = self.pose_from(&h, u)?;
        if order == DerivativeOrder::Pose {
            return Ok(Frame {
                u,
                pose,
                velocity: None,
                acceleration: None,
            });
        }
        let (a, b, a1, b1) = (quat(&h, 0), quat(&h, 1), quat(&h1, 0), quat(&h1, 1));
        // D = A . A; t = N / D with N = 2 vec(B A*); omega = 2 vec(A' A*) / D
        // (docs/math.md §9), differentiated once and, if asked, twice.
        let inv_d = 1.0 / a.norm_squared();
        let d1 = 2.0 * a.dot(&a1);
        let t = *pose.translation();
        let angular = vec_mul_conj(&a1, &a) * (2.0 * inv_d);
        let n1 = (vec_mul_conj(&b1, &a) + vec_mul_conj(&b, &a1)) * 2.0;
        let linear = (n1 - t * d1) * inv_d;
        let velocity = Velocity { linear, angular };
        let acceleration = (order == DerivativeOrder::Acceleration).then(|| {
            let (a2, b2) = (quat(&h2, 0), quat(&h2, 1));
            let d2 = 2.0 * (a1.dot(&a1) + a.dot(&a2));
            let n2 = (vec_mul_conj(&b2, &a) + vec_mul_conj(&b1, &a1) * 2.0 + vec_mul_conj(&b, &a2))
                * 2.0;
            Acceleration {
                linear: (n2 - linear * (2.0 * d1) - t * d2) * inv_d,
                // vec(A' A'*) = 0, so omega' has no A' A'* term
                angular: (vec_mul_conj(&a2, &a) * 2.0 - angular * d1) * inv_d,
            }
        });
        Ok(Frame {
            u,
            pose,
            velocity: Some(velocity),
            acceleration,
        })
    }
}

/// Samples one motion at many parameters, from one decision on polynomial pieces
/// (see [`Motion::sampler`]). Cheap to copy and shareable between threads.
#[derive(Debug, Clone, Copy)]
pub struct Sampler<'a> {
    motion: &'a Motion,
    pieces: Option<&'a Pieces>,
}

impl Sampler<'_> {
    /// Frames at `us`, appended to `out`, as [`Motion::sample_at`] describes (on the
    /// calling thread).
    ///
    /// # Errors
    /// As [`Motion::sample_at`]; `out` then holds the frames before the failure.
    pub fn frames_at(
        &self,
        us: &[f64],
        order: DerivativeOrder,
        out: &mut Vec<Frame>,
    ) -> Result<(), MotionError> {
        self.frames(us.iter().copied(), order, out)
    }

    fn frames(
        &self,
        us: impl ExactSizeIterator<Item = f64>,
        order: DerivativeOrder,
        out: &mut Vec<Frame>,
    ) -> Result<(), MotionError> {
        out.reserve(us.len());
        with_degree!(self.motion.degree(), d => {
            let mut span = self.motion.degree();
            for u in us {
                span = self.span(span, u)?;
                out.push(self.motion.frame_in_span(d, span, u, order, self.pieces)?);
            }
        });
        Ok(())
    }

    /// The span of `u`, walking on from `span` (the previous parameter's) for a few
    /// spans, else bisecting.
    #[inline(always)]
    fn span(&self, mut span: usize, u: f64) -> Result<usize, MotionError> {
        check_u(u)?;
        let knots = self.motion.curve.knots();
        let k = knots.as_slice();
        let last = knots.control_count() - 1;
        if u < k[span] {
            return Ok(knots.find_span(u));
        }
        for _ in 0..8 {
            if span >= last || u < k[span + 1] {
                return Ok(span);
            }
            span += 1;
        }
        Ok(knots.find_span(u))
    }
}

/// The rational map straight to a matrix: with `s = 2 / |A|^2`, the rotation of
/// `A/|A|` and `t = s vec(B A*)`; `None` where `|A|` vanishes.
#[inline(always)]
fn matrix_from_dual(h: &Point8, vanishing: f64) -> Option<Matrix4<f64>> {
    let (x, y, z, w) = (h[0], h[1], h[2], h[3]);
    let n2 = x * x + y * y + z * z + w * w;
    if !(n2 > vanishing * vanishing) {
        return None;
    }
    let s = 2.0 / n2;
    let (bx, by, bz, bw) = (h[4], h[5], h[6], h[7]);
    let (xs, ys, zs) = (x * s, y * s, z * s);
    let (wx, wy, wz) = (w * xs, w * ys, w * zs);
    let (xx, xy, xz) = (x * xs, x * ys, x * zs);
    let (yy, yz, zz) = (y * ys, y * zs, z * zs);
    // vec(B A*) = w b - bw a + a x b
    let tx = s * (w * bx - bw * x + (y * bz - z * by));
    let ty = s * (w * by - bw * y + (z * bx - x * bz));
    let tz = s * (w * bz - bw * z + (x * by - y * bx));
    #[rustfmt::skip]
    let m = Matrix4::new(
        1.0 - (yy + zz), xy - wz, xz + wy, tx,
        xy + wz, 1.0 - (xx + zz), yz - wx, ty,
        xz - wy, yz + wx, 1.0 - (xx + yy), tz,
        0.0, 0.0, 0.0, 1.0,
    );
    Some(m)
}

/// `vec(p q*)`, without forming the scalar part.
#[inline]
fn vec_mul_conj(p: &Quaternion<f64>, q: &Quaternion<f64>) -> Vector3<f64> {
    let (pv, qv) = (p.imag(), q.imag());
    pv * q.w - qv * p.w + qv.cross(&pv)
}

/// `u_z = z / r`, exactly 1 at the end.
#[inline]
fn parameter(z: usize, resolution: usize) -> f64 {
    if z == resolution {
        1.0
    } else {
        z as f64 / resolution as f64
    }
}

/// Room for `count` more frames in `out`, or an error where memory is short.
fn reserve<T>(out: &mut Vec<T>, count: usize) -> Result<(), MotionError> {
    out.try_reserve(count).map_err(|_| MotionError::TooLarge {
        count,
        what: "frames",
        change: "choose a smaller resolution",
    })
}

fn check_u(u: f64) -> Result<(), MotionError> {
    if (0.0..=1.0).contains(&u) {
        Ok(())
    } else {
        Err(MotionError::ParameterOutOfRange { u })
    }
}

/// The resolution used when none is given: 101 frames, at `u = 0, 0.01, .., 1`.
pub const DEFAULT_RESOLUTION: usize = 100;

/// Resolutions must be at least 1 and at most [`MAX_RESOLUTION`].
///
/// ```
/// use motion_core::{check_resolution, MAX_RESOLUTION};
/// assert!(check_resolution(100).is_ok());
/// assert!(check_resolution(0).is_err() && check_resolution(MAX_RESOLUTION + 1).is_err());
/// ```
///
/// # Errors
/// [`MotionError::InvalidResolution`] outside `1..=MAX_RESOLUTION`.
pub fn check_resolution(resolution: usize) -> Result<(), MotionError> {
    if resolution == 0 || resolution > MAX_RESOLUTION {
        Err(MotionError::InvalidResolution { value: resolution })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bspline::KnotVector;
    use crate::design::{ControlOptions, KnotPlacement, control_motion};
    use crate::space::DualQuatSpace;

    fn pose(q: [f64; 4], t: [f64; 3]) -> Pose {
        Pose::try_from_xyzw(q, t).unwrap()
    }

    /// The poses as control points, signs as given.
    fn control(
        poses: &[Pose],
        degree: usize,
        method: Method,
        radius: f64,
        weights: Option<Vec<f64>>,
    ) -> Motion {
        let options = ControlOptions {
            degree,
            method,
            weights,
            align: false,
            radius: Some(radius),
            ..Default::default()
        };
        control_motion(poses, &options).unwrap().motion
    }

    fn motion(method: Method, weights: Option<Vec<f64>>) -> Motion {
        let poses = [
            pose([0., 0., 0., 1.], [0., 0., 0.]),
            pose([0.2, 0.1, 0.3, 0.9], [1., 2., 0.5]),
            pose([-0.1, 0.4, 0.2, 0.8], [3., 1., -1.]),
            pose([0.3, -0.2, 0.5, 0.7], [4., -1., 2.]),
        ];
        control(&poses, 3, method, 3.0, weights)
    }

    #[test]
    fn vec_mul_conj_is_the_vector_part_of_the_product() {
        let p = Quaternion::new(0.3, -1.0, 2.0, 0.5);
        let q = Quaternion::new(-0.7, 0.2, 0.1, 1.5);
        let full = p * q.conjugate();
        assert!((vec_mul_conj(&p, &q) - full.imag()).amax() < 1e-15);
    }

    #[test]
    fn fast_matrix_map_agrees_with_the_pose_map() {
        let m = motion(Method::Polar, Some(vec![1.0, 2.5, 0.4, 1.2]));
        for &u in &[0.0, 0.13, 0.5, 0.77, 1.0] {
            let h = m.point_in_span(m.curve.knots().find_span(u), u);
            let fast = matrix_from_dual(&h, m.vanishing).unwrap();
            assert!(
                (fast - m.pose_at(u).unwrap().to_matrix()).amax() < 1e-14,
                "u = {u}"
            );
        }
    }

    #[test]
    fn velocity_matches_finite_differences() {
        for method in Method::ALL {
            for weights in [None, Some(vec![1.0, 2.5, 0.4, 1.2])] {
                let m = motion(method, weights);
                for &u in &[0.1, 0.37, 0.5, 0.81] {
                    let h = 1e-6;
                    let (a, b) = (m.pose_at(u - h).unwrap(), m.pose_at(u + h).unwrap());
                    let fd_linear = (b.translation() - a.translation()) / (2.0 * h);
                    // R' R^T = [omega]x
                    let (ra, rb) = (
                        a.rotation().to_rotation_matrix(),
                        b.rotation().to_rotation_matrix(),
                    );
                    let r = m.pose_at(u).unwrap().rotation().to_rotation_matrix();
                    let skew = (rb.matrix() - ra.matrix()) / (2.0 * h) * r.matrix().transpose();
                    let fd_angular = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
                    let v = m.velocity_at(u).unwrap();
                    assert!((v.linear - fd_linear).amax() < 1e-6, "{method} u={u}");
                    assert!((v.angular - fd_angular).amax() < 1e-6, "{method} u={u}");
                }
            }
        }
    }

    #[test]
    fn sampled_rotations_are_orthonormal_and_ends_are_the_end_poses() {
        let m = motion(Method::Polar, Some(vec![1.0, 3.0, 0.5, 1.0]));
        let frames = m.sample(50).unwrap();
        assert_eq!(frames.len(), 51);
        for f in &frames {
            let r = f.fixed_view::<3, 3>(0, 0);
            assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
        }
        assert!(
            (frames[50] - pose([0.3, -0.2, 0.5, 0.7], [4., -1., 2.]).to_matrix()).amax() < 1e-12
        );
    }

    #[test]
    fn sample_range_agrees_with_pointwise_evaluation() {
        let m = motion(Method::DualQuat, None);
        let mut frames = Vec::new();
        // sampling evaluates by polynomial pieces, pointwise queries by the recurrence
        for resolution in [7, 100] {
            frames.clear();
            m.sample_range(resolution, 2..7, DerivativeOrder::Velocity, &mut frames)
                .unwrap();
            assert_eq!(frames.len(), 5);
            for f in &frames {
                assert!(f.pose.approx_eq(&m.pose_at(f.u).unwrap(), 1e-14));
                let (v, w) = (f.velocity.unwrap(), m.velocity_at(f.u).unwrap());
                assert!(
                    (v.linear - w.linear).amax() < 1e-13 && (v.angular - w.angular).amax() < 1e-13
                );
            }
        }
    }

    #[test]
    fn vanishing_real_part_is_an_error_naming_u() {
        // q and -q as control points, no alignment: A(1/2) = 0.
        let a = pose([0., 0., 0., 1.], [1., 0., 0.]);
        let m = control(&[a, a.with_flipped_sign()], 1, Method::DualQuat, 1.0, None);
        assert!(matches!(
            m.pose_at(0.5),
            Err(MotionError::VanishingRealPart { u: 0.5 })
        ));
        assert!(matches!(
            m.sample(2),
            Err(MotionError::VanishingRealPart { u: 0.5 })
        ));
        assert!(matches!(
            m.pose_at(1.5),
            Err(MotionError::ParameterOutOfRange { .. })
        ));
        assert!(matches!(
            m.sample(0),
            Err(MotionError::InvalidResolution { value: 0 })
        ));
    }

    #[test]
    fn translation_formula_recovers_poses() {
        let p = pose([0.1, 0.7, -0.2, 0.4], [3., -2., 5.]);
        let knots = KnotVector::clamped_uniform(1, 2).unwrap();
        let x = DualQuatSpace.to_image(&p);
        let curve = BSplineCurve::new(knots, vec![x * 3.0, x * 3.0], None).unwrap();
        let m = Motion::new(curve, &DualQuatSpace, 1.0);
        assert!(m.pose_at(0.3).unwrap().approx_eq(&p, 1e-14));
    }

    /// Seven control poses of degree `p` on clamped uniform knots: interior knots to
    /// cross.
    fn wavy(p: usize, method: Method, weights: Option<Vec<f64>>) -> Motion {
        let poses: Vec<Pose> = (0..7)
            .map(|i| {
                let x = i as f64;
                pose(
                    [
                        0.3 * (x * 0.9).sin(),
                        0.2 * x.cos(),
                        0.4 * (x * 0.5).sin(),
                        1.0,
                    ],
                    [x, (x * 1.3).sin() * 2.0, 0.5 * x * x - x],
                )
            })
            .collect();
        control_motion(
            &poses,
            &ControlOptions {
                degree: p,
                method,
                radius: Some(2.0),
                knots: KnotPlacement::Uniform,
                weights,
                align: false,
                closed: false,
            },
        )
        .unwrap()
        .motion
    }

    #[test]
    fn acceleration_matches_finite_differences_of_the_velocity() {
        let weights = Some(vec![1.0, 2.5, 0.4, 1.2, 0.8, 1.7, 1.0]);
        for method in Method::ALL {
            for weights in [None, weights.clone()] {
                for p in [3, 4] {
                    let m = wavy(p, method, weights.clone());
                    // away from the knots 0.25, 0.5, 0.75 (p = 3) and 1/3, 2/3 (p = 4)
                    for &u in &[0.1, 0.37, 0.45, 0.6, 0.81, 0.93] {
                        let h = 1e-5;
                        let (va, vb) =
                            (m.velocity_at(u - h).unwrap(), m.velocity_at(u + h).unwrap());
                        let a = m.acceleration_at(u).unwrap();
                        let fd_linear = (vb.linear - va.linear) / (2.0 * h);
                        let fd_angular = (vb.angular - va.angular) / (2.0 * h);
                        let scale = 1.0 + a.linear.amax();
                        assert!(
                            (a.linear - fd_linear).amax() < 1e-5 * scale,
                            "{method} p={p} u={u}: {} vs {}",
                            a.linear,
                            fd_linear
                        );
                        assert!(
                            (a.angular - fd_angular).amax() < 1e-5 * (1.0 + a.angular.amax()),
                            "{method} p={p} u={u}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn pieces_and_recurrence_give_the_same_accelerations() {
        let m = wavy(
            3,
            Method::Polar,
            Some(vec![1.0, 2.5, 0.4, 1.2, 0.8, 1.7, 1.0]),
        );
        let us: Vec<f64> = (0..=400).map(|z| z as f64 / 400.0).rev().collect();
        let mut frames = Vec::new();
        // 401 frames on 4 spans: evaluated by polynomial pieces, in falling order
        m.sample_at(&us, DerivativeOrder::Acceleration, &mut frames)
            .unwrap();
        assert!(m.pieces.get().is_some());
        for f in &frames {
            let g = m.frame_at(f.u, DerivativeOrder::Acceleration).unwrap();
            assert!(f.pose.approx_eq(&g.pose, 1e-13), "u = {}", f.u);
            let (a, b) = (f.acceleration.unwrap(), g.acceleration.unwrap());
            let scale = 1.0 + b.linear.amax() + b.angular.amax();
            assert!(
                (a.linear - b.linear).amax() < 1e-11 * scale
                    && (a.angular - b.angular).amax() < 1e-11 * scale,
                "u = {}",
                f.u
            );
            let (v, g) = (f.velocity.unwrap(), g.velocity.unwrap());
            assert!((v.linear - g.linear).amax() < 1e-11 * scale, "u = {}", f.u);
        }
    }

    #[test]
    fn sample_at_reports_the_first_bad_parameter_and_leaves_out_as_it_was() {
        let m = wavy(3, Method::DualQuat, None);
        let mut us: Vec<f64> = (0..20_000).map(|z| z as f64 / 20_000.0).collect();
        us[15_000] = 1.5;
        us[9_000] = -0.25;
        let mut frames = vec![m.frame_at(0.5, DerivativeOrder::Pose).unwrap()];
        let err = m
            .sample_at(&us, DerivativeOrder::Velocity, &mut frames)
            .unwrap_err();
        assert!(
            matches!(err, MotionError::ParameterOutOfRange { u: -0.25 }),
            "{err}"
        );
        assert_eq!(frames.len(), 1);
        us[9_000] = 0.0;
        us[15_000] = 1.0;
        m.sample_at(&us, DerivativeOrder::Pose, &mut frames)
            .unwrap();
        assert_eq!(frames.len(), 20_001);
        assert_eq!(frames[15_001].u, 1.0);
        assert!(frames[15_001].velocity.is_none());
    }

    #[test]
    fn accelerations_jump_at_knots_for_degree_two_and_take_the_right_hand_limit() {
        let h = 1e-9;
        for p in [1, 2, 3] {
            let m = wavy(p, Method::DualQuat, None);
            let knots = m.curve().knots().as_slice().to_vec();
            let interior = &knots[p + 1..knots.len() - p - 1];
            assert!(!interior.is_empty());
            for &k in interior {
                let at = m.acceleration_at(k).unwrap();
                let (left, right) = (
                    m.acceleration_at(k - h).unwrap(),
                    m.acceleration_at(k + h).unwrap(),
                );
                let jump = (right.linear - left.linear).amax();
                // the value at the knot is the right-hand limit
                assert!((at.linear - right.linear).amax() < 1e-5 * (1.0 + at.linear.amax()));
                if p <= 2 {
                    assert!(jump > 1e-2, "p = {p}, knot {k}: jump {jump}");
                } else {
                    assert!(jump < 1e-5 * (1.0 + at.linear.amax()), "p = {p}, knot {k}");
                }
            }
            // at u = 1, the left-hand limit
            let (end, before) = (
                m.acceleration_at(1.0).unwrap(),
                m.acceleration_at(1.0 - h).unwrap(),
            );
            assert!((end.linear - before.linear).amax() < 1e-5 * (1.0 + end.linear.amax()));
        }
    }

    #[test]
    fn body_frame_applies_the_transposed_rotation_to_all_four_vectors() {
        let m = wavy(3, Method::DualQuat, None);
        let f = m.frame_at(0.4, DerivativeOrder::Acceleration).unwrap();
        let b = f.in_body();
        let r = f.pose.rotation().to_rotation_matrix();
        let (v, a) = (f.velocity.unwrap(), f.acceleration.unwrap());
        let (vb, ab) = (b.velocity.unwrap(), b.acceleration.unwrap());
        for (world, body) in [
            (v.linear, vb.linear),
            (v.angular, vb.angular),
            (a.linear, ab.linear),
            (a.angular, ab.angular),
        ] {
            assert!((r * body - world).amax() < 1e-12);
            assert!(world.amax() > 1e-3);
        }
        let t = f.per_time(4.0);
        assert_eq!(t.velocity.unwrap().linear, v.linear / 4.0);
        assert_eq!(t.acceleration.unwrap().angular, a.angular / 16.0);
    }

    #[test]
    fn fit_of_a_screw_reproduces_its_closed_form_derivatives() {
        use crate::design::{FitOptions, Parametrization, fit};
        // rotation w tau about z, translation (r cos w tau, r sin w tau, v tau)
        let (w, r, v) = (1.3, 2.0, 0.5);
        let taus: Vec<f64> = (0..=2000).map(|k| 10.0 + k as f64 * 0.002).collect();
        let screw = |tau: f64| {
            let half = 0.5 * w * tau;
            pose(
                [0., 0., half.sin(), half.cos()],
                [r * (w * tau).cos(), r * (w * tau).sin(), v * tau],
            )
        };
        let poses: Vec<Pose> = taus.iter().map(|&t| screw(t)).collect();
        let span = taus[2000] - taus[0];
        for method in Method::ALL {
            let options = FitOptions {
                degree: 5,
                control_points: Some(40),
                method,
                params: Parametrization::Time,
                ..FitOptions::default()
            };
            let design = fit(
                &poses,
                Some(&crate::time::Timestamps::from_seconds(taus.clone()).unwrap()),
                &options,
            )
            .unwrap();
            let residual = design.residuals(&poses).unwrap().unwrap().max_translation();
            assert!(residual < 1e-8, "{method}: fit accuracy {residual}");
            for k in (0..=2000).step_by(37) {
                let u = (taus[k] - taus[0]) / span;
                let f = design
                    .motion
                    .frame_at(u.min(1.0), DerivativeOrder::Acceleration)
                    .unwrap()
                    .per_time(span);
                let (vel, acc) = (f.velocity.unwrap(), f.acceleration.unwrap());
                let c = w * taus[k];
                let omega = Vector3::new(0., 0., w);
                let ddt = Vector3::new(-r * w * w * c.cos(), -r * w * w * c.sin(), 0.);
                let dt = Vector3::new(-r * w * c.sin(), r * w * c.cos(), v);
                assert!(
                    (vel.angular - omega).amax() < 1e-6,
                    "{method} tau={}",
                    taus[k]
                );
                assert!((vel.linear - dt).amax() < 1e-6, "{method} tau={}", taus[k]);
                assert!(
                    (acc.linear - ddt).amax() < 1e-4,
                    "{method} tau={}: {}",
                    taus[k],
                    acc.linear - ddt
                );
                assert!(
                    acc.angular.amax() < 1e-4,
                    "{method} tau={}: {}",
                    taus[k],
                    acc.angular
                );
                // in the body frame the centripetal acceleration is constant, -r w^2 along x
                let body = f.in_body().acceleration.unwrap().linear;
                assert!((body - Vector3::new(-r * w * w, 0., 0.)).amax() < 1e-4);
            }
        }
    }
}
