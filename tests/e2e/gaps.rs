//! The gap rule (docs/math.md §8): sampling at times refuses, or with `--clip` drops,
//! the times inside gaps of the data, on generated ground truth with a 12 s gap.

use motion_tests::motion_cli;

use crate::Scratch;

/// TUM ground truth at 10 Hz, 100 s to 110 s and 122 s to 130 s: one gap of 12 s
/// between poses 100 (line 102) and 101 (line 103).
fn ground_truth() -> String {
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    let times = (0..=100).chain(220..=300).map(|k| 100.0 + k as f64 / 10.0);
    for t in times {
        let a = 0.05 * (t - 100.0);
        text += &format!(
            "{t:.2} {:.9} {:.9} {:.9} 0 0 {:.9} {:.9}\n",
            a.cos(),
            a.sin(),
            0.1 * a,
            (a / 2.0).sin(),
            (a / 2.0).cos()
        );
    }
    text
}

/// The same as EuRoC: integer nanoseconds beyond 2^53, 200 Hz, a gap of 2.5 s.
fn euroc() -> String {
    let mut text = String::from(
        "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n",
    );
    for k in (0..=400_i64).chain(900..=1200) {
        let a = 0.001 * k as f64;
        text += &format!(
            "{},{:.9},{:.9},0,{:.9},0,0,{:.9}\n",
            1_403_636_579_758_555_392 + k * 5_000_000,
            a.cos(),
            a.sin(),
            (a / 2.0).cos(),
            (a / 2.0).sin()
        );
    }
    text
}

/// Times of an estimate: inside, the gap's two ends (data times), two in the gap,
/// inside again.
const ESTIMATE: &str = "105.05\n110.00\n110.05\n115\n122.00\n125.55\n";

fn warnings(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect()
}

fn first_column(text: &str) -> Vec<&str> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap_or(""))
        .collect()
}

#[test]
fn resampling_at_an_estimates_times_skips_the_gap_with_clip_and_refuses_it_without() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    s.file("est.txt", format!("{ESTIMATE}131\n"));
    let args = [
        "fit", "--ctrl", "40", "--at", "est.txt", "--clip", "--format", "tum", "-o", "out.tum",
        "gt.txt",
    ];
    let run = motion_cli(s.path(), &args, b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(
        warnings(&run.stderr),
        [
            "warning: --clip: dropped 1 of the 7 times of est.txt, outside the trajectory's times",
            "warning: --clip: dropped 2 of the 7 times of est.txt in 1 gap of the data longer than \
             10 median steps (1 s); the longest 12 s, between lines 102 and 103 of gt.txt",
        ]
    );
    // no row inside the gap; the gap's own ends are data times and stay
    assert_eq!(
        first_column(&s.read("out.tum")),
        ["105.05", "110.00", "122.00", "125.55"]
    );

    // without --clip: one error naming the first time in the gap, nothing written
    s.file("est.txt", ESTIMATE);
    let run = motion_cli(
        s.path(),
        &[
            "fit",
            "--ctrl",
            "40",
            "--at",
            "est.txt",
            "--format",
            "tum",
            "-o",
            "refused.tum",
            "gt.txt",
        ],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert_eq!(
        run.error_lines(),
        [
            "error: --at est.txt: time 110.05 is in a gap of the data: 12 s between its times 110.00 and \
          122.00 (poses 100 and 101; lines 102 and 103 of gt.txt), longer than 10 median steps (1 s) \
          (2 of 6 times are in gaps): the motion only bridges a gap; drop those times, clip them \
          (--clip), or allow longer gaps (--max-gap S, or --max-gap inf)"
        ]
    );
    assert!(!s.join("refused.tum").exists());
}

#[test]
fn max_gap_moves_the_limit_and_inf_turns_it_off() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    s.file("est.txt", ESTIMATE);
    let rows = |max_gap: &str| {
        let run = motion_cli(
            s.path(),
            &[
                "fit",
                "--ctrl",
                "40",
                "--at",
                "est.txt",
                "--max-gap",
                max_gap,
                "--format",
                "tum",
                "gt.txt",
            ],
            b"",
        );
        (run.code, first_column(&run.stdout).len(), run.stderr)
    };
    // the gap is 12 s exactly: a limit of 12 s admits it, 11.99 s does not
    assert_eq!(rows("12").0, Some(0));
    assert_eq!(rows("12").1, 6);
    assert_eq!(rows("inf").1, 6);
    let (code, _, stderr) = rows("11.99");
    assert_eq!(code, Some(1));
    assert!(
        stderr.contains("longer than --max-gap 11.99 s (2 of 6 times are in gaps)"),
        "{stderr}"
    );
    // a limit below the 0.1 s steps makes every step a gap: only data times are left
    s.file("est.txt", "100.00\n100.05\n100.10\n");
    let (code, _, stderr) = rows("0.05");
    assert_eq!(code, Some(1));
    assert!(stderr.contains("time 100.05 is in a gap of the data: 0.1 s between its times 100.00 and 100.10 (poses 0 and 1; lines 2 and 3 of gt.txt)"), "{stderr}");
}

