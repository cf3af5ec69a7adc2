//! The side panel "Rational B-spline Motion": input, what is shown, the design
//! controls, residuals, overlay, playback, pose editing, export and the view, one
//! module per section, in the order they are shown.

mod design;
mod editing;
mod export;
mod file;
mod layers;
mod playback;
mod residuals;
mod view;

use egui::Ui;

use crate::app::{Actions, ViewerApp};

pub use layers::layer_label;

/// Shows the panel; what the user changes is pushed to `actions`.
pub fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    egui::ScrollArea::vertical().show(ui, |ui| {
        ui.heading("Rational B-spline Motion");
        ui.add_space(4.0);
        file::show(app, ui, actions);
        ui.separator();
        layers::show(app, ui, actions);
        ui.separator();
        design::show(app, ui, actions);
        ui.separator();
        residuals::show(app, ui, actions);
        ui.separator();
        crate::ui::overlay::show(app, ui, actions);
        ui.separator();
        playback::show(app, ui, actions);
        ui.separator();
        editing::show(app, ui, actions);
        ui.separator();
        export::show(app, ui, actions);
        ui.separator();
        view::show(app, ui, actions);
    });
}
