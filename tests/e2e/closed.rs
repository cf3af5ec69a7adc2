//! Closed loops, `--closed` (docs/math.md §16): the first and last frame equal, the
//! loop saved as JSON with `"closed": true` and sampled back, bad loops refused with one
//! `error:` line and nothing written.

use motion_tests::{MATRIX_HEADER, assert_error, assert_ok, cli, csv_rows};

use crate::{Scratch, json, numbers};

/// Eight poses round an ellipse, the body turning twice about z on the way (so its
/// quaternion comes back), in TUM format.
fn ellipse() -> String {
    ellipse_of(8)
}

/// `count` poses round the ellipse of [`ellipse`].
fn ellipse_of(count: usize) -> String {
    (0..count)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / count as f64;
            format!(
                "{k} {} {} {} 0 0 {} {}\n",
                3.0 * a.cos(),
                2.0 * a.sin(),
                0.3 * (2.0 * a).sin(),
                a.sin(),
                a.cos()
            )
        })
        .collect()
}

fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .skip(1) // u
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_closed_fit_ends_where_it_starts_and_an_open_one_does_not() {
    let s = Scratch::new();
    let input = s.file("loop.tum", ellipse());
    for extra in [
        &[][..],
        &["--ctrl", "6"],
        &["--method", "polar", "--degree", "4"],
        &["--smooth", "auto"],
        &["--smooth", "1e-4", "--ctrl", "6", "--method", "polar"],
    ] {
        let mut args = vec!["fit", "--closed", "--resolution", "40"];
        args.extend_from_slice(extra);
        args.push(input.as_str());
        let run = motion_tests::motion_cli(s.path(), &args, b"");
        assert_ok!(run);
        let rows = csv_rows(&run.stdout, MATRIX_HEADER);
        assert_eq!(
            rows.len(),
            41,
            "resolution 40: frames 0..=40, the last the first"
        );
        let jump = largest_difference(&rows[0], &rows[40]);
        assert!(jump < 1e-9, "{extra:?}: {jump}");
        // a step across the seam is as small as the steps beside it
        let seam = largest_difference(&rows[39], &rows[0]);
        let inside = largest_difference(&rows[1], &rows[0]);
        assert!(seam < 2.0 * inside, "{extra:?}: {seam} vs {inside}");
    }
    // velocities and accelerations (per second: time parameters) join at the seam too
    let run = cli!(s; "fit", "--closed", "--resolution", "40", "--velocities", "--accelerations", input.as_str());
    assert_ok!(run);
    let header = format!("{MATRIX_HEADER},vx,vy,vz,wx,wy,wz,ax,ay,az,alphax,alphay,alphaz");
    let rows = csv_rows(&run.stdout, &header);
    assert!(rows[0][17..].iter().any(|v| v.abs() > 0.1), "it moves");
    let jump = largest_difference(&rows[0], &rows[40]);
    assert!(jump < 1e-9, "derivatives: {jump}");
    let run = cli!(s; "fit", "--resolution", "40", input.as_str());
    assert_ok!(run);
    let rows = csv_rows(&run.stdout, MATRIX_HEADER);
    assert!(largest_difference(&rows[0], &rows[40]) > 0.1);
}

