//! Computing the motions: what one job needs ([`JobSpec`]), the computation itself
//! ([`compute`], also used by the headless screenshot), and the worker thread that
//! runs it off the UI thread ([`Worker`]).

use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};
use std::thread;
use std::time::{Duration, Instant};

use glam::Mat4;
use motion_core::Pose;
use motion_core::design::{
    ControlOptions, Design, FitOptions, Mode, ResidualSummary, Residuals, control_motion, fit,
    fit_time_span,
};
use motion_core::gaps::{Gaps, MaxGap, Place};
use motion_io::Timestamps;

use motion_core::MotionError;

use super::refined::RefinedCurve;
use super::state::{Settings, auto_resolution};
use super::time::{DERIVATIVE_POINTS, Derivatives, TimeAxis};
use crate::error::ViewerError;
use crate::layers::MotionKind;

/// Everything one motion depends on. Two equal specs give the same motion, so the app
/// recomputes only when the spec of a shown motion changes.
#[derive(Debug, Clone)]
pub struct JobSpec {
    /// Which motion.
    pub kind: MotionKind,
    /// The document's pose version.
    pub poses_version: u64,
    /// Frames minus one as set; `None`: automatic, from the designed motion's knots.
    pub resolution: Option<usize>,
    /// The job with core's options, resolved from the settings' design options as the
    /// command line resolves them; or why they do not make one (average knots for the
    /// control-point motion).
    pub job: Result<DesignJob, Arc<MotionError>>,
}

impl PartialEq for JobSpec {
    fn eq(&self, other: &Self) -> bool {
        let same_job = match (&self.job, &other.job) {
            (Ok(a), Ok(b)) => a == b,
            // the same refusal of the same options: its message says everything
            (Err(a), Err(b)) => Arc::ptr_eq(a, b) || a.to_string() == b.to_string(),
            _ => false,
        };
        self.kind == other.kind
            && self.poses_version == other.poses_version
            && self.resolution == other.resolution
            && same_job
    }
}

impl JobSpec {
    /// The fit options, for a fit whose settings make one.
    pub fn fit_options(&self) -> Option<&FitOptions> {
        match &self.job {
            Ok(DesignJob::Fit(o)) => Some(o),
            _ => None,
        }
    }

    /// The control-point options, for the control-point motion when its settings make one.
    pub fn control_options(&self) -> Option<&ControlOptions> {
        match &self.job {
            Ok(DesignJob::Control(o)) => Some(o),
            _ => None,
        }
    }
}

/// One of core's two design jobs, with its options.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignJob {
    /// Interpolation or approximation.
    Fit(FitOptions),
    /// The poses as control points.
    Control(ControlOptions),
    /// The control-point motion refined by knot insertion: a stored curve.
    Refined(Arc<RefinedCurve>),
}

impl JobSpec {
    /// The spec of motion `kind` for `count` poses of version `poses_version`. Only the
    /// options of the motion's own job enter it, so other settings cause no recompute.
    pub fn new(
        kind: MotionKind,
        settings: &Settings,
        count: usize,
        has_timestamps: bool,
        poses_version: u64,
    ) -> Self {
        let design = &settings.design;
        let job = match kind {
            MotionKind::BSpline => design
                .resolve_control(count)
                .map(|r| DesignJob::Control(r.options)),
            MotionKind::DualQuat | MotionKind::Polar => {
                design.resolve_fit(count, has_timestamps).map(|r| {
                    DesignJob::Fit(FitOptions {
                        // the fits are shown in both image spaces
                        method: kind.method(settings.bspline_method()),
                        ..r.options
                    })
                })
            }
        }
        .map_err(Arc::new);
        Self {
            kind,
            poses_version,
            resolution: settings.resolution,
            job,
        }
    }
}

