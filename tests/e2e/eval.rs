//! `motion-cli eval` (docs/math.md §14) on generated data: a ground truth with a gap,
//! and estimates made from it that are turned, shifted, perturbed and time-shifted by
//! known amounts, so that every number the command prints is known beforehand.

use motion_tests::{Run, motion_cli};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::{Scratch, json, numbers};

/// The ground truth's first time.
const T0: f64 = 1000.0;

/// The motion `tau` seconds after `T0`: a wavy loop that turns and pitches.
fn truth(tau: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(
            3.0 * (0.3 * tau).cos(),
            2.0 * (0.5 * tau).sin(),
            0.2 * tau.sin(),
        ),
        UnitQuaternion::from_euler_angles(0.1 * (0.7 * tau).sin(), 0.05 * tau.cos(), 0.2 * tau),
    )
}

/// The frame the estimates are seen from.
fn frame() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(1.0, -2.0, 0.5),
        UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
    )
}

/// One TUM line.
fn line(time: &str, p: &Isometry3<f64>) -> String {
    let (t, q) = (p.translation.vector, p.rotation.coords);
    format!(
        "{time} {} {} {} {} {} {} {}\n",
        t.x, t.y, t.z, q.x, q.y, q.z, q.w
    )
}

/// The ground-truth times after `T0`: 20 Hz from 0 to 20 s, none strictly between 10
/// and 12 s (a 2 s gap, the limit being 10 median steps, 0.5 s).
fn truth_steps() -> impl Iterator<Item = u32> {
    (0..=200).chain(240..=400)
}

fn ground_truth() -> String {
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in truth_steps() {
        let tau = f64::from(k) * 0.05;
        text += &line(&format!("{:.2}", T0 + tau), &truth(tau));
    }
    text
}

/// An estimate: the motion seen from [`frame`] at `T0 + tau - clock` for each `tau`
/// (the estimate's clock is `clock` seconds behind), moved by `noise(k)` in its own
/// frame.
fn estimate(taus: &[f64], clock: f64, noise: impl Fn(usize) -> Vector3<f64>) -> String {
    estimate_from(&frame(), taus, clock, noise)
}

/// As [`estimate`], seen from `seen_from`.
fn estimate_from(
    seen_from: &Isometry3<f64>,
    taus: &[f64],
    clock: f64,
    noise: impl Fn(usize) -> Vector3<f64>,
) -> String {
    let mut text = String::new();
    for (k, &tau) in taus.iter().enumerate() {
        let mut p = seen_from * truth(tau);
        p.translation.vector += noise(k);
        text += &line(&format!("{:.4}", T0 + tau - clock), &p);
    }
    text
}

fn eval(s: &Scratch, args: &[&str]) -> Run {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    motion_cli(s.path(), &all, b"")
}

fn ok(run: &Run) -> serde_json::Value {
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    json(&run.stdout)
}

fn no_noise(_: usize) -> Vector3<f64> {
    Vector3::zeros()
}

/// The ground truth's own times (every other one, outside the gap) as the estimate's.
fn every_other_truth_time() -> Vec<f64> {
    truth_steps()
        .step_by(2)
        .map(|k| f64::from(k) * 0.05)
        .collect()
}

#[test]
fn se3_alignment_recovers_the_frame_and_leaves_exactly_the_added_noise() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    // the first 50 poses exact, the rest 1 cm off along a fixed direction
    let taus = every_other_truth_time();
    let bump = Vector3::new(0.006, 0.0, 0.008);
    s.file(
        "est.tum",
        estimate(&taus, 0.0, |k| if k < 50 { Vector3::zeros() } else { bump }),
    );
    let v = ok(&eval(
        &s,
        &[
            "--align",
            "se3",
            "--align-first",
            "50",
            "--format",
            "json",
            "gt.txt",
            "est.tum",
        ],
    ));
    assert_eq!(v["association"]["kind"], "spline");
    assert_eq!(v["association"]["scored"], taus.len());
    assert_eq!(v["align"]["kind"], "se3");
    assert_eq!(v["align"]["poses"], 50);
    let stats = &v["stats"];
    let n = taus.len() as f64;
    // interpolation passes through the ground truth at its own times: the errors are
    // 0 for the first 50 and the bump's 1 cm for the others
    assert!(stats["min"].as_f64().unwrap() < 1e-9, "{stats}");
    assert!(
        (stats["max"].as_f64().unwrap() - 0.01).abs() < 1e-9,
        "{stats}"
    );
    let sse = 0.0001 * (n - 50.0);
    assert!(
        (stats["sse"].as_f64().unwrap() - sse).abs() < 1e-9,
        "{stats}"
    );
    assert!((stats["rmse"].as_f64().unwrap() - (sse / n).sqrt()).abs() < 1e-9);
    // the alignment is the frame's inverse
    let inverse = frame().inverse();
    let r = inverse.rotation.to_rotation_matrix();
    for (i, row) in v["align"]["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let row = numbers(row);
        for (j, x) in row.iter().enumerate() {
            assert!((x - r[(i, j)]).abs() < 1e-9, "rotation row {i}: {row:?}");
        }
    }
    let t = numbers(&v["align"]["translation"]);
    for (x, y) in t.iter().zip(inverse.translation.vector.iter()) {
        assert!((x - y).abs() < 1e-9, "{t:?}");
    }
    assert_eq!(v["align"]["scale"], 1.0);
    assert_eq!(
        v["ground_truth_fit"],
        "dq, degree 3, 362 control points (interpolation), time parameters"
    );
    assert_eq!(v["time_offset"]["seconds"], 0.0);
    assert!(v["time_offset"]["std"].is_null());
}

