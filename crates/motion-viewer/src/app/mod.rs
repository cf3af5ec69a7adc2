//! The window's application: state, the worker that computes motions, loading and
//! watching files, and the eframe glue.

pub mod compute;
pub mod export;
pub mod gltf_export;
pub mod refine;
pub mod scene;
pub mod state;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::{DQuat, EulerRot};
use motion_core::Pose;
use motion_core::io::OutputFormat;

use self::compute::{Done, Job, JobSpec, MotionResult, Worker};
use self::scene::{Results, build_scene_selecting};
use self::state::{Document, Persisted, Settings};
use crate::cli::Args;
use crate::error::ViewerError;
use crate::input::dialog::{self, Purpose};
use crate::input::load::{Loaded, Loader, Request};
use crate::input::watch::FileWatcher;
use crate::layers::MotionKind;
use crate::render::{OrbitCamera, SceneData};

/// How long after a change on disk the file is read (editors write in steps).
const RELOAD_DELAY: Duration = Duration::from_millis(150);

/// A wake-up for the UI, callable from any thread.
type Wake = Arc<dyn Fn() + Send + Sync>;

/// Playback of a body along a motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Playback {
    /// Whether `u` advances by itself.
    pub playing: bool,
    /// The curve parameter of the highlighted body, 0 to 1.
    pub u: f64,
}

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

/// Per-motion state: the last result or error, and the job in flight.
#[derive(Debug, Default)]
pub struct MotionSlot {
    /// The last motion computed.
    pub result: Option<Arc<MotionResult>>,
    /// The last error, with the spec that caused it.
    pub error: Option<(JobSpec, Arc<ViewerError>)>,
    /// The spec being computed.
    pub pending: Option<JobSpec>,
}

