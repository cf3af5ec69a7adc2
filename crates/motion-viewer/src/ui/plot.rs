//! The per-pose residual plot of the shown fits.

use egui::Color32;
use egui_plot::{Legend, Line, Plot, PlotPoints};
use motion_core::design::Residuals;

use crate::layers::{MotionKind, Rgb};

/// Points drawn per line, at most: long inputs are reduced to the largest residual of
/// each bucket, so peaks stay visible and the plot stays fast.
const MAX_POINTS: usize = 2000;

/// A colour for egui.
pub fn colour32(c: Rgb) -> Color32 {
    let [r, g, b] = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgb(r, g, b)
}

/// `(pose index, value)` pairs, bucketed to at most [`MAX_POINTS`] by maximum.
pub fn series(values: &[f64]) -> Vec<[f64; 2]> {
    let bucket = values.len().div_ceil(MAX_POINTS).max(1);
    values
        .chunks(bucket)
        .enumerate()
        .map(|(c, chunk)| {
            let (k, v) = chunk
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (i, &v)| {
                    if v > best.1 { (i, v) } else { best }
                });
            [(c * bucket + k) as f64, v]
        })
        .collect()
}

/// Plots the residuals of each fit, translation or rotation (degrees).
pub fn show(ui: &mut egui::Ui, fits: &[(MotionKind, &Residuals)], rotation: bool) {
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
            for (kind, residuals) in fits {
                let values: Vec<f64> = residuals
                    .per_pose
                    .iter()
                    .map(|r| {
                        if rotation {
                            r.rotation_deg
                        } else {
                            r.translation
                        }
                    })
                    .collect();
                plot.line(
                    Line::new(kind.label(), PlotPoints::from(series(&values)))
                        .color(colour32(kind.colour())),
                );
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_keeps_peaks_when_bucketing() {
        let mut values = vec![0.0; 10_000];
        values[7777] = 5.0;
        let s = series(&values);
        assert!(s.len() <= MAX_POINTS);
        assert!(s.iter().any(|p| p == &[7777.0, 5.0]));
        assert_eq!(series(&[1.0, 2.0]), vec![[0.0, 1.0], [1.0, 2.0]]);
    }
}
