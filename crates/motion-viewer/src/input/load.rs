//! Reading pose files, in every format the CLI reads, off the UI thread; for bags,
//! the topics of poses they hold and the one chosen.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, Sender};
use std::thread;

use motion_core::InputFormat;
use motion_io::bag::MCAP_MAGIC;
use motion_io::{ReadOptions, Topic, Trajectory, parse_poses, path_topics, read_path};

use crate::app::state::Source;
use crate::error::ViewerError;

/// Reads poses from `path`, their format detected; the message names the file and,
/// for bad content, the line and column.
///
/// # Errors
/// As [`load_path_as`].
pub fn load_path(path: &Path) -> Result<Trajectory, ViewerError> {
    load_path_as(path, None)
}

/// Reads poses from `path` in `format`, detected when `None`, as [`load_path`] does.
///
/// # Errors
/// [`ViewerError::Open`] when the file cannot be opened, [`ViewerError::Read`] when
/// its content is not poses (in `format`, when given).
pub fn load_path_as(path: &Path, format: Option<InputFormat>) -> Result<Trajectory, ViewerError> {
    load_path_with(path, &ReadOptions::new().format(format))
}

/// Reads poses from `path` as `options` say: the format (detected when `None`) and a
/// bag's topic (its only topic of poses when `None`).
///
/// # Errors
/// As [`load_path_as`]; a bag with several topics of poses and none chosen is a
/// [`ViewerError::Read`] listing them ([`bag_topics`] lists them for a chooser).
pub fn load_path_with(path: &Path, options: &ReadOptions) -> Result<Trajectory, ViewerError> {
    let name = || path.display().to_string();
    let read = |error| ViewerError::Read {
        name: name(),
        error,
    };
    if is_bag_dir(path) {
        return read_path(path, options).map_err(read);
    }
    let file = File::open(path).map_err(|error| ViewerError::Open {
        name: name(),
        error,
    })?;
    motion_io::read_poses_with(BufReader::new(file), options).map_err(read)
}

/// Whether `path` is a ROS 2 bag directory.
fn is_bag_dir(path: &Path) -> bool {
    path.join("metadata.yaml").is_file()
}

/// Whether `path` is an MCAP file, by its first bytes (a text file is not read further).
fn is_mcap_file(path: &Path) -> bool {
    let mut magic = [0u8; MCAP_MAGIC.len()];
    File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .is_ok_and(|()| magic == MCAP_MAGIC)
}

/// The topics of poses of the bag at `path` (an MCAP file or a ROS 2 bag directory), in
/// name order; `None` for any other file, or a bag whose topics cannot be read (reading
/// its poses says why).
pub fn bag_topics(path: &Path) -> Option<Vec<Topic>> {
    if !is_bag_dir(path) && !is_mcap_file(path) {
        return None;
    }
    let topics = path_topics(path).ok()??;
    Some(topics.into_iter().filter(|t| t.poses.is_some()).collect())
}

/// Reads poses from bytes named `name`.
///
/// # Errors
/// [`ViewerError::Read`] when the bytes are not poses.
pub fn load_bytes(name: &str, bytes: &[u8]) -> Result<Trajectory, ViewerError> {
    parse_poses(bytes, None).map_err(|error| ViewerError::Read {
        name: name.to_owned(),
        error,
    })
}

/// What to read.
#[derive(Debug, Clone)]
pub enum Request {
    /// A file.
    Path(PathBuf),
    /// Dropped bytes and their name.
    Bytes(String, std::sync::Arc<[u8]>),
}

/// A finished read.
#[derive(Debug)]
pub struct Loaded {
    /// The request's number; only the newest is used.
    pub id: u64,
    /// Where the poses came from.
    pub source: Source,
    /// Whether this was a reload of the file already shown.
    pub reload: bool,
    /// The poses, or why not.
    pub result: Result<Trajectory, ViewerError>,
    /// The topics of poses, when the file read is a bag.
    pub topics: Option<Vec<Topic>>,
}

/// The topics of poses of a bag last read, and the one chosen for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagTopics {
    /// The bag.
    pub path: PathBuf,
    /// Its topics that carry poses, in name order.
    pub topics: Vec<Topic>,
    /// The topic read, when one was chosen (none: the bag's only topic of poses).
    pub chosen: Option<String>,
}

/// Reads files on short-lived threads and hands the results back through a channel.
#[derive(Debug)]
pub struct Loader {
    send: Sender<Loaded>,
    receive: Receiver<Loaded>,
    next_id: u64,
    /// The newest request not yet answered.
    pub pending: Option<u64>,
    /// A file and the format to read it in (`--input-format` with its FILE): used
    /// whenever that path is read, at the start and on reloads; other files are
    /// detected.
    pub file_format: Option<(PathBuf, InputFormat)>,
    /// A bag and the topic to read from it (`--topic` with its FILE, or chosen): used
    /// whenever that path is read; other bags give their only topic of poses.
    pub topic: Option<(PathBuf, String)>,
    /// The topics of poses of the last file read (or tried), when it was a bag.
    pub bag: Option<BagTopics>,
}

