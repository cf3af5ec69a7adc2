//! A second trajectory over the first: an estimate shown against its ground truth.
//! It is read like the main file (errors placed at file:line:col; read again when the
//! file changes on disk), drawn in its own
//! colour, and compared with each shown fit at its own timestamps: the fit is
//! sampled at the overlay's times by core's [`SampleTimes`] (the path of
//! `motion-cli fit --at FILE --clip`: times outside the fit's span, and those in gaps
//! of its data (docs/math.md §8), are dropped), and core's [`Residuals`] measure the
//! overlay's poses against those samples.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use motion_core::design::{ResidualSummary, Residuals};
use motion_core::gaps::Gaps;
use motion_core::{Motion, MotionError};
use motion_io::{SampleTimes, Trajectory};

use super::ViewerApp;
use super::compute::{MotionResult, residual_series};
use super::time::TimeAxis;
use crate::error::ViewerError;
use crate::input::load::{Loaded, Loader, Request};
use crate::input::watch::FileWatcher;
use crate::layers::{MotionKind, Rgb};
use crate::render::SceneData;
use crate::render::scene::{Bounds, mesh_instance, pose_matrix, pose_origin, segment};

/// The overlay's colour in the view, the table and the plot: cyan, apart from every
/// layer's.
pub const OVERLAY_COLOUR: Rgb = [0.05, 0.85, 0.85];
/// Width of the overlay's path, in pixels.
const OVERLAY_WIDTH: f32 = 2.0;
/// Size of an overlay body relative to a data body.
const OVERLAY_BODY: f32 = 0.7;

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
}

/// The overlay against one fit: its poses' errors at their times.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The errors of the overlay poses within the fit's times, in file order.
    pub residuals: Residuals,
    /// Their maxima and RMS, for the table shown on every frame.
    pub summary: ResidualSummary,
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

/// Compares `overlay` with `motion`, a fit with time axis `time`: the motion sampled
/// at the overlay's times within its span and outside the `gaps` of its data, against
/// the overlay's poses there.
///
/// # Errors
/// [`OverlayProblem::NoOverlayTimes`], [`OverlayProblem::NoFitTimes`], or core's
/// refusal (every time outside or in gaps, a time not expressible in the fit's unit, a
/// vanishing rotation).
pub fn compare(
    motion: &Motion,
    time: Option<&TimeAxis>,
    gaps: Option<&Gaps>,
    overlay: &Trajectory,
) -> Result<Comparison, OverlayProblem> {
    let times = overlay
        .timestamps
        .as_ref()
        .ok_or(OverlayProblem::NoOverlayTimes)?;
    let span = time.ok_or(OverlayProblem::NoFitTimes)?.span();
    let mut sampled = SampleTimes::at(times, span, true)?;
    if let Some(gaps) = gaps {
        sampled = sampled.excluding_gaps(gaps, true)?;
    }
    let kept: Vec<_> = sampled.kept_indices().map(|k| overlay.poses[k]).collect();
    let residuals = Residuals::compute(motion, &kept, sampled.parameters())?;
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
        summary: residuals.summary(),
        residuals,
        series,
        dropped: sampled.dropped(),
        in_gaps: sampled.in_gaps().map_or(0, |h| h.times),
        total: times.len(),
    })
}

/// A comparison as last computed, with what it was computed from.
#[derive(Debug)]
pub struct Compared {
    /// The fit it compares with.
    pub fit: Arc<MotionResult>,
    /// The overlay's version.
    pub version: u64,
    /// The comparison, or why there is none.
    pub outcome: Result<Arc<Comparison>, OverlayProblem>,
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
    /// The comparison with each fit, by [`MotionKind::index`].
    pub compared: [Option<Compared>; 3],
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

