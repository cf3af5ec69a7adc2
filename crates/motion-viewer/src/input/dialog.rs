//! Native file dialogs, run on their own thread so the UI keeps drawing.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver};
use std::thread;

/// What a dialog was opened for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Choosing a pose file to open.
    Open,
    /// Choosing a pose file to show as the overlay.
    Overlay,
    /// Choosing where to export a motion.
    Export,
    /// Choosing where to save the edited poses.
    SavePoses,
}

/// An open dialog.
#[derive(Debug)]
pub struct Pending {
    /// Why it was opened.
    pub purpose: Purpose,
    answer: Receiver<Option<PathBuf>>,
}

impl Pending {
    /// The chosen path once the dialog closed: `Some(None)` when cancelled.
    pub fn poll(&self) -> Option<Option<PathBuf>> {
        match self.answer.try_recv() {
            Ok(path) => Some(path),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(None),
        }
    }
}

/// Opens a dialog for `purpose`; `default_name` seeds save dialogs.
pub fn open(
    purpose: Purpose,
    default_name: &str,
    start_dir: Option<PathBuf>,
    wake: impl Fn() + Send + 'static,
) -> Pending {
    let (send, answer) = mpsc::channel();
    let name = default_name.to_owned();
    // If no thread starts, the sender is dropped with the closure and `poll` answers
    // "cancelled".
    let _ = thread::Builder::new()
        .name("motion-viewer dialog".to_owned())
        .spawn(move || {
            let mut dialog = rfd::FileDialog::new();
            if let Some(dir) = start_dir {
                dialog = dialog.set_directory(dir);
            }
            let path = match purpose {
                Purpose::Open | Purpose::Overlay => dialog
                    .add_filter("poses", &["txt", "tum", "kitti", "json", "csv"])
                    .add_filter("all files", &["*"])
                    .pick_file(),
                Purpose::Export => dialog
                    .set_file_name(&name)
                    .add_filter("CSV", &["csv"])
                    .add_filter("JSON", &["json"])
                    .add_filter("TUM", &["tum", "txt"])
                    .add_filter("EuRoC", &["csv"])
                    .add_filter("glTF binary", &["glb"])
                    .add_filter("glTF", &["gltf"])
                    .save_file(),
                Purpose::SavePoses => dialog.set_file_name(&name).save_file(),
            };
            let _ = send.send(path);
            wake();
        });
    Pending { purpose, answer }
}
