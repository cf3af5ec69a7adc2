//! Closed (periodic) motions, docs/math.md §16: the seam, the residuals, the errors.

use super::*;
use crate::DerivativeOrder;

fn pose(q: [f64; 4], t: [f64; 3]) -> Pose {
    Pose::try_from_xyzw(q, t).unwrap()
}

/// `count` poses round a circle, the body turning twice about z on the way (so its
/// quaternion comes back) and nodding about x.
fn circle(count: usize) -> Vec<Pose> {
    (0..count)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / count as f64;
            // a half angle of `a` about z: two full turns over the loop
            let (s, c) = a.sin_cos();
            let nod = 0.2 * (3.0 * a).sin();
            pose(
                [nod * c, nod * s, s, c],
                [3.0 * a.cos(), 2.0 * a.sin(), 0.4 * (2.0 * a).sin()],
            )
        })
        .collect()
}

/// Random-looking poses whose rotations stay near the identity, in a loop.
fn scattered(count: usize) -> Vec<Pose> {
    let r = |k: usize, salt: f64| ((k as f64 + salt) * 12.9898).sin() * 43758.5453 % 1.0;
    (0..count)
        .map(|k| {
            pose(
                [0.3 * r(k, 1.), 0.3 * r(k, 2.), 0.3 * r(k, 3.), 1.0],
                [5.0 * r(k, 4.), 5.0 * r(k, 5.), 5.0 * r(k, 6.)],
            )
        })
        .collect()
}

fn closed(degree: usize, method: Method) -> FitOptions {
    FitOptions {
        degree,
        method,
        closed: true,
        ..Default::default()
    }
}

/// The largest difference of frame, velocity and acceleration (those the degree makes
/// continuous) between `u = 1` and `u = 0`.
fn seam_jump(motion: &Motion) -> f64 {
    let order = match motion.degree() {
        1 => DerivativeOrder::Pose,
        2 => DerivativeOrder::Velocity,
        _ => DerivativeOrder::Acceleration,
    };
    let (a, b) = (
        motion.frame_at(0.0, order).unwrap(),
        motion.frame_at(1.0, order).unwrap(),
    );
    let mut jump = (a.pose.to_matrix() - b.pose.to_matrix()).amax();
    if let (Some(va), Some(vb)) = (a.velocity, b.velocity) {
        jump = jump
            .max((va.linear - vb.linear).amax())
            .max((va.angular - vb.angular).amax());
    }
    if let (Some(aa), Some(ab)) = (a.acceleration, b.acceleration) {
        jump = jump
            .max((aa.linear - ab.linear).amax())
            .max((aa.angular - ab.angular).amax());
    }
    jump
}

#[test]
fn closed_interpolation_hits_every_pose_and_has_no_seam() {
    for poses in [circle(12), scattered(9), circle(41)] {
        for method in Method::ALL {
            for params in [
                Parametrization::Uniform,
                Parametrization::Chord,
                Parametrization::Centripetal,
            ] {
                for degree in 1..=5 {
                    let options = FitOptions {
                        params,
                        ..closed(degree, method)
                    };
                    let design = fit(&poses, None, &options).unwrap();
                    assert!(design.motion.is_closed());
                    assert_eq!(design.mode, Mode::Interpolation);
                    let r = design.residuals(&poses).unwrap().unwrap();
                    assert!(
                        r.max_translation() < 1e-10 && r.max_rotation_deg() < 1e-8,
                        "{method:?} {params:?} p {degree}: {} {}",
                        r.max_translation(),
                        r.max_rotation_deg()
                    );
                    let jump = seam_jump(&design.motion);
                    assert!(jump < 1e-9, "{method:?} {params:?} p {degree}: seam {jump}");
                    assert_eq!(design.motion.control_poses().len(), poses.len());
                }
            }
        }
    }
}

#[test]
fn an_open_fit_of_the_same_loop_has_a_seam() {
    // the reference the seam test must beat: an open fit through the same poses
    // and back to the first does not join smoothly
    let mut poses = circle(12);
    poses.push(poses[0]);
    let open = fit(&poses, None, &FitOptions::default()).unwrap();
    assert!(seam_jump(&open.motion) > 1e-3);
}

