//! Criterion benchmarks of motion-core: control-point motions, interpolation,
//! approximation, smoothing and sampling from 10^3 poses (frames) up, for both methods, and
//! knot insertion. The file formats' benchmarks are motion-io's (`cargo bench -p motion-io`).
//!
//! `cargo bench -p motion-core` runs them all; `cargo bench -p motion-core -- fit/lsq`
//! one group. Sizes go to 10^6 poses and 10^7 frames: expect minutes.

#[path = "../examples/common/walk.rs"]
mod walk;

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use motion_core::arc::Spacing;
use motion_core::design::{
    ControlOptions, FitOptions, Parametrization, Smoothing, control_motion, fit,
};
use motion_core::imu::{ImuOptions, simulate};
use motion_core::time::Timestamps;
use motion_core::{DerivativeOrder, Frame, Method};

fn label(n: usize) -> String {
    format!("1e{}", (n as f64).log10().round() as u32)
}

fn method_name(prefix: &str, method: Method) -> String {
    match method {
        Method::DualQuat => prefix.to_string(),
        Method::Polar => format!("{prefix}-polar"),
    }
}

fn configure<'a>(
    c: &'a mut Criterion,
    name: &str,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    group
}

/// The poses as control points: images, alignment, the curve.
fn control(c: &mut Criterion) {
    let mut group = configure(c, "control");
    for n in [1_000, 10_000, 100_000, 1_000_000] {
        let poses = walk::smooth_walk(n, 1);
        group.throughput(Throughput::Elements(n as u64));
        for method in Method::ALL {
            let options = ControlOptions {
                method,
                ..Default::default()
            };
            group.bench_function(
                BenchmarkId::new(method_name("bspline", method), label(n)),
                |b| b.iter(|| control_motion(&poses, &options).expect("control")),
            );
        }
    }
    group.finish();
}

/// Interpolation (`--ctrl` = poses) and approximation (`--ctrl` = poses / 100), from
/// poses: parameters, knots, images, the banded solve.
fn fits(c: &mut Criterion) {
    let mut group = configure(c, "fit");
    for n in [1_000, 10_000, 100_000, 1_000_000] {
        let poses = walk::smooth_walk(n, 2);
        group.throughput(Throughput::Elements(n as u64));
        for method in Method::ALL {
            let interp = FitOptions {
                method,
                ..Default::default()
            };
            group.bench_function(
                BenchmarkId::new(method_name("interp", method), label(n)),
                |b| b.iter(|| fit(&poses, None, &interp).expect("interpolation")),
            );
            let lsq = FitOptions {
                method,
                control_points: Some(n / 100),
                ..Default::default()
            };
            group.bench_function(
                BenchmarkId::new(method_name("lsq", method), label(n)),
                |b| b.iter(|| fit(&poses, None, &lsq).expect("approximation")),
            );
        }
    }
    group.finish();
}

/// Smoothing (`fit --smooth`) from poses with as many control points as poses: a fixed
/// `lambda` from 10^4 to 10^6 poses (linear), and `auto` (GCV search, about 30 fixed
/// fits' worth of solves) at 10^4 and 10^5, both also on the poses closed into a loop.
fn smoothing(c: &mut Criterion) {
    let mut group = configure(c, "smooth");
    for n in [10_000, 100_000, 1_000_000] {
        let poses = walk::smooth_walk(n, 5);
        group.throughput(Throughput::Elements(n as u64));
        let fixed = FitOptions {
            smoothing: Some(Smoothing::Fixed(1e-6)),
            ..Default::default()
        };
        group.bench_function(BenchmarkId::new("fixed", label(n)), |b| {
            b.iter(|| fit(&poses, None, &fixed).expect("smoothing"))
        });
        if n <= 100_000 {
            let auto = FitOptions {
                smoothing: Some(Smoothing::Auto),
                ..Default::default()
            };
            group.bench_function(BenchmarkId::new("auto", label(n)), |b| {
                b.iter(|| fit(&poses, None, &auto).expect("smoothing"))
            });
            // the same poses as a loop (docs/math.md §16): the cyclic border solve
            for (name, smoothing) in [
                ("closed_fixed", Smoothing::Fixed(1e-6)),
                ("closed_auto", Smoothing::Auto),
            ] {
                let options = FitOptions {
                    smoothing: Some(smoothing),
                    closed: true,
                    ..Default::default()
                };
                group.bench_function(BenchmarkId::new(name, label(n)), |b| {
                    b.iter(|| fit(&poses, None, &options).expect("closed smoothing"))
                });
            }
        }
    }
    group.finish();
}

