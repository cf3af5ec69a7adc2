//! Bags built here with the mcap crate's writer, read back against what was put in.

use std::collections::BTreeMap;
use std::io::Cursor;

use serde::Serialize;

use motion_core::{BagProblem, InputFormat, MotionError, Pose};

use super::msg::{self, Covariance, Header, MessageType, Stamp};
use super::schema::schema_text;
use super::{McapOptions, mcap_topics, read_mcap, write_mcap};
use crate::{Timestamps, parse_poses};

/// A topic to write: name, schema name, schema text, CDR messages.
struct TopicData {
    name: &'static str,
    schema_name: &'static str,
    schema: String,
    messages: Vec<Vec<u8>>,
}

fn bag(topics: &[TopicData], compression: Option<mcap::Compression>) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .compression(compression)
        .profile("ros2")
        .create(Cursor::new(Vec::new()))
        .unwrap();
    for (t, topic) in topics.iter().enumerate() {
        let schema = w
            .add_schema(topic.schema_name, "ros2msg", topic.schema.as_bytes())
            .unwrap();
        let channel = w
            .add_channel(schema, topic.name, "cdr", &BTreeMap::new())
            .unwrap();
        for (k, data) in topic.messages.iter().enumerate() {
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k as u32,
                // recording times that are not the stamps, to see that stamps are read
                log_time: 5 + (k * 10 + t) as u64,
                publish_time: 5,
            };
            w.write_to_known_channel(&header, data).unwrap();
        }
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// Stamps beyond 2^53 ns (f64 cannot hold them to the nanosecond), odd nanoseconds.
fn stamp(k: usize) -> Stamp {
    Stamp {
        sec: 1_700_000_000 + k as i32,
        nanosec: 123_456_789 + 7 * k as u32,
    }
}

fn ns(k: usize) -> i64 {
    stamp(k).nanoseconds().unwrap()
}

fn header(k: usize) -> Header {
    Header {
        stamp: stamp(k),
        frame_id: "map".into(),
    }
}

/// A unit quaternion and a translation per pose.
fn pose(k: usize) -> msg::Pose {
    let a = 0.3 + 0.1 * k as f64;
    msg::Pose {
        position: msg::Vector3 {
            x: k as f64,
            y: 0.5 * k as f64,
            z: -1.25,
        },
        orientation: msg::Quaternion {
            x: 0.0,
            y: 0.0,
            z: a.sin(),
            w: a.cos(),
        },
    }
}

fn expected(k: usize) -> Pose {
    let p = pose(k);
    let (t, q) = (p.position, p.orientation);
    Pose::try_from_xyzw([q.x, q.y, q.z, q.w], [t.x, t.y, t.z]).unwrap()
}

fn covariance() -> Covariance {
    Covariance(std::array::from_fn(|i| i as f64))
}

/// A serialisation, to build the same messages for ROS 2 and ROS 1.
trait Enc {
    fn enc<T: Serialize>(message: &T) -> Vec<u8>;
}

struct Ros2;
struct Ros1;

impl Enc for Ros2 {
    fn enc<T: Serialize>(message: &T) -> Vec<u8> {
        msg::encode(message).unwrap()
    }
}

impl Enc for Ros1 {
    fn enc<T: Serialize>(message: &T) -> Vec<u8> {
        msg::encode_ros1(message)
    }
}

/// ROS 1's header of pose `k`: the same stamp, a sequence number.
fn header1(k: usize) -> msg::Header1 {
    let s = stamp(k);
    msg::Header1 {
        seq: k as u32,
        stamp: msg::Time1 {
            secs: s.sec as u32,
            nsecs: s.nanosec,
        },
        frame_id: "map".into(),
    }
}

fn messages(kind: MessageType, count: usize) -> Vec<Vec<u8>> {
    messages_as::<Ros2, _>(kind, count, header)
}

fn ros1_messages(kind: MessageType, count: usize) -> Vec<Vec<u8>> {
    messages_as::<Ros1, _>(kind, count, header1)
}

