//! The panel's pose editing: the selected pose's fields, undo and redo, inserting
//! and deleting poses, the refined control net, reverting and saving.

use egui::{RichText, Ui};

use crate::app::edit;
use crate::app::{Action, Actions, ViewerApp};
use crate::input::dialog::Purpose;
use crate::ui::widgets::translation_fields;

/// Shows pose editing; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    ui.label(RichText::new("Edit poses").strong());
    let count = app.doc().poses.len();
    ui.horizontal(|ui| {
        let mut index = app.selected().unwrap_or(0);
        let mut selected = app.selected().is_some();
        let check = ui.checkbox(&mut selected, "Selected pose");
        if check.changed() {
            actions.push(Action::Select(
                selected.then_some(index.min(count.saturating_sub(1))),
            ));
        }
        if selected
            && ui
                .add(egui::DragValue::new(&mut index).range(0..=count.saturating_sub(1)))
                .labelled_by(check.id)
                .changed()
        {
            actions.push(Action::Select(Some(index)));
        }
    });
    if let Some(index) = app.selected().filter(|&i| i < count) {
        if let Some(line) = app.doc().line_of(index) {
            ui.label(
                RichText::new(format!("line {line} of the file"))
                    .small()
                    .weak(),
            );
        }
        let pose = app.doc().poses[index];
        if let Some(d) = translation_fields(ui, &pose, app.doc().body_size)
            && let Some(pose) = edit::translated(&pose, d)
        {
            actions.push(Action::MovePose { index, pose });
        }
        if let Some(mut e) = app.euler_of(index) {
            ui.horizontal(|ui| {
                let label = ui.label("rotation °");
                let mut changed = false;
                for (v, name) in e.iter_mut().zip(["roll ", "pitch ", "yaw "]) {
                    changed |= ui
                        .add(
                            egui::DragValue::new(v)
                                .speed(0.5)
                                .prefix(name)
                                .max_decimals(2),
                        )
                        .labelled_by(label.id)
                        .changed();
                }
                if changed {
                    actions.push(Action::SetEuler { index, degrees: e });
                }
            });
        }
        ui.label(
            RichText::new("or drag the gizmo's arrows (move) and rings (turn) in the view")
                .small()
                .weak(),
        );
    }
    ui.horizontal(|ui| {
        undo_redo(app, ui, actions);
        ui.separator();
        insert_delete(app, ui, actions);
    });
    crate::ui::knots::edit_control(app, ui, actions);
    ui.horizontal(|ui| {
        if ui
            .add_enabled(app.doc().edited, egui::Button::new("Revert edits"))
            .clicked()
        {
            actions.push(Action::RevertEdits);
        }
        if ui.button("Save poses…").clicked() {
            actions.push(Action::OpenDialog(Purpose::SavePoses));
        }
        if app.doc().edited {
            ui.label(RichText::new("edited").italics());
        }
    });
}

/// The Undo and Redo buttons, named by the step they undo or redo.
fn undo_redo(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let history = app.history();
    let (undo, redo) = (history.undo_label(), history.redo_label());
    let button = ui
        .add_enabled(undo.is_some(), egui::Button::new("Undo"))
        .on_hover_text(format!("undo {} (Ctrl+Z)", undo.unwrap_or_default()))
        .on_disabled_hover_text("nothing to undo");
    if button.clicked() {
        actions.push(Action::Undo);
    }
    let button = ui
        .add_enabled(redo.is_some(), egui::Button::new("Redo"))
        .on_hover_text(format!(
            "redo {} (Ctrl+Shift+Z or Ctrl+Y)",
            redo.unwrap_or_default()
        ))
        .on_disabled_hover_text("nothing to redo");
    if button.clicked() {
        actions.push(Action::Redo);
    }
}

/// Insert a pose after the selected one, delete the selected one.
fn insert_delete(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let insertion = app.insertion();
    let button = ui
        .add_enabled(insertion.is_ok(), egui::Button::new("Insert pose after"))
        .on_hover_text(
            "a new pose on the shown motion halfway to the next pose (Insert); \
             after the last pose, one more step like the last",
        );
    let button = match &insertion {
        Err(why) => button.on_disabled_hover_text(why.to_string()),
        Ok(_) => button,
    };
    if button.clicked() {
        actions.push(Action::InsertPose);
    }
    let deletion = app.deletion_blocked();
    let button = ui
        .add_enabled(deletion.is_none(), egui::Button::new("Delete pose"))
        .on_hover_text("delete the selected pose (Delete)");
    let button = match &deletion {
        Some(why) => button.on_disabled_hover_text(why.as_str()),
        None => button,
    };
    if button.clicked() {
        actions.push(Action::DeletePose);
    }
}
