//! Each input format read, each output format written.

use motion_tests::{MATRIX_HEADER, assert_ok, cli, csv_rows};

use crate::{Scratch, default_poses, json, numbers};

/// Rotation matrix of a unit quaternion (x, y, z, w), row-major.
fn matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    let [x, y, z, w] = q;
    [
        [
            1. - 2. * (y * y + z * z),
            2. * (x * y - z * w),
            2. * (x * z + y * w),
        ],
        [
            2. * (x * y + z * w),
            1. - 2. * (x * x + z * z),
            2. * (y * z - x * w),
        ],
        [
            2. * (x * z - y * w),
            2. * (y * z + x * w),
            1. - 2. * (x * x + y * y),
        ],
    ]
}

fn tum_text(times: &[f64]) -> String {
    let mut s = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for ((q, t), time) in default_poses().iter().zip(times) {
        s.push_str(&format!(
            "{time} {} {} {} {} {} {} {}\n",
            t[0], t[1], t[2], q[0], q[1], q[2], q[3]
        ));
    }
    s
}

/// EuRoC ground truth: header, nanoseconds, quaternion scalar first, spaces after the
/// commas, and the velocity and bias columns that are ignored.
fn euroc_text(times: &[i64]) -> String {
    let mut s = String::from(
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], \
         v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], \
         b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n",
    );
    for ((q, t), time) in default_poses().iter().zip(times) {
        s.push_str(&format!(
            "{time}, {}, {}, {}, {}, {}, {}, {}, 0.1, 0.2, 0.3, 0, 0, 0, 0, 0, 0\n",
            t[0], t[1], t[2], q[3], q[0], q[1], q[2]
        ));
    }
    s
}

fn kitti_text() -> String {
    let mut s = String::new();
    for (q, t) in default_poses() {
        let r = matrix(q);
        s.push_str(&format!(
            "{} {} {} {} {} {} {} {} {} {} {} {}\n",
            r[0][0],
            r[0][1],
            r[0][2],
            t[0],
            r[1][0],
            r[1][1],
            r[1][2],
            t[1],
            r[2][0],
            r[2][1],
            r[2][2],
            t[2]
        ));
    }
    s
}

fn json_text() -> String {
    let poses: Vec<String> = default_poses()
        .iter()
        .map(|(q, t)| {
            format!(
                r#"{{"rotation": [{}, {}, {}, {}], "translation": [{}, {}, {}]}}"#,
                q[0], q[1], q[2], q[3], t[0], t[1], t[2]
            )
        })
        .collect();
    format!("{{\"poses\": [\n  {}\n]}}\n", poses.join(",\n  "))
}

/// Every format of the same poses gives the same motion (uniform parameters: TUM
/// would pick time parameters otherwise).
#[test]
fn every_input_format_gives_the_same_motion() {
    let s = Scratch::new();
    let seed_commas = s.file(
        "commas.txt",
        std::fs::read_to_string(s.join("poses.txt"))
            .unwrap()
            .replace(' ', ", "),
    );
    let files = [
        ("poses.txt", "seed"),
        (&*seed_commas, "seed"),
        (
            &*s.file("poses.tum", tum_text(&[0.0, 1.0, 2.0, 3.0])),
            "tum",
        ),
        (&*s.file("poses.kitti", kitti_text()), "kitti"),
        // a .csv name says nothing: the header says EuRoC
        (&*s.file("data.csv", euroc_text(&[5, 7, 9, 11])), "euroc"),
        (&*s.file("poses.json", json_text()), "json"),
    ];
    let reference = cli!(s; "fit", "--params", "uniform", "poses.txt");
    assert_ok!(reference);
    let reference = csv_rows(&reference.stdout, MATRIX_HEADER);
    for (file, format) in files {
        let info = cli!(s; "info", file);
        assert_ok!(info);
        assert!(
            info.stdout.contains(&format!("format        {format}")),
            "{file}: {}",
            info.stdout
        );
        for forced in [None, Some(format)] {
            let run = match forced {
                Some(f) => cli!(s; "fit", "--params", "uniform", "--input-format", f, file),
                None => cli!(s; "fit", "--params", "uniform", file),
            };
            assert_ok!(run);
            let rows = csv_rows(&run.stdout, MATRIX_HEADER);
            let worst = rows
                .iter()
                .flatten()
                .zip(reference.iter().flatten())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "{file} ({format}): differs by {worst}");
        }
    }
}