/// A computed motion, ready to draw, play and export.
#[derive(Debug, Clone)]
pub struct MotionResult {
    /// The spec it was computed from.
    pub spec: JobSpec,
    /// The designed motion.
    pub design: Design,
    /// Frames minus one, as sampled: the spec's, or the automatic one for the motion.
    pub resolution: usize,
    /// The frames at `u = z / resolution`.
    pub frames: Vec<Mat4>,
    /// The control points mapped to poses (corners of the control polygon).
    pub control_poses: Vec<Mat4>,
    /// Residuals at the data (fits).
    pub residuals: Option<Residuals>,
    /// Their maxima and RMS, for the table shown on every frame.
    pub residual_summary: Option<ResidualSummary>,
    /// The residuals for plotting: translation and rotation per pose, thinned; `x` is
    /// the pose's seconds since the first with a time axis, else its index.
    pub residual_series: [Vec<[f64; 2]>; 2],
    /// Seconds along the motion, for a fit with time parameters.
    pub time: Option<TimeAxis>,
    /// The gaps of its data times under the default rule (docs/math.md §8), for a fit
    /// with time parameters: the overlay skips them, the view dims the path there.
    pub gaps: Option<Arc<Gaps>>,
    /// Per path segment (frame `z` to `z + 1`), whether its middle lies in a gap
    /// (empty when none does).
    pub gap_segments: Vec<bool>,
    /// Speed and acceleration magnitudes along the motion, for plotting (empty where
    /// core could not sample them).
    pub derivatives: Derivatives,
    /// Time the fit, sampling and residuals took.
    pub elapsed: Duration,
}

/// What a job produced: the motion, or the error to show (shared: results are
/// cloned into the UI's state).
pub type Outcome = Result<Arc<MotionResult>, Arc<ViewerError>>;

/// Computes one motion: the design, its frames, control poses and residuals.
///
/// # Errors
/// The spec's refusal of its options, or core's error designing or sampling.
pub fn compute(
    spec: &JobSpec,
    poses: &[Pose],
    timestamps: Option<&Timestamps>,
) -> Result<MotionResult, ViewerError> {
    let start = Instant::now();
    let design = match spec.job.clone()? {
        DesignJob::Control(options) => control_motion(poses, &options),
        DesignJob::Fit(options) => fit(poses, timestamps, &options),
        DesignJob::Refined(curve) => curve.motion().map(|motion| Design {
            motion,
            mode: Mode::ControlPoints,
            params: None,
            flipped: Vec::new(),
            smoothing: None,
        }),
    }?;
    let resolution = spec
        .resolution
        .unwrap_or_else(|| auto_resolution(design.motion.curve().knots()));
    let frames = design
        .motion
        .sample(resolution)?
        .iter()
        .map(to_mat4)
        .collect();
    let residuals = design.residuals(poses).transpose()?;
    let control_poses = control_poses(&design);
    let time = time_axis(spec, timestamps);
    let gaps = time
        .and(timestamps)
        .map(|t| Gaps::of(t, MaxGap::MedianSteps));
    let gap_segments = match (&time, &gaps) {
        (Some(axis), Some(g)) => segments_in_gaps(axis, g, resolution),
        _ => Vec::new(),
    };
    let mut residual_series = residuals.as_ref().map_or_else(Default::default, |r| {
        [
            residual_series(r.per_pose.iter().map(|p| p.translation)),
            residual_series(r.per_pose.iter().map(|p| p.rotation_deg)),
        ]
    });
    if let (Some(_), Some(t)) = (time, timestamps) {
        for point in residual_series.iter_mut().flatten() {
            point[0] = t.seconds_since_first(point[0] as usize);
        }
    }
    // a rotation vanishing at one plotted parameter costs the plot, not the motion
    let derivatives =
        Derivatives::of(&design.motion, time.as_ref(), DERIVATIVE_POINTS).unwrap_or_default();
    Ok(MotionResult {
        spec: spec.clone(),
        design,
        resolution,
        frames,
        control_poses,
        residual_summary: residuals.as_ref().map(Residuals::summary),
        residuals,
        residual_series,
        time,
        gaps: gaps.map(Arc::new),
        gap_segments,
        derivatives,
        elapsed: start.elapsed(),
    })
}

