//! The panel's residuals of the fits: the table and the plot.

use egui::{RichText, Ui};

use crate::app::{Action, Actions, ViewerApp};
use crate::layers::MotionKind;
use crate::ui::plot::{self, colour32};
use crate::ui::widgets::{residual_cells, swatch};

/// Shows the residuals; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    // shared, not copied: residuals of large inputs are long
    let fits: Vec<_> = [MotionKind::DualQuat, MotionKind::Polar]
        .into_iter()
        .filter_map(|k| app.motion(k).cloned())
        .filter(|r| r.residuals.is_some())
        .collect();
    ui.label(RichText::new("Residuals of the fits").strong());
    if fits.is_empty() {
        ui.label(RichText::new("show a dual-quaternion or polar fit").weak());
        return;
    }
    let rows: Vec<_> = fits
        .iter()
        .filter_map(|r| r.residual_summary.map(|s| (r.spec.kind, s)))
        .collect();
    egui::Grid::new("residual table")
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.label("max dist");
            ui.label("RMS dist");
            ui.label("max °");
            ui.label("RMS °");
            ui.end_row();
            for (kind, r) in &rows {
                ui.horizontal(|ui| {
                    swatch(ui, colour32(kind.colour()));
                    ui.label(kind.name());
                });
                residual_cells(ui, r);
            }
            crate::ui::overlay::table_rows(app, ui);
        });
    crate::ui::overlay::statistics(app, ui);
    ui.horizontal(|ui| {
        let mut rotation = app.plot_rotation();
        ui.selectable_value(&mut rotation, false, "translation");
        ui.selectable_value(&mut rotation, true, "rotation");
        if rotation != app.plot_rotation() {
            actions.push(Action::SetPlotRotation(rotation));
        }
    });
    let which = usize::from(app.plot_rotation());
    let names: Vec<_> = fits.iter().map(|r| r.spec.kind.label()).collect();
    let mut lines: Vec<_> = fits
        .iter()
        .zip(&names)
        .map(|(r, name)| plot::Series {
            name,
            colour: r.spec.kind.colour(),
            dashed: false,
            points: &r.residual_series[which],
        })
        .collect();
    let overlay = crate::ui::overlay::error_series(app);
    lines.extend(overlay.iter().map(|(kind, name, c)| plot::Series {
        name,
        colour: kind.colour(),
        dashed: true,
        points: &c.series[which],
    }));
    let seconds = fits.iter().any(|r| r.time.is_some());
    plot::show(ui, &lines, app.plot_rotation(), seconds);
}