fn messages_as<E: Enc, H: Serialize>(
    kind: MessageType,
    count: usize,
    header: fn(usize) -> H,
) -> Vec<Vec<u8>> {
    let enc = |k: usize| match kind {
        MessageType::PoseStamped => E::enc(&msg::PoseStamped {
            header: header(k),
            pose: pose(k),
        }),
        MessageType::PoseWithCovarianceStamped => E::enc(&msg::PoseWithCovarianceStamped {
            header: header(k),
            pose: msg::PoseWithCovariance {
                pose: pose(k),
                covariance: covariance(),
            },
        }),
        MessageType::TransformStamped => E::enc(&msg::TransformStamped {
            header: header(k),
            child_frame_id: "base_link".into(),
            transform: msg::Transform {
                translation: pose(k).position,
                rotation: pose(k).orientation,
            },
        }),
        MessageType::Odometry => E::enc(&msg::Odometry {
            header: header(k),
            child_frame_id: "base_link".into(),
            pose: msg::PoseWithCovariance {
                pose: pose(k),
                covariance: covariance(),
            },
            twist: msg::TwistWithCovariance {
                twist: msg::Twist {
                    linear: pose(k).position,
                    angular: pose(k).position,
                },
                covariance: covariance(),
            },
        }),
        // a path of every pose so far; the reader takes the last
        MessageType::Path => E::enc(&msg::Path {
            header: header(k),
            poses: (0..=k)
                .map(|j| msg::PoseStamped {
                    header: header(j),
                    pose: pose(j),
                })
                .collect(),
        }),
    };
    (0..count).map(enc).collect()
}

fn topic(name: &'static str, kind: MessageType, count: usize) -> TopicData {
    TopicData {
        name,
        schema_name: kind.name(),
        schema: schema_text(kind),
        messages: messages(kind, count),
    }
}

fn problem(e: MotionError) -> BagProblem {
    match e {
        MotionError::Bag(p) => p,
        e => panic!("not a bag error: {e}"),
    }
}

#[test]
fn every_type_reads_back_exactly_with_header_stamps() {
    for kind in MessageType::ALL {
        for compression in [None, Some(mcap::Compression::Zstd)] {
            let bytes = bag(&[topic("/poses", kind, 5)], compression);
            let read = read_mcap(&bytes, None).unwrap();
            assert_eq!(read.format, InputFormat::Mcap);
            assert_eq!(read.poses.len(), 5, "{kind:?}");
            for (k, p) in read.poses.iter().enumerate() {
                assert!(p.approx_eq(&expected(k), 1e-15), "{kind:?} pose {k}");
            }
            let times = read.timestamps.unwrap();
            let want: Vec<i64> = (0..5).map(ns).collect();
            assert_eq!(times.nanoseconds(), Some(&want[..]), "{kind:?}");
            assert_eq!(times.text(4), "1700000004123456817");
            assert!(want[0] > 1 << 53);
        }
    }
}

#[test]
fn detected_by_its_magic_and_read_from_a_stream() {
    let bytes = bag(&[topic("/odom", MessageType::Odometry, 3)], None);
    let read = parse_poses(&bytes, None).unwrap();
    assert_eq!(read.format, InputFormat::Mcap);
    assert_eq!(read.poses.len(), 3);
    let streamed = crate::read_poses(&bytes[..], None).unwrap();
    assert_eq!(streamed, read);
}

#[test]
fn topics_list_types_counts_and_poses() {
    let other = TopicData {
        name: "/chatter",
        schema_name: "std_msgs/msg/String",
        schema: "string data\n".into(),
        messages: vec![vec![0, 1, 0, 0, 1, 0, 0, 0, 0]; 2],
    };
    let bytes = bag(
        &[
            topic("/b", MessageType::PoseStamped, 4),
            other,
            topic("/a", MessageType::Path, 2),
        ],
        None,
    );
    let topics = mcap_topics(&bytes).unwrap();
    let summary: Vec<(&str, &str, u64, bool)> = topics
        .iter()
        .map(|t| {
            (
                &t.name[..],
                &t.message_type[..],
                t.messages,
                t.poses.is_some(),
            )
        })
        .collect();
    assert_eq!(
        summary,
        [
            ("/a", "nav_msgs/msg/Path", 2, true),
            ("/b", "geometry_msgs/msg/PoseStamped", 4, true),
            ("/chatter", "std_msgs/msg/String", 2, false),
        ]
    );
    let e = read_mcap(&bytes, None).unwrap_err().to_string();
    assert_eq!(
        e,
        "the bag has several topics of poses: choose one with --topic: \
         /a (nav_msgs/msg/Path), /b (geometry_msgs/msg/PoseStamped)"
    );
    assert_eq!(read_mcap(&bytes, Some("/b")).unwrap().poses.len(), 4);
    // the last path holds poses 0 and 1
    assert_eq!(read_mcap(&bytes, Some("/a")).unwrap().poses.len(), 2);
    let e = read_mcap(&bytes, Some("/c")).unwrap_err().to_string();
    assert_eq!(
        e,
        "the bag has no topic `/c`: choose one of /a (nav_msgs/msg/Path), /b (geometry_msgs/msg/PoseStamped)"
    );
    let e = read_mcap(&bytes, Some("/chatter")).unwrap_err().to_string();
    assert!(
        e.starts_with("topic `/chatter` is of type std_msgs/msg/String, which carries no poses"),
        "{e}"
    );
}

