//! `--tf` chains of bags built here with the mcap crate's writer, against the
//! transforms composed by hand.

use std::collections::BTreeMap;
use std::io::Cursor;

use motion_core::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use motion_core::{BagProblem, InputFormat, MotionError, Pose, TfProblem};

use super::msg::{self, Header, Stamp, TF_MESSAGE, TfMessage, TransformStamped};
use super::schema::{ros1_tf_message, schema_text, tf_message};
use super::testbags::{self, Compression, Written};
use super::{MessageType, TfChain, TfLink, mcap_tf_links, path_tf_links, read_mcap_with};
use crate::ReadOptions;

/// 1.7e18 ns: beyond 2^53, so that f64 seconds would not hold the stamps.
const T0: i64 = 1_700_000_000_000_000_001;

fn transform(parent: &str, child: &str, ns: i64, iso: Isometry3<f64>) -> TransformStamped {
    let (t, q) = (iso.translation.vector, iso.rotation.coords);
    TransformStamped {
        header: Header {
            stamp: Stamp::from_nanoseconds(ns).unwrap(),
            frame_id: parent.into(),
        },
        child_frame_id: child.into(),
        transform: msg::Transform {
            translation: msg::Vector3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            rotation: msg::Quaternion {
                x: q.x,
                y: q.y,
                z: q.z,
                w: q.w,
            },
        },
    }
}

/// An MCAP file of `tf2_msgs/msg/TFMessage` topics (and any other topics' raw
/// messages), log times unrelated to the stamps.
fn bag(topics: &[(&str, Vec<TfMessage>)], others: &[(&str, MessageType, Vec<Vec<u8>>)]) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let mut sequence = 0;
    let mut write = |w: &mut mcap::Writer<Cursor<Vec<u8>>>, channel: u16, data: &[u8]| {
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence,
            log_time: 1000 + sequence as u64,
            publish_time: 0,
        };
        sequence += 1;
        w.write_to_known_channel(&header, data).unwrap();
    };
    for (name, messages) in topics {
        let schema = w
            .add_schema(TF_MESSAGE, "ros2msg", tf_message().as_bytes())
            .unwrap();
        let channel = w
            .add_channel(schema, name, "cdr", &BTreeMap::new())
            .unwrap();
        for m in messages {
            write(&mut w, channel, &msg::encode(m).unwrap());
        }
    }
    for (name, kind, messages) in others {
        let schema = w
            .add_schema(kind.name(), "ros2msg", schema_text(*kind).as_bytes())
            .unwrap();
        let channel = w
            .add_channel(schema, name, "cdr", &BTreeMap::new())
            .unwrap();
        for m in messages {
            write(&mut w, channel, m);
        }
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

fn one(t: TransformStamped) -> TfMessage {
    TfMessage {
        transforms: vec![t],
    }
}

fn iso(t: [f64; 3], axis: Vector3<f64>, angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(t)),
        UnitQuaternion::from_scaled_axis(axis * angle),
    )
}

fn pose(i: Isometry3<f64>) -> Pose {
    Pose::new(i.rotation, i.translation.vector)
}

fn read(bytes: &[u8], chain: &str) -> Result<crate::Trajectory, MotionError> {
    read_mcap_with(bytes, &ReadOptions::new().tf(Some(chain.parse().unwrap())))
}

fn tf_problem(e: MotionError) -> TfProblem {
    match e {
        MotionError::Bag(BagProblem::Tf(p)) => *p,
        e => panic!("not a tf error: {e}"),
    }
}

fn close(a: &Pose, b: &Pose, eps: f64) -> bool {
    a.angle_to(b) <= eps && (a.translation() - b.translation()).amax() <= eps
}

/// `world -> odom` static, `odom -> base` dynamic at 5 stamps given out of order.
/// Transforms at their stamps.
pub(super) type Samples = Vec<(i64, Isometry3<f64>)>;

