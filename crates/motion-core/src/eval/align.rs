//! Aligning an estimate to a ground truth on associated positions (docs/math.md §14).

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};

use crate::error::PoseProblem;
use crate::{MotionError, Pose};

/// Below this ratio of the second to the largest singular value of the cross-covariance
/// the rotation about the line the positions lie on is set by rounding alone: the
/// positions count as collinear.
const RANK_TOLERANCE: f64 = 1e-10;

/// Below this fraction of `sqrt(sum |x_h|^2 sum |y_h|^2)` the yaw's two sums say
/// nothing about the angle.
const YAW_TOLERANCE: f64 = 1e-12;

/// A similarity `x -> s R x + t` that moves an estimate onto a ground truth.
///
/// Applied to a pose it turns and shifts the whole trajectory and scales its positions:
/// `R_j <- R R_j`, `t_j <- s R t_j + t` (docs/math.md §14), as evo transforms an
/// aligned estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    /// The rotation `R`.
    pub rotation: UnitQuaternion<f64>,
    /// The translation `t`.
    pub translation: Vector3<f64>,
    /// The scale `s`: 1 except for Sim(3).
    pub scale: f64,
}

impl Default for Alignment {
    fn default() -> Self {
        Self::identity()
    }
}

impl Alignment {
    /// The alignment that changes nothing.
    pub fn identity() -> Self {
        Self {
            rotation: UnitQuaternion::identity(),
            translation: Vector3::zeros(),
            scale: 1.0,
        }
    }

    /// The rigid alignment that applies `pose` on the left: `x -> R x + t`.
    pub fn rigid(pose: &Pose) -> Self {
        Self {
            rotation: *pose.rotation(),
            translation: *pose.translation(),
            scale: 1.0,
        }
    }

    /// `pose` moved by the alignment: rotation `R R_j`, translation `s R t_j + t`.
    pub fn apply(&self, pose: &Pose) -> Pose {
        Pose::new(
            self.rotation * pose.rotation(),
            self.apply_point(pose.translation()),
        )
    }

    /// A position moved by the alignment: `s R x + t`.
    pub fn apply_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.scale * (self.rotation * x) + self.translation
    }

    /// Every pose moved by the alignment.
    pub fn apply_all(&self, poses: &[Pose]) -> Vec<Pose> {
        poses.iter().map(|p| self.apply(p)).collect()
    }
}

/// How to align an estimate to the ground truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AlignMethod {
    /// No alignment: the identity.
    None,
    /// Umeyama's rotation and translation ([`align_se3`]).
    Se3,
    /// Umeyama's rotation, translation and scale ([`align_sim3`]).
    Sim3,
    /// A rotation about the up axis only, and a translation ([`align_posyaw`]).
    PosYaw {
        /// The up axis (gravity points along its negative).
        up: Unit<Vector3<f64>>,
    },
    /// The first estimate pose made equal to the first ground-truth pose
    /// ([`align_origin`]).
    Origin,
}

impl AlignMethod {
    /// The method's name as the command line spells it: `none`, `se3`, `sim3`,
    /// `posyaw`, `origin`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Se3 => "se3",
            Self::Sim3 => "sim3",
            Self::PosYaw { .. } => "posyaw",
            Self::Origin => "origin",
        }
    }
}

