//! ROS bags (docs/math.md §15): MCAP files, ROS 2's bag format, read as poses and
//! written from them.
//!
//! Poses come from one topic of `geometry_msgs/msg/PoseStamped`,
//! `PoseWithCovarianceStamped` (the mean), `TransformStamped`, `nav_msgs/msg/Odometry`
//! (the pose) or `nav_msgs/msg/Path` (every pose of the last message). The time of a
//! pose is its `header.stamp`, exact integer nanoseconds, never the recording time.
//! Each topic's `ros2msg` schema is checked against the message definition decoded,
//! and a field that differs is named. `--tf PARENT:CHILD` chains the transforms of
//! `/tf` and `/tf_static` instead ([`TfChain`], [`TfLinks`]).

mod dir;
mod msg;
mod schema;
#[cfg(test)]
mod tests;
mod tf;
#[cfg(test)]
mod tf_tests;

use std::collections::BTreeMap;
use std::io::{Cursor, Write};

use std::borrow::Cow;

use mcap::McapError;
use mcap::read::ChannelAccumulator;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use motion_core::{BagProblem, InputFormat, MotionError, Pose};

pub use dir::{path_tf_links, path_topics, read_path};
pub use msg::{MessageType, TF_MESSAGE};
pub use tf::{Chained, TF_STATIC_TOPIC, TF_TOPIC, TfChain, TfLink, TfLinks};

use crate::{ReadOptions, Renormalised, Timestamps, Trajectory};

/// The first bytes of every MCAP file.
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// The topic MCAP files are written on unless told otherwise.
pub const DEFAULT_TOPIC: &str = "/motion";

/// The `header.frame_id` MCAP files are written with unless told otherwise.
pub const DEFAULT_FRAME_ID: &str = "world";