#[test]
fn a_smoothed_loop_reports_its_lambda_and_saves_as_closed() {
    let s = Scratch::new();
    // the ellipse with a wobble: smoothing pulls it in
    let noisy: String = ellipse_of(40)
        .lines()
        .enumerate()
        .map(|(k, line)| {
            let mut v: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
            v[3] += if k % 2 == 0 { 0.05 } else { -0.05 };
            let v: Vec<String> = v.iter().map(f64::to_string).collect();
            v.join(" ") + "\n"
        })
        .collect();
    let input = s.file("wobble.tum", noisy);
    let run = cli!(s; "fit", "--closed", "--smooth", "auto", "--format", "json", "-o", "loop.json", input.as_str());
    assert_ok!(run);
    let stderr = &run.stderr;
    assert!(stderr.contains("--smooth auto chose lambda"), "{stderr}");
    let saved = json(&s.read("loop.json"));
    assert_eq!(saved["closed"], serde_json::Value::Bool(true));
    let lambda = saved["smoothing"]["lambda"].as_f64().unwrap();
    let gcv = saved["smoothing"]["gcv"].as_f64().unwrap();
    assert!(lambda > 0.0 && gcv > 0.0, "{lambda} {gcv}");
    // the chosen weight given by hand is the same loop; ten times more scores worse
    let at = |l: f64| {
        let l = format!("{l:e}");
        let run =
            cli!(s; "fit", "--closed", "--smooth", l.as_str(), "--format", "json", input.as_str());
        assert_ok!(run);
        json(&run.stdout)
    };
    let same = at(lambda);
    assert_eq!(same["control_points"], saved["control_points"]);
    assert!(at(lambda * 10.0)["smoothing"]["gcv"].as_f64().unwrap() > gcv);
    let back = cli!(s; "sample", "--resolution", "40", "loop.json");
    assert_ok!(back);
    let rows = csv_rows(&back.stdout, MATRIX_HEADER);
    assert!(largest_difference(&rows[0], &rows[40]) < 1e-9);
    // the wobble (0.05 in z at every pose) is pulled in towards the clean ellipse
    let off: Vec<f64> = (0..40)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 40.0;
            (rows[k][12] - 0.3 * (2.0 * a).sin()).abs()
        })
        .collect();
    assert!(off.iter().all(|e| *e < 0.02), "{off:?}");
    assert!(off.iter().sum::<f64>() / 40.0 < 0.01, "{off:?}");
}

#[test]
fn a_closed_motion_saves_as_closed_and_samples_back_the_same() {
    let s = Scratch::new();
    let input = s.file("loop.tum", ellipse());
    for job in ["fit", "bspline"] {
        let run = cli!(s; job, "--closed", "--format", "json", "-o", "loop.json", input.as_str());
        assert_ok!(run);
        let saved = json(&s.read("loop.json"));
        assert_eq!(saved["closed"], serde_json::Value::Bool(true), "{job}");
        // 8 distinct control points and 3 repeated, on 8 + 3 + 3 + 1 knots
        assert_eq!(saved["control_points"].as_array().unwrap().len(), 11);
        assert_eq!(numbers(&saved["knots"]).len(), 15);
        let direct = cli!(s; job, "--closed", "--resolution", "25", input.as_str());
        assert_ok!(direct);
        let back = cli!(s; "sample", "--resolution", "25", "loop.json");
        assert_ok!(back);
        let (a, b) = (
            csv_rows(&direct.stdout, MATRIX_HEADER),
            csv_rows(&back.stdout, MATRIX_HEADER),
        );
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!(largest_difference(x, y) < 1e-12, "{job}");
        }
        assert!(largest_difference(&b[0], &b[25]) < 1e-9, "{job}");
    }
    refine_keeps_the_loop(&s, "loop.json", "periodic");
    // a closed motion's knots are simple: a repeated value, a breakpoint and the seam
    // are refused, nothing written
    let saved = json(&s.read("loop.json"));
    let breakpoint = numbers(&saved["knots"])[3 + 2].to_string();
    for (insert, message) in [
        (
            "0.3,0.3",
            "--insert: cannot insert knot 0.3: a closed motion's knots are simple (each breakpoint once), and it is given more than once",
        ),
        (breakpoint.as_str(), "--insert: cannot insert knot"),
        (
            "0",
            "--insert: cannot insert knot 0: knots are inserted strictly inside (0, 1)",
        ),
    ] {
        let run = cli!(s; "refine", "--insert", insert, "-o", "bad.json", "loop.json");
        assert_error!(run, message);
        assert!(!s.listing().iter().any(|f| f == "bad.json"), "{insert}");
        if insert == breakpoint {
            assert!(
                run.stderr.contains(
                    "is a breakpoint already: choose values strictly between breakpoints"
                ),
                "{}",
                run.stderr
            );
        }
    }
}

