//! Reloading when the shown file changes on disk.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};

use notify::{EventKind, RecommendedWatcher, RecursiveMode, Watcher as _};

use crate::error::ViewerError;

/// Watches one file. Its directory is watched, not the file, because editors save by
/// writing a new file and renaming it over the old one.
#[derive(Debug)]
pub struct FileWatcher {
    path: PathBuf,
    changes: Receiver<()>,
    _watcher: RecommendedWatcher,
}

impl FileWatcher {
    /// Starts watching `path`; `wake` is called on every change (to repaint the UI).
    ///
    /// # Errors
    /// [`ViewerError::NoDirectory`] for a path without one, [`ViewerError::Watch`]
    /// when the system refuses to watch it.
    pub fn new(path: &Path, wake: impl Fn() + Send + 'static) -> Result<Self, ViewerError> {
        let path = std::path::absolute(path).map_err(|error| ViewerError::Open {
            name: path.display().to_string(),
            error,
        })?;
        let dir = path
            .parent()
            .ok_or_else(|| ViewerError::NoDirectory(path.clone()))?
            .to_path_buf();
        let refused = |error| ViewerError::Watch {
            dir: dir.clone(),
            error,
        };
        let name = path.file_name().map(|n| n.to_owned());
        let (send, changes) = mpsc::channel();
        let mut watcher =
            notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
                let Ok(event) = event else { return };
                let relevant = matches!(
                    event.kind,
                    EventKind::Create(_) | EventKind::Modify(_) | EventKind::Remove(_)
                ) && event.paths.iter().any(|p| p.file_name() == name.as_deref());
                if relevant && send.send(()).is_ok() {
                    wake();
                }
            })
            .map_err(refused)?;
        watcher
            .watch(&dir, RecursiveMode::NonRecursive)
            .map_err(refused)?;
        Ok(Self {
            path,
            changes,
            _watcher: watcher,
        })
    }

    /// The file watched.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file changed since the last call.
    pub fn changed(&self) -> bool {
        let mut any = false;
        while self.changes.try_recv().is_ok() {
            any = true;
        }
        any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    #[test]
    fn a_rewrite_of_the_file_is_seen_and_a_neighbour_is_not() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("poses.txt");
        std::fs::write(&path, "0 0 0 1\n").unwrap();
        let watcher = FileWatcher::new(&path, || {}).unwrap();
        std::fs::write(dir.path().join("other.txt"), "x").unwrap();
        std::thread::sleep(Duration::from_millis(300));
        assert!(!watcher.changed(), "another file changed, not this one");
        std::fs::write(&path, "0 0 0 1\n1 0 0 0\n").unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        while !watcher.changed() {
            assert!(Instant::now() < deadline, "no change event");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}