#[test]
fn a_bag_without_poses_lists_its_topics() {
    let other = TopicData {
        name: "/chatter",
        schema_name: "std_msgs/msg/String",
        schema: "string data\n".into(),
        messages: vec![vec![0, 1, 0, 0, 1, 0, 0, 0, 0]],
    };
    let e = read_mcap(&bag(&[other], None), None).unwrap_err();
    assert_eq!(
        problem(e),
        BagProblem::NoPoseTopic {
            topics: "/chatter (std_msgs/msg/String)".into()
        }
    );
}

#[test]
fn damaged_files_are_errors_not_panics() {
    let bytes = bag(&[topic("/poses", MessageType::PoseStamped, 20)], None);
    let mut wrong = bytes.clone();
    wrong[1] = b'X';
    assert_eq!(
        problem(read_mcap(&wrong, None).unwrap_err()),
        BagProblem::BadMagic
    );
    for cut in [9, 40, bytes.len() / 2, bytes.len() - 3] {
        let e = read_mcap(&bytes[..cut], None).unwrap_err();
        assert!(matches!(e, MotionError::Bag(_)), "cut at {cut}: {e}");
    }
    let e = read_mcap(&bytes[..bytes.len() / 2], None).unwrap_err();
    assert_eq!(
        problem(e),
        BagProblem::Truncated {
            length: bytes.len() as u64 / 2
        }
    );
    // a byte of the one chunk's messages changed: its CRC fails
    let at = bytes
        .windows(b"map".len())
        .position(|w| w == b"map")
        .unwrap();
    let mut bad = bytes.clone();
    bad[at] = b'M';
    let e = read_mcap(&bad, None).unwrap_err().to_string();
    assert!(e.contains("Chunk CRC failed"), "{e}");
}

#[test]
fn a_schema_that_differs_names_the_field() {
    let mut t = topic("/poses", MessageType::PoseStamped, 2);
    t.schema = t.schema.replacen("float64 z\n", "float32 z\n", 1);
    let e = read_mcap(&bag(&[t], None), None).unwrap_err().to_string();
    assert_eq!(
        e,
        "topic `/poses`: the schema of geometry_msgs/msg/PoseStamped differs from ROS 2's at field \
         `pose.position.z`: it is float32 in the file, expected float64"
    );
}

#[test]
fn a_short_message_names_its_topic_and_index() {
    let mut t = topic("/poses", MessageType::PoseWithCovarianceStamped, 3);
    let short = t.messages[1].len() - 8;
    t.messages[1].truncate(short);
    let e = read_mcap(&bag(&[t], None), None).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "topic `/poses`: message 1 (log time 15 ns) is not a valid geometry_msgs/msg/PoseWithCovarianceStamped:"
        ),
        "{e}"
    );
    assert!(e.contains("end before the message does"), "{e}");
}

#[test]
fn a_stamp_beyond_a_second_of_nanoseconds_is_an_error() {
    let data = msg::encode(&msg::PoseStamped {
        header: Header {
            stamp: Stamp {
                sec: 1,
                nanosec: 1_000_000_000,
            },
            frame_id: String::new(),
        },
        pose: pose(0),
    })
    .unwrap();
    let t = TopicData {
        messages: vec![data],
        ..topic("/p", MessageType::PoseStamped, 0)
    };
    let e = read_mcap(&bag(&[t], None), None).unwrap_err().to_string();
    assert!(
        e.contains("nanosec 1000000000, which must be below 1000000000"),
        "{e}"
    );
}

