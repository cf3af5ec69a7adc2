//! Sampling at given times, accelerations and the synthetic IMU, on generated TUM and
//! EuRoC files of a screw motion whose derivatives are known in closed form.

use motion_tests::{csv_rows, motion_cli};

use crate::Scratch;

/// Rotation `W tau` about z, translation `(R cos W tau, R sin W tau, V tau)`.
const W: f64 = 0.8;
const R: f64 = 1.5;
const V: f64 = 0.3;
const T0: f64 = 1311868229.0;

/// The screw at `tau` seconds after `T0`: `[tx, ty, tz, qx, qy, qz, qw]`.
fn screw(tau: f64) -> [f64; 7] {
    let a = W * tau;
    [
        R * a.cos(),
        R * a.sin(),
        V * tau,
        0.0,
        0.0,
        (a / 2.0).sin(),
        (a / 2.0).cos(),
    ]
}

/// 4 s of the screw at 100 Hz, TUM, times written with four decimals.
fn tum() -> String {
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for k in 0..=400 {
        let tau = k as f64 * 0.01;
        let p = screw(tau);
        text += &format!("{:.4}", T0 + tau);
        for x in p {
            text += &format!(" {x:.12}");
        }
        text.push('\n');
    }
    text
}

/// The same screw as EuRoC ground truth, 200 Hz, integer nanoseconds.
fn euroc() -> String {
    let mut text = String::from(
        "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n",
    );
    for k in 0..=800_i64 {
        let tau = k as f64 * 0.005;
        let p = screw(tau);
        text += &format!(
            "{},{:.12},{:.12},{:.12},{:.12},{:.12},{:.12},{:.12}\n",
            1_403_636_579_758_555_392 + k * 5_000_000,
            p[0],
            p[1],
            p[2],
            p[6],
            p[3],
            p[4],
            p[5]
        );
    }
    text
}

fn tum_rows(text: &str) -> Vec<(String, Vec<f64>)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let mut fields = l.split(' ');
            let t = fields.next().unwrap().to_string();
            (t, fields.map(|v| v.parse().unwrap()).collect())
        })
        .collect()
}

/// Quaternions as rotations: `q` and `-q` are the same.
fn same_pose(a: &[f64], b: &[f64], tol: f64) -> bool {
    let t = (0..3).all(|i| (a[i] - b[i]).abs() < tol);
    let dot: f64 = (3..7).map(|i| a[i] * b[i]).sum();
    t && (dot.abs() - 1.0).abs() < tol
}

