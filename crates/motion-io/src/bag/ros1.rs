//! ROS 1 bags, format 2.0: records of `len name=value` header fields and data, the
//! messages and connections in chunks (uncompressed, bz2 or lz4), an index after them.
//! Read with the `rosbag` crate; each connection's `message_definition` is checked as
//! an MCAP schema is (`ros1msg`), its messages decoded in ROS 1's serialisation.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use motion_core::{BagProblem, InputFormat, MotionError};
use rosbag::{ChunkRecord, IndexRecord, MessageRecord, RosBag};

use super::{Channel, Container, MessageType, RawMessage, Schema, Topic};
use crate::Trajectory;

/// The first bytes of every ROS 1 bag of format 2.0.
pub const ROS1_MAGIC: &[u8] = b"#ROSBAG V2.0\n";

/// Whether `bytes` start as a ROS 1 bag (format 2.0) does.
pub fn is_ros1(bytes: &[u8]) -> bool {
    bytes.starts_with(ROS1_MAGIC)
}

/// `rosbag`'s error at `place`, a read past the end said as a cut file.
fn rosbag_error(place: impl Into<String>, e: rosbag::Error, length: u64) -> MotionError {
    match e {
        rosbag::Error::OutOfBounds => problem(
            place,
            format!("it runs past the file's end at byte {length}: the file is truncated"),
        ),
        e => problem(place, e),
    }
}

/// What a file that does not start with [`ROS1_MAGIC`] is.
pub(crate) const WRONG_MAGIC: BagProblem = BagProblem::WrongMagic {
    format: "ROS 1 bag",
    magic: "#ROSBAG V2.0\\n",
};

fn problem(place: impl Into<String>, message: impl ToString) -> MotionError {
    let message = message.to_string();
    let message = message.strip_prefix("rosbag::Error: ").unwrap_or(&message);
    MotionError::Bag(BagProblem::Ros1 {
        place: place.into(),
        message: message.to_string(),
    })
}

/// Checks the bag header record that `rosbag` trusts: its `index_pos` must lie between
/// the header's end and the file's (an interrupted recording leaves 0, a cut file a
/// position past its end). Gives the file's length.
fn check_header(path: &Path) -> Result<u64, MotionError> {
    let mut file = File::open(path)?;
    let length = file.metadata()?.len();
    let header = "the bag header";
    let mut read = |n: usize| -> Result<Vec<u8>, MotionError> {
        let mut buf = vec![0; n];
        file.read_exact(&mut buf).map_err(|_| {
            problem(
                header,
                format!("the file ends at byte {length}: it is truncated"),
            )
        })?;
        Ok(buf)
    };
    if read(ROS1_MAGIC.len())? != ROS1_MAGIC {
        return Err(MotionError::Bag(WRONG_MAGIC));
    }
    let u32_at = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize;
    let header_len = u32_at(&read(4)?);
    if header_len as u64 > length {
        return Err(problem(
            header,
            format!("its length {header_len} is beyond the file's end"),
        ));
    }
    let fields = read(header_len)?;
    let data_len = u32_at(&read(4)?);
    let start = (ROS1_MAGIC.len() + 8 + header_len + data_len) as u64;
    let index_pos = header_field(&fields, b"index_pos")
        .and_then(|v| <[u8; 8]>::try_from(v).ok())
        .map(u64::from_le_bytes);
    let Some(index_pos) = index_pos else {
        return Err(problem(header, "it has no index_pos field"));
    };
    let reindex =
        "the recording was interrupted or the file cut short: `rosbag reindex` repairs it";
    if index_pos < start {
        return Err(MotionError::Bag(BagProblem::Ros1Index {
            index_pos,
            why: format!("the chunks start at byte {start}"),
            advice: reindex,
        }));
    }
    if index_pos > length {
        return Err(MotionError::Bag(BagProblem::Ros1Index {
            index_pos,
            why: format!("the file ends at byte {length}"),
            advice: reindex,
        }));
    }
    check_chunk_sizes(file, start, index_pos)?;
    Ok(length)
}