/// Whether each of the `resolution` path segments, `u` from `z / resolution` to
/// `(z + 1) / resolution`, has its middle in a gap of `gaps`; empty without gaps.
pub fn segments_in_gaps(axis: &TimeAxis, gaps: &Gaps, resolution: usize) -> Vec<bool> {
    if gaps.gaps().is_empty() {
        return Vec::new();
    }
    (0..resolution)
        .map(|z| {
            let u = (z as f64 + 0.5) / resolution as f64;
            matches!(gaps.classify(axis.time_at(u)), Place::InGap(_))
        })
        .collect()
}

/// The time axis of a fit whose parameters are the timestamps' (docs/math.md §8): core's
/// [`fit_time_span`], so a closed loop's ends one median step after its last time
/// (docs/math.md §16).
fn time_axis(spec: &JobSpec, timestamps: Option<&Timestamps>) -> Option<TimeAxis> {
    fit_time_span(spec.fit_options()?, timestamps).and_then(TimeAxis::new)
}

/// Points per plotted residual line, at most.
pub const PLOT_POINTS: usize = 2000;

/// `(pose index, value)` pairs for a plot, at most [`PLOT_POINTS`]: long inputs keep
/// the largest value of each bucket, so peaks stay visible and plotting stays fast.
pub fn residual_series(values: impl ExactSizeIterator<Item = f64>) -> Vec<[f64; 2]> {
    let bucket = values.len().div_ceil(PLOT_POINTS).max(1);
    let mut out = Vec::with_capacity(values.len().min(PLOT_POINTS));
    let mut best = (0usize, f64::NEG_INFINITY);
    for (k, v) in values.enumerate() {
        if k % bucket == 0 || v > best.1 {
            best = (k, v);
        }
        if k % bucket == bucket - 1 {
            out.push([best.0 as f64, best.1]);
            best = (0, f64::NEG_INFINITY);
        }
    }
    if best.1 > f64::NEG_INFINITY {
        out.push([best.0 as f64, best.1]);
    }
    out
}

/// The control points of a design as poses (motion-core's rational map); points whose
/// rotation part vanishes are left out.
pub fn control_poses(design: &Design) -> Vec<Mat4> {
    design
        .motion
        .control_poses()
        .into_iter()
        .flatten()
        .map(|p| to_mat4(&p.to_matrix()))
        .collect()
}

/// A 4x4 matrix in the renderer's precision (both column major).
fn to_mat4(m: &motion_core::nalgebra::Matrix4<f64>) -> Mat4 {
    let mut cols = [0f32; 16];
    for (c, v) in cols.iter_mut().zip(m.as_slice()) {
        *c = *v as f32;
    }
    Mat4::from_cols_array(&cols)
}

/// A job for the worker.
#[derive(Debug, Clone)]
pub struct Job {
    /// What to compute.
    pub spec: JobSpec,
    /// The poses (shared, not copied).
    pub poses: Arc<Vec<Pose>>,
    /// Their timestamps.
    pub timestamps: Option<Arc<Timestamps>>,
}

/// A finished job.
#[derive(Debug, Clone)]
pub struct Done {
    /// The spec it was for.
    pub spec: JobSpec,
    /// The motion, or what went wrong.
    pub outcome: Outcome,
}

/// A thread that computes motions. Jobs queue in a channel; when several for the same
/// motion are waiting, only the newest is computed.
#[derive(Debug)]
pub struct Worker {
    jobs: Sender<Job>,
    done: Receiver<Done>,
}