#[test]
fn every_derivative_below_the_degree_is_continuous_at_the_seam() {
    // the curve in image space: derivatives up to p - 1 by the basis, compared across
    // the seam on the raw control points; derivative p jumps there in general
    let poses = scattered(11);
    for degree in 2..=5 {
        let design = fit(&poses, None, &closed(degree, Method::DualQuat)).unwrap();
        let curve = design.motion.curve();
        let knots = curve.knots().as_slice();
        let p = degree;
        let value = |u: f64, order: usize| {
            let span = curve.knots().find_span(u);
            let d = crate::bspline::basis::basis_derivatives(span, u, p, order, knots);
            (0..=p).fold(Point8::zeros(), |acc, i| {
                acc + curve.control_points()[span - p + i] * d[order][i]
            })
        };
        for order in 0..p {
            let jump = (value(1.0, order) - value(0.0, order)).amax();
            let size = value(0.5, order).amax().max(1.0);
            assert!(jump < 1e-9 * size, "p {p} order {order}: {jump}");
        }
    }
}

#[test]
fn closed_approximation_beats_an_open_fit_of_its_size_on_a_loop() {
    let poses = circle(60);
    for method in Method::ALL {
        let options = FitOptions {
            control_points: Some(12),
            ..closed(3, method)
        };
        let design = fit(&poses, None, &options).unwrap();
        assert_eq!(design.mode, Mode::Approximation);
        assert_eq!(design.motion.curve().knots().loop_count(), 12);
        let r = design.residuals(&poses).unwrap().unwrap();
        assert!(seam_jump(&design.motion) < 1e-9);
        // an open fit with as many control points, pinned to the first and last pose
        let mut looped = poses.clone();
        looped.push(poses[0]);
        let open = fit(
            &looped,
            None,
            &FitOptions {
                control_points: Some(12),
                method,
                ..Default::default()
            },
        )
        .unwrap();
        let ro = open.residuals(&looped).unwrap().unwrap();
        assert!(
            r.rms_translation() < ro.rms_translation(),
            "{method:?}: closed {} open {}",
            r.rms_translation(),
            ro.rms_translation()
        );
        assert!(r.max_translation() < 0.05, "{}", r.max_translation());
    }
}

#[test]
fn closed_control_motion_repeats_its_first_points() {
    let poses = circle(7);
    let design = control_motion(
        &poses,
        &ControlOptions {
            degree: 3,
            closed: true,
            weights: Some(vec![1., 2., 1., 0.5, 1., 3., 1.]),
            ..Default::default()
        },
    )
    .unwrap();
    let curve = design.motion.curve();
    assert_eq!(curve.control_points().len(), 10);
    assert_eq!(curve.weights()[7..], curve.weights()[..3]);
    assert!(seam_jump(&design.motion) < 1e-9);
    // moving a control pose moves its copy: still closed
    let up = Pose::new(
        nalgebra::UnitQuaternion::identity(),
        nalgebra::Vector3::new(0., 0., 1.),
    );
    let moved = design.motion.with_control_displaced(1, &up).unwrap();
    assert!(seam_jump(&moved) < 1e-9);
    assert!(design.motion.with_control_displaced(7, &up).is_none());
}

