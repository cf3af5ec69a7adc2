//! ROS bags (docs/math.md §15), read as poses: MCAP files, rosbag2's `.db3` (SQLite)
//! files, ROS 2 bag directories of either, and ROS 1 bags; MCAP files are also written
//! from poses.
//!
//! Poses come from one topic of `geometry_msgs/msg/PoseStamped`,
//! `PoseWithCovarianceStamped` (the mean), `TransformStamped`, `nav_msgs/msg/Odometry`
//! (the pose) or `nav_msgs/msg/Path` (every pose of the last message), or ROS 1's
//! types of the same names (`geometry_msgs/PoseStamped`, ...). The time of a pose is
//! its `header.stamp`, exact integer nanoseconds, never the recording time.
//! Each topic's schema (`ros2msg`, or a ROS 1 connection's `message_definition`) is
//! checked against the message definition decoded, and a field that differs is named;
//! a `.db3` bag without message definitions (rosbag2 before Iron) is read by its type
//! names alone.
//!
//! Each container (the crate's `Container`: MCAP, `.db3`, ROS 1; a bag directory is
//! several) yields its channels (topic, type, schema text) and its raw messages; the
//! topic rule, the schema check and the decoding are shared. `--tf PARENT:CHILD`
//! chains the transforms of `/tf` and `/tf_static` instead ([`TfChain`], [`TfLinks`]),
//! from any container.

mod db3;
mod dir;
mod mcap;
mod msg;
mod ros1;
mod schema;
#[cfg(test)]
mod testbags;
#[cfg(test)]
mod tests;
mod tf;
#[cfg(test)]
mod tf_tests;

pub use db3::{DB3_MAGIC, db3_topics, is_db3, read_db3};
pub use dir::{path_bag, path_tf_links, path_topics, read_path};
pub use mcap::{
    DEFAULT_FRAME_ID, DEFAULT_TOPIC, MCAP_MAGIC, McapOptions, is_mcap, mcap_tf_links, mcap_topics,
    read_mcap, read_mcap_with, write_mcap,
};
pub use msg::{Encoding, MessageType, TF_MESSAGE};
pub use ros1::{ROS1_MAGIC, is_ros1, read_ros1, ros1_topics};
pub use tf::{Chained, TF_STATIC_TOPIC, TF_TOPIC, TfChain, TfLink, TfLinks};

use std::collections::BTreeMap;

use motion_core::{BagProblem, InputFormat, MotionError, Pose, TfProblem};
use serde::de::DeserializeOwned;

use crate::{ReadOptions, Renormalised, Timestamps, Trajectory};

/// The bag format `bytes` start as, by their magic: MCAP, `.db3` (SQLite) or ROS 1.
pub fn sniff(bytes: &[u8]) -> Option<InputFormat> {
    if is_mcap(bytes) {
        Some(InputFormat::Mcap)
    } else if is_db3(bytes) {
        Some(InputFormat::Rosbag2)
    } else if is_ros1(bytes) {
        Some(InputFormat::Rosbag1)
    } else {
        None
    }
}

/// One topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topic {
    /// Its name, e.g. `/vrpn/pose`.
    pub name: String,
    /// Its schema's type name as the file gives it, empty without a schema.
    pub message_type: String,
    /// How many messages it has.
    pub messages: u64,
    /// The type read as poses, when it carries them.
    pub poses: Option<MessageType>,
}

/// A message definition as a bag holds it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Schema {
    /// `ros2msg`, `ros1msg`, ... (MCAP's names), empty when the file gives none.
    pub encoding: String,
    /// The definition text.
    pub text: Vec<u8>,
}

/// Everything about one topic the reader needs.
#[derive(Debug, Clone)]
pub(crate) struct Channel {
    pub topic: Topic,
    /// `cdr` (ROS 2) or `ros1`, MCAP's names.
    pub message_encoding: String,
    /// `None` where the container has no definitions (a `.db3` bag before Iron): the
    /// type name alone decides.
    pub schema: Option<Schema>,
}

