//! The residual plot of the shown fits (and of the overlay against them).

use egui::Color32;
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

use crate::layers::Rgb;

/// A colour for egui.
pub fn colour32(c: Rgb) -> Color32 {
    let [r, g, b] = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgb(r, g, b)
}

/// One plotted line.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Its legend entry.
    pub name: &'a str,
    /// Its colour.
    pub colour: Rgb,
    /// Dashed (the overlay) or solid.
    pub dashed: bool,
    /// `(x, value)` points, already thinned (see
    /// [`residual_series`](crate::app::compute::residual_series)).
    pub points: &'a [[f64; 2]],
}

/// Plots residuals, translation or rotation (degrees), against pose index or, with
/// `seconds`, seconds since the first pose.
pub fn show(ui: &mut egui::Ui, lines: &[Series<'_>], rotation: bool, seconds: bool) {
    Plot::new("residuals")
        .height(130.0)
        // small and in the order drawn (the fits, then the overlay's errors): the
        // default's size and name order hid half the panel-wide plot
        .legend(
            Legend::default()
                .text_style(egui::TextStyle::Small)
                .follow_insertion_order(true),
        )
        .x_axis_label(if seconds { "seconds" } else { "pose" })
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
            for s in lines {
                let style = if s.dashed {
                    LineStyle::dashed_loose()
                } else {
                    LineStyle::Solid
                };
                plot.line(
                    Line::new(s.name, PlotPoints::from(s.points.to_vec()))
                        .color(colour32(s.colour))
                        .style(style),
                );
            }
        });
}