fn static_and_dynamic() -> (Vec<u8>, Isometry3<f64>, Samples) {
    let fixed = iso([1.0, 2.0, 3.0], Vector3::x(), 0.5 * std::f64::consts::PI);
    let moving: Samples = (0..5)
        .map(|k| {
            let ns = T0 + 50_000_000 * k as i64 + 3 * k as i64;
            (
                ns,
                iso([k as f64, 0.25, -1.0], Vector3::z(), 0.2 * k as f64),
            )
        })
        .collect();
    let order = [2, 0, 1, 4, 3];
    let tf: Vec<TfMessage> = order
        .iter()
        .map(|&k| one(transform("odom", "base", moving[k].0, moving[k].1)))
        .collect();
    let tf_static = vec![one(transform("/world", "odom", 5, fixed))];
    let bytes = bag(&[("/tf", tf), ("/tf_static", tf_static)], &[]);
    (bytes, fixed, moving)
}

#[test]
fn a_static_and_a_dynamic_link_compose_at_the_dynamic_stamps() {
    let (bytes, fixed, moving) = static_and_dynamic();
    let t = read(&bytes, "world:base").unwrap();
    assert_eq!(t.poses.len(), 5);
    let want: Vec<i64> = moving.iter().map(|m| m.0).collect();
    assert_eq!(
        t.timestamps.as_ref().unwrap().nanoseconds(),
        Some(&want[..])
    );
    for (p, (_, m)) in t.poses.iter().zip(&moving) {
        assert!(close(p, &pose(fixed * m), 1e-14), "{p:?}");
    }
    assert!(t.notes.is_empty(), "{:?}", t.notes);
    // the other way round: the inverse
    let back = read(&bytes, "base:/world").unwrap();
    for (p, (_, m)) in back.poses.iter().zip(&moving) {
        assert!(close(p, &pose((fixed * m).inverse()), 1e-14));
    }
    // only the static link: one pose, at its stamp
    let s = read(&bytes, "world:odom").unwrap();
    assert_eq!(s.poses.len(), 1);
    assert!(close(&s.poses[0], &pose(fixed), 1e-15));
    assert_eq!(s.timestamps.unwrap().nanoseconds(), Some(&[5][..]));
}

#[test]
fn a_slower_link_is_interpolated_exactly_for_a_constant_rate() {
    // map -> odom every 100 ms for 1 s: turning about z at 0.3 rad/s, moving linearly
    let rate = 0.3;
    let slow = |s: f64| iso([0.5 * s, -0.2 * s, 0.1], Vector3::z(), rate * s);
    let tf_slow: Vec<TfMessage> = (0..=10)
        .map(|k| {
            let s = 0.1 * k as f64;
            one(transform("map", "odom", T0 + 100_000_000 * k, slow(s)))
        })
        .collect();
    // odom -> base every 33 ms plus 7 ns, past the slow link's last stamp
    let fast = |j: i64| iso([0.01 * j as f64, 0.0, 0.0], Vector3::x(), 0.1 * j as f64);
    let stamps: Vec<i64> = (0..41).map(|j| T0 + 33_000_000 * j + 7).collect();
    let tf_fast: Vec<TfMessage> = (0..41)
        .map(|j| one(transform("odom", "base", stamps[j as usize], fast(j))))
        .collect();
    // both on /tf, interleaved in one message too
    let mut tf = tf_fast;
    tf.extend(tf_slow);
    let bytes = bag(&[("/tf", tf)], &[]);
    let t = read(&bytes, "map:base").unwrap();
    // 33 j + 7e-6 ms <= 1000 ms for j <= 30
    assert_eq!(t.poses.len(), 31);
    let kept = t.timestamps.as_ref().unwrap().nanoseconds().unwrap();
    assert_eq!(kept, &stamps[..31]);
    for (j, p) in t.poses.iter().enumerate() {
        let s = (stamps[j] - T0) as f64 * 1e-9;
        let want = pose(slow(s) * fast(j as i64));
        assert!(close(p, &want, 1e-13), "pose {j}: {p:?} vs {want:?}");
    }
    assert_eq!(
        t.notes,
        [
            "--tf map:base: 10 of 41 stamps of odom -> base dropped: outside the stamps of \
          map -> odom (1700000000.000000001 s to 1700000001.000000001 s)"
        ]
    );
}

