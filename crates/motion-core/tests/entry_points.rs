//! Every public entry point of the library, called with arbitrary counts and values:
//! each returns `Ok` or `Err` and never panics; where it returns `Ok`, a cheap
//! invariant of the result holds. Integration test: it sees only the public API.

use motion_core::bspline::{
    BSplineCurve, Ends, KnotVector, Smoothing, interpolate, least_squares, smooth,
};
use motion_core::design::{
    ControlOptions, FitOptions, KnotPlacement, Parametrization, Residuals, Tolerance,
    chord_lengths, control_motion, fit, fit_within, max_degree, parameters, place_knots,
};
use motion_core::io::{
    Export, InputFormat, OutputFormat, Time, TimeSpan, Timestamps, parse_poses, read_poses,
    write_motion, write_poses,
};
use motion_core::nalgebra::{Matrix3, Matrix4, UnitQuaternion, Vector3};
use motion_core::space::{alignment_flips, auto_radius, check_radius};
use motion_core::{
    DerivativeOrder, MAX_RESOLUTION, Method, Motion, Point8, Pose, check_resolution,
};
use proptest::prelude::*;

/// Timestamps from arbitrary floats, `None` where they cannot be times (NaN).
fn times(stamps: &Option<Vec<f64>>) -> Option<Timestamps> {
    stamps
        .clone()
        .and_then(|s| Timestamps::from_seconds(s).ok())
}

/// Any float: ordinary ones, and the ones that break code (NaN, infinities, huge,
/// tiny, negative zero).
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => 0.0..=1.0f64,
        1 => any::<f64>(),
        1 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            1e300,
            f64::MIN_POSITIVE,
            -0.0,
            0.0,
            1.0,
        ]),
    ]
}

/// Any count: small ones around the degrees, and huge ones that overflow arithmetic
/// or allocation (never huge ones that would fit in memory and take long).
fn count() -> impl Strategy<Value = usize> {
    prop_oneof![
        6 => 0..12usize,
        1 => prop::sample::select(vec![usize::MAX, usize::MAX - 1, usize::MAX / 2, 1 << 60]),
    ]
}

fn degree() -> impl Strategy<Value = usize> {
    prop_oneof![4 => 0..6usize, 1 => prop::sample::select(vec![15, 16, 100, usize::MAX])]
}

/// A pose from moderate finite numbers (a zero quaternion becomes the identity).
fn tame_pose() -> impl Strategy<Value = Pose> {
    (
        prop::array::uniform4(-1.0..1.0f64),
        prop::array::uniform3(-5.0..5.0f64),
    )
        .prop_map(|(q, t)| Pose::try_from_xyzw(q, t).unwrap_or_else(|_| Pose::identity()))
}

/// A pose with any translation, NaN and infinities included (as `Pose::new` allows).
fn wild_pose() -> impl Strategy<Value = Pose> {
    (
        prop::array::uniform4(-1.0..1.0f64),
        prop::array::uniform3(wild()),
    )
        .prop_map(|(q, t)| {
            let rotation = UnitQuaternion::try_new(
                motion_core::nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]),
                1e-6,
            )
            .unwrap_or_else(UnitQuaternion::identity);
            Pose::new(rotation, Vector3::from(t))
        })
}

fn poses(pose: impl Strategy<Value = Pose>) -> impl Strategy<Value = Vec<Pose>> {
    prop::collection::vec(pose, 0..14)
}

fn any_poses() -> impl Strategy<Value = Vec<Pose>> {
    prop_oneof![poses(tame_pose()), poses(wild_pose())]
}

fn floats() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(wild(), 0..20)
}

/// Sorted parameters in `[0, 1]` from 0 to 1 most of the time, anything else sometimes.
fn params() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(0.0..=1.0f64, 0..16).prop_map(|mut u| {
            u.sort_by(f64::total_cmp);
            if let Some(first) = u.first_mut() {
                *first = 0.0;
            }
            if let Some(last) = u.last_mut() {
                *last = 1.0;
            }
            u
        }),
        floats(),
    ]
}

fn placement() -> impl Strategy<Value = KnotPlacement> {
    prop_oneof![
        Just(KnotPlacement::Uniform),
        Just(KnotPlacement::Average),
        floats().prop_map(KnotPlacement::Given),
    ]
}

fn method() -> impl Strategy<Value = Method> {
    prop::sample::select(Method::ALL.to_vec())
}

fn parametrization() -> impl Strategy<Value = Parametrization> {
    prop::sample::select(Parametrization::ALL.to_vec())
}

/// Options that often work (so that results get checked), or anything.
fn fit_options() -> impl Strategy<Value = FitOptions> {
    let likely = (
        1..5usize,
        prop::option::of(2..14usize),
        method(),
        prop::sample::select(vec![Parametrization::Chord, Parametrization::Uniform]),
        prop::sample::select(vec![KnotPlacement::Average, KnotPlacement::Uniform]),
        any::<bool>(),
        any::<bool>(),
        Just(None),
        prop_oneof![
            2 => Just(None),
            1 => Just(Some(Smoothing::Auto)),
            1 => (0.0..1.0f64).prop_map(|l| Some(Smoothing::Fixed(l))),
        ],
    );
    let any = (
        degree(),
        prop::option::of(count()),
        method(),
        parametrization(),
        placement(),
        any::<bool>(),
        any::<bool>(),
        prop::option::of(wild()),
        prop::option::of(prop_oneof![
            Just(Smoothing::Auto),
            wild().prop_map(Smoothing::Fixed)
        ]),
    );
    prop_oneof![2 => likely, 1 => any].prop_map(
        |(degree, control_points, method, params, knots, free, align, radius, smoothing)| {
            FitOptions {
                degree,
                control_points,
                method,
                params,
                knots,
                ends: if free { Ends::Free } else { Ends::Pinned },
                align,
                radius,
                smoothing,
            }
        },
    )
}