/// `refine` on the saved loop `file` (closure `closure`): the refined JSON is closed
/// with the same closure and `N + 2 + p` control points, and `sample` gives the same
/// frames to 1e-12, the loop closed.
fn refine_keeps_the_loop(s: &Scratch, file: &str, closure: &str) {
    let saved = json(&s.read(file));
    let before = saved["control_points"].as_array().unwrap().len();
    let run = cli!(s; "refine", "--insert", "0.0123,0.6789", "-o", "finer.json", file);
    assert_ok!(run);
    let finer = json(&s.read("finer.json"));
    assert_eq!(finer["closed"], serde_json::Value::Bool(true), "{file}");
    assert_eq!(finer["closure"], saved["closure"], "{file}");
    if closure == "anti-periodic" {
        assert_eq!(finer["closure"], closure, "{file}");
    }
    assert_eq!(
        finer["control_points"].as_array().unwrap().len(),
        before + 2,
        "{file}"
    );
    let header = format!("{MATRIX_HEADER},vx,vy,vz,wx,wy,wz");
    let a = cli!(s; "sample", "--resolution", "60", "--velocities", file);
    let b = cli!(s; "sample", "--resolution", "60", "--velocities", "finer.json");
    assert_ok!(a);
    assert_ok!(b);
    let (a, b) = (csv_rows(&a.stdout, &header), csv_rows(&b.stdout, &header));
    assert_eq!(a.len(), 61);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let d = largest_difference(x, y);
        assert!(d < 1e-12, "{file}: {d}");
    }
    assert!(largest_difference(&b[0], &b[60]) < 1e-9, "{file}: seam");
}

/// `count` camera poses orbiting the origin at radius 4, height 1.5, each looking at
/// the origin in OpenCV's convention (`+z` forward, `-y` up), in TUM format: the
/// orientation turns once round, so the aligned quaternions end near `-q_0`.
pub(crate) fn orbit(count: usize) -> String {
    use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
    (0..count)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / count as f64;
            let c = Vector3::new(4.0 * a.cos(), 4.0 * a.sin(), 1.5);
            let z = -c.normalize();
            let x = z.cross(&Vector3::z()).normalize();
            let y = z.cross(&x);
            let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
            let q = UnitQuaternion::from_rotation_matrix(&r);
            format!(
                "{k} {} {} {} {} {} {} {}\n",
                c.x, c.y, c.z, q.i, q.j, q.k, q.w
            )
        })
        .collect()
}

#[test]
fn an_orbit_turning_once_round_closes_and_reads_back_bit_identical() {
    let s = Scratch::new();
    let input = s.file("orbit.tum", orbit(8));
    for (job, extra) in [
        ("fit", &[][..]),
        ("fit", &["--ctrl", "6", "--method", "polar"][..]),
        ("bspline", &[][..]),
    ] {
        let mut args = vec![job, "--closed", "--format", "json", "-o", "orbit.json"];
        args.extend_from_slice(extra);
        args.push(input.as_str());
        let run = motion_tests::motion_cli(s.path(), &args, b"");
        assert_ok!(run);
        let saved = json(&s.read("orbit.json"));
        assert_eq!(saved["closed"], serde_json::Value::Bool(true), "{job}");
        assert_eq!(saved["closure"], "anti-periodic", "{job} {extra:?}");
        let mut args = vec![
            job,
            "--closed",
            "--resolution",
            "40",
            "--velocities",
            "--accelerations",
        ];
        args.extend_from_slice(extra);
        args.push(input.as_str());
        let direct = motion_tests::motion_cli(s.path(), &args, b"");
        assert_ok!(direct);
        let back = cli!(s; "sample", "--resolution", "40", "--velocities", "--accelerations", "orbit.json");
        assert_ok!(back);
        let header = format!("{MATRIX_HEADER},vx,vy,vz,wx,wy,wz,ax,ay,az,alphax,alphay,alphaz");
        let (a, b) = (
            csv_rows(&direct.stdout, &header),
            csv_rows(&back.stdout, &header),
        );
        assert_eq!(
            a, b,
            "{job} {extra:?}: sample reads the loop back bit-identical"
        );
        // the first and last frames, velocities and accelerations are the same
        let jump = largest_difference(&a[0], &a[40]);
        assert!(jump < 1e-9, "{job} {extra:?}: seam {jump}");
        let seam = largest_difference(&a[39], &a[0]);
        let inside = largest_difference(&a[1], &a[0]);
        assert!(seam < 2.0 * inside, "{job} {extra:?}: {seam} vs {inside}");
        refine_keeps_the_loop(&s, "orbit.json", "anti-periodic");
    }
}

