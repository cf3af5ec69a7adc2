use nalgebra::{DMatrix, DVector};

use super::*;
use crate::bspline::basis::basis_functions;
use crate::bspline::penalty::simpson_roughness;
use crate::design::{KnotPlacement, place_knots};

/// Deterministic noise: xorshift64* and Box-Muller, standard normal.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

fn wavy_data(params: &[f64], noise: f64, seed: u64) -> Vec<Point8> {
    let mut rng = Noise(seed);
    params
        .iter()
        .map(|&u| Point8::from_fn(|r, _| (u * (r + 2) as f64 * 2.1).sin() + noise * rng.normal()))
        .collect()
}

/// Non-uniform parameters with a repeated value inside.
fn uneven_params(m: usize) -> Vec<f64> {
    let mut u: Vec<f64> = (0..m)
        .map(|k| (k as f64 / (m - 1) as f64).powf(1.4))
        .collect();
    u[m / 2] = u[m / 2 + 1];
    u
}

fn dense_basis(params: &[f64], knots: &KnotVector) -> DMatrix<f64> {
    let p = knots.degree();
    let mut n = DMatrix::zeros(params.len(), knots.control_count());
    for (k, &u) in params.iter().enumerate() {
        let span = knots.find_span(u);
        let mut b: BasisValues = Default::default();
        basis_functions(span, u, p, knots.as_slice(), &mut b);
        for i in 0..=p {
            n[(k, span - p + i)] = b[i];
        }
    }
    n
}

/// The penalised fit by dense matrices and a dense inverse, over the data terms only:
/// control points, `tr H` and GCV.
fn dense_reference(
    params: &[f64],
    data: &[Point8],
    knots: &KnotVector,
    ends: Ends,
    lambda: f64,
) -> (Vec<Point8>, f64, f64) {
    let (m, count) = (params.len(), knots.control_count());
    let (free, terms) = match ends {
        Ends::Free => (0..count, 0..m),
        Ends::Pinned => (1..count - 1, 1..m - 1),
    };
    let nf = dense_basis(params, knots);
    let g = simpson_roughness(knots);
    let rows: Vec<usize> = terms.clone().collect();
    let cols: Vec<usize> = free.clone().collect();
    let n_free = nf.select_rows(&rows).select_columns(&cols);
    let g_free = g.select_rows(&cols).select_columns(&cols);
    let a = n_free.transpose() * &n_free + &g_free * lambda;
    let inverse = a.clone().try_inverse().expect("invertible");
    let hat = &n_free * &inverse * n_free.transpose();
    let mut points = vec![Point8::zeros(); count];
    if ends == Ends::Pinned {
        points[0] = data[0];
        points[count - 1] = data[m - 1];
    }
    let mut rss = 0.0;
    for c in 0..8 {
        // pinned columns to the right-hand side, penalty included
        let mut y = DVector::from_fn(rows.len(), |r, _| data[rows[r]][c]);
        let mut penalty = DVector::zeros(cols.len());
        if ends == Ends::Pinned {
            for (pinned, value) in [(0, data[0][c]), (count - 1, data[m - 1][c])] {
                for (r, &k) in rows.iter().enumerate() {
                    y[r] -= nf[(k, pinned)] * value;
                }
                for (i, &col) in cols.iter().enumerate() {
                    penalty[i] -= g[(col, pinned)] * value * lambda;
                }
            }
        }
        let x = &inverse * (n_free.transpose() * &y + penalty);
        for (i, &col) in cols.iter().enumerate() {
            points[col][c] = x[i];
        }
        rss += (y - &n_free * x).norm_squared();
    }
    let rss = rss / 8.0;
    let trace = hat.trace();
    let mp = rows.len() as f64;
    (points, trace, mp * rss / ((mp - trace) * (mp - trace)))
}

