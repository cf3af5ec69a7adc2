//! From computed motions to the scene the renderer draws (shared by the window and
//! the headless screenshot).

use std::sync::Arc;

use motion_core::Pose;

use super::compute::{DesignJob, MotionResult};
use super::state::Settings;
use crate::layers::MotionKind;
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
