//! Criterion benchmarks of motion-io: the text formats' throughput (parsing 10^6 poses,
//! writing CSV), glTF export of 10^6 frames, and reading a saved motion back.
//!
//! `cargo bench -p motion-io` runs them all; `cargo bench -p motion-io -- io/parse`
//! one group. Expect minutes.

#[path = "../../motion-core/examples/common/walk.rs"]
mod walk;

use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motion_core::Pose;
use motion_core::design::{FitOptions, fit};
use motion_io::{
    AnimatedBody, Export, GltfContainer, GltfScene, InputFormat, OutputFormat, Timestamps, UpAxis,
    parse_motion, parse_poses, write_gltf, write_motion, write_poses,
};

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

/// Text in and out: parsing 10^6 poses of each text format, writing CSV, in bytes per
/// second.
fn text(c: &mut Criterion) {
    let mut group = configure(c, "io");
    let poses = walk::smooth_walk(1_000_000, 4);
    let seconds: Vec<f64> = (0..poses.len()).map(|k| 1.3e9 + k as f64 * 1e-3).collect();
    let nanoseconds: Vec<i64> = (0..poses.len() as i64)
        .map(|k| 1_403_636_579_758_555_392 + k * 5_000_000)
        .collect();
    for (format, times) in [
        (
            InputFormat::Tum,
            Some(Timestamps::from_seconds(seconds).expect("times")),
        ),
        (
            InputFormat::Euroc,
            Some(Timestamps::from_nanoseconds(nanoseconds)),
        ),
        (InputFormat::Kitti, None),
    ] {
        let mut text = Vec::new();
        write_poses(&poses, times.as_ref(), format, &mut text).expect("write");
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_function(format!("parse/{format}/1e6"), |b| {
            b.iter(|| parse_poses(&text, None).expect("parse"))
        });
    }
    let design = fit(
        &poses[..10_000],
        None,
        &FitOptions {
            control_points: Some(100),
            ..Default::default()
        },
    )
    .expect("fit");
    let export = Export {
        design: &design,
        resolution: 99_999,
        velocities: false,
        time_span: None,
        data_times: None,
        residuals: None,
        gltf: Default::default(),
    };
    let mut csv = Vec::new();
    write_motion(OutputFormat::Csv, &export, &mut csv).expect("write");
    group.throughput(Throughput::Bytes(csv.len() as u64));
    group.bench_function("write/csv/1e5", |b| {
        b.iter(|| {
            csv.clear();
            write_motion(OutputFormat::Csv, &export, &mut csv).expect("write")
        })
    });
    group.finish();
}

/// glTF export of 10^6 frames (sampling included), binary and embedded; and the
/// writer alone on poses already sampled.
fn gltf(c: &mut Criterion) {
    let mut group = configure(c, "gltf");
    let poses = walk::smooth_walk(1000, 5);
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
    let export = Export {
        design: &design,
        resolution: frames - 1,
        velocities: false,
        time_span: None,
        data_times: None,
        residuals: None,
        gltf: Default::default(),
    };
    group.throughput(Throughput::Elements(frames as u64));
    let mut out = Vec::new();
    for format in [OutputFormat::Glb, OutputFormat::Gltf] {
        group.bench_function(format!("{format}/1e6"), |b| {
            b.iter(|| {
                out.clear();
                write_motion(format, &export, &mut out).expect("write")
            })
        });
    }
    let sampled: Vec<Pose> = (0..frames)
        .map(|z| {
            design
                .motion
                .pose_at(z as f64 / (frames - 1) as f64)
                .expect("pose")
        })
        .collect();
    let times: Vec<f64> = (0..frames).map(|z| z as f64 * 1e-3).collect();
    let body = AnimatedBody {
        name: "walk",
        colour: [0.94, 0.1, 0.86],
        times: &times,
        poses: &sampled,
    };
    let scene = GltfScene {
        bodies: &[body],
        markers: &[],
        up: UpAxis::PlusZ,
        camera: None,
    };
    group.bench_function("write_gltf/glb/1e6", |b| {
        b.iter(|| {
            out.clear();
            write_gltf(&scene, GltfContainer::Glb, &mut out).expect("write")
        })
    });
    group.finish();
}
/// Saved motions: reading one back (10^5 control points, 10^5 frames skipped).
fn saved(c: &mut Criterion) {
    let mut group = configure(c, "saved");
    let poses = walk::smooth_walk(100_000, 5);
    let design = fit(&poses, None, &FitOptions::default()).expect("fit");
    let export = Export {
        design: &design,
        resolution: 99_999,
        velocities: false,
        time_span: None,
        data_times: None,
        residuals: None,
        gltf: Default::default(),
    };
    let mut json = Vec::new();
    write_motion(OutputFormat::Json, &export, &mut json).expect("write");
    group.throughput(Throughput::Bytes(json.len() as u64));
    group.bench_function("read/1e5", |b| {
        b.iter(|| parse_motion(&json).expect("read"))
    });
    group.finish();
}

criterion_group!(benches, text, gltf, saved);
criterion_main!(benches);
