//! Applying the user's actions: the one place where what the interface asked for
//! changes the app (in the spirit of rerun's command handling).

use motion_core::design::KnotPlacement;

use super::action::{Action, CameraMove};
use super::history::Edit;
use super::{ViewerApp, edit};
use crate::render::OrbitCamera;

impl ViewerApp {
    /// Applies one action; an undoable one that changes something is a step of the
    /// history (or continues the gesture's step).
    pub fn apply(&mut self, action: Action) {
        let Some(edit) = Edit::of(&action) else {
            return self.perform(action);
        };
        let before = self.snapshot();
        self.perform(action);
        if !before.same_state(&self.snapshot()) {
            self.history.record(edit, before);
        }
    }

    fn perform(&mut self, action: Action) {
        match action {
            Action::SetPathText(text) => self.path_text = text,
            Action::Open(path) => self.open_path(path),
            Action::OpenBytes(name, bytes) => self.open_bytes(name, bytes),
            Action::DropFailed { name, reason } => self.drop_failed(name, reason),
            Action::Reload => self.reload(),
            Action::OpenBundled => self.open_bundled(),
            Action::SetOverlayPathText(text) => self.overlay.path_text = text,
            Action::OpenOverlay(path) => self.open_overlay(path),
            Action::CloseOverlay => self.close_overlay(),
            Action::SetOverlayAlign(align) => self.overlay.settings.align = align,
            Action::SetOverlayMetric(metric) => self.overlay.settings.metric = metric,
            Action::SetOverlayOffset(offset) => self.overlay.settings.offset = offset,
            Action::SetOverlayTopic(topic) => self.choose_overlay_topic(topic),
            Action::OpenDialog(purpose) => self.open_dialog(purpose),
            Action::SetLayer(layer, on) => *self.settings.layers.get_mut(layer) = on,
            Action::SetDesign(design) => self.settings.design = design,
            Action::SetRadius(radius) => self.settings.design.curve.radius = radius,
            Action::SetKnots(knots) => {
                self.settings.design.curve.knots = knots;
                self.knots_draft = None;
            }
            Action::TypeKnots(text) => {
                if let Ok(k @ KnotPlacement::Given(_)) = text.parse() {
                    self.settings.design.curve.knots = Some(k);
                }
                self.knots_draft = Some(text);
            }
            Action::SetResolution(r) => self.settings.resolution = r,
            Action::SetPlotRotation(on) => self.plot_rotation = on,
            Action::TogglePlay => self.playback.playing = !self.playback.playing,
            Action::SetPlaybackU(u) => self.playback.u = u.clamp(0.0, 1.0),
            Action::SetPlaybackMotion(kind) => self.settings.playback = kind,
            Action::SetPlaySeconds(s) => self.settings.play_seconds = s,
            Action::SetPlaybackSpacing(spacing) => self.playback.spacing = spacing,
            Action::SetPlaySpeed(speed) => {
                let range = super::playback::SPEED_RANGE;
                self.playback.speed = speed.clamp(*range.start(), *range.end());
            }
            Action::SetPlotAcceleration(on) => self.plot_acceleration = on,
            Action::Select(index) => {
                self.selected = index.filter(|&i| i < self.doc.poses.len());
                self.selected_control = None;
            }
            Action::SelectControl(index) => {
                self.selected_control = index;
                if index.is_some() {
                    self.selected = None;
                }
            }
            Action::InsertKnot => {
                let note = self.insert_knot_at_playback();
                self.status = Some(note.unwrap_or_else(|e| e.to_string()));
            }
            Action::ResetControlNet => self.reset_control_net(),
            Action::MoveControl { index, delta } => self.translate_control(index, delta),
            Action::RotateControl { index, axis, angle } => {
                self.rotate_control(index, axis, angle);
            }
            Action::MovePose { index, pose } => self.doc.set_pose(index, pose),
            Action::SetEuler { index, degrees } => {
                if let Some(pose) = self
                    .doc
                    .poses
                    .get(index)
                    .and_then(|p| edit::with_euler(p, degrees))
                {
                    self.doc.set_pose(index, pose);
                    self.euler = Some((index, self.doc.version, degrees));
                }
            }
            Action::RevertEdits => self.doc.revert(),
            Action::InsertPose => {
                let note = self.insert_pose_after_selected();
                self.status = Some(note.unwrap_or_else(|e| e.to_string()));
            }
            Action::DeletePose => {
                let note = self.delete_selected_pose();
                self.status = Some(note.unwrap_or_else(|e| e.to_string()));
            }
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::SetExport(choice) => self.export = choice,
            Action::SetExportOptions(options) => self.export_options = options,
            Action::SetTopic(topic) => self.choose_topic(topic),
            Action::Export(path) => {
                let written = if self.export.is_scene() {
                    self.export_scene(&path)
                } else {
                    self.export_motion(self.export.kind, self.export.format, &path)
                };
                self.status = Some(written.unwrap_or_else(|e| e.to_string()));
            }
            Action::SavePoses(path) => {
                let saved = self.save_poses(&path);
                self.status = Some(saved.unwrap_or_else(|e| e.to_string()));
            }
            Action::SetBodyScale(s) => self.settings.body_scale = s,
            Action::SetUp(up) => {
                self.settings.up = up;
                self.camera.up = up;
                self.frame_request = true;
            }
            Action::SetMaxBodies(n) => self.settings.max_bodies = n,
            Action::Camera(motion) => self.move_camera(motion),
            Action::SetGizmo(drag) => {
                // a drag starts or ends a step
                self.history.close();
                self.gizmo = drag;
            }
            Action::ViewLaidOut(rect) => {
                self.view_rect = Some(rect);
                if self.frame_request && rect.width() > 1.0 && rect.height() > 1.0 {
                    // keep framing while motions compute, so what they add is in view too
                    self.frame_all();
                    self.frame_request = !self.is_idle();
                }
            }
        }
    }

