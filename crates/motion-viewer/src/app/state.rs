//! The viewer's state: the design settings (persisted), the loaded document and its
//! edits.

use std::path::PathBuf;
use std::sync::Arc;

use motion_args::{DesignArgs, Weights};
use motion_core::design::{ControlOptions, Parametrization, max_degree};
use motion_core::{Method, Pose};
use motion_io::{InputFormat, Time, Timestamps, Trajectory, UpAxis};
use serde::{Deserialize, Serialize};

use crate::layers::{Layers, MotionKind};
use crate::render::OrbitCamera;
use crate::render::camera::saved_up;

pub use motion_core::DEFAULT_RESOLUTION;
/// Frames per knot span at least, when the resolution is automatic: a fit of many
/// control points then still looks curved.
pub const FRAMES_PER_SPAN: usize = 4;
/// The default of [`Settings::max_bodies`].
pub const DEFAULT_MAX_BODIES: usize = 20_000;
/// The resolution slider's range; larger values can be typed.
pub const RESOLUTION_SLIDER_MAX: usize = 200;

/// Everything the user sets that shapes the motions and the view; persisted.
///
/// The design options are [`DesignArgs`], exactly as the command line takes them
/// (`--degree`, `--ctrl`, `--knots`, ...); the rest is the viewer's own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// What is shown.
    pub layers: Layers,
    /// The design options, as motion-cli takes them. `curve.method` is the image
    /// space of the control-point motion (the fits are shown in both).
    pub design: DesignArgs,
    /// Frames per motion minus one, as the user set it; `None` is automatic
    /// ([`auto_resolution`]). Saved under a new name: the `resolution` saved before
    /// it could be automatic was the default 100 for nearly everyone, and would pin it.
    #[serde(rename = "set_resolution")]
    pub resolution: Option<usize>,
    /// Factor on the automatic body size.
    pub body_scale: f32,
    /// Most data poses, and most samples per motion, drawn with a body; beyond it every
    /// k-th is drawn (paths stay whole).
    pub max_bodies: usize,
    /// Which way is up in the view.
    #[serde(with = "saved_up")]
    pub up: UpAxis,
    /// The motion the playback body follows.
    pub playback: MotionKind,
    /// Seconds for one pass of playback from `u = 0` to `u = 1`.
    pub play_seconds: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            layers: Layers::default(),
            design: DesignArgs::default(),
            resolution: None,
            body_scale: 1.0,
            max_bodies: DEFAULT_MAX_BODIES,
            up: UpAxis::PlusZ,
            playback: MotionKind::DualQuat,
            play_seconds: 4.0,
        }
    }
}

/// The automatic resolution of a motion on `knots`: [`DEFAULT_RESOLUTION`], or
/// [`FRAMES_PER_SPAN`] frames per knot span where that is more.
pub fn auto_resolution(knots: &motion_core::bspline::KnotVector) -> usize {
    let spans = knots.as_slice().windows(2).filter(|w| w[1] > w[0]).count();
    DEFAULT_RESOLUTION.max(FRAMES_PER_SPAN * spans)
}

impl Settings {
    /// The degree in effect for `count` poses: the one set, or the default clamped to
    /// what the poses allow.
    pub fn degree_for(&self, count: usize) -> usize {
        self.design.curve.degree_for(count).0
    }

    /// The number of control points in effect for `count` poses.
    pub fn ctrl_for(&self, count: usize) -> usize {
        self.design.fit.ctrl.unwrap_or(count)
    }

    /// The data parameters in effect.
    pub fn params_for(&self, has_timestamps: bool) -> Parametrization {
        self.design
            .fit
            .params
            .unwrap_or_else(|| Parametrization::default_for(has_timestamps))
    }

    /// The image space of the control-point motion.
    pub fn bspline_method(&self) -> Method {
        self.design
            .curve
            .method
            .unwrap_or(ControlOptions::default().method)
    }