#[test]
fn spline_excludes_times_outside_and_in_gaps_where_nearest_finds_no_partner() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    // 10 Hz from 0.003 s to 20.903 s: 3 ms off the ground-truth times; 20 fall in the
    // gap (10.003 .. 11.903), 9 after the last ground-truth time (20.003 .. 20.803)
    let taus: Vec<f64> = (0..=208).map(|k| 0.003 + f64::from(k) * 0.1).collect();
    s.file("est.tum", estimate(&taus, 0.0, no_noise));
    let spline = ok(&eval(&s, &["--format", "json", "gt.txt", "est.tum"]));
    assert_eq!(spline["association"]["scored"], 209 - 20 - 9);
    assert_eq!(spline["association"]["excluded"]["in_gaps"], 20);
    assert_eq!(spline["association"]["excluded"]["gaps"], 1);
    assert_eq!(spline["association"]["excluded"]["outside"], 9);
    let nearest = ok(&eval(
        &s,
        &[
            "--association",
            "nearest",
            "--format",
            "json",
            "gt.txt",
            "est.tum",
        ],
    ));
    // nearest: every time within 10 ms of a ground-truth time; in the gap only 10.003 s
    // (3 ms after its start), and after the end only 20.003 s, have one
    assert_eq!(nearest["association"]["kind"], "nearest");
    assert_eq!(nearest["association"]["scored"], 209 - 19 - 8);
    assert_eq!(nearest["association"]["excluded"]["unmatched"], 27);
    assert!(nearest["ground_truth_fit"].is_null());
    // the text says the same, and why
    let run = eval(&s, &["gt.txt", "est.tum"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout.contains(
            "association: spline, 180 of 209 estimate poses scored; excluded: 9 outside the \
             ground truth's times, 20 in 1 gap of the ground truth"
        ),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout
            .contains("APE w.r.t. translation part (m)\n(with no alignment)")
    );
}

#[test]
fn time_offset_auto_recovers_a_known_shift_within_a_millisecond() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let taus: Vec<f64> = (0..=150).map(|k| 0.5 + f64::from(k) * 0.06).collect();
    s.file("est.tum", estimate(&taus, 0.137, no_noise));
    let v = ok(&eval(
        &s,
        &[
            "--align",
            "se3",
            "--time-offset",
            "auto",
            "--format",
            "json",
            "gt.txt",
            "est.tum",
        ],
    ));
    let d = v["time_offset"]["seconds"].as_f64().unwrap();
    assert!((d - 0.137).abs() < 1e-3, "offset {d}");
    assert!(v["time_offset"]["std"].as_f64().unwrap() < 1e-3);
    // scored at the offset: the residual is the fit's, far below the 0.1 m the shift
    // would leave
    assert!(
        v["stats"]["rmse"].as_f64().unwrap() < 1e-3,
        "{}",
        v["stats"]
    );
    // a given offset gives the same association
    let given = ok(&eval(
        &s,
        &[
            "--align",
            "se3",
            "--time-offset",
            "0.137",
            "--format",
            "json",
            "gt.txt",
            "est.tum",
        ],
    ));
    assert_eq!(given["time_offset"]["seconds"], 0.137);
    assert!(given["stats"]["rmse"].as_f64().unwrap() < 1e-3);
}