#[test]
fn bad_loops_are_refused_with_what_to_change() {
    let poses = circle(12);
    let e = fit(&poses[..2], None, &closed(1, Method::DualQuat)).unwrap_err();
    assert!(
        matches!(e, MotionError::TooFewPoses { needed: 3, .. }),
        "{e}"
    );
    let e = fit(&poses[..4], None, &closed(4, Method::DualQuat)).unwrap_err();
    assert!(
        matches!(
            e,
            MotionError::DegreeOutOfRange {
                degree: 4,
                max: 3,
                ..
            }
        ),
        "{e}"
    );
    let timed = FitOptions {
        params: Parametrization::Time,
        ..closed(3, Method::DualQuat)
    };
    assert!(matches!(
        fit(&poses, None, &timed),
        Err(MotionError::MissingTimestamps)
    ));
    let mut stalled = vec![0.0; 11];
    stalled.push(1.0);
    let stalled = crate::time::Timestamps::from_seconds(stalled).unwrap();
    let e = fit(&poses, Some(&stalled), &timed).unwrap_err();
    assert!(matches!(e, MotionError::ClosedTimeParameters), "{e}");
    let mut repeated = poses.clone();
    repeated.push(poses[0]);
    assert!(matches!(
        fit(&repeated, None, &closed(3, Method::DualQuat)),
        Err(MotionError::LoopRepeatsStart { last: 12 })
    ));
    // a closing step of exactly half a turn about z: neither sign is the shorter way
    let half_turn: Vec<Pose> = (0..4)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 * k as f64 / 3.0;
            pose([0., 0., a.sin(), a.cos()], [k as f64, (k * k) as f64, 0.])
        })
        .collect();
    let e = fit(&half_turn, None, &closed(2, Method::DualQuat)).unwrap_err();
    assert!(
        matches!(e, MotionError::ClosedHemisphere { last: 3, first: 0 }),
        "{e}"
    );
    assert!(e.to_string().contains("pose 3 back to pose 0"), "{e}");
    let e = control_motion(
        &half_turn,
        &ControlOptions {
            degree: 2,
            closed: true,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, MotionError::ClosedHemisphere { .. }));
}

#[test]
fn time_parameters_close_the_loop_one_median_step_after_the_last_time() {
    let poses = circle(12);
    // steps of 1 s but one of 3 s: the median step closes the loop
    let mut times: Vec<f64> = (0..12).map(|k| 100.0 + k as f64).collect();
    times.iter_mut().skip(5).for_each(|t| *t += 2.0);
    let tau = crate::time::Timestamps::from_seconds(times.clone()).unwrap();
    let options = FitOptions {
        params: Parametrization::Time,
        ..closed(3, Method::DualQuat)
    };
    let design = fit(&poses, Some(&tau), &options).unwrap();
    let span = fit_time_span(&options, Some(&tau)).unwrap();
    assert_eq!(span.seconds(), 14.0);
    let params = design.params.as_ref().unwrap();
    for (k, t) in times.iter().enumerate() {
        assert!((params[k] - (t - 100.0) / 14.0).abs() < 1e-15);
    }
    let r = design.residuals(&poses).unwrap().unwrap();
    assert!(r.max_translation() < 1e-10);
    assert!(seam_jump(&design.motion) < 1e-9);
    // an open fit's span ends at the last time
    let open = FitOptions {
        closed: false,
        ..options
    };
    assert_eq!(fit_time_span(&open, Some(&tau)).unwrap().seconds(), 13.0);
}

#[test]
fn the_arc_length_of_a_loop_runs_round_the_closing_span() {
    // the closed interpolation of a circle of radius 3 (no turning): close to 2 pi 3,
    // measured against a fine polyline of the motion's own samples
    let poses: Vec<Pose> = (0..16)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 16.0;
            pose([0., 0., 0., 1.], [3.0 * a.cos(), 3.0 * a.sin(), 0.0])
        })
        .collect();
    let design = fit(&poses, None, &closed(3, Method::DualQuat)).unwrap();
    let table = crate::arc::ArcTable::new(&design.motion).unwrap();
    let frames = design.motion.sample(20_000).unwrap();
    let polyline: f64 = frames
        .windows(2)
        .map(|w| (w[1].fixed_view::<3, 1>(0, 3) - w[0].fixed_view::<3, 1>(0, 3)).norm())
        .sum();
    assert!((table.length() - polyline).abs() < 1e-6 * polyline);
    assert!((table.length() - std::f64::consts::TAU * 3.0).abs() < 1e-3 * 6.0 * 3.15);
    // the last span, from pose 15 back to pose 0, holds its share
    let last = table.length() - table.length_at(design.params.as_ref().unwrap()[15]);
    assert!(
        (last - table.length() / 16.0).abs() < 1e-9 * table.length(),
        "{last}"
    );
}

