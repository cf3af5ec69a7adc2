//! A second trajectory over the first: an estimate shown against its ground truth.
//! It is read like the main file (errors placed at file:line:col; read again when the
//! file changes on disk), and compared with each shown fit at its own timestamps: the
//! fit is sampled at the overlay's times (moved by the time offset, if one is set) by
//! core's [`SampleTimes`] (the path of `motion-cli fit --at FILE --clip`: times outside
//! the fit's span, and those in gaps of its data (docs/math.md §8), are dropped). The
//! overlay is then aligned to those samples by the chosen alignment and scored by the
//! chosen metric with core's evaluation (docs/math.md §14: the numbers of
//! `motion-cli eval --association spline`), and drawn aligned, coloured by its error.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::Instant;

use motion_core::design::{ResidualSummary, Residuals};
use motion_core::eval::{
    AlignMethod, Alignment, Metric, MotionTimes, OffsetOptions, PairOptions, Relation, Stats,
    align, ape, estimate_time_offset, rpe, rpe_pairs, shifted,
};
use motion_core::gaps::Gaps;
use motion_core::nalgebra::Unit;
use motion_core::{DerivativeOrder, Motion, MotionError, Pose};
use motion_io::{SampleTimes, TimeUnit, Timestamps, Trajectory, UpAxis};

use super::ViewerApp;
use super::compute::{MotionResult, residual_series};
use super::time::TimeAxis;
use crate::error::ViewerError;
use crate::input::load::{BagTopics, Loaded, Loader, Request};
use crate::input::watch::FileWatcher;
use crate::layers::{MotionKind, Rgb};
use crate::render::SceneData;
use crate::render::scene::{Bounds, blended_segment, mesh_instance, pose_matrix, pose_origin};

/// The overlay's colour in the view (where it has no errors to be coloured by), the
/// table and the plot: cyan, apart from every layer's.
pub const OVERLAY_COLOUR: Rgb = [0.05, 0.85, 0.85];
/// The colour of overlay poses that are not scored (outside the fit's times, or in
/// gaps of its data): grey, outside the colour map.
pub const UNSCORED_COLOUR: Rgb = [0.5, 0.5, 0.5];
/// Width of the overlay's path, in pixels.
const OVERLAY_WIDTH: f32 = 2.0;
/// Size of an overlay body relative to a data body.
const OVERLAY_BODY: f32 = 0.7;
/// The half-width of the offsets the time-offset search tries, seconds (motion-cli
/// eval's default `--offset-range`).
pub const OFFSET_RANGE: f64 = 1.0;

/// How the overlay is aligned to a fit before it is scored (docs/math.md §14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OverlayAlign {
    /// As read.
    None,
    /// Its first scored pose made equal to the fit's there.
    Origin,
    /// Umeyama's rotation and translation: the default, since an estimate opened over
    /// its ground truth is to be seen on it.
    #[default]
    Se3,
    /// Umeyama's rotation, translation and scale.
    Sim3,
    /// A yaw about the view's up axis, and a translation.
    PosYaw,
}

impl OverlayAlign {
    /// Every alignment, in the order the panel lists them.
    pub const ALL: [Self; 5] = [
        Self::None,
        Self::Origin,
        Self::Se3,
        Self::Sim3,
        Self::PosYaw,
    ];

    /// Its name as motion-cli eval's `--align` spells it.
    pub fn name(self) -> &'static str {
        self.method(UpAxis::default()).name()
    }

    /// Core's method; `up` is the axis a posyaw alignment turns about.
    pub fn method(self, up: UpAxis) -> AlignMethod {
        match self {
            Self::None => AlignMethod::None,
            Self::Origin => AlignMethod::Origin,
            Self::Se3 => AlignMethod::Se3,
            Self::Sim3 => AlignMethod::Sim3,
            Self::PosYaw => AlignMethod::PosYaw {
                up: Unit::new_normalize(up.up()),
            },
        }
    }
}

/// What the overlay's error is measured by (docs/math.md §14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OverlayMetric {
    /// The absolute pose error's translation, metres.
    #[default]
    ApeTranslation,
    /// The absolute pose error's rotation angle, degrees.
    ApeRotation,
    /// The relative pose error's translation between consecutive scored poses, metres.
    RpeTranslation,
    /// The relative pose error's rotation angle between consecutive scored poses,
    /// degrees.
    RpeRotation,
}

impl OverlayMetric {
    /// Every metric, in the order the panel lists them.
    pub const ALL: [Self; 4] = [
        Self::ApeTranslation,
        Self::ApeRotation,
        Self::RpeTranslation,
        Self::RpeRotation,
    ];

    /// Its name, with its unit.
    pub fn label(self) -> &'static str {
        match self {
            Self::ApeTranslation => "APE translation (m)",
            Self::ApeRotation => "APE rotation (°)",
            Self::RpeTranslation => "RPE translation (m)",
            Self::RpeRotation => "RPE rotation (°)",
        }
    }

    /// Core's metric and relation: the RPE over pairs one scored pose apart.
    pub fn options(self) -> (Metric, Relation) {
        let rpe = || Metric::Rpe(PairOptions::frames(1));
        match self {
            Self::ApeTranslation => (Metric::Ape, Relation::Trans),
            Self::ApeRotation => (Metric::Ape, Relation::AngleDeg),
            Self::RpeTranslation => (rpe(), Relation::Trans),
            Self::RpeRotation => (rpe(), Relation::AngleDeg),
        }
    }
}

/// The time offset between the overlay's clock and the fit's (docs/math.md §14): the
/// overlay's time `s` is compared with the fit at `s + d`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TimeOffsetChoice {
    /// No offset.
    #[default]
    Off,
    /// A given offset `d`, seconds.
    Seconds(f64),
    /// Estimated by core's search in [-[`OFFSET_RANGE`], [`OFFSET_RANGE`]] seconds,
    /// off the UI thread.
    Estimate,
}

/// How the overlay is compared: the panel's choices.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OverlaySettings {
    /// The alignment.
    pub align: OverlayAlign,
    /// The metric whose statistics are shown and whose errors colour the overlay.
    pub metric: OverlayMetric,
    /// The time offset.
    pub offset: TimeOffsetChoice,
}

/// The time offset a comparison used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppliedOffset {
    /// Seconds added to the overlay's times.
    pub seconds: f64,
    /// Its standard error, seconds, when it was estimated.
    pub std_error: Option<f64>,
}

/// Everything a comparison is computed with, besides the fit and the overlay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scoring {
    /// The alignment.
    pub align: OverlayAlign,
    /// The metric.
    pub metric: OverlayMetric,
    /// The axis a posyaw alignment turns about.
    pub up: UpAxis,
    /// The time offset, if any.
    pub offset: Option<AppliedOffset>,
}

impl Default for Scoring {
    fn default() -> Self {
        let settings = OverlaySettings::default();
        Self {
            align: settings.align,
            metric: settings.metric,
            up: UpAxis::default(),
            offset: None,
        }
    }
}

/// The loaded overlay.
#[derive(Debug, Clone)]
pub struct Overlay {
    /// The file it was read from.
    pub path: PathBuf,
    /// Its poses and timestamps.
    pub trajectory: Arc<Trajectory>,
    /// Bumped on every load, so comparisons know to recompute.
    pub version: u64,
}

