//! Every public entry point of the library, called with arbitrary counts and values:
//! each returns `Ok` or `Err` and never panics; where it returns `Ok`, a cheap
//! invariant of the result holds. Integration test: it sees only the public API. The
//! file formats' entry points are tested so in motion-io.

mod strategies;

use motion_core::bspline::{
    BSplineCurve, Ends, KnotVector, Smoothing, interpolate, least_squares, smooth,
};
use motion_core::design::{
    Residuals, Tolerance, chord_lengths, control_motion, fit, fit_within, max_degree, parameters,
    place_knots,
};
use motion_core::nalgebra::{Matrix3, Matrix4, Vector3};
use motion_core::space::{alignment_flips, auto_radius, check_radius};
use motion_core::{DerivativeOrder, MAX_RESOLUTION, Motion, Point8, Pose, check_resolution};
use proptest::prelude::*;
use strategies::*;

/// The rotation block of a frame is orthonormal with determinant 1, the last row
/// `0 0 0 1`.
fn assert_rigid(m: &Matrix4<f64>) {
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into();
    let error = (r.transpose() * r - Matrix3::identity()).amax();
    assert!(
        error < 1e-9,
        "rotation block off orthonormal by {error}: {m}"
    );
    assert!(
        (r.determinant() - 1.0).abs() < 1e-9,
        "det {}",
        r.determinant()
    );
    assert_eq!(
        m.fixed_view::<1, 4>(3, 0),
        Matrix4::identity().fixed_view::<1, 4>(3, 0)
    );
}

/// Every query of a motion: no panic anywhere, rigid frames where `Ok` and the inputs
/// were moderate.
fn exercise(motion: &Motion, u: f64, resolution: usize, moderate: bool) {
    let pose = motion.pose_at(u);
    let _ = motion.matrix_at(u);
    let _ = motion.dual_at(u);
    let _ = motion.velocity_at(u);
    let _ = motion.control_poses();
    if !(0.0..=1.0).contains(&u) {
        assert!(pose.is_err(), "pose_at({u}) must refuse u outside [0, 1]");
    }
    // a vanishing rotation part is a legitimate refusal
    if let Ok(frames) = motion.sample(resolution) {
        assert_eq!(frames.len(), resolution + 1);
        if moderate {
            frames.iter().for_each(assert_rigid);
        }
    }
    let mut out = Vec::new();
    let range = 0..resolution.saturating_add(1).min(50);
    if motion
        .sample_range(
            resolution,
            range.clone(),
            DerivativeOrder::Acceleration,
            &mut out,
        )
        .is_ok()
    {
        assert_eq!(out.len(), range.len());
        assert!(
            out.iter()
                .all(|f| f.velocity.is_some() && f.acceleration.is_some())
        );
    }
    for range in [
        0..resolution.saturating_add(2),
        usize::MAX - 3..usize::MAX,
        0..usize::MAX,
    ] {
        let mut far = Vec::new();
        let result = motion.sample_range(resolution, range, DerivativeOrder::Velocity, &mut far);
        assert!(
            result.is_err() && far.is_empty(),
            "frames past the end must be refused"
        );
    }
    let _ = motion.acceleration_at(u);
    let _ = motion.frame_at(u, DerivativeOrder::Acceleration);
    let mut at = Vec::new();
    if motion
        .sample_at(&[u, 0.0, 1.0], DerivativeOrder::Velocity, &mut at)
        .is_ok()
    {
        assert_eq!(at.len(), 3);
    }
    let _ = motion
        .sampler(usize::MAX)
        .frames_at(&[u], DerivativeOrder::Pose, &mut at);
}