/// `count` camera poses orbiting the origin at radius 4 and height 1.5, the body
/// turning once about z over the loop (a fixed tilt after the turn): the quaternion
/// ends near `-q_0`.
fn orbit(count: usize, wobble: impl Fn(usize) -> ([f64; 3], [f64; 3])) -> Vec<Pose> {
    use nalgebra::{UnitQuaternion, Vector3};
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -1.9);
    (0..count)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / count as f64;
            let (dq, dt) = wobble(k);
            let turn = UnitQuaternion::from_axis_angle(
                &Vector3::z_axis(),
                a + 0.5 * std::f64::consts::FRAC_PI_2,
            );
            let noise = UnitQuaternion::from_scaled_axis(Vector3::from(dq));
            let t = Vector3::new(4.0 * a.cos(), 4.0 * a.sin(), 1.5) + Vector3::from(dt);
            Pose::new(turn * tilt * noise, t)
        })
        .collect()
}

/// Checks an orbit-like design: anti-periodic, back to its first pose, no seam.
fn check_turning_loop(design: &Design, what: &str) {
    let motion = &design.motion;
    assert_eq!(motion.closure(), Some(Closure::AntiPeriodic), "{what}");
    let points = motion.curve().control_points();
    let n = motion.curve().knots().loop_count();
    for i in 0..motion.degree() {
        assert_eq!(points[n + i], -points[i], "{what}");
    }
    // the image point comes back negated, the pose itself
    let (c0, c1) = (motion.curve().point(0.0), motion.curve().point(1.0));
    assert!((c0 + c1).amax() < 1e-12 && (c0 - c1).amax() > 0.1, "{what}");
    let (a, b) = (motion.pose_at(0.0).unwrap(), motion.pose_at(1.0).unwrap());
    assert!(a.approx_eq(&b, 1e-12), "{what}: {a:?} vs {b:?}");
    let jump = seam_jump(motion);
    assert!(jump < 1e-9, "{what}: seam {jump}");
}

#[test]
fn an_orbit_turning_once_round_closes_anti_periodically() {
    for count in [8, 12, 30] {
        let poses = orbit(count, |_| ([0.0; 3], [0.0; 3]));
        let last = poses[count - 1].rotation().coords;
        // after alignment the last quaternion is near -q_0
        let flips = alignment_flips(&poses);
        let sign = if flips[count - 1] { -1.0 } else { 1.0 };
        assert!(sign * last.dot(&poses[0].rotation().coords) < -0.5);
        for method in Method::ALL {
            for degree in 1..=5 {
                let what = format!("{count} poses, {method:?}, p {degree}");
                let design = fit(&poses, None, &closed(degree, method)).unwrap();
                check_turning_loop(&design, &what);
                let r = design.residuals(&poses).unwrap().unwrap();
                assert!(
                    r.max_translation() < 1e-10 && r.max_rotation_deg() < 1e-8,
                    "{what}: {} {}",
                    r.max_translation(),
                    r.max_rotation_deg()
                );
                let approx = FitOptions {
                    control_points: Some(count / 2 + 1).filter(|&c| c > degree),
                    ..closed(degree, method)
                };
                if approx.control_points.is_some() {
                    let design = fit(&poses, None, &approx).unwrap();
                    assert_eq!(design.mode, Mode::Approximation);
                    check_turning_loop(&design, &format!("{what}, approximation"));
                }
                let control = control_motion(
                    &poses,
                    &ControlOptions {
                        degree,
                        method,
                        closed: true,
                        ..Default::default()
                    },
                )
                .unwrap();
                check_turning_loop(&control, &format!("{what}, control points"));
            }
        }
    }
}

#[test]
fn without_alignment_a_loop_keeps_its_signs_and_is_periodic() {
    let poses = orbit(12, |_| ([0.0; 3], [0.0; 3]));
    let options = FitOptions {
        align: false,
        ..closed(3, Method::DualQuat)
    };
    let design = fit(&poses, None, &options).unwrap();
    assert_eq!(design.motion.closure(), Some(Closure::Periodic));
    // a loop that keeps its rotation's sign stays periodic with alignment too
    let design = fit(&circle(12), None, &closed(3, Method::DualQuat)).unwrap();
    assert_eq!(design.motion.closure(), Some(Closure::Periodic));
}

