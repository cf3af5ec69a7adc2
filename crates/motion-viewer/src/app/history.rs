//! Undo and redo. Before an undoable [`Action`] is applied, the state it may change is
//! saved: the poses (with their times), the design settings and the refined control
//! net ([`Snapshot`], shared, not copied). Consecutive actions of one gesture (a drag
//! of the gizmo or a slider, typing into one field) make one step: a step stays open
//! for actions of its [`Gesture`] until the pointer is released or the keyboard focus
//! moves. Camera, selection, layers and playback are not undoable; opening a file
//! clears the history.

use std::collections::VecDeque;
use std::sync::Arc;

use motion_args::DesignArgs;
use motion_core::Pose;
use motion_io::Timestamps;

use super::action::Action;
use super::refine::ControlNet;

/// Most steps kept.
pub const MAX_STEPS: usize = 100;
/// Most poses held by the steps together (about 60 MB); older steps go first.
pub const MAX_POSES_HELD: usize = 1_000_000;

/// What undo restores.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// The poses.
    pub poses: Arc<Vec<Pose>>,
    /// Their times.
    pub times: Option<Arc<Timestamps>>,
    /// Which file pose each is.
    pub origins: Option<Arc<Vec<Option<usize>>>>,
    /// The pose version they had.
    pub version: u64,
    /// The design options.
    pub design: DesignArgs,
    /// The resolution as set.
    pub resolution: Option<usize>,
    /// The refined control-point motion, when it refined the state saved.
    pub net: Option<ControlNet>,
    /// The data pose selected.
    pub selected: Option<usize>,
    /// The control pose selected.
    pub selected_control: Option<usize>,
}

impl Snapshot {
    /// Whether `self` and `other` hold the same undoable state (selection aside).
    pub fn same_state(&self, other: &Snapshot) -> bool {
        self.version == other.version
            && self.design == other.design
            && self.resolution == other.resolution
            && self.net == other.net
    }
}

/// What makes consecutive actions one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gesture {
    /// Moving or turning data pose `i` (gizmo, fields).
    Pose(usize),
    /// Moving or turning control pose `i` of the refined motion.
    Control(usize),
    /// The design controls (sliders, boxes, weights).
    Design,
    /// The radius field.
    Radius,
    /// Typing the knot vector.
    KnotText,
    /// The resolution slider or field.
    Resolution,
}

/// An undoable action: how the step is named, and what it joins.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edit {
    /// The step's name ("move pose 2").
    pub label: String,
    /// The gesture it continues, if it can continue one.
    pub gesture: Option<Gesture>,
}