#[test]
fn penalised_fit_matches_a_dense_solve_and_dense_inverse() {
    for (p, m, count) in [
        (2, 30, 9),
        (3, 40, 12),
        (3, 25, 25),
        (4, 36, 14),
        (5, 30, 30),
    ] {
        let params = uneven_params(m);
        let data = wavy_data(&params, 0.05, 7);
        for placement in [KnotPlacement::Average, KnotPlacement::Uniform] {
            let knots = place_knots(&params, p, count, &placement).unwrap();
            for ends in [Ends::Pinned, Ends::Free] {
                for lambda in [1e-7, 1e-4, 1e-2, 1.0] {
                    let got = smooth(&params, |k| data[k], &knots, ends, Smoothing::Fixed(lambda))
                        .unwrap();
                    let (points, trace, gcv) =
                        dense_reference(&params, &data, &knots, ends, lambda);
                    let what = format!(
                        "p = {p}, m = {m}, n + 1 = {count}, {placement}, {ends:?}, lambda = {lambda}"
                    );
                    for (a, b) in got.points.iter().zip(&points) {
                        assert!((a - b).amax() < 1e-8, "{what}: {a} vs {b}");
                    }
                    assert!(
                        (got.score.trace - trace).abs() < 1e-8 * trace,
                        "{what}: tr H {} vs {trace}",
                        got.score.trace
                    );
                    let score = got.score.gcv.unwrap();
                    assert!(
                        (score - gcv).abs() < 1e-7 * gcv,
                        "{what}: GCV {score} vs {gcv}"
                    );
                    assert_eq!(
                        got.score.data_terms,
                        if ends == Ends::Free { m } else { m - 2 }
                    );
                }
            }
        }
    }
}

#[test]
fn lambda_zero_is_the_plain_fit_bit_for_bit() {
    let params = uneven_params(50);
    let data = wavy_data(&params, 0.02, 3);
    for count in [10, 50] {
        let params: Vec<f64> = if count == 50 {
            (0..50).map(|k| (k as f64 / 49.0).powf(1.4)).collect()
        } else {
            params.clone()
        };
        let knots = place_knots(&params, 3, count, &KnotPlacement::Average).unwrap();
        for ends in [Ends::Pinned, Ends::Free] {
            let got = smooth(&params, |k| data[k], &knots, ends, Smoothing::Fixed(0.0)).unwrap();
            let plain = if count == 50 {
                interpolate(&params, |k| data[k], &knots).unwrap()
            } else {
                least_squares(&params, |k| data[k], &knots, ends).unwrap()
            };
            assert_eq!(got.points, plain);
            assert_eq!(got.score.lambda, 0.0);
            if count == 50 {
                assert_eq!(got.score.gcv, None, "an interpolation has no GCV score");
            } else {
                // a tiny lambda is nearly the plain fit, and tr H tends to the free count
                let near =
                    smooth(&params, |k| data[k], &knots, ends, Smoothing::Fixed(1e-13)).unwrap();
                for (a, b) in near.points.iter().zip(&plain) {
                    assert!((a - b).amax() < 1e-8, "{ends:?}");
                }
                assert!((near.score.trace - got.score.trace).abs() < 1e-6);
                let gcv = near.score.gcv.unwrap();
                assert!((gcv - got.score.gcv.unwrap()).abs() < 1e-6 * gcv);
            }
        }
    }
}