#[test]
fn written_mcap_reads_back_to_the_nanosecond() {
    let poses: Vec<Pose> = (0..4).map(expected).collect();
    let times = Timestamps::from_nanoseconds((0..4).map(ns).collect());
    let options = McapOptions {
        topic: "/vrpn/pose".into(),
        frame_id: "odom".into(),
    };
    let mut out = Vec::new();
    write_mcap(&poses, Some(&times), &options, &mut out).unwrap();
    let topics = mcap_topics(&out).unwrap();
    assert_eq!(topics[0].name, "/vrpn/pose");
    assert_eq!(topics[0].message_type, "geometry_msgs/msg/PoseStamped");
    let back = read_mcap(&out, None).unwrap();
    assert_eq!(back.timestamps, Some(times));
    for (a, b) in back.poses.iter().zip(&poses) {
        assert_eq!(a.rotation_xyzw(), b.rotation_xyzw());
        assert_eq!(a.translation(), b.translation());
    }
    // seconds convert exactly from their text
    let seconds =
        Timestamps::parse_texts(["1403636579.758555392"], crate::TimeUnit::Seconds).unwrap();
    let mut out = Vec::new();
    write_mcap(
        &poses[..1],
        Some(&seconds),
        &McapOptions::default(),
        &mut out,
    )
    .unwrap();
    let back = read_mcap(&out, Some("/motion")).unwrap();
    assert_eq!(
        back.timestamps.unwrap().nanoseconds(),
        Some(&[1_403_636_579_758_555_392][..])
    );
    // before 1970: no stamp holds it
    let early = Timestamps::from_nanoseconds(vec![-1]);
    let e = write_mcap(
        &poses[..1],
        Some(&early),
        &McapOptions::default(),
        &mut Vec::new(),
    );
    assert_eq!(
        problem(e.unwrap_err()),
        BagProblem::StampOutOfRange {
            index: 0,
            nanoseconds: -1
        }
    );
}

#[test]
fn a_bag_gives_its_stamps_as_times() {
    let bytes = bag(&[topic("/poses", MessageType::TransformStamped, 3)], None);
    let times = crate::read_times(&bytes[..], crate::TimeUnit::Nanoseconds).unwrap();
    assert_eq!(times.nanoseconds(), Some(&[ns(0), ns(1), ns(2)][..]));
    let s = crate::read_times(&bytes[..], crate::TimeUnit::Seconds).unwrap();
    assert_eq!(s.text(2), "1700000002.123456803");
}

#[test]
fn a_damaged_record_length_is_an_error_not_an_allocation() {
    let bytes = bag(&[topic("/poses", MessageType::PoseStamped, 3)], None);
    // the first message's CDR data, and its record's length field before it: opcode,
    // length (8), then channel (2), sequence (4), log and publish times (16)
    let data = messages(MessageType::PoseStamped, 1).remove(0);
    let at = bytes.windows(data.len()).position(|w| w == data).unwrap();
    let length = at - 30;
    assert_eq!(bytes[length - 1], 0x05, "a message record");
    let mut bad = bytes.clone();
    bad[length..length + 8].copy_from_slice(&(u64::MAX / 3).to_le_bytes());
    let e = read_mcap(&bad, None).unwrap_err();
    assert!(matches!(e, MotionError::Bag(_)), "{e}");
}

// ---- rosbag2 .db3 and ROS 1 bags ----

use super::testbags::{self, Compression, Written};
use super::{db3_topics, read_db3, read_ros1, ros1_topics};
use crate::{ReadOptions, path_bag, read_path};

fn written(name: &'static str, kind: MessageType, count: usize) -> Written {
    Written {
        name,
        message_type: kind.name().into(),
        definition: schema_text(kind),
        messages: messages(kind, count),
    }
}

fn written1(name: &'static str, kind: MessageType, count: usize) -> Written {
    Written {
        name,
        message_type: testbags::ros1_name(kind),
        definition: super::schema::ros1_schema_text(kind),
        messages: ros1_messages(kind, count),
    }
}