    /// Brings degree, control points and weights into the ranges `count` poses allow,
    /// after loading a file of another size.
    pub fn fit_to(&mut self, count: usize) {
        let max = max_degree(count).max(1);
        if let Some(d) = &mut self.design.curve.degree {
            *d = (*d).clamp(1, max);
        }
        let degree = self.degree_for(count);
        let fit = &mut self.design.fit;
        if let Some(c) = fit.ctrl {
            fit.ctrl = (c < count).then(|| c.max(degree + 1).min(count));
        }
        if let Some(Weights(w)) = &mut self.design.control.weights
            && w.len() != count
        {
            w.resize(count, 1.0);
        }
    }
}

/// Where the shown poses came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// The default poses bundled in the binary.
    Bundled,
    /// A file on disk.
    File(PathBuf),
    /// Bytes dropped onto the window without a path.
    Dropped(String),
}

impl Source {
    /// How the panel names it.
    pub fn describe(&self) -> String {
        match self {
            Source::Bundled => "bundled default".to_owned(),
            Source::File(p) => p.display().to_string(),
            Source::Dropped(name) => format!("{name} (dropped)"),
        }
    }

    /// The path, for files.
    pub fn path(&self) -> Option<&PathBuf> {
        match self {
            Source::File(p) => Some(p),
            _ => None,
        }
    }
}

/// The loaded poses and the user's edits of them.
#[derive(Debug, Clone)]
pub struct Document {
    /// Where they came from.
    pub source: Source,
    /// The trajectory as read (its format, lines, and the poses and times that Revert
    /// restores); the poses shown and their times are `poses` and `times`.
    pub trajectory: Arc<Trajectory>,
    /// The poses as edited (equal to the trajectory's until edited).
    pub poses: Arc<Vec<Pose>>,
    /// The timestamps of `poses` (the file's, with those of inserted poses).
    pub times: Option<Arc<Timestamps>>,
    /// For each pose, the file's pose it is (`None`: inserted); `None` while no pose
    /// was inserted or deleted.
    pub origins: Option<Arc<Vec<Option<usize>>>>,
    /// Bumped on every change of `poses`, so motions know to recompute.
    pub version: u64,
    /// Whether any pose differs from the file.
    pub edited: bool,
    /// The automatic hyperspherical radius of `poses` (kept, not recomputed per frame).
    pub auto_radius: f64,
    /// The automatic body size of `poses`.
    pub body_size: f32,
}

impl Document {
    /// A document of a freshly read trajectory.
    pub fn new(source: Source, trajectory: Trajectory, version: u64) -> Self {
        let poses = Arc::new(trajectory.poses.clone());
        let times = trajectory.timestamps.clone().map(Arc::new);
        let mut doc = Self {
            source,
            trajectory: Arc::new(trajectory),
            poses,
            times,
            origins: None,
            version,
            edited: false,
            auto_radius: 1.0,
            body_size: 1.0,
        };
        doc.measure();
        doc
    }

    fn measure(&mut self) {
        self.auto_radius = motion_core::space::auto_radius(&self.poses);
        self.body_size = crate::render::scene::auto_body_size(&self.poses);
    }

    /// The bundled default poses.
    pub fn bundled() -> Self {
        match motion_io::parse_poses(crate::DEFAULT_POSES, None) {
            Ok(t) => Self::new(Source::Bundled, t, 0),
            // The bundled file is checked by a test; never leave the viewer without data.
            Err(_) => Self::new(
                Source::Bundled,
                Trajectory::from_poses(vec![Pose::identity()], None),
                0,
            ),
        }
    }

    /// The timestamps of the poses, when the file carries them.
    pub fn timestamps(&self) -> Option<&Timestamps> {
        self.times.as_deref()
    }

    /// The line of the file pose `index` was read from (none for an inserted pose).
    pub fn line_of(&self, index: usize) -> Option<usize> {
        match &self.origins {
            None => self.trajectory.line_of(index),
            Some(o) => o
                .get(index)
                .copied()
                .flatten()
                .and_then(|j| self.trajectory.line_of(j)),
        }
    }