#[test]
fn huge_lambda_tends_to_the_least_squares_line() {
    let m = 60;
    let params = uneven_params(m);
    let data = wavy_data(&params, 0.1, 11);
    let knots = place_knots(&params, 3, 15, &KnotPlacement::Average).unwrap();
    // free ends: the straight line a + b u fitted to the data by least squares
    let design = DMatrix::from_fn(m, 2, |k, j| if j == 0 { 1.0 } else { params[k] });
    let line: Vec<(f64, f64)> = (0..8)
        .map(|c| {
            let ab = design
                .clone()
                .svd(true, true)
                .solve(&DVector::from_fn(m, |k, _| data[k][c]), 1e-14)
                .unwrap();
            (ab[0], ab[1])
        })
        .collect();
    let k = knots.as_slice();
    let greville = |i: usize| (k[i + 1] + k[i + 2] + k[i + 3]) / 3.0;
    // deviations from the limit fall like 1 / lambda until rounding takes over
    let deviation = |ends: Ends, lambda: f64| {
        let fit = smooth(&params, |k| data[k], &knots, ends, Smoothing::Fixed(lambda)).unwrap();
        let worst = fit
            .points
            .iter()
            .enumerate()
            .map(|(i, point)| {
                let limit = match ends {
                    Ends::Free => Point8::from_fn(|c, _| line[c].0 + line[c].1 * greville(i)),
                    Ends::Pinned => data[0] + (data[m - 1] - data[0]) * greville(i),
                };
                (point - limit).amax()
            })
            .fold(0.0, f64::max);
        (worst, fit.score.trace)
    };
    let free: Vec<(f64, f64)> = [1e3, 1e4, 1e5].map(|l| deviation(Ends::Free, l)).to_vec();
    assert!(
        free[0].0 > 5.0 * free[1].0 && free[1].0 > 5.0 * free[2].0,
        "{free:?}"
    );
    assert!(
        free[2].0 < 5e-6 && (free[2].1 - 2.0).abs() < 1e-4,
        "{free:?}"
    );
    let pinned: Vec<(f64, f64)> = [1e5, 1e7, 1e9].map(|l| deviation(Ends::Pinned, l)).to_vec();
    assert!(
        pinned[0].0 > 50.0 * pinned[1].0 && pinned[1].0 > 50.0 * pinned[2].0,
        "{pinned:?}"
    );
    assert!(pinned[2].0 < 1e-9 && pinned[2].1 < 1e-6, "{pinned:?}");
    // beyond double precision: an error that says so, never garbage
    let err = smooth(
        &params,
        |k| data[k],
        &knots,
        Ends::Free,
        Smoothing::Fixed(1e14),
    )
    .unwrap_err();
    assert!(
        matches!(err, MotionError::SmoothingSingular { .. }),
        "{err}"
    );
}

#[test]
fn auto_is_within_1e_4_of_the_best_on_a_fine_grid() {
    for (count, ends) in [(24, Ends::Pinned), (60, Ends::Free), (60, Ends::Pinned)] {
        let m = 60;
        let params: Vec<f64> = (0..m)
            .map(|k| (k as f64 / (m - 1) as f64).powf(1.2))
            .collect();
        let data = wavy_data(&params, 0.05, 5);
        let knots = place_knots(&params, 3, count, &KnotPlacement::Average).unwrap();
        let auto = smooth(&params, |k| data[k], &knots, ends, Smoothing::Auto).unwrap();
        let (lo, hi) = AUTO_LOG10_RANGE;
        let mut least = f64::INFINITY;
        for i in 0..=2000 {
            let lambda = 10f64.powf(lo + (hi - lo) * i as f64 / 2000.0);
            let fit = smooth(&params, |k| data[k], &knots, ends, Smoothing::Fixed(lambda)).unwrap();
            least = least.min(fit.score.gcv.unwrap_or(f64::INFINITY));
        }
        let chosen = auto.score.gcv.unwrap();
        assert!(
            chosen <= least * (1.0 + 1e-4),
            "{count} {ends:?}: {chosen} vs {least}"
        );
        // and it is exactly the formula at the chosen lambda
        let again = smooth(
            &params,
            |k| data[k],
            &knots,
            ends,
            Smoothing::Fixed(auto.score.lambda),
        )
        .unwrap();
        assert_eq!(again, auto);
    }
}