/// The alignment of `estimate` to `ground_truth` (associated pose for pose) by
/// `method`, solved on the positions of the first `first` pairs (all when `None`).
///
/// ```
/// use motion_core::Pose;
/// use motion_core::eval::{AlignMethod, align};
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let gt = [Pose::identity(), Pose::new(UnitQuaternion::identity(), Vector3::new(1.0, 0.0, 0.0))];
/// let est = [Pose::new(UnitQuaternion::identity(), Vector3::new(0.0, 0.0, 2.0)), gt[1]];
/// let origin = align(&AlignMethod::Origin, &gt, &est, None).unwrap();
/// assert!(origin.apply(&est[0]).approx_eq(&gt[0], 1e-15));
/// ```
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] when the two lists differ in length,
/// [`MotionError::InvalidEvalParameter`] for `first` of 0 or more than the poses,
/// and the errors of the method's function.
pub fn align(
    method: &AlignMethod,
    ground_truth: &[Pose],
    estimate: &[Pose],
    first: Option<usize>,
) -> Result<Alignment, MotionError> {
    same_count(ground_truth.len(), estimate.len(), method.name())?;
    let n = match first {
        None => ground_truth.len(),
        Some(n) if n >= 1 && n <= ground_truth.len() => n,
        Some(n) => {
            return Err(MotionError::InvalidEvalParameter {
                name: "the number of poses to align on",
                value: n as f64,
                expected: "give at least 1 and at most the number of associated poses",
            });
        }
    };
    let (gt, est) = (&ground_truth[..n], &estimate[..n]);
    let positions =
        |poses: &[Pose]| -> Vec<Vector3<f64>> { poses.iter().map(|p| *p.translation()).collect() };
    match method {
        AlignMethod::None => Ok(Alignment::identity()),
        AlignMethod::Se3 => align_se3(&positions(gt), &positions(est)),
        AlignMethod::Sim3 => align_sim3(&positions(gt), &positions(est)),
        AlignMethod::PosYaw { up } => align_posyaw(&positions(gt), &positions(est), up),
        AlignMethod::Origin => match (gt.first(), est.first()) {
            (Some(g), Some(e)) => Ok(align_origin(g, e)),
            _ => Err(too_few(0, 1, "to align the first poses (origin alignment)")),
        },
    }
}

/// Umeyama's rigid alignment: the rotation `R` and translation `t` minimising
/// `sum_j |y_j - (R x_j + t)|^2` over the estimate's positions `x_j` and the ground
/// truth's `y_j` (Umeyama 1991; docs/math.md §14).
///
/// With the cross-covariance `S = 1/n sum (y_j - y_mean)(x_j - x_mean)^T = U D V^T`,
/// `R = U W V^T` where `W` is the identity, or `diag(1, 1, -1)` on the smallest singular
/// value when `det U det V < 0` (so that `R` is a rotation, not a reflection), and
/// `t = y_mean - R x_mean`.
///
/// ```
/// use motion_core::eval::align_se3;
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let x = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0)];
/// let turn = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
/// let y: Vec<_> = x.iter().map(|p| turn * p + Vector3::new(1.0, 2.0, 3.0)).collect();
/// let a = align_se3(&y, &x).unwrap();
/// assert!(a.rotation.angle_to(&turn) < 1e-12 && (a.translation - Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-12);
/// ```
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] for lists of different lengths,
/// [`MotionError::TooFewPoses`] for fewer than 3 positions,
/// [`MotionError::InvalidPose`] for a position that is not finite,
/// [`MotionError::DegenerateAlignment`] when the positions of either list are
/// collinear (or all equal), which leaves the rotation about their line free.
pub fn align_se3(
    ground_truth: &[Vector3<f64>],
    estimate: &[Vector3<f64>],
) -> Result<Alignment, MotionError> {
    umeyama(ground_truth, estimate, false)
}

/// Umeyama's similarity alignment: as [`align_se3`] with a scale `s` too, minimising
/// `sum_j |y_j - (s R x_j + t)|^2`: `s = tr(D W) / sigma_x^2` with
/// `sigma_x^2 = 1/n sum |x_j - x_mean|^2`, and `t = y_mean - s R x_mean`.
///
/// ```
/// use motion_core::eval::align_sim3;
/// use motion_core::nalgebra::Vector3;
/// let x = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)];
/// let y: Vec<_> = x.iter().map(|p| 2.5 * p).collect();
/// assert!((align_sim3(&y, &x).unwrap().scale - 2.5).abs() < 1e-12);
/// ```
///
/// # Errors
/// As [`align_se3`].
pub fn align_sim3(
    ground_truth: &[Vector3<f64>],
    estimate: &[Vector3<f64>],
) -> Result<Alignment, MotionError> {
    umeyama(ground_truth, estimate, true)
}