fn check_poses(t: &crate::Trajectory, count: usize, what: &str) {
    assert_eq!(t.poses.len(), count, "{what}");
    for (k, p) in t.poses.iter().enumerate() {
        assert!(p.approx_eq(&expected(k), 1e-15), "{what}: pose {k}");
    }
    let want: Vec<i64> = (0..count).map(ns).collect();
    let times = t.timestamps.as_ref().unwrap();
    assert_eq!(times.nanoseconds(), Some(&want[..]), "{what}");
}

fn ros1_file(dir: &std::path::Path, topics: &[Written], c: Compression) -> std::path::PathBuf {
    let path = dir.join("run.bag");
    std::fs::write(&path, testbags::ros1(topics, c)).unwrap();
    path
}

#[test]
fn db3_every_type_reads_back_exactly_with_or_without_definitions() {
    let dir = tempfile::tempdir().unwrap();
    for kind in MessageType::ALL {
        for definitions in [true, false] {
            let path = dir.path().join(format!("{kind:?}-{definitions}.db3"));
            let topics = [
                written("/pose", kind, 4),
                written("/other", MessageType::PoseStamped, 2),
            ];
            testbags::db3(&path, &topics, definitions);
            let t = read_db3(&path, Some("/pose")).unwrap();
            assert_eq!(t.format, InputFormat::Rosbag2);
            // a path's last message holds every pose
            check_poses(&t, 4, &format!("{kind:?} {definitions}"));
            // by path, detected by SQLite's magic
            let options = ReadOptions::new().topic(Some("/pose".into()));
            assert_eq!(read_path(&path, &options).unwrap(), t);
            let topics = db3_topics(&path).unwrap();
            let listed: Vec<(&str, u64)> = topics
                .iter()
                .map(|t| (t.name.as_str(), t.messages))
                .collect();
            assert_eq!(listed, [("/other", 2), ("/pose", 4)]);
            assert_eq!(topics[1].poses, Some(kind));
        }
    }
}

#[test]
fn ros1_every_type_and_compression_reads_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for kind in MessageType::ALL {
        for c in [Compression::None, Compression::Bz2, Compression::Lz4] {
            let topics = [written1("/pose", kind, 4)];
            let path = ros1_file(dir.path(), &topics, c);
            let t = read_ros1(&path, None).unwrap();
            assert_eq!(t.format, InputFormat::Rosbag1);
            check_poses(&t, 4, &format!("{kind:?} {c:?}"));
            // from bytes, detected by the ROS 1 magic
            let bytes = std::fs::read(&path).unwrap();
            assert_eq!(parse_poses(&bytes, None).unwrap(), t);
            let topics = ros1_topics(&path).unwrap();
            assert_eq!(topics[0].message_type, testbags::ros1_name(kind));
            assert_eq!((topics[0].messages, topics[0].poses), (4, Some(kind)));
        }
    }
}

#[test]
fn ros1_seconds_beyond_int32_are_exact() {
    // ROS 1's time is unsigned: 3e9 s is after 2038, still exact nanoseconds
    let mut m = msg::PoseStamped {
        header: header1(0),
        pose: pose(0),
    };
    m.header.stamp = msg::Time1 {
        secs: 3_000_000_000,
        nsecs: 999_999_999,
    };
    let topics = [Written {
        messages: vec![msg::encode_ros1(&m)],
        ..written1("/pose", MessageType::PoseStamped, 0)
    }];
    let dir = tempfile::tempdir().unwrap();
    let t = read_ros1(&ros1_file(dir.path(), &topics, Compression::None), None).unwrap();
    let times = t.timestamps.unwrap();
    assert_eq!(times.nanoseconds(), Some(&[3_000_000_000_999_999_999][..]));
}

#[test]
fn a_db3_bag_is_left_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.db3");
    testbags::db3(
        &path,
        &[written("/pose", MessageType::PoseStamped, 3)],
        true,
    );
    let before = std::fs::read(&path).unwrap();
    read_db3(&path, None).unwrap();
    path_bag(&path).unwrap().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["run.db3"], "no journal, WAL or shm file beside it");
}