#[test]
fn several_estimates_give_an_array_a_table_and_one_errors_file() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let taus = every_other_truth_time();
    let same = Isometry3::identity();
    s.file("a.tum", estimate_from(&same, &taus, 0.0, no_noise));
    s.file(
        "b.tum",
        estimate_from(&same, &taus[..10], 0.0, |_| Vector3::new(0.0, 0.03, 0.04)),
    );
    let run = eval(
        &s,
        &[
            "--errors", "err.csv", "-o", "out.json", "gt.txt", "a.tum", "b.tum",
        ],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout.is_empty(),
        "-o writes the file, not standard output"
    );
    let v = json(&s.read("out.json"));
    let all = v.as_array().expect("an array for two estimates");
    assert_eq!(all.len(), 2);
    assert_eq!(all[0]["estimate"], "a.tum");
    assert_eq!(all[1]["estimate"], "b.tum");
    assert!((all[1]["stats"]["mean"].as_f64().unwrap() - 0.05).abs() < 1e-9);
    assert_eq!(all[1]["stats"]["count"], 10);
    for key in [
        "metric",
        "relation",
        "association",
        "align",
        "time_offset",
        "ground_truth_fit",
        "stats",
    ] {
        assert!(all[0].get(key).is_some(), "key {key}");
    }
    // the errors: a row per scored pose of each, with the estimate's own time
    let csv = s.read("err.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("estimate,time,error,x,y,z"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), taus.len() + 10);
    let b: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == "b.tum").collect();
    assert_eq!(b.len(), 10);
    assert_eq!(b[3][1], format!("{:.4}", T0 + taus[3]));
    let error: f64 = b[3][2].parse().unwrap();
    assert!((error - 0.05).abs() < 1e-9);
    // the aligned (here: not aligned) estimate position
    let y: f64 = b[3][4].parse().unwrap();
    assert!((y - (truth(taus[3]).translation.y + 0.03)).abs() < 1e-9);

    // the text ends with a row per estimate
    let run = eval(&s, &["gt.txt", "a.tum", "b.tum"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let table: Vec<&str> = run.stdout.lines().rev().take(3).collect();
    assert!(
        table[0].starts_with("b.tum\t0.050000\t0.050000\t"),
        "{table:?}"
    );
    assert!(table[1].starts_with("a.tum\t0.000000\t"), "{table:?}");
    assert_eq!(
        table[2],
        "estimate\trmse\tmean\tmedian\tstd\tmin\tmax\tsse\tcount"
    );
}

/// The trajectory of motion-core's evo comparison (`eval/testdata.rs`), as TUM files
/// with times `k` seconds.
fn evo_files(s: &Scratch) {
    let iso = |rv: [f64; 3], t: [f64; 3]| {
        Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_scaled_axis(Vector3::from(rv)),
        )
    };
    let frame = iso([0.3, -0.2, 0.5], [1.0, -2.0, 0.5]);
    let (mut gt, mut est) = (String::new(), String::new());
    for k in 0..40 {
        let k = f64::from(k);
        let g = iso(
            [0.1 * (0.5 * k).sin(), 0.2 * (0.3 * k).cos(), 0.15 * k],
            [
                3.0 * (0.2 * k).cos() + 0.4 * k,
                2.0 * (0.3 * k).sin(),
                0.05 * k * k / 10.0,
            ],
        );
        let d = iso(
            [
                0.02 * (1.7 * k + 0.3).sin(),
                0.015 * (2.3 * k).cos(),
                0.01 * (0.9 * k + 1.0).sin(),
            ],
            [
                0.05 * (1.3 * k).sin(),
                0.04 * (1.9 * k + 0.2).cos(),
                0.03 * (2.9 * k).sin(),
            ],
        );
        let mut e = g * d;
        e.translation.vector *= 1.3;
        let e = frame * e;
        gt += &line(&format!("{k}"), &g);
        est += &line(&format!("{k}"), &e);
    }
    s.file("gt.tum", gt);
    s.file("est.tum", est);
}

