//! rosbag2's sqlite3 storage: a `.db3` file, tables `topics(id, name, type,
//! serialization_format, ...)` and `messages(id, topic_id, timestamp, data)`, the data
//! CDR as in MCAP; bags from Iron on add `message_definitions(topic_type, encoding,
//! encoded_message_definition, ...)`, checked as MCAP's schemas are. Without it, the
//! type name alone decides. Read with SQLite itself (`rusqlite`), read-only and
//! immutable: the bag is never written, no journal or WAL file is left beside it.

use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::path::Path;

use motion_core::{BagProblem, InputFormat, MotionError};
use rusqlite::{Connection, OpenFlags};

use super::{Channel, Container, MessageType, RawMessage, Schema, Topic};
use crate::Trajectory;

/// The first 16 bytes of every SQLite database.
pub const DB3_MAGIC: &[u8] = b"SQLite format 3\0";

/// Whether `bytes` start as a SQLite database (a `.db3` bag) does.
pub fn is_db3(bytes: &[u8]) -> bool {
    bytes.starts_with(DB3_MAGIC)
}

/// What a file that does not start with [`DB3_MAGIC`] is.
pub(crate) const WRONG_MAGIC: BagProblem = BagProblem::WrongMagic {
    format: "rosbag2 .db3 (SQLite) bag",
    magic: "SQLite format 3\\0",
};

fn sqlite(e: rusqlite::Error) -> MotionError {
    MotionError::Bag(BagProblem::Db3 {
        message: e.to_string(),
    })
}

/// A `.db3` bag, open read-only.
pub(crate) struct Db3 {
    db: Connection,
}

/// The `file:` URI SQLite opens `path` by, `immutable=1`: it neither locks the file
/// nor looks for (or creates) a journal or WAL beside it.
fn uri(path: &Path) -> Result<String, MotionError> {
    let absolute = std::path::absolute(path)?;
    let mut out = String::from("file:");
    for c in absolute.to_string_lossy().chars() {
        match c {
            '%' => out.push_str("%25"),
            '?' => out.push_str("%3f"),
            '#' => out.push_str("%23"),
            c => out.push(c),
        }
    }
    out.push_str("?immutable=1");
    Ok(out)
}

impl Db3 {
    /// Opens the bag at `path`: a SQLite file with rosbag2's `topics` and `messages`.
    pub(crate) fn open(path: &Path) -> Result<Self, MotionError> {
        let mut head = Vec::with_capacity(DB3_MAGIC.len());
        std::fs::File::open(path)?
            .take(DB3_MAGIC.len() as u64)
            .read_to_end(&mut head)?;
        if !is_db3(&head) {
            return Err(MotionError::Bag(WRONG_MAGIC));
        }
        let flags = OpenFlags::SQLITE_OPEN_READ_ONLY
            | OpenFlags::SQLITE_OPEN_URI
            | OpenFlags::SQLITE_OPEN_NO_MUTEX;
        let db = Connection::open_with_flags(uri(path)?, flags).map_err(sqlite)?;
        let bag = Self { db };
        let tables = bag.tables()?;
        for missing in ["topics", "messages"] {
            if !tables.iter().any(|t| t == missing) {
                return Err(MotionError::Bag(BagProblem::NotDb3Bag {
                    missing,
                    tables: if tables.is_empty() {
                        "(none)".into()
                    } else {
                        tables.join(", ")
                    },
                }));
            }
        }
        Ok(bag)
    }

    fn tables(&self) -> Result<Vec<String>, MotionError> {
        let mut query = self
            .db
            .prepare("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")
            .map_err(sqlite)?;
        query
            .query_map([], |row| row.get::<_, String>(0))
            .map_err(sqlite)?
            .collect::<Result<_, _>>()
            .map_err(sqlite)
    }

