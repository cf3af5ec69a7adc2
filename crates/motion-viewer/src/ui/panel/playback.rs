//! The panel's playback: play or pause, along which motion, the timeline.

use egui::{RichText, Ui};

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
    crate::ui::timeline::position(app, ui, actions);
    crate::ui::timeline::plot(app, ui, actions);
}