#[test]
fn schemas_that_differ_name_the_field_in_db3_and_ros1() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.db3");
    let mut topic = written("/pose", MessageType::PoseStamped, 2);
    topic.definition = topic.definition.replacen("float64 y\n", "float32 y\n", 1);
    testbags::db3(&path, &[topic], true);
    match problem(read_db3(&path, None).unwrap_err()) {
        BagProblem::SchemaDiffers { field, .. } => assert_eq!(field, "pose.position.y"),
        p => panic!("{p}"),
    }
    let mut topic = written1("/pose", MessageType::Odometry, 2);
    topic.definition = topic.definition.replace("uint32 seq", "uint64 seq");
    let path = ros1_file(dir.path(), &[topic], Compression::Bz2);
    let e = problem(read_ros1(&path, None).unwrap_err());
    assert_eq!(
        e.to_string(),
        "topic `/pose`: the schema of nav_msgs/msg/Odometry differs from ROS 2's at field \
         `header.seq`: it is uint64 in the file, expected uint32"
    );
}

#[test]
fn short_messages_name_their_topic_and_index() {
    let dir = tempfile::tempdir().unwrap();
    let mut topic = written1("/odom", MessageType::Odometry, 3);
    topic.messages[1].truncate(40);
    let path = ros1_file(dir.path(), &[topic], Compression::Lz4);
    let e = read_ros1(&path, None).unwrap_err().to_string();
    assert_eq!(
        e,
        "topic `/odom`: message 1 (log time 15 ns) is not a valid nav_msgs/msg/Odometry: \
         its 40 bytes end before the message does"
    );
    let path = dir.path().join("short.db3");
    let mut topic = written("/pose", MessageType::PoseStamped, 3);
    topic.messages[2].truncate(30);
    testbags::db3(&path, &[topic], false);
    let e = read_db3(&path, None).unwrap_err().to_string();
    assert!(
        e.starts_with("topic `/pose`: message 2 (log time 25 ns)"),
        "{e}"
    );
}

#[test]
fn damaged_ros1_bags_say_where() {
    let dir = tempfile::tempdir().unwrap();
    let good = testbags::ros1(
        &[written1("/pose", MessageType::PoseStamped, 3)],
        Compression::Bz2,
    );
    let path = dir.path().join("bad.bag");
    let error = |bytes: &[u8]| {
        std::fs::write(&path, bytes).unwrap();
        read_ros1(&path, None).unwrap_err().to_string()
    };
    let index_pos = u64::from_le_bytes(good[39..47].try_into().unwrap()) as usize;
    assert_eq!(
        error(&good[..index_pos - 1]),
        format!(
            "the ROS 1 bag's header puts its index at byte {index_pos}, but the file ends at \
             byte {}: the recording was interrupted or the file cut short: `rosbag reindex` \
             repairs it",
            index_pos - 1
        )
    );
    let cut = good.len() - 10;
    assert_eq!(
        error(&good[..cut]),
        format!(
            "the ROS 1 bag cannot be read: index record 1: it runs past the file's end at \
             byte {cut}: the file is truncated"
        )
    );
    assert_eq!(
        error(&good[..10]),
        "the ROS 1 bag cannot be read: the bag header: the file ends at byte 10: it is truncated"
    );
    let mut magic = good.clone();
    magic[1] = b'X';
    assert_eq!(
        error(&magic),
        "byte 0: not a ROS 1 bag (it does not start with `#ROSBAG V2.0\\n`)"
    );
    // a chunk that claims 4 GiB decompressed: refused before rosbag allocates it
    let mut huge = good.clone();
    let size = 4109 + huge[4109..].windows(5).position(|w| w == b"size=").unwrap() + 5;
    huge[size..size + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    assert_eq!(
        error(&huge),
        "the ROS 1 bag cannot be read: the chunk at byte 4109: it claims 4294967295 bytes \
         decompressed; chunks are read up to 1073741824 bytes"
    );
    // a byte of the bz2 stream: it no longer decompresses
    let mut chunk = good.clone();
    chunk[4109 + 60] ^= 0x55;
    let e = error(&chunk);
    assert!(
        e.starts_with("the ROS 1 bag cannot be read: chunk 0 (at byte 4109): "),
        "{e}"
    );
}

#[test]
fn db3_files_that_are_not_bags_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("other.db3");
    let db = rusqlite::Connection::open(&path).unwrap();
    db.execute_batch("CREATE TABLE readings(t INTEGER); CREATE TABLE topics(id INTEGER);")
        .unwrap();
    drop(db);
    assert_eq!(
        read_db3(&path, None).unwrap_err().to_string(),
        "a SQLite file without the messages table: not a rosbag2 .db3 bag (its tables: readings, topics)"
    );
    let good = dir.path().join("good.db3");
    testbags::db3(
        &good,
        &[written("/pose", MessageType::PoseStamped, 3)],
        true,
    );
    let bytes = std::fs::read(&good).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = read_db3(&path, None).unwrap_err().to_string();
    assert!(e.starts_with("the .db3 bag cannot be read: "), "{e}");
    std::fs::write(&path, b"# time x y z\n").unwrap();
    assert_eq!(
        read_db3(&path, None).unwrap_err().to_string(),
        "byte 0: not a rosbag2 .db3 (SQLite) bag (it does not start with `SQLite format 3\\0`)"
    );
    // a topic that does not exist lists those that do
    assert_eq!(
        read_db3(&good, Some("/gt")).unwrap_err().to_string(),
        "the bag has no topic `/gt`: choose one of /pose (geometry_msgs/msg/PoseStamped)"
    );
}

