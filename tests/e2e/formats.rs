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