impl Edit {
    /// The edit `action` makes, if it is undoable.
    pub fn of(action: &Action) -> Option<Self> {
        let (label, gesture) = match action {
            Action::SetDesign(_) => ("change the design".to_owned(), Some(Gesture::Design)),
            Action::SetRadius(_) => ("set the radius".to_owned(), Some(Gesture::Radius)),
            Action::SetKnots(_) => ("choose the knots".to_owned(), None),
            Action::TypeKnots(_) => ("type the knots".to_owned(), Some(Gesture::KnotText)),
            Action::SetResolution(_) => {
                ("set the resolution".to_owned(), Some(Gesture::Resolution))
            }
            Action::InsertKnot => ("insert a knot".to_owned(), None),
            Action::ResetControlNet => ("poses as control points".to_owned(), None),
            Action::MoveControl { index, .. } | Action::RotateControl { index, .. } => (
                format!("move control pose {index}"),
                Some(Gesture::Control(*index)),
            ),
            Action::MovePose { index, .. } => {
                (format!("move pose {index}"), Some(Gesture::Pose(*index)))
            }
            Action::SetEuler { index, .. } => {
                (format!("turn pose {index}"), Some(Gesture::Pose(*index)))
            }
            Action::RevertEdits => ("revert the edits".to_owned(), None),
            Action::InsertPose => ("insert a pose".to_owned(), None),
            Action::DeletePose => ("delete a pose".to_owned(), None),
            // Not undoable: files (opening one clears the history), the view, the
            // selection, playback, export choices, and undo and redo themselves.
            Action::SetPathText(_)
            | Action::Open(_)
            | Action::OpenBytes(..)
            | Action::DropFailed { .. }
            | Action::Reload
            | Action::OpenBundled
            | Action::SetOverlayPathText(_)
            | Action::OpenOverlay(_)
            | Action::CloseOverlay
            | Action::SetOverlayAlign(_)
            | Action::SetOverlayMetric(_)
            | Action::SetOverlayOffset(_)
            | Action::SetOverlayTopic(_)
            | Action::OpenDialog(_)
            | Action::SetLayer(..)
            | Action::SetPlotRotation(_)
            | Action::TogglePlay
            | Action::SetPlaybackU(_)
            | Action::SetPlaybackMotion(_)
            | Action::SetPlaySeconds(_)
            | Action::SetPlaySpeed(_)
            | Action::SetPlaybackSpacing(_)
            | Action::SetExportOptions(_)
            | Action::SetTopic(_)
            | Action::SetPlotAcceleration(_)
            | Action::Select(_)
            | Action::SelectControl(_)
            | Action::Undo
            | Action::Redo
            | Action::SetExport(_)
            | Action::Export(_)
            | Action::SavePoses(_)
            | Action::SetBodyScale(_)
            | Action::SetUp(_)
            | Action::SetMaxBodies(_)
            | Action::Camera(_)
            | Action::SetGizmo(_)
            | Action::ViewLaidOut(_) => return None,
        };
        Some(Self { label, gesture })
    }
}

#[derive(Debug, Clone)]
struct Step {
    label: String,
    state: Snapshot,
}

/// The steps to undo and to redo.
#[derive(Debug, Default)]
pub struct History {
    undo: VecDeque<Step>,
    redo: Vec<Step>,
    /// The gesture of the newest step while it may still grow.
    open: Option<Gesture>,
    /// The widget with keyboard focus last frame.
    focus: Option<egui::Id>,
}

impl History {
    /// Records that `edit` changed the state saved in `before`: a new step, unless
    /// it continues the open gesture.
    pub fn record(&mut self, edit: Edit, before: Snapshot) {
        if edit.gesture.is_some() && edit.gesture == self.open {
            return;
        }
        self.undo.push_back(Step {
            label: edit.label,
            state: before,
        });
        self.redo.clear();
        self.open = edit.gesture;
        self.trim();
    }

    /// Drops the oldest steps beyond [`MAX_STEPS`] or [`MAX_POSES_HELD`] (poses
    /// shared by several steps, as after design changes, count once).
    fn trim(&mut self) {
        let held = |h: &Self| {
            let mut seen = std::collections::HashSet::new();
            h.undo
                .iter()
                .chain(&h.redo)
                .filter(|s| seen.insert(Arc::as_ptr(&s.state.poses)))
                .map(|s| s.state.poses.len())
                .sum::<usize>()
        };
        while self.undo.len() > 1 && (self.undo.len() > MAX_STEPS || held(self) > MAX_POSES_HELD) {
            self.undo.pop_front();
        }
    }

    /// Ends the open gesture: the next edit is a new step.
    pub fn close(&mut self) {
        self.open = None;
    }

    /// After each frame: a released pointer or moved focus ends the gesture.
    pub fn end_frame(&mut self, released: bool, focus: Option<egui::Id>) {
        if released || focus != self.focus {
            self.close();
        }
        self.focus = focus;
    }