#[test]
fn a_bag_directory_of_db3_files_reads_as_one_bag() {
    let dir = tempfile::tempdir().unwrap();
    let all = messages(MessageType::PoseStamped, 5);
    for (name, range) in [("run_0.db3", 0..3), ("run_1.db3", 3..5)] {
        let topic = Written {
            messages: all[range].to_vec(),
            ..written("/pose", MessageType::PoseStamped, 0)
        };
        testbags::db3(&dir.path().join(name), &[topic], true);
    }
    std::fs::write(
        dir.path().join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  \
         relative_file_paths:\n    - run_0.db3\n    - run_1.db3\n",
    )
    .unwrap();
    let t = read_path(dir.path(), &ReadOptions::new()).unwrap();
    assert_eq!(t.format, InputFormat::Rosbag2);
    check_poses(&t, 5, "directory");
    let (format, topics) = path_bag(dir.path()).unwrap().unwrap();
    assert_eq!((format, topics[0].messages), (InputFormat::Rosbag2, 5));
    // a file it lists that is not there is named
    std::fs::remove_file(dir.path().join("run_1.db3")).unwrap();
    let e = read_path(dir.path(), &ReadOptions::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("run_1.db3: No such file"), "{e}");
}

/// The seeds of `fuzz/corpus/db3/` and `fuzz/corpus/ros1/`: valid bags, ones cut
/// short, ones whose magic is wrong, whose chunk is damaged or whose message is short.
fn bag_seeds(dir: &std::path::Path) -> Vec<(&'static str, &'static str, Vec<u8>)> {
    let path = dir.join("seed.db3");
    testbags::db3(
        &path,
        &[written("/pose", MessageType::PoseStamped, 3)],
        true,
    );
    let db3 = std::fs::read(&path).unwrap();
    let mut short = written("/odom", MessageType::Odometry, 2);
    short.messages[1].truncate(50);
    let path = dir.join("short.db3");
    testbags::db3(&path, &[short], false);
    let db3_short = std::fs::read(&path).unwrap();
    let ros1 = testbags::ros1(
        &[
            written1("/pose", MessageType::PoseStamped, 3),
            written1("/path", MessageType::Path, 2),
        ],
        Compression::None,
    );
    let ros1_bz2 = testbags::ros1(
        &[written1("/pose", MessageType::Odometry, 2)],
        Compression::Bz2,
    );
    let ros1_lz4 = testbags::ros1(
        &[written1("/pose", MessageType::TransformStamped, 2)],
        Compression::Lz4,
    );
    let mut magic = ros1.clone();
    magic[2] = b'X';
    // a byte of the first chunk's bz2 stream: its block CRC fails
    let mut bz2_damaged = ros1_bz2.clone();
    bz2_damaged[4109 + 60] ^= 0x55;
    // `/tf` and `/tf_static` (`--tf world:base`), of ROS 1's and of rosbag2's types
    let (tf1, _, _) = super::tf_tests::written_tf(true, super::TF_MESSAGE);
    let ros1_tf = testbags::ros1(&tf1, Compression::None);
    let (tf2, _, _) = super::tf_tests::written_tf(false, super::TF_MESSAGE);
    let path = dir.join("tf.db3");
    testbags::db3(&path, &tf2, true);
    let db3_tf = std::fs::read(&path).unwrap();
    vec![
        ("db3", "seed-good.db3", db3.clone()),
        ("db3", "seed-tf.db3", db3_tf),
        ("db3", "seed-cut.db3", db3[..db3.len() * 2 / 3].to_vec()),
        ("db3", "seed-short.db3", db3_short),
        ("ros1", "seed-good.bag", ros1.clone()),
        ("ros1", "seed-bz2.bag", ros1_bz2),
        ("ros1", "seed-bz2-damaged.bag", bz2_damaged),
        ("ros1", "seed-lz4.bag", ros1_lz4),
        ("ros1", "seed-cut.bag", ros1[..ros1.len() - 40].to_vec()),
        ("ros1", "seed-magic.bag", magic),
        ("ros1", "seed-tf.bag", ros1_tf),
    ]
}