    /// The overlay's comparison with the fit `kind`, when both are there.
    pub fn comparison(&self, kind: MotionKind) -> Option<&Result<Arc<Comparison>, OverlayProblem>> {
        self.compared[kind.index()].as_ref().map(|c| &c.outcome)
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

    /// Removes the overlay.
    pub(super) fn close_overlay(&mut self) {
        self.overlay.loader.pending = None;
        self.overlay.watcher = None;
        self.overlay.reload_at = None;
        self.overlay.shown = None;
        self.overlay.error = None;
        self.overlay.compared = Default::default();
    }

    /// Takes a finished read of the overlay, and reads it again a moment after its
    /// file changed on disk.
    pub(crate) fn poll_overlay(&mut self) {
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

    /// Compares the overlay with each shown fit whose motion or overlay changed since
    /// the last comparison (once per change, not per frame).
    pub(crate) fn update_comparisons(&mut self) {
        for kind in [MotionKind::DualQuat, MotionKind::Polar] {
            let fit = self.motion(kind).filter(|r| r.residuals.is_some()).cloned();
            let slot = &mut self.overlay.compared[kind.index()];
            let (Some(fit), Some(overlay)) = (fit, &self.overlay.shown) else {
                *slot = None;
                continue;
            };
            let current = slot
                .as_ref()
                .is_some_and(|c| Arc::ptr_eq(&c.fit, &fit) && c.version == overlay.version);
            if !current {
                let gaps = fit.gaps.as_deref();
                let outcome = compare(
                    &fit.design.motion,
                    fit.time.as_ref(),
                    gaps,
                    &overlay.trajectory,
                )
                .map(Arc::new);
                *slot = Some(Compared {
                    fit,
                    version: overlay.version,
                    outcome,
                });
            }
        }
    }
}

/// Adds the overlay's path and bodies (every k-th beyond `max_bodies`, the ends kept)
/// to `scene`, its bounds and framing points.
pub fn draw(scene: &mut SceneData, overlay: &Trajectory, max_bodies: usize) {
    let poses = &overlay.poses;
    let size = scene.body_size * OVERLAY_BODY;
    for w in poses.windows(2) {
        scene.segments.push(segment(
            pose_origin(&w[0]),
            pose_origin(&w[1]),
            OVERLAY_WIDTH,
            OVERLAY_COLOUR,
        ));
    }
    let stride = poses.len().div_ceil(max_bodies.max(1)).max(1);
    for (k, pose) in poses.iter().enumerate() {
        if k % stride == 0 || k + 1 == poses.len() {
            scene
                .bodies
                .push(mesh_instance(pose_matrix(pose), size, OVERLAY_COLOUR));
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
        let c = compare(&line(), Some(&axis), None, &overlay).unwrap();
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
            compare(&line(), Some(&axis), None, &untimed),
            Err(OverlayProblem::NoOverlayTimes)
        ));
        assert!(matches!(
            compare(&line(), None, None, &overlay),
            Err(OverlayProblem::NoFitTimes)
        ));
        let twenty = Timestamps::parse_texts(["20"], TimeUnit::Seconds).unwrap();
        let late = Trajectory::from_poses(vec![at(0., 0.)], Some(twenty));
        let e = compare(&line(), Some(&axis), None, &late).unwrap_err();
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
        let c = compare(&line(), Some(&axis), Some(&gaps), &overlay).unwrap();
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
        let e = compare(&line(), Some(&axis), Some(&gaps), &lone).unwrap_err();
        assert!(
            matches!(e, OverlayProblem::Motion(MotionError::TimesInGap(_))),
            "{e}"
        );
    }

    #[test]
    fn drawing_adds_a_path_and_bodies_in_the_overlay_colour() {
        let overlay = Trajectory::from_poses((0..10).map(|k| at(k as f64, 0.)).collect(), None);
        let mut scene = SceneData {
            body_size: 1.0,
            ..Default::default()
        };
        draw(&mut scene, &overlay, 4);
        assert_eq!(scene.segments.len(), 9);
        // every 3rd of 10: 0, 3, 6 and the last, 9
        assert_eq!(scene.bodies.len(), 4);
        assert_eq!(scene.bodies[3][12], 9.0);
        assert!(scene.bodies.iter().all(|b| b[16..19] == OVERLAY_COLOUR));
        let b = scene.bounds.unwrap();
        assert!(b.min.x < 0.0 && b.max.x > 9.0);
    }
}
