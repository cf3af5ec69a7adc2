//! Every command and option, each checked by its effect on the output.

use motion_tests::{MATRIX_HEADER, assert_ok, cli, csv_rows};

use crate::{Scratch, json, numbers};

#[test]
fn canonical_call_interpolates_the_default_poses() {
    let s = Scratch::new();
    let run = cli!(s; "fit", "--degree", "3", "--ctrl", "4", "poses.txt");
    assert_ok!(run);
    assert!(
        run.stderr.is_empty(),
        "no warnings on the default: {}",
        run.stderr
    );
    let rows = csv_rows(&run.stdout, MATRIX_HEADER);
    assert_eq!(rows.len(), 101, "default resolution 100 gives 101 frames");
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[100][0], 1.0);
    // ends on the last pose: translation (5, -5, 6)
    let last = &rows[100];
    for (got, want) in [last[4], last[8], last[12]].iter().zip([5.0, -5.0, 6.0]) {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    // every rotation block orthonormal
    for r in &rows {
        let m = |i: usize, j: usize| r[1 + 4 * i + j];
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| m(k, i) * m(k, j)).sum();
                assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert_eq!([m(3, 0), m(3, 1), m(3, 2), m(3, 3)], [0.0, 0.0, 0.0, 1.0]);
    }
}

#[test]
fn degree_ctrl_method_and_radius_reach_the_json() {
    let s = Scratch::new();
    let run = cli!(s; "fit", "--degree", "2", "--ctrl", "3", "--method", "polar", "--radius", "5", "--format", "json", "poses.txt");
    assert_ok!(run);
    let v = json(&run.stdout);
    assert_eq!(v["mode"], "approximation");
    assert_eq!(v["method"], "polar");
    assert_eq!(v["degree"], 2);
    assert_eq!(v["radius"], 5.0);
    assert_eq!(v["control_points"].as_array().unwrap().len(), 3);
    assert_eq!(numbers(&v["knots"]).len(), 6);
    assert_eq!(numbers(&v["weights"]), vec![1.0; 3]);
    assert_eq!(v["residuals"]["per_pose"].as_array().unwrap().len(), 4);
    // pinned ends: no residual at the first and last pose
    assert!(
        v["residuals"]["per_pose"][0]["translation"]
            .as_f64()
            .unwrap()
            < 1e-12
    );
    assert!(
        v["residuals"]["per_pose"][3]["translation"]
            .as_f64()
            .unwrap()
            < 1e-12
    );
    assert!(v["residuals"]["max_translation"].as_f64().unwrap() > 1e-3);
    // polar control points are double quaternions: both halves unit for data-like points
    let p0 = numbers(&v["control_points"][0]);
    let g: f64 = p0[..4].iter().map(|x| x * x).sum();
    assert!((g - 1.0).abs() < 1e-12, "{p0:?}");
}

#[test]
fn missing_degree_uses_the_highest_the_poses_allow() {
    let s = Scratch::new();
    let three = s.file(
        "three.txt",
        "0 0 0 1\n0 0 0.5 0.8660254037844386\n0 0 1 0\n0 0 0 0\n1 0 0 0\n2 1 0 0\n",
    );
    let run = cli!(s; "fit", "--format", "json", three);
    assert_ok!(run);
    assert!(
        run.stderr
            .contains("note: 3 poses allow degree 2 at most; using degree 2"),
        "{}",
        run.stderr
    );
    assert_eq!(json(&run.stdout)["degree"], 2);
}

