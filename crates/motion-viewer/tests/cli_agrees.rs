//! The command line and the viewer give the same motion for the same file and
//! options: both take the options from motion-args and resolve them the same way.

use std::path::Path;

use clap::Parser;
use motion_tests::{MATRIX_HEADER, assert_ok, cli, csv_rows};
use motion_viewer::Args;
use motion_viewer::app::compute::{JobSpec, compute};
use motion_viewer::app::state::{Document, Settings, Source};
use motion_viewer::input::load::load_path;
use motion_viewer::layers::MotionKind;

const RESOLUTION: usize = 40;

/// The frames motion-cli writes, row-major, one row of 16 per frame.
fn cli_frames(dir: &Path, command: &str, options: &[&str], file: &str) -> Vec<Vec<f64>> {
    let resolution = RESOLUTION.to_string();
    let mut args = vec![command, "--resolution", &resolution];
    args.extend_from_slice(options);
    args.push(file);
    let run = motion_tests::motion_cli(dir, &args, b"");
    assert_ok!(run);
    csv_rows(&run.stdout, MATRIX_HEADER)
        .into_iter()
        .map(|row| row[1..].to_vec())
        .collect()
}

/// The frames of motion `kind` as the viewer computes it from the same command line.
fn viewer_frames(file: &Path, options: &[&str], kind: MotionKind) -> Vec<Vec<f64>> {
    let resolution = RESOLUTION.to_string();
    let file_arg = file.to_str().expect("a UTF-8 path");
    let argv = ["motion-viewer", "--resolution", &resolution]
        .into_iter()
        .chain(options.iter().copied())
        .chain([file_arg]);
    let args = Args::try_parse_from(argv).expect("the viewer takes the CLI's options");
    let mut settings = Settings::default();
    args.apply(&mut settings);
    let trajectory = load_path(file).expect("loads");
    let doc = Document::new(Source::File(file.to_owned()), trajectory, 1);
    let spec = JobSpec::new(
        kind,
        &settings,
        doc.poses.len(),
        doc.timestamps().is_some(),
        doc.version,
    );
    let result = compute(&spec, &doc.poses, doc.timestamps()).expect("computes");
    result
        .design
        .motion
        .sample(RESOLUTION)
        .expect("samples")
        .iter()
        .map(|m| {
            (0..4)
                .flat_map(|r| (0..4).map(move |c| (r, c)))
                .map(|(r, c)| m[(r, c)])
                .collect()
        })
        .collect()
}

fn assert_same(cli: &[Vec<f64>], viewer: &[Vec<f64>], what: &str) {
    assert_eq!(cli.len(), RESOLUTION + 1, "{what}: frames");
    assert_eq!(cli.len(), viewer.len(), "{what}: frames");
    for (z, (a, b)) in cli.iter().zip(viewer).enumerate() {
        for (x, y) in a.iter().zip(b) {
            // CSV floats are shortest round-trip: the same path gives the same bits
            assert!(
                (x - y).abs() <= 1e-12 * (1.0 + x.abs()),
                "{what}: frame {z}: CLI {a:?} viewer {b:?}"
            );
        }
    }
}

/// A timestamped TUM file of a helix, irregular time steps.
fn write_tum(path: &Path) {
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    let mut tau = 1_311_868_229.5;
    for k in 0..12 {
        let a = 0.4 * k as f64;
        tau += 0.05 + 0.01 * (k % 3) as f64;
        text += &format!(
            "{tau:.4} {} {} {} 0 0 {} {}\n",
            a.cos(),
            a.sin(),
            0.1 * a,
            (a / 2.0).sin(),
            (a / 2.0).cos()
        );
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn cli_and_viewer_give_the_same_motions() {
    let dir = tempfile::tempdir().unwrap();
    let poses = motion_tests::root().join("assets/poses.txt");
    let tum = dir.path().join("helix.tum");
    write_tum(&tum);
    let cases: &[(&str, &[&str], &Path, MotionKind)] = &[
        ("fit", &[], &poses, MotionKind::DualQuat),
        (
            "fit",
            &[
                "--degree",
                "2",
                "--ctrl",
                "3",
                "--method",
                "polar",
                "--params",
                "centripetal",
                "--knots",
                "uniform",
                "--free-ends",
                "--no-align",
                "--radius",
                "12.5",
            ],
            &poses,
            MotionKind::Polar,
        ),
        ("fit", &["--ctrl", "6"], &tum, MotionKind::DualQuat),
        (
            "fit",
            &["--ctrl", "7", "--params", "chord", "--method", "polar"],
            &tum,
            MotionKind::Polar,
        ),
        ("bspline", &[], &poses, MotionKind::BSpline),
        (
            "bspline",
            &[
                "--degree",
                "2",
                "--method",
                "polar",
                "--weights",
                "1,4,1,1",
                "--knots",
                "0,0,0,0.3,1,1,1",
            ],
            &poses,
            MotionKind::BSpline,
        ),
    ];
    for (command, options, file, kind) in cases {
        let what = format!("{command} {options:?} {}", file.display());
        let cli = cli_frames(dir.path(), command, options, file.to_str().unwrap());
        let viewer = viewer_frames(file, options, *kind);
        assert_same(&cli, &viewer, &what);
    }
}

#[test]
fn average_knots_are_refused_for_control_points_by_both() {
    let dir = tempfile::tempdir().unwrap();
    let poses = motion_tests::root().join("assets/poses.txt");
    let file = poses.to_str().unwrap();
    let run = cli!(dir.path(); "bspline", "--knots", "average", file);
    assert_eq!(run.code, Some(1));
    let args = Args::try_parse_from(["motion-viewer", "--knots", "average", file]).unwrap();
    let mut settings = Settings::default();
    args.apply(&mut settings);
    let spec = JobSpec::new(MotionKind::BSpline, &settings, 4, false, 1);
    let viewer = spec.job.expect_err("refused").to_string();
    assert!(
        run.stderr.contains(&viewer),
        "same message: CLI `{}`, viewer `{viewer}`",
        run.stderr
    );
}