proptest! {
    #[test]
    fn pose_constructors_return(q in prop::array::uniform4(wild()), t in prop::array::uniform3(wild()),
                                m in prop::array::uniform9(wild()), tolerance in wild()) {
        if let Ok(p) = Pose::try_from_xyzw(q, t) {
            prop_assert!((p.rotation().norm() - 1.0).abs() < 1e-12);
            prop_assert!(q.iter().chain(&t).all(|v| v.is_finite()));
        }
        let r = Matrix3::from_row_slice(&m);
        if let Ok(p) = Pose::try_from_rotation_matrix(&r, Vector3::from(t), tolerance.abs().min(1e-3)) {
            assert_rigid(&p.to_matrix());
        }
    }

    #[test]
    fn knot_vectors_return(knots in floats(), degree in degree(), control_points in count()) {
        if let Ok(k) = KnotVector::try_new(knots.clone(), degree, control_points) {
            prop_assert_eq!(k.as_slice().len(), control_points + degree + 1);
            prop_assert_eq!(k.control_count(), control_points);
            prop_assert!(k.support(control_points).is_none());
            prop_assert!(k.support(usize::MAX).is_none());
            let (a, b) = k.support(0).unwrap();
            prop_assert!(a <= b);
            for u in [-1.0, 0.0, 0.5, 1.0, 2.0, f64::NAN] {
                prop_assert!(k.find_span(u) < control_points);
            }
        }
        if let Ok(k) = KnotVector::clamped_uniform(degree, control_points) {
            prop_assert_eq!(k.control_count(), control_points);
            prop_assert!(k.as_slice().windows(2).all(|w| w[0] <= w[1]));
        }
    }

    #[test]
    fn curves_return(knots in floats(), degree in degree(), points in 0..12usize,
                     weights in prop::option::of(floats()), u in wild()) {
        let Ok(knots) = KnotVector::try_new(knots, degree, points)
            .or_else(|_| KnotVector::clamped_uniform(degree, points)) else { return Ok(()) };
        let control: Vec<Point8> = (0..points).map(|i| Point8::repeat(i as f64)).collect();
        if let Ok(curve) = BSplineCurve::new(knots, control, weights) {
            let x = curve.point(u);
            let _ = curve.derivative(u);
            if u.is_finite() {
                // a convex combination of 0..points-1 in each coordinate
                prop_assert!(x[0] >= -1e-9 && x[0] <= points as f64 - 1.0 + 1e-9, "{}", x[0]);
            }
        }
    }

    #[test]
    fn knot_placement_and_parameters_return(poses in any_poses(), params in params(), degree in degree(),
                                            control_points in count(), placement in placement(),
                                            kind in parametrization(), radius in wild(),
                                            stamps in prop::option::of(floats())) {
        if let Ok(k) = place_knots(&params, degree, control_points, &placement) {
            prop_assert_eq!(k.control_count(), control_points);
        }
        if let Ok(u) = parameters(&poses, kind, radius, times(&stamps).as_ref()) {
            prop_assert_eq!(u.len(), poses.len());
            prop_assert!(u.windows(2).all(|w| w[0] <= w[1]), "{:?}", u);
            prop_assert!(u[0] == 0.0 && u[u.len() - 1] == 1.0, "{:?}", u);
        }
        prop_assert_eq!(chord_lengths(&poses, radius).len(), poses.len().saturating_sub(1));
        let r = auto_radius(&poses);
        prop_assert!(r > 0.0 || r.is_nan());
        prop_assert_eq!(alignment_flips(&poses).len(), poses.len());
        if let Ok(r) = check_radius(radius) {
            prop_assert!(r.is_finite() && r > 0.0);
        }
        prop_assert!(max_degree(control_points) <= 15);
    }

    #[test]
    fn solves_return(params in params(), degree in degree(), control_points in count(), free in any::<bool>(),
                     lambda in wild()) {
        let Ok(knots) = KnotVector::clamped_uniform(degree, control_points) else { return Ok(()) };
        let data = |k: usize| Point8::repeat(k as f64);
        if let Ok(points) = interpolate(&params, data, &knots) {
            prop_assert_eq!(points.len(), control_points);
        }
        let ends = if free { Ends::Free } else { Ends::Pinned };
        if let Ok(points) = least_squares(&params, data, &knots, ends) {
            prop_assert_eq!(points.len(), control_points);
        }
        for smoothing in [Smoothing::Fixed(lambda), Smoothing::Auto] {
            if let Ok(fit) = smooth(&params, data, &knots, ends, smoothing) {
                prop_assert_eq!(fit.points.len(), control_points);
                prop_assert!(fit.points.iter().all(|p| p.iter().all(|v| v.is_finite())));
                prop_assert!(fit.score.gcv.is_none_or(|g| g.is_finite() && g >= 0.0));
            }
        }
    }

    #[test]
    fn fits_return(poses in any_poses(), stamps in prop::option::of(floats()), options in fit_options(),
                   u in wild(), resolution in resolution(), translation in wild(), angle in wild()) {
        if let Ok(design) = fit(&poses, times(&stamps).as_ref(), &options) {
            prop_assert_eq!(design.motion.curve().knots().loop_count(),
                            options.control_points.unwrap_or(poses.len()));
            prop_assert_eq!(design.motion.is_closed(), options.closed);
            let residuals = design.residuals(&poses).expect("a fit has parameters");
            if let Ok(r) = &residuals {
                prop_assert_eq!(r.per_pose.len(), poses.len());
            }
            exercise(&design.motion, u, resolution, tame(&poses));
        }
        let tolerance = Tolerance { translation, rotation_deg: Some(angle) };
        if let Ok((design, residuals)) = fit_within(&poses, times(&stamps).as_ref(), &options, tolerance) {
            prop_assert_eq!(residuals.per_pose.len(), poses.len());
            let _ = Residuals::compute(&design.motion, &poses, &[u, 0.5, 2.0]);
        }
    }

    #[test]
    fn control_point_motions_return(poses in any_poses(), options in control_options(), u in wild(),
                                    resolution in resolution()) {
        if let Ok(design) = control_motion(&poses, &options) {
            prop_assert_eq!(design.motion.curve().knots().loop_count(), poses.len());
            prop_assert_eq!(design.motion.is_closed(), options.closed);
            prop_assert!(design.residuals(&poses).is_none());
            exercise(&design.motion, u, resolution, tame(&poses));
        }
    }

    #[test]
    fn resolution_checks_return(resolution in resolution()) {
        prop_assert_eq!(check_resolution(resolution).is_ok(), (1..=MAX_RESOLUTION).contains(&resolution));
    }

}
