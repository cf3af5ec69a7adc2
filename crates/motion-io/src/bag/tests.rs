//! Bags built here with the mcap crate's writer, read back against what was put in.

use std::collections::BTreeMap;
use std::io::Cursor;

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

fn messages(kind: MessageType, count: usize) -> Vec<Vec<u8>> {
    let enc = |k: usize| match kind {
        MessageType::PoseStamped => msg::encode(&msg::PoseStamped {
            header: header(k),
            pose: pose(k),
        }),
        MessageType::PoseWithCovarianceStamped => msg::encode(&msg::PoseWithCovarianceStamped {
            header: header(k),
            pose: msg::PoseWithCovariance {
                pose: pose(k),
                covariance: covariance(),
            },
        }),
        MessageType::TransformStamped => msg::encode(&msg::TransformStamped {
            header: header(k),
            child_frame_id: "base_link".into(),
            transform: msg::Transform {
                translation: pose(k).position,
                rotation: pose(k).orientation,
            },
        }),
        MessageType::Odometry => msg::encode(&msg::Odometry {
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
        MessageType::Path => msg::encode(&msg::Path {
            header: header(k),
            poses: (0..=k)
                .map(|j| msg::PoseStamped {
                    header: header(j),
                    pose: pose(j),
                })
                .collect(),
        }),
    };
    (0..count).map(|k| enc(k).unwrap()).collect()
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
