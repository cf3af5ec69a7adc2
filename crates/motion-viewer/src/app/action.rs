//! What a user can do, as values: the interface pushes [`Action`]s while it draws
//! (reading the app immutably), and the app applies them once per frame, in one
//! place ([`ViewerApp::apply`](super::ViewerApp::apply)). Every change a user makes
//! goes through here, which is what undo and redo ([`history`](super::history)) are
//! built on.

use std::path::PathBuf;
use std::sync::Arc;

use motion_args::DesignArgs;
use motion_core::Pose;
use motion_core::arc::Spacing;
use motion_core::design::KnotPlacement;
use motion_io::{OutputFormat, UpAxis};

use super::overlay::{OverlayAlign, OverlayMetric, TimeOffsetChoice};
use crate::input::dialog::Purpose;
use crate::layers::{Layer, MotionKind};

/// A drag of the transform gizmo in progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GizmoDrag {
    /// Moving the selected pose along world axis 0, 1 or 2.
    Translate(usize),
    /// Turning it about world axis 0, 1 or 2.
    Rotate(usize),
}

/// The file a motion or the poses can be exported to, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExportChoice {
    /// Which motion.
    pub kind: MotionKind,
    /// CSV, JSON, TUM, EuRoC or glTF.
    pub format: OutputFormat,
    /// For glTF: every shown motion and the data poses in one file.
    pub scene: bool,
}

impl ExportChoice {
    /// Whether the export is one glTF file of every shown motion.
    pub fn is_scene(&self) -> bool {
        self.scene && matches!(self.format, OutputFormat::Glb | OutputFormat::Gltf)
    }
}