/// The 4-DoF alignment of visual-inertial estimates, whose gravity direction is
/// observable: a rotation by `theta` about the unit axis `up` and a translation,
/// minimising `sum_j |y_j - (R x_j + t)|^2`.
///
/// With `x'_j`, `y'_j` the centred positions and `x_h`, `y_h` their components
/// orthogonal to `up`, `theta = atan2(sum up . (x_h x y_h), sum x_h . y_h)` and
/// `t = y_mean - R x_mean` (docs/math.md §14). For `up = z` this is the spec's
/// `atan2(sum (x' x y')_z, sum x' . y')` on the horizontal components.
///
/// ```
/// use motion_core::eval::align_posyaw;
/// use motion_core::nalgebra::{UnitQuaternion, Vector3};
/// let x = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 5.0)];
/// let yaw = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.7);
/// let y: Vec<_> = x.iter().map(|p| yaw * p).collect();
/// let a = align_posyaw(&y, &x, &Vector3::z_axis()).unwrap();
/// assert!((a.rotation.angle() - 0.7).abs() < 1e-12);
/// ```
///
/// # Errors
/// [`MotionError::PoseCountMismatch`] for lists of different lengths,
/// [`MotionError::TooFewPoses`] for fewer than 2 positions,
/// [`MotionError::InvalidPose`] for a position that is not finite,
/// [`MotionError::DegenerateAlignment`] when the positions do not spread out across
/// the plane orthogonal to `up` (all on one vertical line), which leaves the yaw free.
pub fn align_posyaw(
    ground_truth: &[Vector3<f64>],
    estimate: &[Vector3<f64>],
    up: &Unit<Vector3<f64>>,
) -> Result<Alignment, MotionError> {
    same_count(ground_truth.len(), estimate.len(), "posyaw")?;
    if ground_truth.len() < 2 {
        return Err(too_few(
            ground_truth.len(),
            2,
            "for a posyaw alignment (a yaw needs two positions apart across the up axis)",
        ));
    }
    finite(ground_truth)?;
    finite(estimate)?;
    let (x_mean, y_mean) = (mean(estimate), mean(ground_truth));
    let horizontal = |v: Vector3<f64>| v - up.dot(&v) * up.into_inner();
    let (mut sin, mut cos, mut xx, mut yy) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in estimate.iter().zip(ground_truth) {
        let xh = horizontal(x - x_mean);
        let yh = horizontal(y - y_mean);
        sin += up.dot(&xh.cross(&yh));
        cos += xh.dot(&yh);
        xx += xh.norm_squared();
        yy += yh.norm_squared();
    }
    let scale = (xx * yy).sqrt();
    if !(sin.hypot(cos) > YAW_TOLERANCE * scale) || scale == 0.0 {
        return Err(MotionError::DegenerateAlignment {
            method: "posyaw",
            problem: "the positions do not spread out across the plane orthogonal to the up axis, so no yaw fits them",
        });
    }
    let rotation = UnitQuaternion::from_axis_angle(up, sin.atan2(cos));
    Ok(Alignment {
        rotation,
        translation: y_mean - rotation * x_mean,
        scale: 1.0,
    })
}

/// The alignment that makes the estimate's first pose equal the ground truth's:
/// `G_0 E_0^-1` applied on the left (evo's `--align_origin`).
pub fn align_origin(ground_truth_first: &Pose, estimate_first: &Pose) -> Alignment {
    let rotation = ground_truth_first.rotation() * estimate_first.rotation().inverse();
    Alignment {
        rotation,
        translation: ground_truth_first.translation() - rotation * estimate_first.translation(),
        scale: 1.0,
    }
}

