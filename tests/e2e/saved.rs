//! Saved motions: `sample` evaluates the JSON a run wrote to that run's very bytes,
//! `refine` inserts knots without changing the motion.

use motion_tests::{assert_ok, cli, csv_rows};

use crate::{Scratch, json, numbers};

/// A TUM file of seven poses at uneven times.
fn tum(s: &Scratch) -> String {
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in 0..7 {
        let a = 0.4 * k as f64;
        let (h, n) = ((a / 2.0).sin(), (0.1f64 + 0.01 * (k * k) as f64).sqrt());
        let q = [0.1 * h, 0.2 * h, h, (a / 2.0).cos()];
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        text.push_str(&format!(
            "{} {} {} {} {} {} {} {}\n",
            1000.0 + 0.3 * (k * k) as f64 + k as f64,
            3.0 * a.cos(),
            2.0 * a.sin(),
            n,
            q[0] / norm,
            q[1] / norm,
            q[2] / norm,
            q[3] / norm
        ));
    }
    s.file("run.tum", text)
}

#[test]
fn sample_gives_back_the_frames_of_the_run_that_wrote_the_motion() {
    let s = Scratch::new();
    let tum = tum(&s);
    let runs: [&[&str]; 4] = [
        &["fit", "poses.txt"],
        &[
            "fit", "--ctrl", "5", "--degree", "2", "--method", "polar", &tum,
        ],
        &[
            "fit",
            "--free-ends",
            "--ctrl",
            "4",
            "--params",
            "centripetal",
            &tum,
        ],
        &[
            "bspline",
            "--degree",
            "2",
            "--weights",
            "1,4,0.5,2",
            "--knots",
            "0,0,0,0.3,1,1,1",
            "poses.txt",
        ],
    ];
    for design in runs {
        let mut save = design.to_vec();
        save.extend(["-o", "m.json"]);
        let written = motion_tests::motion_cli(s.path(), &save, b"");
        assert_ok!(written);
        for output in [
            &["--resolution", "37"][..],
            &["--resolution", "20", "--velocities"],
            &["--format", "tum", "--resolution", "9"],
            &["--format", "json", "--resolution", "5", "--velocities"],
        ] {
            let mut direct = design.to_vec();
            direct.extend(output);
            let mut again = vec!["sample", "m.json"];
            again.extend(output);
            let (a, b) = (
                motion_tests::motion_cli(s.path(), &direct, b""),
                motion_tests::motion_cli(s.path(), &again, b""),
            );
            assert_ok!(b);
            assert_eq!(a.stdout, b.stdout, "{design:?} {output:?}");
        }
    }
}

#[test]
fn sample_evaluates_the_curve_not_the_stored_frames() {
    let s = Scratch::new();
    assert_ok!(cli!(s; "fit", "--resolution", "3", "-o", "m.json", "poses.txt"));
    let mut v = json(&s.read("m.json"));
    v["frames"] = serde_json::json!([{"u": 0.5, "matrix": "not read"}]);
    s.file("edited.json", v.to_string());
    let run = cli!(s; "sample", "--resolution", "10", "edited.json");
    assert_ok!(run);
    assert_eq!(
        run.stdout,
        cli!(s; "fit", "--resolution", "10", "poses.txt").stdout
    );
    // and from standard input
    let text = std::fs::read(s.join("m.json")).unwrap();
    let piped = cli!(s, stdin = &text; "sample", "-");
    assert_eq!(piped.stdout, cli!(s; "fit", "poses.txt").stdout);
}

#[test]
fn refine_adds_the_knots_and_keeps_the_motion() {
    let s = Scratch::new();
    let tum = tum(&s);
    assert_ok!(cli!(s; "fit", "--ctrl", "5", "--method", "polar", "-o", "m.json", &tum));
    let run = cli!(s; "refine", "--insert", "0.3,0.5,0.5", "m.json");
    assert_ok!(run);
    assert!(
        run.stderr
            .contains("3 knots inserted: 5 -> 8 control points"),
        "{}",
        run.stderr
    );
    let (old, new) = (json(&s.read("m.json")), json(&run.stdout));
    let mut expected = numbers(&old["knots"]);
    expected.extend([0.3, 0.5, 0.5]);
    expected.sort_by(f64::total_cmp);
    assert_eq!(numbers(&new["knots"]), expected);
    assert_eq!(new["control_points"].as_array().unwrap().len(), 8);
    assert_eq!(numbers(&new["weights"]).len(), 8);
    assert_eq!(new["time_span"], old["time_span"]);
    assert_eq!(new["params"], old["params"]);
    // the same frames to 1e-12, read back through sample
    s.file("r.json", &run.stdout);
    let header = "u,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33";
    let a = csv_rows(
        &cli!(s; "sample", "--resolution", "500", "m.json").stdout,
        header,
    );
    let b = csv_rows(
        &cli!(s; "sample", "--resolution", "500", "r.json").stdout,
        header,
    );
    assert_eq!(a.len(), 501);
    for (x, y) in a.iter().zip(&b) {
        let gap = x
            .iter()
            .zip(y)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-12, "u = {}: {gap}", x[0]);
    }
    // refining again keeps adding
    let twice = cli!(s; "refine", "--insert", "0.5", "--format", "json", "r.json");
    assert_eq!(
        json(&twice.stdout)["control_points"]
            .as_array()
            .unwrap()
            .len(),
        9
    );
    // other formats by --format or the extension, like every command
    assert_ok!(cli!(s; "refine", "--insert", "0.7", "-o", "r.csv", "m.json"));
    assert!(s.read("r.csv").starts_with("u,m00"));
}
