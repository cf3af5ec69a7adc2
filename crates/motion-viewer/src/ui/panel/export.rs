//! The panel's export: which motion, which format, one glTF scene of all, the
//! frames' spacing and, for glTF and USD, a camera.

use egui::{RichText, Ui};
use motion_core::arc::Spacing;
use motion_io::{CameraConvention, OutputFormat};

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
    options(app, choice.format, ui, actions);
}

/// The frames' spacing, and the camera of glTF and USD files.
fn options(app: &ViewerApp, format: OutputFormat, ui: &mut Ui, actions: &mut Actions) {
    let mut options = app.export_options();
    ui.horizontal(|ui| {
        let label = ui.label("frames");
        egui::ComboBox::from_id_salt("export spacing")
            .selected_text(spacing_text(options.spacing))
            .show_ui(ui, |ui| {
                for s in Spacing::ALL {
                    ui.selectable_value(&mut options.spacing, s, spacing_text(s));
                }
            })
            .response
            .labelled_by(label.id);
    });
    if matches!(
        format,
        OutputFormat::Glb | OutputFormat::Gltf | OutputFormat::Usda
    ) {
        ui.horizontal(|ui| {
            let label = ui.label("animate");
            let name = |c: Option<CameraConvention>| match c {
                None => "the axes",
                Some(CameraConvention::OpenCv) => "a camera, OpenCV (+z ahead, -y up)",
                Some(CameraConvention::OpenGl) => "a camera, OpenGL (-z ahead, +y up)",
            };
            egui::ComboBox::from_id_salt("export camera")
                .selected_text(name(options.camera))
                .show_ui(ui, |ui| {
                    let all = std::iter::once(None).chain(CameraConvention::ALL.map(Some));
                    for c in all {
                        ui.selectable_value(&mut options.camera, c, name(c));
                    }
                })
                .response
                .labelled_by(label.id);
        });
        if options.camera.is_some() {
            // the slider keeps the field of view inside (0, 180)
            ui.add(
                egui::Slider::new(&mut options.fov, 1.0..=179.0)
                    .suffix("°")
                    .text("vertical field of view"),
            );
        }
    }
    if options != app.export_options() {
        actions.push(Action::SetExportOptions(options));
    }
}

/// How an export's spacing is named in the panel.
fn spacing_text(spacing: Spacing) -> &'static str {
    match spacing {
        Spacing::Uniform => "uniform in u",
        Spacing::Arc => "equal arc length",
    }
}
