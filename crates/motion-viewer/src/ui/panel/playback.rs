//! The panel's playback: play or pause, along which motion, how it is paced, the
//! timeline.

use egui::{RichText, Ui};
use motion_core::arc::Spacing;

use crate::app::{Action, Actions, ViewerApp};
use crate::ui::widgets::{among, motion_combo, shown_motions};

/// Shows playback; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let shown = shown_motions(app);
    ui.label(RichText::new("Playback").strong());
    if shown.is_empty() {
        ui.label(RichText::new("show a motion to play it").weak());
        return;
    }
    let along = among(app.settings().playback, &shown);
    ui.horizontal(|ui| {
        let label = if app.playback().playing {
            "Pause"
        } else {
            "Play"
        };
        if ui.button(label).clicked() {
            actions.push(Action::TogglePlay);
        }
        if let Some(k) = motion_combo(ui, "along", "playback motion", along, &shown) {
            actions.push(Action::SetPlaybackMotion(k));
        }
    });
    ui.horizontal(|ui| {
        let label = ui.label(SPACING_COMBO);
        let mut spacing = app.playback().spacing;
        egui::ComboBox::from_id_salt("playback spacing")
            .selected_text(spacing_text(spacing))
            .show_ui(ui, |ui| {
                for s in Spacing::ALL {
                    ui.selectable_value(&mut spacing, s, spacing_text(s));
                }
            })
            .response
            .labelled_by(label.id)
            .on_hover_text(
                "uniform: equal steps of u (of time, along a fit with time parameters); \
                 arc length: constant speed along the path, one pass in the seconds per pass",
            );
        if spacing != app.playback().spacing {
            actions.push(Action::SetPlaybackSpacing(spacing));
        }
    });
    if let Some(problem) = app.playback_arc_problem() {
        ui.label(RichText::new(format!("playing in steps of u: {problem}")).small());
    }
    crate::ui::timeline::position(app, ui, actions);
    crate::ui::timeline::plot(app, ui, actions);
}

/// The label of the playback spacing's combo box.
pub const SPACING_COMBO: &str = "pace";

/// How a spacing is named in the panel.
pub(crate) fn spacing_text(spacing: Spacing) -> &'static str {
    match spacing {
        Spacing::Uniform => "uniform (in u, or in time)",
        Spacing::Arc => "constant speed (arc length)",
    }
}
