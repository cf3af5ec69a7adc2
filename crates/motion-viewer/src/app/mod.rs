//! The window's application: the state ([`ViewerApp`]) and what happens around
//! each frame (the frame loop itself, which draws the interface, is in
//! [`window`](crate::window)). The state is private to this module: the interface
//! reads it through accessors and pushes [`Action`]s, and [`apply`] is the one place
//! that changes it. Each concern has its own file: [`action`] what a user can do and
//! [`apply`] doing it, [`files`] loading, watching and dialogs, [`motions`] the
//! motions and their worker ([`compute`]), [`export`] writing files, [`edit`] pose
//! edits, [`poses`] inserting and deleting poses, [`history`] undo and redo,
//! [`refine`] knot insertion into the control-point motion ([`refined`] its curve),
//! [`overlay`] a second trajectory compared with the fits, [`playback`], [`time`]
//! seconds along a motion and its speeds, [`scene`] what the renderer draws,
//! `frame_log` frame timing.

pub mod action;
pub mod apply;
pub mod compute;
pub mod edit;
pub mod export;
pub mod files;
mod frame_log;
pub mod gltf_export;
pub mod history;
pub mod motions;
pub mod overlay;
pub mod playback;
pub mod poses;
pub mod refine;
pub mod refined;
pub mod scene;
pub mod state;
pub mod time;

use std::sync::Arc;
use std::time::{Duration, Instant};

use motion_io::OutputFormat;

pub use self::action::{Action, Actions, CameraMove, ExportChoice, GizmoDrag};
use self::compute::Worker;
use self::frame_log::FrameLog;
pub use self::motions::MotionSlot;
pub use self::playback::Playback;
use self::scene::SceneKey;
use self::state::{Document, Persisted, Settings};
use crate::cli::Args;
use crate::error::ViewerError;
use crate::input::dialog;
use crate::input::load::Loader;
use crate::input::watch::FileWatcher;
use crate::layers::MotionKind;
use crate::render::{OrbitCamera, SceneData};

/// A wake-up for the UI, callable from any thread.
type Wake = Arc<dyn Fn() + Send + Sync>;

/// The application. The interface reads it (through the read-only accessors below)
/// and pushes [`Action`]s; only [`ViewerApp::apply`] and the background results
/// ([`ViewerApp::poll`]) change it, so every undoable change is recorded.
pub struct ViewerApp {
    /// Design and view settings.
    settings: Settings,
    /// The poses.
    doc: Document,
    /// The 3D view's camera.
    camera: OrbitCamera,
    /// The selected data pose.
    selected: Option<usize>,
    /// The selected control pose of the refined control-point motion (then no data
    /// pose is selected).
    selected_control: Option<usize>,
    /// The control-point motion refined by knot insertion, while it refines the
    /// current one.
    net: Option<refine::ControlNet>,
    /// Playback.
    playback: Playback,
    /// The arc-length table of the played motion, for arc spacing.
    playback_arc: playback::ArcCache,
    /// The last failed load (the data shown stays the last good one).
    load_error: Option<ViewerError>,
    /// A note for the user (saved, exported, watching failed...).
    status: Option<String>,
    /// The path field's text.
    path_text: String,
    /// A knot vector being typed that differs from the design's (it may not parse
    /// yet); `None` when the field shows the design's knots.
    knots_draft: Option<String>,
    /// The three motions.
    motions: [MotionSlot; 3],
    /// Export settings.
    export: ExportChoice,
    /// How exports sample and what they animate.
    export_options: export::ExportOptions,
    /// A gizmo drag in progress.
    gizmo: Option<GizmoDrag>,
    /// Frame everything at the next layout of the view.
    frame_request: bool,
    /// The selected pose's Euler angles as being edited (pose, version, degrees), so
    /// they do not jump while dragged.
    euler: Option<(usize, u64, [f64; 3])>,
    /// Which residual the plot shows: rotation (true) or translation.
    plot_rotation: bool,
    /// What the plot along the played motion shows: accelerations (true) or speeds.
    plot_acceleration: bool,
    /// Where the 3D view was last laid out, in points.
    view_rect: Option<egui::Rect>,
    /// Undo and redo.
    history: history::History,
    /// A second trajectory shown over the first and compared with the fits.
    overlay: overlay::OverlayState,
    worker: Worker,
    loader: Loader,
    watcher: Option<FileWatcher>,
    reload_at: Option<Instant>,
    dialog: Option<dialog::Pending>,
    scene: Arc<SceneData>,
    scene_key: Option<SceneKey>,
    results_version: u64,
    wake: Wake,
    has_gpu: bool,
    /// The camera differs from the one the last frame drew: the view is moving.
    camera_moving: bool,
    frame_log: Option<FrameLog>,
    /// The next load keeps the camera (the saved view of the saved last file).
    keep_camera: bool,
    /// The window title last set.
    title: Option<String>,
    /// The settings wait for the file being opened at start to be clamped to it (so
    /// options given with a FILE hold for that file, not the bundled poses).
    fit_pending: bool,
}

