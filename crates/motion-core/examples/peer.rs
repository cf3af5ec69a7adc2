//! Times motion-core on the data of `bench/peer.py` and writes that data for scipy.
//!
//! `cargo run --release -p motion-core --example peer -- OUT_DIR` writes, per case,
//! the 8-dimensional data (dual-quaternion images of a seeded smooth random walk), its
//! chord parameters and averaged knots as raw little-endian f64 files, times the same
//! operations in motion-core, and prints the timings as JSON on standard output.

#[path = "common/walk.rs"]
mod walk;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use motion_core::bspline::{BSplineCurve, Ends, Smoothing, interpolate, least_squares, smooth};
use motion_core::design::{FitOptions, KnotPlacement, Parametrization, parameters, place_knots};
use motion_core::space::{DualQuatSpace, ImageSpace, auto_radius};
use motion_core::time::{Time, Timestamps};
use motion_core::{DerivativeOrder, Frame, Motion, Point8};

fn write_f64(path: &Path, values: impl IntoIterator<Item = f64>) {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).expect("create data file"));
    for v in values {
        out.write_all(&v.to_le_bytes()).expect("write data");
    }
}

/// The best of `repeats` runs, in seconds.
fn best<T>(repeats: usize, mut f: impl FnMut() -> T) -> f64 {
    (0..repeats)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Peak resident memory since the last reset, in bytes (Linux).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace()
        .nth(1)?
        .parse::<u64>()
        .ok()
        .map(|kb| kb * 1024)
}

fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

struct Case {
    name: &'static str,
    poses: usize,
    ctrl: usize,
}

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "bench/out".into()),
    );
    std::fs::create_dir_all(&out).expect("output directory");
    let repeats: usize = std::env::var("PEER_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    // the robotics case alone, for quick runs
    if std::env::var("PEER_ONLY_TIMED").is_ok() {
        println!(
            "{{\"threads\": {}, {}}}",
            rayon::current_num_threads(),
            timed(&out, repeats)
        );
        return;
    }
    let cases = [
        Case {
            name: "lsq",
            poses: 1_000_000,
            ctrl: 10_000,
        },
        Case {
            name: "interp",
            poses: 100_000,
            ctrl: 100_000,
        },
        Case {
            name: "smooth",
            poses: 100_000,
            ctrl: 100_000,
        },
    ];
    let mut results = Vec::new();
    for case in &cases {
        let poses = walk::smooth_walk(case.poses, 7);
        // peak memory of a whole fit from poses: the poses plus what the fit allocates
        reset_peak_rss();
        let options = FitOptions {
            control_points: Some(case.ctrl),
            ..FitOptions::default()
        };
        drop(motion_core::design::fit(&poses, None, &options).expect("fit"));
        let fit_peak = peak_rss().unwrap_or(0);
        let radius = auto_radius(&poses);
        let params = parameters(&poses, Parametrization::Chord, radius, None).expect("parameters");
        let knots = place_knots(&params, 3, case.ctrl, &KnotPlacement::Average).expect("knots");
        let flips = motion_core::space::alignment_flips(&poses);
        let points: Vec<Point8> = poses
            .iter()
            .zip(&flips)
            .map(|(p, f)| {
                let x = DualQuatSpace.to_image(p);
                if *f { -x } else { x }
            })
            .collect();
        let dir = out.join(case.name);
        std::fs::create_dir_all(&dir).expect("case directory");
        write_f64(&dir.join("x.f64"), params.iter().copied());
        write_f64(&dir.join("t.f64"), knots.as_slice().iter().copied());
        write_f64(
            &dir.join("y.f64"),
            points
                .iter()
                .flat_map(|p| p.iter().copied().collect::<Vec<_>>()),
        );
        let data = |k: usize| points[k];
        match case.name {
            "lsq" => {
                // the poses themselves, for the Python API's fit from numpy arrays
                write_f64(
                    &dir.join("q.f64"),
                    poses.iter().flat_map(|p| p.rotation_xyzw()),
                );
                write_f64(
                    &dir.join("p.f64"),
                    poses
                        .iter()
                        .flat_map(|p| p.translation().iter().copied().collect::<Vec<_>>()),
                );
                let free = best(repeats, || {
                    least_squares(&params, data, &knots, Ends::Free).expect("lsq")
                });
                let pinned = best(repeats, || {
                    least_squares(&params, data, &knots, Ends::Pinned).expect("lsq")
                });
                let full = best(repeats, || {
                    motion_core::design::fit(&poses, None, &options).expect("fit")
                });
                let design = motion_core::design::fit(&poses, None, &options).expect("fit");
                let pose_bytes = (poses.len() * std::mem::size_of::<motion_core::Pose>()) as f64;
                // sampling the fitted curve at 10^6 frames, to matrices
                let frames = 1_000_000;
                let mut buffer = Vec::new();
                let sample = best(repeats, || {
                    design
                        .motion
                        .sample_into(frames - 1, &mut buffer)
                        .expect("sample")
                });
                // the same curve as plain 8-dimensional B-spline, for scipy's BSpline
                let control = least_squares(&params, data, &knots, Ends::Free).expect("lsq");
                write_f64(
                    &dir.join("c.f64"),
                    control
                        .iter()
                        .flat_map(|p| p.iter().copied().collect::<Vec<_>>()),
                );
                let curve = BSplineCurve::new(knots.clone(), control, None).expect("curve");
                let motion = Motion::new(curve, &DualQuatSpace, radius);
                let sample_free = best(repeats, || {
                    motion.sample_into(frames - 1, &mut buffer).expect("sample")
                });
                let sample_fresh = best(repeats, || motion.sample(frames - 1).expect("sample"));
                results.push(format!(
                    "\"lsq_free\": {free}, \"lsq_pinned\": {pinned}, \"fit_from_poses\": {full}, \
                     \"fit_peak_rss\": {fit_peak}, \"pose_array_bytes\": {pose_bytes}, \
                     \"sample_matrices\": {sample_free}, \"sample_fresh\": {sample_fresh}, \"sample_fitted\": {sample}, \"frames\": {frames}"
                ));
            }
            "interp" => {
                let t = best(repeats, || {
                    interpolate(&params, data, &knots).expect("interpolate")
                });
                let full = best(repeats, || {
                    motion_core::design::fit(&poses, None, &options).expect("fit")
                });
                results.push(format!("\"interp\": {t}, \"interp_from_poses\": {full}"));
            }
            "smooth" => {
                // free ends, as scipy's make_smoothing_spline; lambda as GCV chooses it
                let auto = best(repeats, || {
                    smooth(&params, data, &knots, Ends::Free, Smoothing::Auto).expect("auto")
                });
                let chosen =
                    smooth(&params, data, &knots, Ends::Free, Smoothing::Auto).expect("auto");
                let lambda = chosen.score.lambda;
                let fixed = best(repeats, || {
                    smooth(&params, data, &knots, Ends::Free, Smoothing::Fixed(lambda))
                        .expect("smooth")
                });
                let curve = BSplineCurve::new(knots.clone(), chosen.points, None).expect("curve");
                // the smoothed values at the data, to compare with scipy's
                write_f64(
                    &dir.join("f.f64"),
                    params
                        .iter()
                        .flat_map(|&u| curve.point(u).iter().copied().collect::<Vec<_>>()),
                );
                results.push(format!(
                    "\"smooth_fixed\": {fixed}, \"smooth_auto\": {auto}, \"smooth_lambda\": {lambda}, \
                     \"smooth_gcv\": {}, \"smooth_trace\": {}",
                    chosen.score.gcv.unwrap_or(f64::NAN),
                    chosen.score.trace
                ));
            }
            _ => unreachable!(),
        }
    }
    results.push(timed(&out, repeats));
    println!(
        "{{\"threads\": {}, {}}}",
        rayon::current_num_threads(),
        results.join(", ")
    );
}