#[test]
fn frames_below_a_common_parent_chain_through_it() {
    // odom -> base and odom -> camera: camera:base climbs to odom, then descends
    let a = iso([1.0, 0.0, 0.0], Vector3::y(), 0.4);
    let b = iso([0.0, 2.0, 0.5], Vector3::z(), -0.7);
    let tf: Vec<TfMessage> = (0..3)
        .map(|k| {
            let step = iso([0.1 * k as f64, 0.0, 0.0], Vector3::z(), 0.0);
            TfMessage {
                transforms: vec![
                    transform("odom", "base", T0 + k, step * a),
                    transform("odom", "camera", T0 + k, step * b),
                ],
            }
        })
        .collect();
    let bytes = bag(&[("/tf", tf)], &[]);
    let t = read(&bytes, "camera:base").unwrap();
    assert_eq!(t.poses.len(), 3);
    for (k, p) in t.poses.iter().enumerate() {
        let step = iso([0.1 * k as f64, 0.0, 0.0], Vector3::z(), 0.0);
        let want = pose((step * b).inverse() * step * a);
        assert!(close(p, &want, 1e-14), "{k}");
    }
    let links = mcap_tf_links(&bytes).unwrap();
    assert_eq!(
        links,
        [
            TfLink {
                parent: "odom".into(),
                child: "base".into(),
                is_static: false,
                transforms: 3
            },
            TfLink {
                parent: "odom".into(),
                child: "camera".into(),
                is_static: false,
                transforms: 3
            }
        ]
    );
}

#[test]
fn frames_no_chain_joins_are_errors_naming_them() {
    let (bytes, _, _) = static_and_dynamic();
    let e = tf_problem(read(&bytes, "world:camera").unwrap_err());
    assert_eq!(
        e.to_string(),
        "frame `camera` is in no transform of /tf or /tf_static; its frames: base, odom, world"
    );
    let tf = vec![
        one(transform("world", "odom", T0, Isometry3::identity())),
        one(transform("map", "robot", T0, Isometry3::identity())),
    ];
    let bytes = bag(&[("/tf", tf)], &[]);
    let e = tf_problem(read(&bytes, "odom:robot").unwrap_err());
    assert_eq!(
        e,
        TfProblem::NoChain {
            parent: "odom".into(),
            child: "robot".into(),
            parent_root: "world".into(),
            child_root: "map".into(),
        }
    );
}

#[test]
fn a_link_with_one_sample_at_other_times_drops_every_stamp() {
    let mut tf: Vec<TfMessage> = (0..4)
        .map(|k| one(transform("odom", "base", T0 + k, Isometry3::identity())))
        .collect();
    tf.push(one(transform(
        "map",
        "odom",
        T0 + 10,
        Isometry3::identity(),
    )));
    let bytes = bag(&[("/tf", tf)], &[]);
    let e = read(&bytes, "map:base").unwrap_err().to_string();
    assert_eq!(
        e,
        "--tf map:base: no stamp of odom -> base (1700000000.000000001 s to \
         1700000000.000000004 s) lies within the stamps of map -> odom (1700000000.000000011 s to \
         1700000000.000000011 s): every pose of the chain would be dropped"
    );
}