#[test]
fn standard_input_is_read_with_a_dash() {
    let s = Scratch::new();
    let text = std::fs::read(s.join("poses.txt")).unwrap();
    let piped = cli!(s, stdin = &text; "fit", "-");
    assert_ok!(piped);
    assert_eq!(piped.stdout, cli!(s; "fit", "poses.txt").stdout);
    let bad = cli!(s, stdin = b"0 0 0 1\n0 0 x 1\n"; "fit", "-");
    motion_tests::assert_error!(bad, "<stdin>:2:5: expected a number, found `x`");
}

#[test]
fn tum_timestamps_give_time_parameters_by_default() {
    let s = Scratch::new();
    let tum = s.file("run.tum", tum_text(&[100.0, 100.5, 101.0, 104.0]));
    let run = cli!(s; "fit", "--format", "json", &tum);
    assert_ok!(run);
    let v = json(&run.stdout);
    assert_eq!(numbers(&v["params"]), vec![0.0, 0.125, 0.25, 1.0]);
    assert_eq!(numbers(&v["time_span"]), vec![100.0, 104.0]);
    // TUM output maps u back to time
    let out = cli!(s; "fit", "--format", "tum", "--resolution", "8", &tum);
    assert_ok!(out);
    let stamps: Vec<f64> = out
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        stamps,
        (0..=8).map(|z| 100.0 + 0.5 * z as f64).collect::<Vec<_>>()
    );
    // velocities per second: the same motion in u runs 4x slower in seconds
    let per_u =
        cli!(s; "fit", "--params", "time", "--velocities", "--resolution", "4", "poses.txt");
    assert!(per_u.code == Some(1), "seed files carry no time");
    let per_s = cli!(s; "fit", "--velocities", "--resolution", "4", &tum);
    let per_u = cli!(s; "fit", "--velocities", "--resolution", "4", "--input-format", "tum", &tum);
    assert_eq!(per_s.stdout, per_u.stdout, "same parameters");
    let rows = csv_rows(&per_s.stdout, &format!("{MATRIX_HEADER},vx,vy,vz,wx,wy,wz"));
    let uniform = cli!(s; "fit", "--params", "time", "--velocities", "--resolution", "4", "--format", "json", &tum);
    let v = json(&uniform.stdout);
    let vx = v["frames"][2]["velocity"]["linear"][0].as_f64().unwrap();
    assert!((rows[2][17] - vx).abs() < 1e-12);
}

#[test]
fn output_format_follows_the_extension() {
    let s = Scratch::new();
    for (name, check) in [
        (
            "out.json",
            (|t: &str| t.starts_with("{\"version\":1,\"mode\"")) as fn(&str) -> bool,
        ),
        ("out.csv", |t: &str| t.starts_with("u,m00")),
        ("out.tum", |t: &str| {
            t.starts_with("# timestamp tx ty tz qx qy qz qw")
        }),
        ("out.dat", |t: &str| t.starts_with("u,m00")),
    ] {
        let run = cli!(s; "fit", "-o", name, "poses.txt");
        assert_ok!(run);
        assert!(run.stdout.is_empty());
        assert!(check(&s.read(name)), "{name}");
    }
    // --format wins over the extension
    let run = cli!(s; "fit", "--format", "csv", "-o", "forced.json", "poses.txt");
    assert_ok!(run);
    assert!(s.read("forced.json").starts_with("u,m00"));
}

#[test]
fn tum_output_reads_back_as_poses() {
    let s = Scratch::new();
    let run = cli!(s; "fit", "--format", "tum", "-o", "motion.tum", "poses.txt");
    assert_ok!(run);
    let again = cli!(s; "info", "motion.tum");
    assert_ok!(again);
    assert!(
        again.stdout.contains("format        tum") && again.stdout.contains("poses         101"),
        "{}",
        again.stdout
    );
}