#[test]
fn ground_truth_resampled_at_an_estimates_times_in_one_command() {
    let s = Scratch::new();
    s.file("groundtruth.txt", tum());
    // out of order, a repeat, one before and one after the trajectory
    let times = [
        "1311868230.2500",
        "1311868229.0370",
        "1311868229.0370",
        "1311868228.5",
        "1311868232.9995",
        "1311868233.5",
        "1311868229.0000",
    ];
    let mut estimate = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for t in times {
        estimate += &format!("{t} 0 0 0 0 0 0 1\n");
    }
    s.file("estimate.txt", estimate);
    let run = motion_cli(
        s.path(),
        &[
            "fit",
            "--ctrl",
            "200",
            "--at",
            "estimate.txt",
            "--clip",
            "--format",
            "tum",
            "-o",
            "gt_at_est.tum",
            "groundtruth.txt",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let warnings: Vec<&str> = run
        .stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(
        warnings,
        [
            "warning: --clip: dropped 2 of the 7 times of estimate.txt, outside the trajectory's times"
        ]
    );
    let rows = tum_rows(&s.read("gt_at_est.tum"));
    let kept = [
        "1311868230.2500",
        "1311868229.0370",
        "1311868229.0370",
        "1311868232.9995",
        "1311868229.0000",
    ];
    // the times come back as written, in the file's order
    assert_eq!(
        rows.iter().map(|(t, _)| t.as_str()).collect::<Vec<_>>(),
        kept
    );
    for (t, pose) in &rows {
        let tau: f64 = t.parse::<f64>().unwrap() - T0;
        assert!(
            same_pose(pose, &screw(tau), 1e-6),
            "{t}: {pose:?} vs {:?}",
            screw(tau)
        );
    }
}

#[test]
fn interpolation_sampled_at_the_poses_own_times_returns_the_poses() {
    let s = Scratch::new();
    s.file("gt.tum", tum());
    let run = motion_cli(
        s.path(),
        &["fit", "--at", "gt.tum", "--format", "tum", "gt.tum"],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let (ours, input) = (tum_rows(&run.stdout), tum_rows(&tum()));
    assert_eq!(ours.len(), input.len());
    for ((t, pose), (t_in, pose_in)) in ours.iter().zip(&input) {
        assert_eq!(t, t_in);
        assert!(same_pose(pose, pose_in, 1e-10), "{t}");
    }
}

#[test]
fn euroc_rates_are_exact_nanoseconds_and_poses_follow_the_screw() {
    let s = Scratch::new();
    s.file("gt.csv", euroc());
    let run = motion_cli(
        s.path(),
        &[
            "fit", "--ctrl", "100", "--rate", "30", "--format", "euroc", "gt.csv",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let rows: Vec<Vec<&str>> = run
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // 4 s at 30 Hz: k = 0..=120
    assert_eq!(rows.len(), 121);
    for (k, row) in rows.iter().enumerate() {
        let ns: i64 = row[0].parse().unwrap();
        let offset = ns - 1_403_636_579_758_555_392;
        assert_eq!(offset, (k as f64 * 1e9 / 30.0).round() as i64);
        let v: Vec<f64> = row[1..].iter().map(|x| x.parse().unwrap()).collect();
        let p = screw(offset as f64 * 1e-9);
        let ours = [v[0], v[1], v[2], v[4], v[5], v[6], v[3]];
        assert!(same_pose(&ours, &p, 1e-6), "{k}");
    }
}

#[test]
fn accelerations_per_second_in_world_and_body_axes() {
    let s = Scratch::new();
    s.file("gt.tum", tum());
    let header = "t,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33,vx,vy,vz,wx,wy,wz,ax,ay,az,alphax,alphay,alphaz";
    for axes in ["world", "body"] {
        let run = motion_cli(
            s.path(),
            &[
                "fit",
                "--ctrl",
                "100",
                "--degree",
                "5",
                "--rate",
                "7",
                "--velocities",
                "--accelerations",
                "--frame",
                axes,
                "gt.tum",
            ],
            b"",
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        for row in csv_rows(&run.stdout, header) {
            let tau = row[0] - T0;
            if !(0.1..=3.9).contains(&tau) {
                continue; // the fit's ends are less accurate in second derivatives
            }
            let a = W * tau;
            let (v, acc) = (&row[17..23], &row[23..29]);
            let (lin_v, lin_a) = match axes {
                "world" => (
                    [-R * W * a.sin(), R * W * a.cos(), V],
                    [-R * W * W * a.cos(), -R * W * W * a.sin(), 0.0],
                ),
                _ => ([0.0, R * W, V], [-R * W * W, 0.0, 0.0]),
            };
            for i in 0..3 {
                assert!(
                    (v[i] - lin_v[i]).abs() < 1e-5,
                    "{axes} t={tau} v{i}: {}",
                    v[i]
                );
                assert!(
                    (acc[i] - lin_a[i]).abs() < 1e-3,
                    "{axes} t={tau} a{i}: {}",
                    acc[i]
                );
                assert!(acc[3 + i].abs() < 1e-3, "{axes} t={tau} alpha{i}");
            }
            assert!((v[5] - W).abs() < 1e-5, "{axes} t={tau} wz: {}", v[5]);
        }
    }
    // degree 2: a note that accelerations jump
    let run = motion_cli(
        s.path(),
        &[
            "fit",
            "--degree",
            "2",
            "--ctrl",
            "50",
            "--accelerations",
            "gt.tum",
        ],
        b"",
    );
    assert!(
        run.stderr
            .contains("note: degree 2: accelerations jump at the knots"),
        "{}",
        run.stderr
    );
}

#[test]
fn imu_on_euroc_ground_truth() {
    let s = Scratch::new();
    s.file("gt.csv", euroc());
    let run = motion_cli(
        s.path(),
        &[
            "imu", "--ctrl", "100", "--degree", "5", "-o", "imu0.csv", "gt.csv",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let text = s.read("imu0.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 801); // 4 s at the default 200 Hz
    for (k, r) in rows.iter().enumerate() {
        let ns: i64 = r[0].parse().unwrap();
        assert_eq!(ns - 1_403_636_579_758_555_392, k as i64 * 5_000_000);
        let r: Vec<f64> = r.iter().map(|x| x.parse().unwrap()).collect();
        let expected = [0.0, 0.0, W, -R * W * W, 0.0, 9.81];
        for i in 0..6 {
            assert!(
                (r[1 + i] - expected[i]).abs() < 2e-3,
                "sample {k}, column {i}: {}",
                r[1 + i]
            );
        }
    }
    // noise: one seed, one output
    let noisy = |seed: &str| {
        let run = motion_cli(
            s.path(),
            &[
                "imu",
                "--ctrl",
                "100",
                "--rate",
                "100",
                "--noise",
                "1.7e-4,2e-3,1.9e-5,3e-3",
                "--seed",
                seed,
                "gt.csv",
            ],
            b"",
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        run.stdout
    };
    let (a, b, c) = (noisy("5"), noisy("5"), noisy("6"));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.lines().count(), 402);
}