#[test]
fn bags_without_tf_and_bad_transforms_are_errors() {
    let pose = msg::encode(&msg::PoseStamped {
        header: Header {
            stamp: Stamp { sec: 1, nanosec: 0 },
            frame_id: "map".into(),
        },
        pose: msg::Pose {
            position: msg::Vector3 {
                x: 0.0,
                y: 0.0,
                z: 0.0,
            },
            orientation: msg::Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
        },
    })
    .unwrap();
    let only_poses = bag(&[], &[("/pose", MessageType::PoseStamped, vec![pose])]);
    let e = read(&only_poses, "map:base").unwrap_err().to_string();
    assert_eq!(
        e,
        "the bag has no /tf or /tf_static topic to chain --tf map:base from; its topics: \
         /pose (geometry_msgs/msg/PoseStamped)"
    );
    assert!(mcap_tf_links(&only_poses).unwrap().is_empty());
    // a frame that changes its parent, in the second message of /tf
    let tf = vec![
        one(transform("odom", "base", T0, Isometry3::identity())),
        one(transform("map", "base", T0 + 1, Isometry3::identity())),
    ];
    let e = read(&bag(&[("/tf", tf)], &[]), "map:base")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "topic `/tf`: message 1 (log time 1001 ns) is not a valid tf2_msgs/msg/TFMessage: \
         transform 0: frame `base` is the child of `odom` in an earlier transform and of `map` \
         here: a frame has one parent in a tf tree"
    );
    // a zero quaternion
    let mut zero = transform("odom", "base", T0, Isometry3::identity());
    zero.transform.rotation.w = 0.0;
    let e = read(&bag(&[("/tf", vec![one(zero)])], &[]), "odom:base")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("topic `/tf`: message 0 (log time 1000 ns)"),
        "{e}"
    );
    // a topic and a chain
    let options = ReadOptions::new()
        .topic(Some("/pose".into()))
        .tf(Some("map:base".parse().unwrap()));
    let e = read_mcap_with(&only_poses, &options).unwrap_err();
    assert!(matches!(tf_problem(e), TfProblem::TopicAndChain { .. }));
}

#[test]
fn chains_are_two_frame_names() {
    let chain: TfChain = " /map : base_link".parse().unwrap();
    assert_eq!(chain.to_string(), "map:base_link");
    for (given, why) in [
        ("map", "no `:` between the two frames"),
        ("map:", "a frame name is empty"),
        (":base", "a frame name is empty"),
        ("a:a", "both frames are the same"),
        ("a:b:c", "it names 3 frames"),
    ] {
        let e = given.parse::<TfChain>().unwrap_err();
        assert_eq!(
            e,
            TfProblem::Syntax {
                given: given.into(),
                why
            }
        );
    }
}

#[test]
fn a_text_file_has_no_chain() {
    let options = ReadOptions::new().tf(Some("map:base".parse().unwrap()));
    let e = crate::read_poses_with(&b"0 0 0 0 0 0 0 1\n"[..], &options).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--tf map:base chains the transforms of a bag, but this is not an MCAP file"
    );
}

/// A message of ROS 1's `tf2_msgs/TFMessage`: the same transforms, ROS 1's header.
fn ros1_message(m: &TfMessage) -> Vec<u8> {
    let transforms = m
        .transforms
        .iter()
        .enumerate()
        .map(|(k, t)| TransformStamped {
            header: msg::Header1 {
                seq: k as u32,
                stamp: msg::Time1 {
                    secs: t.header.stamp.sec as u32,
                    nsecs: t.header.stamp.nanosec,
                },
                frame_id: t.header.frame_id.clone(),
            },
            child_frame_id: t.child_frame_id.clone(),
            transform: t.transform,
        })
        .collect();
    msg::encode_ros1(&TfMessage::<msg::Header1> { transforms })
}

/// The transforms of [`static_and_dynamic`] as `/tf` and `/tf_static` topics of a
/// `.db3` or ROS 1 bag (`ros1`), `/tf` named `dynamic_type` (the `seed-tf` bags of the
/// fuzz corpus, the e2e tests' fixtures).
pub(super) fn written_tf(
    ros1: bool,
    dynamic_type: &str,
) -> (Vec<Written>, Isometry3<f64>, Samples) {
    let fixed = iso([1.0, 2.0, 3.0], Vector3::x(), 0.5 * std::f64::consts::PI);
    let moving: Samples = (0..5)
        .map(|k| {
            let ns = T0 + 50_000_000 * k as i64 + 3 * k as i64;
            (
                ns,
                iso([k as f64, 0.25, -1.0], Vector3::z(), 0.2 * k as f64),
            )
        })
        .collect();
    let bytes = |m: TfMessage| {
        if ros1 {
            ros1_message(&m)
        } else {
            msg::encode(&m).unwrap()
        }
    };
    let definition = if ros1 {
        ros1_tf_message()
    } else {
        tf_message()
    };
    let type_name = |name: &str| {
        if ros1 {
            name.replace("/msg/", "/")
        } else {
            name.to_string()
        }
    };
    let topics = vec![
        Written {
            name: "/tf",
            message_type: type_name(dynamic_type),
            definition: definition.clone(),
            messages: [2, 0, 1, 4, 3]
                .iter()
                .map(|&k: &usize| bytes(one(transform("odom", "base", moving[k].0, moving[k].1))))
                .collect(),
        },
        Written {
            name: "/tf_static",
            message_type: type_name(TF_MESSAGE),
            definition,
            messages: vec![bytes(one(transform("/world", "odom", 5, fixed)))],
        },
    ];
    (topics, fixed, moving)
}

