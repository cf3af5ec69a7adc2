//! The panel's knot insertion in the control-point motion (docs/math.md §12), and the
//! fields of a selected control pose.

use egui::{RichText, Ui};

use crate::app::{Action, Actions, ViewerApp};

/// Why insertion keeps the curve, for the button's tooltip.
const WHY_EXACT: &str = "Adds a knot at the playback parameter u (Boehm's insertion): one more \
control pose, the same motion until you move it. The control points insertion makes are \
blends of their neighbours and in general not weighted poses (off the Study quadric, for dq \
and polar alike), so the refined motion is kept exactly as its curve; editing the poses or \
the control-point options goes back to the poses as control points.";

/// The button, and what has been inserted.
pub fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let blocked = app.knot_insertion_blocked();
    ui.horizontal(|ui| {
        let button = ui
            .add_enabled(
                blocked.is_none(),
                egui::Button::new("Insert knot at playback position"),
            )
            .on_hover_text(WHY_EXACT);
        let button = match &blocked {
            Some(why) => button.on_disabled_hover_text(why.as_str()),
            None => button,
        };
        if button.clicked() {
            actions.push(Action::InsertKnot);
        }
        if app.control_net().is_some() && ui.button("Poses as control points").clicked() {
            actions.push(Action::ResetControlNet);
        }
    });
    if let Some(net) = app.control_net() {
        let knots: Vec<String> = net.inserted.iter().map(|u| format!("{u:.3}")).collect();
        ui.label(
            RichText::new(format!(
                "knots inserted at u = {}: {} control poses (click one in the view to move it)",
                knots.join(", "),
                net.curve.curve.knots().loop_count()
            ))
            .small(),
        );
    }
}

/// The translation of the selected control pose, when one is selected.
pub fn edit_control(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let Some(index) = app.selected_control() else {
        return;
    };
    let Some(pose) = app.control_pose(index) else {
        return;
    };
    ui.label(format!(
        "Selected: control pose {index} of the control-point motion"
    ));
    if let Some(delta) = super::widgets::translation_fields(ui, &pose, app.doc().body_size) {
        actions.push(Action::MoveControl { index, delta });
    }
    if ui.button("Deselect control pose").clicked() {
        actions.push(Action::SelectControl(None));
    }
}