impl Worker {
    /// Starts the thread; `wake` is called after each finished job (to repaint the UI).
    pub fn spawn(wake: impl Fn() + Send + 'static) -> Self {
        let (jobs, job_rx) = mpsc::channel::<Job>();
        let (done_tx, done) = mpsc::channel();
        let spawned = thread::Builder::new()
            .name("motion-viewer fits".to_owned())
            .spawn(move || {
                while let Ok(first) = job_rx.recv() {
                    let mut latest: [Option<Job>; 3] = [None, None, None];
                    let i = first.spec.kind.index();
                    latest[i] = Some(first);
                    while let Ok(next) = job_rx.try_recv() {
                        let i = next.spec.kind.index();
                        latest[i] = Some(next);
                    }
                    for job in latest.into_iter().flatten() {
                        let outcome = compute(&job.spec, &job.poses, job.timestamps.as_deref())
                            .map(Arc::new)
                            .map_err(Arc::new);
                        if done_tx
                            .send(Done {
                                spec: job.spec,
                                outcome,
                            })
                            .is_err()
                        {
                            return;
                        }
                        wake();
                    }
                }
            });
        if spawned.is_err() {
            // No thread: the channel is closed and `submit` reports it; nothing panics.
            let (jobs, _) = mpsc::channel();
            return Self { jobs, done };
        }
        Self { jobs, done }
    }

    /// Queues a job; false when the worker has gone.
    pub fn submit(&self, job: Job) -> bool {
        self.jobs.send(job).is_ok()
    }

    /// A finished job, if one is waiting.
    pub fn try_recv(&self) -> Option<Done> {
        self.done.try_recv().ok()
    }