#[test]
fn rates_refuse_or_clip_the_gap_too() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let run = motion_cli(
        s.path(),
        &[
            "fit", "--ctrl", "40", "--rate", "2", "--format", "tum", "gt.txt",
        ],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert!(
        run.stderr.starts_with("error: --rate: time 110.5 is in a gap of the data: 12 s between its times 110.00 and 122.00"),
        "{}",
        run.stderr
    );
    assert!(
        run.stderr.contains("(23 of 61 times are in gaps)"),
        "{}",
        run.stderr
    );
    let run = motion_cli(
        s.path(),
        &[
            "fit", "--ctrl", "40", "--rate", "2", "--clip", "--format", "tum", "gt.txt",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(
        warnings(&run.stderr),
        [
            "warning: --clip: dropped 23 of the 61 times at 2 Hz in 1 gap of the data longer than 10 \
          median steps (1 s); the longest 12 s, between lines 102 and 103 of gt.txt"
        ]
    );
    let times: Vec<f64> = first_column(&run.stdout)
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(times.len(), 38);
    assert!(times.iter().all(|&t| t <= 110.0 || t >= 122.0), "{times:?}");
}

#[test]
fn the_imu_keeps_to_the_data_in_nanoseconds() {
    let s = Scratch::new();
    s.file("gt.csv", euroc());
    // 5 ms steps: the limit is 50 ms, the gap 2.5 s
    let run = motion_cli(
        s.path(),
        &["imu", "--ctrl", "60", "--rate", "100", "gt.csv"],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert!(
        run.stderr.starts_with("error: --rate: time 1403636581768555392 is in a gap of the data: 2.5 s between its times 1403636581758555392 and 1403636584258555392 (poses 400 and 401; lines 402 and 403 of gt.csv), longer than 10 median steps (0.05 s)"),
        "{}",
        run.stderr
    );
    let run = motion_cli(
        s.path(),
        &[
            "imu", "--ctrl", "60", "--rate", "100", "--clip", "-o", "imu.csv", "gt.csv",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let stamps: Vec<i64> = s
        .read("imu.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let (gap_start, gap_end) = (1_403_636_581_758_555_392, 1_403_636_584_258_555_392);
    // 100 Hz over 6 s: 601 times, 249 strictly inside the gap
    assert_eq!(stamps.len(), 601 - 249);
    assert!(stamps.iter().all(|&t| t <= gap_start || t >= gap_end));
    assert!(stamps.contains(&gap_start) && stamps.contains(&gap_end));
}

#[test]
fn a_saved_motion_keeps_the_data_times_and_older_files_sample_with_a_note() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    s.file("est.txt", ESTIMATE);
    let run = motion_cli(
        s.path(),
        &["fit", "--ctrl", "40", "-o", "m.json", "gt.txt"],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let run = motion_cli(
        s.path(),
        &["sample", "--at", "est.txt", "--format", "tum", "m.json"],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert!(
        run.stderr.starts_with("error: --at est.txt: time 110.05 is in a gap of the data: 12 s between its times 110.0 and 122.0 (poses 100 and 101), longer than 10 median steps (1 s)"),
        "{}",
        run.stderr
    );
    // another limit than the fit's default works from the saved times
    let run = motion_cli(
        s.path(),
        &[
            "sample",
            "--at",
            "est.txt",
            "--max-gap",
            "12",
            "--format",
            "tum",
            "m.json",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(first_column(&run.stdout).len(), 6);
    let run = motion_cli(
        s.path(),
        &[
            "sample", "--at", "est.txt", "--clip", "--format", "tum", "m.json",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(
        first_column(&run.stdout),
        ["105.05", "110.00", "122.00", "125.55"]
    );
    assert_eq!(
        warnings(&run.stderr),
        [
            "warning: --clip: dropped 2 of the 6 times of est.txt in 1 gap of the data longer than 10 \
          median steps (1 s); the longest 12 s, between 110.0 and 122.0 s"
        ]
    );

    // a file written before data times were saved: sampled as before, with a note
    let mut old = crate::json(&s.read("m.json"));
    assert_eq!(old["data_times"].as_array().map(Vec::len), Some(182));
    old.as_object_mut().unwrap().remove("data_times");
    s.file("old.json", old.to_string());
    let run = motion_cli(
        s.path(),
        &["sample", "--at", "est.txt", "--format", "tum", "old.json"],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(first_column(&run.stdout).len(), 6);
    assert_eq!(
        run.stderr.lines().collect::<Vec<_>>(),
        [
            "note: old.json: the motion has no data times (written before they were saved): times in \
          gaps of its data are not checked; fit it again to check them"
        ]
    );
}

#[test]
fn info_shows_the_gaps() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    let run = motion_cli(s.path(), &["info", "gt.txt"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let line = run
        .stdout
        .lines()
        .find(|l| l.starts_with("gaps"))
        .unwrap_or_default();
    assert_eq!(
        line,
        "gaps          1 longer than 10 median steps (1 s): longest 12 s between lines 102 and 103 \
         (--at and --rate refuse times in them; see --max-gap)"
    );
    let run = motion_cli(s.path(), &["info", "poses.txt"], b"");
    assert!(!run.stdout.contains("gaps"), "no timestamps, no gap line");
    s.file(
        "even.txt",
        "# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n",
    );
    let run = motion_cli(s.path(), &["info", "even.txt"], b"");
    assert!(
        run.stdout
            .contains("gaps          none longer than 10 median steps (10 s)\n"),
        "{}",
        run.stdout
    );
}

#[test]
fn bad_limits_are_one_clear_error_and_write_nothing() {
    let s = Scratch::new();
    s.file("gt.txt", ground_truth());
    for (value, expected) in [
        (
            "0",
            "the largest gap 0 s is not a positive number of seconds",
        ),
        (
            "-1",
            "the largest gap -1 s is not a positive number of seconds",
        ),
        (
            "NaN",
            "the largest gap NaN s is not a positive number of seconds",
        ),
        (
            "lots",
            "`lots` is not a number: give the largest gap in seconds, e.g. 0.5, or inf",
        ),
    ] {
        let run = motion_cli(
            s.path(),
            &[
                "fit",
                "--rate",
                "2",
                "--max-gap",
                value,
                "-o",
                "out.csv",
                "gt.txt",
            ],
            b"",
        );
        assert_eq!(run.code, Some(2), "{value}: {}", run.stderr);
        let errors = run.error_lines();
        assert_eq!(errors.len(), 1, "{value}: {}", run.stderr);
        assert!(
            errors[0].contains("--max-gap") && errors[0].contains(expected),
            "{value}: {}",
            run.stderr
        );
        assert!(!s.join("out.csv").exists(), "{value}");
    }
    // input without timestamps
    let run = motion_cli(
        s.path(),
        &[
            "fit",
            "--rate",
            "2",
            "--max-gap",
            "1",
            "-o",
            "out.csv",
            "poses.txt",
        ],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert_eq!(
        run.error_lines(),
        [
            "error: --rate: poses.txt: time parameters need timestamps, and this input has none: use a TUM or EuRoC file or other parameters"
        ]
    );
    assert!(!s.join("out.csv").exists());
    // a limit with nothing to sample
    let run = motion_cli(s.path(), &["fit", "--max-gap", "1", "gt.txt"], b"");
    assert_eq!(run.code, Some(2), "{}", run.stderr);
}