    /// The format the poses were read in.
    pub fn format(&self) -> InputFormat {
        self.trajectory.format
    }

    /// Replaces pose `index`, bumping the version.
    pub fn set_pose(&mut self, index: usize, pose: Pose) {
        if index >= self.poses.len() || self.poses[index] == pose {
            return;
        }
        Arc::make_mut(&mut self.poses)[index] = pose;
        self.version += 1;
        self.changed();
    }

    /// After a change of the poses: whether they differ from the file, and their
    /// measures.
    fn changed(&mut self) {
        self.edited = self.poses.as_slice() != self.trajectory.poses.as_slice()
            || self.times.as_deref() != self.trajectory.timestamps.as_ref();
        self.measure();
    }

    /// Inserts `pose` at `index` (0 to the count), with `time` when the poses have
    /// times, bumping the version.
    ///
    /// # Errors
    /// An index past the end, or a missing time (nothing changes then).
    pub fn insert_pose(
        &mut self,
        index: usize,
        pose: Pose,
        time: Option<Time>,
    ) -> Result<(), String> {
        let count = self.poses.len();
        if index > count {
            return Err(format!("no place {index} among {count} poses"));
        }
        let times = match (&self.times, time) {
            (None, _) => None,
            (Some(t), Some(time)) => {
                let text = time_text(time);
                let mut texts: Vec<&str> = (0..t.len()).map(|k| t.text(k)).collect();
                texts.insert(index, &text);
                let times = Timestamps::parse_texts(texts, t.unit()).map_err(|e| e.to_string())?;
                Some(Arc::new(times))
            }
            (Some(_), None) => return Err("the poses have times: the new one needs one".into()),
        };
        let mut origins = self.origins_or_identity();
        origins.insert(index, None);
        let mut poses = self.poses.as_ref().clone();
        poses.insert(index, pose);
        self.set_poses(Arc::new(poses), times, Some(Arc::new(origins)));
        Ok(())
    }

    /// Removes pose `index` (and its time), bumping the version; false if there is
    /// none.
    pub fn remove_pose(&mut self, index: usize) -> bool {
        if index >= self.poses.len() {
            return false;
        }
        let times = match &self.times {
            Some(t) => {
                let texts = (0..t.len()).filter(|&k| k != index).map(|k| t.text(k));
                match Timestamps::parse_texts(texts, t.unit()) {
                    Ok(times) => Some(Arc::new(times)),
                    // texts that parsed once parse again
                    Err(_) => return false,
                }
            }
            None => None,
        };
        let mut origins = self.origins_or_identity();
        origins.remove(index);
        let mut poses = self.poses.as_ref().clone();
        poses.remove(index);
        self.set_poses(Arc::new(poses), times, Some(Arc::new(origins)));
        true
    }

    fn origins_or_identity(&self) -> Vec<Option<usize>> {
        match &self.origins {
            Some(o) => o.as_ref().clone(),
            None => (0..self.poses.len()).map(Some).collect(),
        }
    }

    /// Replaces the poses with their times and origins (an edit, or its undo), bumping
    /// the version unless they are the very ones shown.
    pub fn set_poses(
        &mut self,
        poses: Arc<Vec<Pose>>,
        times: Option<Arc<Timestamps>>,
        origins: Option<Arc<Vec<Option<usize>>>>,
    ) {
        let same_times = match (&self.times, &times) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (a, b) => a.is_none() && b.is_none(),
        };
        if Arc::ptr_eq(&self.poses, &poses) && same_times {
            return;
        }
        self.poses = poses;
        self.times = times;
        self.origins = origins;
        self.version += 1;
        self.changed();
    }

    /// Undoes every edit.
    pub fn revert(&mut self) {
        if self.edited {
            let poses = Arc::new(self.trajectory.poses.clone());
            let times = self.trajectory.timestamps.clone().map(Arc::new);
            self.set_poses(poses, times, None);
        }
    }
}