#[test]
fn index_and_nearest_association_give_evos_numbers() {
    let s = Scratch::new();
    evo_files(&s);
    // evo 1.38.1: APE trans_part after SE(3) Umeyama alignment
    // [rmse, mean, median, std, min, max, sse], 40 poses (motion-core's evo_reference.rs)
    let ape_se3 = [
        1.824175535534835,
        1.70340592002611,
        1.715502473708903,
        0.6527056427393624,
        0.21974021981730807,
        2.7896977055381074,
        133.1046553777521,
    ];
    // RPE trans_part, 3 frames, consecutive pairs, after Sim(3), 13 pairs
    let rpe_sim3 = [
        0.08404090082678468,
        0.07625221774288002,
        0.07052346956938921,
        0.03533372752866403,
        0.030543852176762486,
        0.1456841197829872,
        0.09181734915310696,
    ];
    let keys = ["rmse", "mean", "median", "std", "min", "max", "sse"];
    for association in ["index", "nearest"] {
        let v = ok(&eval(
            &s,
            &[
                "--association",
                association,
                "--align",
                "se3",
                "--format",
                "json",
                "gt.tum",
                "est.tum",
            ],
        ));
        assert_eq!(v["stats"]["count"], 40);
        for (key, evo) in keys.iter().zip(ape_se3) {
            let ours = v["stats"][key].as_f64().unwrap();
            assert!(
                (ours - evo).abs() < 1e-9,
                "{association} APE {key}: {ours} vs evo {evo}"
            );
        }
        let v = ok(&eval(
            &s,
            &[
                "--association",
                association,
                "--metric",
                "rpe",
                "--delta",
                "3",
                "--align",
                "sim3",
                "--format",
                "json",
                "gt.tum",
                "est.tum",
            ],
        ));
        assert_eq!(v["stats"]["count"], 13);
        for (key, evo) in keys.iter().zip(rpe_sim3) {
            let ours = v["stats"][key].as_f64().unwrap();
            assert!(
                (ours - evo).abs() < 1e-9,
                "{association} RPE {key}: {ours} vs evo {evo}"
            );
        }
    }
}

#[test]
fn repeated_ground_truth_times_are_approximated_and_say_so() {
    let s = Scratch::new();
    // the ground truth with one pose written twice, as fr2_desk has a time twice
    let gt = ground_truth();
    let third = gt.lines().nth(3).unwrap();
    assert!(third.starts_with("1000.10 "));
    s.file(
        "gt.txt",
        gt.replacen(third, &format!("{third}\n{third}"), 1),
    );
    let taus = every_other_truth_time();
    s.file(
        "est.tum",
        estimate_from(&Isometry3::identity(), &taus, 0.0, no_noise),
    );
    let run = eval(&s, &["--format", "json", "gt.txt", "est.tum"]);
    let v = ok(&run);
    assert!(
        run.stderr.contains(
            "note: gt.txt: 1 timestamp repeats, which interpolation cannot fit: the ground truth \
             is approximated with 91 control points (choose with --ctrl or --smooth)"
        ),
        "{}",
        run.stderr
    );
    assert_eq!(
        v["ground_truth_fit"],
        "dq, degree 3, 91 control points (approximation), time parameters"
    );
    // a smooth motion at 20 Hz: the approximation stays within a millimetre
    assert!(v["stats"]["max"].as_f64().unwrap() < 1e-3, "{}", v["stats"]);
}

/// The `error:` lines of a run that must fail with nothing written.
fn refused(s: &Scratch, args: &[&str]) -> String {
    let before = s.listing();
    let run = eval(s, args);
    assert_eq!(run.code, Some(1), "{args:?}: {}", run.stderr);
    assert!(
        run.stdout.is_empty(),
        "{args:?}: partial output {}",
        run.stdout
    );
    assert_eq!(s.listing(), before, "{args:?} wrote a file");
    let lines = run.error_lines();
    assert_eq!(lines.len(), 1, "{}", run.stderr);
    lines[0].to_string()
}

