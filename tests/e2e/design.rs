//! Designed motions for display (docs/math.md §16, §17): `--spacing arc` at equal arc
//! length, measured here by polylines of a dense uniform sampling (not by the code under
//! test); `--format usda`; `--camera` and `--fov`; their bad input refused with one
//! `error:` line and nothing written.

use motion_tests::{MATRIX_HEADER, assert_error, assert_ok, cli, csv_rows};

use crate::Scratch;

/// A pose file whose fit curves and turns.
const POSES: &str = "\
0 0 0 0 0 0 0 1
1 1 0.2 0 0 0 0.38268343236509 0.923879532511287
2 2 1 0.5 0 0.1 0.7 0.707
3 2.5 2.5 1 0.2 0.1 0.8 0.56
4 1.5 3.5 1.2 0.3 0.2 0.9 0.25
";

/// Row `k`'s `u` and origin.
fn origins(rows: &[Vec<f64>]) -> Vec<(f64, [f64; 3])> {
    rows.iter().map(|r| (r[0], [r[4], r[8], r[12]])).collect()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The polyline length from `u0` at `p0` to `u1` at `p1` through the dense points
/// strictly between.
fn polyline(
    dense: &[(f64, [f64; 3])],
    (u0, p0): (f64, [f64; 3]),
    (u1, p1): (f64, [f64; 3]),
) -> f64 {
    let mut length = 0.0;
    let mut last = p0;
    for &(_, p) in dense.iter().filter(|(u, _)| *u > u0 && *u < u1) {
        length += distance(last, p);
        last = p;
    }
    length + distance(last, p1)
}

#[test]
fn arc_spacing_gives_equal_steps_of_path_length() {
    let s = Scratch::new();
    let input = s.file("poses.tum", POSES);
    let n = 25;
    let run = cli!(s; "fit", "--degree", "3", "--spacing", "arc", "--resolution", n.to_string(), input.as_str());
    assert_ok!(run);
    let arc = origins(&csv_rows(&run.stdout, MATRIX_HEADER));
    assert_eq!(arc.len(), n + 1);
    assert_eq!((arc[0].0, arc[n].0), (0.0, 1.0));
    // dense uniform samplings, 2m and 4m chords: Richardson-extrapolated polylines
    let dense = |m: usize| {
        let run = cli!(s; "fit", "--degree", "3", "--resolution", m.to_string(), input.as_str());
        assert_ok!(run);
        origins(&csv_rows(&run.stdout, MATRIX_HEADER))
    };
    let (coarse, fine) = (dense(20_000), dense(40_000));
    let measure = |k: usize| {
        let (a, b) = (arc[k], arc[k + 1]);
        (4.0 * polyline(&fine, a, b) - polyline(&coarse, a, b)) / 3.0
    };
    let steps: Vec<f64> = (0..n).map(measure).collect();
    let total: f64 = steps.iter().sum();
    assert!(total > 1.0, "a path of length {total}");
    for (k, step) in steps.iter().enumerate() {
        assert!(
            (step - total / n as f64).abs() < 1e-9 * total,
            "step {k}: {step} against {} (of {total})",
            total / n as f64
        );
    }
    // uniform u on the same motion is uneven: the check above could fail
    let uniform = dense(n);
    let first = polyline(&fine, uniform[0], uniform[1]);
    let middle = polyline(&fine, uniform[12], uniform[13]);
    assert!(
        (first - middle).abs() > 1e-3 * total,
        "{first} and {middle}"
    );
}

#[test]
fn usda_by_extension_has_one_time_sample_per_frame_equal_to_the_csv() {
    let s = Scratch::new();
    let input = s.file("poses.tum", POSES);
    let run = cli!(s; "fit", "--spacing", "arc", "--resolution", "10", "-o", "motion.usda", input.as_str());
    assert_ok!(run);
    let text = s.read("motion.usda");
    assert!(text.starts_with("#usda 1.0\n"));
    assert!(text.contains("upAxis = \"Z\""));
    // 10 steps over the poses' 4 s (time parameters: the input is timestamped)
    assert!(text.contains("timeCodesPerSecond = 2.5\n"), "{text}");
    let run = cli!(s; "fit", "--spacing", "arc", "--resolution", "10", input.as_str());
    let rows = csv_rows(&run.stdout, MATRIX_HEADER);
    let samples: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()) && l.contains(": ( ("))
        .collect();
    assert_eq!(samples.len(), rows.len());
    for (k, (line, row)) in samples.iter().zip(&rows).enumerate() {
        let (code, matrix) = line.trim().split_once(": ").unwrap();
        assert_eq!(code, k.to_string());
        let numbers: Vec<f64> = matrix
            .split(|c: char| "(), ".contains(c))
            .filter(|v| !v.is_empty())
            .map(|v| v.parse().unwrap())
            .collect();
        // USD's row vectors: the transpose of the CSV's row-major matrix
        for r in 0..4 {
            for c in 0..4 {
                assert_eq!(
                    numbers[4 * c + r],
                    row[1 + 4 * r + c],
                    "frame {k} ({r}, {c})"
                );
            }
        }
    }
    let run = cli!(s; "fit", "--up", "y", "--format", "usda", input.as_str());
    assert_ok!(run);
    assert!(run.stdout.contains("upAxis = \"Y\""));
}