/// Sampling to 4x4 matrices into a reused buffer; frames at equal arc length.
fn sample(c: &mut Criterion) {
    let mut group = configure(c, "sample");
    let poses = walk::smooth_walk(10_000, 3);
    for method in Method::ALL {
        let design = fit(
            &poses,
            None,
            &FitOptions {
                method,
                control_points: Some(100),
                ..Default::default()
            },
        )
        .expect("fit");
        let mut buffer = Vec::new();
        for frames in [1_000, 10_000, 100_000, 1_000_000, 10_000_000] {
            group.throughput(Throughput::Elements(frames as u64));
            group.bench_function(BenchmarkId::new(method.name(), label(frames)), |b| {
                b.iter(|| {
                    design
                        .motion
                        .sample_into(frames - 1, &mut buffer)
                        .expect("sample")
                })
            });
        }
    }
    // equal arc length (docs/math.md §16): the table, the parameters and the frames,
    // beside the uniform grid of the same count (dq/1e6)
    let design = fit(
        &poses,
        None,
        &FitOptions {
            control_points: Some(100),
            ..Default::default()
        },
    )
    .expect("fit");
    let frames = 1_000_000;
    let mut out: Vec<Frame> = Vec::with_capacity(frames);
    group.throughput(Throughput::Elements(frames as u64));
    // the parts: the arc parameters alone, and frames at given (uniform) parameters
    group.bench_function(BenchmarkId::new("arc-parameters", label(frames)), |b| {
        b.iter(|| {
            design
                .motion
                .spaced_parameters(frames - 1, Spacing::Arc)
                .expect("arc")
        })
    });
    let uniform = design
        .motion
        .spaced_parameters(frames - 1, Spacing::Uniform)
        .expect("uniform");
    group.bench_function(BenchmarkId::new("at-parameters", label(frames)), |b| {
        b.iter(|| {
            out.clear();
            design
                .motion
                .sample_at(&uniform, DerivativeOrder::Pose, &mut out)
                .expect("sample")
        })
    });
    group.bench_function(BenchmarkId::new("arc", label(frames)), |b| {
        b.iter(|| {
            let us = design
                .motion
                .spaced_parameters(frames - 1, Spacing::Arc)
                .expect("arc");
            out.clear();
            design
                .motion
                .sample_at(&us, DerivativeOrder::Pose, &mut out)
                .expect("sample")
        })
    });
    group.finish();
}

/// The robotics job of `bench/peer.py`: interpolation of 10^5 timestamped poses with
/// time parameters, then 10^6 instants with velocities and accelerations per second;
/// the sampling alone; and a clean synthetic IMU at the same instants.
fn timed(c: &mut Criterion) {
    let mut group = configure(c, "timed");
    let (count, instants) = (100_000, 1_000_000);
    let poses = walk::smooth_walk(count, 9);
    let tau: Vec<f64> = (0..count)
        .map(|k| 1.4e9 + k as f64 * 0.01 + 0.003 * (k as f64 * 0.7).sin())
        .collect();
    let span = tau[count - 1] - tau[0];
    let tau = Timestamps::from_seconds(tau).expect("finite times");
    let us: Vec<f64> = (0..instants)
        .map(|k| k as f64 / (instants - 1) as f64)
        .collect();
    let options = FitOptions {
        params: Parametrization::Time,
        ..Default::default()
    };
    let mut frames: Vec<Frame> = Vec::with_capacity(instants);
    group.throughput(Throughput::Elements(instants as u64));
    group.bench_function("interp-1e5+sample-acc/1e6", |b| {
        b.iter(|| {
            let design = fit(&poses, Some(&tau), &options).expect("fit");
            frames.clear();
            design
                .motion
                .sample_at(&us, DerivativeOrder::Acceleration, &mut frames)
                .expect("sample");
            frames.iter_mut().for_each(|f| *f = f.per_time(span));
        })
    });
    let design = fit(&poses, Some(&tau), &options).expect("fit");
    for (name, order) in [
        ("sample-pose", DerivativeOrder::Pose),
        ("sample-vel", DerivativeOrder::Velocity),
        ("sample-acc", DerivativeOrder::Acceleration),
    ] {
        group.bench_function(BenchmarkId::new(name, label(instants)), |b| {
            b.iter(|| {
                frames.clear();
                design
                    .motion
                    .sample_at(&us, order, &mut frames)
                    .expect("sample")
            })
        });
    }
    group.bench_function(BenchmarkId::new("imu", label(instants)), |b| {
        b.iter(|| simulate(&design.motion, &us, span, &ImuOptions::default()).expect("imu"))
    });
    group.finish();
}
/// Knot insertion: 10^3 knots into a fit of 10^5 poses (10^5 control points) in one
/// sweep (the `saved` group, beside reading such a motion back in motion-io's benches).
fn saved(c: &mut Criterion) {
    let mut group = configure(c, "saved");
    let poses = walk::smooth_walk(100_000, 5);
    let design = fit(&poses, None, &FitOptions::default()).expect("fit");
    let values: Vec<f64> = (1..=1000).map(|i| (i as f64 * 0.618_034).fract()).collect();
    group.throughput(Throughput::Elements(values.len() as u64));
    group.bench_function("insert/1e3-into-1e5", |b| {
        b.iter(|| design.motion.insert_knots(&values).expect("insert"))
    });
    group.finish();
}

criterion_group!(benches, control, fits, smoothing, sample, timed, saved);
criterion_main!(benches);