#[test]
fn bad_input_is_one_clear_error_and_no_output() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let taus = every_other_truth_time();
    s.file("est.tum", estimate(&taus, 0.0, no_noise));
    s.file("late.tum", estimate(&taus, -1000.0, no_noise));
    s.file("gap.tum", estimate(&[10.3, 10.6, 11.2], 0.0, no_noise));
    s.file("two.tum", estimate(&taus[..2], 0.0, no_noise));
    let line_taus: Vec<f64> = (0..10).map(f64::from).collect();
    // collinear: positions on one line
    let mut collinear = String::new();
    let mut truth_line = String::new();
    for &tau in &line_taus {
        let p = Isometry3::translation(tau, 0.0, 0.0);
        collinear += &line(&format!("{tau}"), &(frame() * p));
        truth_line += &line(&format!("{tau}"), &p);
    }
    s.file("line_gt.tum", truth_line);
    s.file("line.tum", collinear);
    let out = ["-o", "out.json"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = extra.to_vec();
        v.extend_from_slice(&out);
        v
    };

    let e = refused(&s, &with(&["gt.txt", "late.tum"]));
    assert!(
        e.starts_with("error: --association spline: late.tum: none of the 181 estimate times can be scored: 181 lie outside"),
        "{e}"
    );
    let e = refused(&s, &with(&["gt.txt", "gap.tum"]));
    assert!(e.contains("none of the 3 estimate times can be scored: 0 lie outside the ground truth's times and 3 in its gaps"), "{e}");
    let e = refused(&s, &with(&["--association", "index", "gt.txt", "est.tum"]));
    assert!(
        e.starts_with("error: --association index: est.tum: the ground truth has 362 poses and the estimate 181"),
        "{e}"
    );
    let e = refused(&s, &with(&["--align", "se3", "gt.txt", "two.tum"]));
    assert!(e.starts_with("error: --align se3: two.tum:"), "{e}");
    assert!(e.contains('2') && e.contains('3'), "{e}");
    let e = refused(&s, &with(&["--align", "se3", "line_gt.tum", "line.tum"]));
    assert!(
        e.starts_with("error: --align se3: line.tum: se3 alignment is degenerate"),
        "{e}"
    );
    let e = refused(
        &s,
        &with(&["--metric", "rpe", "--delta", "500", "gt.txt", "est.tum"]),
    );
    assert!(
        e.starts_with("error: --delta: est.tum: the RPE delta 500 frames forms no pair"),
        "{e}"
    );
    let e = refused(
        &s,
        &with(&[
            "--time-offset",
            "auto",
            "--offset-range",
            "30",
            "--align",
            "se3",
            "gt.txt",
            "est.tum",
        ]),
    );
    assert!(e.starts_with("error: --offset-range 30: est.tum:"), "{e}");
    let e = refused(&s, &with(&["--metric", "kitti", "gt.txt", "est.tum"]));
    assert!(
        e.starts_with("error: --metric kitti: est.tum: no KITTI segment fits"),
        "{e}"
    );
    let e = refused(
        &s,
        &with(&["--association", "nearest", "gt.txt", "late.tum"]),
    );
    assert!(
        e.starts_with("error: --association nearest: late.tum: no estimate time is within 0.01 s"),
        "{e}"
    );
    let e = refused(&s, &with(&["--params", "chord", "gt.txt", "est.tum"]));
    assert!(
        e.starts_with("error: --params chord: the ground truth's fit"),
        "{e}"
    );
    let e = refused(
        &s,
        &with(&[
            "--association",
            "nearest",
            "--t-max-diff",
            "-1",
            "gt.txt",
            "est.tum",
        ]),
    );
    assert!(
        e.starts_with("error: --t-max-diff: the largest time difference is -1"),
        "{e}"
    );
    let e = refused(
        &s,
        &with(&[
            "--time-offset",
            "auto",
            "--offset-range",
            "0",
            "gt.txt",
            "est.tum",
        ]),
    );
    assert!(
        e.starts_with("error: --offset-range 0: give a positive"),
        "{e}"
    );
    let e = refused(
        &s,
        &with(&[
            "--align",
            "se3",
            "--align-first",
            "500",
            "gt.txt",
            "est.tum",
        ]),
    );
    assert!(
        e.starts_with("error: --align-first: est.tum: the number of poses to align on is 500"),
        "{e}"
    );
    let e = refused(&s, &["gt.txt", "est.tum", "--errors", "est.tum"]);
    assert_eq!(
        e,
        "error: --errors est.tum: that is the estimate est.tum; choose another output file"
    );
    let e = refused(&s, &["gt.txt", "est.tum", "-o", "gt.txt"]);
    assert!(
        e.starts_with("error: -o gt.txt: that is the input file"),
        "{e}"
    );
    // a refused summary file leaves no errors table behind
    std::fs::create_dir(s.path().join("out")).unwrap();
    let e = refused(
        &s,
        &["gt.txt", "est.tum", "--errors", "err.csv", "-o", "out"],
    );
    assert_eq!(e, "error: -o out: is a directory; give a file name");
    // KITTI files have no times: spline or nearest association is refused by name
    s.file(
        "est.kitti",
        "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n",
    );
    let e = refused(
        &s,
        &with(&["--association", "nearest", "gt.txt", "est.kitti"]),
    );
    assert!(e.contains("est.kitti has no timestamps"), "{e}");
}