#[test]
fn a_displaced_control_point_keeps_an_anti_periodic_loop_closed() {
    let poses = orbit(10, |_| ([0.0; 3], [0.0; 3]));
    let design = fit(&poses, None, &closed(3, Method::Polar)).unwrap();
    let by = pose([0.0, 0.1, 0.0, 1.0], [0.3, -0.2, 0.5]);
    let moved = design.motion.with_control_displaced(1, &by).unwrap();
    let points = moved.curve().control_points();
    assert_eq!(points[11], -points[1]);
    assert!(seam_jump(&moved) < 1e-9);
}

#[test]
fn a_refined_loop_samples_the_same_matrices_and_stays_closed() {
    // circle: periodic; orbit: turns once round, anti-periodic
    for (poses, closure) in [
        (circle(12), Closure::Periodic),
        (orbit(12, |_| ([0.0; 3], [0.0; 3])), Closure::AntiPeriodic),
    ] {
        for method in Method::ALL {
            for degree in 1..=5 {
                let what = format!("{closure:?}, {method:?}, p {degree}");
                let motion = fit(&poses, None, &closed(degree, method)).unwrap().motion;
                assert_eq!(motion.closure(), Some(closure), "{what}");
                let refined = motion.insert_knots(&[0.0301, 0.5123, 0.9777]).unwrap();
                assert_eq!(refined.closure(), Some(closure), "{what}");
                assert_eq!(refined.curve().knots().loop_count(), 15, "{what}");
                let (a, b) = (motion.sample(1000).unwrap(), refined.sample(1000).unwrap());
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).amax() < 1e-12, "{what}: {}", (x - y).amax());
                }
                let jump = seam_jump(&refined);
                assert!(jump < 1e-9, "{what}: seam {jump}");
            }
        }
    }
    // a closed motion's knots are simple: a breakpoint cannot go in again
    let motion = fit(&circle(12), None, &closed(3, Method::DualQuat))
        .unwrap()
        .motion;
    let breakpoint = motion.curve().knots().as_slice()[3 + 4];
    let e = motion.insert_knots(&[breakpoint]).unwrap_err();
    assert!(
        matches!(
            e,
            MotionError::InsertKnot {
                problem: crate::error::InsertProblem::ClosedMultiplicity { existing: true, .. },
                ..
            }
        ),
        "{e}"
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    #[test]
    fn random_loops_interpolate_exactly_and_close(
        raw in proptest::collection::vec(
            (proptest::array::uniform3(-0.4..0.4f64), proptest::array::uniform3(-5.0..5.0f64)),
            3..40,
        ),
        degree in 1..=5usize,
        polar in proptest::bool::ANY,
    ) {
        // rotations near the identity: alignment never flips the closing step
        let poses: Vec<Pose> = raw
            .iter()
            .map(|(q, t)| pose([q[0], q[1], q[2], 1.0], *t))
            .collect();
        proptest::prop_assume!(degree < poses.len());
        let method = if polar { Method::Polar } else { Method::DualQuat };
        let design = fit(&poses, None, &closed(degree, method)).unwrap();
        let r = design.residuals(&poses).unwrap().unwrap();
        proptest::prop_assert!(r.max_translation() < 1e-9, "{}", r.max_translation());
        proptest::prop_assert!(seam_jump(&design.motion) < 1e-8 * (1.0 + r.max_translation()));
    }

    #[test]
    fn random_loops_with_one_full_turn_close_anti_periodically(
        raw in proptest::collection::vec(
            (proptest::array::uniform3(-0.15..0.15f64), proptest::array::uniform3(-0.5..0.5f64)),
            8..40,
        ),
        degree in 1..=5usize,
        polar in proptest::bool::ANY,
    ) {
        let poses = orbit(raw.len(), |k| raw[k]);
        let method = if polar { Method::Polar } else { Method::DualQuat };
        let design = fit(&poses, None, &closed(degree, method)).unwrap();
        check_turning_loop(&design, "random loop");
        let r = design.residuals(&poses).unwrap().unwrap();
        proptest::prop_assert!(r.max_translation() < 1e-9, "{}", r.max_translation());
        proptest::prop_assert!(r.max_rotation_deg() < 1e-7, "{}", r.max_rotation_deg());
    }
}