impl std::fmt::Debug for ViewerApp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewerApp")
            .field("settings", &self.settings)
            .field("source", &self.doc.source)
            .field("poses", &self.doc.poses.len())
            .field("selected", &self.selected)
            .finish_non_exhaustive()
    }
}

/// Read-only views of the state, for the interface and the tests.
impl ViewerApp {
    /// Design and view settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The poses.
    pub fn doc(&self) -> &Document {
        &self.doc
    }

    /// The 3D view's camera.
    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    /// The selected data pose.
    pub fn selected(&self) -> Option<usize> {
        self.selected
    }

    /// The selected control pose of the refined control-point motion.
    pub fn selected_control(&self) -> Option<usize> {
        self.selected_control
    }

    /// Playback.
    pub fn playback(&self) -> &Playback {
        &self.playback
    }

    /// The last failed load (the data shown stays the last good one).
    pub fn load_error(&self) -> Option<&ViewerError> {
        self.load_error.as_ref()
    }

    /// The note for the user (saved, exported, watching failed...).
    pub fn status(&self) -> Option<&str> {
        self.status.as_deref()
    }

    /// The path field's text.
    pub fn path_text(&self) -> &str {
        &self.path_text
    }

    /// A knot vector being typed that differs from the design's; `None` when the field
    /// shows the design's knots.
    pub fn knots_draft(&self) -> Option<&str> {
        self.knots_draft.as_deref()
    }

    /// Export settings.
    pub fn export_choice(&self) -> ExportChoice {
        self.export
    }

    /// How exports sample and what they animate.
    pub fn export_options(&self) -> export::ExportOptions {
        self.export_options
    }

    /// The gizmo drag in progress.
    pub fn gizmo(&self) -> Option<GizmoDrag> {
        self.gizmo
    }

    /// Whether the residual plot shows rotation (true) or translation.
    pub fn plot_rotation(&self) -> bool {
        self.plot_rotation
    }

    /// Whether the plot along the played motion shows accelerations (true) or speeds.
    pub fn plot_acceleration(&self) -> bool {
        self.plot_acceleration
    }

    /// Where the 3D view was last laid out, in points.
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.view_rect
    }

    /// The second trajectory shown over the first.
    pub fn overlay(&self) -> &overlay::OverlayState {
        &self.overlay
    }
}

impl ViewerApp {
    /// The app as eframe creates it: saved state, then the command line on top.
    pub fn new(cc: &eframe::CreationContext<'_>, args: &Args) -> Self {
        let persisted: Persisted = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        let ctx = cc.egui_ctx.clone();
        let wake: Wake = Arc::new(move || ctx.request_repaint());
        let has_gpu = if let Some(rs) = &cc.wgpu_render_state {
            crate::render::callback::install(rs);
            true
        } else {
            false
        };
        let mut app = Self::with_wake(persisted, args, wake);
        app.has_gpu = has_gpu;
        app
    }

    /// The app without eframe (tests): `wake` is called when background work finishes.
    pub fn with_wake(persisted: Persisted, args: &Args, wake: Wake) -> Self {
        let mut settings = persisted.settings;
        args.apply(&mut settings);
        let worker_wake = wake.clone();
        let mut app = Self {
            settings,
            doc: Document::bundled(),
            camera: persisted.camera.unwrap_or_default(),
            selected: None,
            selected_control: None,
            net: None,
            playback: Playback::default(),
            playback_arc: Default::default(),
            load_error: None,
            status: None,
            path_text: String::new(),
            knots_draft: None,
            motions: Default::default(),
            export: ExportChoice {
                kind: MotionKind::DualQuat,
                format: OutputFormat::Csv,
                scene: true,
            },
            export_options: Default::default(),
            gizmo: None,
            frame_request: persisted.camera.is_none(),
            euler: None,
            plot_rotation: false,
            plot_acceleration: false,
            view_rect: None,
            history: Default::default(),
            overlay: Default::default(),
            worker: Worker::spawn(move || worker_wake()),
            loader: Loader::default(),
            watcher: None,
            reload_at: None,
            dialog: None,
            scene: Arc::new(SceneData::default()),
            scene_key: None,
            results_version: 0,
            wake,
            has_gpu: false,
            camera_moving: false,
            frame_log: FrameLog::from_env(),
            keep_camera: false,
            title: None,
            fit_pending: false,
        };
        app.camera.up = app.settings.up;
        // `--input-format` is for FILE alone, at the start and on every reload
        app.loader.file_format = args.file_format();
        app.loader.topic = args.file_topic();
        app.keep_camera = args.file.is_none() && persisted.camera.is_some();
        let file = args.file.clone().or(persisted.last_file);
        if let Some(path) = file {
            // the options are for this file: clamped once it has been read
            app.fit_pending = true;
            app.open_path(path);
        } else {
            app.settings.fit_to(app.doc.poses.len());
        }
        // `--overlay-topic` is for the overlay's file, as `--topic` is for FILE
        app.set_overlay_topic(args.overlay_file_topic());
        if let Some(path) = args.overlay.clone() {
            app.open_overlay(path);
        }
        app
    }