    /// Forgets every step (a new document).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
        self.open = None;
    }

    /// The name of the step undo would undo.
    pub fn undo_label(&self) -> Option<&str> {
        self.undo.back().map(|s| s.label.as_str())
    }

    /// The name of the step redo would redo.
    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|s| s.label.as_str())
    }

    /// How many steps can be undone and redone.
    pub fn len(&self) -> (usize, usize) {
        (self.undo.len(), self.redo.len())
    }

    /// Undoes the newest step: the state to restore, with its name; `now` becomes
    /// the redo.
    pub(super) fn undo(&mut self, now: Snapshot) -> Option<(Snapshot, String)> {
        self.open = None;
        let (back, restore) = self.undo.pop_back()?.turned(now);
        self.redo.push(back);
        Some(restore)
    }

    /// Redoes the step last undone: the state to restore, with its name.
    pub(super) fn redo(&mut self, now: Snapshot) -> Option<(Snapshot, String)> {
        self.open = None;
        let (back, restore) = self.redo.pop()?.turned(now);
        self.undo.push_back(back);
        Some(restore)
    }
}

impl Step {
    /// The step the other way (to `now`, named the same), and the state it saved.
    fn turned(self, now: Snapshot) -> (Step, (Snapshot, String)) {
        let back = Step {
            label: self.label.clone(),
            state: now,
        };
        (back, (self.state, self.label))
    }
}