/// The most a chunk may hold decompressed: far above what rosbag writes (768 KiB by
/// default), and a bound on what a damaged `size` makes `rosbag` allocate up front.
const MAX_CHUNK: u64 = 1 << 30;

/// The value of header field `name` in a record header's fields.
fn header_field<'a>(mut fields: &'a [u8], name: &[u8]) -> Option<&'a [u8]> {
    while fields.len() >= 4 {
        let n = u32::from_le_bytes([fields[0], fields[1], fields[2], fields[3]]) as usize;
        let field = fields.get(4..4 + n)?;
        if let Some(value) = field.strip_prefix(name).and_then(|v| v.strip_prefix(b"=")) {
            return Some(value);
        }
        fields = &fields[4 + n..];
    }
    None
}

/// Walks the records between the bag header and the index (seeking over their data)
/// and checks each chunk's decompressed `size` against [`MAX_CHUNK`]; reading the
/// records themselves is `rosbag`'s.
fn check_chunk_sizes(file: File, start: u64, index_pos: u64) -> Result<(), MotionError> {
    let mut file = std::io::BufReader::new(file);
    let mut at = start;
    file.seek(SeekFrom::Start(start))?;
    let u32_next = |file: &mut std::io::BufReader<File>| -> Option<u32> {
        let mut b = [0; 4];
        file.read_exact(&mut b).ok()?;
        Some(u32::from_le_bytes(b))
    };
    // a record that does not fit is rosbag's to report, with its own message
    while at + 8 <= index_pos {
        let Some(header_len) = u32_next(&mut file) else {
            break;
        };
        if at + 4 + u64::from(header_len) + 4 > index_pos {
            break;
        }
        let mut header = vec![0; header_len as usize];
        file.read_exact(&mut header)?;
        let Some(data_len) = u32_next(&mut file) else {
            break;
        };
        if header_field(&header, b"op") == Some(&[0x05])
            && let Some(size) = header_field(&header, b"size")
            && let Ok(size) = <[u8; 4]>::try_from(size)
            && u64::from(u32::from_le_bytes(size)) > MAX_CHUNK
        {
            return Err(problem(
                format!("the chunk at byte {at}"),
                format!(
                    "it claims {} bytes decompressed; chunks are read up to {MAX_CHUNK} bytes",
                    u32::from_le_bytes(size)
                ),
            ));
        }
        file.seek_relative(i64::from(data_len))?;
        at += 8 + u64::from(header_len) + u64::from(data_len);
    }
    Ok(())
}

/// One connection: its topic, type and definition.
struct Connection {
    topic: String,
    message_type: String,
    definition: String,
}

/// What [`Ros1::each`] calls with each message: its connection, time and data.
type EachMessage<'a> = dyn FnMut(&Connection, u64, &[u8]) -> Result<(), MotionError> + 'a;

/// A ROS 1 bag, open (memory-mapped by `rosbag`).
pub(crate) struct Ros1 {
    bag: RosBag,
    /// The file's length in bytes.
    length: u64,
    /// The byte offset of each chunk, from the index, to say where a chunk fails.
    chunk_pos: Vec<u64>,
    /// The connections the index lists, by id.
    connections: HashMap<u32, Connection>,
}

impl Ros1 {
    pub(crate) fn open(path: &Path) -> Result<Self, MotionError> {
        let length = check_header(path)?;
        let bag = RosBag::new(path).map_err(|e| problem("the bag header", e))?;
        let mut chunk_pos = Vec::new();
        let mut connections = HashMap::new();
        for (k, record) in bag.index_records().enumerate() {
            match record.map_err(|e| rosbag_error(format!("index record {k}"), e, length))? {
                IndexRecord::ChunkInfo(info) => chunk_pos.push(info.chunk_pos),
                IndexRecord::Connection(c) => {
                    connections.insert(c.id, connection(&c));
                }
                IndexRecord::IndexData(_) => {}
            }
        }
        Ok(Self {
            bag,
            length,
            chunk_pos,
            connections,
        })
    }