/// Umeyama (1991), with or without the scale.
fn umeyama(
    ground_truth: &[Vector3<f64>],
    estimate: &[Vector3<f64>],
    with_scale: bool,
) -> Result<Alignment, MotionError> {
    let method = if with_scale { "sim3" } else { "se3" };
    same_count(ground_truth.len(), estimate.len(), method)?;
    let n = ground_truth.len();
    if n < 3 {
        return Err(too_few(
            n,
            3,
            if with_scale {
                "for a sim3 alignment (Umeyama's needs three positions off one line)"
            } else {
                "for an se3 alignment (Umeyama's needs three positions off one line)"
            },
        ));
    }
    finite(ground_truth)?;
    finite(estimate)?;
    let (x_mean, y_mean) = (mean(estimate), mean(ground_truth));
    let mut covariance = Matrix3::zeros();
    let mut x_variance = 0.0;
    for (x, y) in estimate.iter().zip(ground_truth) {
        let (xc, yc) = (x - x_mean, y - y_mean);
        covariance += yc * xc.transpose();
        x_variance += xc.norm_squared();
    }
    covariance /= n as f64;
    x_variance /= n as f64;
    let svd = covariance.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(degenerate(method));
    };
    let d = svd.singular_values;
    let largest = d.max();
    let second = d.sum() - largest - d.min();
    if !(second > RANK_TOLERANCE * largest) {
        return Err(degenerate(method));
    }
    let mut w = Vector3::repeat(1.0);
    if u.determinant() * v_t.determinant() < 0.0 {
        w[d.imin()] = -1.0;
    }
    let r = u * Matrix3::from_diagonal(&w) * v_t;
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let scale = if with_scale {
        d.dot(&w) / x_variance
    } else {
        1.0
    };
    Ok(Alignment {
        rotation,
        translation: y_mean - scale * (rotation * x_mean),
        scale,
    })
}

fn degenerate(method: &'static str) -> MotionError {
    MotionError::DegenerateAlignment {
        method,
        problem: "the positions lie on one line (or at one point), so the rotation about that line is free",
    }
}

fn too_few(found: usize, needed: usize, why: &'static str) -> MotionError {
    MotionError::TooFewPoses { found, needed, why }
}

/// Two associated lists must be equally long.
pub(super) fn same_count(
    ground_truth: usize,
    estimate: usize,
    what: &'static str,
) -> Result<(), MotionError> {
    if ground_truth == estimate {
        Ok(())
    } else {
        Err(MotionError::PoseCountMismatch {
            ground_truth,
            estimate,
            what,
        })
    }
}

fn finite(points: &[Vector3<f64>]) -> Result<(), MotionError> {
    match points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        None => Ok(()),
        Some(index) => Err(MotionError::InvalidPose {
            index,
            problem: PoseProblem::NonFinite {
                part: "translation",
            },
        }),
    }
}

