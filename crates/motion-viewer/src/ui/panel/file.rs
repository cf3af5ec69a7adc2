//! The panel's input section: the pose file, reloading it, what was read.

use egui::{RichText, Ui};

use crate::app::state::Source;
use crate::app::{Action, Actions, ViewerApp};
use crate::input::dialog::Purpose;
use crate::ui::widgets::{ERROR, path_field, topic_chooser};

/// Shows the input file; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    // Widths are fixed, not taken from the available width: a resizable panel grows to
    // its content, and content sized from the panel would grow it every frame.
    ui.label("Input file:");
    let field = path_field(ui, app.path_text(), "path of a pose file", "Load");
    actions.push_some(field.typed.map(Action::SetPathText));
    actions.push_some(field.load.map(Action::Open));
    if let Some(bag) = app.bag_topics() {
        actions.push_some(topic_chooser(ui, "input topic", bag).map(Action::SetTopic));
    }
    ui.horizontal(|ui| {
        if ui.button("Open…").clicked() {
            actions.push(Action::OpenDialog(Purpose::Open));
        }
        if ui
            .add_enabled(
                app.doc().source.path().is_some(),
                egui::Button::new("Reload"),
            )
            .clicked()
        {
            actions.push(Action::Reload);
        }
        if ui
            .add_enabled(
                app.doc().source != Source::Bundled,
                egui::Button::new("Default poses"),
            )
            .clicked()
        {
            actions.push(Action::OpenBundled);
        }
        if !app.is_idle() {
            ui.spinner();
        }
    });
    let t = &app.doc().trajectory;
    let mut info = format!(
        "{}: {} poses, {} format",
        app.doc().source.describe(),
        app.doc().poses.len(),
        t.format
    );
    if let Some(span) = app.doc().timestamps().and_then(|t| t.span()) {
        info.push_str(&format!(", {:.3} s", span.seconds()));
    }
    ui.label(RichText::new(info).small());
    if let Some(r) = t.renormalised {
        ui.label(
            RichText::new(format!(
                "{} quaternions were not unit and were normalised (worst: pose {}, norm {:.6})",
                r.count, r.worst_pose, r.worst_norm
            ))
            .small(),
        );
    }
    if let Some(e) = app.load_error() {
        ui.colored_label(ERROR, e.to_string());
        ui.label(RichText::new("(showing the last poses that loaded)").small());
    }
    if let Some(s) = app.status() {
        ui.label(RichText::new(s).small().italics());
    }
}