impl Default for Loader {
    fn default() -> Self {
        let (send, receive) = mpsc::channel();
        Self {
            send,
            receive,
            next_id: 0,
            pending: None,
            file_format: None,
            topic: None,
            bag: None,
        }
    }
}

impl Loader {
    /// Starts reading; `wake` is called when done.
    pub fn start(&mut self, request: Request, reload: bool, wake: impl Fn() + Send + 'static) {
        self.next_id += 1;
        let id = self.next_id;
        self.pending = Some(id);
        let send = self.send.clone();
        let format = match (&request, &self.file_format) {
            (Request::Path(path), Some((file, format))) if path == file => Some(*format),
            _ => None,
        };
        let topic = match (&request, &self.topic) {
            (Request::Path(path), Some((file, topic))) if path == file => Some(topic.clone()),
            _ => None,
        };
        let work = move || {
            let (source, result, topics) = match request {
                Request::Path(path) => {
                    let options = ReadOptions::new().format(format).topic(topic);
                    let result = load_path_with(&path, &options);
                    let topics = bag_topics(&path);
                    (Source::File(path), result, topics)
                }
                Request::Bytes(name, bytes) => {
                    let result = load_bytes(&name, &bytes);
                    (Source::Dropped(name), result, None)
                }
            };
            let _ = send.send(Loaded {
                id,
                source,
                reload,
                result,
                topics,
            });
            wake();
        };
        if let Err(e) = thread::Builder::new()
            .name("motion-viewer load".to_owned())
            .spawn(work)
        {
            let _ = self.send.send(Loaded {
                id,
                source: Source::Bundled,
                reload,
                result: Err(ViewerError::LoadThread(e)),
                topics: None,
            });
        }
    }

    /// The newest finished read, dropping older ones.
    pub fn poll(&mut self) -> Option<Loaded> {
        let mut newest = None;
        while let Ok(done) = self.receive.try_recv() {
            if Some(done.id) == self.pending {
                self.pending = None;
                self.note_topics(&done);
                newest = Some(done);
            }
        }
        newest
    }

    /// Keeps the topics of a finished read of a bag (or forgets them for another file).
    fn note_topics(&mut self, done: &Loaded) {
        let (Source::File(path), Some(topics)) = (&done.source, &done.topics) else {
            self.bag = None;
            return;
        };
        let chosen = self
            .topic
            .as_ref()
            .filter(|(file, _)| file == path)
            .map(|(_, t)| t.clone());
        self.bag = Some(BagTopics {
            path: path.clone(),
            topics: topics.clone(),
            chosen,
        });
    }

    /// Waits up to `timeout` for the pending read (for tests and startup).
    pub fn wait(&mut self, timeout: std::time::Duration) -> Option<Loaded> {
        let deadline = std::time::Instant::now() + timeout;
        while self.pending.is_some() {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.receive.recv_timeout(left) {
                Ok(done) if Some(done.id) == self.pending => {
                    self.pending = None;
                    self.note_topics(&done);
                    return Some(done);
                }
                Ok(_) => {}
                Err(_) => return None,
            }
        }
        None
    }
}

/// Bags for tests: MCAP files of poses on several topics.
#[cfg(test)]
pub(crate) mod test_bags {
    use motion_core::Pose;
    use motion_io::{McapOptions, Timestamps, write_mcap};

    /// Pose `k` of topic `t`: at `(k, t, 0)`, turned `k / 10` rad about `z`.
    pub fn pose(t: usize, k: usize) -> Pose {
        let half = k as f64 / 20.0;
        Pose::try_from_xyzw([0., 0., half.sin(), half.cos()], [k as f64, t as f64, 0.]).unwrap()
    }