/// Why the overlay cannot be compared with a fit.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OverlayProblem {
    /// The overlay file has no timestamps.
    #[error("the overlay has no timestamps: comparing it needs times (TUM or EuRoC)")]
    NoOverlayTimes,
    /// The fit's parameters are not the timestamps.
    #[error(
        "the fit's parameters are not times: choose parameters `time` (the shown poses need timestamps)"
    )]
    NoFitTimes,
    /// Core refused the times or the sampling (every time outside the fit's, say).
    #[error("{0}")]
    Motion(#[from] MotionError),
    /// The alignment cannot be solved on the scored poses.
    #[error("the overlay cannot be aligned by {method}: {source}")]
    Align {
        /// The alignment's name.
        method: &'static str,
        /// Core's reason (too few poses, collinear positions).
        source: MotionError,
    },
    /// The metric cannot be computed on the scored poses.
    #[error("the {metric} cannot be computed: {source}; choose another metric")]
    Metric {
        /// The metric's label.
        metric: &'static str,
        /// Core's reason.
        source: MotionError,
    },
    /// The time offset is being estimated.
    #[error("estimating the time offset…")]
    OffsetPending,
    /// The time-offset search failed (shared: the search's result is kept for the
    /// comparisons made with it).
    #[error("the time offset cannot be estimated: {0}; type an offset or turn it off")]
    Offset(Arc<MotionError>),
}

/// The overlay against one fit: its poses aligned, and their errors at their times.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// What it was computed with.
    pub scoring: Scoring,
    /// The alignment that moves the overlay onto the fit.
    pub alignment: Alignment,
    /// Every overlay pose (scored or not) moved by the alignment, in file order.
    pub aligned: Vec<Pose>,
    /// The overlay indices scored: within the fit's times and outside gaps of its
    /// data, in file order.
    pub scored: Vec<usize>,
    /// The errors of the aligned, scored poses against the fit, for the table and the
    /// plot.
    pub residuals: Residuals,
    /// Their maxima and RMS, for the table shown on every frame.
    pub summary: ResidualSummary,
    /// The chosen metric's errors: one per scored pose (APE), or per pair of
    /// consecutive scored poses (RPE).
    pub errors: Vec<f64>,
    /// Their statistics.
    pub stats: Stats,
    /// The metric's error of each overlay pose (an RPE pair's is its second pose's);
    /// `None` where the pose is not scored.
    pub pose_errors: Vec<Option<f64>>,
    /// Translation and rotation (degrees) error against seconds since the fit's first
    /// time, thinned for plotting.
    pub series: [Vec<[f64; 2]>; 2],
    /// How many overlay poses were outside the fit's times and dropped.
    pub dropped: usize,
    /// How many overlay poses were in gaps of the fit's data and dropped.
    pub in_gaps: usize,
    /// How many overlay poses there are.
    pub total: usize,
}

impl Comparison {
    /// The colour of each overlay pose: its error through the colour map from the
    /// smallest error (0) to the largest (1); [`UNSCORED_COLOUR`] where it has none.
    pub fn pose_colours(&self) -> Vec<Rgb> {
        let (lo, hi) = (self.stats.min, self.stats.max);
        self.pose_errors
            .iter()
            .map(|e| e.map_or(UNSCORED_COLOUR, |e| error_colour(unit_of(e, lo, hi))))
            .collect()
    }
}