/// The committed seeds read as the generated ones do (`MOTION_WRITE_BAG_SEEDS=1`
/// writes them again); the valid ones are the e2e tests' fixtures.
#[test]
fn bag_corpus_seeds_read_as_generated() {
    let corpus = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus");
    let dir = tempfile::tempdir().unwrap();
    for (target, name, bytes) in bag_seeds(dir.path()) {
        let path = corpus.join(target).join(name);
        if std::env::var_os("MOTION_WRITE_BAG_SEEDS").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &bytes).unwrap();
        }
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let format = if target == "db3" {
            InputFormat::Rosbag2
        } else {
            InputFormat::Rosbag1
        };
        let (a, b) = (
            parse_poses(&committed, Some(format)),
            parse_poses(&bytes, Some(format)),
        );
        match (&a, &b) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "{name}"),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{name}"),
            _ => panic!("{name}: {a:?} / {b:?}"),
        }
        let valid = ["seed-good.db3", "seed-bz2.bag", "seed-lz4.bag"].contains(&name);
        // the good ROS 1 seed has two topics of poses: it needs a topic
        assert_eq!(b.is_ok(), valid, "{name}: {b:?}");
    }
}

/// A small deterministic fuzz of the `.db3` and ROS 1 readers for `cargo test` (the
/// cargo-fuzz targets go further): every seed cut at many lengths and with bytes
/// flipped must give a result, never a panic; a ROS 1 bag cut before its index is an
/// error.
#[test]
fn cut_and_flipped_bags_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    for (target, name, bytes) in bag_seeds(dir.path()) {
        let format = if target == "db3" {
            InputFormat::Rosbag2
        } else {
            InputFormat::Rosbag1
        };
        let index_pos = match format {
            InputFormat::Rosbag1 if is_ros1_seed(name) => {
                u64::from_le_bytes(bytes[39..47].try_into().unwrap()) as usize
            }
            _ => 0,
        };
        for cut in (0..bytes.len()).step_by(211) {
            let read = super::read_bytes(
                &bytes[..cut],
                format,
                &crate::ReadOptions::new().topic(Some("/pose".into())),
            );
            if cut < index_pos {
                assert!(read.is_err(), "{name} cut at {cut}");
            }
        }
        for at in (0..bytes.len()).step_by(97) {
            let mut flipped = bytes.clone();
            flipped[at] ^= 0xa5;
            let _ = super::read_bytes(&flipped, format, &crate::ReadOptions::new());
        }
    }
}

fn is_ros1_seed(name: &str) -> bool {
    name.ends_with(".bag") && name != "seed-magic.bag"
}

/// MCAP holds ROS 1 messages too (its `ros1` profile): `ros1` encoding, `ros1msg`
/// schemas, decoded and checked as a ROS 1 bag's.
#[test]
fn mcap_of_ros1_messages_reads_as_a_ros1_bag() {
    let mut w = mcap::WriteOptions::new()
        .profile("ros1")
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let kind = MessageType::Odometry;
    let definition = super::schema::ros1_schema_text(kind);
    let schema = w
        .add_schema(&testbags::ros1_name(kind), "ros1msg", definition.as_bytes())
        .unwrap();
    let channel = w
        .add_channel(schema, "/odom", "ros1", &BTreeMap::new())
        .unwrap();
    for (k, data) in ros1_messages(kind, 3).iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: k as u32,
            log_time: 5,
            publish_time: 5,
        };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
    let bytes = w.into_inner().into_inner();
    check_poses(&read_mcap(&bytes, None).unwrap(), 3, "ros1 in MCAP");
}