/// One message as a container holds it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawMessage<'a> {
    pub topic: &'a str,
    /// The recording time in nanoseconds (MCAP's log time, a `.db3` row's timestamp, a
    /// ROS 1 record's time), to find the message with other tools.
    pub log_time: u64,
    /// The serialised message.
    pub data: &'a [u8],
}

/// A bag: its channels and its messages, whatever the file format.
pub(crate) trait Container {
    /// The format read, for [`Trajectory::format`].
    fn format(&self) -> InputFormat;
    /// Every topic that has messages, merged by name, in name order.
    fn channels(&self) -> Result<Vec<Channel>, MotionError>;
    /// The channels for reading some of them: as [`Container::channels`], or quicker
    /// where the container has an index to count from (an MCAP summary; the pass that
    /// reads the messages then checks every chunk).
    fn channels_to_read(&self) -> Result<Vec<Channel>, MotionError> {
        self.channels()
    }
    /// Calls `each` with every message on one of `topics`, in the container's order
    /// (file order; a `.db3` bag's by recording time).
    fn messages(
        &self,
        topics: &[&str],
        each: &mut dyn FnMut(RawMessage<'_>) -> Result<(), MotionError>,
    ) -> Result<(), MotionError>;
}

/// The topics of a container.
fn topics(bag: &dyn Container) -> Result<Vec<Topic>, MotionError> {
    Ok(bag.channels()?.into_iter().map(|c| c.topic).collect())
}

/// Reads the poses of `topic` (or the only topic of poses) of one container.
fn read_bag(bag: &dyn Container, topic: Option<&str>) -> Result<Trajectory, MotionError> {
    let channels = bag.channels_to_read()?;
    let (channel, kind) = choose(&channels, topic)?;
    let encoding = check(channel, kind)?;
    let mut poses = TopicPoses::new(&channel.topic.name, kind, bag.format());
    poses.read(bag, encoding)?;
    poses.into_trajectory()
}

fn list(topics: &[&Topic]) -> String {
    if topics.is_empty() {
        return "(none)".into();
    }
    topics
        .iter()
        .map(|t| format!("{} ({})", t.name, t.message_type))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The topic to read: `topic` when given, else the only one that carries poses.
fn choose<'a>(
    channels: &'a [Channel],
    topic: Option<&str>,
) -> Result<(&'a Channel, MessageType), MotionError> {
    let pose_channels: Vec<(&Channel, MessageType)> = channels
        .iter()
        .filter_map(|c| Some((c, c.topic.poses?)))
        .collect();
    let candidates: Vec<&Topic> = pose_channels.iter().map(|(c, _)| &c.topic).collect();
    let bag = |p| Err(MotionError::Bag(p));
    match topic {
        Some(name) => match channels.iter().find(|c| c.topic.name == name) {
            Some(c) => match c.topic.poses {
                Some(kind) => Ok((c, kind)),
                None => bag(BagProblem::NotPoses {
                    topic: name.into(),
                    found: c.topic.message_type.clone(),
                    candidates: list(&candidates),
                }),
            },
            None => bag(BagProblem::NoSuchTopic {
                topic: name.into(),
                candidates: list(&candidates),
            }),
        },
        None => match (candidates.as_slice(), pose_channels.as_slice()) {
            ([_], [(c, kind)]) => Ok((c, *kind)),
            ([], _) => bag(BagProblem::NoPoseTopic {
                topics: list(&channels.iter().map(|c| &c.topic).collect::<Vec<_>>()),
            }),
            _ => bag(BagProblem::SeveralPoseTopics {
                candidates: list(&candidates),
            }),
        },
    }
}

/// Checks the channel's encodings and schema against the type read, and says how its
/// messages are serialised: `cdr` with a `ros2msg` schema, or `ros1` with `ros1msg`.
fn check(channel: &Channel, kind: MessageType) -> Result<Encoding, MotionError> {
    check_schema(channel, kind.name(), |encoding| match encoding {
        Encoding::Cdr => schema::schema_text(kind),
        Encoding::Ros1 => schema::ros1_schema_text(kind),
    })
}

/// Checks the channel's encodings, and its schema against `expected(encoding)`, our
/// text of `type_name` in that encoding's schema language; says how its messages are
/// serialised.
fn check_schema(
    channel: &Channel,
    type_name: &str,
    expected: impl Fn(Encoding) -> String,
) -> Result<Encoding, MotionError> {
    let topic = &channel.topic.name;
    let encoding_problem = |what, found: &str, expected| {
        Err(MotionError::Bag(BagProblem::Encoding {
            topic: topic.clone(),
            what,
            found: found.to_string(),
            expected,
        }))
    };
    let (encoding, schema_encoding) = match channel.message_encoding.as_str() {
        "cdr" => (Encoding::Cdr, "ros2msg"),
        "ros1" => (Encoding::Ros1, "ros1msg"),
        found => return encoding_problem("message", found, "cdr"),
    };
    let Some(schema) = &channel.schema else {
        // the type name chose the type (rosbag2's .db3 before Iron has no definitions)
        return Ok(encoding);
    };
    if schema.encoding != schema_encoding {
        return encoding_problem("schema", &schema.encoding, schema_encoding);
    }
    let text = String::from_utf8_lossy(&schema.text);
    // our own schemas define every type they use (tested)
    schema::leaves(&expected(encoding), type_name)
        .and_then(|expected| schema::check(&text, &channel.topic.message_type, &expected))
        .map_err(|d| {
            MotionError::Bag(BagProblem::SchemaDiffers {
                topic: topic.clone(),
                message_type: type_name.into(),
                field: d.field,
                difference: d.difference,
            })
        })?;
    Ok(encoding)
}

fn is_tf_topic(name: &str) -> bool {
    name == TF_TOPIC || name == TF_STATIC_TOPIC
}

/// The `/tf` and `/tf_static` channels of a container (or of a bag directory, merged),
/// each checked to be `tf2_msgs/msg/TFMessage` (ROS 1: `tf2_msgs/TFMessage` or
/// `tf/tfMessage`), with its encoding.
fn tf_channels(
    channels: &[Channel],
    chain: &TfChain,
) -> Result<BTreeMap<String, Encoding>, MotionError> {
    let found: Vec<&Channel> = channels
        .iter()
        .filter(|c| is_tf_topic(&c.topic.name))
        .collect();
    if found.is_empty() {
        return Err(MotionError::Bag(BagProblem::from(TfProblem::NoTfTopics {
            chain: chain.to_string(),
            topics: list(&channels.iter().map(|c| &c.topic).collect::<Vec<_>>()),
        })));
    }
    let mut encodings = BTreeMap::new();
    for c in found {
        if !msg::is_tf_message(&c.topic.message_type) {
            return Err(MotionError::Bag(BagProblem::from(
                TfProblem::NotTfMessage {
                    topic: c.topic.name.clone(),
                    found: c.topic.message_type.clone(),
                },
            )));
        }
        let encoding = check_schema(c, TF_MESSAGE, |encoding| match encoding {
            Encoding::Cdr => schema::tf_message(),
            Encoding::Ros1 => schema::ros1_tf_message(),
        })?;
        encodings.insert(c.topic.name.clone(), encoding);
    }
    Ok(encodings)
}

/// The `/tf` and `/tf_static` channels of a container whose type is a transform
/// message, with their encodings, unchecked: what `info` lists (a bag with a `/tf` of
/// another type has no links).
fn tf_encodings(channels: &[Channel]) -> BTreeMap<String, Encoding> {
    channels
        .iter()
        .filter(|c| is_tf_topic(&c.topic.name) && msg::is_tf_message(&c.topic.message_type))
        .filter_map(|c| {
            let encoding = match c.message_encoding.as_str() {
                "cdr" => Encoding::Cdr,
                "ros1" => Encoding::Ros1,
                _ => return None,
            };
            Some((c.topic.name.clone(), encoding))
        })
        .collect()
}

/// Adds one `TFMessage`'s transforms to `links`; `problem` places an error at its
/// message.
fn add_transforms<H: msg::Stamped + DeserializeOwned>(
    encoding: Encoding,
    data: &[u8],
    is_static: bool,
    links: &mut TfLinks,
    problem: impl Fn(String) -> MotionError,
) -> Result<(), MotionError> {
    let decoded: msg::TfMessage<H> = msg::deserialize(encoding, data).map_err(&problem)?;
    for (j, t) in decoded.transforms.iter().enumerate() {
        let (sec, nanosec) = t.header.stamp();
        if nanosec >= 1_000_000_000 {
            return Err(problem(format!(
                "transform {j}: its header.stamp has nanosec {nanosec}, which must be below 1000000000"
            )));
        }
        let ns = sec * 1_000_000_000 + i64::from(nanosec);
        let (p, q) = (t.transform.translation, t.transform.rotation);
        links
            .add(
                t.header.frame_id(),
                &t.child_frame_id,
                ns,
                [p.x, p.y, p.z],
                [q.x, q.y, q.z, q.w],
                is_static,
            )
            .map_err(|p| problem(format!("transform {j}: {p}")))?;
    }
    Ok(())
}

/// Adds the transforms of `/tf` and `/tf_static` in one container to `links`, each
/// topic decoded as `encodings` says (topics not in it are not read); `counts` holds
/// the messages read so far per topic (over the files of a bag directory), so that
/// errors give a message's index on its topic.
fn read_tf(
    bag: &dyn Container,
    encodings: &BTreeMap<String, Encoding>,
    links: &mut TfLinks,
    counts: &mut BTreeMap<String, usize>,
) -> Result<(), MotionError> {
    let topics: Vec<&str> = encodings.keys().map(String::as_str).collect();
    if topics.is_empty() {
        return Ok(());
    }
    bag.messages(&topics, &mut |message| {
        let topic = message.topic;
        let Some(&encoding) = encodings.get(topic) else {
            return Ok(());
        };
        let is_static = topic == TF_STATIC_TOPIC;
        let index = counts.entry(topic.to_string()).or_insert(0);
        let at = *index;
        let problem = |problem: String| {
            MotionError::Bag(BagProblem::Message {
                topic: topic.into(),
                index: at,
                log_time: message.log_time,
                message_type: TF_MESSAGE.into(),
                problem,
            })
        };
        match encoding {
            Encoding::Cdr => {
                add_transforms::<msg::Header>(encoding, message.data, is_static, links, problem)
            }
            Encoding::Ros1 => {
                add_transforms::<msg::Header1>(encoding, message.data, is_static, links, problem)
            }
        }?;
        *index += 1;
        Ok(())
    })
}

/// The links of one container's `/tf` and `/tf_static` (none without them, or when
/// they are not transform messages), by parent then child.
fn tf_links(bag: &dyn Container) -> Result<Vec<TfLink>, MotionError> {
    let encodings = tf_encodings(&bag.channels()?);
    let mut links = TfLinks::new();
    read_tf(bag, &encodings, &mut links, &mut BTreeMap::new())?;
    Ok(links.links())
}

/// Reads one container as `options` say: the poses of `options.topic` (or the only
/// topic of poses), or of the chain `options.tf` through `/tf` and `/tf_static`
/// (docs/math.md §15; stamps dropped are the trajectory's notes).
fn read_bag_with(bag: &dyn Container, options: &ReadOptions) -> Result<Trajectory, MotionError> {
    let Some(chain) = options.chain()? else {
        return read_bag(bag, options.topic.as_deref());
    };
    let encodings = tf_channels(&bag.channels_to_read()?, chain)?;
    let mut links = TfLinks::new();
    read_tf(bag, &encodings, &mut links, &mut BTreeMap::new())?;
    let chained = links.chain(chain).map_err(BagProblem::from)?;
    Ok(chained.into_trajectory(bag.format()))
}

/// The poses of one topic as its messages hold them, gathered over one or more files.
struct TopicPoses<'a> {
    topic: &'a str,
    kind: MessageType,
    format: InputFormat,
    /// Each pose with the index and log time of its message.
    stamped: Vec<((usize, u64), msg::StampedPose)>,
    /// Messages so far.
    index: usize,
}