/// A KITTI file: a 3x4 matrix a row.
fn kitti(poses: impl Iterator<Item = Isometry3<f64>>) -> String {
    let mut text = String::new();
    for p in poses {
        let m = p.to_homogeneous();
        let row: Vec<String> = (0..3)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .map(|(i, j)| format!("{:e}", m[(i, j)]))
            .collect();
        text += &row.join(" ");
        text.push('\n');
    }
    text
}

#[test]
fn kitti_drift_of_files_without_times_pairs_by_index() {
    let s = Scratch::new();
    // a drive turning slowly, 1 m a frame; the estimate 2 % too long
    let drive = |scale: f64| {
        (0..1200).map(move |k| {
            let k = f64::from(k);
            let yaw = 0.002 * k;
            Isometry3::from_parts(
                Translation3::new(
                    scale * 500.0 * yaw.sin(),
                    0.0,
                    scale * 500.0 * (1.0 - yaw.cos()),
                ),
                UnitQuaternion::from_euler_angles(0.0, yaw, 0.0),
            )
        })
    };
    s.file("gt.txt", kitti(drive(1.0)));
    s.file("est.txt", kitti(drive(1.02)));
    let v = ok(&eval(
        &s,
        &[
            "--metric", "kitti", "--errors", "seg.csv", "--format", "json", "gt.txt", "est.txt",
        ],
    ));
    assert_eq!(v["association"]["kind"], "index");
    assert_eq!(v["association"]["scored"], 1200);
    // each segment's error is 2 % of its chord, a little under its length on this arc
    let t = v["stats"]["translation_percent"].as_f64().unwrap();
    assert!(t > 1.9 && t < 2.0, "{t}");
    // the same rotations: no rotational drift
    assert!(v["stats"]["rotation_deg_per_100m"].as_f64().unwrap() < 1e-6);
    let segments = v["stats"]["segments"].as_u64().unwrap() as usize;
    let csv = s.read("seg.csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("estimate,first,last,length,translation_percent,rotation_deg_per_100m")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), segments);
    // from every 10th frame, lengths 100 to 800 m: the first ends past frame 100
    assert!(rows[0].starts_with("est.txt,0,101,100,"), "{}", rows[0]);
}

#[test]
fn sim3_and_posyaw_recover_scale_and_yaw() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let taus = every_other_truth_time();
    // turned about z only and shifted: posyaw undoes it
    let yaw = Isometry3::from_parts(
        Translation3::new(2.0, -1.0, 0.3),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 1.2),
    );
    s.file("yaw.tum", estimate_from(&yaw, &taus, 0.0, no_noise));
    let v = ok(&eval(
        &s,
        &["--align", "posyaw", "--format", "json", "gt.txt", "yaw.tum"],
    ));
    assert!(v["stats"]["max"].as_f64().unwrap() < 1e-9, "{}", v["stats"]);
    // posyaw cannot undo a roll: the error stays, where se3 removes it
    s.file("rolled.tum", estimate(&taus, 0.0, no_noise));
    let v = ok(&eval(
        &s,
        &[
            "--align",
            "posyaw",
            "--format",
            "json",
            "gt.txt",
            "rolled.tum",
        ],
    ));
    assert!(v["stats"]["rmse"].as_f64().unwrap() > 0.1, "{}", v["stats"]);
    let v = ok(&eval(
        &s,
        &["--align", "se3", "--format", "json", "gt.txt", "rolled.tum"],
    ));
    assert!(v["stats"]["max"].as_f64().unwrap() < 1e-9, "{}", v["stats"]);
    // scaled by 0.7: sim3 finds 1 / 0.7
    let mut scaled = String::new();
    for line in estimate_from(&yaw, &taus, 0.0, no_noise).lines() {
        let f: Vec<f64> = line.split(' ').map(|v| v.parse().unwrap()).collect();
        scaled += &format!(
            "{:.4} {} {} {} {} {} {} {}\n",
            f[0],
            0.7 * f[1],
            0.7 * f[2],
            0.7 * f[3],
            f[4],
            f[5],
            f[6],
            f[7]
        );
    }
    s.file("scaled.tum", scaled);
    let v = ok(&eval(
        &s,
        &[
            "--align",
            "sim3",
            "--format",
            "json",
            "gt.txt",
            "scaled.tum",
        ],
    ));
    let scale = v["align"]["scale"].as_f64().unwrap();
    assert!((scale - 1.0 / 0.7).abs() < 1e-9, "{scale}");
    assert!(v["stats"]["max"].as_f64().unwrap() < 1e-9, "{}", v["stats"]);
    // se3 cannot: a 30 % scale error leaves errors of decimetres
    let v = ok(&eval(
        &s,
        &["--align", "se3", "--format", "json", "gt.txt", "scaled.tum"],
    ));
    assert!(v["stats"]["rmse"].as_f64().unwrap() > 0.1, "{}", v["stats"]);
}

