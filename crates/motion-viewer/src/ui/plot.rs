//! The per-pose residual plot of the shown fits.

use egui::Color32;
use egui_plot::{Legend, Line, Plot, PlotPoints};

use crate::layers::{MotionKind, Rgb};

/// A colour for egui.
pub fn colour32(c: Rgb) -> Color32 {
    let [r, g, b] = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgb(r, g, b)
}

/// Plots per-pose residuals of each fit: `(pose, value)` series, translation or
/// rotation (degrees), already thinned (see [`residual_series`](crate::app::compute::residual_series)).
pub fn show(ui: &mut egui::Ui, fits: &[(MotionKind, &[[f64; 2]])], rotation: bool) {
    Plot::new("residuals")
        .height(130.0)
        .legend(Legend::default())
        .x_axis_label("pose")
        .y_axis_label(if rotation { "degrees" } else { "distance" })
        .allow_scroll(false)
        .y_axis_formatter(|mark, _| {
            if mark.value == 0.0 {
                "0".to_owned()
            } else {
                format!("{:.1e}", mark.value)
            }
        })
        .show(ui, |plot| {
            for (kind, series) in fits {
                plot.line(
                    Line::new(kind.label(), PlotPoints::from(series.to_vec()))
                        .color(colour32(kind.colour())),
                );
            }
        });
}
