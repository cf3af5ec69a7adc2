//! The viewer's one error type: everything that can go wrong in loading, computing,
//! exporting, watching and rendering, with the message the user sees.

use std::path::PathBuf;
use std::sync::Arc;

use motion_core::MotionError;

/// What went wrong; its `Display` is the message shown in the panel or printed by
/// the binary.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewerError {
    /// The design options do not make a job (e.g. average knots for control points).
    #[error(transparent)]
    Options(Arc<MotionError>),
    /// Designing, sampling or measuring a motion failed.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// A pose file (or dropped bytes) named `name` could not be opened.
    #[error("{name}: {error}")]
    Open {
        /// The path as shown, or the dropped file's name.
        name: String,
        /// Why.
        #[source]
        error: std::io::Error,
    },
    /// A dropped file's bytes could not be had (egui gives the reason as text).
    #[error("{name}: {reason}")]
    Dropped {
        /// The dropped file's name.
        name: String,
        /// egui's reason.
        reason: String,
    },
    /// The poses of `name` could not be read (the error places line and column).
    #[error("{name}: {error}")]
    Read {
        /// The path as shown, or the dropped file's name.
        name: String,
        /// Why.
        #[source]
        error: MotionError,
    },
    /// No knot can be inserted into the control-point motion now; says why.
    #[error("{0}")]
    KnotInsertion(String),
    /// No pose can be inserted or deleted now; says why.
    #[error("{0}")]
    PoseList(String),
    /// The thread that reads files could not be started.
    #[error("cannot start reading: {0}")]
    LoadThread(std::io::Error),
    /// The thread that computes motions has stopped.
    #[error("the worker thread has stopped")]
    WorkerStopped,
    /// `path` could not be written.
    #[error("cannot write {}: {error}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        error: WriteProblem,
    },
    /// The motion to export is hidden or not computed.
    #[error("the {0} motion is not shown or not computed")]
    NotComputed(&'static str),
    /// A scene export with no motion shown and computed.
    #[error("no motion is shown and computed: nothing to export")]
    NothingToExport,
    /// The shown file cannot be watched for changes.
    #[error("cannot watch {}: {error}", dir.display())]
    Watch {
        /// The directory watched.
        dir: PathBuf,
        /// Why.
        #[source]
        error: notify::Error,
    },
    /// The path has no directory to watch, or no absolute form.
    #[error("{} has no directory to watch", .0.display())]
    NoDirectory(PathBuf),
    /// No GPU, no device, or a failed frame.
    #[error("{0}")]
    Gpu(#[from] GpuProblem),
    /// The window could not be opened.
    #[error("cannot open the window: {0} (to render without one, use --screenshot OUT.png)")]
    Window(#[source] eframe::Error),
}

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteProblem {
    /// The file system refused.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The writer refused (a motion it cannot write in that format).
    #[error(transparent)]
    Motion(#[from] MotionError),
}

/// What went wrong on the GPU.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuProblem {
    /// No adapter: the reason from wgpu.
    #[error(
        "no graphics adapter found ({0}): a Vulkan driver is needed; \
         install one (on Debian: apt install mesa-vulkan-drivers libvulkan1)"
    )]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the graphics adapter {adapter} refused a device: {reason}")]
    NoDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// The image asked for is larger than the adapter's largest texture.
    #[error("{width}x{height} is larger than this adapter's largest image, {max}x{max}")]
    TooLarge {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
        /// The adapter's largest side.
        max: u32,
    },
    /// A readback before any frame.
    #[error("nothing has been rendered yet")]
    NothingRendered,
    /// Waiting for the GPU failed.
    #[error("waiting for the GPU failed: {0}")]
    Wait(String),
    /// Mapping the frame for reading failed.
    #[error("reading the frame back failed: {0}")]
    Readback(String),
    /// The mapped frame has the wrong size.
    #[error("the frame read back has the wrong size")]
    WrongSize,
}

impl From<Arc<MotionError>> for ViewerError {
    fn from(e: Arc<MotionError>) -> Self {
        Self::Options(e)
    }
}