    fn place(&self, chunk: usize) -> String {
        match self.chunk_pos.get(chunk) {
            Some(pos) => format!("chunk {chunk} (at byte {pos})"),
            None => format!("chunk {chunk}"),
        }
    }

    /// Calls `each` with every message record and its connection, in file order.
    fn each(&self, each: &mut EachMessage<'_>) -> Result<(), MotionError> {
        let mut connections: HashMap<u32, Connection> = HashMap::new();
        let mut chunk = 0;
        for record in self.bag.chunk_records() {
            let record = record.map_err(|e| rosbag_error(self.place(chunk), e, self.length))?;
            let ChunkRecord::Chunk(c) = record else {
                continue;
            };
            for (k, message) in c.messages().enumerate() {
                let in_chunk = |e| {
                    let place = format!("{}, record {k}", self.place(chunk));
                    rosbag_error(place, e, self.length)
                };
                match message.map_err(in_chunk)? {
                    MessageRecord::Connection(c) => {
                        connections.insert(c.id, connection(&c));
                    }
                    MessageRecord::MessageData(m) => {
                        let Some(c) = connections
                            .get(&m.conn_id)
                            .or_else(|| self.connections.get(&m.conn_id))
                        else {
                            let why = format!(
                                "a message of connection {}, which no connection record defines",
                                m.conn_id
                            );
                            return Err(problem(format!("{}, record {k}", self.place(chunk)), why));
                        };
                        each(c, m.time, m.data)?;
                    }
                }
            }
            chunk += 1;
        }
        Ok(())
    }
}

fn connection(c: &rosbag::record_types::Connection<'_>) -> Connection {
    Connection {
        topic: c.topic.to_string(),
        message_type: c.tp.to_string(),
        definition: c.message_definition.to_string(),
    }
}

impl Container for Ros1 {
    fn format(&self) -> InputFormat {
        InputFormat::Rosbag1
    }

    fn channels(&self) -> Result<Vec<Channel>, MotionError> {
        let mut by_name: BTreeMap<String, Channel> = BTreeMap::new();
        self.each(&mut |c, _, _| {
            let entry = by_name.entry(c.topic.clone()).or_insert_with(|| Channel {
                topic: Topic {
                    name: c.topic.clone(),
                    message_type: c.message_type.clone(),
                    messages: 0,
                    poses: MessageType::from_name(&c.message_type),
                },
                message_encoding: "ros1".into(),
                schema: Some(Schema {
                    encoding: "ros1msg".into(),
                    text: c.definition.clone().into_bytes(),
                }),
            });
            entry.topic.messages += 1;
            Ok(())
        })?;
        Ok(by_name.into_values().collect())
    }

    fn messages(
        &self,
        topics: &[&str],
        each: &mut dyn FnMut(RawMessage<'_>) -> Result<(), MotionError>,
    ) -> Result<(), MotionError> {
        self.each(&mut |c, time, data| {
            if !topics.contains(&c.topic.as_str()) {
                return Ok(());
            }
            each(RawMessage {
                topic: &c.topic,
                log_time: time,
                data,
            })
        })
    }
}

/// Every topic of the ROS 1 bag at `path` that has messages, in name order.
///
/// # Errors
/// [`BagProblem::WrongMagic`] for a file that is not a ROS 1 bag of format 2.0,
/// [`BagProblem::Ros1Index`] for one cut short or never indexed, [`BagProblem::Ros1`]
/// naming the record (and chunk's byte offset) that cannot be read.
pub fn ros1_topics(path: &Path) -> Result<Vec<Topic>, MotionError> {
    super::topics(&Ros1::open(path)?)
}

/// Reads the poses of one topic of the ROS 1 bag at `path`, as
/// [`read_mcap`](super::read_mcap) does (the topic rule, stamps, checks).
///
/// # Errors
/// As [`ros1_topics`], and as [`read_mcap`](super::read_mcap) for its topic and messages.
pub fn read_ros1(path: &Path, topic: Option<&str>) -> Result<Trajectory, MotionError> {
    super::read_bag(&Ros1::open(path)?, topic)
}
