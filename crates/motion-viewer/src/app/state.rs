//! The viewer's state: the design settings (persisted), the loaded document and its
//! edits.

use std::path::PathBuf;
use std::sync::Arc;

use motion_args::{ControlDesignArgs, CurveArgs, DesignArgs, FitDesignArgs, Weights};
use motion_core::design::{KnotPlacement, Parametrization, default_degree, max_degree};
use motion_core::io::{InputFormat, Timestamps, Trajectory};
use motion_core::{Method, Pose};
use serde::{Deserialize, Serialize};

use crate::layers::{Layers, MotionKind};
use crate::render::{OrbitCamera, UpAxis};

pub use motion_core::DEFAULT_RESOLUTION;
/// The default of [`Settings::max_bodies`].
pub const DEFAULT_MAX_BODIES: usize = 20_000;
/// The resolution slider's range; larger values can be typed.
pub const RESOLUTION_SLIDER_MAX: usize = 200;

/// Everything the user sets that shapes the motions and the view; persisted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// What is shown.
    pub layers: Layers,
    /// The degree; `None`: 3, or the highest the poses allow.
    pub degree: Option<usize>,
    /// Number of control points of the fits; `None`: one per pose (interpolation).
    pub ctrl: Option<usize>,
    /// Frames per motion minus one.
    pub resolution: usize,
    /// Whether the hyperspherical radius is set by hand.
    pub manual_radius: bool,
    /// The hand-set radius (used when `manual_radius`).
    pub radius: f64,
    /// Data parameters; `None`: chord, or time when the input has timestamps.
    pub params: Option<Parametrization>,
    /// Knots as typed, as on the command line: `average`, `uniform` or `v0,v1,...`;
    /// empty for each job's default (average for fits, uniform for control points).
    #[serde(rename = "knot_text")]
    pub knots: String,
    /// Approximation ends free instead of pinned to the first and last pose.
    pub free_ends: bool,
    /// Weights of the control-point motion, one per pose; `None`: all 1.
    pub weights: Option<Vec<f64>>,
    /// Hemisphere alignment of the quaternions.
    pub align: bool,
    /// The image space of the control-point motion.
    pub bspline_method: Method,
    /// Factor on the automatic body size.
    pub body_scale: f32,
    /// Most data poses, and most samples per motion, drawn with a body; beyond it every
    /// k-th is drawn (paths stay whole).
    pub max_bodies: usize,
    /// Which way is up in the view.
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
            degree: None,
            ctrl: None,
            resolution: DEFAULT_RESOLUTION,
            manual_radius: false,
            radius: 10.0,
            params: None,
            knots: String::new(),
            free_ends: false,
            weights: None,
            align: true,
            bspline_method: Method::DualQuat,
            body_scale: 1.0,
            max_bodies: DEFAULT_MAX_BODIES,
            up: UpAxis::PlusZ,
            playback: MotionKind::DualQuat,
            play_seconds: 4.0,
        }
    }
}

impl Settings {
    /// The degree in effect for `count` poses: the one set, or the default clamped to
    /// what the poses allow.
    pub fn degree_for(&self, count: usize) -> usize {
        self.degree.unwrap_or_else(|| default_degree(count))
    }

    /// The number of control points in effect for `count` poses.
    pub fn ctrl_for(&self, count: usize) -> usize {
        self.ctrl.unwrap_or(count)
    }

    /// The data parameters in effect.
    pub fn params_for(&self, has_timestamps: bool) -> Parametrization {
        self.params
            .unwrap_or_else(|| Parametrization::default_for(has_timestamps))
    }

    /// The hand-set radius, when it is in effect.
    pub fn radius_override(&self) -> Option<f64> {
        self.manual_radius.then_some(self.radius)
    }

    /// Brings degree, control points and weights into the ranges `count` poses allow,
    /// after loading a file of another size.
    pub fn fit_to(&mut self, count: usize) {
        let max = max_degree(count).max(1);
        if let Some(d) = &mut self.degree {
            *d = (*d).clamp(1, max);
        }
        let degree = self.degree_for(count);
        if let Some(c) = self.ctrl {
            self.ctrl = (c < count).then(|| c.max(degree + 1).min(count));
        }
        if let Some(w) = &mut self.weights
            && w.len() != count
        {
            w.resize(count, 1.0);
        }
    }

