//! Reading pose files, in every format the CLI reads, off the UI thread.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, Sender};
use std::thread;

use motion_core::InputFormat;
use motion_io::{ReadOptions, Trajectory, parse_poses, read_path, read_poses};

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
    let name = || path.display().to_string();
    if path.join("metadata.yaml").is_file() {
        // a ROS 2 bag directory
        let options = ReadOptions::new().format(format);
        return read_path(path, &options).map_err(|error| ViewerError::Read {
            name: name(),
            error,
        });
    }
    let file = File::open(path).map_err(|error| ViewerError::Open {
        name: name(),
        error,
    })?;
    read_poses(BufReader::new(file), format).map_err(|error| ViewerError::Read {
        name: name(),
        error,
    })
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
        let work = move || {
            let (source, result) = match request {
                Request::Path(path) => {
                    let result = load_path_as(&path, format);
                    (Source::File(path), result)
                }
                Request::Bytes(name, bytes) => {
                    let result = load_bytes(&name, &bytes);
                    (Source::Dropped(name), result)
                }
            };
            let _ = send.send(Loaded {
                id,
                source,
                reload,
                result,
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
            });
        }
    }

    /// The newest finished read, dropping older ones.
    pub fn poll(&mut self) -> Option<Loaded> {
        let mut newest = None;
        while let Ok(done) = self.receive.try_recv() {
            if Some(done.id) == self.pending {
                self.pending = None;
                newest = Some(done);
            }
        }
        newest
    }

    /// Waits up to `timeout` for the pending read (for tests and startup).
    pub fn wait(&mut self, timeout: std::time::Duration) -> Option<Loaded> {
        let deadline = std::time::Instant::now() + timeout;
        while self.pending.is_some() {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.receive.recv_timeout(left) {
                Ok(done) if Some(done.id) == self.pending => {
                    self.pending = None;
                    return Some(done);
                }
                Ok(_) => {}
                Err(_) => return None,
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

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
