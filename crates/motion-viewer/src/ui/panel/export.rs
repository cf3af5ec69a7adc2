//! The panel's export: which motion, which format, one glTF scene of all.

use egui::{RichText, Ui};
use motion_io::OutputFormat;

use crate::app::{Action, Actions, ExportChoice, ViewerApp};
use crate::input::dialog::Purpose;
use crate::ui::widgets::{among, motion_combo, shown_motions};

/// Shows export; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    ui.label(RichText::new("Export").strong());
    let shown = shown_motions(app);
    if shown.is_empty() {
        ui.label(RichText::new("show a motion to export it").weak());
        return;
    }
    let mut choice = ExportChoice {
        kind: among(app.export_choice().kind, &shown),
        ..app.export_choice()
    };
    ui.horizontal(|ui| {
        if let Some(k) = motion_combo(ui, "motion", "export motion", choice.kind, &shown) {
            choice.kind = k;
        }
        let label = ui.label("as");
        egui::ComboBox::from_id_salt("export format")
            .selected_text(choice.format.name())
            .show_ui(ui, |ui| {
                for f in OutputFormat::ALL {
                    ui.selectable_value(&mut choice.format, f, f.name());
                }
            })
            .response
            .labelled_by(label.id);
        if choice != app.export_choice() {
            actions.push(Action::SetExport(choice));
        }
        let ready = if choice.is_scene() {
            shown.iter().any(|k| app.motion(*k).is_some())
        } else {
            app.motion(choice.kind).is_some()
        };
        if ui
            .add_enabled(ready, egui::Button::new("Export…"))
            .clicked()
        {
            actions.push(Action::OpenDialog(Purpose::Export));
        }
    });
    if matches!(choice.format, OutputFormat::Glb | OutputFormat::Gltf) {
        let mut scene = choice.scene;
        if ui
            .checkbox(
                &mut scene,
                "Every shown motion in one file, with the data poses",
            )
            .on_hover_text(
                "each motion its own node and animation, named and coloured as here; \
                 the data poses as static markers",
            )
            .changed()
        {
            actions.push(Action::SetExport(ExportChoice { scene, ..choice }));
        }
    }
}
