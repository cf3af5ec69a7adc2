//! The invariants of docs/math.md §6, as unit and property tests.

use proptest::prelude::*;

use super::*;
use crate::bspline::basis::{BasisValues, basis_functions, find_span};

fn pose(q: [f64; 4], t: [f64; 3]) -> Pose {
    Pose::try_from_xyzw(q, t).unwrap()
}

/// A helix of poses turning about a tilted axis.
fn helix(count: usize) -> Vec<Pose> {
    (0..count)
        .map(|k| {
            let a = 0.7 * k as f64;
            pose(
                [0.3 * (a / 2.).sin(), 0.1, (a / 2.).sin(), (a / 2.).cos()],
                [2. * a.cos(), 2. * a.sin(), 0.5 * a],
            )
        })
        .collect()
}

fn max_matrix_difference(a: &Motion, b: &Motion, resolution: usize) -> f64 {
    let (fa, fb) = (a.sample(resolution).unwrap(), b.sample(resolution).unwrap());
    fa.iter()
        .zip(&fb)
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
}

#[test]
fn interpolation_hits_every_pose_for_every_option() {
    let poses = helix(9);
    let scale = poses
        .iter()
        .map(|p| p.translation().amax())
        .fold(1.0, f64::max);
    for method in Method::ALL {
        for params in [
            Parametrization::Uniform,
            Parametrization::Chord,
            Parametrization::Centripetal,
        ] {
            for knots in [KnotPlacement::Average, KnotPlacement::Uniform] {
                for degree in 1..=5 {
                    let options = FitOptions {
                        degree,
                        method,
                        params,
                        knots: knots.clone(),
                        ..Default::default()
                    };
                    let design = match fit(&poses, None, &options) {
                        Ok(d) => d,
                        // uniform knots with chord-like parameters may starve a control point
                        Err(MotionError::SchoenbergWhitney { .. })
                            if knots == KnotPlacement::Uniform =>
                        {
                            continue;
                        }
                        Err(e) => panic!("{method} {params} {knots} p={degree}: {e}"),
                    };
                    assert_eq!(design.mode, Mode::Interpolation);
                    let r = design.residuals(&poses).unwrap().unwrap();
                    assert!(
                        r.max_translation() < 1e-12 * scale,
                        "{method} {params} p={degree}: {r:?}"
                    );
                    assert!(r.max_rotation_deg() < 1e-9, "{method} {params} p={degree}");
                    for (k, &u) in design.params.as_ref().unwrap().iter().enumerate() {
                        assert!(
                            design
                                .motion
                                .pose_at(u)
                                .unwrap()
                                .approx_eq(&poses[k], 1e-12 * scale)
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn fitting_samples_of_a_translation_spline_returns_it() {
    // With one rotation throughout, A(u) is that unit quaternion, so every sampled
    // pose's image lies on the spline itself.
    let q = [0.2, -0.1, 0.4, 0.9];
    let control: Vec<Pose> = [
        [0., 0., 0.],
        [1., 3., 0.],
        [4., 2., 1.],
        [5., -1., 2.],
        [7., 0., 0.],
    ]
    .iter()
    .map(|&t| pose(q, t))
    .collect();
    let truth = control_motion(
        &control,
        &ControlOptions {
            degree: 3,
            ..Default::default()
        },
    )
    .unwrap();
    let knots = truth.motion.curve().knots().as_slice().to_vec();
    let samples: Vec<Pose> = (0..=60)
        .map(|k| truth.motion.pose_at(k as f64 / 60.0).unwrap())
        .collect();
    for ends in [Ends::Pinned, Ends::Free] {
        let options = FitOptions {
            control_points: Some(5),
            params: Parametrization::Uniform,
            knots: KnotPlacement::Given(knots.clone()),
            ends,
            ..Default::default()
        };
        let design = fit(&samples, None, &options).unwrap();
        assert_eq!(design.mode, Mode::Approximation);
        for (a, b) in design
            .motion
            .curve()
            .control_points()
            .iter()
            .zip(truth.motion.curve().control_points())
        {
            assert!((a - b).amax() < 1e-12, "{ends:?}: {a} vs {b}");
        }
    }
}

#[test]
fn pinned_approximation_keeps_the_end_poses() {
    let poses = helix(20);
    for method in Method::ALL {
        let options = FitOptions {
            control_points: Some(6),
            method,
            ..Default::default()
        };
        let design = fit(&poses, None, &options).unwrap();
        let r = design.residuals(&poses).unwrap().unwrap();
        assert!(r.per_pose[0].translation < 1e-12 && r.per_pose[19].translation < 1e-12);
        assert!(
            r.max_translation() > 1e-3,
            "an approximation does not interpolate"
        );
        let free = fit(
            &poses,
            None,
            &FitOptions {
                ends: Ends::Free,
                ..options
            },
        )
        .unwrap();
        let rf = free.residuals(&poses).unwrap().unwrap();
        assert!(
            rf.rms_translation() <= r.rms_translation() * 1.0001 + 1e-12,
            "free ends fit at least as well"
        );
    }
}

#[test]
fn sign_flips_change_nothing_with_alignment() {
    let poses = helix(7);
    let flipped: Vec<Pose> = poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            if k % 3 != 1 {
                p.with_flipped_sign()
            } else {
                *p
            }
        })
        .collect();
    for method in Method::ALL {
        let options = FitOptions {
            method,
            control_points: Some(5),
            ..Default::default()
        };
        let a = fit(&poses, None, &options).unwrap();
        let b = fit(&flipped, None, &options).unwrap();
        assert!(
            max_matrix_difference(&a.motion, &b.motion, 50) < 1e-12,
            "{method}"
        );
        let ca = control_motion(
            &poses,
            &ControlOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        let cb = control_motion(
            &flipped,
            &ControlOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(
            max_matrix_difference(&ca.motion, &cb.motion, 50) < 1e-12,
            "{method}"
        );
    }
}

#[test]
fn alignment_matters_without_it() {
    let poses = helix(5);
    let mut flipped = poses.clone();
    flipped[2] = flipped[2].with_flipped_sign();
    let options = FitOptions {
        align: false,
        control_points: Some(4),
        ..Default::default()
    };
    let a = fit(&poses, None, &options).unwrap();
    let b = fit(&flipped, None, &options).unwrap();
    assert!(max_matrix_difference(&a.motion, &b.motion, 50) > 1e-3);
    let aligned = fit(&flipped, None, &FitOptions::default()).unwrap();
    assert_eq!(aligned.flipped, vec![2]);
}

#[test]
fn polar_approaches_dual_quaternion_as_the_radius_grows() {
    let poses = helix(6);
    let mut previous = f64::INFINITY;
    for radius in [1.0, 10.0, 100.0, 1e3, 1e4] {
        let options = FitOptions {
            control_points: Some(4),
            method: Method::Polar,
            radius: Some(radius),
            ..Default::default()
        };
        // same parameters for both: chord lengths depend on the radius
        let polar = fit(&poses, None, &options).unwrap();
        let dq_same = fit(
            &poses,
            None,
            &FitOptions {
                radius: Some(radius),
                ..options.clone()
            }
            .with_method(Method::DualQuat),
        )
        .unwrap();
        let d = max_matrix_difference(&polar.motion, &dq_same.motion, 40);
        assert!(d < previous, "R = {radius}: {d} >= {previous}");
        previous = d;
    }
    assert!(previous < 1e-5, "{previous}");
}

impl FitOptions {
    fn with_method(self, method: Method) -> Self {
        Self { method, ..self }
    }
}

#[test]
fn checks_counts_with_actionable_messages() {
    let poses = helix(4);
    let e = fit(&poses[..1], None, &FitOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            MotionError::TooFewPoses {
                found: 1,
                needed: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = fit(
        &poses,
        None,
        &FitOptions {
            degree: 0,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "degree 0 is out of range: choose a degree from 1 to 3 (one less than the number of poses)"
    );
    let e = fit(
        &poses,
        None,
        &FitOptions {
            degree: 4,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(
        e,
        MotionError::DegreeOutOfRange {
            degree: 4,
            max: 3,
            ..
        }
    ));
    let e = fit(
        &poses,
        None,
        &FitOptions {
            control_points: Some(5),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "5 control points are out of range: with degree 3 and 4 poses choose 4 to 4 (4 interpolates, fewer approximate)"
    );
    let e = fit(
        &poses,
        None,
        &FitOptions {
            degree: 2,
            control_points: Some(2),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(
        e,
        MotionError::ControlCountOutOfRange { min: 3, max: 4, .. }
    ));
    let e = fit(
        &poses,
        None,
        &FitOptions {
            radius: Some(-1.0),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, MotionError::InvalidRadius { .. }));
    let e = control_motion(
        &poses,
        &ControlOptions {
            weights: Some(vec![1.0; 3]),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, MotionError::Weights(_)));
    let e = control_motion(
        &poses,
        &ControlOptions {
            knots: KnotPlacement::Given(vec![0.0; 8]),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, MotionError::Knots(_)));
}

#[test]
fn coincident_poses_stop_chord_interpolation_only() {
    let mut poses = helix(5);
    poses[3] = poses[2];
    let e = fit(&poses, None, &FitOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            MotionError::CoincidentPoses {
                first: 2,
                second: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        fit(
            &poses,
            None,
            &FitOptions {
                params: Parametrization::Uniform,
                ..Default::default()
            }
        )
        .is_ok()
    );
    assert!(
        fit(
            &poses,
            None,
            &FitOptions {
                control_points: Some(4),
                ..Default::default()
            }
        )
        .is_ok()
    );
}

#[test]
fn repeated_timestamps_stop_time_interpolation_only() {
    // like TUM fr2_desk: one instant written twice, with two different poses
    let poses = helix(40);
    let mut seconds: Vec<f64> = (0..40).map(|k| 100.0 + 0.1 * k as f64).collect();
    seconds[21] = seconds[20];
    let times = crate::time::Timestamps::from_seconds(seconds).unwrap();
    let options = |ctrl| FitOptions {
        params: Parametrization::Time,
        control_points: ctrl,
        ..Default::default()
    };
    let e = fit(&poses, Some(&times), &options(None)).unwrap_err();
    assert!(
        matches!(&e, MotionError::RepeatedTimestamp { first: 20, second: 21, time } if time == "102.0"),
        "{e}"
    );
    // approximation takes both poses as two data terms at one parameter
    let design = fit(&poses, Some(&times), &options(Some(12))).unwrap();
    let params = design.params.as_deref().unwrap();
    assert_eq!(params[20], params[21]);
    let residuals = design.residuals(&poses).unwrap().unwrap();
    assert!(residuals.max_translation().is_finite());
    // the pinned ends still hold
    assert!(
        design
            .motion
            .pose_at(1.0)
            .unwrap()
            .approx_eq(&poses[39], 1e-9)
    );
}

#[test]
fn starved_control_points_are_a_schoenberg_whitney_error() {
    // chord parameters crowd into the first half: most of the length is in one step
    let mut poses: Vec<Pose> = (0..8)
        .map(|k| pose([0., 0., 0., 1.], [0.01 * k as f64, 0., 0.]))
        .collect();
    poses.push(pose([0., 0., 0., 1.], [100., 0., 0.]));
    let options = FitOptions {
        knots: KnotPlacement::Uniform,
        control_points: Some(7),
        ..Default::default()
    };
    let e = fit(&poses, None, &options).unwrap_err();
    assert!(matches!(e, MotionError::SchoenbergWhitney { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("use fewer control points, average knots, or other parameters")
    );
}

#[test]
fn tolerance_search_finds_a_small_count_within_tolerance() {
    let poses = helix(40);
    let options = FitOptions::default();
    let tolerance = Tolerance {
        translation: 0.05,
        rotation_deg: Some(2.0),
    };
    let (design, residuals) = fit_within(&poses, None, &options, tolerance).unwrap();
    let ctrl = design.motion.curve().control_points().len();
    assert!(residuals.within(tolerance));
    assert!(ctrl < 40, "{ctrl}");
    let fewer = fit(
        &poses,
        None,
        &FitOptions {
            control_points: Some(ctrl - 1),
            ..options
        },
    )
    .unwrap();
    assert!(!fewer.residuals(&poses).unwrap().unwrap().within(tolerance));
}

/// A noisy helix: smoothing has something to remove.
fn noisy_helix(count: usize) -> Vec<Pose> {
    (0..count)
        .map(|k| {
            let a = 0.05 * k as f64;
            let wobble = 0.01 * ((k * 7919 % 101) as f64 / 50.0 - 1.0);
            pose(
                [0.0, 0.0, (a / 2.).sin(), (a / 2.).cos()],
                [a.cos() + wobble, a.sin() - wobble, 0.2 * a],
            )
        })
        .collect()
}

#[test]
fn smoothing_zero_is_the_plain_fit_and_auto_smooths() {
    let poses = noisy_helix(120);
    for ctrl in [40, 120] {
        for ends in [Ends::Pinned, Ends::Free] {
            let plain = FitOptions {
                control_points: Some(ctrl),
                params: Parametrization::Uniform,
                ends,
                ..Default::default()
            };
            let base = fit(&poses, None, &plain).unwrap();
            let zero = fit(
                &poses,
                None,
                &FitOptions {
                    smoothing: Some(Smoothing::Fixed(0.0)),
                    ..plain.clone()
                },
            )
            .unwrap();
            assert_eq!(
                base.motion.curve().control_points(),
                zero.motion.curve().control_points()
            );
            assert_eq!(base.mode, zero.mode);
            assert_eq!(zero.smoothing.unwrap().lambda, 0.0);
            assert!(base.smoothing.is_none());
            let auto = fit(
                &poses,
                None,
                &FitOptions {
                    smoothing: Some(Smoothing::Auto),
                    ..plain.clone()
                },
            )
            .unwrap();
            assert_eq!(auto.mode, Mode::Approximation);
            let score = auto.smoothing.unwrap();
            assert!(score.lambda > 0.0 && score.gcv.unwrap() > 0.0);
            assert!(score.trace < ctrl as f64, "{ctrl} {ends:?}: {score:?}");
            // the smoothed motion bends less than the plain one: second differences of
            // its control points
            let bending = |d: &Design| -> f64 {
                d.motion
                    .curve()
                    .control_points()
                    .windows(3)
                    .map(|w| (w[0] - w[1] * 2.0 + w[2]).norm_squared())
                    .sum()
            };
            assert!(bending(&auto) < bending(&base), "{ctrl} {ends:?}");
            if ends == Ends::Pinned {
                let last = auto.motion.pose_at(1.0).unwrap();
                assert!(last.approx_eq(&poses[119], 1e-9));
            }
        }
    }
}

#[test]
fn smoothing_checks_its_options() {
    let poses = noisy_helix(30);
    let with = |degree: usize, smoothing: Smoothing| FitOptions {
        degree,
        smoothing: Some(smoothing),
        ..Default::default()
    };
    let err = fit(&poses, None, &with(1, Smoothing::Auto)).unwrap_err();
    assert!(
        matches!(err, MotionError::SmoothingDegree { degree: 1 }),
        "{err}"
    );
    assert!(err.to_string().contains("degree 2 or more"), "{err}");
    for lambda in [-1e-3, f64::NAN] {
        let err = fit(&poses, None, &with(3, Smoothing::Fixed(lambda))).unwrap_err();
        assert!(matches!(err, MotionError::InvalidSmoothing { .. }), "{err}");
    }
    let err = fit_within(
        &poses,
        None,
        &with(3, Smoothing::Auto),
        Tolerance {
            translation: 0.1,
            rotation_deg: None,
        },
    )
    .unwrap_err();
    assert!(matches!(err, MotionError::ToleranceWithSmoothing), "{err}");
}

#[test]
fn smoothing_takes_repeated_timestamps_with_as_many_control_points() {
    let poses = noisy_helix(40);
    let mut times: Vec<f64> = (0..40).map(|k| k as f64 * 0.1).collect();
    times[20] = times[19];
    let stamps = crate::time::Timestamps::from_seconds(times).unwrap();
    let options = FitOptions {
        params: Parametrization::Time,
        ..Default::default()
    };
    assert!(matches!(
        fit(&poses, Some(&stamps), &options),
        Err(MotionError::RepeatedTimestamp { .. })
    ));
    let smoothed = FitOptions {
        smoothing: Some(Smoothing::Fixed(1e-6)),
        ..options
    };
    let design = fit(&poses, Some(&stamps), &smoothed).unwrap();
    assert_eq!(design.motion.curve().control_points().len(), 40);
}

#[test]
fn nurbs_book_example_2_3_basis_and_span() {
    let knots = [0., 0., 0., 1., 2., 3., 4., 4., 5., 5., 5.];
    assert_eq!(find_span(7, 2, 2.5, &knots), 4);
    let mut n: BasisValues = Default::default();
    basis_functions(4, 2.5, 2, &knots, &mut n);
    assert_eq!(&n[..3], &[0.125, 0.75, 0.125]);
    let d = crate::bspline::basis::basis_derivatives(4, 2.5, 2, 1, &knots);
    assert_eq!(&d[1][..3], &[-0.5, 0.0, 0.5]);
}

fn arb_quaternion() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("non-zero", |q| q.iter().map(|v| v * v).sum::<f64>() > 1e-3)
}

fn arb_poses(max: usize) -> impl Strategy<Value = Vec<Pose>> {
    prop::collection::vec(
        (arb_quaternion(), prop::array::uniform3(-50.0f64..50.0)),
        2..max,
    )
    .prop_map(|v| v.into_iter().map(|(q, t)| pose(q, t)).collect())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn partition_of_unity(interior in prop::collection::vec(0.0f64..1.0, 0..8), degree in 1usize..6, u in 0.0f64..=1.0) {
        let mut interior = interior;
        interior.sort_by(f64::total_cmp);
        let mut knots = vec![0.0; degree + 1];
        knots.extend(interior.iter().copied());
        knots.extend(std::iter::repeat_n(1.0, degree + 1));
        let n = knots.len() - degree - 2;
        let span = find_span(n, degree, u, &knots);
        prop_assume!(knots[span] < knots[span + 1]);
        let mut b: BasisValues = Default::default();
        basis_functions(span, u, degree, &knots, &mut b);
        let sum: f64 = b[..=degree].iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-12);
        prop_assert!(b[..=degree].iter().all(|v| *v >= -1e-15));
    }

    #[test]
    fn fits_are_finite_and_orthonormal_or_a_clear_error(
        poses in arb_poses(14),
        degree in 1usize..5,
        ctrl_less in 0usize..6,
        method in prop::sample::select(Method::ALL.to_vec()),
        params in prop::sample::select(vec![Parametrization::Uniform, Parametrization::Chord, Parametrization::Centripetal]),
        free in any::<bool>(),
    ) {
        let count = poses.len();
        let degree = degree.min(count - 1);
        let ctrl = count.saturating_sub(ctrl_less).max(degree + 1);
        let options = FitOptions {
            degree, control_points: Some(ctrl), method, params,
            ends: if free { Ends::Free } else { Ends::Pinned }, ..Default::default()
        };
        match fit(&poses, None, &options) {
            Ok(design) => {
                for m in design.motion.sample(37).unwrap() {
                    prop_assert!(m.iter().all(|v| v.is_finite()));
                    let r = m.fixed_view::<3, 3>(0, 0);
                    prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-12);
                }
                if ctrl == count {
                    let r = design.residuals(&poses).unwrap().unwrap();
                    prop_assert!(r.max_translation() < 1e-8, "{:?}", r.max_translation());
                }
            }
            Err(e) => prop_assert!(
                matches!(e, MotionError::Singular { .. } | MotionError::SchoenbergWhitney { .. }),
                "unexpected error {}", e
            ),
        }
    }

    #[test]
    fn control_motions_start_and_end_on_the_poses(poses in arb_poses(10), degree in 1usize..4, method in prop::sample::select(Method::ALL.to_vec())) {
        let degree = degree.min(poses.len() - 1);
        let design = control_motion(&poses, &ControlOptions { degree, method, ..Default::default() }).unwrap();
        prop_assert!(design.motion.pose_at(0.0).unwrap().approx_eq(&poses[0], 1e-9));
        prop_assert!(design.motion.pose_at(1.0).unwrap().approx_eq(&poses[poses.len() - 1], 1e-9));
    }
}