/// A millimetre-scale error that varies from pose to pose, so that the plot's colours
/// span the colormap.
fn wobble(k: usize) -> Vector3<f64> {
    let k = k as f64;
    Vector3::new(
        2e-3 * (0.7 * k).sin(),
        1e-3 * (1.3 * k).cos(),
        5e-4 * (0.3 * k).sin(),
    )
}

/// The pixel of `image` closest in colour to `rgb`, as the largest channel difference.
fn closest(pixels: &[[u8; 3]], rgb: [u8; 3]) -> u8 {
    pixels
        .iter()
        .map(|p| (0..3).map(|c| p[c].abs_diff(rgb[c])).max().unwrap_or(0))
        .min()
        .unwrap_or(u8::MAX)
}

#[test]
fn plot_png_is_large_not_blank_and_its_colour_bar_spans_viridis() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    s.file("est.tum", estimate(&every_other_truth_time(), 0.0, wobble));
    let run = eval(
        &s,
        &[
            "--align", "se3", "--plot", "plot.png", "-o", "out.json", "gt.txt", "est.tum",
        ],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let summary = json(&std::fs::read_to_string(s.path().join("out.json")).expect("summary"));
    assert!(summary["stats"]["rmse"].as_f64().expect("rmse") > 1e-4);
    let png = std::fs::read(s.path().join("plot.png")).expect("plot.png written");
    let image = image::load_from_memory(&png).expect("a PNG").to_rgb8();
    let (w, h) = image.dimensions();
    assert!(w >= 1200 && h >= 800, "{w}x{h}");
    // not blank: the luminance varies
    let lum: Vec<f64> = image
        .pixels()
        .map(|p| f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2]))
        .collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64;
    assert!(var > 100.0, "variance {var}");
    // the colour bar: a column 130 - 5 - 12 pixels from the right edge, from viridis'
    // dark purple #440154 to its yellow #fde725
    let bar: Vec<[u8; 3]> = (0..h)
        .map(|y| image.get_pixel(w - 130 + 5 + 12, y).0)
        .collect();
    assert!(
        closest(&bar, [0x44, 0x01, 0x54]) <= 12,
        "no dark end in the bar"
    );
    assert!(
        closest(&bar, [0xfd, 0xe7, 0x25]) <= 12,
        "no yellow end in the bar"
    );
    // and the trajectory is coloured: points of both ends in the right half
    let right: Vec<[u8; 3]> = image
        .enumerate_pixels()
        .filter(|(x, _, _)| *x > w / 2 && *x < w - 130)
        .map(|(_, _, p)| p.0)
        .collect();
    assert!(closest(&right, [0x44, 0x01, 0x54]) <= 30, "no dark point");
    assert!(closest(&right, [0xfd, 0xe7, 0x25]) <= 30, "no yellow point");
}

/// The texts of an SVG's `<text>` elements.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_string())
        .collect()
}

#[test]
fn plot_svg_has_the_legend_and_several_estimates_share_one_figure() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let taus = every_other_truth_time();
    s.file("est.tum", estimate(&taus, 0.0, wobble));
    s.file("est2.tum", estimate(&taus, 0.0, |k| 2.0 * wobble(k + 3)));
    let run = eval(
        &s,
        &[
            "--align", "se3", "--format", "json", "--plot", "plot.svg", "gt.txt", "est.tum",
        ],
    );
    let summary = ok(&run);
    let svg = std::fs::read_to_string(s.path().join("plot.svg")).expect("plot.svg written");
    let texts = svg_texts(&svg);
    let rmse = summary["stats"]["rmse"].as_f64().expect("rmse");
    for (label, key) in [("rmse", "rmse"), ("median", "median"), ("mean", "mean")] {
        let entry = texts
            .iter()
            .find(|t| t.starts_with(&format!("{label} ")))
            .unwrap_or_else(|| panic!("no {label} in the legend: {texts:?}"));
        // the legend's number is the summary's, to 4 significant digits
        let shown: f64 = entry[label.len() + 1..].parse().expect("a number");
        let value = summary["stats"][key].as_f64().expect("stat");
        assert!((shown - value).abs() <= 1e-3 * value, "{entry} vs {value}");
    }
    assert!(rmse > 0.0);
    for t in [
        "ground truth",
        "APE, translation part (m)",
        "time from the first scored pose (s)",
    ] {
        assert!(texts.iter().any(|x| x == t), "no {t:?} in {texts:?}");
    }

    // two estimates: one figure, each estimate's lines named in the legend
    let run = eval(
        &s,
        &[
            "--metric", "rpe", "--plot", "two.svg", "gt.txt", "est.tum", "est2.tum",
        ],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let texts = svg_texts(&std::fs::read_to_string(s.path().join("two.svg")).expect("two.svg"));
    for name in ["est.tum", "est2.tum"] {
        for label in ["rmse", "median", "mean"] {
            let prefix = format!("{name}: {label} ");
            assert!(
                texts.iter().any(|t| t.starts_with(&prefix)),
                "no {prefix:?} in {texts:?}"
            );
        }
    }
    assert!(
        texts.iter().any(|t| t == "RPE, translation part (m)"),
        "{texts:?}"
    );
}