    /// One MCAP file with `count` poses ([`pose`]) on each of `topics`, stamped 0.1 s
    /// apart.
    pub fn bag(topics: &[&str], count: usize) -> Vec<u8> {
        let mut merged = mcap::Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
        for (t, name) in topics.iter().enumerate() {
            let poses: Vec<Pose> = (0..count).map(|k| pose(t, k)).collect();
            let ns = (0..count as i64).map(|k| 1_700_000_000_000_000_000 + k * 100_000_000);
            let options = McapOptions {
                topic: (*name).to_owned(),
                ..McapOptions::default()
            };
            let mut one = Vec::new();
            let stamps = Timestamps::from_nanoseconds(ns.collect());
            write_mcap(&poses, Some(&stamps), &options, &mut one).unwrap();
            // each file's one channel anew in the merged file (their ids collide)
            let mut channel = None;
            for message in mcap::MessageStream::new(&one).unwrap() {
                let m = message.unwrap();
                let id = *channel.get_or_insert_with(|| {
                    let s = m.channel.schema.as_ref().unwrap();
                    let schema = merged.add_schema(&s.name, &s.encoding, &s.data).unwrap();
                    let c = &m.channel;
                    merged
                        .add_channel(schema, &c.topic, &c.message_encoding, &c.metadata)
                        .unwrap()
                });
                let header = mcap::records::MessageHeader {
                    channel_id: id,
                    sequence: m.sequence,
                    log_time: m.log_time,
                    publish_time: m.publish_time,
                };
                merged.write_to_known_channel(&header, &m.data).unwrap();
            }
        }
        merged.finish().unwrap();
        merged.into_inner().into_inner()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_bag_lists_its_topics_of_poses_and_reads_the_one_chosen() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.mcap");
        std::fs::write(&path, test_bags::bag(&["/a", "/b"], 5)).unwrap();
        let topics = bag_topics(&path).unwrap();
        let names: Vec<&str> = topics.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["/a", "/b"]);
        assert_eq!(topics[1].messages, 5);
        // none chosen: the error lists the candidates
        let e = load_path(&path).unwrap_err().to_string();
        assert!(
            e.contains("several topics of poses") && e.contains("/b"),
            "{e}"
        );
        let mut loader = Loader {
            topic: Some((path.clone(), "/b".to_owned())),
            ..Loader::default()
        };
        loader.start(Request::Path(path.clone()), false, || {});
        let done = loader.wait(Duration::from_secs(10)).unwrap();
        let read = done.result.unwrap();
        assert_eq!(read.poses.len(), 5);
        assert!(read.poses[3].approx_eq(&test_bags::pose(1, 3), 1e-12));
        let bag = loader.bag.as_ref().unwrap();
        assert_eq!(
            (bag.path.as_path(), bag.chosen.as_deref()),
            (path.as_path(), Some("/b"))
        );
        // a text file has no topics, and the next read forgets the bag's
        let text = dir.path().join("poses.txt");
        std::fs::write(&text, crate::DEFAULT_POSES).unwrap();
        assert_eq!(bag_topics(&text), None);
        loader.start(Request::Path(text), false, || {});
        assert!(loader.wait(Duration::from_secs(10)).unwrap().result.is_ok());
        assert_eq!(loader.bag, None);
    }

    #[test]
    fn bad_content_names_file_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.txt");
        std::fs::write(&path, "0 0 0 1\n0 0 x 1\n").unwrap();
        let e = load_path(&path).unwrap_err().to_string();
        assert!(e.contains("bad.txt: line 2, column 5"), "{e}");
        let e = load_path(&dir.path().join("missing.txt")).unwrap_err();
        assert!(matches!(e, ViewerError::Open { .. }), "{e:?}");
        assert!(e.to_string().contains("missing.txt"), "{e}");
    }

    #[test]
    fn only_the_newest_request_is_answered() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.txt");
        std::fs::write(&a, crate::DEFAULT_POSES).unwrap();
        let mut loader = Loader::default();
        loader.start(Request::Path(dir.path().join("nope")), false, || {});
        loader.start(Request::Path(a.clone()), false, || {});
        let done = loader.wait(Duration::from_secs(10)).unwrap();
        assert_eq!(done.source, Source::File(a));
        assert_eq!(done.result.unwrap().poses.len(), 4);
        assert!(loader.pending.is_none());
    }

    #[test]
    fn the_file_given_a_format_is_read_in_it_and_others_are_detected() {
        let dir = tempfile::tempdir().unwrap();
        let kitti = dir.path().join("00.txt");
        std::fs::write(&kitti, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n").unwrap();
        let other = dir.path().join("other.txt");
        std::fs::write(&other, std::fs::read(&kitti).unwrap()).unwrap();
        let detected = load_path(&kitti).unwrap();
        assert_eq!(detected.format, InputFormat::Kitti);
        let e = load_path_as(&kitti, Some(InputFormat::Tum))
            .unwrap_err()
            .to_string();
        assert!(e.contains("00.txt: line 1"), "{e}");

        let mut loader = Loader {
            file_format: Some((kitti.clone(), InputFormat::Tum)),
            ..Loader::default()
        };
        for reload in [false, true] {
            loader.start(Request::Path(kitti.clone()), reload, || {});
            let done = loader.wait(Duration::from_secs(10)).unwrap();
            assert!(done.result.is_err(), "{:?}", done.result);
        }
        loader.start(Request::Path(other), false, || {});
        let done = loader.wait(Duration::from_secs(10)).unwrap();
        assert_eq!(done.result.unwrap().poses[1].translation()[0], 2.0);
    }
}