/// Whether `bytes` start as an MCAP file does.
pub fn is_mcap(bytes: &[u8]) -> bool {
    bytes.starts_with(MCAP_MAGIC)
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

/// Everything about one topic the reader needs.
struct Channel {
    topic: Topic,
    schema_encoding: String,
    schema: Vec<u8>,
    message_encoding: String,
}

fn container(e: McapError, length: usize) -> MotionError {
    MotionError::Bag(match e {
        McapError::BadMagic => BagProblem::BadMagic,
        McapError::UnexpectedEof | McapError::UnexpectedEoc => BagProblem::Truncated {
            length: length as u64,
        },
        e => BagProblem::Container {
            message: e.to_string(),
        },
    })
}

/// The longest record (or decompressed chunk record) read: far above what rosbag2 and
/// the mcap crate write (chunks of about 1 MiB), and a bound on what a damaged length
/// makes the reader allocate.
const MAX_RECORD: usize = 256 << 20;

/// Calls `f` with each message of an MCAP file in file order: its channel, log time
/// and bytes, borrowed from the reader (nothing is copied). Chunks are decompressed
/// and their CRCs checked, record lengths bounded (mcap's own message stream sets no
/// bound, and allocates what a damaged length says). Stops at the first error, the
/// file's or `f`'s.
fn for_each_message(
    bytes: &[u8],
    mut f: impl FnMut(&mcap::Channel<'static>, u64, &[u8]) -> Result<(), MotionError>,
) -> Result<(), MotionError> {
    if !is_mcap(bytes) {
        return Err(MotionError::Bag(BagProblem::BadMagic));
    }
    let options = LinearReaderOptions::default()
        .with_record_length_limit(MAX_RECORD.max(bytes.len()))
        .with_validate_chunk_crcs(true);
    let mut reader = LinearReader::new_with_options(options);
    let mut channels = ChannelAccumulator::<'static>::default();
    let mut rest = bytes;
    let mut past_data_end = false;
    let fail = |e| container(e, bytes.len());
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event.map_err(fail)? {
            LinearReadEvent::ReadRequest(need) => {
                let len = need.min(rest.len());
                reader.insert(len).copy_from_slice(&rest[..len]);
                reader.notify_read(len);
                rest = &rest[len..];
                continue;
            }
            LinearReadEvent::Record { opcode, data } => (opcode, data),
        };
        if past_data_end {
            continue;
        }
        match mcap::parse_record(opcode, data).map_err(fail)? {
            Record::Schema { header, data } => channels
                .add_schema(header, Cow::Owned(data.into_owned()))
                .map_err(fail)?,
            Record::Channel(c) => channels.add_channel(c).map_err(fail)?,
            Record::Message { header, data } => {
                let channel = channels.get(header.channel_id).ok_or_else(|| {
                    fail(McapError::UnknownChannel(
                        header.sequence,
                        header.channel_id,
                    ))
                })?;
                f(&channel, header.log_time, &data)?;
            }
            // the summary after it repeats schemas and channels
            Record::DataEnd(_) => past_data_end = true,
            _ => {}
        }
    }
    Ok(())
}

/// A topic of no messages yet, from its channel.
fn channel_of(c: &mcap::Channel) -> Channel {
    let (message_type, schema_encoding, schema) = match &c.schema {
        Some(s) => (s.name.clone(), s.encoding.clone(), s.data.to_vec()),
        None => Default::default(),
    };
    Channel {
        topic: Topic {
            name: c.topic.clone(),
            poses: MessageType::from_name(&message_type),
            message_type,
            messages: 0,
        },
        schema_encoding,
        schema,
        message_encoding: c.message_encoding.clone(),
    }
}

/// The topics of an MCAP file, by name, merged over channels of one name: every
/// message visited (and its chunk's CRC checked).
fn channels(bytes: &[u8]) -> Result<Vec<Channel>, MotionError> {
    let mut by_name: BTreeMap<String, Channel> = BTreeMap::new();
    for_each_message(bytes, |c, _, _| {
        match by_name.get_mut(&c.topic) {
            Some(entry) => entry.topic.messages += 1,
            None => {
                let mut entry = channel_of(c);
                entry.topic.messages = 1;
                by_name.insert(c.topic.clone(), entry);
            }
        }
        Ok(())
    })?;
    Ok(by_name.into_values().collect())
}

/// The topics as the summary section's statistics count them, without a pass over
/// the messages: `None` for a file without a summary holding statistics, counts that
/// do not add up, or a summary that cannot be read (a pass over the messages then
/// finds what is wrong).
fn summary_channels(bytes: &[u8]) -> Option<Vec<Channel>> {
    let summary = mcap::Summary::read(bytes).ok()??;
    let stats = summary.stats.as_ref()?;
    if stats.channel_message_counts.values().sum::<u64>() != stats.message_count {
        return None;
    }
    let mut by_name: BTreeMap<String, Channel> = BTreeMap::new();
    for (id, c) in &summary.channels {
        let count = stats.channel_message_counts.get(id).copied().unwrap_or(0);
        if count > 0 {
            let entry = by_name
                .entry(c.topic.clone())
                .or_insert_with(|| channel_of(c));
            entry.topic.messages += count;
        }
    }
    Some(by_name.into_values().collect())
}

/// The topics of an MCAP file for reading one: from its summary when it has one, else
/// by a pass over the messages (the pass that reads the topic checks every chunk).
fn topics_to_read(bytes: &[u8]) -> Result<Vec<Channel>, MotionError> {
    if !is_mcap(bytes) {
        return Err(MotionError::Bag(BagProblem::BadMagic));
    }
    match summary_channels(bytes) {
        Some(c) => Ok(c),
        None => channels(bytes),
    }
}

/// Every topic of an MCAP file that has messages, in name order, with its type and
/// message count.
///
/// # Errors
/// [`MotionError::Bag`] for a file that is not MCAP or cannot be read.
pub fn mcap_topics(bytes: &[u8]) -> Result<Vec<Topic>, MotionError> {
    Ok(channels(bytes)?.into_iter().map(|c| c.topic).collect())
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

/// Checks the channel's encodings and schema against the type read.
fn check(channel: &Channel, kind: MessageType) -> Result<(), MotionError> {
    check_schema(channel, kind.name(), &schema::schema_text(kind))
}

/// Checks the channel's encodings, and its schema against `expected`, the `ros2msg`
/// text of `type_name`.
fn check_schema(channel: &Channel, type_name: &str, expected: &str) -> Result<(), MotionError> {
    let topic = &channel.topic.name;
    let encoding = |what, found: &str, expected| {
        Err(MotionError::Bag(BagProblem::Encoding {
            topic: topic.clone(),
            what,
            found: found.to_string(),
            expected,
        }))
    };
    if channel.message_encoding != "cdr" {
        return encoding("message", &channel.message_encoding, "cdr");
    }
    if channel.schema_encoding != "ros2msg" {
        return encoding("schema", &channel.schema_encoding, "ros2msg");
    }
    let text = String::from_utf8_lossy(&channel.schema);
    // our own schemas define every type they use (tested)
    schema::leaves(expected, type_name)
        .and_then(|expected| schema::check(&text, &channel.topic.message_type, &expected))
        .map_err(|d| {
            MotionError::Bag(BagProblem::SchemaDiffers {
                topic: topic.clone(),
                message_type: type_name.into(),
                field: d.field,
                difference: d.difference,
            })
        })
}

/// The `/tf` and `/tf_static` channels, checked to be `tf2_msgs/msg/TFMessage`.
fn tf_channels<'a>(
    channels: &'a [Channel],
    chain: &TfChain,
) -> Result<Vec<&'a Channel>, MotionError> {
    let found: Vec<&Channel> = channels
        .iter()
        .filter(|c| c.topic.name == TF_TOPIC || c.topic.name == TF_STATIC_TOPIC)
        .collect();
    if found.is_empty() {
        return Err(MotionError::Bag(BagProblem::from(
            motion_core::TfProblem::NoTfTopics {
                chain: chain.to_string(),
                topics: list(&channels.iter().map(|c| &c.topic).collect::<Vec<_>>()),
            },
        )));
    }
    for c in &found {
        if !msg::is_tf_message(&c.topic.message_type) {
            return Err(MotionError::Bag(BagProblem::from(
                motion_core::TfProblem::NotTfMessage {
                    topic: c.topic.name.clone(),
                    found: c.topic.message_type.clone(),
                },
            )));
        }
        check_schema(c, TF_MESSAGE, &schema::tf_message())?;
    }
    Ok(found)
}