/// `e` as a fraction of `[lo, hi]`, 0 when the range is empty.
fn unit_of(e: f64, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        ((e - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The colour map of the overlay's error: viridis, dark blue (0) to yellow (1).
pub fn error_colour(t: f64) -> Rgb {
    let c = colorous::VIRIDIS.eval_continuous(t.clamp(0.0, 1.0));
    [c.r, c.g, c.b].map(|v| f32::from(v) / 255.0)
}

/// `times` moved by `seconds` (nanosecond times stay integers, core's
/// [`shifted`]).
fn shifted_times(times: &Timestamps, seconds: f64) -> Result<Timestamps, MotionError> {
    if seconds == 0.0 {
        return Ok(times.clone());
    }
    let moved = times.iter().map(|t| shifted(t, seconds));
    match times.unit() {
        TimeUnit::Seconds => Timestamps::from_seconds(moved.map(|t| t.as_seconds()).collect()),
        TimeUnit::Nanoseconds => Ok(Timestamps::from_nanoseconds(
            moved.map(|t| t.nanoseconds()).collect(),
        )),
    }
}

/// Compares `overlay` with `motion`, a fit with time axis `time`: the motion sampled
/// at the overlay's times (moved by `scoring`'s offset) within its span and outside the
/// `gaps` of its data; the overlay's poses there aligned to those samples and scored
/// by `scoring`'s alignment and metric (docs/math.md §14).
///
/// # Errors
/// [`OverlayProblem::NoOverlayTimes`], [`OverlayProblem::NoFitTimes`], core's refusal
/// of the times (every time outside or in gaps, a time not expressible in the fit's
/// unit, a vanishing rotation), [`OverlayProblem::Align`] where the alignment cannot
/// be solved (too few poses, collinear positions), [`OverlayProblem::Metric`] where
/// the metric cannot be computed.
pub fn compare(
    motion: &Motion,
    time: Option<&TimeAxis>,
    gaps: Option<&Gaps>,
    overlay: &Trajectory,
    scoring: &Scoring,
) -> Result<Comparison, OverlayProblem> {
    let times = overlay
        .timestamps
        .as_ref()
        .ok_or(OverlayProblem::NoOverlayTimes)?;
    let span = time.ok_or(OverlayProblem::NoFitTimes)?.span();
    let moved = shifted_times(times, scoring.offset.map_or(0.0, |o| o.seconds))?;
    let mut sampled = SampleTimes::at(&moved, span, true)?;
    if let Some(gaps) = gaps {
        sampled = sampled.excluding_gaps(gaps, true)?;
    }
    let scored: Vec<usize> = sampled.kept_indices().collect();
    let kept: Vec<Pose> = scored.iter().map(|&k| overlay.poses[k]).collect();
    let mut frames = Vec::with_capacity(kept.len());
    motion.sample_at(sampled.parameters(), DerivativeOrder::Pose, &mut frames)?;
    let truth: Vec<Pose> = frames.into_iter().map(|f| f.pose).collect();
    let method = scoring.align.method(scoring.up);
    let alignment =
        align(&method, &truth, &kept, None).map_err(|source| OverlayProblem::Align {
            method: method.name(),
            source,
        })?;
    let aligned_kept = alignment.apply_all(&kept);
    let (metric, relation) = scoring.metric.options();
    let label = scoring.metric.label();
    let failed = |source| OverlayProblem::Metric {
        metric: label,
        source,
    };
    let (errors, pairs) = match &metric {
        Metric::Rpe(pairing) => {
            let pairs = rpe_pairs(&aligned_kept, pairing).map_err(failed)?;
            let errors = rpe(&truth, &aligned_kept, &pairs, relation).map_err(failed)?;
            (errors, Some(pairs))
        }
        _ => (ape(&truth, &aligned_kept, relation).map_err(failed)?, None),
    };
    let stats = Stats::new(&errors).ok_or_else(|| {
        failed(MotionError::TooFewPoses {
            found: errors.len(),
            needed: 1,
            why: "for the statistics (a relative error needs two scored poses)",
        })
    })?;
    let mut pose_errors = vec![None; overlay.poses.len()];
    match &pairs {
        None => {
            for (&k, &e) in scored.iter().zip(&errors) {
                pose_errors[k] = Some(e);
            }
        }
        Some(pairs) => {
            for (&(_, j), &e) in pairs.iter().zip(&errors) {
                pose_errors[scored[j]] = Some(e);
            }
        }
    }
    let residuals = Residuals::compute(motion, &aligned_kept, sampled.parameters())?;
    let seconds = |i: f64| {
        sampled
            .times()
            .get(i as usize)
            .map_or(f64::NAN, |t| t.seconds_since(span.first))
    };
    let series = [
        residual_series(residuals.per_pose.iter().map(|r| r.translation)),
        residual_series(residuals.per_pose.iter().map(|r| r.rotation_deg)),
    ]
    .map(|s| s.into_iter().map(|[i, v]| [seconds(i), v]).collect());
    Ok(Comparison {
        scoring: *scoring,
        alignment,
        aligned: alignment.apply_all(&overlay.poses),
        scored,
        summary: residuals.summary(),
        residuals,
        errors,
        stats,
        pose_errors,
        series,
        dropped: sampled.dropped(),
        in_gaps: sampled.in_gaps().map_or(0, |h| h.times),
        total: times.len(),
    })
}

/// The time offset of the poses `poses` at `times` against `motion`, a fit over
/// `span`, by core's search in ±[`OFFSET_RANGE`] seconds with the alignment `align`
/// re-solved at each offset (SE(3) for none or the origin, as motion-cli eval does).
///
/// # Errors
/// Core's refusal: too few poses within the fit's times for every offset tried, an
/// offset not observable (the fit stands still, or moves as the alignment can mimic).
pub fn search_offset(
    motion: &Motion,
    span: &motion_io::TimeSpan,
    times: &Timestamps,
    poses: &[Pose],
    align: AlignMethod,
) -> Result<motion_core::eval::TimeOffset, MotionError> {
    let motion_times = MotionTimes {
        start: span.first.as_seconds(),
        span: span.seconds(),
    };
    let options = OffsetOptions {
        range: (-OFFSET_RANGE, OFFSET_RANGE),
        align: motion_args::offset_alignment(align),
        ..OffsetOptions::default()
    };
    estimate_time_offset(motion, &motion_times, &times.to_seconds(), poses, &options)
}

/// A comparison as last computed, with what it was computed from.
#[derive(Debug)]
pub struct Compared {
    /// The fit it compares with.
    pub fit: Arc<MotionResult>,
    /// The overlay's version.
    pub version: u64,
    /// The scoring asked for (the offset as resolved; none while it is searched).
    pub scoring: Scoring,
    /// Whether the time offset was being estimated.
    pub searching: bool,
    /// The comparison, or why there is none.
    pub outcome: Result<Arc<Comparison>, OverlayProblem>,
}

/// What a time-offset search is for.
#[derive(Debug, Clone)]
struct SearchKey {
    fit: Arc<MotionResult>,
    version: u64,
    align: OverlayAlign,
    up: UpAxis,
}

impl SearchKey {
    fn same(&self, other: &SearchKey) -> bool {
        Arc::ptr_eq(&self.fit, &other.fit)
            && self.version == other.version
            && self.align == other.align
            && self.up == other.up
    }
}

/// What a time-offset search found: the offset, or core's reason.
type Found = Result<AppliedOffset, Arc<MotionError>>;

/// A time-offset search: running on its own thread, or finished.
#[derive(Debug)]
struct OffsetSearch {
    key: SearchKey,
    pending: Option<Receiver<Found>>,
    found: Option<Found>,
}

/// The overlay's state in the app: the file, its reading, and its comparisons.
#[derive(Debug, Default)]
pub struct OverlayState {
    /// The overlay shown.
    pub shown: Option<Overlay>,
    /// The last failed read (the overlay shown stays the last good one).
    pub error: Option<ViewerError>,
    /// The path field's text.
    pub path_text: String,
    /// How the overlay is aligned and scored.
    pub settings: OverlaySettings,
    /// The comparison with each fit, by [`MotionKind::index`].
    pub compared: [Option<Compared>; 3],
    /// Bumped whenever a comparison changes, so the scene knows to redraw the overlay.
    pub generation: u64,
    searches: [Option<OffsetSearch>; 3],
    loader: Loader,
    versions: u64,
    /// Reads the overlay again when its file changes on disk.
    watcher: Option<FileWatcher>,
    reload_at: Option<Instant>,
}

impl OverlayState {
    /// Whether a read is in progress.
    pub fn loading(&self) -> bool {
        self.loader.pending.is_some()
    }

    /// The topics of poses of the overlay's bag last read or tried (with the one
    /// chosen), when it has several: what the overlay's topic chooser lists.
    pub fn bag_topics(&self) -> Option<&BagTopics> {
        self.loader.bag.as_ref().filter(|b| b.topics.len() > 1)
    }

    /// The overlay's comparison with the fit `kind`, when both are there.
    pub fn comparison(&self, kind: MotionKind) -> Option<&Result<Arc<Comparison>, OverlayProblem>> {
        self.compared[kind.index()].as_ref().map(|c| &c.outcome)
    }

    /// Whether a time-offset search is running.
    pub fn searching(&self) -> bool {
        self.searches.iter().flatten().any(|s| s.pending.is_some())
    }

    /// The comparison the view draws: with the dual-quaternion fit, else the polar
    /// one.
    pub fn drawn(&self) -> Option<&Arc<Comparison>> {
        [MotionKind::DualQuat, MotionKind::Polar]
            .into_iter()
            .find_map(|kind| self.comparison(kind)?.as_ref().ok())
    }

    /// Takes the searches that finished.
    fn poll_searches(&mut self) {
        for slot in &mut self.searches {
            let Some(search) = slot else { continue };
            let Some(rx) = &search.pending else { continue };
            match rx.try_recv() {
                Ok(found) => {
                    search.found = Some(found);
                    search.pending = None;
                }
                Err(TryRecvError::Empty) => {}
                // its thread ended without a result: the next comparison starts another
                Err(TryRecvError::Disconnected) => *slot = None,
            }
        }
    }

    fn handle(&mut self, loaded: Loaded, wake: impl Fn() + Send + 'static) {
        match (loaded.result, loaded.source.path()) {
            (Ok(trajectory), Some(path)) => {
                let watched = self.watcher.as_ref().map(FileWatcher::path);
                if watched != std::path::absolute(path).ok().as_deref() {
                    // not watched, the overlay still shows; the main file's note says why
                    self.watcher = FileWatcher::new(path, wake).ok();
                }
                self.versions += 1;
                self.path_text = path.display().to_string();
                self.shown = Some(Overlay {
                    path: path.clone(),
                    trajectory: Arc::new(trajectory),
                    version: self.versions,
                });
                self.error = None;
            }
            (Ok(_), None) => {}
            (Err(error), _) => self.error = Some(error),
        }
    }
}

impl ViewerApp {
    /// Starts reading the overlay at `path` (the overlay shown stays until it has
    /// been read).
    pub(super) fn open_overlay(&mut self, path: PathBuf) {
        self.overlay.path_text = path.display().to_string();
        let wake = self.waker();
        self.overlay.loader.start(Request::Path(path), false, wake);
    }

    /// Reads the overlay's bag of [`OverlayState::bag_topics`] from `topic` (its only
    /// topic of poses for `None`), now and on every reload.
    pub(super) fn choose_overlay_topic(&mut self, topic: Option<String>) {
        let state = &mut self.overlay;
        let Some(path) = state.loader.bag.as_ref().map(|b| b.path.clone()) else {
            return;
        };
        state.loader.topic = topic.map(|t| (path.clone(), t));
        // a topic chosen replaces `--overlay-tf`'s chain for this bag
        state.loader.tf = state.loader.tf.take().filter(|(file, _)| *file != path);
        let reload = state.shown.as_ref().is_some_and(|o| o.path == path);
        let wake = self.waker();
        self.overlay.loader.start(Request::Path(path), reload, wake);
    }

    /// Sets the topic read from the overlay's bag at `path` (`--overlay-topic`).
    pub(super) fn set_overlay_topic(&mut self, topic: Option<(PathBuf, String)>) {
        self.overlay.loader.topic = topic;
    }

    /// Sets the chain of transforms read from the overlay's bag at `path`
    /// (`--overlay-tf`).
    pub(super) fn set_overlay_tf(&mut self, tf: Option<(PathBuf, motion_io::TfChain)>) {
        self.overlay.loader.tf = tf;
    }

    /// Removes the overlay.
    pub(super) fn close_overlay(&mut self) {
        self.overlay.loader.pending = None;
        // no overlay, no topics to choose from
        self.overlay.loader.bag = None;
        self.overlay.watcher = None;
        self.overlay.reload_at = None;
        self.overlay.shown = None;
        self.overlay.error = None;
        self.overlay.compared = Default::default();
        self.overlay.searches = Default::default();
        self.overlay.generation += 1;
    }

    /// Takes a finished read of the overlay, and reads it again a moment after its
    /// file changed on disk.
    pub(crate) fn poll_overlay(&mut self) {
        self.overlay.poll_searches();
        if let Some(loaded) = self.overlay.loader.poll() {
            let wake = self.waker();
            self.overlay.handle(loaded, wake);
        }
        let state = &mut self.overlay;
        if state.watcher.as_ref().is_some_and(FileWatcher::changed) {
            state.reload_at = Some(Instant::now() + super::files::RELOAD_DELAY);
        }
        if let Some(at) = state.reload_at
            && Instant::now() >= at
        {
            state.reload_at = None;
            if let Some(path) = state.shown.as_ref().map(|o| o.path.clone()) {
                let wake = self.waker();
                self.overlay.loader.start(Request::Path(path), true, wake);
            }
        }
    }

    /// When the overlay's file is to be read again, if it changed.
    pub(crate) fn overlay_reload_at(&self) -> Option<Instant> {
        self.overlay.reload_at
    }

    /// Waits up to `timeout` for the overlay's pending read; true when one was pending.
    pub(crate) fn wait_overlay(&mut self, timeout: std::time::Duration) -> bool {
        if !self.overlay.loading() {
            return false;
        }
        if let Some(loaded) = self.overlay.loader.wait(timeout) {
            let wake = self.waker();
            self.overlay.handle(loaded, wake);
        }
        true
    }

    /// Compares the overlay with each shown fit whose motion, overlay or scoring
    /// changed since the last comparison (once per change, not per frame). An offset
    /// to estimate is searched for on its own thread first.
    pub(crate) fn update_comparisons(&mut self) {
        let settings = self.overlay.settings;
        let up = self.settings.up;
        if settings.offset != TimeOffsetChoice::Estimate {
            // a search no longer asked for is dropped (its thread's result with it); a
            // finished one is kept for when it is asked for again
            for search in &mut self.overlay.searches {
                if search.as_ref().is_some_and(|s| s.pending.is_some()) {
                    *search = None;
                }
            }
        }
        for kind in [MotionKind::DualQuat, MotionKind::Polar] {
            let i = kind.index();
            let fit = self.motion(kind).filter(|r| r.residuals.is_some()).cloned();
            let (Some(fit), Some(overlay)) = (fit, self.overlay.shown.clone()) else {
                if self.overlay.compared[i].take().is_some() {
                    self.overlay.generation += 1;
                }
                self.overlay.searches[i] = None;
                continue;
            };
            let offset = match settings.offset {
                TimeOffsetChoice::Off => Ok(None),
                TimeOffsetChoice::Seconds(seconds) => Ok(Some(AppliedOffset {
                    seconds,
                    std_error: None,
                })),
                TimeOffsetChoice::Estimate => {
                    let key = SearchKey {
                        fit: fit.clone(),
                        version: overlay.version,
                        align: settings.align,
                        up,
                    };
                    self.offset_search(i, key, &overlay)
                }
            };
            let searching = matches!(offset, Err(OverlayProblem::OffsetPending));
            let scoring = Scoring {
                align: settings.align,
                metric: settings.metric,
                up,
                offset: offset.as_ref().ok().copied().flatten(),
            };
            let current = self.overlay.compared[i].as_ref().is_some_and(|c| {
                Arc::ptr_eq(&c.fit, &fit)
                    && c.version == overlay.version
                    && c.scoring == scoring
                    && c.searching == searching
            });
            if current {
                continue;
            }
            // while the offset is searched for, the comparison of the same fit and
            // overlay stays shown, so the view does not jump to the overlay as read
            let shown = self.overlay.compared[i]
                .as_ref()
                .filter(|c| searching && Arc::ptr_eq(&c.fit, &fit) && c.version == overlay.version)
                .and_then(|c| c.outcome.as_ref().ok().cloned());
            if let Some(previous) = shown {
                if let Some(c) = &mut self.overlay.compared[i] {
                    c.searching = true;
                    c.scoring = scoring;
                    c.outcome = Ok(previous);
                }
                continue;
            }
            let outcome = offset.and_then(|_| {
                compare(
                    &fit.design.motion,
                    fit.time.as_ref(),
                    fit.gaps.as_deref(),
                    &overlay.trajectory,
                    &scoring,
                )
                .map(Arc::new)
            });
            self.overlay.compared[i] = Some(Compared {
                fit,
                version: overlay.version,
                scoring,
                searching,
                outcome,
            });
            self.overlay.generation += 1;
        }
    }

    /// The estimated offset for slot `i`: found, failed, or being searched for
    /// ([`OverlayProblem::OffsetPending`]; a search for `key` is started if none is).
    fn offset_search(
        &mut self,
        i: usize,
        key: SearchKey,
        overlay: &Overlay,
    ) -> Result<Option<AppliedOffset>, OverlayProblem> {
        if let Some(search) = &self.overlay.searches[i]
            && search.key.same(&key)
        {
            return match &search.found {
                Some(Ok(found)) => Ok(Some(*found)),
                Some(Err(e)) => Err(OverlayProblem::Offset(e.clone())),
                None => Err(OverlayProblem::OffsetPending),
            };
        }
        let span = match key.fit.time.as_ref() {
            Some(axis) => axis.span(),
            None => return Err(OverlayProblem::NoFitTimes),
        };
        if overlay.trajectory.timestamps.is_none() {
            return Err(OverlayProblem::NoOverlayTimes);
        }
        let (tx, rx) = mpsc::channel();
        let (fit, trajectory) = (key.fit.clone(), overlay.trajectory.clone());
        let method = key.align.method(key.up);
        let search = move || -> Found {
            let found = match trajectory.timestamps.as_ref() {
                Some(t) => search_offset(&fit.design.motion, &span, t, &trajectory.poses, method),
                // checked above; an overlay without times has no time to offset
                None => Err(MotionError::TooFewPoses {
                    found: 0,
                    needed: 1,
                    why: "with timestamps to search for a time offset",
                }),
            };
            found
                .map(|t| AppliedOffset {
                    seconds: t.offset,
                    std_error: Some(t.std_error),
                })
                .map_err(Arc::new)
        };
        let wake = self.waker();
        // thousands of poses take seconds: the search runs beside the UI
        let (tx_search, search_here) = (search.clone(), search);
        let spawned = std::thread::Builder::new()
            .name("motion-viewer time offset".to_owned())
            .spawn(move || {
                // a search no longer wanted has dropped its receiver
                let _ = tx.send(tx_search());
                wake();
            });
        let (pending, found) = match spawned {
            Ok(_) => (Some(rx), None),
            // no thread to be had: searched here, slow but right
            Err(_) => (None, Some(search_here())),
        };
        let outcome = match &found {
            Some(Ok(f)) => Ok(Some(*f)),
            Some(Err(e)) => Err(OverlayProblem::Offset(e.clone())),
            None => Err(OverlayProblem::OffsetPending),
        };
        self.overlay.searches[i] = Some(OffsetSearch {
            key,
            pending,
            found,
        });
        outcome
    }
}

/// Adds the overlay's path and markers (every k-th beyond `max_bodies`, the ends kept;
/// a shape of their own, so that no colour of the error's passes for a data pose) to
/// `scene`, its bounds and framing points. With a `comparison` the overlay is drawn
/// aligned and coloured by its error ([`Comparison::pose_colours`]; the path blends
/// them from pose to pose), else as read, in [`OVERLAY_COLOUR`].
pub fn draw(
    scene: &mut SceneData,
    overlay: &Trajectory,
    comparison: Option<&Comparison>,
    max_bodies: usize,
) {
    let (poses, colours) = match comparison.filter(|c| c.aligned.len() == overlay.poses.len()) {
        Some(c) => (c.aligned.as_slice(), c.pose_colours()),
        None => (
            overlay.poses.as_slice(),
            vec![OVERLAY_COLOUR; overlay.poses.len()],
        ),
    };
    let size = scene.body_size * OVERLAY_BODY;
    for (w, c) in poses.windows(2).zip(colours.windows(2)) {
        scene.segments.push(blended_segment(
            pose_origin(&w[0]),
            pose_origin(&w[1]),
            OVERLAY_WIDTH,
            c[0],
            c[1],
        ));
    }
    let stride = poses.len().div_ceil(max_bodies.max(1)).max(1);
    for (k, (pose, &colour)) in poses.iter().zip(&colours).enumerate() {
        if k % stride == 0 || k + 1 == poses.len() {
            scene
                .markers
                .push(mesh_instance(pose_matrix(pose), size, colour));
        }
    }
    let points: Vec<_> = poses.iter().map(pose_origin).collect();
    if let Some(b) = Bounds::around(points.iter().copied()) {
        let b = b.inflated(size);
        scene.bounds = Some(scene.bounds.map_or(b, |s| s.union(b)));
    }
    // a few thousand points frame it, as the scene's own are thinned
    let step = points.len().div_ceil(2000).max(1);
    scene.frame_points.extend(points.iter().step_by(step));
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::Pose;
    use motion_core::design::{ControlOptions, control_motion};
    use motion_io::{Time, TimeSpan, TimeUnit, Timestamps};

    fn line() -> Motion {
        let b = Pose::try_from_xyzw([0., 0., 0., 1.], [4., 0., 0.]).unwrap();
        let options = ControlOptions {
            degree: 1,
            radius: Some(1.0),
            ..Default::default()
        };
        control_motion(&[Pose::identity(), b], &options)
            .unwrap()
            .motion
    }

    /// The overlay as read: no alignment, the APE's translation.
    fn unaligned() -> Scoring {
        Scoring {
            align: OverlayAlign::None,
            ..Scoring::default()
        }
    }

    fn at(x: f64, y: f64) -> Pose {
        Pose::try_from_xyzw([0., 0., 0., 1.], [x, y, 0.]).unwrap()
    }

    #[test]
    fn errors_are_at_the_overlays_times_and_outside_ones_are_dropped() {
        // the motion moves 1 unit per second from t = 10 to 14
        let axis = TimeAxis::new(TimeSpan {
            first: Time::Seconds(10.0),
            last: Time::Seconds(14.0),
        })
        .unwrap();
        let times =
            Timestamps::parse_texts(["9.5", "11.0", "12.5", "15"], TimeUnit::Seconds).unwrap();
        let poses = vec![at(0., 0.), at(1., 0.3), at(2.5, -0.4), at(5., 0.)];
        let overlay = Trajectory::from_poses(poses, Some(times));
        let c = compare(&line(), Some(&axis), None, &overlay, &unaligned()).unwrap();
        assert_eq!((c.dropped, c.total), (2, 4));
        let errors: Vec<f64> = c.residuals.per_pose.iter().map(|r| r.translation).collect();
        assert!((errors[0] - 0.3).abs() < 1e-12 && (errors[1] - 0.4).abs() < 1e-12);
        assert_eq!(
            c.series[0][0][0], 1.0,
            "x: seconds since the fit's first time"
        );
        assert_eq!(c.series[0][1][0], 2.5);

        let untimed = Trajectory::from_poses(vec![at(0., 0.)], None);
        assert!(matches!(
            compare(&line(), Some(&axis), None, &untimed, &unaligned()),
            Err(OverlayProblem::NoOverlayTimes)
        ));
        assert!(matches!(
            compare(&line(), None, None, &overlay, &unaligned()),
            Err(OverlayProblem::NoFitTimes)
        ));
        let twenty = Timestamps::parse_texts(["20"], TimeUnit::Seconds).unwrap();
        let late = Trajectory::from_poses(vec![at(0., 0.)], Some(twenty));
        let e = compare(&line(), Some(&axis), None, &late, &unaligned()).unwrap_err();
        assert!(
            matches!(e, OverlayProblem::Motion(MotionError::TimesOutside { .. })),
            "{e}"
        );
    }

    #[test]
    fn overlay_poses_in_gaps_of_the_fits_data_are_dropped() {
        use motion_core::gaps::MaxGap;
        let axis = TimeAxis::new(TimeSpan {
            first: Time::Seconds(10.0),
            last: Time::Seconds(14.0),
        })
        .unwrap();
        // the fit's data: 10, 10.5, 11, then nothing until 14
        let data = Timestamps::parse_texts(["10", "10.5", "11", "14"], TimeUnit::Seconds).unwrap();
        let gaps = Gaps::of(&data, MaxGap::MedianSteps);
        assert_eq!(
            gaps.gaps().len(),
            0,
            "3 s is within 10 median steps of 0.5 s"
        );
        let gaps = Gaps::of(&data, MaxGap::seconds(1.0).unwrap());
        let times =
            Timestamps::parse_texts(["9", "10.5", "11", "12", "13.5", "14"], TimeUnit::Seconds)
                .unwrap();
        let poses = vec![
            at(0., 0.),
            at(0.5, 0.1),
            at(1., 0.2),
            at(2., 0.),
            at(3.5, 0.),
            at(4., 0.3),
        ];
        let overlay = Trajectory::from_poses(poses, Some(times));
        let c = compare(&line(), Some(&axis), Some(&gaps), &overlay, &unaligned()).unwrap();
        assert_eq!((c.dropped, c.in_gaps, c.total), (1, 2, 6));
        // the gap's ends stay: 11 and 14 are data times
        let errors: Vec<f64> = c.residuals.per_pose.iter().map(|r| r.translation).collect();
        assert_eq!(errors.len(), 3);
        assert!((errors[0] - 0.1).abs() < 1e-12 && (errors[2] - 0.3).abs() < 1e-12);
        assert_eq!(
            c.series[0].iter().map(|p| p[0]).collect::<Vec<_>>(),
            [0.5, 1.0, 4.0]
        );
        // every pose in a gap: no comparison, core's reason
        let middle = Timestamps::parse_texts(["12"], TimeUnit::Seconds).unwrap();
        let lone = Trajectory::from_poses(vec![at(2., 0.)], Some(middle));
        let e = compare(&line(), Some(&axis), Some(&gaps), &lone, &unaligned()).unwrap_err();
        assert!(
            matches!(e, OverlayProblem::Motion(MotionError::TimesInGap(_))),
            "{e}"
        );
    }

    #[test]
    fn drawing_adds_a_path_and_markers_in_the_overlay_colour() {
        let overlay = Trajectory::from_poses((0..10).map(|k| at(k as f64, 0.)).collect(), None);
        let mut scene = SceneData {
            body_size: 1.0,
            ..Default::default()
        };
        draw(&mut scene, &overlay, None, 4);
        assert_eq!(scene.segments.len(), 9);
        // every 3rd of 10: 0, 3, 6 and the last, 9
        assert_eq!(scene.markers.len(), 4);
        assert!(scene.bodies.is_empty(), "bodies are the data's");
        assert_eq!(scene.markers[3][12], 9.0);
        assert!(scene.markers.iter().all(|b| b[16..19] == OVERLAY_COLOUR));
        let b = scene.bounds.unwrap();
        assert!(b.min.x < 0.0 && b.max.x > 9.0);
    }

    use motion_core::Method;
    use motion_core::nalgebra::{UnitQuaternion, Vector3};

    /// A ground truth that turns and climbs, from t = 10 s to 20 s.
    fn curve() -> (Motion, TimeAxis) {
        let control = [
            ([0., 0., 0.], 0.0),
            ([4., 1., 0.5], 0.4),
            ([5., 6., 1.], 1.2),
            ([0., 8., 0.], 2.0),
            ([-3., 3., 2.], 2.6),
            ([-1., -2., 1.], 3.1),
        ];
        let poses: Vec<Pose> = control
            .iter()
            .map(|&(p, yaw)| {
                Pose::new(
                    UnitQuaternion::from_euler_angles(0.1 * yaw, -0.05 * yaw, yaw),
                    Vector3::from(p),
                )
            })
            .collect();
        let options = ControlOptions {
            degree: 3,
            method: Method::DualQuat,
            radius: Some(1.0),
            ..Default::default()
        };
        let motion = control_motion(&poses, &options).unwrap().motion;
        let axis = TimeAxis::new(TimeSpan {
            first: Time::Seconds(10.0),
            last: Time::Seconds(20.0),
        })
        .unwrap();
        (motion, axis)
    }

    /// The ground truth's poses at 101 times 0.1 s apart, each moved by `frame`, the
    /// estimate's times `lag` seconds behind the ground truth's.
    fn estimate(motion: &Motion, frame: &Alignment, lag: f64) -> Trajectory {
        let seconds: Vec<f64> = (0..=100).map(|k| 10.0 + 0.1 * f64::from(k)).collect();
        let poses = seconds
            .iter()
            .map(|s| frame.apply(&motion.pose_at((s - 10.0) / 10.0).unwrap()))
            .collect();
        let times = seconds.iter().map(|s| s - lag).collect();
        Trajectory::from_poses(poses, Some(Timestamps::from_seconds(times).unwrap()))
    }

    fn scoring(align: OverlayAlign, offset: Option<f64>) -> Scoring {
        Scoring {
            align,
            offset: offset.map(|seconds| AppliedOffset {
                seconds,
                std_error: None,
            }),
            ..Scoring::default()
        }
    }

    /// A frame turned, shifted and scaled by `scale`.
    fn frame(scale: f64) -> Alignment {
        Alignment {
            rotation: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
            translation: Vector3::new(2.0, -1.0, 0.5),
            scale,
        }
    }

    #[test]
    fn se3_aligns_a_rigidly_moved_estimate_onto_its_ground_truth() {
        let (motion, axis) = curve();
        let moved = estimate(&motion, &frame(1.0), 0.0);
        let c = compare(
            &motion,
            Some(&axis),
            None,
            &moved,
            &scoring(OverlayAlign::Se3, None),
        )
        .unwrap();
        assert_eq!(c.stats.count, 101);
        assert!(c.stats.rmse < 1e-9, "{}", c.stats.rmse);
        assert!(c.summary.rms_rotation_deg < 1e-6);
        // the aligned overlay is the ground truth, pose for pose
        let last = motion.pose_at(1.0).unwrap();
        assert!((c.aligned[100].translation() - last.translation()).norm() < 1e-9);
        // as read, far off
        let none = compare(&motion, Some(&axis), None, &moved, &unaligned()).unwrap();
        assert!(none.stats.rmse > 1.0, "{}", none.stats.rmse);
    }

    #[test]
    fn without_alignment_the_error_is_the_known_shift() {
        let (motion, axis) = curve();
        let shift = Alignment {
            translation: Vector3::new(0.3, 0.4, 0.0),
            ..Alignment::identity()
        };
        let moved = estimate(&motion, &shift, 0.0);
        let c = compare(&motion, Some(&axis), None, &moved, &unaligned()).unwrap();
        for v in [
            c.stats.rmse,
            c.stats.mean,
            c.stats.median,
            c.stats.min,
            c.stats.max,
        ] {
            assert!((v - 0.5).abs() < 1e-12, "{v}");
        }
        assert!(c.stats.std < 1e-12);
        // the origin alignment takes the shift out too
        let origin = scoring(OverlayAlign::Origin, None);
        let o = compare(&motion, Some(&axis), None, &moved, &origin).unwrap();
        assert!(o.stats.rmse < 1e-9, "{}", o.stats.rmse);
    }

    #[test]
    fn sim3_recovers_the_scale_that_se3_cannot() {
        let (motion, axis) = curve();
        let moved = estimate(&motion, &frame(2.5), 0.0);
        let sim3 = compare(
            &motion,
            Some(&axis),
            None,
            &moved,
            &scoring(OverlayAlign::Sim3, None),
        )
        .unwrap();
        assert!(
            (sim3.alignment.scale - 1.0 / 2.5).abs() < 1e-9,
            "{}",
            sim3.alignment.scale
        );
        assert!(sim3.stats.rmse < 1e-9, "{}", sim3.stats.rmse);
        let se3 = compare(
            &motion,
            Some(&axis),
            None,
            &moved,
            &scoring(OverlayAlign::Se3, None),
        )
        .unwrap();
        assert_eq!(se3.alignment.scale, 1.0);
        assert!(se3.stats.rmse > 0.5, "{}", se3.stats.rmse);
    }

    #[test]
    fn the_worst_pose_takes_the_top_of_the_colour_map() {
        let (motion, axis) = curve();
        let mut moved = estimate(&motion, &frame(1.0), 0.0);
        // pose 40 off by 30 cm, pose 70 by 10 cm
        for (k, d) in [(40, 0.3), (70, 0.1)] {
            let p = moved.poses[k];
            moved.poses[k] = Pose::new(*p.rotation(), p.translation() + Vector3::new(0.0, 0.0, d));
        }
        let c = compare(
            &motion,
            Some(&axis),
            None,
            &moved,
            &scoring(OverlayAlign::Se3, None),
        )
        .unwrap();
        let worst = (0..101)
            .max_by(|&a, &b| {
                c.pose_errors[a]
                    .unwrap()
                    .total_cmp(&c.pose_errors[b].unwrap())
            })
            .unwrap();
        assert_eq!(worst, 40);
        let colours = c.pose_colours();
        assert_eq!(colours[40], error_colour(1.0));
        assert_ne!(colours[70], error_colour(1.0));
        let best = (0..101)
            .min_by(|&a, &b| {
                c.pose_errors[a]
                    .unwrap()
                    .total_cmp(&c.pose_errors[b].unwrap())
            })
            .unwrap();
        assert_eq!(colours[best], error_colour(0.0));
        // viridis: dark blue at the bottom, yellow at the top
        let [r, g, b] = error_colour(1.0);
        assert!(r > 0.9 && g > 0.8 && b < 0.3);
        // drawn so: the body of pose 40 (every body drawn) and its path segments
        let mut scene = SceneData {
            body_size: 1.0,
            ..Default::default()
        };
        draw(&mut scene, &moved, Some(&c), 1000);
        assert_eq!(scene.markers.len(), 101);
        assert_eq!(scene.markers[40][16..19], error_colour(1.0));
        assert_eq!(
            scene.markers[40][12] as f64,
            c.aligned[40].translation().x as f32 as f64
        );
        assert_eq!(scene.segments.len(), 100);
        // the path's colours are its poses': segment 39 ends, and 40 starts, in the top
        assert_eq!(scene.segments[39][12..15], error_colour(1.0));
        assert_eq!(scene.segments[40][8..11], error_colour(1.0));
        assert_eq!(scene.segments[40][12..15], colours[41]);
    }

    #[test]
    fn rpe_errors_colour_the_second_pose_of_each_pair() {
        let (motion, axis) = curve();
        let times = Timestamps::from_seconds(vec![9.0, 11.0, 12.0, 13.0, 14.0]).unwrap();
        let poses = [11.0, 11.0, 12.0, 13.0, 14.0]
            .map(|s| motion.pose_at((s - 10.0) / 10.0).unwrap())
            .to_vec();
        let overlay = Trajectory::from_poses(poses, Some(times));
        let rpe = Scoring {
            metric: OverlayMetric::RpeTranslation,
            ..unaligned()
        };
        let c = compare(&motion, Some(&axis), None, &overlay, &rpe).unwrap();
        assert_eq!(c.stats.count, 3, "pairs of the 4 scored poses");
        assert!(c.stats.max < 1e-9);
        assert_eq!(c.pose_errors[0], None, "outside the fit's times");
        assert_eq!(c.pose_errors[1], None, "starts the first pair");
        assert!(c.pose_errors[2..].iter().all(Option::is_some));
        assert_eq!(c.pose_colours()[0], UNSCORED_COLOUR);
    }

    #[test]
    fn a_given_time_offset_moves_the_overlays_times() {
        let (motion, axis) = curve();
        // the estimate's clock 0.2 s behind; its first and last 0.2 s stay inside
        let lagging = estimate(&motion, &Alignment::identity(), 0.2);
        let off = compare(&motion, Some(&axis), None, &lagging, &unaligned()).unwrap();
        assert!(off.stats.rmse > 0.05, "{}", off.stats.rmse);
        let on = compare(
            &motion,
            Some(&axis),
            None,
            &lagging,
            &scoring(OverlayAlign::None, Some(0.2)),
        )
        .unwrap();
        assert!(on.stats.rmse < 1e-9, "{}", on.stats.rmse);
        assert_eq!(on.scoring.offset.map(|o| o.seconds), Some(0.2));
        // the search finds it, with its standard error
        let times = lagging.timestamps.as_ref().unwrap();
        let found = search_offset(
            &motion,
            &axis.span(),
            times,
            &lagging.poses,
            AlignMethod::Se3,
        )
        .unwrap();
        assert!((found.offset - 0.2).abs() < 1e-6, "{}", found.offset);
        assert!(found.std_error.is_finite() && found.std_error < 1e-3);
    }

    #[test]
    fn an_offset_the_motion_cannot_show_is_refused_with_what_to_do() {
        // along a straight line at constant speed a time shift is a translation, which
        // the alignment takes
        let seconds = (0..41).map(|k| 10.0 + 0.1 * f64::from(k)).collect();
        let times = Timestamps::from_seconds(seconds).unwrap();
        let poses = (0..41).map(|k| at(0.1 * f64::from(k), 0.)).collect();
        let overlay = Trajectory::from_poses(poses, Some(times));
        let span = TimeSpan {
            first: Time::Seconds(10.0),
            last: Time::Seconds(14.0),
        };
        let times = overlay.timestamps.as_ref().unwrap();
        let e = search_offset(&line(), &span, times, &overlay.poses, AlignMethod::Se3).unwrap_err();
        let text = OverlayProblem::Offset(Arc::new(e)).to_string();
        assert!(
            text.starts_with("the time offset cannot be estimated: ")
                && text.ends_with("; type an offset or turn it off"),
            "{text}"
        );
    }

    #[test]
    fn alignments_that_cannot_be_solved_say_why() {
        let (motion, axis) = curve();
        let times = Timestamps::from_seconds(vec![11.0, 12.0]).unwrap();
        let two = [11.0, 12.0].map(|s| motion.pose_at((s - 10.0) / 10.0).unwrap());
        let overlay = Trajectory::from_poses(two.to_vec(), Some(times));
        let e = compare(
            &motion,
            Some(&axis),
            None,
            &overlay,
            &scoring(OverlayAlign::Se3, None),
        )
        .unwrap_err();
        assert!(
            matches!(e, OverlayProblem::Align { method: "se3", .. }),
            "{e:?}"
        );
        let text = e.to_string();
        assert!(
            text.contains("aligned by se3") && text.contains("3"),
            "{text}"
        );
        // collinear positions leave the rotation about their line free
        let axis4 = TimeAxis::new(TimeSpan {
            first: Time::Seconds(10.0),
            last: Time::Seconds(14.0),
        })
        .unwrap();
        let times = Timestamps::from_seconds(vec![10.5, 11.0, 12.0, 13.0]).unwrap();
        let straight = Trajectory::from_poses(
            vec![at(0.5, 0.), at(1., 0.), at(2., 0.), at(3., 0.)],
            Some(times),
        );
        let e = compare(
            &line(),
            Some(&axis4),
            None,
            &straight,
            &scoring(OverlayAlign::Sim3, None),
        )
        .unwrap_err();
        assert!(
            matches!(e, OverlayProblem::Align { method: "sim3", .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("lie on one line"), "{e}");
    }

    #[test]
    fn the_overlay_choices_are_actions_and_not_undoable_steps() {
        use crate::app::Action;
        use crate::app::history::Edit;
        let mut app =
            ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}));
        assert_eq!(app.overlay().settings, OverlaySettings::default());
        assert_eq!(
            app.overlay().settings.align,
            OverlayAlign::Se3,
            "se3 by default"
        );
        let actions = [
            Action::SetOverlayAlign(OverlayAlign::Sim3),
            Action::SetOverlayMetric(OverlayMetric::RpeRotation),
            Action::SetOverlayOffset(TimeOffsetChoice::Seconds(0.25)),
        ];
        for action in actions {
            assert_eq!(Edit::of(&action), None, "{action:?}");
            app.apply(action);
        }
        assert_eq!(
            app.overlay().settings,
            OverlaySettings {
                align: OverlayAlign::Sim3,
                metric: OverlayMetric::RpeRotation,
                offset: TimeOffsetChoice::Seconds(0.25),
            }
        );
        // no overlay, nothing to compare or search
        app.update_comparisons();
        assert!(app.overlay().drawn().is_none() && !app.overlay().searching());
    }

    /// `trajectory` as a TUM file.
    fn tum(trajectory: &Trajectory) -> String {
        let times = trajectory.timestamps.as_ref().unwrap();
        let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
        for (k, p) in trajectory.poses.iter().enumerate() {
            let (t, q) = (p.translation(), p.rotation_xyzw());
            text += &format!(
                "{} {} {} {} {} {} {} {}\n",
                times.get(k).unwrap().as_seconds(),
                t[0],
                t[1],
                t[2],
                q[0],
                q[1],
                q[2],
                q[3]
            );
        }
        text
    }

    #[test]
    fn the_app_estimates_the_offset_beside_the_ui_and_then_aligns_with_it() {
        use crate::app::Action;
        use std::time::Duration;
        let dir = tempfile::tempdir().unwrap();
        let (motion, _) = curve();
        let (truth, lagging) = (dir.path().join("truth.tum"), dir.path().join("est.tum"));
        std::fs::write(&truth, tum(&estimate(&motion, &Alignment::identity(), 0.0))).unwrap();
        // the estimate in another frame, its clock 0.2 s behind
        std::fs::write(&lagging, tum(&estimate(&motion, &frame(1.0), 0.2))).unwrap();
        let args = crate::cli::Args {
            file: Some(truth),
            overlay: Some(lagging),
            ..Default::default()
        };
        let mut app = ViewerApp::with_wake(Default::default(), &args, Arc::new(|| {}));
        assert!(app.wait_idle(Duration::from_secs(60)));
        app.update_comparisons();
        let rmse = |app: &ViewerApp| match app.overlay().comparison(MotionKind::DualQuat) {
            Some(Ok(c)) => c.stats.rmse,
            other => panic!("no comparison: {other:?}"),
        };
        let unshifted = rmse(&app);
        assert!(unshifted > 0.05, "{unshifted}");

        app.apply(Action::SetOverlayOffset(TimeOffsetChoice::Estimate));
        app.update_comparisons();
        assert!(app.overlay().searching());
        assert_eq!(rmse(&app), unshifted, "the last comparison shown meanwhile");
        assert!(!app.is_idle(), "a search keeps the app busy");
        assert!(app.wait_idle(Duration::from_secs(120)));
        app.update_comparisons();
        let Some(Ok(c)) = app.overlay().comparison(MotionKind::DualQuat) else {
            panic!("no comparison after the search");
        };
        let offset = c.scoring.offset.unwrap();
        // the fit of the truth's poses is nearly the curve they were sampled from
        assert!((offset.seconds - 0.2).abs() < 5e-3, "{}", offset.seconds);
        assert!(offset.std_error.is_some_and(|s| s < 5e-3));
        assert!(
            c.stats.rmse < 0.2 * unshifted,
            "{} then {}",
            unshifted,
            c.stats.rmse
        );
        assert!(c.stats.rmse < 0.01, "{}", c.stats.rmse);
    }

    #[test]
    fn an_overlay_bag_of_two_topics_lists_them_and_reads_the_one_chosen() {
        use crate::app::Action;
        use crate::app::history::Edit;
        use crate::input::load::test_bags;
        use clap::Parser as _;
        use std::time::Duration;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.mcap");
        std::fs::write(&path, test_bags::bag(&["/a", "/b"], 6)).unwrap();
        let mut app =
            ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}));
        app.apply(Action::OpenOverlay(path.clone()));
        assert!(app.wait_idle(Duration::from_secs(60)));
        // none chosen: the error names the candidates, and the chooser lists them
        let e = app.overlay().error.as_ref().map(ToString::to_string);
        let e = e.unwrap_or_default();
        assert!(
            e.contains("several topics of poses") && e.contains("/a") && e.contains("/b"),
            "{e}"
        );
        assert!(app.overlay().shown.is_none());
        let bag = app.overlay().bag_topics().unwrap();
        let names: Vec<&str> = bag.topics.iter().map(|t| t.name.as_str()).collect();
        assert_eq!((names, bag.chosen.as_deref()), (vec!["/a", "/b"], None));
        assert_eq!(app.bag_topics(), None, "the input is not the overlay's bag");

        let choose = Action::SetOverlayTopic(Some("/b".to_owned()));
        assert_eq!(Edit::of(&choose), None, "not an undoable step");
        app.apply(choose);
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.overlay().error.is_none(), "{:?}", app.overlay().error);
        let shown = app.overlay().shown.as_ref().unwrap();
        assert_eq!(shown.trajectory.poses.len(), 6);
        assert!(shown.trajectory.poses[4].approx_eq(&test_bags::pose(1, 4), 1e-12));
        assert_eq!(
            app.overlay().bag_topics().unwrap().chosen.as_deref(),
            Some("/b")
        );
        // the other topic replaces it
        app.apply(Action::SetOverlayTopic(Some("/a".to_owned())));
        assert!(app.wait_idle(Duration::from_secs(60)));
        let shown = app.overlay().shown.as_ref().unwrap();
        assert!(shown.trajectory.poses[4].approx_eq(&test_bags::pose(0, 4), 1e-12));
        app.apply(Action::CloseOverlay);
        assert_eq!(
            app.overlay().bag_topics(),
            None,
            "closed: nothing to choose"
        );

        // --overlay-topic reads it from the start
        let file = path.display().to_string();
        let args = crate::Args::try_parse_from([
            "motion-viewer",
            "--overlay",
            &file,
            "--overlay-topic",
            "/b",
        ])
        .unwrap();
        let mut app = ViewerApp::with_wake(Default::default(), &args, Arc::new(|| {}));
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.overlay().error.is_none(), "{:?}", app.overlay().error);
        let shown = app.overlay().shown.as_ref().unwrap();
        assert!(shown.trajectory.poses[2].approx_eq(&test_bags::pose(1, 2), 1e-12));
    }

    #[test]
    fn the_overlay_tf_option_reads_the_chained_poses() {
        use crate::input::load::test_bags;
        use clap::Parser as _;
        use std::time::Duration;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("tf.mcap");
        std::fs::write(&path, test_bags::tf_bag(5)).unwrap();
        let file = path.display().to_string();
        let with = |chain: &str| {
            let args = crate::Args::try_parse_from([
                "motion-viewer",
                "--overlay",
                &file,
                "--overlay-tf",
                chain,
            ])
            .unwrap();
            let mut app = ViewerApp::with_wake(Default::default(), &args, Arc::new(|| {}));
            assert!(app.wait_idle(Duration::from_secs(60)));
            app
        };
        let app = with("world:base");
        assert!(app.overlay().error.is_none(), "{:?}", app.overlay().error);
        let shown = app.overlay().shown.as_ref().unwrap();
        assert_eq!(shown.trajectory.poses.len(), 5);
        for (k, p) in shown.trajectory.poses.iter().enumerate() {
            assert!(p.approx_eq(&test_bags::chained(k), 1e-12), "pose {k}");
        }
        let app = with("world:nowhere");
        let e = app.overlay().error.as_ref().map(ToString::to_string);
        assert!(
            e.as_deref()
                .is_some_and(|e| e.starts_with(&file) && e.contains("`nowhere`")),
            "{e:?}"
        );
        assert!(app.overlay().shown.is_none());
    }
}
