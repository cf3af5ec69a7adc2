//! Loading pose files (paths, dropped bytes, the bundled poses), reloading the shown
//! file when it changes on disk, and the native dialogs.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::ViewerApp;
use super::action::{Action, Actions};
use super::state::Document;
use crate::error::ViewerError;
use crate::input::dialog::{self, Purpose};
use crate::input::load::{BagTopics, Loaded, Request};
use crate::input::watch::FileWatcher;

/// How long after a change on disk the file is read (editors write in steps).
pub(crate) const RELOAD_DELAY: Duration = Duration::from_millis(150);

/// The actions of a file dropped onto the window: open its path, or its bytes when
/// it has no path (or, failing those, the error to show).
pub fn dropped_files(ctx: &egui::Context, actions: &mut Actions) {
    let dropped = ctx.input(|i| i.raw.dropped_files.first().cloned());
    let Some(file) = dropped else { return };
    let path = file.path().to_path_buf();
    if path.is_file() {
        actions.push(Action::Open(path));
        return;
    }
    let name = path.file_name().map_or_else(
        || "dropped file".to_owned(),
        |n| n.to_string_lossy().into_owned(),
    );
    match file.bytes() {
        Ok(bytes) => actions.push(Action::OpenBytes(name, bytes.into())),
        Err(reason) => actions.push(Action::DropFailed { name, reason }),
    }
}

impl ViewerApp {
    /// Starts reading `path` (the shown data stays until it has been read).
    pub(super) fn open_path(&mut self, path: PathBuf) {
        self.path_text = path.display().to_string();
        self.loader.start(Request::Path(path), false, self.waker());
    }

    /// Starts reading dropped bytes.
    pub(super) fn open_bytes(&mut self, name: String, bytes: std::sync::Arc<[u8]>) {
        self.loader
            .start(Request::Bytes(name, bytes), false, self.waker());
    }

    /// Reads the shown file again.
    pub(super) fn reload(&mut self) {
        if let Some(path) = self.doc.source.path().cloned() {
            self.loader.start(Request::Path(path), true, self.waker());
        }
    }

    /// Reads a file just written by the viewer, to show it without a new framing.
    pub(crate) fn show_saved(&mut self, path: &Path) {
        self.loader
            .start(Request::Path(path.to_path_buf()), true, self.waker());
    }

    /// Shows the bundled default poses.
    pub(super) fn open_bundled(&mut self) {
        self.loader.pending = None;
        self.apply_document(Document::bundled(), false);
        self.watcher = None;
        self.path_text.clear();
    }

    /// Opens the native dialog for `purpose`.
    pub(super) fn open_dialog(&mut self, purpose: Purpose) {
        if self.dialog.is_some() {
            return;
        }
        let dir = self
            .doc
            .source
            .path()
            .and_then(|p| p.parent())
            .map(Path::to_path_buf);
        let name = match purpose {
            Purpose::Open | Purpose::Overlay => String::new(),
            Purpose::Export if self.export.is_scene() => {
                format!("motions.{}", self.export.format.name())
            }
            Purpose::Export => format!(
                "motion-{}.{}",
                self.export.kind.name(),
                self.export.format.name()
            ),
            Purpose::SavePoses => self
                .doc
                .source
                .path()
                .and_then(|p| p.file_name())
                .map_or_else(
                    || "poses.txt".to_owned(),
                    |n| n.to_string_lossy().into_owned(),
                ),
        };
        self.dialog = Some(dialog::open(purpose, &name, dir, self.waker()));
    }

    fn apply_document(&mut self, doc: Document, reload: bool) {
        let count = doc.poses.len();
        let version = self.doc.version + 1;
        self.doc = Document { version, ..doc };
        self.settings.fit_to(count);
        self.fit_pending = false;
        self.history.clear();
        if self.selected.is_some_and(|s| s >= count) {
            self.selected = None;
        }
        self.euler = None;
        self.load_error = None;
        if !reload {
            self.frame_request = !std::mem::take(&mut self.keep_camera);
            self.playback.u = 0.0;
        }
    }

    fn handle_loaded(&mut self, loaded: Loaded) {
        match loaded.result {
            Ok(trajectory) => {
                let path = loaded.source.path().cloned();
                self.apply_document(Document::new(loaded.source, trajectory, 0), loaded.reload);
                if let Some(path) = path {
                    self.path_text = path.display().to_string();
                    if self.watcher.as_ref().map(FileWatcher::path)
                        != std::path::absolute(&path).ok().as_deref()
                    {
                        self.watcher = match FileWatcher::new(&path, self.waker()) {
                            Ok(w) => Some(w),
                            Err(e) => {
                                self.status = Some(format!("not reloading on change: {e}"));
                                None
                            }
                        };
                    }
                } else {
                    self.watcher = None;
                }
            }
            Err(error) => {
                self.load_error = Some(error);
                if std::mem::take(&mut self.fit_pending) {
                    // the file given at start did not load: the options fit what is shown
                    self.settings.fit_to(self.doc.poses.len());
                }
            }
        }
    }

    /// Whether the settings still wait for the file opened at start (no motion is
    /// computed for the bundled poses with options meant for that file).
    pub(crate) fn awaiting_first_file(&self) -> bool {
        self.fit_pending
    }