/// One change the user asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Text typed into the path field.
    SetPathText(String),
    /// Read this pose file (the shown data stays until it has been read).
    Open(PathBuf),
    /// Read bytes dropped onto the window, with their name.
    OpenBytes(String, Arc<[u8]>),
    /// A file was dropped whose bytes could not be had (egui's reason).
    DropFailed {
        /// Its name.
        name: String,
        /// Why.
        reason: String,
    },
    /// Read the shown file again.
    Reload,
    /// Show the bundled default poses.
    OpenBundled,
    /// Text typed into the overlay's path field.
    SetOverlayPathText(String),
    /// Read this pose file as the overlay (the one shown stays until it has been read).
    OpenOverlay(PathBuf),
    /// Remove the overlay.
    CloseOverlay,
    /// How the overlay is aligned to the fits before it is scored.
    SetOverlayAlign(OverlayAlign),
    /// The metric whose statistics are shown and whose errors colour the overlay.
    SetOverlayMetric(OverlayMetric),
    /// The time offset between the overlay's clock and the fits'.
    SetOverlayOffset(TimeOffsetChoice),
    /// Read the overlay's bag whose topics are listed ([`OverlayState::bag_topics`])
    /// from this topic (`None`: its only topic of poses), now and on every reload.
    ///
    /// [`OverlayState::bag_topics`]: super::overlay::OverlayState::bag_topics
    SetOverlayTopic(Option<String>),
    /// Open the native file dialog for this purpose.
    OpenDialog(Purpose),
    /// Show or hide a layer.
    SetLayer(Layer, bool),
    /// Replace the design options (degree, control points, parameters, ...).
    SetDesign(DesignArgs),
    /// The hand-set radius (`Some`) or the automatic one (`None`).
    SetRadius(Option<f64>),
    /// Choose the knots (a preset or a vector); ends any typing of a vector.
    SetKnots(Option<KnotPlacement>),
    /// Text typed into the knot vector's field: kept as typed, and used for the design
    /// once it parses as a vector.
    TypeKnots(String),
    /// Frames per motion minus one (`Some`), or automatic.
    SetResolution(Option<usize>),
    /// Plot the rotation residuals (`true`) or the translation ones.
    SetPlotRotation(bool),
    /// Start or pause playback.
    TogglePlay,
    /// Move the playback body to curve parameter `u` (0 to 1).
    SetPlaybackU(f64),
    /// The motion the playback body follows.
    SetPlaybackMotion(MotionKind),
    /// Seconds per pass of playback.
    SetPlaySeconds(f32),
    /// Play in equal steps of `u` (or time) or at constant speed along the path.
    SetPlaybackSpacing(Spacing),
    /// Seconds of motion per second of real-time playback.
    SetPlaySpeed(f64),
    /// Plot the accelerations (`true`) or the speeds along the played motion.
    SetPlotAcceleration(bool),
    /// Select a data pose, or none.
    Select(Option<usize>),
    /// Select a control pose of the refined control-point motion, or none (a
    /// selected control pose deselects the data pose and the other way round).
    SelectControl(Option<usize>),
    /// Insert a knot into the control-point motion at the playback position.
    InsertKnot,
    /// Back to the poses as control points (drops the inserted knots).
    ResetControlNet,
    /// Move control pose `index` of the refined motion by `delta` (world).
    MoveControl {
        /// Which control pose.
        index: usize,
        /// The move.
        delta: [f64; 3],
    },
    /// Turn control pose `index` of the refined motion about world axis `axis`.
    RotateControl {
        /// Which control pose.
        index: usize,
        /// World axis 0, 1 or 2.
        axis: usize,
        /// Radians.
        angle: f64,
    },
    /// Replace data pose `index` (an edit).
    MovePose {
        /// Which pose.
        index: usize,
        /// Its new value.
        pose: Pose,
    },
    /// Set the rotation of pose `index` from roll, pitch and yaw in degrees
    /// (`R = Rz(yaw) Ry(pitch) Rx(roll)`), keeping the angles as typed.
    SetEuler {
        /// Which pose.
        index: usize,
        /// Roll, pitch, yaw in degrees.
        degrees: [f64; 3],
    },
    /// Undo every edit of the poses.
    RevertEdits,
    /// Insert a pose after the selected one, halfway along the shown motion to the
    /// next (after the last: one more step like the last).
    InsertPose,
    /// Delete the selected pose.
    DeletePose,
    /// Undo the last step.
    Undo,
    /// Redo the step last undone.
    Redo,
    /// Which motion the export writes, and how.
    SetExport(ExportChoice),
    /// How the export samples and what it animates (spacing, camera).
    SetExportOptions(crate::app::export::ExportOptions),
    /// Read the bag whose topics are listed ([`ViewerApp::bag_topics`]) from this
    /// topic (`None`: its only topic of poses), now and on every reload.
    ///
    /// [`ViewerApp::bag_topics`]: super::ViewerApp::bag_topics
    SetTopic(Option<String>),
    /// Write the export as chosen ([`SetExport`](Action::SetExport)) to this file; the
    /// note (or why not) becomes the status.
    Export(PathBuf),
    /// Write the (edited) poses to this file and show it; the note becomes the status.
    SavePoses(PathBuf),
    /// Factor on the automatic body size.
    SetBodyScale(f32),
    /// Which world axis points up (the view is framed again).
    SetUp(UpAxis),
    /// Most bodies drawn per layer.
    SetMaxBodies(usize),
    /// Move the camera.
    Camera(CameraMove),
    /// Start (`Some`) or end a drag of the gizmo.
    SetGizmo(Option<GizmoDrag>),
    /// The 3D view was laid out at this rectangle (points), as it is every frame; a
    /// requested framing happens here, for that rectangle.
    ViewLaidOut(egui::Rect),
}

/// A move of the 3D view's camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraMove {
    /// Turn about the target by a drag of this many points.
    Orbit(glam::Vec2),
    /// Shift the target by a drag of this many points, in a view this tall.
    Pan {
        /// The drag.
        delta: glam::Vec2,
        /// The view's height in points.
        height: f32,
    },
    /// Move closer (positive) or away.
    Zoom(f32),
    /// Frame everything shown.
    FrameAll,
    /// Back to the default direction, framed.
    Reset,
}

/// The actions of one frame, in the order the interface pushed them.
#[derive(Debug, Default)]
pub struct Actions(Vec<Action>);

impl Actions {
    /// Queues `action`.
    pub fn push(&mut self, action: Action) {
        self.0.push(action);
    }

    /// Queues `action` if there is one.
    pub fn push_some(&mut self, action: Option<Action>) {
        self.0.extend(action);
    }

    /// Whether none were queued.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The queued actions, oldest first.
    pub fn as_slice(&self) -> &[Action] {
        &self.0
    }
}

impl IntoIterator for Actions {
    type Item = Action;
    type IntoIter = std::vec::IntoIter<Action>;

    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}