/// The application.
pub struct ViewerApp {
    /// Design and view settings.
    pub settings: Settings,
    /// The poses.
    pub doc: Document,
    /// The 3D view's camera.
    pub camera: OrbitCamera,
    /// The selected data pose.
    pub selected: Option<usize>,
    /// The selected control pose of the refined control-point motion (then no data
    /// pose is selected).
    pub selected_control: Option<usize>,
    /// The control-point motion refined by knot insertion, while it refines the
    /// current one.
    pub net: Option<refine::ControlNet>,
    /// Playback.
    pub playback: Playback,
    /// The last failed load (the data shown stays the last good one).
    pub load_error: Option<ViewerError>,
    /// A note for the user (saved, exported, watching failed...).
    pub status: Option<String>,
    /// The path field's text.
    pub path_text: String,
    /// A knot vector being typed that differs from the design's (it may not parse
    /// yet); `None` when the field shows the design's knots.
    pub knots_draft: Option<String>,
    /// The three motions.
    pub motions: [MotionSlot; 3],
    /// Export settings.
    pub export: ExportChoice,
    /// A gizmo drag in progress.
    pub gizmo: Option<GizmoDrag>,
    /// Frame everything at the next layout of the view.
    pub frame_request: bool,
    /// The selected pose's Euler angles as being edited (pose, version, degrees), so
    /// they do not jump while dragged.
    pub euler: Option<(usize, u64, [f64; 3])>,
    /// Which residual the plot shows: rotation (true) or translation.
    pub plot_rotation: bool,
    /// Where the 3D view was last laid out, in points.
    pub view_rect: Option<egui::Rect>,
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
    frame_log: Option<FrameLog>,
    /// The next load keeps the camera (the saved view of the saved last file).
    keep_camera: bool,
    /// The window title last set.
    title: Option<String>,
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

/// What the scene was built from; a change rebuilds it.
#[derive(Debug, Clone, PartialEq)]
struct SceneKey {
    poses: u64,
    results: u64,
    layers: crate::layers::Layers,
    selected: Option<usize>,
    selected_control: Option<usize>,
    body_scale: f32,
    max_bodies: usize,
    up: crate::render::UpAxis,
}

/// Frame timing printed to stderr when `MOTION_VIEWER_FRAME_LOG` is set (for
/// measuring); with the value `orbit` the camera also turns, so every frame redraws
/// the 3D view.
#[derive(Debug)]
struct FrameLog {
    since: Instant,
    frames: u32,
    ui_time: Duration,
    worst: Duration,
    orbit: bool,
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
            gizmo: None,
            frame_request: persisted.camera.is_none(),
            euler: None,
            plot_rotation: false,
            view_rect: None,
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
            frame_log: std::env::var_os("MOTION_VIEWER_FRAME_LOG").map(|v| FrameLog {
                since: Instant::now(),
                frames: 0,
                ui_time: Duration::ZERO,
                worst: Duration::ZERO,
                orbit: v == "orbit",
            }),
            keep_camera: false,
            title: None,
        };
        app.settings.fit_to(app.doc.poses.len());
        app.camera.up = app.settings.up;
        app.keep_camera = args.file.is_none() && persisted.camera.is_some();
        let file = args.file.clone().or(persisted.last_file);
        if let Some(path) = file {
            app.open_path(path);
        }
        app
    }

    pub(crate) fn waker(&self) -> impl Fn() + Send + 'static {
        let wake = self.wake.clone();
        move || wake()
    }

    /// Starts reading `path` (the shown data stays until it has been read).
    pub fn open_path(&mut self, path: PathBuf) {
        self.path_text = path.display().to_string();
        self.loader.start(Request::Path(path), false, self.waker());
    }

    /// Starts reading dropped bytes.
    pub fn open_bytes(&mut self, name: String, bytes: Vec<u8>) {
        self.loader
            .start(Request::Bytes(name, bytes.into()), false, self.waker());
    }

    /// Reads the shown file again.
    pub fn reload(&mut self) {
        if let Some(path) = self.doc.source.path().cloned() {
            self.loader.start(Request::Path(path), true, self.waker());
        }
    }

    /// Shows the bundled default poses.
    pub fn open_bundled(&mut self) {
        self.loader.pending = None;
        self.apply_document(Document::bundled(), false);
        self.watcher = None;
        self.path_text.clear();
    }

    /// Opens the native dialog for `purpose`.
    pub fn open_dialog(&mut self, purpose: Purpose) {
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
            Purpose::Open => String::new(),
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
            Err(error) => self.load_error = Some(error),
        }
    }

    fn handle_done(&mut self, done: Done) {
        let slot = &mut self.motions[done.spec.kind.index()];
        if slot.pending.as_ref() == Some(&done.spec) {
            slot.pending = None;
        }
        match done.outcome {
            Ok(result) => {
                slot.result = Some(result);
                slot.error = None;
            }
            Err(error) => {
                slot.result = None;
                slot.error = Some((done.spec, error));
            }
        }
        self.results_version += 1;
    }

    /// The spec motion `kind` needs now.
    pub fn spec(&self, kind: MotionKind) -> JobSpec {
        let mut spec = JobSpec::new(
            kind,
            &self.settings,
            self.doc.poses.len(),
            self.doc.timestamps().is_some(),
            self.doc.version,
        );
        if kind == MotionKind::BSpline
            && let Some(job) = self.refined_job()
        {
            spec.job = Ok(job);
        }
        spec
    }

    /// Queues the shown motions whose inputs changed.
    pub fn request_jobs(&mut self) {
        self.drop_stale_net();
        for kind in MotionKind::ALL {
            if !self.settings.layers.motion(kind) {
                continue;
            }
            let spec = self.spec(kind);
            let slot = &self.motions[kind.index()];
            let current = slot.result.as_ref().map(|r| &r.spec) == Some(&spec)
                || slot.error.as_ref().map(|e| &e.0) == Some(&spec)
                || slot.pending.as_ref() == Some(&spec);
            if current {
                continue;
            }
            let job = Job {
                spec: spec.clone(),
                poses: self.doc.poses.clone(),
                timestamps: self.doc.trajectory.timestamps.clone().map(Arc::new),
            };
            if self.worker.submit(job) {
                self.motions[kind.index()].pending = Some(spec);
            } else {
                self.motions[kind.index()].error =
                    Some((spec, Arc::new(ViewerError::WorkerStopped)));
            }
        }
    }

    /// The motion of `kind`, if shown and computed for the current inputs or still
    /// the last one while a new one computes.
    pub fn motion(&self, kind: MotionKind) -> Option<&Arc<MotionResult>> {
        if !self.settings.layers.motion(kind) {
            return None;
        }
        self.motions[kind.index()].result.as_ref()
    }

    /// Whether motion `kind` is being computed.
    pub fn computing(&self, kind: MotionKind) -> bool {
        self.motions[kind.index()].pending.is_some()
    }

    /// The error of motion `kind` for the current inputs.
    pub fn motion_error(&self, kind: MotionKind) -> Option<&ViewerError> {
        let slot = &self.motions[kind.index()];
        let (spec, error) = slot.error.as_ref()?;
        (self.settings.layers.motion(kind) && *spec == self.spec(kind)).then_some(error.as_ref())
    }

    /// Whether nothing is loading or computing.
    pub fn is_idle(&self) -> bool {
        self.loader.pending.is_none() && self.motions.iter().all(|s| s.pending.is_none())
    }

    /// Handles everything that arrived from background threads.
    pub fn poll(&mut self) {
        if let Some(loaded) = self.loader.poll() {
            self.handle_loaded(loaded);
        }
        while let Some(done) = self.worker.try_recv() {
            self.handle_done(done);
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
                match purpose {
                    Purpose::Open => self.open_path(path),
                    Purpose::Export if self.export.is_scene() => {
                        self.status =
                            Some(self.export_scene(&path).unwrap_or_else(|e| e.to_string()))
                    }
                    Purpose::Export => {
                        let written =
                            self.export_motion(self.export.kind, self.export.format, &path);
                        self.status = Some(written.unwrap_or_else(|e| e.to_string()));
                    }
                    Purpose::SavePoses => {
                        let saved = self.save_poses(&path);
                        self.status = Some(saved.unwrap_or_else(|e| e.to_string()));
                    }
                }
            }
        }
        self.request_jobs();
    }

    /// Waits until nothing is loading or computing (tests, or up to `timeout`);
    /// true when idle.
    pub fn wait_idle(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            self.poll();
            if self.is_idle() {
                return true;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            if self.loader.pending.is_some() {
                if let Some(loaded) = self.loader.wait(left.min(Duration::from_millis(50))) {
                    self.handle_loaded(loaded);
                }
            } else if let Some(done) = self
                .worker
                .recv_timeout(left.min(Duration::from_millis(50)))
            {
                self.handle_done(done);
            }
        }
    }

    /// The scene for the current state, rebuilt only when its inputs changed.
    pub fn scene(&mut self) -> Arc<SceneData> {
        let key = SceneKey {
            poses: self.doc.version,
            results: self.results_version,
            layers: self.settings.layers,
            selected: self.selected,
            selected_control: self.selected_control,
            body_scale: self.settings.body_scale,
            max_bodies: self.settings.max_bodies,
            up: self.settings.up,
        };
        if self.scene_key.as_ref() != Some(&key) {
            let results: Results = std::array::from_fn(|i| self.motions[i].result.clone());
            let version = self.scene.version + 1;
            self.scene = Arc::new(build_scene_selecting(
                &self.doc.poses,
                &self.settings,
                &results,
                self.selected,
                self.selected_control,
                version,
            ));
            self.scene_key = Some(key);
        }
        self.scene.clone()
    }

    /// The pose of the playback body, when its motion is shown and computed.
    pub fn playback_frame(&self) -> Option<glam::Mat4> {
        let result = self.motion(self.settings.playback)?;
        let pose = result
            .design
            .motion
            .pose_at(self.playback.u.clamp(0.0, 1.0))
            .ok()?;
        Some(crate::render::scene::pose_matrix(&pose))
    }

    /// Advances playback by `dt` seconds.
    pub fn advance(&mut self, dt: f32) {
        if !self.playback.playing {
            return;
        }
        let step = f64::from(dt) / f64::from(self.settings.play_seconds.max(0.1));
        self.playback.u += step;
        if self.playback.u > 1.0 {
            self.playback.u = self.playback.u.fract();
        }
    }

    /// Replaces pose `index` (an edit); motions follow through the new version.
    pub fn edit_pose(&mut self, index: usize, pose: Pose) {
        self.doc.set_pose(index, pose);
    }

    /// Moves pose `index` by `delta` in world coordinates.
    pub fn translate_pose(&mut self, index: usize, delta: [f64; 3]) {
        let Some(pose) = self.doc.poses.get(index) else {
            return;
        };
        let t = pose.translation();
        let moved = [t[0] + delta[0], t[1] + delta[1], t[2] + delta[2]];
        if let Ok(p) = Pose::try_from_xyzw(pose.rotation_xyzw(), moved) {
            self.edit_pose(index, p);
        }
    }

    /// Turns pose `index` by `angle` radians about world axis `axis` through its origin.
    pub fn rotate_pose(&mut self, index: usize, axis: usize, angle: f64) {
        let Some(pose) = self.doc.poses.get(index) else {
            return;
        };
        let [x, y, z, w] = pose.rotation_xyzw();
        let mut dir = glam::DVec3::ZERO;
        dir[axis.min(2)] = 1.0;
        let q = DQuat::from_axis_angle(dir, angle) * DQuat::from_xyzw(x, y, z, w);
        self.set_rotation(index, q);
    }

    /// Sets the rotation of pose `index` from roll, pitch and yaw in degrees
    /// (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
    pub fn set_euler(&mut self, index: usize, degrees: [f64; 3]) {
        let [roll, pitch, yaw] = degrees.map(f64::to_radians);
        let q = DQuat::from_euler(EulerRot::ZYX, yaw, pitch, roll);
        self.set_rotation(index, q);
        self.euler = Some((index, self.doc.version, degrees));
    }

    fn set_rotation(&mut self, index: usize, q: DQuat) {
        let Some(pose) = self.doc.poses.get(index) else {
            return;
        };
        let [x, y, z, w] = pose.rotation_xyzw();
        // keep the quaternion's sign, so alignment sees what the file had
        let q = if q.dot(DQuat::from_xyzw(x, y, z, w)) < 0.0 {
            -q
        } else {
            q
        };
        let t = pose.translation();
        if let Ok(p) = Pose::try_from_xyzw([q.x, q.y, q.z, q.w], [t[0], t[1], t[2]]) {
            self.edit_pose(index, p);
        }
    }

    /// Roll, pitch and yaw of pose `index` in degrees (as last edited, if it was).
    pub fn euler_of(&mut self, index: usize) -> Option<[f64; 3]> {
        if let Some((i, v, e)) = self.euler
            && i == index
            && v == self.doc.version
        {
            return Some(e);
        }
        let [x, y, z, w] = self.doc.poses.get(index)?.rotation_xyzw();
        let (yaw, pitch, roll) = DQuat::from_xyzw(x, y, z, w).to_euler(EulerRot::ZYX);
        // `+ 0.0` turns -0 into 0, which the fields would show as "-0.0"
        let e = [roll, pitch, yaw].map(|a| a.to_degrees() + 0.0);
        self.euler = Some((index, self.doc.version, e));
        Some(e)
    }

    /// What is saved between runs.
    pub fn persisted(&self) -> Persisted {
        Persisted {
            settings: self.settings.clone(),
            camera: Some(self.camera),
            last_file: self.doc.source.path().cloned(),
        }
    }

    /// Whether the 3D view has its GPU resources.
    pub fn has_gpu(&self) -> bool {
        self.has_gpu
    }

    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.first().cloned());
        if let Some(file) = dropped {
            let path = file.path().to_path_buf();
            if path.is_file() {
                self.open_path(path);
            } else {
                let name = path.file_name().map_or_else(
                    || "dropped file".to_owned(),
                    |n| n.to_string_lossy().into_owned(),
                );
                match file.bytes() {
                    Ok(bytes) => self.open_bytes(name, bytes),
                    Err(reason) => self.load_error = Some(ViewerError::Dropped { name, reason }),
                }
            }
        }
    }

    fn log_frame(&mut self, ui_time: Duration) {
        let Some(log) = &mut self.frame_log else {
            return;
        };
        log.frames += 1;
        log.ui_time += ui_time;
        log.worst = log.worst.max(ui_time);
        let elapsed = log.since.elapsed();
        if elapsed >= Duration::from_secs(2) {
            eprintln!(
                "motion-viewer: {:.1} frames/s, ui {:.2} ms mean, {:.2} ms worst, {} poses, {} bodies",
                log.frames as f64 / elapsed.as_secs_f64(),
                log.ui_time.as_secs_f64() * 1e3 / f64::from(log.frames.max(1)),
                log.worst.as_secs_f64() * 1e3,
                self.doc.poses.len(),
                self.scene.bodies.len(),
            );
            *log = FrameLog {
                since: Instant::now(),
                frames: 0,
                ui_time: Duration::ZERO,
                worst: Duration::ZERO,
                orbit: log.orbit,
            };
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.handle_dropped_files(&ctx);
        self.poll();
        if let Some(at) = self.reload_at {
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
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| crate::ui::panel::show(self, ui));
        egui::CentralPanel::no_frame().show(ui, |ui| crate::ui::view::show(self, ui));
        crate::ui::view::drop_overlay(&ctx);
        self.log_frame(start.elapsed());
        if let Some(log) = &self.frame_log {
            if log.orbit {
                self.camera.yaw += 0.01;
            }
            ctx.request_repaint();
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.persisted());
    }
}

/// Opens the window.
///
/// # Errors
/// [`ViewerError::Window`] when no window can be opened.
pub fn run_window(args: Args) -> Result<(), ViewerError> {
    let size = args.size.unwrap_or([1400, 900]);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("motion-viewer")
            .with_inner_size([size[0] as f32, size[1] as f32])
            .with_min_inner_size([480.0, 320.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        // the 3D view has its own depth buffer and MSAA; egui's pass needs neither
        depth_buffer: 0,
        multisampling: 0,
        // an explicit --size wins over the saved window geometry
        persist_window: args.size.is_none(),
        ..Default::default()
    };
    eframe::run_native(
        "motion-viewer",
        options,
        Box::new(move |cc| Ok(Box::new(ViewerApp::new(cc, &args)))),
    )
    .map_err(ViewerError::Window)
}