    /// Each type's definition (encoding, text), from `message_definitions` when the
    /// bag has it.
    fn definitions(&self) -> Result<HashMap<String, Schema>, MotionError> {
        if !self.tables()?.iter().any(|t| t == "message_definitions") {
            return Ok(HashMap::new());
        }
        let mut query = self
            .db
            .prepare(
                "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions",
            )
            .map_err(sqlite)?;
        let rows = query
            .query_map([], |row| {
                Ok((
                    row.get::<_, String>(0)?,
                    Schema {
                        encoding: row.get(1)?,
                        text: row.get::<_, String>(2)?.into_bytes(),
                    },
                ))
            })
            .map_err(sqlite)?;
        rows.collect::<Result<_, _>>().map_err(sqlite)
    }
}

impl Container for Db3 {
    fn format(&self) -> InputFormat {
        InputFormat::Rosbag2
    }

    fn channels(&self) -> Result<Vec<Channel>, MotionError> {
        let definitions = self.definitions()?;
        let mut query = self
            .db
            .prepare(
                "SELECT t.name, t.type, t.serialization_format, COUNT(m.id) \
                 FROM topics AS t JOIN messages AS m ON m.topic_id = t.id GROUP BY t.id",
            )
            .map_err(sqlite)?;
        let rows = query
            .query_map([], |row| {
                Ok((
                    row.get::<_, String>(0)?,
                    row.get::<_, String>(1)?,
                    row.get::<_, String>(2)?,
                    row.get::<_, i64>(3)?,
                ))
            })
            .map_err(sqlite)?;
        let mut by_name: BTreeMap<String, Channel> = BTreeMap::new();
        for row in rows {
            let (name, message_type, encoding, count) = row.map_err(sqlite)?;
            let entry = by_name.entry(name.clone()).or_insert_with(|| Channel {
                topic: Topic {
                    name,
                    poses: MessageType::from_name(&message_type),
                    message_type: message_type.clone(),
                    messages: 0,
                },
                message_encoding: encoding,
                schema: definitions
                    .get(&message_type)
                    .filter(|d| !d.text.is_empty())
                    .cloned(),
            });
            entry.topic.messages += u64::try_from(count).unwrap_or(0);
        }
        Ok(by_name.into_values().collect())
    }

    fn messages(
        &self,
        topics: &[&str],
        each: &mut dyn FnMut(RawMessage<'_>) -> Result<(), MotionError>,
    ) -> Result<(), MotionError> {
        // rosbag2 plays a bag in recording-time order; only the topics asked for are
        // read (a bag's images or point clouds stay on disk)
        let marks = vec!["?"; topics.len()].join(", ");
        let mut query = self
            .db
            .prepare(&format!(
                "SELECT t.name, m.timestamp, m.data FROM messages AS m \
                 JOIN topics AS t ON m.topic_id = t.id WHERE t.name IN ({marks}) \
                 ORDER BY m.timestamp, m.id"
            ))
            .map_err(sqlite)?;
        let mut rows = query
            .query(rusqlite::params_from_iter(topics))
            .map_err(sqlite)?;
        while let Some(row) = rows.next().map_err(sqlite)? {
            let name: String = row.get(0).map_err(sqlite)?;
            let log_time: i64 = row.get(1).map_err(sqlite)?;
            let data: Vec<u8> = row.get(2).map_err(sqlite)?;
            each(RawMessage {
                topic: &name,
                log_time: u64::try_from(log_time).unwrap_or(0),
                data: &data,
            })?;
        }
        Ok(())
    }
}

/// Every topic of the `.db3` bag at `path` that has messages, in name order.
///
/// # Errors
/// [`BagProblem::Db3`] for a file SQLite cannot read, [`BagProblem::NotDb3Bag`] for a
/// database without rosbag2's tables.
pub fn db3_topics(path: &Path) -> Result<Vec<Topic>, MotionError> {
    super::topics(&Db3::open(path)?)
}

/// Reads the poses of one topic of the `.db3` bag at `path`, as
/// [`read_mcap`](super::read_mcap) does (the topic rule, stamps, checks).
///
/// # Errors
/// As [`db3_topics`], and as [`read_mcap`](super::read_mcap) for its topic and messages.
pub fn read_db3(path: &Path, topic: Option<&str>) -> Result<Trajectory, MotionError> {
    super::read_bag(&Db3::open(path)?, topic)
}