/// Interpolation of 10^5 timestamped poses with time parameters, then 10^6 samples at
/// instants with velocities and accelerations per second (scipy: `RotationSpline`
/// with `order=0,1,2` plus a `CubicSpline` on the translations). Writes the poses,
/// their times and the instants; returns the timings as JSON members.
fn timed(out: &Path, repeats: usize) -> String {
    let (count, instants) = (100_000, 1_000_000);
    let poses = walk::smooth_walk(count, 9);
    // irregular, increasing stamps near a Unix time, as a dataset's
    let tau: Vec<f64> = (0..count)
        .map(|k| 1.4e9 + k as f64 * 0.01 + 0.003 * (k as f64 * 0.7).sin())
        .collect();
    let (t0, span) = (tau[0], tau[count - 1] - tau[0]);
    let at: Vec<f64> = (0..instants)
        .map(|k| t0 + span * k as f64 / (instants - 1) as f64)
        .collect();
    let dir = out.join("timed");
    std::fs::create_dir_all(&dir).expect("case directory");
    write_f64(&dir.join("tau.f64"), tau.iter().copied());
    write_f64(&dir.join("at.f64"), at.iter().copied());
    write_f64(
        &dir.join("q.f64"),
        poses.iter().flat_map(|p| p.rotation_xyzw()),
    );
    write_f64(
        &dir.join("p.f64"),
        poses.iter().flat_map(|p| {
            let t = p.translation();
            [t.x, t.y, t.z]
        }),
    );
    let options = FitOptions {
        params: Parametrization::Time,
        ..FitOptions::default()
    };
    let mut frames: Vec<Frame> = Vec::with_capacity(instants);
    let mut us = Vec::with_capacity(instants);
    let stamps = Timestamps::from_seconds(tau.clone()).expect("finite times");
    let time_span = stamps.span().expect("times");
    let mut run = || {
        let design = motion_core::design::fit(&poses, Some(&stamps), &options).expect("fit");
        // u by the formula of the data parameters (docs/math.md §8)
        us.clear();
        us.extend(at.iter().map(|&t| time_span.parameter(Time::Seconds(t))));
        frames.clear();
        design
            .motion
            .sample_at(&us, DerivativeOrder::Acceleration, &mut frames)
            .expect("sample");
        // per second, as the CLI writes them
        frames.iter_mut().for_each(|f| *f = f.per_time(span));
    };
    let all = best(repeats, &mut run);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool")
        .install(|| best(repeats, &mut run));
    // our derivatives at every 1000th instant, for the agreement check
    write_f64(
        &dir.join("ours.f64"),
        frames.iter().step_by(1000).flat_map(|f| {
            let (v, a) = (
                f.velocity.unwrap_or_default(),
                f.acceleration.unwrap_or_default(),
            );
            let t = f.pose.translation();
            [t.x, t.y, t.z]
                .into_iter()
                .chain(v.linear.iter().copied())
                .chain(a.linear.iter().copied())
                .chain(v.angular.iter().copied())
                .chain(a.angular.iter().copied())
                .collect::<Vec<_>>()
        }),
    );
    format!("\"timed\": {all}, \"timed_one_thread\": {one}, \"timed_instants\": {instants}")
}