    /// Handles finished reads, changes on disk and answered dialogs.
    pub(crate) fn poll_files(&mut self) {
        if let Some(loaded) = self.loader.poll() {
            self.handle_loaded(loaded);
        }
        if self.watcher.as_ref().is_some_and(FileWatcher::changed) {
            self.reload_at = Some(Instant::now() + RELOAD_DELAY);
        }
        if let Some(at) = self.reload_at
            && Instant::now() >= at
        {
            self.reload_at = None;
            if self.doc.edited {
                self.status = Some(
                    "the file changed on disk; Reload to read it (your edits will be lost)"
                        .to_owned(),
                );
            } else {
                self.reload();
            }
        }
        if let Some(answer) = self.dialog.as_ref().and_then(|d| d.poll()) {
            let purpose = self.dialog.take().map(|d| d.purpose);
            if let (Some(purpose), Some(path)) = (purpose, answer) {
                // the chosen file is the user's action, applied as if pushed
                self.apply(match purpose {
                    Purpose::Open => Action::Open(path),
                    Purpose::Overlay => Action::OpenOverlay(path),
                    Purpose::Export => Action::Export(path),
                    Purpose::SavePoses => Action::SavePoses(path),
                });
            }
        }
    }

    /// Waits up to `timeout` for the pending read; true when one arrived.
    pub(crate) fn wait_loaded(&mut self, timeout: Duration) -> bool {
        if self.loader.pending.is_none() {
            return false;
        }
        if let Some(loaded) = self.loader.wait(timeout) {
            self.handle_loaded(loaded);
        }
        true
    }

    /// The topics of poses of the bag last read or tried (with the one chosen), when
    /// it has several: what the topic chooser lists.
    pub fn bag_topics(&self) -> Option<&BagTopics> {
        self.loader.bag.as_ref().filter(|b| b.topics.len() > 1)
    }

    /// Reads the bag of [`bag_topics`](Self::bag_topics) from `topic` (its only topic
    /// of poses for `None`), now and on every reload.
    pub(super) fn choose_topic(&mut self, topic: Option<String>) {
        let Some(path) = self.loader.bag.as_ref().map(|b| b.path.clone()) else {
            return;
        };
        self.loader.topic = topic.map(|t| (path.clone(), t));
        let reload = self.doc.source.path() == Some(&path);
        self.loader.start(Request::Path(path), reload, self.waker());
    }

    /// Shows why a dropped file could not be read.
    pub(crate) fn drop_failed(&mut self, name: String, reason: String) {
        self.load_error = Some(ViewerError::Dropped { name, reason });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::load::test_bags;
    use clap::Parser as _;
    use std::sync::Arc;

    fn app(args: &crate::Args) -> ViewerApp {
        ViewerApp::with_wake(Default::default(), args, Arc::new(|| {}))
    }

    #[test]
    fn a_bag_of_two_topics_shows_them_and_the_one_chosen_is_read_and_reloaded() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.mcap");
        std::fs::write(&path, test_bags::bag(&["/a", "/b"], 6)).unwrap();
        let mut app = app(&Default::default());
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert_eq!(app.bag_topics(), None, "the bundled poses are no bag");
        app.apply(Action::Open(path.clone()));
        assert!(app.wait_idle(Duration::from_secs(60)));
        // none chosen: the error, and the candidates to choose from
        let e = app
            .load_error()
            .map(ToString::to_string)
            .unwrap_or_default();
        assert!(e.contains("several topics of poses"), "{e}");
        let bag = app.bag_topics().unwrap();
        let names: Vec<&str> = bag.topics.iter().map(|t| t.name.as_str()).collect();
        assert_eq!((names, bag.chosen.as_deref()), (vec!["/a", "/b"], None));
        assert_eq!(app.doc().poses.len(), 4, "the bundled poses stay shown");

        app.apply(Action::SetTopic(Some("/b".to_owned())));
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.load_error().is_none(), "{:?}", app.load_error());
        assert_eq!(app.doc().poses.len(), 6);
        assert!(app.doc().poses[5].approx_eq(&test_bags::pose(1, 5), 1e-12));
        assert_eq!(app.bag_topics().unwrap().chosen.as_deref(), Some("/b"));
        // a reload reads the chosen topic again
        app.apply(Action::Reload);
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.doc().poses[2].approx_eq(&test_bags::pose(1, 2), 1e-12));
        app.apply(Action::SetTopic(Some("/a".to_owned())));
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.doc().poses[2].approx_eq(&test_bags::pose(0, 2), 1e-12));
    }

    #[test]
    fn the_topic_option_is_for_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.mcap");
        std::fs::write(&path, test_bags::bag(&["/a", "/b"], 6)).unwrap();
        let file = path.display().to_string();
        let args = crate::Args::try_parse_from(["motion-viewer", "--topic", "/b", &file]).unwrap();
        let mut app = app(&args);
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.load_error().is_none(), "{:?}", app.load_error());
        assert!(app.doc().poses[1].approx_eq(&test_bags::pose(1, 1), 1e-12));
        assert_eq!(app.bag_topics().unwrap().chosen.as_deref(), Some("/b"));
        let e = crate::Args::try_parse_from(["motion-viewer", "--topic", "/b"]).unwrap_err();
        assert!(e.to_string().contains("FILE"), "{e}");
    }
}
