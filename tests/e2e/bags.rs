//! ROS bags end to end: `info`, `fit`, `convert` on MCAP files built here, the seeds
//! of the MCAP fuzz corpus, and the `.db3` and ROS 1 bags of the `db3` and `ros1`
//! corpora (docs/math.md §15).

use std::collections::BTreeMap;
use std::io::Cursor;

use motion_core::Pose;
use motion_io::{McapOptions, Timestamps, read_mcap, write_mcap};
use motion_tests::{motion_cli, root};

use crate::Scratch;

/// EuRoC ground truth with stamps beyond 2^53 ns, odd nanoseconds.
const EUROC: &str = "#timestamp,px,py,pz,qw,qx,qy,qz
1403636579758555392,1,2,3,1,0,0,0
1403636579763555584,1.5,2,3,0.9238795325112867,0,0.3826834323650898,0
1403636579768555777,2,2.5,3,0.7071067811865476,0,0.7071067811865476,0
1403636579773555001,2.5,3,3.5,0.5,0,0.8660254037844386,0
";

fn stamps() -> Vec<i64> {
    EUROC
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

fn poses(count: usize) -> Vec<Pose> {
    (0..count)
        .map(|k| {
            let a = 0.2 * k as f64;
            Pose::try_from_xyzw([0.0, 0.0, a.sin(), a.cos()], [k as f64, 1.0, -2.0]).unwrap()
        })
        .collect()
}

/// One topic of PoseStamped, written by our writer.
fn single(topic: &str, poses: &[Pose], ns: &[i64]) -> Vec<u8> {
    let options = McapOptions {
        topic: topic.into(),
        ..McapOptions::default()
    };
    let mut out = Vec::new();
    write_mcap(
        poses,
        Some(&Timestamps::from_nanoseconds(ns.to_vec())),
        &options,
        &mut out,
    )
    .unwrap();
    out
}

/// A bag of two pose topics (`/odom/pose` 4, `/vrpn/pose` 3 messages) and a string
/// topic, the messages of our writer copied by the mcap crate's.
fn two_topics() -> Vec<u8> {
    let ns = stamps();
    let a = single("/vrpn/pose", &poses(3), &ns[..3]);
    let b = single("/odom/pose", &poses(4), &ns);
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).unwrap();
    let mut channels = BTreeMap::new();
    for bag in [&a, &b] {
        for m in mcap::MessageStream::new(bag).unwrap() {
            let m = m.unwrap();
            let schema = m.channel.schema.as_ref().unwrap();
            let channel = *channels.entry(m.channel.topic.clone()).or_insert_with(|| {
                let s = w
                    .add_schema(&schema.name, &schema.encoding, &schema.data)
                    .unwrap();
                w.add_channel(s, &m.channel.topic, "cdr", &BTreeMap::new())
                    .unwrap()
            });
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: m.sequence,
                log_time: m.log_time,
                publish_time: m.publish_time,
            };
            w.write_to_known_channel(&header, &m.data).unwrap();
        }
    }
    let s = w
        .add_schema("std_msgs/msg/String", "ros2msg", b"string data\n")
        .unwrap();
    let c = w
        .add_channel(s, "/chatter", "cdr", &BTreeMap::new())
        .unwrap();
    for k in 0..2 {
        let header = mcap::records::MessageHeader {
            channel_id: c,
            sequence: k,
            log_time: k as u64,
            publish_time: k as u64,
        };
        w.write_to_known_channel(&header, &[0, 1, 0, 0, 1, 0, 0, 0, 0])
            .unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

#[test]
fn info_lists_the_topics_then_describes_one() {
    let s = Scratch::new();
    s.file("run.mcap", two_topics());
    let run = motion_cli(s.path(), &["info", "run.mcap"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(
        lines,
        [
            "file          run.mcap",
            "format        mcap",
            "topics        3",
            "  /chatter    std_msgs/msg/String                   2 messages",
            "  /odom/pose  geometry_msgs/msg/PoseStamped         4 messages  poses",
            "  /vrpn/pose  geometry_msgs/msg/PoseStamped         3 messages  poses",
            "choose a topic of poses with --topic to describe its trajectory",
        ]
    );
    let run = motion_cli(
        s.path(),
        &["info", "--topic", "/vrpn/pose", "run.mcap"],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout
            .contains("\ntopic         /vrpn/pose\nposes         3\n"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout.contains(
            "timestamps    1403636579758555392 to 1403636579768555777 ns (0.010000385 s)"
        ),
        "{}",
        run.stdout
    );
}

#[test]
fn several_topics_of_poses_need_a_topic() {
    let s = Scratch::new();
    s.file("run.mcap", two_topics());
    let run = motion_cli(s.path(), &["fit", "-o", "out.csv", "run.mcap"], b"");
    assert_eq!(run.code, Some(1));
    assert_eq!(
        run.error_lines(),
        [
            "error: run.mcap: the bag has several topics of poses: choose one with --topic: \
          /odom/pose (geometry_msgs/msg/PoseStamped), /vrpn/pose (geometry_msgs/msg/PoseStamped)"
        ]
    );
    let run = motion_cli(
        s.path(),
        &["fit", "--topic", "/imu", "-o", "out.csv", "run.mcap"],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert!(
        run.error_lines()[0]
            .starts_with("error: run.mcap: the bag has no topic `/imu`: choose one of /odom/pose"),
        "{}",
        run.stderr
    );
    assert!(!s.join("out.csv").exists(), "nothing is written");
}

#[test]
fn a_fit_on_a_bag_samples_at_its_exact_stamps() {
    let s = Scratch::new();
    s.file("run.mcap", two_topics());
    let args = [
        "fit",
        "--topic",
        "/odom/pose",
        "--params",
        "time",
        "--degree",
        "2",
        "--format",
        "tum",
        "--resolution",
        "3",
        "run.mcap",
    ];
    let run = motion_cli(s.path(), &args, b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let rows: Vec<&str> = run.stdout.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows.len(), 4);
    // interpolation: the first and last frames are the poses, at their own stamps
    for (row, stamp, x) in [
        (rows[0], "1403636579.758555392", 0.0),
        (rows[3], "1403636579.773555001", 3.0),
    ] {
        let fields: Vec<&str> = row.split(' ').collect();
        assert_eq!(fields[0], stamp);
        let t: Vec<f64> = fields[1..4].iter().map(|v| v.parse().unwrap()).collect();
        assert!(
            (t[0] - x).abs() < 1e-12 && (t[1] - 1.0).abs() < 1e-12 && t[2] == -2.0,
            "{row}"
        );
    }
}

#[test]
fn convert_is_exact_both_ways() {
    let s = Scratch::new();
    s.file("gt.csv", EUROC);
    let run = motion_cli(s.path(), &["convert", "-o", "gt.mcap", "gt.csv"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let bag = read_mcap(&std::fs::read(s.join("gt.mcap")).unwrap(), Some("/motion")).unwrap();
    assert_eq!(bag.timestamps.unwrap().nanoseconds(), Some(&stamps()[..]));
    // through MCAP and back, EuRoC is what EuRoC to EuRoC writes
    let direct = motion_cli(s.path(), &["convert", "--format", "euroc", "gt.csv"], b"");
    let back = motion_cli(s.path(), &["convert", "--format", "euroc", "gt.mcap"], b"");
    assert_eq!(back.code, Some(0), "{}", back.stderr);
    assert_eq!(back.stdout, direct.stdout);
    assert!(
        back.stdout.contains("\n1403636579773555001,2.5,3.0,3.5,"),
        "{}",
        back.stdout
    );
    // to TUM: the nanoseconds as decimal seconds, digit for digit
    let tum = motion_cli(s.path(), &["convert", "-o", "gt.tum", "gt.mcap"], b"");
    assert_eq!(tum.code, Some(0), "{}", tum.stderr);
    let times: Vec<String> = s
        .read("gt.tum")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap().to_string())
        .collect();
    assert_eq!(
        times,
        [
            "1403636579.758555392",
            "1403636579.763555584",
            "1403636579.768555777",
            "1403636579.773555001"
        ]
    );
    // renamed topic and frame
    let run = motion_cli(
        s.path(),
        &[
            "convert",
            "--output-topic",
            "/gt",
            "--frame-id",
            "map",
            "-o",
            "gt2.mcap",
            "gt.tum",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let bytes = std::fs::read(s.join("gt2.mcap")).unwrap();
    let back = read_mcap(&bytes, Some("/gt")).unwrap();
    assert_eq!(back.timestamps.unwrap().nanoseconds(), Some(&stamps()[..]));
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        // CDR: the string's length with its NUL, then the string
        assert!(
            m.unwrap().data.windows(8).any(|w| w == b"\x04\0\0\0map\0"),
            "frame_id map"
        );
    }
}

#[test]
fn damaged_bags_are_errors_and_nothing_is_written() {
    let s = Scratch::new();
    let good = single("/motion", &poses(3), &stamps()[..3]);
    s.file("cut.mcap", &good[..good.len() / 2]);
    let run = motion_cli(s.path(), &["convert", "-o", "out.tum", "cut.mcap"], b"");
    assert_eq!(run.code, Some(1));
    assert_eq!(
        run.error_lines(),
        [format!(
            "error: cut.mcap: the MCAP file ends in the middle of a record at byte {}: it is truncated",
            good.len() / 2
        )]
    );
    let mut wrong = good.clone();
    wrong[1] = b'N';
    s.file("wrong.mcap", wrong);
    let run = motion_cli(
        s.path(),
        &["info", "--input-format", "mcap", "wrong.mcap"],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert_eq!(
        run.error_lines(),
        [
            "error: wrong.mcap: byte 0: not an MCAP file (it does not start with the MCAP magic `\\x89MCAP0\\r\\n`)"
        ]
    );
    let run = motion_cli(
        s.path(),
        &["fit", "--topic", "/motion", "-o", "out.tum", "poses.txt"],
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert_eq!(
        run.error_lines(),
        [
            "error: poses.txt: --topic /motion chooses a topic of a bag, but this is not a bag (MCAP, .db3 or ROS 1)"
        ]
    );
    assert!(!s.join("out.tum").exists(), "nothing is written");
}

/// The seeds of `fuzz/corpus/mcap/`: a valid bag, one cut short, one whose magic is
/// wrong, one whose chunk is damaged.
fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    let good = single("/motion", &poses(3), &stamps()[..3]);
    let mut magic = good.clone();
    magic[3] = b'X';
    // a byte inside the one (compressed) chunk: it no longer decompresses to its CRC
    let mut crc = good.clone();
    crc[good.len() / 3] ^= 0x10;
    vec![
        ("seed-cut.mcap", good[..good.len() * 2 / 3].to_vec()),
        ("seed-magic.mcap", magic),
        ("seed-crc.mcap", crc),
        ("seed-good.mcap", good),
    ]
}

/// The committed seeds read as the generated ones do (`MOTION_WRITE_MCAP_SEEDS=1`
/// writes them again).
#[test]
fn mcap_corpus_seeds_read_as_generated() {
    let dir = root().join("fuzz/corpus/mcap");
    for (name, bytes) in seeds() {
        let path = dir.join(name);
        if std::env::var_os("MOTION_WRITE_MCAP_SEEDS").is_some() {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, &bytes).unwrap();
        }
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (a, b) = (read_mcap(&committed, None), read_mcap(&bytes, None));
        match (&a, &b) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "{name}"),
            (Err(a), Err(b)) => assert_eq!(
                std::mem::discriminant(a),
                std::mem::discriminant(b),
                "{name}: {a} / {b}"
            ),
            _ => panic!("{name}: {a:?} / {b:?}"),
        }
        assert_eq!(b.is_ok(), name == "seed-good.mcap", "{name}: {b:?}");
    }
}

#[test]
fn a_ros2_bag_directory_reads_as_one_bag() {
    let s = Scratch::new();
    let ns = stamps();
    let all = poses(4);
    std::fs::create_dir(s.join("run")).unwrap();
    s.file("run/run_0.mcap", single("/motion", &all[..2], &ns[..2]));
    s.file("run/run_1.mcap", single("/motion", &all[2..], &ns[2..]));
    s.file(
        "run/metadata.yaml",
        "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n  \
         relative_file_paths:\n  - run_0.mcap\n  - run_1.mcap\n",
    );
    let run = motion_cli(s.path(), &["info", "run"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout
            .contains("  /motion  geometry_msgs/msg/PoseStamped         4 messages  poses\n"),
        "{}",
        run.stdout
    );
    let run = motion_cli(s.path(), &["convert", "--format", "euroc", "run"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let got: Vec<i64> = run
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(got, ns);
    std::fs::remove_file(s.join("run/run_1.mcap")).unwrap();
    let run = motion_cli(s.path(), &["convert", "-o", "out.tum", "run"], b"");
    assert_eq!(run.code, Some(1));
    assert!(
        run.error_lines()[0].starts_with("error: run: "),
        "{}",
        run.stderr
    );
    assert!(run.stderr.contains("run_1.mcap"), "{}", run.stderr);
    assert!(!s.join("out.tum").exists());
}

#[test]
fn fit_frames_as_mcap_are_the_euroc_frames() {
    let s = Scratch::new();
    s.file("gt.csv", EUROC);
    let fit = [
        "fit",
        "--params",
        "time",
        "--degree",
        "2",
        "--resolution",
        "7",
    ];
    let euroc = motion_cli(
        s.path(),
        &[&fit[..], &["--format", "euroc", "gt.csv"]].concat(),
        b"",
    );
    assert_eq!(euroc.code, Some(0), "{}", euroc.stderr);
    let run = motion_cli(
        s.path(),
        &[&fit[..], &["-o", "fit.mcap", "gt.csv"]].concat(),
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let back = motion_cli(s.path(), &["convert", "--format", "euroc", "fit.mcap"], b"");
    assert_eq!(back.code, Some(0), "{}", back.stderr);
    assert_eq!(back.stdout.lines().count(), 9);
    // stamps and translations exact; quaternions normalised when read, to the last bit
    for (a, b) in back.stdout.lines().zip(euroc.stdout.lines()).skip(1) {
        let (a, b): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
        assert_eq!(a[..4], b[..4]);
        for (x, y) in a[4..].iter().zip(&b[4..]) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() <= 2e-16, "{a:?} / {b:?}");
        }
    }
    let run = motion_cli(
        s.path(),
        &[&fit[..], &["--velocities", "-o", "v.mcap", "gt.csv"]].concat(),
        b"",
    );
    assert_eq!(run.code, Some(1));
    assert!(!s.join("v.mcap").exists());
}

/// A valid bag of the `db3` or `ros1` fuzz corpus (written by motion-io's tests, which
/// check that the committed seeds read as freshly written ones): stamps
/// 1700000000.123456789 s + k (1 s + 7 ns), beyond what f64 holds.
fn fixture(target: &str, name: &str) -> Vec<u8> {
    let path = root().join("fuzz/corpus").join(target).join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const FIXTURE_TUM_TIMES: [&str; 3] = [
    "1700000000.123456789",
    "1700000001.123456796",
    "1700000002.123456803",
];

fn tum_times(text: &str) -> Vec<&str> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap())
        .collect()
}

#[test]
fn ros1_bags_list_their_topics_and_convert_exactly() {
    let s = Scratch::new();
    s.file("run.bag", fixture("ros1", "seed-good.bag"));
    let run = motion_cli(s.path(), &["info", "run.bag"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(
        lines,
        [
            "file          run.bag",
            "format        rosbag1",
            "topics        2",
            "  /path  nav_msgs/Path                     2 messages  poses",
            "  /pose  geometry_msgs/PoseStamped         3 messages  poses",
            "choose a topic of poses with --topic to describe its trajectory",
        ]
    );
    let run = motion_cli(
        s.path(),
        &["convert", "--topic", "/pose", "-o", "gt.tum", "run.bag"],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(tum_times(&s.read("gt.tum")), FIXTURE_TUM_TIMES);
    // a path: the poses of its last message, each at its own stamp
    let run = motion_cli(
        s.path(),
        &[
            "convert", "--topic", "/path", "--format", "euroc", "run.bag",
        ],
        b"",
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let stamps: Vec<&str> = run
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(stamps, ["1700000000123456789", "1700000001123456796"]);
    // from standard input, bz2 and lz4 chunks
    for name in ["seed-bz2.bag", "seed-lz4.bag"] {
        let run = motion_cli(
            s.path(),
            &["convert", "--format", "tum", "-"],
            &fixture("ros1", name),
        );
        assert_eq!(run.code, Some(0), "{name}: {}", run.stderr);
        assert_eq!(tum_times(&run.stdout), FIXTURE_TUM_TIMES[..2], "{name}");
    }
}

#[test]
fn db3_bags_list_their_topics_and_convert_exactly() {
    let s = Scratch::new();
    s.file("run.db3", fixture("db3", "seed-good.db3"));
    let run = motion_cli(s.path(), &["info", "run.db3"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout.starts_with(
            "file          run.db3\nformat        rosbag2\ntopics        1\n  \
             /pose  geometry_msgs/msg/PoseStamped         3 messages  poses\n"
        ) && run
            .stdout
            .contains("\ntopic         /pose\nposes         3\n"),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout
            .contains("timestamps    1700000000123456789 to 1700000002123456803 ns"),
        "{}",
        run.stdout
    );
    let run = motion_cli(s.path(), &["convert", "-o", "gt.tum", "run.db3"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(tum_times(&s.read("gt.tum")), FIXTURE_TUM_TIMES);
    // and on to MCAP, the same nanoseconds
    let run = motion_cli(s.path(), &["convert", "-o", "gt.mcap", "run.db3"], b"");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let back = read_mcap(&std::fs::read(s.join("gt.mcap")).unwrap(), None).unwrap();
    let want = [
        1_700_000_000_123_456_789,
        1_700_000_001_123_456_796,
        1_700_000_002_123_456_803,
    ];
    assert_eq!(back.timestamps.unwrap().nanoseconds(), Some(&want[..]));
    // the bag is read, never written
    assert_eq!(
        std::fs::read(s.join("run.db3")).unwrap(),
        fixture("db3", "seed-good.db3")
    );
}

#[test]
fn damaged_db3_and_ros1_bags_are_errors_and_nothing_is_written() {
    let s = Scratch::new();
    let good = fixture("ros1", "seed-good.bag");
    let cases: Vec<(&str, Vec<u8>, &[&str], String)> = vec![
        (
            "cut.bag",
            fixture("ros1", "seed-cut.bag"),
            &[],
            format!(
                "error: cut.bag: the ROS 1 bag cannot be read: index record 3: it runs past \
                 the file's end at byte {}: the file is truncated",
                good.len() - 40
            ),
        ),
        (
            "short.db3",
            fixture("db3", "seed-short.db3"),
            &[],
            "error: short.db3: topic `/odom`: message 1 (log time 15 ns) is not a valid \
             nav_msgs/msg/Odometry: its 50 bytes end before the message does"
                .into(),
        ),
        (
            "run.bag",
            good.clone(),
            &["--topic", "/gt"],
            "error: run.bag: the bag has no topic `/gt`: choose one of /path (nav_msgs/Path), \
             /pose (geometry_msgs/PoseStamped)"
                .into(),
        ),
        (
            "poses.txt",
            b"0 0 0 0 0 0 0 1\n".to_vec(),
            &["--input-format", "rosbag1"],
            "error: poses.txt: byte 0: not a ROS 1 bag (it does not start with `#ROSBAG V2.0\\n`)"
                .into(),
        ),
        (
            "cut.db3",
            fixture("db3", "seed-cut.db3"),
            &[],
            "error: cut.db3: the .db3 bag cannot be read: database disk image is malformed".into(),
        ),
    ];
    for (name, bytes, extra, error) in cases {
        s.file(name, bytes);
        let mut args = vec!["convert", "-o", "out.tum"];
        args.extend_from_slice(extra);
        args.push(name);
        let run = motion_cli(s.path(), &args, b"");
        assert_eq!(run.code, Some(1), "{name}");
        assert_eq!(run.error_lines(), [error.as_str()], "{name}");
        assert!(!s.join("out.tum").exists(), "{name}: nothing is written");
    }
}

/// `--tf PARENT:CHILD`: chains of `/tf` and `/tf_static` through the binary.
mod tf {
    use std::collections::BTreeMap;
    use std::io::Cursor;

    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

    use super::{EUROC, stamps};
    use crate::Scratch;
    use motion_tests::motion_cli;

    /// `tf2_msgs/msg/TFMessage` as a schema written by hand, without comments.
    const TF_SCHEMA: &str = "geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
Transform transform
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Transform
Vector3 translation
Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
";

    /// Little-endian CDR, aligned from the end of the 4-byte encapsulation header.
    struct Cdr(Vec<u8>);

    impl Cdr {
        fn new() -> Self {
            Self(vec![0, 1, 0, 0])
        }
        fn align(&mut self, n: usize) {
            while !(self.0.len() - 4).is_multiple_of(n) {
                self.0.push(0);
            }
        }
        fn u32(&mut self, v: u32) {
            self.align(4);
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        fn f64(&mut self, v: f64) {
            self.align(8);
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        fn string(&mut self, s: &str) {
            self.u32(s.len() as u32 + 1);
            self.0.extend_from_slice(s.as_bytes());
            self.0.push(0);
        }
    }

    /// One link's transform at a stamp.
    struct Tf<'a> {
        parent: &'a str,
        child: &'a str,
        ns: i64,
        iso: Isometry3<f64>,
    }

    fn message(transforms: &[Tf]) -> Vec<u8> {
        let mut c = Cdr::new();
        c.u32(transforms.len() as u32);
        for t in transforms {
            c.u32(t.ns.div_euclid(1_000_000_000) as u32);
            c.u32(t.ns.rem_euclid(1_000_000_000) as u32);
            c.string(t.parent);
            c.string(t.child);
            let (p, q) = (t.iso.translation.vector, t.iso.rotation.coords);
            for v in [p.x, p.y, p.z, q.x, q.y, q.z, q.w] {
                c.f64(v);
            }
        }
        c.0
    }

    /// A bag of `/tf` and `/tf_static` messages (each a list of transforms).
    fn bag(topics: &[(&str, Vec<Vec<u8>>)]) -> Vec<u8> {
        let mut w = mcap::Writer::new(Cursor::new(Vec::new())).unwrap();
        let schema = w
            .add_schema("tf2_msgs/msg/TFMessage", "ros2msg", TF_SCHEMA.as_bytes())
            .unwrap();
        for (name, messages) in topics {
            let channel = w
                .add_channel(schema, name, "cdr", &BTreeMap::new())
                .unwrap();
            for (k, data) in messages.iter().enumerate() {
                let header = mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: k as u32,
                    log_time: 7 + k as u64,
                    publish_time: 0,
                };
                w.write_to_known_channel(&header, data).unwrap();
            }
        }
        w.finish().unwrap();
        w.into_inner().into_inner()
    }

    fn fixed() -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(10.0, -3.0, 0.5),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.1, -0.2, 0.9)),
        )
    }

    /// `odom -> base` at the EuRoC stamps: turning about z and y, moving.
    fn moving(k: usize) -> Isometry3<f64> {
        let a = 0.3 * k as f64;
        Isometry3::from_parts(
            Translation3::new(a, 2.0 * a, -a),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.2 * a, a)),
        )
    }

    /// `world -> odom` static; `odom -> base` at the EuRoC stamps, the first two in one
    /// message; `map -> other`, a frame of another tree.
    pub(super) fn robot() -> Vec<u8> {
        let ns = stamps();
        let tf = |k: usize| Tf {
            parent: "odom",
            child: "base",
            ns: ns[k],
            iso: moving(k),
        };
        let dynamic = vec![
            message(&[tf(0), tf(1)]),
            message(&[tf(2)]),
            message(&[
                tf(3),
                Tf {
                    parent: "map",
                    child: "other",
                    ns: ns[3],
                    iso: Isometry3::identity(),
                },
            ]),
        ];
        let fixed = vec![message(&[Tf {
            parent: "world",
            child: "odom",
            ns: 0,
            iso: fixed(),
        }])];
        bag(&[("/tf", dynamic), ("/tf_static", fixed)])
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

    #[test]
    fn convert_writes_the_composed_poses_at_the_exact_stamps() {
        let s = Scratch::new();
        s.file("bag.mcap", robot());
        let run = motion_cli(
            s.path(),
            &["convert", "--tf", "world:base", "-o", "x.tum", "bag.mcap"],
            b"",
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let rows = tum_rows(&s.read("x.tum"));
        let times: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
        // the EuRoC nanoseconds as decimal seconds
        let euroc: Vec<String> = EUROC
            .lines()
            .skip(1)
            .map(|l| {
                let ns = l.split(',').next().unwrap();
                format!("{}.{}", &ns[..10], &ns[10..])
            })
            .collect();
        assert_eq!(times, euroc);
        for (k, (_, v)) in rows.iter().enumerate() {
            let want = fixed() * moving(k);
            let t = want.translation.vector;
            let q = want.rotation.coords;
            let sign = if q.dot(&nalgebra::Vector4::new(v[3], v[4], v[5], v[6])) < 0.0 {
                -1.0
            } else {
                1.0
            };
            let expected = [
                t.x,
                t.y,
                t.z,
                sign * q.x,
                sign * q.y,
                sign * q.z,
                sign * q.w,
            ];
            for (a, b) in v.iter().zip(expected) {
                assert!((a - b).abs() < 1e-12, "pose {k}: {v:?} vs {expected:?}");
            }
        }
        // the other way round, and chained through the common parent `odom`
        let run = motion_cli(
            s.path(),
            &["convert", "--tf", "base:world", "bag.mcap"],
            b"",
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let back = tum_rows(&run.stdout);
        let inv = (fixed() * moving(2)).inverse().translation.vector;
        assert!((back[2].1[0] - inv.x).abs() < 1e-12, "{:?}", back[2]);
    }

    #[test]
    fn info_lists_the_links_and_describes_a_chain() {
        let s = Scratch::new();
        s.file("bag.mcap", robot());
        let run = motion_cli(s.path(), &["info", "bag.mcap"], b"");
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let lines: Vec<&str> = run.stdout.lines().collect();
        assert_eq!(
            lines[5..],
            [
                "tf links      3 (/tf and /tf_static)",
                "  map -> other   dynamic         1 transform",
                "  odom -> base   dynamic         4 transforms",
                "  world -> odom  static          1 transform",
                "no topic carries poses: describe a chain of the tf links with --tf PARENT:CHILD",
            ],
            "{}",
            run.stdout
        );
        let run = motion_cli(s.path(), &["info", "--tf", "world:base", "bag.mcap"], b"");
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        assert!(
            run.stdout
                .contains("\ntf chain      world -> base\nposes         4\n"),
            "{}",
            run.stdout
        );
    }

    #[test]
    fn eval_reads_each_side_of_one_bag_by_its_own_options() {
        let s = Scratch::new();
        s.file("bag.mcap", robot());
        // the chain against itself, and against its static link alone
        let run = motion_cli(
            s.path(),
            &[
                "eval",
                "--association",
                "nearest",
                "--gt-tf",
                "world:base",
                "--tf",
                "world:base",
                "--format",
                "json",
                "bag.mcap",
                "bag.mcap",
            ],
            b"",
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
        assert_eq!(v["stats"]["count"], 4, "{v}");
        assert!(v["stats"]["max"].as_f64().unwrap() < 1e-12, "{v}");
        let run = motion_cli(
            s.path(),
            &[
                "eval",
                "--gt-tf",
                "world:base",
                "--tf",
                "odom:base",
                "bag.mcap",
                "bag.mcap",
            ],
            b"",
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let run = motion_cli(
            s.path(),
            &[
                "eval",
                "--gt-topic",
                "/gt",
                "--gt-tf",
                "world:base",
                "bag.mcap",
                "bag.mcap",
            ],
            b"",
        );
        assert_eq!(run.code, Some(2), "{}", run.stderr);
        assert!(run.stderr.contains("cannot be used with"), "{}", run.stderr);
    }

    #[test]
    fn bad_chains_exit_1_and_write_nothing() {
        let s = Scratch::new();
        s.file("bag.mcap", robot());
        let cases: [(&str, &str); 3] = [
            (
                "world:nowhere",
                "error: bag.mcap: frame `nowhere` is in no transform of /tf or /tf_static; its \
                 frames: base, map, odom, other, world",
            ),
            (
                "world:other",
                "error: bag.mcap: no chain of transforms joins `world` and `other`: the root of \
                 `world`'s tree is `world`, that of `other`'s is `map`",
            ),
            (
                "base:map",
                "error: bag.mcap: no chain of transforms joins `base` and `map`: the root of \
                 `base`'s tree is `world`, that of `map`'s is `map`",
            ),
        ];
        for (chain, error) in cases {
            let run = motion_cli(
                s.path(),
                &["convert", "--tf", chain, "-o", "x.tum", "bag.mcap"],
                b"",
            );
            assert_eq!(run.code, Some(1), "{chain}: {}", run.stderr);
            assert_eq!(run.error_lines(), [error]);
            assert!(!s.join("x.tum").exists(), "nothing is written");
        }
        // a text file, a bag without /tf, a chain badly written, both options
        let run = motion_cli(
            s.path(),
            &["fit", "--tf", "a:b", "-o", "x.tum", "poses.txt"],
            b"",
        );
        assert_eq!(run.code, Some(1));
        assert_eq!(
            run.error_lines(),
            [
                "error: poses.txt: --tf a:b chains the transforms of a bag, but this is not an MCAP file"
            ]
        );
        s.file(
            "poses.mcap",
            super::single("/p", &super::poses(2), &stamps()[..2]),
        );
        let run = motion_cli(
            s.path(),
            &["convert", "--tf", "a:b", "-o", "x.tum", "poses.mcap"],
            b"",
        );
        assert_eq!(run.code, Some(1));
        assert_eq!(
            run.error_lines(),
            [
                "error: poses.mcap: the bag has no /tf or /tf_static topic to chain --tf a:b from; \
              its topics: /p (geometry_msgs/msg/PoseStamped)"
            ]
        );
        let run = motion_cli(s.path(), &["convert", "--tf", "a:b:c", "bag.mcap"], b"");
        assert_eq!(run.code, Some(2));
        assert!(
            run.stderr.contains("--tf `a:b:c`: it names 3 frames"),
            "{}",
            run.stderr
        );
        let run = motion_cli(
            s.path(),
            &["convert", "--tf", "a:b", "--topic", "/p", "bag.mcap"],
            b"",
        );
        assert_eq!(run.code, Some(2));
        assert!(!s.join("x.tum").exists(), "nothing is written");
    }

    /// The `/tf` and `/tf_static` of the `seed-tf` bags (motion-io's tf tests write
    /// them): `world -> odom` static, `odom -> base` at 5 stamps given out of order.
    fn seed_chain(k: usize) -> (i64, Isometry3<f64>) {
        let fixed = Isometry3::from_parts(
            Translation3::new(1.0, 2.0, 3.0),
            UnitQuaternion::from_scaled_axis(Vector3::x() * (0.5 * std::f64::consts::PI)),
        );
        let moving = Isometry3::from_parts(
            Translation3::new(k as f64, 0.25, -1.0),
            UnitQuaternion::from_scaled_axis(Vector3::z() * (0.2 * k as f64)),
        );
        let ns = 1_700_000_000_000_000_001 + 50_000_000 * k as i64 + 3 * k as i64;
        (ns, fixed * moving)
    }

    #[test]
    fn convert_chains_the_tf_of_ros1_and_db3_bags() {
        let s = Scratch::new();
        for (target, name) in [("ros1", "seed-tf.bag"), ("db3", "seed-tf.db3")] {
            s.file(name, super::fixture(target, name));
            let run = motion_cli(
                s.path(),
                &["convert", "--tf", "world:base", "-o", "x.tum", name],
                b"",
            );
            assert_eq!(run.code, Some(0), "{name}: {}", run.stderr);
            let rows = tum_rows(&s.read("x.tum"));
            assert_eq!(rows.len(), 5, "{name}");
            for (k, (time, v)) in rows.iter().enumerate() {
                let (ns, want) = seed_chain(k);
                // exact decimal seconds, as TUM writes them (no trailing zeros)
                let exact = format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000);
                let exact = exact.trim_end_matches('0');
                assert_eq!(time, exact, "{name}: pose {k}");
                let (t, q) = (want.translation.vector, want.rotation.coords);
                let sign = q
                    .dot(&nalgebra::Vector4::new(v[3], v[4], v[5], v[6]))
                    .signum();
                let expected = [
                    t.x,
                    t.y,
                    t.z,
                    sign * q.x,
                    sign * q.y,
                    sign * q.z,
                    sign * q.w,
                ];
                for (a, b) in v.iter().zip(expected) {
                    assert!(
                        (a - b).abs() < 1e-12,
                        "{name}: pose {k}: {v:?} vs {expected:?}"
                    );
                }
            }
            let run = motion_cli(s.path(), &["info", name], b"");
            assert_eq!(run.code, Some(0), "{name}: {}", run.stderr);
            assert!(
                run.stdout.contains(
                    "tf links      2 (/tf and /tf_static)\n  odom -> base   dynamic         5 transforms\n  \
                     world -> odom  static          1 transform\n"
                ),
                "{name}: {}",
                run.stdout
            );
        }
        // a topic and a chain both: refused, nothing written
        let run = motion_cli(
            s.path(),
            &[
                "convert",
                "--tf",
                "world:base",
                "--topic",
                "/tf",
                "-o",
                "y.tum",
                "seed-tf.bag",
            ],
            b"",
        );
        assert_eq!(run.code, Some(2), "{}", run.stderr);
        assert!(!s.join("y.tum").exists());
    }
}

/// `--at-topic` / `--at-tf`: the times of an `--at` bag, from the topic or chain chosen.
#[test]
fn at_bags_give_the_times_of_the_topic_or_chain_chosen() {
    let s = Scratch::new();
    s.file("run.mcap", two_topics());
    s.file("tf.mcap", tf::robot());
    s.file("euroc.csv", EUROC.as_bytes());
    let fit = |extra: &[&str]| {
        let mut args = vec!["fit", "--params", "time", "--format", "tum"];
        args.extend_from_slice(extra);
        motion_cli(s.path(), &args, b"")
    };
    let stamps_of = |out: &str| -> Vec<String> {
        out.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split(' ').next().unwrap().to_string())
            .collect()
    };
    let euroc: Vec<String> = stamps()
        .iter()
        .map(|ns| format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000))
        .collect();

    // /vrpn/pose holds the first three stamps, /odom/pose all four
    let run = fit(&["--at", "run.mcap", "--at-topic", "/vrpn/pose", "euroc.csv"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(stamps_of(&run.stdout), euroc[..3]);
    // the fit interpolates: its frame at the data's second stamp is that pose
    let second = run
        .stdout
        .lines()
        .filter(|l| !l.starts_with('#'))
        .nth(1)
        .unwrap();
    let x: f64 = second.split(' ').nth(1).unwrap().parse().unwrap();
    assert!((x - 1.5).abs() < 1e-9, "{second}");
    let run = fit(&["--at", "run.mcap", "--at-topic", "/odom/pose", "euroc.csv"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(stamps_of(&run.stdout), euroc);
    // the chain world -> odom -> base moves at the four stamps
    let run = fit(&["--at", "tf.mcap", "--at-tf", "world:base", "euroc.csv"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(stamps_of(&run.stdout), euroc);

    // none chosen: the bag's error, as before; a bad choice names the file
    let run = fit(&["--at", "run.mcap", "euroc.csv"]);
    assert_eq!(run.code, Some(1));
    assert!(
        run.stderr.contains("several topics of poses"),
        "{}",
        run.stderr
    );
    let run = fit(&["--at", "run.mcap", "--at-topic", "/chatter", "euroc.csv"]);
    assert_eq!(run.code, Some(1));
    assert!(
        run.stderr.starts_with("error: run.mcap: ") && run.stderr.contains("/chatter"),
        "{}",
        run.stderr
    );
    let run = fit(&["--at", "tf.mcap", "--at-tf", "world:nowhere", "euroc.csv"]);
    assert_eq!(run.code, Some(1));
    assert!(
        run.stderr.starts_with("error: tf.mcap: ") && run.stderr.contains("`nowhere`"),
        "{}",
        run.stderr
    );
    for bad in [
        &["--at-topic", "/vrpn/pose", "euroc.csv"][..],
        &["--at", "tf.mcap", "--at-tf", "a:b:c", "euroc.csv"],
        &[
            "--at",
            "run.mcap",
            "--at-tf",
            "a:b",
            "--at-topic",
            "/a",
            "euroc.csv",
        ],
    ] {
        assert_eq!(fit(bad).code, Some(2), "{bad:?}");
    }
}