impl super::ViewerApp {
    /// The undoable state now.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            poses: self.doc.poses.clone(),
            times: self.doc.times.clone(),
            origins: self.doc.origins.clone(),
            version: self.doc.version,
            design: self.settings.design.clone(),
            resolution: self.settings.resolution,
            // a net that no longer refines the motion is dropped before it is drawn
            net: self.refined_job().and(self.net.clone()),
            selected: self.selected,
            selected_control: self.selected_control,
        }
    }

    /// Back to `state` (an undo or a redo).
    fn restore(&mut self, state: Snapshot) {
        self.doc.set_poses(state.poses, state.times, state.origins);
        self.settings.design = state.design;
        self.settings.resolution = state.resolution;
        let version = self.doc.version;
        self.net = state.net.map(|mut net| {
            // it refines the restored poses, whose version is new
            net.base.0 = version;
            net
        });
        let count = self.doc.poses.len();
        self.selected = state.selected.filter(|&i| i < count);
        self.selected_control = state.selected_control.filter(|_| self.net.is_some());
        self.knots_draft = None;
        self.euler = None;
    }

    /// Undoes the newest step, if there is one.
    pub(super) fn undo(&mut self) {
        let now = self.snapshot();
        if let Some((state, label)) = self.history.undo(now) {
            self.restore(state);
            self.status = Some(format!("undid: {label}"));
        }
    }

    /// Redoes the step last undone, if there is one.
    pub(super) fn redo(&mut self) {
        let now = self.snapshot();
        if let Some((state, label)) = self.history.redo(now) {
            self.restore(state);
            self.status = Some(format!("redid: {label}"));
        }
    }

    /// The undo history.
    pub fn history(&self) -> &History {
        &self.history
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::ViewerApp;

    fn app() -> ViewerApp {
        ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}))
    }

    fn moved(app: &ViewerApp, index: usize, dx: f64) -> Action {
        let pose = crate::app::edit::translated(&app.doc.poses[index], [dx, 0.0, 0.0]).unwrap();
        Action::MovePose { index, pose }
    }

    #[test]
    fn one_gesture_is_one_step_until_it_closes() {
        let mut app = app();
        let start = app.doc.poses.clone();
        for _ in 0..5 {
            app.apply(moved(&app, 1, 0.1));
        }
        assert_eq!(app.history().len(), (1, 0));
        // another pose is another gesture
        app.apply(moved(&app, 2, 0.1));
        assert_eq!(app.history().len(), (2, 0));
        // the end of a drag closes the step
        app.apply(Action::SetGizmo(None));
        app.apply(moved(&app, 2, 0.1));
        assert_eq!(app.history().len(), (3, 0));
        // what changes nothing is no step
        app.apply(Action::SetDesign(app.settings.design.clone()));
        app.apply(Action::Select(Some(0)));
        assert_eq!(app.history().len(), (3, 0));
        for _ in 0..3 {
            app.apply(Action::Undo);
        }
        assert_eq!(app.doc.poses, start);
        assert_eq!(app.history().len(), (0, 3));
        assert_eq!(app.history().redo_label(), Some("move pose 1"));
        app.apply(Action::Undo);
        assert_eq!(app.doc.poses, start, "nothing more to undo");
        app.apply(Action::Redo);
        let x = app.doc.poses[1].translation()[0];
        assert!((x - start[1].translation()[0] - 0.5).abs() < 1e-12, "{x}");
        assert_eq!(app.doc.poses[2], start[2], "only the first step redone");
    }

    /// The undoable state, compared by value.
    fn state(app: &ViewerApp) -> (Vec<Pose>, DesignArgs, Option<usize>, Option<ControlNet>) {
        let s = app.snapshot();
        (s.poses.to_vec(), s.design, s.resolution, s.net)
    }

    #[test]
    fn every_undoable_action_is_undone_by_one_undo() {
        let mut app = app();
        app.apply(Action::SetLayer(crate::layers::Layer::BSpline, true));
        assert!(app.wait_idle(std::time::Duration::from_secs(30)));
        // each step builds on the last, so those that need a net or an edit have one
        let steps: Vec<fn(&ViewerApp) -> Action> = vec![
            |a| {
                let mut design = a.settings.design.clone();
                design.curve.degree = Some(2);
                Action::SetDesign(design)
            },
            |_| Action::SetRadius(Some(2.5)),
            |_| Action::SetKnots(Some(motion_core::design::KnotPlacement::Uniform)),
            |_| Action::TypeKnots("0,0,0,0.5,1,1,1".to_owned()),
            |_| Action::SetKnots(None),
            |_| Action::SetResolution(Some(7)),
            |_| Action::SetPlaybackU(0.4),
            |_| Action::InsertKnot,
            |_| Action::MoveControl {
                index: 1,
                delta: [0.5, 0.0, 0.0],
            },
            |_| Action::RotateControl {
                index: 2,
                axis: 2,
                angle: 0.3,
            },
            |_| Action::ResetControlNet,
            |a| moved(a, 1, 0.25),
            |_| Action::SetEuler {
                index: 2,
                degrees: [0.0, 10.0, 20.0],
            },
            |_| Action::RevertEdits,
            |_| Action::Select(Some(1)),
            |_| Action::InsertPose,
            |_| Action::Select(Some(2)),
            |_| Action::DeletePose,
        ];
        let mut undoable = 0;
        for step in steps {
            let action = step(&app);
            if matches!(action, Action::RevertEdits) {
                // something to revert
                app.apply(moved(&app, 1, 0.5));
                app.history.close();
            }
            let Some(edit) = Edit::of(&action) else {
                app.apply(action);
                continue;
            };
            undoable += 1;
            let before = state(&app);
            let steps = app.history().len().0;
            app.apply(action.clone());
            assert!(app.wait_idle(std::time::Duration::from_secs(30)));
            assert_ne!(state(&app), before, "{action:?} changes something");
            assert_eq!(app.history().len().0, steps + 1, "{action:?}: one step");
            assert_eq!(app.history().undo_label(), Some(edit.label.as_str()));
            app.apply(Action::Undo);
            assert_eq!(state(&app), before, "{action:?} is undone");
            app.apply(Action::Redo);
            assert_ne!(state(&app), before, "{action:?} is redone");
            app.history.close();
            assert!(app.wait_idle(std::time::Duration::from_secs(30)));
        }
        assert_eq!(undoable, 15);
    }

    #[test]
    fn the_history_is_bounded_and_a_new_step_drops_the_redo() {
        let mut app = app();
        for r in 1..=MAX_STEPS + 20 {
            app.apply(Action::SetResolution(Some(r)));
            app.history.close();
        }
        assert_eq!(app.history().len(), (MAX_STEPS, 0));
        for _ in 0..MAX_STEPS {
            app.apply(Action::Undo);
        }
        // the oldest steps went first: back to the 20th value, not the start
        assert_eq!(app.settings.resolution, Some(20));
        app.apply(Action::SetResolution(Some(7)));
        assert_eq!(app.history().len(), (1, 0));
    }
}