fn read_file_chain(path: &std::path::Path, chain: &str) -> Result<crate::Trajectory, MotionError> {
    crate::read_path(path, &ReadOptions::new().tf(Some(chain.parse().unwrap())))
}

fn check_composed(t: &crate::Trajectory, fixed: Isometry3<f64>, moving: &Samples) {
    let want: Vec<i64> = moving.iter().map(|m| m.0).collect();
    assert_eq!(
        t.timestamps.as_ref().unwrap().nanoseconds(),
        Some(&want[..])
    );
    assert_eq!(t.poses.len(), moving.len());
    for (p, (_, m)) in t.poses.iter().zip(moving) {
        assert!(close(p, &pose(fixed * m), 1e-12), "{p:?}");
    }
}

#[test]
fn a_chain_of_a_db3_bag_composes_as_of_mcap() {
    let dir = tempfile::tempdir().unwrap();
    for definitions in [true, false] {
        let path = dir.path().join(format!("tf_{definitions}.db3"));
        let (topics, fixed, moving) = written_tf(false, TF_MESSAGE);
        testbags::db3(&path, &topics, definitions);
        let t = read_file_chain(&path, "world:base").unwrap();
        assert_eq!(t.format, InputFormat::Rosbag2);
        check_composed(&t, fixed, &moving);
        let links = path_tf_links(&path).unwrap().unwrap();
        let names: Vec<(&str, &str, usize)> = links
            .iter()
            .map(|l| (l.parent.as_str(), l.child.as_str(), l.transforms))
            .collect();
        assert_eq!(names, [("odom", "base", 5), ("world", "odom", 1)]);
    }
}

#[test]
fn a_chain_of_a_ros1_bag_composes_as_of_mcap() {
    let dir = tempfile::tempdir().unwrap();
    // ROS 1's tf2 type, and tf's older tfMessage of the same fields
    for (k, dynamic_type) in ["tf2_msgs/msg/TFMessage", "tf/tfMessage"]
        .into_iter()
        .enumerate()
    {
        for compression in [Compression::None, Compression::Lz4] {
            let (topics, fixed, moving) = written_tf(true, dynamic_type);
            let path = dir.path().join(format!("tf_{k}_{compression:?}.bag"));
            std::fs::write(&path, testbags::ros1(&topics, compression)).unwrap();
            let t = read_file_chain(&path, "world:base").unwrap();
            assert_eq!(t.format, InputFormat::Rosbag1);
            check_composed(&t, fixed, &moving);
            // from standard input's bytes too
            let bytes = std::fs::read(&path).unwrap();
            let options = ReadOptions::new().tf(Some("world:base".parse().unwrap()));
            check_composed(
                &crate::read_poses_with(&bytes[..], &options).unwrap(),
                fixed,
                &moving,
            );
            let links = path_tf_links(&path).unwrap().unwrap();
            assert_eq!(links.len(), 2, "{links:?}");
        }
    }
}

#[test]
fn a_ros1_tf_schema_that_differs_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (mut topics, _, _) = written_tf(true, TF_MESSAGE);
    topics[1].definition = topics[1].definition.replace("uint32 seq\n", "");
    let path = dir.path().join("bad.bag");
    std::fs::write(&path, testbags::ros1(&topics, Compression::None)).unwrap();
    match read_file_chain(&path, "world:base").unwrap_err() {
        MotionError::Bag(BagProblem::SchemaDiffers { topic, field, .. }) => {
            assert_eq!(topic, "/tf_static");
            assert!(field.contains("seq"), "{field}");
        }
        e => panic!("{e}"),
    }
}
