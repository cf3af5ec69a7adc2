//! The overlay's part of the panel: its file, what it holds, and its error against
//! the fits (rows of the residual table, dashed lines of the residual plot).

use std::sync::Arc;

use egui::{RichText, Ui};

use super::plot::colour32;
use super::widgets::{ERROR, path_field};
use crate::app::overlay::{Comparison, OVERLAY_COLOUR};
use crate::app::{Action, Actions, ViewerApp};
use crate::input::dialog::Purpose;
use crate::layers::MotionKind;

/// The fits the overlay is compared with.
const FITS: [MotionKind; 2] = [MotionKind::DualQuat, MotionKind::Polar];

/// The overlay section: path field, Load, Open…, Close, and what was read.
pub fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let state = app.overlay();
    ui.horizontal(|ui| {
        let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
        ui.painter()
            .rect_filled(rect, 3.0, colour32(OVERLAY_COLOUR));
        ui.label(RichText::new("Overlay (an estimate against the fit)").strong());
        if state.loading() {
            ui.spinner();
        }
    });
    let field = path_field(
        ui,
        &state.path_text,
        "path of a second trajectory",
        "Load overlay",
    );
    actions.push_some(field.typed.map(Action::SetOverlayPathText));
    actions.push_some(field.load.map(Action::OpenOverlay));
    ui.horizontal(|ui| {
        if ui.button("Open overlay…").clicked() {
            actions.push(Action::OpenDialog(Purpose::Overlay));
        }
        if ui
            .add_enabled(state.shown.is_some(), egui::Button::new("Close overlay"))
            .clicked()
        {
            actions.push(Action::CloseOverlay);
        }
    });
    if let Some(o) = &state.shown {
        let t = &o.trajectory;
        let mut info = format!(
            "{}: {} poses, {} format",
            o.path.display(),
            t.poses.len(),
            t.format
        );
        if let Some(span) = t.time_span() {
            info.push_str(&format!(", {:.3} s", span.seconds()));
        }
        ui.label(RichText::new(info).small());
    }
    if let Some(e) = &state.error {
        ui.colored_label(ERROR, e.to_string());
        if state.shown.is_some() {
            ui.label(RichText::new("(showing the last overlay that loaded)").small());
        }
    }
    // why there is no comparison, or what was dropped (as motion-cli's --clip warns)
    let mut notes: Vec<String> = Vec::new();
    for kind in FITS {
        let note = match state.comparison(kind) {
            Some(Err(e)) => e.to_string(),
            Some(Ok(c)) if c.dropped + c.in_gaps > 0 => dropped_note(c),
            _ => continue,
        };
        if !notes.contains(&note) {
            notes.push(note);
        }
    }
    for note in notes {
        ui.label(RichText::new(note).small().italics());
    }
}

/// The overlay's rows of the residual table: its error against each fit.
pub fn table_rows(app: &ViewerApp, ui: &mut Ui) {
    for (kind, _, c) in error_series(app) {
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 3.0, colour32(OVERLAY_COLOUR));
            ui.label(format!("overlay vs {}", kind.name()));
        });
        super::widgets::residual_cells(ui, &c.summary);
    }
}

/// The overlay's comparisons with the shown fits, with their plot names.
pub fn error_series(app: &ViewerApp) -> Vec<(MotionKind, String, Arc<Comparison>)> {
    FITS.into_iter()
        .filter_map(|kind| match app.overlay().comparison(kind) {
            Some(Ok(c)) => Some((kind, format!("overlay error ({})", kind.name()), c.clone())),
            _ => None,
        })
        .collect()
}

/// What a comparison left out: the overlay poses outside the fit's times and those in
/// gaps of its data (docs/math.md §8), as motion-cli's `--clip` warns.
pub fn dropped_note(c: &Comparison) -> String {
    let gaps = "in gaps of the fit's data (longer than 10 median steps)";
    match (c.dropped, c.in_gaps) {
        (outside, 0) => format!(
            "dropped {outside} of the {} overlay poses, outside the fit's times",
            c.total
        ),
        (0, in_gaps) => format!("dropped {in_gaps} of the {} overlay poses, {gaps}", c.total),
        (outside, in_gaps) => format!(
            "dropped {outside} of the {} overlay poses, outside the fit's times, and {in_gaps} {gaps}",
            c.total
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::design::Residuals;

    fn comparison(dropped: usize, in_gaps: usize) -> Comparison {
        let residuals = Residuals {
            per_pose: Vec::new(),
        };
        Comparison {
            summary: residuals.summary(),
            residuals,
            series: Default::default(),
            dropped,
            in_gaps,
            total: 10,
        }
    }

    #[test]
    fn the_note_counts_what_was_dropped_and_why() {
        assert_eq!(
            dropped_note(&comparison(2, 0)),
            "dropped 2 of the 10 overlay poses, outside the fit's times"
        );
        assert_eq!(
            dropped_note(&comparison(0, 3)),
            "dropped 3 of the 10 overlay poses, in gaps of the fit's data (longer than 10 median steps)"
        );
        assert_eq!(
            dropped_note(&comparison(1, 3)),
            "dropped 1 of the 10 overlay poses, outside the fit's times, and 3 in gaps of the fit's data (longer than 10 median steps)"
        );
    }
}