/// Adds the transforms of `/tf` and `/tf_static` in `bytes`, an MCAP file, to
/// `links`; `counts` holds the messages read so far per topic (over the files of a
/// bag directory), so that errors give a message's index on its topic.
fn read_tf(
    bytes: &[u8],
    links: &mut TfLinks,
    counts: &mut BTreeMap<String, usize>,
) -> Result<(), MotionError> {
    for_each_message(bytes, |channel, log_time, data| {
        let topic = channel.topic.as_str();
        let is_static = match topic {
            TF_TOPIC => false,
            TF_STATIC_TOPIC => true,
            _ => return Ok(()),
        };
        let index = counts.entry(topic.to_string()).or_insert(0);
        let problem = |problem: String| {
            MotionError::Bag(BagProblem::Message {
                topic: topic.into(),
                index: *index,
                log_time,
                message_type: TF_MESSAGE.into(),
                problem,
            })
        };
        let decoded = msg::decode_tf(data).map_err(problem)?;
        for (j, t) in decoded.transforms.iter().enumerate() {
            let stamp = t.header.stamp;
            let ns = stamp.nanoseconds().ok_or_else(|| {
                problem(format!(
                    "transform {j}: its header.stamp has nanosec {}, which must be below 1000000000",
                    stamp.nanosec
                ))
            })?;
            let (p, q) = (t.transform.translation, t.transform.rotation);
            links
                .add(
                    &t.header.frame_id,
                    &t.child_frame_id,
                    ns,
                    [p.x, p.y, p.z],
                    [q.x, q.y, q.z, q.w],
                    is_static,
                )
                .map_err(|p| problem(format!("transform {j}: {p}")))?;
        }
        *index += 1;
        Ok(())
    })
}