/// A time as a timestamp's text: the shortest decimal that reads back the same.
fn time_text(time: Time) -> String {
    match time {
        Time::Seconds(s) => format!("{s}"),
        Time::Nanoseconds(n) => n.to_string(),
    }
}

/// What is saved between runs (besides egui's own memory and the window's geometry).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// The settings.
    pub settings: Settings,
    /// The camera.
    pub camera: Option<OrbitCamera>,
    /// The last file opened.
    pub last_file: Option<PathBuf>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_command_line() {
        let s = Settings::default();
        assert_eq!(s.degree_for(10), 3);
        assert_eq!(
            s.degree_for(3),
            2,
            "too few poses: the highest degree they allow"
        );
        assert_eq!(s.ctrl_for(10), 10);
        assert_eq!(s.params_for(false), Parametrization::Chord);
        assert_eq!(s.params_for(true), Parametrization::Time);
        assert_eq!(s.resolution, None, "automatic");
        assert_eq!(s.bspline_method(), Method::DualQuat);
        assert_eq!(s.design, DesignArgs::default());
    }

    #[test]
    fn fit_to_clamps_into_the_new_ranges() {
        let mut s = Settings::default();
        s.design.curve.degree = Some(5);
        s.design.fit.ctrl = Some(8);
        s.design.control.weights = Some(Weights(vec![2.0; 9]));
        s.fit_to(4);
        assert_eq!(s.design.curve.degree, Some(3));
        assert_eq!(
            s.design.fit.ctrl, None,
            "8 of 4 poses: back to interpolation"
        );
        assert_eq!(
            s.design.control.weights.as_ref().map(|w| w.0.len()),
            Some(4)
        );
        let mut s = Settings::default();
        s.design.curve.degree = Some(3);
        s.design.fit.ctrl = Some(2);
        s.fit_to(10);
        assert_eq!(s.design.fit.ctrl, Some(4), "at least degree + 1");
    }

    #[test]
    fn settings_persisted_before_the_design_options_still_load() {
        let old = r#"{"degree": 2, "knot_text": "uniform", "resolution": 7, "body_scale": 2.0}"#;
        let s: Settings = serde_json::from_str(old).unwrap();
        assert_eq!((s.resolution, s.body_scale), (None, 2.0), "automatic now");
        assert_eq!(s.design, DesignArgs::default());
        let mut s = Settings::default();
        s.design.curve.knots = Some("0,0,1,1".parse().unwrap());
        s.resolution = Some(7);
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<Settings>(&json).unwrap(), s);
    }

    #[test]
    fn the_up_axis_is_saved_under_the_names_it_always_had() {
        for (up, name) in [
            (UpAxis::PlusZ, "PlusZ"),
            (UpAxis::PlusY, "PlusY"),
            (UpAxis::MinusY, "MinusY"),
        ] {
            let s = Settings {
                up,
                ..Default::default()
            };
            let json = serde_json::to_value(&s).unwrap();
            assert_eq!(json["up"], name);
            assert_eq!(serde_json::from_value::<Settings>(json).unwrap().up, up);
            // core's own names load too
            let core = format!(r#"{{"up": "{}"}}"#, up.name());
            assert_eq!(serde_json::from_str::<Settings>(&core).unwrap().up, up);
        }
    }

    #[test]
    fn edits_bump_the_version_and_revert() {
        let mut doc = Document::bundled();
        assert_eq!(doc.poses.len(), 4);
        let v = doc.version;
        let moved = Pose::try_from_xyzw([0., 0., 0., 1.], [9., 9., 9.]).unwrap();
        doc.set_pose(1, moved);
        assert!(doc.edited && doc.version > v);
        assert_eq!(doc.poses[1], moved);
        assert_ne!(doc.trajectory.poses[1], moved);
        doc.revert();
        assert!(!doc.edited);
        assert_eq!(doc.poses.as_slice(), doc.trajectory.poses.as_slice());
        doc.set_pose(99, moved); // out of range: ignored
    }
}