#[test]
fn auto_smooths_ten_thousand_noisy_samples_of_a_sine() {
    // scipy's make_smoothing_spline calls this problem ill-posed
    let m = 10_000;
    let x: Vec<f64> = (0..m).map(|k| k as f64 / (m - 1) as f64).collect();
    let mut rng = Noise(42);
    let truth = |u: f64| (6.0 * u).sin();
    let data: Vec<Point8> = x
        .iter()
        .map(|&u| Point8::from_fn(|_, _| truth(u) + 0.01 * rng.normal()))
        .collect();
    let knots = place_knots(&x, 3, m, &KnotPlacement::Average).unwrap();
    let fit = smooth(&x, |k| data[k], &knots, Ends::Free, Smoothing::Auto).unwrap();
    let (lo, hi) = AUTO_LOG10_RANGE;
    let log = fit.score.lambda.log10();
    assert!(
        log > lo + 0.5 && log < hi - 0.5,
        "lambda = {}",
        fit.score.lambda
    );
    assert!(
        fit.score.trace > 3.0 && fit.score.trace < 100.0,
        "tr H = {}",
        fit.score.trace
    );
    let curve = crate::bspline::BSplineCurve::new(knots, fit.points, None).unwrap();
    let error = x
        .iter()
        .map(|&u| (curve.point(u)[0] - truth(u)).powi(2))
        .sum::<f64>()
        / m as f64;
    // far closer to the truth than the data (whose RMS error is 0.01)
    assert!(error.sqrt() < 0.003, "RMS error {}", error.sqrt());
}

#[test]
fn repeated_parameters_are_fine_even_with_as_many_control_points() {
    // interpolation fails there (Schoenberg-Whitney); smoothing does not
    let params = uneven_params(30);
    let data = wavy_data(&params, 0.0, 1);
    let knots = place_knots(&params, 3, 30, &KnotPlacement::Uniform).unwrap();
    assert!(interpolate(&params, |k| data[k], &knots).is_err());
    for ends in [Ends::Pinned, Ends::Free] {
        let fit = smooth(&params, |k| data[k], &knots, ends, Smoothing::Fixed(1e-6)).unwrap();
        let (points, ..) = dense_reference(&params, &data, &knots, ends, 1e-6);
        for (a, b) in fit.points.iter().zip(&points) {
            assert!((a - b).amax() < 1e-7);
        }
        assert!(smooth(&params, |k| data[k], &knots, ends, Smoothing::Auto).is_ok());
    }
}

#[test]
fn bad_smoothing_is_an_error() {
    let params: Vec<f64> = (0..10).map(|k| k as f64 / 9.0).collect();
    let data = |_: usize| Point8::zeros();
    let linear = KnotVector::clamped_uniform(1, 5).unwrap();
    let err = smooth(&params, data, &linear, Ends::Pinned, Smoothing::Fixed(1.0)).unwrap_err();
    assert!(
        matches!(err, MotionError::SmoothingDegree { degree: 1 }),
        "{err}"
    );
    let cubic = KnotVector::clamped_uniform(3, 5).unwrap();
    for lambda in [-1.0, f64::NAN, f64::INFINITY] {
        let err = smooth(
            &params,
            data,
            &cubic,
            Ends::Pinned,
            Smoothing::Fixed(lambda),
        )
        .unwrap_err();
        assert!(matches!(err, MotionError::InvalidSmoothing { .. }), "{err}");
    }
    let too_many = KnotVector::clamped_uniform(3, 11).unwrap();
    assert!(matches!(
        smooth(&params, data, &too_many, Ends::Free, Smoothing::Auto),
        Err(MotionError::TooFewPoses { .. })
    ));
    // all data at one parameter: nothing pins the slope
    let same = [0.5; 10];
    for smoothing in [Smoothing::Fixed(1.0), Smoothing::Auto] {
        assert!(matches!(
            smooth(&same, data, &cubic, Ends::Free, smoothing),
            Err(MotionError::Singular { .. })
        ));
    }
    assert_eq!(
        "x".parse::<Smoothing>().unwrap_err(),
        "`x` is not a number: give a smoothing weight LAMBDA >= 0 (0 is the plain fit) or `auto`"
    );
    // the syntax only: the weight itself is checked where it is used
    assert!(matches!(
        "-1".parse::<Smoothing>(),
        Ok(Smoothing::Fixed(-1.0))
    ));
    assert_eq!(Smoothing::Fixed(0.5).to_string(), "0.5");
    assert_eq!("AUTO".parse::<Smoothing>().unwrap().to_string(), "auto");
}