#[test]
fn a_camera_rides_the_glb_and_the_usda() {
    let s = Scratch::new();
    let input = s.file("poses.tum", POSES);
    let run =
        cli!(s; "fit", "--camera", "opencv", "--fov", "30", "--format", "gltf", input.as_str());
    assert_ok!(run);
    let doc = crate::json(&run.stdout);
    let yfov = doc["cameras"][0]["perspective"]["yfov"].as_f64().unwrap();
    assert!((yfov - 30f64.to_radians()).abs() < 1e-12);
    assert_eq!(doc["nodes"][0]["camera"], 0);
    let run = cli!(s; "fit", "--camera", "opengl", "-o", "shot.usda", input.as_str());
    assert_ok!(run);
    let text = s.read("shot.usda");
    assert!(text.contains("def Camera \"camera\""));
    assert!(!text.contains("xformOp:rotateX"), "opengl needs no turn");
}

#[test]
fn bad_spacing_camera_and_fov_are_refused_and_nothing_is_written() {
    let s = Scratch::new();
    let input = s.file("poses.tum", POSES);
    let still = s.file(
        "still.tum",
        "0 1 2 3 0 0 0 1\n1 1 2 3 0 0 0 1\n2 1 2 3 0 0 0 1\n",
    );
    let run = cli!(s; "bspline", "--spacing", "arc", "-o", "still.glb", still.as_str());
    assert_error!(
        run,
        "-o still.glb: --spacing arc: the motion neither moves nor turns"
    );
    for fov in ["0", "180", "-10", "nan"] {
        let run = cli!(s; "fit", "--camera", "opencv", "--fov", fov, "-o", "x.glb", input.as_str());
        assert_error!(run, "--fov: the field of view");
    }
    let run = cli!(s; "fit", "--camera", "opencv", "-o", "x.csv", input.as_str());
    assert_error!(run, "--camera: csv output has no camera");
    let run = cli!(s; "fit", "--velocities", "-o", "x.usda", input.as_str());
    assert_error!(run, "--velocities: USD output animates poses only");
    let listing = s.listing();
    for name in ["still.glb", "x.glb", "x.csv", "x.usda"] {
        assert!(
            !listing.iter().any(|f| f == name),
            "{name} written: {listing:?}"
        );
    }
    // clap's own refusals
    let run = cli!(s; "fit", "--fov", "30", input.as_str());
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(run.stderr.contains("--camera"), "{}", run.stderr);
    let run = cli!(s; "fit", "--spacing", "arc", "--rate", "10", input.as_str());
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(run.stderr.contains("cannot be used with"), "{}", run.stderr);
}