    pub(crate) fn waker(&self) -> impl Fn() + Send + 'static {
        let wake = self.wake.clone();
        move || wake()
    }

    /// Handles everything that arrived from background threads, then queues the
    /// motions whose inputs changed.
    pub fn poll(&mut self) {
        self.poll_files();
        self.poll_overlay();
        self.poll_motions();
        self.request_jobs();
    }

    /// Whether nothing is loading or computing.
    pub fn is_idle(&self) -> bool {
        self.loader.pending.is_none()
            && !self.overlay.loading()
            && !self.overlay.searching()
            && self.motions.iter().all(|s| s.pending.is_none())
    }

    /// What is saved between runs.
    pub fn persisted(&self) -> Persisted {
        Persisted {
            settings: self.settings.clone(),
            camera: Some(self.camera),
            last_file: self.doc.source.path().cloned(),
        }
    }

    /// Whether the camera moved since the last frame drew the view (it is orbited,
    /// panned or zoomed): the view is then drawn with one sample a pixel, and with its
    /// antialiasing again in the frame after the camera stops.
    pub fn camera_moving(&self) -> bool {
        self.camera_moving
    }

    /// Whether the 3D view has its GPU resources.
    pub fn has_gpu(&self) -> bool {
        self.has_gpu
    }

    /// Everything before the interface draws a frame: dropped files, background
    /// results, playback time, the window title, and the state the interface reads.
    pub(crate) fn begin_frame(&mut self, ctx: &egui::Context) {
        let mut dropped = Actions::default();
        files::dropped_files(ctx, &mut dropped);
        for action in dropped {
            self.apply(action);
        }
        self.poll();
        for at in [self.reload_at, self.overlay_reload_at()]
            .into_iter()
            .flatten()
        {
            ctx.request_repaint_after(at.saturating_duration_since(Instant::now()));
        }
        let dt = ctx.input(|i| i.stable_dt).min(0.1);
        self.advance(dt);
        if self.playback.playing {
            ctx.request_repaint();
        }
        let title = format!("motion-viewer — {}", self.doc.source.describe());
        if self.title.as_deref() != Some(title.as_str()) {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = Some(title);
        }
        self.prepare_frame();
    }

    /// Everything after the interface drew: its actions applied, in order, and the
    /// frame counted (`ui_time`: how long the frame took).
    pub(crate) fn end_frame(&mut self, ctx: &egui::Context, actions: Actions, ui_time: Duration) {
        // the view reports its layout every frame; that alone changes nothing drawn
        let changes = actions
            .as_slice()
            .iter()
            .any(|a| !matches!(a, Action::ViewLaidOut(_)));
        let camera = self.camera;
        for action in actions {
            self.apply(action);
        }
        if changes || self.camera != camera {
            // what the actions changed is drawn in the next frame
            ctx.request_repaint();
        }
        let released = ctx.input(|i| i.pointer.any_released());
        self.history
            .end_frame(released, ctx.memory(|m| m.focused()));
        let (poses, bodies) = (self.doc.poses.len(), self.scene.bodies.len());
        if let Some(log) = &mut self.frame_log {
            log.frame(ui_time, poses, bodies);
            if log.orbit {
                self.camera.yaw += 0.01;
            }
            ctx.request_repaint();
        }
        let was_moving = self.camera_moving;
        self.camera_moving = self.camera != camera;
        if was_moving && !self.camera_moving {
            // one more frame, with antialiasing, once the camera has stopped
            ctx.request_repaint();
        }
    }

    /// Brings what the interface cannot choose into line before it draws: the
    /// playback and export motions among the shown ones.
    fn prepare_frame(&mut self) {
        let shown: Vec<MotionKind> = MotionKind::ALL
            .into_iter()
            .filter(|k| self.settings.layers.motion(*k))
            .collect();
        if let Some(&first) = shown.first() {
            if !shown.contains(&self.settings.playback) {
                self.settings.playback = first;
            }
            if !shown.contains(&self.export.kind) {
                self.export.kind = first;
            }
        }
        self.update_comparisons();
        // the scene the interface reads this frame
        self.scene();
    }
}