impl<'a> TopicPoses<'a> {
    fn new(topic: &'a str, kind: MessageType, format: InputFormat) -> Self {
        Self {
            topic,
            kind,
            format,
            stamped: Vec::new(),
            index: 0,
        }
    }

    fn problem(&self, (index, log_time): (usize, u64), problem: String) -> MotionError {
        MotionError::Bag(BagProblem::Message {
            topic: self.topic.into(),
            index,
            log_time,
            message_type: self.kind.name().into(),
            problem,
        })
    }

    /// Decodes the topic's messages in one container, serialised as `encoding`.
    fn read(&mut self, bag: &dyn Container, encoding: Encoding) -> Result<(), MotionError> {
        let topic = self.topic;
        bag.messages(&[topic], &mut |message| {
            debug_assert_eq!(message.topic, topic, "the container filters by topic");
            let at = (self.index, message.log_time);
            let poses =
                msg::decode(self.kind, encoding, message.data).map_err(|p| self.problem(at, p))?;
            if self.kind == MessageType::Path {
                // a path is the whole trajectory so far: the last one counts
                self.stamped.clear();
            }
            self.stamped.extend(poses.into_iter().map(|p| (at, p)));
            self.index += 1;
            Ok(())
        })
    }

    fn into_trajectory(self) -> Result<Trajectory, MotionError> {
        if self.stamped.is_empty() {
            return Err(MotionError::Bag(BagProblem::NoMessages {
                topic: self.topic.into(),
            }));
        }
        let mut poses = Vec::with_capacity(self.stamped.len());
        let mut times = Vec::with_capacity(self.stamped.len());
        let mut renormalised = None;
        for (k, &(at, ((sec, nanosec), t, q))) in self.stamped.iter().enumerate() {
            if nanosec >= 1_000_000_000 {
                let why = format!(
                    "its header.stamp has nanosec {nanosec}, which must be below 1000000000"
                );
                return Err(self.problem(at, why));
            }
            // ROS 2 seconds are int32, ROS 1's uint32: either fits i64 nanoseconds
            let ns = sec * 1_000_000_000 + i64::from(nanosec);
            let pose = Pose::try_from_xyzw(q, t).map_err(|p| self.problem(at, p.to_string()))?;
            Renormalised::note(
                &mut renormalised,
                k,
                q.iter().map(|v| v * v).sum::<f64>().sqrt(),
            );
            poses.push(pose);
            times.push(ns);
        }
        Ok(Trajectory {
            poses,
            timestamps: Some(Timestamps::from_nanoseconds(times)),
            format: self.format,
            lines: Vec::new(),
            renormalised,
            notes: Vec::new(),
        })
    }
}

/// Reads a bag of `format` from bytes in memory: MCAP directly; a `.db3` or ROS 1 bag
/// through a temporary copy, as SQLite and `rosbag` read files.
pub(crate) fn read_bytes(
    bytes: &[u8],
    format: InputFormat,
    options: &ReadOptions,
) -> Result<Trajectory, MotionError> {
    let opener: fn(&std::path::Path) -> Result<Box<dyn Container>, MotionError> = match format {
        InputFormat::Rosbag2 => |p| Ok(Box::new(db3::Db3::open(p)?)),
        InputFormat::Rosbag1 => |p| Ok(Box::new(ros1::Ros1::open(p)?)),
        _ => return read_mcap_with(bytes, options),
    };
    // the magic first: no temporary copy of a file that is not the bag forced
    if sniff(bytes) != Some(format) {
        return Err(MotionError::Bag(if format == InputFormat::Rosbag2 {
            db3::WRONG_MAGIC
        } else {
            ros1::WRONG_MAGIC
        }));
    }
    let mut copy = tempfile::NamedTempFile::new()?;
    std::io::Write::write_all(&mut copy, bytes)?;
    let bag = opener(copy.path())?;
    read_bag_with(bag.as_ref(), options)
}