/// The links of an MCAP file's `/tf` and `/tf_static` (none without them, or when
/// they are not `tf2_msgs/msg/TFMessage`), by parent then child.
///
/// # Errors
/// [`MotionError::Bag`] for a file that cannot be read or a transform that does not
/// decode.
pub fn mcap_tf_links(bytes: &[u8]) -> Result<Vec<TfLink>, MotionError> {
    let channels = channels(bytes)?;
    let tf = channels.iter().any(|c| {
        (c.topic.name == TF_TOPIC || c.topic.name == TF_STATIC_TOPIC)
            && msg::is_tf_message(&c.topic.message_type)
    });
    let mut links = TfLinks::new();
    if tf {
        read_tf(bytes, &mut links, &mut BTreeMap::new())?;
    }
    Ok(links.links())
}

/// Reads an MCAP file as `options` say: the poses of `options.topic` (as
/// [`read_mcap`]), or of the chain `options.tf` through `/tf` and `/tf_static`
/// (docs/math.md §15; stamps dropped are the trajectory's notes).
///
/// # Errors
/// As [`read_mcap`]; [`BagProblem::Tf`] for a topic and a chain both given, a bag
/// without `/tf` or `/tf_static`, an unknown frame, frames no chain joins, or stamps
/// all dropped; [`BagProblem::Message`] for a transform that does not decode.
pub fn read_mcap_with(bytes: &[u8], options: &ReadOptions) -> Result<Trajectory, MotionError> {
    let Some(chain) = options.chain()? else {
        return read_mcap(bytes, options.topic.as_deref());
    };
    let channels = topics_to_read(bytes)?;
    tf_channels(&channels, chain)?;
    let mut links = TfLinks::new();
    read_tf(bytes, &mut links, &mut BTreeMap::new())?;
    let chained = links.chain(chain).map_err(BagProblem::from)?;
    Ok(chained.into_trajectory(InputFormat::Mcap))
}

/// Reads the poses of one topic of an MCAP file: `topic`, or without it the only
/// topic whose type carries poses. Times are the messages' `header.stamp`, exact
/// integer nanoseconds; quaternions are normalised (and reported as for text files).
///
/// # Errors
/// [`MotionError::Bag`]: a file that is not MCAP, truncated, or whose chunk CRC fails;
/// a topic that does not exist or carries no poses (listing those that do); no or
/// several topics of poses without `topic`; a schema that differs (naming the field);
/// a message that does not decode (naming its topic, index and log time).
pub fn read_mcap(bytes: &[u8], topic: Option<&str>) -> Result<Trajectory, MotionError> {
    let channels = topics_to_read(bytes)?;
    let (channel, kind) = choose(&channels, topic)?;
    check(channel, kind)?;
    let mut poses = TopicPoses::new(&channel.topic.name, kind);
    poses.read(bytes)?;
    poses.into_trajectory()
}

/// The poses of one topic as its messages hold them, gathered over one or more files.
struct TopicPoses<'a> {
    topic: &'a str,
    kind: MessageType,
    /// Each pose with the index and log time of its message.
    stamped: Vec<((usize, u64), msg::StampedPose)>,
    /// Messages so far.
    index: usize,
}

impl<'a> TopicPoses<'a> {
    fn new(topic: &'a str, kind: MessageType) -> Self {
        Self {
            topic,
            kind,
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

    /// Decodes the topic's messages in `bytes`, an MCAP file.
    fn read(&mut self, bytes: &[u8]) -> Result<(), MotionError> {
        for_each_message(bytes, |channel, log_time, data| {
            if channel.topic != self.topic {
                return Ok(());
            }
            let at = (self.index, log_time);
            let poses = msg::decode(self.kind, data).map_err(|p| self.problem(at, p))?;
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
        for (k, &(at, (stamp, t, q))) in self.stamped.iter().enumerate() {
            let ns = stamp.nanoseconds().ok_or_else(|| {
                let why = format!(
                    "its header.stamp has nanosec {}, which must be below 1000000000",
                    stamp.nanosec
                );
                self.problem(at, why)
            })?;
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
            format: InputFormat::Mcap,
            lines: Vec::new(),
            renormalised,
            notes: Vec::new(),
        })
    }
}

/// How MCAP files are written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct McapOptions {
    /// The topic, [`DEFAULT_TOPIC`] by default.
    pub topic: String,
    /// Every message's `header.frame_id`, [`DEFAULT_FRAME_ID`] by default.
    pub frame_id: String,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            topic: DEFAULT_TOPIC.into(),
            frame_id: DEFAULT_FRAME_ID.into(),
        }
    }
}

