//! Bags written in the tests: rosbag2 `.db3` files with rosbag2's own schema (by
//! SQLite), and ROS 1 bags of format 2.0 (a small writer of its records).

use std::io::Write;
use std::path::Path;

use super::msg::MessageType;

/// A topic to write: name, type name, definition text, serialised messages.
pub struct Written {
    pub name: &'static str,
    pub message_type: String,
    pub definition: String,
    pub messages: Vec<Vec<u8>>,
}

/// The tables rosbag2 (Jazzy) creates for its sqlite3 storage.
const DB3_SCHEMA: &str = "
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL,
    type_description_hash TEXT NOT NULL);
CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL,
    encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL,
    type_description_hash TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
    timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
INSERT INTO schema VALUES (4, 'jazzy');
";

/// Writes a `.db3` bag at `path`: each topic's messages, recording times 5 + 10k + t
/// (not the stamps); `definitions` false leaves `message_definitions` out, as rosbag2
/// before Iron did.
pub fn db3(path: &Path, topics: &[Written], definitions: bool) {
    let db = rusqlite::Connection::open(path).unwrap();
    db.execute_batch(DB3_SCHEMA).unwrap();
    if !definitions {
        db.execute_batch("DROP TABLE message_definitions").unwrap();
    }
    for (t, topic) in topics.iter().enumerate() {
        db.execute(
            "INSERT INTO topics VALUES (?1, ?2, ?3, 'cdr', '', '')",
            rusqlite::params![t as i64 + 1, topic.name, topic.message_type],
        )
        .unwrap();
        if definitions {
            db.execute(
                "INSERT INTO message_definitions (topic_type, encoding, encoded_message_definition, type_description_hash) VALUES (?1, 'ros2msg', ?2, '')",
                rusqlite::params![topic.message_type, topic.definition],
            )
            .unwrap();
        }
        for (k, data) in topic.messages.iter().enumerate() {
            db.execute(
                "INSERT INTO messages (topic_id, timestamp, data) VALUES (?1, ?2, ?3)",
                rusqlite::params![t as i64 + 1, 5 + (k * 10 + t) as i64, data],
            )
            .unwrap();
        }
    }
}

/// A ROS 1 chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    None,
    Bz2,
    /// The LZ4 frame format, as roslz4 writes it.
    Lz4,
}

fn field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
    out.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
    out.extend_from_slice(name.as_bytes());
    out.push(b'=');
    out.extend_from_slice(value);
}

fn record(out: &mut Vec<u8>, header: &[(&str, Vec<u8>)], data: &[u8]) {
    let mut h = Vec::new();
    for (name, value) in header {
        field(&mut h, name, value);
    }
    out.extend_from_slice(&(h.len() as u32).to_le_bytes());
    out.extend_from_slice(&h);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

fn time(ns: u64) -> Vec<u8> {
    let mut t = ((ns / 1_000_000_000) as u32).to_le_bytes().to_vec();
    t.extend_from_slice(&((ns % 1_000_000_000) as u32).to_le_bytes());
    t
}

fn connection(out: &mut Vec<u8>, id: u32, topic: &Written) {
    let mut data = Vec::new();
    field(&mut data, "topic", topic.name.as_bytes());
    field(&mut data, "type", topic.message_type.as_bytes());
    // not checked by the reader: any 32 hex digits
    field(&mut data, "md5sum", b"0123456789abcdef0123456789abcdef");
    field(&mut data, "message_definition", topic.definition.as_bytes());
    record(
        out,
        &[
            ("op", vec![0x07]),
            ("conn", id.to_le_bytes().to_vec()),
            ("topic", topic.name.as_bytes().to_vec()),
        ],
        &data,
    );
}

/// A ROS 1 bag (format 2.0) of `topics` in one chunk per topic, compressed as given,
/// with its index; recording times 5 + 10k + t ns.
pub fn ros1(topics: &[Written], compression: Compression) -> Vec<u8> {
    let mut chunks = Vec::new();
    let mut infos = Vec::new();
    let start = b"#ROSBAG V2.0\n".len() + 4096;
    for (t, topic) in topics.iter().enumerate() {
        let id = t as u32;
        let mut inner = Vec::new();
        connection(&mut inner, id, topic);
        let mut index = Vec::new();
        for (k, data) in topic.messages.iter().enumerate() {
            let at = 5 + (k * 10 + t) as u64;
            index.extend_from_slice(&time(at));
            index.extend_from_slice(&(inner.len() as u32).to_le_bytes());
            record(
                &mut inner,
                &[
                    ("op", vec![0x02]),
                    ("conn", id.to_le_bytes().to_vec()),
                    ("time", time(at)),
                ],
                data,
            );
        }
        let (name, packed): (&[u8], Vec<u8>) = match compression {
            Compression::None => (b"none", inner.clone()),
            Compression::Bz2 => {
                let mut e = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::best());
                e.write_all(&inner).unwrap();
                (b"bz2", e.finish().unwrap())
            }
            Compression::Lz4 => {
                let mut e = lz4::EncoderBuilder::new().build(Vec::new()).unwrap();
                e.write_all(&inner).unwrap();
                let (packed, result) = e.finish();
                result.unwrap();
                (b"lz4", packed)
            }
        };
        let chunk_pos = (start + chunks.len()) as u64;
        record(
            &mut chunks,
            &[
                ("op", vec![0x05]),
                ("compression", name.to_vec()),
                ("size", (inner.len() as u32).to_le_bytes().to_vec()),
            ],
            &packed,
        );
        let count = topic.messages.len() as u32;
        record(
            &mut chunks,
            &[
                ("op", vec![0x04]),
                ("ver", 1u32.to_le_bytes().to_vec()),
                ("conn", id.to_le_bytes().to_vec()),
                ("count", count.to_le_bytes().to_vec()),
            ],
            &index,
        );
        let last = 5 + (topic.messages.len().saturating_sub(1) * 10 + t) as u64;
        infos.push((chunk_pos, id, count, 5 + t as u64, last));
    }
    let index_pos = (start + chunks.len()) as u64;
    let mut out = b"#ROSBAG V2.0\n".to_vec();
    let mut header = Vec::new();
    field(&mut header, "op", &[0x03]);
    field(&mut header, "index_pos", &index_pos.to_le_bytes());
    field(
        &mut header,
        "conn_count",
        &(topics.len() as u32).to_le_bytes(),
    );
    field(
        &mut header,
        "chunk_count",
        &(topics.len() as u32).to_le_bytes(),
    );
    // rosbag pads the bag header record to 4096 bytes, to rewrite it in place
    let padding = 4096 - 8 - header.len();
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(padding as u32).to_le_bytes());
    out.extend(std::iter::repeat_n(b' ', padding));
    out.extend_from_slice(&chunks);
    for (t, topic) in topics.iter().enumerate() {
        connection(&mut out, t as u32, topic);
    }
    for (chunk_pos, id, count, first, last) in infos {
        let mut data = id.to_le_bytes().to_vec();
        data.extend_from_slice(&count.to_le_bytes());
        record(
            &mut out,
            &[
                ("op", vec![0x06]),
                ("ver", 1u32.to_le_bytes().to_vec()),
                ("chunk_pos", chunk_pos.to_le_bytes().to_vec()),
                ("start_time", time(first)),
                ("end_time", time(last)),
                ("count", 1u32.to_le_bytes().to_vec()),
            ],
            &data,
        );
    }
    out
}

/// The ROS 1 type name of `kind`, `pkg/Name`.
pub fn ros1_name(kind: MessageType) -> String {
    kind.name().replace("/msg/", "/")
}