    /// The knots as core reads them (`None`: each job's default), or the reason they
    /// do not parse.
    pub fn knot_placement(&self) -> Result<Option<KnotPlacement>, String> {
        match self.knots.trim() {
            "" => Ok(None),
            text => text.parse::<KnotPlacement>().map(Some),
        }
    }

    /// The design options these settings hold, as the command line spells them; the
    /// control-point motion's method is [`Self::bspline_method`].
    ///
    /// # Errors
    /// The knots' parse error, when the typed knots are not a placement.
    pub fn design(&self) -> Result<DesignArgs, String> {
        Ok(DesignArgs {
            curve: CurveArgs {
                degree: self.degree,
                method: Some(self.bspline_method),
                no_align: !self.align,
                radius: self.radius_override(),
                knots: self.knot_placement()?,
            },
            fit: FitDesignArgs {
                ctrl: self.ctrl,
                params: self.params,
                free_ends: self.free_ends,
                smooth: None,
            },
            control: ControlDesignArgs {
                weights: self.weights.clone().map(Weights),
            },
        })
    }

    /// Takes the options given in `design`, leaving the others as they are.
    pub fn apply_design(&mut self, design: &DesignArgs) {
        let DesignArgs {
            curve,
            fit,
            control,
        } = design;
        if let Some(d) = curve.degree {
            self.degree = Some(d);
        }
        if let Some(m) = curve.method {
            self.bspline_method = m;
            self.playback = match m {
                Method::DualQuat => MotionKind::DualQuat,
                Method::Polar => MotionKind::Polar,
            };
        }
        if curve.no_align {
            self.align = false;
        }
        if let Some(r) = curve.radius {
            self.manual_radius = true;
            self.radius = r;
        }
        if let Some(k) = &curve.knots {
            self.knots = k.to_string();
        }
        if let Some(c) = fit.ctrl {
            self.ctrl = Some(c);
        }
        if let Some(p) = fit.params {
            self.params = Some(p);
        }
        if fit.free_ends {
            self.free_ends = true;
        }
        if let Some(w) = &control.weights {
            self.weights = Some(w.0.clone());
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
    /// The trajectory as read (for its format, lines and timestamps).
    pub trajectory: Arc<Trajectory>,
    /// The poses as edited (equal to the trajectory's until edited).
    pub poses: Arc<Vec<Pose>>,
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
        let mut doc = Self {
            source,
            trajectory: Arc::new(trajectory),
            poses,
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
        match motion_core::io::parse_poses(crate::DEFAULT_POSES, None) {
            Ok(t) => Self::new(Source::Bundled, t, 0),
            // The bundled file is checked by a test; never leave the viewer without data.
            Err(_) => Self::new(
                Source::Bundled,
                Trajectory::from_poses(vec![Pose::identity()], None),
                0,
            ),
        }
    }

    /// The timestamps, when the file carries them.
    pub fn timestamps(&self) -> Option<&Timestamps> {
        self.trajectory.timestamps.as_ref()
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
        self.edited = self.poses.as_slice() != self.trajectory.poses.as_slice();
        self.measure();
    }

    /// Undoes every edit.
    pub fn revert(&mut self) {
        if self.edited {
            self.poses = Arc::new(self.trajectory.poses.clone());
            self.version += 1;
            self.edited = false;
            self.measure();
        }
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
        assert_eq!(s.resolution, 100);
        assert_eq!(s.knot_placement(), Ok(None));
    }

    #[test]
    fn fit_to_clamps_into_the_new_ranges() {
        let mut s = Settings {
            degree: Some(5),
            ctrl: Some(8),
            weights: Some(vec![2.0; 9]),
            ..Default::default()
        };
        s.fit_to(4);
        assert_eq!(s.degree, Some(3));
        assert_eq!(s.ctrl, None, "8 of 4 poses: back to interpolation");
        assert_eq!(s.weights.as_ref().map(Vec::len), Some(4));
        let mut s = Settings {
            degree: Some(3),
            ctrl: Some(2),
            ..Default::default()
        };
        s.fit_to(10);
        assert_eq!(s.ctrl, Some(4), "at least degree + 1");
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