fn mean(points: &[Vector3<f64>]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / points.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::testdata::{SplitMix, nelder_mead};

    fn cost(a: &Alignment, gt: &[Vector3<f64>], est: &[Vector3<f64>]) -> f64 {
        est.iter()
            .zip(gt)
            .map(|(x, y)| (y - a.apply_point(x)).norm_squared())
            .sum()
    }

    /// A random similarity with rotation angle below pi, and noisy positions it maps.
    fn problem(
        rng: &mut SplitMix,
        n: usize,
        noise: f64,
    ) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>, Alignment) {
        let truth = Alignment {
            rotation: UnitQuaternion::from_scaled_axis(rng.vector(1.0)),
            translation: rng.vector(3.0),
            scale: 0.5 + rng.uniform(),
        };
        let x: Vec<_> = (0..n).map(|_| rng.vector(2.0)).collect();
        let y = x
            .iter()
            .map(|p| truth.apply_point(p) + rng.vector(noise))
            .collect();
        (y, x, truth)
    }

    #[test]
    fn recovers_a_similarity_from_noiseless_positions() {
        let mut rng = SplitMix(7);
        for _ in 0..20 {
            let (y, x, truth) = problem(&mut rng, 6, 0.0);
            let a = align_sim3(&y, &x).unwrap();
            assert!(a.rotation.angle_to(&truth.rotation) < 1e-12);
            assert!((a.translation - truth.translation).amax() < 1e-12);
            assert!(
                (a.scale - truth.scale).abs() < 1e-12,
                "{} {}",
                a.scale,
                truth.scale
            );
            let rigid = Alignment {
                scale: 1.0,
                ..truth
            };
            let y: Vec<_> = x.iter().map(|p| rigid.apply_point(p)).collect();
            let b = align_se3(&y, &x).unwrap();
            assert!(b.rotation.angle_to(&truth.rotation) < 1e-12 && b.scale == 1.0);
            assert!((b.translation - truth.translation).amax() < 1e-12);
        }
    }

    /// Umeyama's cost is the least a Nelder-Mead search over all seven parameters (a
    /// rotation vector, a translation, a log scale) finds from a start far off, and the
    /// parameters agree.
    #[test]
    fn matches_a_brute_force_minimiser() {
        let mut rng = SplitMix(11);
        for case in 0..12 {
            let with_scale = case % 2 == 0;
            let (y, x, _) = problem(&mut rng, 5, 0.3);
            let of = |p: &[f64]| Alignment {
                rotation: UnitQuaternion::from_scaled_axis(Vector3::new(p[0], p[1], p[2])),
                translation: Vector3::new(p[3], p[4], p[5]),
                scale: if with_scale { p[6].exp() } else { 1.0 },
            };
            let start = [0.0; 7];
            let found = of(&nelder_mead(&|p| cost(&of(p), &y, &x), &start, 1e-14));
            let a = if with_scale {
                align_sim3(&y, &x)
            } else {
                align_se3(&y, &x)
            }
            .unwrap();
            let (best, searched) = (cost(&a, &y, &x), cost(&found, &y, &x));
            assert!(best <= searched + 1e-12, "case {case}: {best} > {searched}");
            assert!(
                searched - best < 1e-9,
                "case {case}: the search stopped early"
            );
            assert!(a.rotation.angle_to(&found.rotation) < 1e-5, "case {case}");
            assert!(
                (a.translation - found.translation).amax() < 1e-5,
                "case {case}"
            );
            assert!((a.scale - found.scale).abs() < 1e-5, "case {case}");
        }
    }

    /// Reflected data (a mirror image) still gets a rotation, the best one.
    #[test]
    fn mirrored_positions_get_a_rotation_not_a_reflection() {
        let x = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        let y: Vec<_> = x.iter().map(|p| Vector3::new(p.x, p.y, -p.z)).collect();
        let a = align_se3(&y, &x).unwrap();
        let r = a.rotation.to_rotation_matrix();
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        let of = |p: &[f64]| Alignment {
            rotation: UnitQuaternion::from_scaled_axis(Vector3::new(p[0], p[1], p[2])),
            translation: Vector3::new(p[3], p[4], p[5]),
            scale: 1.0,
        };
        let found = of(&nelder_mead(
            &|p| cost(&of(p), &y, &x),
            &[0.3, -0.2, 0.1, 0.0, 0.0, 0.0],
            1e-14,
        ));
        assert!(cost(&a, &y, &x) <= cost(&found, &y, &x) + 1e-12);
    }

    /// The yaw is the best angle of a fine grid, refined; the translation is the best
    /// for it.
    #[test]
    fn posyaw_matches_a_grid_over_the_angle() {
        let mut rng = SplitMix(5);
        for up in [
            Vector3::z_axis(),
            Vector3::y_axis(),
            Unit::new_normalize(Vector3::new(0.3, -0.4, 1.0)),
        ] {
            for _ in 0..5 {
                let yaw = UnitQuaternion::from_axis_angle(&up, 6.0 * rng.uniform() - 3.0);
                let shift = rng.vector(2.0);
                let x: Vec<_> = (0..8).map(|_| rng.vector(3.0)).collect();
                let y: Vec<_> = x
                    .iter()
                    .map(|p| yaw * p + shift + rng.vector(0.2))
                    .collect();
                let a = align_posyaw(&y, &x, &up).unwrap();
                // for each angle the best translation is the difference of the means
                let at = |theta: f64| {
                    let rotation = UnitQuaternion::from_axis_angle(&up, theta);
                    let translation = mean(&y) - rotation * mean(&x);
                    cost(
                        &Alignment {
                            rotation,
                            translation,
                            scale: 1.0,
                        },
                        &y,
                        &x,
                    )
                };
                // a grid of 0.1 degree over the circle, then one of 1/1000 of that
                // about its best point
                let grid = |from: f64, step: f64, steps: usize| {
                    (0..=steps)
                        .map(|k| from + step * k as f64)
                        .map(|theta| (theta, at(theta)))
                        .fold(
                            (0.0, f64::INFINITY),
                            |best, c| if c.1 < best.1 { c } else { best },
                        )
                };
                let coarse = std::f64::consts::PI / 1800.0;
                let (around, _) = grid(-std::f64::consts::PI, coarse, 3600);
                let fine = coarse / 1000.0;
                let (best, best_cost) = grid(around - coarse, fine, 2000);
                let theta = a.rotation.scaled_axis().dot(&up);
                assert!((theta - best).abs() <= fine, "{theta} vs grid {best}");
                assert!(cost(&a, &y, &x) <= best_cost + 1e-12);
                // the rotation is about the up axis only
                assert!(a.rotation.scaled_axis().cross(&up).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn too_few_or_collinear_positions_are_errors_naming_the_alignment() {
        let p = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        let two = [p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0)];
        let err = align_se3(&two, &two).unwrap_err();
        assert!(
            matches!(
                err,
                MotionError::TooFewPoses {
                    found: 2,
                    needed: 3,
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("se3"), "{err}");
        let line: Vec<_> = (0..5)
            .map(|k| p(k as f64, 2.0 * k as f64, -(k as f64)))
            .collect();
        let spread = [
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(0.0, 1.0, 0.0),
            p(0.0, 0.0, 1.0),
            p(1.0, 1.0, 1.0),
        ];
        for (gt, est) in [(&line[..], &spread[..]), (&spread[..], &line[..])] {
            for err in [
                align_se3(gt, est).unwrap_err(),
                align_sim3(gt, est).unwrap_err(),
            ] {
                assert!(
                    matches!(err, MotionError::DegenerateAlignment { .. }),
                    "{err}"
                );
                assert!(err.to_string().contains("one line"), "{err}");
            }
        }
        let same = [p(1.0, 1.0, 1.0); 4];
        assert!(matches!(
            align_sim3(&same, &same),
            Err(MotionError::DegenerateAlignment { method: "sim3", .. })
        ));
        let vertical: Vec<_> = (0..4).map(|k| p(1.0, 2.0, k as f64)).collect();
        let err = align_posyaw(&vertical, &vertical, &Vector3::z_axis()).unwrap_err();
        assert!(
            matches!(
                err,
                MotionError::DegenerateAlignment {
                    method: "posyaw",
                    ..
                }
            ),
            "{err}"
        );
        let err = align_se3(&spread[..4], &spread).unwrap_err();
        assert!(
            matches!(
                err,
                MotionError::PoseCountMismatch {
                    ground_truth: 4,
                    estimate: 5,
                    ..
                }
            ),
            "{err}"
        );
        let mut nan = spread;
        nan[2].y = f64::NAN;
        assert!(matches!(
            align_se3(&spread, &nan),
            Err(MotionError::InvalidPose { index: 2, .. })
        ));
    }

    #[test]
    fn origin_and_apply_compose_poses() {
        let g = Pose::new(
            UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
            Vector3::new(1.0, 2.0, 3.0),
        );
        let e = Pose::new(
            UnitQuaternion::from_euler_angles(-0.5, 0.4, 2.0),
            Vector3::new(-4.0, 0.5, 1.0),
        );
        let a = align_origin(&g, &e);
        assert!(a.apply(&e).approx_eq(&g, 1e-14));
        // apply is the left product of matrices, with the scale on the translation
        let s = Alignment { scale: 2.0, ..a };
        let m = s.apply(&e).to_matrix();
        let expected = Pose::new(a.rotation, a.translation).to_matrix() * {
            let mut m = e.to_matrix();
            m.fixed_view_mut::<3, 1>(0, 3).scale_mut(2.0);
            m
        };
        assert!((m - expected).amax() < 1e-13, "{m} {expected}");
        let err = align(&AlignMethod::Se3, &[g; 4], &[e; 4], Some(0)).unwrap_err();
        assert!(
            matches!(err, MotionError::InvalidEvalParameter { .. }),
            "{err}"
        );
        assert!(align(&AlignMethod::Se3, &[g; 4], &[e; 4], Some(5)).is_err());
    }
}