#[test]
fn parameters_and_knots_options() {
    let s = Scratch::new();
    let params = |kind: &str| {
        let run = cli!(s; "fit", "--params", kind, "--format", "json", "poses.txt");
        assert_ok!(run);
        numbers(&json(&run.stdout)["params"])
    };
    let uniform = params("uniform");
    assert_eq!(uniform, vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
    let (chord, centripetal) = (params("chord"), params("centripetal"));
    assert!(chord != centripetal && chord != uniform);
    assert!(chord.windows(2).all(|w| w[0] < w[1]) && centripetal.windows(2).all(|w| w[0] < w[1]));
    // centripetal steps are the square roots of the chord steps
    let steps = |u: &[f64]| u.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>();
    let (c, r) = (steps(&chord), steps(&centripetal));
    let ratio = c[0] / c[1];
    assert!(((r[0] / r[1]) - ratio.sqrt()).abs() < 1e-12);

    let knots = |args: &[&str]| {
        let mut all = vec!["fit", "--format", "json"];
        all.extend_from_slice(args);
        all.push("poses.txt");
        let run = motion_tests::motion_cli(s.path(), &all, b"");
        assert_ok!(run);
        numbers(&json(&run.stdout)["knots"])
    };
    assert_eq!(
        knots(&["--degree", "1", "--params", "uniform", "--knots", "uniform"]),
        vec![0., 0., 1. / 3., 2. / 3., 1., 1.]
    );
    assert_eq!(
        knots(&["--degree", "1", "--knots", "0,0,0.2,0.7,1,1"]),
        vec![0., 0., 0.2, 0.7, 1., 1.]
    );
    let average = knots(&["--degree", "2"]);
    assert!(
        (average[3] - (chord[1] + chord[2]) / 2.0).abs() < 1e-15,
        "eq. 9.8: {average:?}"
    );
}

#[test]
fn free_ends_let_the_first_frame_move() {
    let s = Scratch::new();
    let first_frame = |extra: &[&str]| {
        let mut args = vec!["fit", "--degree", "2", "--ctrl", "3", "--resolution", "4"];
        args.extend_from_slice(extra);
        args.push("poses.txt");
        let run = motion_tests::motion_cli(s.path(), &args, b"");
        assert_ok!(run);
        csv_rows(&run.stdout, MATRIX_HEADER)[0].clone()
    };
    let pinned = first_frame(&[]);
    let free = first_frame(&["--free-ends"]);
    assert!(
        [pinned[4], pinned[8], pinned[12]]
            .iter()
            .all(|v| v.abs() < 1e-12),
        "pinned to the origin pose"
    );
    assert!(
        [free[4], free[8], free[12]].iter().any(|v| v.abs() > 1e-3),
        "free ends move off it: {free:?}"
    );
}

#[test]
fn alignment_flips_are_warned_and_no_align_keeps_signs() {
    let s = Scratch::new();
    let poses = crate::default_poses();
    let mut text = String::new();
    for (k, (q, _)) in poses.iter().enumerate() {
        let sign = if k == 2 { -1.0 } else { 1.0 };
        text.push_str(&format!(
            "{} {} {} {}\n",
            sign * q[0],
            sign * q[1],
            sign * q[2],
            sign * q[3]
        ));
    }
    for (_, t) in &poses {
        text.push_str(&format!("{} {} {} 0\n", t[0], t[1], t[2]));
    }
    let flipped = s.file("flipped.txt", text);
    let aligned = cli!(s; "fit", "--ctrl", "3", "--degree", "2", &flipped);
    assert_ok!(aligned);
    assert!(aligned.stderr.contains("warning: flipped.txt: hemisphere alignment flipped the sign of 1 quaternion: pose 2 (line 3)"), "{}", aligned.stderr);
    let original = cli!(s; "fit", "--ctrl", "3", "--degree", "2", "poses.txt");
    assert_eq!(
        aligned.stdout, original.stdout,
        "a sign flip changes nothing with alignment"
    );
    let unaligned = cli!(s; "fit", "--ctrl", "3", "--degree", "2", "--no-align", &flipped);
    assert_ok!(unaligned);
    assert!(unaligned.stderr.is_empty());
    assert_ne!(
        unaligned.stdout, original.stdout,
        "without alignment the sign matters"
    );
}

#[test]
fn resolution_and_velocities() {
    let s = Scratch::new();
    let run = cli!(s; "fit", "--resolution", "1000", "--velocities", "poses.txt");
    assert_ok!(run);
    let rows = csv_rows(&run.stdout, &format!("{MATRIX_HEADER},vx,vy,vz,wx,wy,wz"));
    assert_eq!(rows.len(), 1001);
    // linear velocity against central differences of the translation column
    for z in [100, 400, 777] {
        let h = rows[z + 1][0] - rows[z - 1][0];
        for (axis, col) in [(0, 4), (1, 8), (2, 12)] {
            let fd = (rows[z + 1][col] - rows[z - 1][col]) / h;
            let v = rows[z][17 + axis];
            assert!(
                (fd - v).abs() < 1e-3 * v.abs().max(1.0),
                "z={z} axis={axis}: {fd} vs {v}"
            );
        }
    }
}

#[test]
fn tolerance_picks_a_count_and_report_prints_the_table() {
    let s = Scratch::new();
    // a dense helix: many poses, few control points needed
    let mut text = String::from("# t x y z qx qy qz qw\n");
    for k in 0..300 {
        let a = k as f64 * 0.02;
        text.push_str(&format!(
            "{} {} {} {} 0 0 {} {}\n",
            k as f64 * 0.1,
            3.0 * a.cos(),
            3.0 * a.sin(),
            0.5 * a,
            (a / 2.0).sin(),
            (a / 2.0).cos()
        ));
    }
    let helix = s.file("helix.tum", text);
    let run = cli!(s; "fit", "--tolerance", "0.001,0.1", "--report", "--format", "json", &helix);
    assert_ok!(run);
    let note = run
        .stderr
        .lines()
        .find(|l| l.starts_with("note: "))
        .expect("a note with the count");
    let count: usize = note["note: ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        note.contains("keep the residuals within the tolerance"),
        "{note}"
    );
    let v = json(&run.stdout);
    assert_eq!(v["control_points"].as_array().unwrap().len(), count);
    assert!((4..100).contains(&count), "{count}");
    assert!(v["residuals"]["max_translation"].as_f64().unwrap() <= 0.001);
    assert!(v["residuals"]["max_rotation_deg"].as_f64().unwrap() <= 0.1);
    assert!(
        run.stderr
            .contains("residuals of the approximation (dq, degree 3"),
        "{}",
        run.stderr
    );
    assert!(run.stderr.contains("max translation"));
    assert!(
        run.stderr
            .contains("the 20 largest translation errors of 300")
    );
}

/// A TUM helix with a deterministic wobble on the positions: something to smooth.
fn wobbly_helix(count: usize, amplitude: f64) -> String {
    let mut text = String::from("# t x y z qx qy qz qw\n");
    for k in 0..count {
        let a = k as f64 * 0.02;
        let wobble = amplitude * ((k * 7919 % 101) as f64 / 50.0 - 1.0);
        text.push_str(&format!(
            "{} {} {} {} 0 0 {} {}\n",
            k as f64 * 0.1,
            3.0 * a.cos() + wobble,
            3.0 * a.sin() - wobble,
            0.5 * a,
            (a / 2.0).sin(),
            (a / 2.0).cos()
        ));
    }
    text
}

#[test]
fn smooth_auto_notes_and_writes_lambda_and_gcv() {
    let s = Scratch::new();
    let helix = s.file("helix.tum", wobbly_helix(300, 0.01));
    let run = cli!(s; "fit", "--smooth", "auto", "--report", "--format", "json", &helix);
    assert_ok!(run);
    let note = run
        .stderr
        .lines()
        .find(|l| l.starts_with("note: --smooth auto chose lambda "))
        .expect("a note with the chosen lambda");
    let v = json(&run.stdout);
    let lambda = v["smoothing"]["lambda"].as_f64().unwrap();
    let gcv = v["smoothing"]["gcv"].as_f64().unwrap();
    assert!(lambda > 1e-12 && lambda < 1e6, "{lambda}");
    assert!(gcv > 0.0);
    // the note and the JSON agree
    let noted: f64 = note["note: --smooth auto chose lambda ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (noted - lambda).abs() <= 1e-6 * lambda,
        "{note} vs {lambda}"
    );
    assert!(note.contains(&format!("GCV {gcv:.6e}")), "{note}");
    // as many control points as poses, but not an interpolation: residuals remain
    assert_eq!(v["control_points"].as_array().unwrap().len(), 300);
    assert_eq!(v["mode"], "approximation");
    let max = v["residuals"]["max_translation"].as_f64().unwrap();
    assert!(max > 1e-4 && max < 0.05, "{max}");
    assert!(run.stderr.contains("max translation"), "{}", run.stderr);
    // a fixed lambda gives that lambda's own score; the chosen one scores best
    let fixed =
        cli!(s; "fit", "--smooth", &format!("{}", lambda * 10.0), "--format", "json", &helix);
    assert_ok!(fixed);
    let w = json(&fixed.stdout);
    assert_eq!(w["smoothing"]["lambda"].as_f64().unwrap(), lambda * 10.0);
    assert!(w["smoothing"]["gcv"].as_f64().unwrap() > gcv);
    assert!(
        fixed.stderr.contains("note: --smooth lambda "),
        "{}",
        fixed.stderr
    );
}

#[test]
fn smooth_zero_is_the_plain_fit() {
    let s = Scratch::new();
    let helix = s.file("helix.tum", wobbly_helix(120, 0.01));
    for ctrl in ["40", "120"] {
        let plain = cli!(s; "fit", "--ctrl", ctrl, "--params", "chord", &helix);
        let zero = cli!(s; "fit", "--ctrl", ctrl, "--params", "chord", "--smooth", "0", &helix);
        assert_ok!(plain);
        assert_ok!(zero);
        assert_eq!(plain.stdout, zero.stdout, "--ctrl {ctrl}");
    }
    // and smoothing takes the repeated timestamp that stops interpolation
    let mut text = wobbly_helix(60, 0.01);
    text = text.replacen("\n0.1 ", "\n0 ", 1);
    let repeated = s.file("repeated.tum", text);
    assert_eq!(cli!(s; "fit", &repeated).code, Some(1));
    assert_ok!(cli!(s; "fit", "--smooth", "1e-6", "--free-ends", &repeated));
}

#[test]
fn bspline_weights_and_knots() {
    let s = Scratch::new();
    let plain = cli!(s; "bspline", "--degree", "2", "--format", "json", "poses.txt");
    assert_ok!(plain);
    let weighted = cli!(s; "bspline", "--degree", "2", "--weights", "1,4,1,1", "--format", "json", "poses.txt");
    assert_ok!(weighted);
    let (p, w) = (json(&plain.stdout), json(&weighted.stdout));
    assert_eq!(p["mode"], "bspline");
    assert!(p.get("params").is_none() && p.get("residuals").is_none());
    assert_eq!(numbers(&w["weights"]), vec![1.0, 4.0, 1.0, 1.0]);
    // the weight pulls the middle of the motion towards pose 1 at (5, 5, 0)
    let mid = |v: &serde_json::Value| {
        let m = &v["frames"][50]["matrix"];
        [
            m[0][3].as_f64().unwrap(),
            m[1][3].as_f64().unwrap(),
            m[2][3].as_f64().unwrap(),
        ]
    };
    let d = |a: [f64; 3]| ((a[0] - 5.0).powi(2) + (a[1] - 5.0).powi(2) + a[2].powi(2)).sqrt();
    let (dp, dw) = (d(mid(&p)), d(mid(&w)));
    assert!(dw < dp, "weighted {dw} vs plain {dp}");
    let knotted = cli!(s; "bspline", "--degree", "2", "--knots", "0,0,0,0.2,1,1,1", "--format", "json", "poses.txt");
    assert_ok!(knotted);
    assert_eq!(
        numbers(&json(&knotted.stdout)["knots"]),
        vec![0., 0., 0., 0.2, 1., 1., 1.]
    );
}

#[test]
fn info_reports_what_was_read() {
    let s = Scratch::new();
    let run = cli!(s; "info", "poses.txt");
    assert_ok!(run);
    let out = &run.stdout;
    assert!(out.contains("format        seed"), "{out}");
    assert!(out.contains("poses         4 (lines 4 to 7)"), "{out}");
    assert!(
        out.contains("radius        76.39437268410977 (automatic: 24 L / pi, L = 10)"),
        "{out}"
    );
    assert!(out.contains("0 -> 1"), "{out}");
    assert!(out.contains("max degree    3"), "{out}");
    let r = cli!(s; "info", "--radius", "2", "poses.txt");
    assert!(r.stdout.contains("chord lengths below use R = 2"));
    assert_ne!(r.stdout, run.stdout);
}

#[test]
fn completions_and_help() {
    let s = Scratch::new();
    for shell in ["bash", "zsh", "fish"] {
        let run = cli!(s; "completions", shell);
        assert_ok!(run);
        assert!(
            run.stdout.contains("motion-cli") && run.stdout.contains("free-ends"),
            "{shell}"
        );
    }
    for command in ["fit", "bspline", "info", "eval", "completions"] {
        let run = cli!(s; command, "--help");
        assert_ok!(run);
        assert!(
            run.stdout.contains("Example"),
            "{command} --help shows an example"
        );
        assert!(run.stdout.contains("motion-cli "), "{command}");
    }
    let fit = cli!(s; "fit", "--help");
    for option in [
        "--degree",
        "--ctrl",
        "--method",
        "--params",
        "--knots",
        "--free-ends",
        "--no-align",
        "--radius",
        "--resolution",
        "--format",
        "--output",
        "--tolerance",
        "--report",
        "--velocities",
        "--input-format",
    ] {
        assert!(fit.stdout.contains(option), "fit --help lists {option}");
    }
    let bspline = cli!(s; "bspline", "--help");
    assert!(bspline.stdout.contains("--weights"));
}