/// `count` poses of an orbit with a deterministic wobble of about `size` in
/// translation (and a tenth of it in radians), and the clean orbit.
fn wobbly_orbit(count: usize, size: f64) -> (Vec<Pose>, Vec<Pose>) {
    let r = |k: usize, salt: f64| ((k as f64 * 1.618 + salt) * 12.9898).sin() * 43758.5453 % 1.0;
    let noisy = orbit(count, |k| {
        let dq = [
            0.1 * size * r(k, 1.),
            0.1 * size * r(k, 2.),
            0.1 * size * r(k, 3.),
        ];
        (dq, [size * r(k, 4.), size * r(k, 5.), size * r(k, 6.)])
    });
    (noisy, orbit(count, |_| ([0.0; 3], [0.0; 3])))
}

#[test]
fn smoothing_a_noisy_loop_comes_closer_to_the_clean_one_and_keeps_the_seam() {
    let (noisy, clean) = wobbly_orbit(80, 0.05);
    for method in Method::ALL {
        for ctrl in [None, Some(30)] {
            let what = format!("{method:?}, ctrl {ctrl:?}");
            let plain = fit(
                &noisy,
                None,
                &FitOptions {
                    control_points: ctrl,
                    ..closed(3, method)
                },
            )
            .unwrap();
            let smooth = FitOptions {
                control_points: ctrl,
                smoothing: Some(Smoothing::Auto),
                ..closed(3, method)
            };
            let design = fit(&noisy, None, &smooth).unwrap();
            assert_eq!(design.mode, Mode::Approximation, "{what}");
            let score = design.smoothing.unwrap();
            assert!(score.lambda > 0.0 && score.gcv.is_some(), "{what}");
            assert_eq!(score.data_terms, 80, "{what}: every pose is a data term");
            check_turning_loop(&design, &what);
            // against the clean orbit at the same parameters
            let params = design.params.clone().unwrap();
            let truth = |d: &Design| {
                Residuals::compute(&d.motion, &clean, &params)
                    .unwrap()
                    .rms_translation()
            };
            let (smoothed, unsmoothed) = (truth(&design), truth(&plain));
            assert!(
                smoothed < 0.8 * unsmoothed,
                "{what}: smoothed {smoothed} vs plain {unsmoothed} from the clean loop"
            );
        }
    }
    // lambda = 0 is the plain loop, bit for bit
    let zero = FitOptions {
        smoothing: Some(Smoothing::Fixed(0.0)),
        ..closed(3, Method::DualQuat)
    };
    let plain = fit(&noisy, None, &closed(3, Method::DualQuat)).unwrap();
    let design = fit(&noisy, None, &zero).unwrap();
    assert_eq!(
        design.motion.curve().control_points(),
        plain.motion.curve().control_points()
    );
    assert_eq!(design.mode, Mode::Interpolation);
}

#[test]
fn smoothing_a_loop_checks_its_options() {
    let poses = circle(12);
    let linear = FitOptions {
        smoothing: Some(Smoothing::Auto),
        ..closed(1, Method::DualQuat)
    };
    assert!(matches!(
        fit(&poses, None, &linear),
        Err(MotionError::SmoothingDegree { degree: 1 })
    ));
    let negative = FitOptions {
        smoothing: Some(Smoothing::Fixed(-1.0)),
        ..closed(3, Method::DualQuat)
    };
    assert!(matches!(
        fit(&poses, None, &negative),
        Err(MotionError::InvalidSmoothing { .. })
    ));
    // repeated poses with as many control points: the breakpoints would repeat
    let mut repeated = poses.clone();
    repeated[4] = repeated[3];
    let smooth = FitOptions {
        params: Parametrization::Chord,
        smoothing: Some(Smoothing::Fixed(1e-3)),
        ..closed(3, Method::DualQuat)
    };
    assert!(matches!(
        fit(&repeated, None, &smooth),
        Err(MotionError::CoincidentPoses {
            first: 3,
            second: 4,
            ..
        })
    ));
    // fewer control points take them
    let fewer = FitOptions {
        control_points: Some(6),
        ..smooth
    };
    assert!(fit(&repeated, None, &fewer).is_ok());
}
