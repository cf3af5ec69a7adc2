//! The fuzz targets' bodies, shared by `fuzz/` (cargo-fuzz) and the replay test that
//! runs every input of `fuzz/corpus/` in `cargo test`, so CI guards each case found.
//!
//! Each body must not panic on any input; where the library returns a motion, its
//! frames must be finite rigid motions (for inputs of sane magnitude).

use arbitrary::{Arbitrary, Unstructured};
use motion_core::bspline::Ends;
use motion_core::design::{
    ControlOptions, FitOptions, KnotPlacement, Parametrization, control_motion, fit,
};
use motion_core::{Method, Pose};
use motion_io::{
    Export, InputFormat, McapOptions, OutputFormat, ReadOptions, Timestamps, Trajectory,
    mcap_topics, parse_motion, parse_poses, path_bag, read_mcap, read_path, write_mcap,
    write_motion,
};

/// Bytes into every parser, detected and forced.
pub fn parse(data: &[u8]) {
    let _ = parse_poses(data, None);
    for format in InputFormat::ALL {
        let _ = parse_poses(data, Some(format));
    }
}

/// Bytes into the MCAP reader, every topic of them. Poses it accepts must write back
/// as MCAP that reads to the same stamps, to the nanosecond.
///
/// # Panics
/// When accepted poses, written back, do not read to the same stamps and poses: the
/// finding the fuzzer is after.
pub fn mcap(data: &[u8]) {
    let _ = read_mcap(data, None);
    let Ok(topics) = mcap_topics(data) else {
        return;
    };
    for topic in topics {
        let Ok(read) = read_mcap(data, Some(&topic.name)) else {
            continue;
        };
        // stamps before 1970 have no MCAP log time: an error, not a finding
        let Some(back) = written_back(&read) else {
            continue;
        };
        for (a, b) in back.poses.iter().zip(&read.poses) {
            assert!(a.approx_eq(b, 1e-12), "a pose changed");
        }
    }
}

/// Bytes into the rosbag2 `.db3` reader (as a file: SQLite reads files), every topic.
/// Poses it accepts must write back as MCAP that reads to the same stamps.
///
/// # Panics
/// When accepted poses, written back, do not read to the same stamps: the finding.
pub fn db3(data: &[u8]) {
    bag_file(data, InputFormat::Rosbag2, "bag.db3");
}

/// Bytes into the ROS 1 bag reader (as a file: `rosbag` maps files), every topic.
/// Poses it accepts must write back as MCAP that reads to the same stamps.
///
/// # Panics
/// When accepted poses, written back, do not read to the same stamps: the finding.
pub fn ros1(data: &[u8]) {
    bag_file(data, InputFormat::Rosbag1, "bag.bag");
}

fn bag_file(data: &[u8], format: InputFormat, name: &str) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join(name);
    std::fs::write(&path, data).expect("the input written");
    let forced = ReadOptions::new().format(Some(format));
    let _ = read_path(&path, &forced);
    let Ok(Some((_, topics))) = path_bag(&path) else {
        return;
    };
    for topic in topics {
        let Ok(read) = read_path(&path, &forced.clone().topic(Some(topic.name))) else {
            continue;
        };
        // stamps beyond int32 seconds (ROS 1's are unsigned) have no ROS 2 stamp
        let _ = written_back(&read);
    }
}

/// `read` written as MCAP and read back, its stamps and pose count checked; `None`
/// where it cannot be written (stamps MCAP or ROS 2 cannot hold: not a finding).
///
/// # Panics
/// When the written MCAP does not read back, or reads to other stamps or poses.
fn written_back(read: &Trajectory) -> Option<Trajectory> {
    let mut out = Vec::new();
    write_mcap(
        &read.poses,
        read.timestamps.as_ref(),
        &McapOptions::default(),
        &mut out,
    )
    .ok()?;
    let back = read_mcap(&out, None).expect("written MCAP reads back");
    assert_eq!(back.timestamps, read.timestamps, "stamps changed");
    assert_eq!(back.poses.len(), read.poses.len());
    Some(back)
}