/// EuRoC stamps near 1.4e18 ns are beyond f64's exact integers: parameters come from
/// integer differences and EuRoC output writes integer nanoseconds, the ends unchanged.
#[test]
fn euroc_nanoseconds_stay_exact_in_and_out() {
    let s = Scratch::new();
    let t0: i64 = 1_403_636_579_758_555_392;
    // steps of 1, 3 and 4 ns: in f64 the absolute stamps would all be one number
    let times = [t0, t0 + 1, t0 + 4, t0 + 8];
    let file = s.file("gt.csv", euroc_text(&times));
    let info = cli!(s; "info", &file);
    assert_ok!(info);
    assert!(
        info.stdout.contains(
            "timestamps    1403636579758555392 to 1403636579758555400 ns (0.000000008 s)"
        ),
        "{}",
        info.stdout
    );
    let v = json(&cli!(s; "fit", "--format", "json", &file).stdout);
    assert_eq!(numbers(&v["params"]), vec![0.0, 0.125, 0.5, 1.0]);
    assert_eq!(v["time_span"][0].as_i64(), Some(t0));
    assert_eq!(v["time_unit"], "ns");
    let out = cli!(s; "fit", "--format", "euroc", "--resolution", "8", "-o", "out.csv", &file);
    assert_ok!(out);
    let text = s.read("out.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let stamps: Vec<i64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(stamps, (0..=8).map(|z| t0 + z).collect::<Vec<_>>());
    // the frames are the poses where the motion interpolates them, scalar first
    let poses = default_poses();
    let (q, t) = poses[3];
    let last: Vec<f64> = rows[8][1..].iter().map(|x| x.parse().unwrap()).collect();
    let expected = [t[0], t[1], t[2], q[3], q[0], q[1], q[2]];
    let sign = if last[3] * q[3] < 0.0 { -1.0 } else { 1.0 };
    for (i, (a, b)) in last.iter().zip(expected).enumerate() {
        let b = if i >= 3 { sign * b } else { b };
        assert!((a - b).abs() < 1e-9, "{a} {b}");
    }
    // the written file reads back as EuRoC with the same stamps
    let again = cli!(s; "info", "out.csv");
    assert!(
        again.stdout.contains("format        euroc"),
        "{}",
        again.stdout
    );
    assert!(again.stdout.contains("poses         9"), "{}", again.stdout);
}

/// TUM seconds become exact nanoseconds in EuRoC output: `100.5` is `100500000000`.
#[test]
fn tum_seconds_become_exact_euroc_nanoseconds() {
    let s = Scratch::new();
    let tum = s.file(
        "run.tum",
        tum_text(&[1311868229.5760, 1311868230.0, 1311868230.5, 1311868231.5760]),
    );
    let out = cli!(s; "fit", "--format", "euroc", "--resolution", "2", &tum);
    assert_ok!(out);
    let stamps: Vec<&str> = out
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        stamps,
        [
            "1311868229576000000",
            "1311868230576000000",
            "1311868231576000000"
        ]
    );
}

/// A repeated stamp (TUM fr2_desk has one) is two data terms at one parameter for an
/// approximation; interpolation names both lines.
#[test]
fn repeated_timestamps_are_fine_for_approximation() {
    let s = Scratch::new();
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in 0..400 {
        let a = 0.01 * k as f64;
        // pose 200 repeats the time of pose 199, as recorded
        let time = 1305031102.175304 + 0.01 * (k - usize::from(k >= 200)) as f64;
        text.push_str(&format!(
            "{time:.6} {} {} {} 0 0 {} {}\n",
            a.cos(),
            a.sin(),
            0.1 * a,
            (a / 2.0).sin(),
            (a / 2.0).cos()
        ));
    }
    let file = s.file("desk.txt", text);
    let fit = cli!(s; "fit", "--ctrl", "300", "--format", "json", &file);
    assert_ok!(fit);
    let v = json(&fit.stdout);
    let params = numbers(&v["params"]);
    assert_eq!(params[199], params[200]);
    // the curve passes between the two poses of one instant, close to every other
    let residual = |k: usize| {
        v["residuals"]["per_pose"][k]["translation"]
            .as_f64()
            .unwrap()
    };
    let gap = ((2.0 * 0.005f64.sin()).powi(2) + 0.001f64.powi(2)).sqrt();
    let split = residual(199) + residual(200);
    assert!(
        split >= gap * (1.0 - 1e-9) && split < gap * 1.05,
        "{split} vs {gap}"
    );
    let others = (0..400)
        .filter(|k| !(195..205).contains(k))
        .map(residual)
        .fold(0.0, f64::max);
    assert!(others < 1e-4, "{others}");
    let interpolation = cli!(s; "fit", &file);
    motion_tests::assert_error!(
        interpolation,
        "desk.txt:202: poses 199 and 200 have the same timestamp 1305031104.165304"
    );
    assert!(
        interpolation.stderr.contains("(lines 201 and 202)"),
        "{}",
        interpolation.stderr
    );
}
