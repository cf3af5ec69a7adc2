//! From computed motions to the scene the renderer draws (shared by the window and
//! the headless screenshot).

use std::sync::Arc;

use motion_core::Pose;
use motion_io::UpAxis;

use super::ViewerApp;
use super::compute::{DesignJob, MotionResult};
use super::state::Settings;
use crate::layers::{Layers, MotionKind};
use crate::render::scene::{MotionDraw, SceneData, SceneInput, build};

/// The computed motions, one slot per [`MotionKind`].
pub type Results = [Option<Arc<MotionResult>>; 3];

/// Builds the scene of `poses` and the shown motions of `results`.
pub fn build_scene(
    poses: &[Pose],
    settings: &Settings,
    results: &Results,
    selected: Option<usize>,
    version: u64,
) -> SceneData {
    build_scene_selecting(poses, settings, results, selected, None, version)
}

/// [`build_scene`] with a selected control pose of the refined control-point motion.
pub fn build_scene_selecting(
    poses: &[Pose],
    settings: &Settings,
    results: &Results,
    selected: Option<usize>,
    selected_control: Option<usize>,
    version: u64,
) -> SceneData {
    let motions = MotionKind::ALL
        .into_iter()
        .filter(|k| settings.layers.motion(*k))
        .filter_map(|k| results[k.index()].as_deref())
        .map(|r| MotionDraw {
            kind: r.spec.kind,
            frames: &r.frames,
            control_poses: &r.control_poses,
            own_controls: matches!(r.spec.job, Ok(DesignJob::Refined(_))),
            gap_segments: &r.gap_segments,
        })
        .collect();
    build(
        &SceneInput {
            poses,
            selected,
            selected_control,
            layers: settings.layers,
            motions,
            body_scale: settings.body_scale,
            max_bodies: settings.max_bodies,
            up: settings.up,
        },
        version,
    )
}

/// What the window's scene was built from; a change rebuilds it.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct SceneKey {
    poses: u64,
    results: u64,
    layers: Layers,
    selected: Option<usize>,
    selected_control: Option<usize>,
    body_scale: f32,
    max_bodies: usize,
    up: UpAxis,
    /// The overlay's version and its comparisons' generation.
    overlay: Option<(u64, u64)>,
}

impl ViewerApp {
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
            overlay: (self.overlay.shown.as_ref()).map(|o| (o.version, self.overlay.generation)),
        };
        if self.scene_key.as_ref() != Some(&key) {
            let results: Results = std::array::from_fn(|i| self.motions[i].result.clone());
            let version = self.scene.version + 1;
            let mut scene = build_scene_selecting(
                &self.doc.poses,
                &self.settings,
                &results,
                self.selected,
                self.selected_control,
                version,
            );
            if let Some(o) = &self.overlay.shown {
                let compared = self.overlay.drawn().map(|c| &**c);
                super::overlay::draw(
                    &mut scene,
                    &o.trajectory,
                    compared,
                    self.settings.max_bodies,
                );
            }
            self.scene = Arc::new(scene);
            self.scene_key = Some(key);
        }
        self.scene.clone()
    }

    /// The scene as last built (at the start of this frame, for the interface).
    pub fn current_scene(&self) -> &Arc<SceneData> {
        &self.scene
    }
}