/// Bytes into the saved-motion reader. A motion it accepts must sample without
/// panicking, write back to JSON that reads to the same curve, and take a knot.
///
/// # Panics
/// When an accepted motion does not write back to JSON that reads to the same curve
/// and time span: the finding the fuzzer is after.
pub fn motion(data: &[u8]) {
    let Ok(saved) = parse_motion(data) else {
        return;
    };
    let motion = &saved.design.motion;
    let _ = motion.sample(16);
    let export = Export {
        design: &saved.design,
        resolution: 4,
        velocities: true,
        time_span: saved.time_span,
        data_times: saved.data_times.as_ref(),
        residuals: saved.residuals.as_ref(),
        gltf: Default::default(),
    };
    let mut json = Vec::new();
    if write_motion(OutputFormat::Json, &export, &mut json).is_ok() {
        let again = parse_motion(&json).expect("a written motion reads back");
        assert_eq!(
            again.design.motion.curve(),
            motion.curve(),
            "the curve changed"
        );
        assert_eq!(again.time_span, saved.time_span);
    }
    let _ = motion.insert_knots(&[0.5, 0.5, 1.0 / 3.0]);
}

/// A fit or control-point job, decoded from fuzz bytes.
#[derive(Debug, Arbitrary)]
pub struct Job {
    poses: Vec<([f64; 4], [f64; 3])>,
    timestamps: Option<Vec<f64>>,
    control_points: bool,
    degree: u8,
    ctrl: Option<u8>,
    polar: bool,
    params: u8,
    knots: Option<Vec<f64>>,
    uniform_knots: bool,
    free_ends: bool,
    align: bool,
    radius: Option<f64>,
    weights: Option<Vec<f64>>,
    resolution: u8,
    format: u8,
}

/// Decodes a job and runs it through the library's front door.
///
/// # Panics
/// When a motion of sane-sized inputs samples to a frame that is not finite or whose
/// rotation is not orthonormal: the finding the fuzzer is after.
pub fn design(data: &[u8]) {
    let Ok(job) = Job::arbitrary(&mut Unstructured::new(data)) else {
        return;
    };
    run(&job);
}

fn run(job: &Job) {
    let poses: Vec<Pose> = job
        .poses
        .iter()
        .take(64)
        .filter_map(|(q, t)| Pose::try_from_xyzw(*q, *t).ok())
        .collect();
    let method = if job.polar {
        Method::Polar
    } else {
        Method::DualQuat
    };
    let degree = usize::from(job.degree % 8);
    let knots = match (&job.knots, job.uniform_knots) {
        (Some(k), _) => KnotPlacement::Given(k.clone()),
        (None, true) => KnotPlacement::Uniform,
        (None, false) => KnotPlacement::Average,
    };
    let design = if job.control_points {
        let options = ControlOptions {
            degree,
            method,
            knots,
            weights: job.weights.clone(),
            align: job.align,
            radius: job.radius,
            closed: false,
        };
        control_motion(&poses, &options)
    } else {
        let options = FitOptions {
            degree,
            control_points: job.ctrl.map(usize::from),
            method,
            params: Parametrization::ALL[usize::from(job.params) % 4],
            knots,
            ends: if job.free_ends {
                Ends::Free
            } else {
                Ends::Pinned
            },
            align: job.align,
            radius: job.radius,
            smoothing: None,
            closed: false,
        };
        // invalid times (NaN) are refused before the fit, as from a file
        let times = match job.timestamps.clone().map(Timestamps::from_seconds) {
            Some(Err(_)) => return,
            Some(Ok(t)) => Some(t),
            None => None,
        };
        fit(&poses, times.as_ref(), &options)
    };
    let Ok(design) = design else { return };
    let resolution = usize::from(job.resolution);
    let sane = poses.iter().all(|p| p.translation().amax() < 1e6)
        && job.radius.is_none_or(|r| (1e-6..1e6).contains(&r))
        && job
            .weights
            .as_ref()
            .is_none_or(|w| w.iter().all(|w| (1e-6..1e6).contains(w)));
    match design.motion.sample(resolution) {
        Ok(frames) if sane => {
            for m in &frames {
                assert!(m.iter().all(|v| v.is_finite()), "non-finite frame {m}");
                let r = m.fixed_view::<3, 3>(0, 0);
                let error = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
                assert!(error < 1e-9, "rotation not orthonormal by {error}");
            }
        }
        _ => {}
    }
    if resolution > 0 {
        let residuals = design.residuals(&poses).and_then(Result::ok);
        let export = Export {
            design: &design,
            resolution,
            velocities: job.format.is_multiple_of(2),
            time_span: None,
            data_times: None,
            residuals: residuals.as_ref(),
            gltf: Default::default(),
        };
        let format = OutputFormat::ALL[usize::from(job.format) % OutputFormat::ALL.len()];
        let velocities = Export {
            velocities: export.velocities
                && !matches!(format, OutputFormat::Tum | OutputFormat::Euroc),
            ..export
        };
        let _ = write_motion(format, &velocities, &mut std::io::sink());
    }
}