    /// Waits up to `timeout` for a finished job.
    pub fn recv_timeout(&self, timeout: Duration) -> Option<Done> {
        self.done.recv_timeout(timeout).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::state::Document;
    use motion_core::design::KnotPlacement;

    fn spec(kind: MotionKind, settings: &Settings) -> JobSpec {
        JobSpec::new(kind, settings, 4, false, 0)
    }

    #[test]
    fn every_motion_of_the_default_poses_computes() {
        let doc = Document::bundled();
        let settings = Settings::default();
        for kind in MotionKind::ALL {
            let r = compute(&spec(kind, &settings), &doc.poses, None).unwrap();
            assert_eq!(r.frames.len(), 101);
            assert_eq!(r.control_poses.len(), 4);
            assert_eq!(r.residuals.is_some(), kind != MotionKind::BSpline);
            // every motion starts on the first pose
            assert!(r.frames[0].w_axis.truncate().length() < 1e-5);
        }
    }

    #[test]
    fn a_time_fit_marks_the_path_segments_that_bridge_a_gap() {
        let doc = Document::bundled();
        let settings = Settings::default();
        // steps of 1 s, then 28 s: the limit is 10 s, the last step a gap
        let times =
            Timestamps::parse_texts(["0", "1", "2", "30"], motion_io::TimeUnit::Seconds).unwrap();
        let spec = JobSpec::new(MotionKind::DualQuat, &settings, 4, true, 0);
        let r = compute(&spec, &doc.poses, Some(&times)).unwrap();
        assert_eq!(r.gaps.as_ref().map(|g| g.gaps().len()), Some(1));
        // 100 segments of 0.3 s: the one from 1.8 s to 2.1 s has its middle before 2 s,
        // the next, from 2.1 s, is the first in the gap; up to 30 s all are
        assert_eq!(r.gap_segments.len(), 100);
        assert_eq!(r.gap_segments.iter().position(|&g| g), Some(7));
        assert_eq!(r.gap_segments.iter().filter(|&&g| g).count(), 93);
        // without timestamps, no gaps and nothing dimmed
        let plain = compute(
            &JobSpec::new(MotionKind::DualQuat, &settings, 4, false, 0),
            &doc.poses,
            None,
        )
        .unwrap();
        assert!(plain.gaps.is_none() && plain.gap_segments.is_empty());
    }

    #[test]
    fn control_poses_of_an_interpolation_differ_from_the_data_but_of_bspline_equal_it() {
        let doc = Document::bundled();
        let settings = Settings::default();
        let b = compute(&spec(MotionKind::BSpline, &settings), &doc.poses, None).unwrap();
        for (m, p) in b.control_poses.iter().zip(doc.poses.iter()) {
            let t = p.translation();
            let d = m.w_axis.truncate() - glam::Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32);
            assert!(d.length() < 1e-4);
        }
        let f = compute(&spec(MotionKind::DualQuat, &settings), &doc.poses, None).unwrap();
        let t = doc.poses[1].translation();
        let d = f.control_poses[1].w_axis.truncate()
            - glam::Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32);
        assert!(d.length() > 1e-3);
    }

    #[test]
    fn errors_say_what_to_change() {
        let doc = Document::bundled();
        let mut settings = Settings::default();
        settings.design.curve.degree = Some(7);
        let e = compute(&spec(MotionKind::DualQuat, &settings), &doc.poses, None).unwrap_err();
        assert!(e.to_string().contains("degree 7"), "{e}");
        let mut settings = Settings::default();
        settings.design.curve.knots = Some(KnotPlacement::Average);
        let e = compute(&spec(MotionKind::BSpline, &settings), &doc.poses, None).unwrap_err();
        assert!(matches!(e, ViewerError::Options(_)), "{e:?}");
        assert!(e.to_string().contains("only fit has"), "{e}");
        // the same refusal twice is the same spec: no recompute
        assert_eq!(
            spec(MotionKind::BSpline, &settings),
            spec(MotionKind::BSpline, &settings)
        );
    }

    #[test]
    fn residual_series_keeps_peaks_when_thinning() {
        let mut values = vec![0.0; 10_001];
        values[7777] = 5.0;
        let s = residual_series(values.into_iter());
        assert!(s.len() <= PLOT_POINTS + 1);
        assert!(s.iter().any(|p| p == &[7777.0, 5.0]));
        assert_eq!(
            residual_series([1.0, 2.0].into_iter()),
            vec![[0.0, 1.0], [1.0, 2.0]]
        );
    }

    #[test]
    fn unused_fields_do_not_change_the_spec() {
        let a = Settings::default();
        let mut b = Settings::default();
        b.design.fit.ctrl = Some(3);
        b.design.fit.free_ends = true;
        assert_eq!(spec(MotionKind::BSpline, &a), spec(MotionKind::BSpline, &b));
        assert_ne!(
            spec(MotionKind::DualQuat, &a),
            spec(MotionKind::DualQuat, &b)
        );
        let mut w = Settings::default();
        w.design.control.weights = Some(motion_args::Weights(vec![1.0, 2.0, 1.0, 1.0]));
        assert_eq!(spec(MotionKind::Polar, &a), spec(MotionKind::Polar, &w));
    }

    #[test]
    fn worker_computes_the_newest_job_and_wakes() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let wakes = Arc::new(AtomicUsize::new(0));
        let counter = wakes.clone();
        let worker = Worker::spawn(move || {
            counter.fetch_add(1, Ordering::SeqCst);
        });
        let doc = Document::bundled();
        let mut settings = Settings::default();
        for resolution in [10, 20, 30] {
            settings.resolution = Some(resolution);
            assert!(worker.submit(Job {
                spec: spec(MotionKind::DualQuat, &settings),
                poses: doc.poses.clone(),
                timestamps: None,
            }));
        }
        let mut last = None;
        while let Some(done) = worker.recv_timeout(Duration::from_secs(20)) {
            let frames = done.outcome.unwrap().frames.len();
            last = Some(frames);
            if frames == 31 {
                break;
            }
        }
        assert_eq!(last, Some(31));
        // the worker wakes the UI just after sending: give it that moment
        let deadline = Instant::now() + Duration::from_secs(10);
        while wakes.load(Ordering::SeqCst) == 0 && Instant::now() < deadline {
            thread::sleep(Duration::from_millis(1));
        }
        assert!(wakes.load(Ordering::SeqCst) >= 1);
    }
}
