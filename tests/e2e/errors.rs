//! Every class of bad input: exit status 1, one `error:` line that names the file,
//! line and column or the option, no partial output, the old output untouched.

use motion_tests::{assert_error, motion_cli};

use crate::Scratch;

/// A bad input: the file to read (name and contents, or `None` for the default), the
/// arguments before the file, and the start of the error line after `error: `.
struct Case {
    what: &'static str,
    file: Option<(&'static str, &'static [u8])>,
    args: &'static [&'static str],
    expected: &'static str,
}

/// A saved cubic interpolation of the bundled poses (knots 0,0,0,0,1,1,1,1).
const SAVED: &[u8] = include_bytes!("../../fuzz/corpus/motion/valid-fit");

const CASES: &[Case] = &[
    Case { what: "empty file", file: Some(("e.txt", b"")), args: &["fit"], expected: "e.txt: the input holds no poses" },
    Case { what: "only comments", file: Some(("c.txt", b"# nothing\n\n")), args: &["fit"], expected: "c.txt: the input holds no poses" },
    Case { what: "one pose", file: Some(("one.txt", b"0 0 0 1\n1 2 3 0\n")), args: &["fit"], expected: "one.txt: 1 pose given, but at least 2 are needed" },
    Case { what: "odd number of seed rows", file: Some(("odd.txt", b"0 0 0 1\n0 0 0 1\n1 2 3 0\n")), args: &["fit"], expected: "odd.txt:3:1: the seed format needs N rotation rows then N translation rows, but the file has 3 rows" },
    Case { what: "row of the wrong width", file: Some(("w.txt", b"0 0 0 1\n0 0 1\n")), args: &["fit"], expected: "w.txt:2:6: found 3 values on this line, expected 4 like the lines before it (seed format)" },
    Case { what: "unknown width", file: Some(("u.txt", b"1 2 3 4 5 6\n")), args: &["fit"], expected: "u.txt:1:1: found 6 values on the first line, expected 4 (seed" },
    Case { what: "not a number", file: Some(("n.txt", b"0 0 0 1\n0 0 abc 1\n")), args: &["fit"], expected: "n.txt:2:5: expected a number, found `abc`" },
    Case { what: "NaN", file: Some(("nan.txt", b"0 0 0 1\n0 NaN 0 1\n")), args: &["fit"], expected: "nan.txt:2:3: `NaN` is not a finite number" },
    Case { what: "infinity", file: Some(("inf.txt", b"0 0 0 1\n0 0 0 1\n1 inf 0 0\n")), args: &["fit"], expected: "inf.txt:3:3: `inf` is not a finite number" },
    Case { what: "too large for f64", file: Some(("big.txt", b"0 0 0 1\n0 0 0 1\n1e999 0 0 0\n")), args: &["fit"], expected: "big.txt:3:1: `1e999` is too large for a 64-bit float" },
    Case { what: "zero quaternion", file: Some(("z.txt", b"0 0 0 1\n0 0 0 0\n1 0 0 0\n2 0 0 0\n")), args: &["fit"], expected: "z.txt:2:1: the rotation quaternion has norm 0e0, below 1e-9" },
    Case { what: "translation w not 0", file: Some(("t.txt", b"0 0 0 1\n0 0 0 1\n1 0 0 0\n2 0 0 1\n")), args: &["fit"], expected: "t.txt:4:7: the fourth value of a translation row (`x y z 0`) must be 0, found 1" },
    Case { what: "mixed formats", file: Some(("mix.txt", b"0 0 0 1\n0.1 1 2 3 0 0 0 1\n")), args: &["fit"], expected: "mix.txt:2:11: found 8 values on this line, expected 4 like the lines before it (seed format)" },
    Case { what: "KITTI rotation not orthonormal", file: Some(("k.txt", b"1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1.1 0\n")), args: &["fit"], expected: "k.txt:2:1: the 3x3 block is not a rotation" },
    Case { what: "TUM timestamps decreasing", file: Some(("s.tum", b"# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n0.5 2 0 0 0 0 0 1\n")), args: &["fit", "--params", "time", "--degree", "1", "--ctrl", "2"], expected: "s.tum:4: timestamps must not decrease for time parameters: pose 2 has 0.5 after 1" },
    Case { what: "TUM timestamps repeated, interpolation", file: Some(("r.tum", b"# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1.50 1 0 0 0 0 0 1\n1.5 2 0 0 0 0 0 1\n")), args: &["fit", "--params", "time"], expected: "r.tum:4: poses 1 and 2 have the same timestamp 1.5, so interpolation with time parameters is singular: drop one of them, use fewer control points (approximation accepts repeated times), or use other parameters (lines 3 and 4)" },
    Case { what: "EuRoC row with too few columns", file: Some(("few.csv", b"#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n1403636579758555392,0,0,0,1,0,0,0\n1403636579763555584,1,0,0,1,0,0\n")), args: &["fit"], expected: "few.csv:3:32: found 7 values on this line, expected at least 8 (euroc format: `timestamp,px,py,pz,qw,qx,qy,qz`, further columns ignored)" },
    Case { what: "EuRoC non-integer stamp", file: Some(("frac.csv", b"#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n1403636579758555392, 0, 0, 0, 1, 0, 0, 0\n1403636579.763555584, 1, 0, 0, 1, 0, 0, 0\n")), args: &["fit"], expected: "frac.csv:3:1: `1403636579.763555584` is not a time in nanoseconds: give a non-negative integer" },
    Case { what: "EuRoC negative stamp", file: Some(("neg.csv", b"#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n-5,0,0,0,1,0,0,0\n")), args: &["fit"], expected: "neg.csv:2:1: `-5` is not a time in nanoseconds" },
    Case { what: "EuRoC zero quaternion", file: Some(("zq.csv", b"#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n1403636579758555392,0,0,0,1,0,0,0\n1403636579763555584, 1, 0, 0, 0, 0, 0, 0\n")), args: &["fit"], expected: "zq.csv:3:31: the rotation quaternion has norm 0e0, below 1e-9" },
    Case { what: "velocities in EuRoC", file: None, args: &["fit", "--velocities", "--format", "euroc"], expected: "--velocities: EuRoC output has no velocity columns" },
    Case { what: "accelerations in EuRoC", file: None, args: &["fit", "--accelerations", "--format", "euroc"], expected: "--accelerations: EuRoC output has no acceleration columns" },
    Case { what: "time parameters without timestamps", file: None, args: &["fit", "--params", "time"], expected: "--params time: poses.txt: time parameters need timestamps" },
    Case { what: "duplicate consecutive poses, chord", file: Some(("d.txt", b"0 0 0 1\n0 0 0 1\n0 0 0 1\n0 0 0 0\n1 0 0 0\n1 0 0 0\n")), args: &["fit", "--degree", "1"], expected: "d.txt:3: poses 1 and 2 coincide, so chord parameters repeat" },
    Case { what: "all poses equal, chord", file: Some(("same.txt", b"0 0 0 1\n0 0 0 1\n1 0 0 0\n1 0 0 0\n")), args: &["fit"], expected: "same.txt: all poses coincide, so chord parameters are undefined" },
    Case { what: "degree 0", file: None, args: &["fit", "--degree", "0"], expected: "--degree: degree 0 is out of range: choose a degree from 1 to 3 (one less than the number of poses)" },
    Case { what: "degree >= poses", file: None, args: &["bspline", "--degree", "4"], expected: "--degree: degree 4 is out of range: choose a degree from 1 to 3" },
    Case { what: "ctrl above the pose count", file: None, args: &["fit", "--ctrl", "5"], expected: "--ctrl: 5 control points are out of range: with degree 3 and 4 poses choose 4 to 4" },
    Case { what: "ctrl at most the degree", file: None, args: &["fit", "--degree", "2", "--ctrl", "2"], expected: "--ctrl: 2 control points are out of range: with degree 2 and 4 poses choose 3 to 4" },
    Case { what: "knots of the wrong length", file: None, args: &["fit", "--knots", "0,0,1,1"], expected: "--knots: bad knot vector: 4 knots given, but 4 control points of degree 3 need 8" },
    Case { what: "decreasing knots", file: None, args: &["fit", "--degree", "1", "--knots", "0,0,0.5,0.2,1,1"], expected: "--knots: bad knot vector: knot 3 (0.2) is smaller than knot 2 (0.5)" },
    Case { what: "unclamped knots", file: None, args: &["fit", "--degree", "1", "--knots", "0,0.1,0.3,0.6,1,1"], expected: "--knots: bad knot vector: the vector is not clamped: it must start with 2 zeros" },
    Case { what: "knots of the wrong length, bspline", file: None, args: &["bspline", "--degree", "2", "--knots", "0,0,0,1,1,1"], expected: "--knots: bad knot vector: 6 knots given, but 4 control points of degree 2 need 7" },
    Case { what: "weights of the wrong count", file: None, args: &["bspline", "--weights", "1,2,3"], expected: "--weights: bad weights: 3 weights given for 4 control points" },
    Case { what: "zero weight", file: None, args: &["bspline", "--weights", "1,0,1,1"], expected: "--weights: bad weights: weight w1 is 0: weights must be positive finite numbers" },
    Case { what: "negative weight", file: None, args: &["bspline", "--weights", "1,1,-2,1"], expected: "--weights: bad weights: weight w2 is -2" },
    Case { what: "negative smoothing", file: None, args: &["fit", "--smooth", "-1"], expected: "--smooth: the smoothing weight -1 is not allowed: give a finite LAMBDA >= 0" },
    Case { what: "NaN smoothing", file: None, args: &["fit", "--smooth", "NaN"], expected: "--smooth: the smoothing weight NaN is not allowed" },
    Case { what: "smoothing at degree 1", file: None, args: &["fit", "--degree", "1", "--smooth", "auto"], expected: "--smooth: smoothing penalises the second derivative, which degree 1 does not have: use degree 2 or more" },
    Case { what: "tolerance with smoothing", file: None, args: &["fit", "--tolerance", "0.1", "--smooth", "auto"], expected: "--tolerance with --smooth: a tolerance and smoothing do not combine" },
    Case { what: "resolution 0", file: None, args: &["fit", "--resolution", "0"], expected: "--resolution: resolution 0 is out of range: choose at least 1" },
    Case { what: "radius 0", file: None, args: &["fit", "--radius", "0"], expected: "--radius: the hyperspherical radius must be a positive finite number, found 0" },
    Case { what: "negative radius", file: None, args: &["fit", "--method", "polar", "--radius", "-2"], expected: "--radius: the hyperspherical radius must be a positive finite number, found -2" },
    Case { what: "NaN radius", file: None, args: &["bspline", "--radius", "NaN"], expected: "--radius: the hyperspherical radius must be a positive finite number, found NaN" },
    Case {
        what: "Schoenberg-Whitney violation",
        file: Some(("sw.txt", b"0 0 0 1\n0 0 0 1\n0 0 0 1\n0 0 0 1\n0 0 0 1\n0 0 0 1\n0 0 0 0\n0.01 0 0 0\n0.02 0 0 0\n0.03 0 0 0\n0.04 0 0 0\n100 0 0 0\n")),
        args: &["fit", "--degree", "2", "--ctrl", "5", "--knots", "uniform"],
        expected: "sw.txt: control point 3 has no data parameter inside its knot span (0.3333333333333333, 1)",
    },
    Case { what: "binary file", file: Some(("b.bin", b"0 0\x00\x01\x02 1\n")), args: &["fit"], expected: "b.bin: the input is not text (byte 3 is 0x00)" },
    Case { what: "invalid UTF-8", file: Some(("l1.txt", b"0 0 0 1\n\xe9t\xe9 0 0 1\n")), args: &["fit"], expected: "l1.txt: the input is not text (byte 8 is 0xe9)" },
    Case { what: "bad JSON", file: Some(("p.json", b"{\"poses\": [{\"rotation\": [0,0,0,1], \"translation\": [0,0]}]}")), args: &["fit"], expected: "p.json:1:" },
    Case { what: "a directory", file: None, args: &["fit", "sub"], expected: "cannot read sub: it is a directory" },
    Case { what: "a missing file", file: None, args: &["fit", "missing.txt"], expected: "cannot read missing.txt: No such file or directory" },
    Case { what: "velocities in TUM", file: None, args: &["fit", "--velocities", "--format", "tum"], expected: "--velocities: TUM output has no velocity columns" },
    Case { what: "duration 0", file: None, args: &["fit", "--format", "glb", "--duration", "0"], expected: "--duration: the duration 0 s is not a positive number of seconds" },
    Case { what: "negative duration", file: None, args: &["bspline", "--format", "gltf", "--duration", "-1"], expected: "--duration: the duration -1 s is not a positive number of seconds" },
    Case { what: "NaN duration", file: None, args: &["fit", "--duration", "NaN"], expected: "--duration: the duration NaN s is not a positive number of seconds" },
    Case { what: "velocities in glTF", file: None, args: &["fit", "--velocities", "--format", "glb"], expected: "--velocities: glTF output animates poses only" },
    Case { what: "average knots for bspline", file: None, args: &["bspline", "--knots", "average"], expected: "--knots: average knots need data parameters" },
    Case { what: "motion file not JSON", file: Some(("m.json", b"0 0 0 1\n0 0 0 0\n")), args: &["sample"], expected: "m.json:1:1: invalid type: integer `0`, expected a JSON object; a saved motion is" },
    Case { what: "motion file truncated", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/truncated"))), args: &["sample"], expected: "m.json:1:1065: EOF while parsing a list" },
    Case { what: "a pose file as a motion", file: None, args: &["sample"], expected: "poses.txt:1:1: expected value; a saved motion is" },
    Case { what: "motion of the wrong version", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/wrong-version"))), args: &["sample"], expected: "m.json: version: version 2 is not one this program reads: it reads version 1" },
    Case { what: "motion without a version", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/no-version"))), args: &["refine", "--insert", "0.5"], expected: "m.json: version: missing" },
    Case { what: "knots and control points disagree", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/knots-disagree"))), args: &["sample"], expected: "m.json: knots: 7 knots given, but 4 control points of degree 3 need 8" },
    Case { what: "non-positive weight in a motion", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/negative-weight"))), args: &["sample"], expected: "m.json: weights[1]: weight w1 is -1: weights must be positive finite numbers" },
    Case { what: "motion without weights", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/missing-weights"))), args: &["sample"], expected: "m.json: weights: missing: a saved motion needs one weight per control point" },
    Case { what: "control point of 7 numbers", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/seven-coordinates"))), args: &["sample"], expected: "m.json: control_points[0]: invalid length 7, expected a control point" },
    Case { what: "number beyond f64 in a motion", file: Some(("m.json", include_bytes!("../../fuzz/corpus/motion/huge-number"))), args: &["sample"], expected: "m.json: radius: a number out of range of 64-bit floats" },
    Case { what: "insert outside (0, 1)", file: Some(("m.json", SAVED)), args: &["refine", "--insert", "0.5,1.5"], expected: "--insert: cannot insert knot 1.5: knots are inserted strictly inside (0, 1)" },
    Case { what: "insert at an end", file: Some(("m.json", SAVED)), args: &["refine", "--insert", "0"], expected: "--insert: cannot insert knot 0: knots are inserted strictly inside (0, 1)" },
    Case { what: "insert beyond multiplicity p", file: Some(("m.json", SAVED)), args: &["refine", "--insert", "0.5,0.5,0.5,0.5"], expected: "--insert: cannot insert knot 0.5: it would appear 4 times, at most 3 allowed (the degree)" },
    Case { what: "velocities in TUM, sample", file: Some(("m.json", SAVED)), args: &["sample", "--velocities", "--format", "tum"], expected: "--velocities: TUM output has no velocity columns" },
];

#[test]
fn every_bad_input_is_one_clear_error_and_touches_nothing() {
    let s = Scratch::new();
    std::fs::create_dir(s.join("sub")).unwrap();
    s.file("out.csv", "precious\n");
    for case in CASES {
        let mut args: Vec<String> = case.args.iter().map(|a| a.to_string()).collect();
        args.extend(["-o".into(), "out.csv".into()]);
        let takes_file = !args.iter().any(|a| a == "missing.txt" || a == "sub");
        match case.file {
            Some((name, contents)) => args.push(s.file(name, contents)),
            None if takes_file => args.push("poses.txt".into()),
            None => {}
        }
        let before = s.listing();
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = motion_cli(s.path(), &refs, b"");
        eprintln!("{}: {:?}", case.what, run.error_lines());
        assert_error!(run, case.expected);
        assert_eq!(
            s.read("out.csv"),
            "precious\n",
            "{}: the old output stays",
            case.what
        );
        assert_eq!(s.listing(), before, "{}: no file left behind", case.what);
    }
}

/// A timestamped trajectory (TUM, 10 s to 12 s) for the sampling errors.
const TIMED: &str = "# t x y z qx qy qz qw\n10 0 0 0 0 0 0 1\n10.5 1 0 0 0 0 0 1\n11 2 0.5 0 0 0 0 1\n11.5 3 1 0 0 0 0 1\n12 4 1 0.5 0 0 0 1\n";

#[test]
fn bad_times_and_imu_options_are_one_clear_error() {
    let s = Scratch::new();
    s.file("out.csv", "precious\n");
    s.file("t.tum", TIMED);
    // (what, the --at file's contents, arguments before the input, input, expected)
    type TimedCase<'a> = (&'a str, Option<&'a str>, &'a [&'a str], &'a str, &'a str);
    let cases: &[TimedCase] = &[
        (
            "--at not a number",
            Some("10.5\nabc\n"),
            &["fit", "--at", "at.txt"],
            "t.tum",
            "at.txt:2:1: expected a number, found `abc`",
        ),
        (
            "--at NaN",
            Some("10.5\n NaN\n"),
            &["fit", "--at", "at.txt"],
            "t.tum",
            "at.txt:2:2: `NaN` is not a finite number",
        ),
        (
            "--at two per line",
            Some("10.5\n10.6 11\n"),
            &["fit", "--at", "at.txt"],
            "t.tum",
            "at.txt:2:6: found 2 values on this line: a times file holds one time per line",
        ),
        (
            "--at no times",
            Some("# nothing\n\n"),
            &["fit", "--at", "at.txt"],
            "t.tum",
            "at.txt: the input holds no",
        ),
        (
            "--at outside",
            Some("10.5\n12.5\n11\n9\n"),
            &["fit", "--at", "at.txt"],
            "t.tum",
            "--at at.txt: time 12.5 is outside the trajectory's times [10.0, 12.0] (2 of 4 times are): sampling does not extrapolate",
        ),
        (
            "--at all outside, clipped",
            Some("13\n"),
            &["fit", "--at", "at.txt", "--clip"],
            "t.tum",
            "--at at.txt: time 13 is outside",
        ),
        (
            "--at in a gap",
            Some("10.5\n10.75\n11.25\n"),
            &["fit", "--at", "at.txt", "--max-gap", "0.4"],
            "t.tum",
            "--at at.txt: time 10.75 is in a gap of the data: 0.5 s between its times 10.5 and 11 (poses 1 and 2; lines 3 and 4 of t.tum), longer than --max-gap 0.4 s (2 of 3 times are in gaps)",
        ),
        (
            "--rate in a gap",
            None,
            &["fit", "--rate", "4", "--max-gap", "0.4"],
            "t.tum",
            "--rate: time 10.25 is in a gap of the data: 0.5 s between its times 10 and 10.5 (poses 0 and 1; lines 2 and 3 of t.tum), longer than --max-gap 0.4 s (4 of 9 times are in gaps)",
        ),
        (
            "--at missing",
            None,
            &["fit", "--at", "nowhere.txt"],
            "t.tum",
            "--at nowhere.txt: cannot read it",
        ),
        (
            "--at without timestamps",
            Some("10.5\n"),
            &["fit", "--at", "at.txt"],
            "poses.txt",
            "--at: poses.txt: time parameters need timestamps",
        ),
        (
            "--at without time parameters",
            Some("10.5\n"),
            &["fit", "--params", "chord", "--at", "at.txt"],
            "t.tum",
            "--at: t.tum: --at needs time parameters",
        ),
        (
            "--rate 0",
            None,
            &["fit", "--rate", "0"],
            "t.tum",
            "--rate: rate 0 Hz: give a positive finite number of samples per second",
        ),
        (
            "--rate negative",
            None,
            &["fit", "--rate", "-5"],
            "t.tum",
            "--rate: rate -5 Hz",
        ),
        (
            "--rate NaN",
            None,
            &["fit", "--rate", "NaN"],
            "t.tum",
            "--rate: rate NaN Hz",
        ),
        (
            "--rate on a control-point motion",
            None,
            &["bspline", "--rate", "10"],
            "t.tum",
            "--rate: t.tum: --rate needs time parameters",
        ),
        (
            "accelerations in TUM",
            None,
            &["fit", "--accelerations", "--format", "tum"],
            "t.tum",
            "--accelerations: TUM output has no acceleration columns",
        ),
        (
            "imu without timestamps",
            None,
            &["imu"],
            "poses.txt",
            "--params time: poses.txt: time parameters need timestamps",
        ),
        (
            "imu with chord parameters",
            None,
            &["imu", "--params", "chord"],
            "t.tum",
            "--params chord: the IMU needs time parameters",
        ),
        (
            "imu rate 0",
            None,
            &["imu", "--rate", "0"],
            "t.tum",
            "--rate: rate 0 Hz",
        ),
        (
            "imu noise at repeated times",
            Some("10.5\n10.5\n"),
            &["imu", "--at", "at.txt", "--noise", "1e-3,1e-2,1e-4,1e-3"],
            "t.tum",
            "t.tum: IMU sample 1: it is not later than the sample before it",
        ),
    ];
    for (what, at, args, input, expected) in cases {
        if let Some(text) = at {
            s.file("at.txt", text);
        }
        let mut args: Vec<&str> = args.to_vec();
        args.extend(["-o", "out.csv", input]);
        let before = s.listing();
        let run = motion_cli(s.path(), &args, b"");
        eprintln!("{what}: {:?}", run.error_lines());
        assert_error!(run, expected);
        assert_eq!(
            s.read("out.csv"),
            "precious\n",
            "{what}: the old output stays"
        );
        assert_eq!(s.listing(), before, "{what}: no file left behind");
    }
}

#[test]
fn usage_errors_exit_with_status_2() {
    let s = Scratch::new();
    for args in [
        &["fit", "--frobnicate", "poses.txt"][..],
        &["fit", "--method", "spline", "poses.txt"],
        &["fit", "--degree", "three", "poses.txt"],
        &["fit", "--ctrl", "4", "--tolerance", "1", "poses.txt"],
        &["bspline", "--free-ends", "poses.txt"],
        &["fit"],
        &["completions", "tcsh"],
        &["sample"],
        &["refine", "poses.txt"],
        &["refine", "--insert", "x", "poses.txt"],
        &["refine", "--insert", "", "poses.txt"],
        &["imu", "--gravity", "0,0", "poses.txt"],
        &["imu", "--gravity", "0,0,nan", "poses.txt"],
        &["imu", "--noise", "1,2,3", "poses.txt"],
        &["imu", "--noise", "1e-3,1e-2,inf,1e-3", "poses.txt"],
        &["imu", "--noise", "1e-3,-1e-2,1e-4,1e-3", "poses.txt"],
        &["imu", "--seed", "3", "poses.txt"],
        &["fit", "--clip", "poses.txt"],
        &["fit", "--rate", "2", "--max-gap", "0", "t.tum"],
        &["fit", "--rate", "2", "--max-gap", "-1", "t.tum"],
        &["fit", "--rate", "2", "--max-gap", "NaN", "t.tum"],
        &["fit", "--max-gap", "1", "t.tum"],
        &["fit", "--at", "a.txt", "--rate", "5", "poses.txt"],
    ] {
        let run = motion_cli(s.path(), args, b"");
        assert_eq!(run.code, Some(2), "{args:?}: {}", run.stderr);
        assert!(run.stderr.starts_with("error:"), "{args:?}: {}", run.stderr);
        assert!(run.stdout.is_empty());
    }
}

#[test]
fn warnings_do_not_change_the_exit_status() {
    let s = Scratch::new();
    let file = s.file("unnormalised.txt", "0 0 0 2\n0 0 1 1\n0 0 0 0\n1 0 0 0\n");
    let run = motion_cli(s.path(), &["fit", "--degree", "1", &file], b"");
    assert_eq!(run.code, Some(0));
    assert!(run.stderr.starts_with("warning: unnormalised.txt: 2 quaternions were not of unit norm and normalised; furthest from 1: 2 (line 1)"), "{}", run.stderr);
}

#[test]
fn a_smoothing_weight_that_is_not_a_number_is_a_usage_error() {
    let s = Scratch::new();
    let run = motion_cli(s.path(), &["fit", "--smooth", "lots", "poses.txt"], b"");
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("`lots` is not a number: give a smoothing weight LAMBDA >= 0 (0 is the plain fit) or `auto`"),
        "{}",
        run.stderr
    );
    assert!(run.stdout.is_empty());
}