#[test]
fn a_plot_that_cannot_be_written_is_one_error_and_leaves_no_output() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    s.file("est.tum", estimate(&every_other_truth_time(), 0.0, wobble));
    std::fs::create_dir(s.path().join("dir.png")).expect("mkdir");
    let others = [
        "-o",
        "out.json",
        "--errors",
        "errors.csv",
        "gt.txt",
        "est.tum",
    ];
    let with = |plot: &'static str| -> Vec<&'static str> {
        let mut v = vec!["--plot", plot];
        v.extend_from_slice(&others);
        v
    };

    // an extension that names no format: a usage error, before anything is read
    let before = s.listing();
    let run = eval(&s, &with("plot.jpg"));
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("--plot") && run.stderr.contains(".png nor .svg"),
        "{}",
        run.stderr
    );
    assert_eq!(s.listing(), before);

    let e = refused(&s, &with("missing/plot.png"));
    assert!(
        e.starts_with("error: --plot missing/plot.png: cannot create a file in missing"),
        "{e}"
    );
    let e = refused(&s, &with("dir.png"));
    assert!(
        e.starts_with("error: --plot dir.png: not a regular file"),
        "{e}"
    );
    // an estimate is never replaced by the plot
    s.file("est.png", estimate(&every_other_truth_time(), 0.0, wobble));
    let e = refused(&s, &["--plot", "est.png", "gt.txt", "est.png"]);
    assert!(
        e.starts_with("error: --plot est.png: that is the estimate est.png"),
        "{e}"
    );
    s.file("gt.svg", ground_truth());
    let e = refused(&s, &["--plot", "gt.svg", "gt.svg", "est.tum"]);
    assert!(
        e.starts_with("error: --plot gt.svg: that is the ground truth gt.svg"),
        "{e}"
    );
}

#[test]
fn kitti_plots_the_segments_drift_along_the_path_seen_down_up() {
    let s = Scratch::new();
    // a y-up drive of 1 m a frame turning slowly; the estimate 3 % too long
    let drive = |scale: f64| {
        (0..900).map(move |k| {
            let yaw = 0.002 * f64::from(k);
            Isometry3::from_parts(
                Translation3::new(
                    scale * 500.0 * yaw.sin(),
                    0.0,
                    scale * 500.0 * (1.0 - yaw.cos()),
                ),
                UnitQuaternion::from_euler_angles(0.0, yaw, 0.0),
            )
        })
    };
    s.file("gt.txt", kitti(drive(1.0)));
    s.file("est.txt", kitti(drive(1.03)));
    let v = ok(&eval(
        &s,
        &[
            "--metric", "kitti", "--up", "y", "--format", "json", "--plot", "k.svg", "gt.txt",
            "est.txt",
        ],
    ));
    let texts = svg_texts(&s.read("k.svg"));
    for t in [
        "start of the segment along the ground truth's path (m)",
        "translation drift (%)",
        "z (m)",
        "x (m)",
    ] {
        assert!(texts.iter().any(|x| x == t), "no {t:?} in {texts:?}");
    }
    // the mean line is KITTI's number: the mean drift of all segments
    let mean = texts
        .iter()
        .find_map(|t| t.strip_prefix("mean "))
        .expect("a mean in the legend");
    let shown: f64 = mean.parse().expect("a number");
    let t = v["stats"]["translation_percent"].as_f64().expect("drift");
    assert!(t > 2.8 && (shown - t).abs() < 1e-3 * t, "{shown} vs {t}");
}