fn write_error(e: McapError) -> MotionError {
    match e {
        McapError::Io(e) => MotionError::Io(e),
        e => MotionError::Io(std::io::Error::other(e.to_string())),
    }
}

/// Writes poses as an MCAP file: one `geometry_msgs/msg/PoseStamped` per pose on
/// `options.topic`, `ros2msg` schema, `cdr` encoding; the stamps (and log times) are
/// the timestamps, exact to the nanosecond (seconds are converted exactly from their
/// text), or the pose index in seconds when there are none.
///
/// # Errors
/// [`MotionError::TimestampCount`] unless there is one timestamp per pose,
/// [`MotionError::InvalidTime`] for times in seconds that are not nanoseconds,
/// [`BagProblem::StampOutOfRange`] for a time before 1970 or beyond `int32` seconds
/// (what both a `builtin_interfaces/msg/Time` and an MCAP log time hold),
/// [`MotionError::Io`] when writing fails.
pub fn write_mcap<W: Write + ?Sized>(
    poses: &[Pose],
    timestamps: Option<&Timestamps>,
    options: &McapOptions,
    out: &mut W,
) -> Result<(), MotionError> {
    let nanoseconds: Vec<i64> = match timestamps {
        Some(t) if t.len() != poses.len() => {
            return Err(MotionError::TimestampCount {
                found: t.len(),
                poses: poses.len(),
            });
        }
        Some(t) => t
            .to_unit(motion_core::time::TimeUnit::Nanoseconds)?
            .nanoseconds()
            .unwrap_or_default()
            .to_vec(),
        None => (0..poses.len() as i64).map(|k| k * 1_000_000_000).collect(),
    };
    let mut writer = mcap::WriteOptions::new()
        .profile("ros2")
        .library(concat!("rational-motion ", env!("CARGO_PKG_VERSION")))
        .create(Cursor::new(Vec::new()))
        .map_err(write_error)?;
    let schema = writer
        .add_schema(
            MessageType::PoseStamped.name(),
            "ros2msg",
            schema::pose_stamped().as_bytes(),
        )
        .map_err(write_error)?;
    let channel = writer
        .add_channel(schema, &options.topic, "cdr", &BTreeMap::new())
        .map_err(write_error)?;
    for (k, (pose, &ns)) in poses.iter().zip(&nanoseconds).enumerate() {
        let stamp =
            msg::Stamp::from_nanoseconds(ns)
                .filter(|_| ns >= 0)
                .ok_or(MotionError::Bag(BagProblem::StampOutOfRange {
                    index: k,
                    nanoseconds: ns,
                }))?;
        let (t, q) = (pose.translation(), pose.rotation_xyzw());
        let message = msg::PoseStamped {
            header: msg::Header {
                stamp,
                frame_id: options.frame_id.clone(),
            },
            pose: msg::Pose {
                position: msg::Vector3 {
                    x: t.x,
                    y: t.y,
                    z: t.z,
                },
                orientation: msg::Quaternion {
                    x: q[0],
                    y: q[1],
                    z: q[2],
                    w: q[3],
                },
            },
        };
        let data = msg::encode(&message).map_err(|e| MotionError::Io(std::io::Error::other(e)))?;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: k as u32,
            log_time: ns as u64,
            publish_time: ns as u64,
        };
        writer
            .write_to_known_channel(&header, &data)
            .map_err(write_error)?;
    }
    writer.finish().map_err(write_error)?;
    out.write_all(&writer.into_inner().into_inner())?;
    Ok(())
}