    fn move_camera(&mut self, motion: CameraMove) {
        match motion {
            CameraMove::Orbit(delta) => self.camera.orbit(delta),
            CameraMove::Pan { delta, height } => self.camera.pan(delta, height),
            CameraMove::Zoom(amount) => self.camera.zoom(amount),
            CameraMove::FrameAll => self.frame_all(),
            CameraMove::Reset => {
                self.camera = OrbitCamera {
                    up: self.settings.up,
                    ..Default::default()
                };
                self.frame_request = true;
            }
        }
    }

    /// Frames everything shown in the view as last laid out.
    pub(crate) fn frame_all(&mut self) {
        let Some(rect) = self.view_rect else { return };
        let scene = self.scene();
        scene.frame(&mut self.camera, rect.width() / rect.height().max(1.0));
    }

    /// Roll, pitch and yaw of pose `index` in degrees (as last typed, if they were).
    pub fn euler_of(&self, index: usize) -> Option<[f64; 3]> {
        if let Some((i, v, e)) = self.euler
            && i == index
            && v == self.doc.version
        {
            return Some(e);
        }
        self.doc.poses.get(index).map(edit::euler_degrees)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layers::Layer;
    use std::sync::Arc;

    fn app() -> ViewerApp {
        ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}))
    }

    #[test]
    fn typed_knots_are_kept_and_used_once_they_parse() {
        let mut app = app();
        app.apply(Action::TypeKnots("0,0,0,0,1,1,x".to_owned()));
        assert_eq!(app.settings.design.curve.knots, None, "not yet a vector");
        assert_eq!(app.knots_draft.as_deref(), Some("0,0,0,0,1,1,x"));
        app.apply(Action::TypeKnots("0,0,0,0,1,1,1,1".to_owned()));
        let vector = KnotPlacement::Given(vec![0., 0., 0., 0., 1., 1., 1., 1.]);
        assert_eq!(app.settings.design.curve.knots, Some(vector));
        app.apply(Action::SetKnots(Some(KnotPlacement::Uniform)));
        assert_eq!(app.knots_draft, None);
        assert_eq!(
            app.settings.design.curve.knots,
            Some(KnotPlacement::Uniform)
        );
    }

    #[test]
    fn edits_and_selection_go_through_actions() {
        let mut app = app();
        let v = app.doc.version;
        app.apply(Action::Select(Some(99)));
        assert_eq!(app.selected, None, "no pose 99");
        app.apply(Action::Select(Some(1)));
        assert_eq!(app.selected, Some(1));
        app.apply(Action::SetEuler {
            index: 1,
            degrees: [0.0, 0.0, 45.0],
        });
        assert!(app.doc.edited && app.doc.version > v);
        assert_eq!(app.euler_of(1), Some([0.0, 0.0, 45.0]));
        app.apply(Action::RevertEdits);
        assert!(!app.doc.edited);
        app.apply(Action::SetLayer(Layer::Polygon, true));
        assert!(app.settings.layers.polygon);
    }
}
