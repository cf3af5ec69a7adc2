//! MCAP files, ROS 2's default bag format (and a container for ROS 1 messages too),
//! read with Foxglove's `mcap` crate, and written from poses.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Cursor, Write};

use mcap::McapError;
use mcap::read::ChannelAccumulator;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use motion_core::{BagProblem, InputFormat, MotionError, Pose};

use super::{
    Channel, Container, MessageType, RawMessage, Schema, TfLink, Timestamps, Topic, msg, schema,
};
use crate::{ReadOptions, Trajectory};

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
/// and bytes, borrowed from the reader (nothing is copied: a tenth of the time of a
/// large bag). Chunks are decompressed and their CRCs checked, record lengths bounded
/// (mcap's own message stream sets no bound, and allocates what a damaged length
/// says). Stops at the first error, the file's or `f`'s.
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

/// A topic of no messages yet, from its channel; a channel without a schema is
/// checked as one of no encoding.
fn channel_of(c: &mcap::Channel) -> Channel {
    let (message_type, schema) = match &c.schema {
        Some(s) => (
            s.name.clone(),
            Schema {
                encoding: s.encoding.clone(),
                text: s.data.to_vec(),
            },
        ),
        None => (String::new(), Schema::default()),
    };
    Channel {
        topic: Topic {
            name: c.topic.clone(),
            poses: MessageType::from_name(&message_type),
            message_type,
            messages: 0,
        },
        message_encoding: c.message_encoding.clone(),
        schema: Some(schema),
    }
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

/// An MCAP file in memory, as a bag.
pub(crate) struct McapFile<'a> {
    bytes: Cow<'a, [u8]>,
}

impl<'a> McapFile<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes: Cow::Borrowed(bytes),
        }
    }

    pub(crate) fn owned(bytes: Vec<u8>) -> McapFile<'static> {
        McapFile {
            bytes: Cow::Owned(bytes),
        }
    }
}

impl Container for McapFile<'_> {
    fn format(&self) -> InputFormat {
        InputFormat::Mcap
    }

    /// The topics, by name, merged over channels of one name: every message visited
    /// (and its chunk's CRC checked).
    fn channels(&self) -> Result<Vec<Channel>, MotionError> {
        let mut by_name: BTreeMap<String, Channel> = BTreeMap::new();
        for_each_message(&self.bytes, |c, _, _| {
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

    /// From the summary when the file has one, else by a pass over the messages.
    fn channels_to_read(&self) -> Result<Vec<Channel>, MotionError> {
        if !is_mcap(&self.bytes) {
            return Err(MotionError::Bag(BagProblem::BadMagic));
        }
        match summary_channels(&self.bytes) {
            Some(c) => Ok(c),
            None => self.channels(),
        }
    }

    fn messages(
        &self,
        topics: &[&str],
        each: &mut dyn FnMut(RawMessage<'_>) -> Result<(), MotionError>,
    ) -> Result<(), MotionError> {
        for_each_message(&self.bytes, |channel, log_time, data| {
            if !topics.contains(&channel.topic.as_str()) {
                return Ok(());
            }
            each(RawMessage {
                topic: &channel.topic,
                log_time,
                data,
            })
        })
    }
}

/// Every topic of an MCAP file that has messages, in name order, with its type and
/// message count.
///
/// # Errors
/// [`MotionError::Bag`] for a file that is not MCAP or cannot be read.
pub fn mcap_topics(bytes: &[u8]) -> Result<Vec<Topic>, MotionError> {
    super::topics(&McapFile::new(bytes))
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
    super::read_bag(&McapFile::new(bytes), topic)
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
    super::read_bag_with(&McapFile::new(bytes), options)
}

/// The links of an MCAP file's `/tf` and `/tf_static` (none without them, or when
/// they are not `tf2_msgs/msg/TFMessage`), by parent then child.
///
/// # Errors
/// [`MotionError::Bag`] for a file that cannot be read or a transform that does not
/// decode.
pub fn mcap_tf_links(bytes: &[u8]) -> Result<Vec<TfLink>, MotionError> {
    super::tf_links(&McapFile::new(bytes))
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