/// Options that often work, or anything.
fn control_options() -> impl Strategy<Value = ControlOptions> {
    let likely = (
        1..5usize,
        method(),
        Just(KnotPlacement::Uniform),
        prop::option::of(prop::collection::vec(0.1..10.0f64, 0..14)),
        any::<bool>(),
        Just(None),
    );
    let any = (
        degree(),
        method(),
        placement(),
        prop::option::of(floats()),
        any::<bool>(),
        prop::option::of(wild()),
    );
    prop_oneof![2 => likely, 1 => any].prop_map(
        |(degree, method, knots, weights, align, radius)| ControlOptions {
            degree,
            method,
            knots,
            weights,
            align,
            radius,
        },
    )
}

fn resolution() -> impl Strategy<Value = usize> {
    prop_oneof![
        6 => 0..40usize,
        1 => prop::sample::select(vec![MAX_RESOLUTION + 1, usize::MAX - 1, usize::MAX]),
    ]
}

/// Whether every input number is moderate, so that results must be finite.
fn tame(poses: &[Pose]) -> bool {
    poses
        .iter()
        .all(|p| p.translation().iter().all(|v| v.abs() <= 1e6))
}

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
    fn parsing_any_bytes_returns(bytes in prop::collection::vec(any::<u8>(), 0..200),
                                 format in prop::option::of(prop::sample::select(InputFormat::ALL.to_vec()))) {
        let parsed = parse_poses(&bytes, format);
        let read = read_poses(&bytes[..], format);
        prop_assert_eq!(parsed.is_ok(), read.is_ok());
        if let Ok(t) = parsed {
            if let Some(stamps) = &t.timestamps {
                prop_assert_eq!(stamps.len(), t.poses.len());
            }
            for p in &t.poses {
                prop_assert!((p.rotation().norm() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn parsing_number_lines_returns(rows in prop::collection::vec(prop::collection::vec(wild(), 0..14), 0..8),
                                    json in any::<bool>()) {
        let text: String = if json {
            let poses: Vec<String> = rows.iter().map(|r| format!(
                "{{\"rotation\": {:?}, \"translation\": {:?}}}", r.iter().take(4).collect::<Vec<_>>(),
                r.iter().skip(4).take(3).collect::<Vec<_>>())).collect();
            format!("{{\"poses\": [{}]}}", poses.join(","))
        } else {
            rows.iter().map(|r| r.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(" ") + "\n").collect()
        };
        if let Ok(t) = parse_poses(text.as_bytes(), None) {
            prop_assert!(!t.poses.is_empty());
            prop_assert!(t.poses.iter().all(|p| p.translation().iter().all(|v| v.is_finite())));
        }
    }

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
            prop_assert_eq!(design.motion.curve().control_points().len(),
                            options.control_points.unwrap_or(poses.len()));
            let residuals = design.residuals(&poses).expect("a fit has parameters");
            if let Ok(r) = &residuals {
                prop_assert_eq!(r.per_pose.len(), poses.len());
            }
            exercise(&design.motion, u, resolution, tame(&poses));
            write_everything(&design, resolution, residuals.as_ref().ok());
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
            prop_assert_eq!(design.motion.curve().control_points().len(), poses.len());
            prop_assert!(design.residuals(&poses).is_none());
            exercise(&design.motion, u, resolution, tame(&poses));
            write_everything(&design, resolution, None);
        }
    }

    #[test]
    fn resolution_checks_return(resolution in resolution()) {
        prop_assert_eq!(check_resolution(resolution).is_ok(), (1..=MAX_RESOLUTION).contains(&resolution));
    }

    #[test]
    fn writing_poses_returns(poses in any_poses(), stamps in prop::option::of(floats()),
                             format in prop::sample::select(InputFormat::ALL.to_vec())) {
        let mut out = Vec::new();
        if write_poses(&poses, times(&stamps).as_ref(), format, &mut out).is_ok() && tame(&poses) && !poses.is_empty() {
            let back = parse_poses(&out, Some(format));
            prop_assert!(back.is_ok(), "{:?}", back);
            prop_assert_eq!(back.unwrap().poses.len(), poses.len());
        }
    }
}

/// Writes the motion in every output format to memory; where that succeeds, the text
/// formats hold a header and `resolution + 1` frames.
fn write_everything(
    design: &motion_core::design::Design,
    resolution: usize,
    residuals: Option<&Residuals>,
) {
    // writing streams frames without a bound on time, so huge resolutions only get checked
    let resolution = if resolution > 40 {
        usize::MAX
    } else {
        resolution
    };
    for format in OutputFormat::ALL {
        for velocities in [false, true] {
            let export = Export {
                design,
                resolution,
                velocities,
                time_span: Some(TimeSpan {
                    first: Time::Seconds(0.0),
                    last: Time::Seconds(f64::NAN),
                }),
                data_times: None,
                residuals,
                gltf: Default::default(),
            };
            let mut out = Vec::new();
            let text_rows = matches!(format, OutputFormat::Csv | OutputFormat::Tum);
            if write_motion(format, &export, &mut out).is_ok() && text_rows {
                let lines = out.split(|&b| b == b'\n').filter(|l| !l.is_empty()).count();
                assert_eq!(lines, resolution + 2, "{format}");
            }
        }
    }
}