#[test]
fn bad_loops_are_refused_and_nothing_is_written() {
    let s = Scratch::new();
    let input = s.file("loop.tum", ellipse());
    let two = s.file("two.tum", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n");
    // a closing step of half a turn about z: neither way back is the shorter
    let half: String = (0..4)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 * k as f64 / 3.0;
            format!("{k} {k} {} 0 0 0 {} {}\n", k * k, a.sin(), a.cos())
        })
        .collect();
    let half = s.file("half.tum", half);
    let mut repeated = ellipse();
    repeated.push_str("8 3 0 0 0 0 0 1\n");
    let repeated = s.file("repeated.tum", repeated);
    let cases: [(&[&str], &str); 6] = [
        (
            &["fit", two.as_str()],
            "two.tum: 2 poses given, but at least 3 are needed for a closed motion",
        ),
        (
            &["fit", "--degree", "8", input.as_str()],
            "--degree: degree 8 is out of range: choose a degree from 1 to 7 (one less than the loop's",
        ),
        (
            &["bspline", "--degree", "8", input.as_str()],
            "--degree: degree 8 is out of range",
        ),
        (
            &["fit", "--degree", "2", half.as_str()],
            "half.tum: the loop's closing step from pose 3 back to pose 0 turns by 180 degrees",
        ),
        (
            &["fit", "--degree", "1", "--smooth", "auto", input.as_str()],
            "--smooth: smoothing penalises the second derivative, which degree 1 does not have",
        ),
        (
            &["fit", "--params", "chord", repeated.as_str()],
            "repeated.tum: pose 8 repeats pose 0",
        ),
    ];
    for (args, start) in cases {
        let mut all = vec![args[0], "--closed", "-o", "out.json"];
        all.extend_from_slice(&args[1..]);
        let run = motion_tests::motion_cli(s.path(), &all, b"");
        assert_error!(run, start);
        assert!(!s.listing().iter().any(|f| f == "out.json"), "{args:?}");
    }
    // eval scores the ground truth over its own span: a loop would run past it
    let run = cli!(s; "eval", "--closed", "-o", "out.json", input.as_str(), input.as_str());
    assert_error!(
        run,
        "--closed: the ground truth is scored over its own time span"
    );
    let run = cli!(s; "fit", "--closed", "--free-ends", "-o", "out.json", input.as_str());
    assert_error!(run, "loop.tum: --closed and --free-ends do not combine");
    assert!(!s.listing().iter().any(|f| f == "out.json"));
}

#[test]
fn a_timed_loop_closes_one_median_step_after_its_last_time() {
    let s = Scratch::new();
    // times 0..7 s, one step of 1 s: the loop's period is 8 s
    let input = s.file("loop.tum", ellipse());
    let run = cli!(s; "fit", "--closed", "--format", "json", "-o", "loop.json", input.as_str());
    assert_ok!(run);
    let saved = json(&s.read("loop.json"));
    assert_eq!(numbers(&saved["time_span"]), [0.0, 8.0]);
    let params = numbers(&saved["params"]);
    for (k, u) in params.iter().enumerate() {
        assert!((u - k as f64 / 8.0).abs() < 1e-15, "{params:?}");
    }
    // at the poses' own times and at the period: the poses, and the first again
    let times = s.file("times.txt", "0\n3\n7.5\n8\n");
    let run = cli!(s; "sample", "--at", times.as_str(), "--format", "tum", "loop.json");
    assert_ok!(run);
    let rows: Vec<Vec<f64>> = run
        .stdout
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    assert!(largest_difference(&rows[0], &rows[3]) < 1e-9, "{rows:?}");
    let a = std::f64::consts::TAU * 3.0 / 8.0;
    assert!(
        (rows[1][1] - 3.0 * a.cos()).abs() < 1e-12 && (rows[1][2] - 2.0 * a.sin()).abs() < 1e-12
    );
    // the IMU rides the loop, through the closing step
    let run = cli!(s; "imu", "--closed", "--rate", "20", "-o", "imu.csv", input.as_str());
    assert_ok!(run);
    let lines = s.read("imu.csv").lines().count();
    assert!(lines > 150, "{lines} lines");
}
