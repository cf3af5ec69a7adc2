//! The overlay's part of the panel: its file, what it holds, how it is aligned and
//! scored, and its error against the fits (rows of the residual table, dashed lines
//! of the residual plot, the statistics of the chosen metric and the colour bar of the
//! colours the view draws it in).

use std::sync::Arc;

use egui::{RichText, Ui};

use super::plot::colour32;
use super::widgets::{ERROR, path_field, topic_chooser};
use crate::app::overlay::{
    Comparison, OVERLAY_COLOUR, OverlayAlign, OverlayMetric, OverlayProblem, TimeOffsetChoice,
    error_colour,
};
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
    if let Some(bag) = state.bag_topics() {
        actions.push_some(topic_chooser(ui, "overlay topic", bag).map(Action::SetOverlayTopic));
    }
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
    if state.shown.is_some() {
        scoring_controls(app, ui, actions);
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
            // a search has its spinner, beside the choice and under the residuals
            Some(Err(OverlayProblem::OffsetPending)) => continue,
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

/// The alignment, metric and time-offset choices.
fn scoring_controls(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let state = app.overlay();
    let settings = state.settings;
    ui.horizontal(|ui| {
        let label = ui.label("align");
        let mut align = settings.align;
        egui::ComboBox::from_id_salt("overlay align")
            .selected_text(align.name())
            .show_ui(ui, |ui| {
                for a in OverlayAlign::ALL {
                    ui.selectable_value(&mut align, a, a.name());
                }
            })
            .response
            .labelled_by(label.id);
        if align != settings.align {
            actions.push(Action::SetOverlayAlign(align));
        }
        let label = ui.label("metric");
        let mut metric = settings.metric;
        egui::ComboBox::from_id_salt("overlay metric")
            .selected_text(metric.label())
            .show_ui(ui, |ui| {
                for m in OverlayMetric::ALL {
                    ui.selectable_value(&mut metric, m, m.label());
                }
            })
            .response
            .labelled_by(label.id);
        if metric != settings.metric {
            actions.push(Action::SetOverlayMetric(metric));
        }
    });
    ui.horizontal(|ui| {
        ui.label("time offset");
        let mut offset = settings.offset;
        // "seconds" starts from the offset in use (an estimated one, to be adjusted)
        let typed = match offset {
            TimeOffsetChoice::Seconds(d) => d,
            _ => state
                .drawn()
                .and_then(|c| c.scoring.offset)
                .map_or(0.0, |o| o.seconds),
        };
        ui.selectable_value(&mut offset, TimeOffsetChoice::Off, "off");
        ui.selectable_value(&mut offset, TimeOffsetChoice::Seconds(typed), "seconds");
        ui.selectable_value(&mut offset, TimeOffsetChoice::Estimate, "estimate");
        if let TimeOffsetChoice::Seconds(mut d) = offset {
            let field = egui::DragValue::new(&mut d)
                .speed(0.001)
                .max_decimals(4)
                .suffix(" s");
            if ui.add(field).changed() && d.is_finite() {
                offset = TimeOffsetChoice::Seconds(d);
            }
        }
        if offset == TimeOffsetChoice::Estimate && state.searching() {
            ui.spinner();
        }
        if offset != settings.offset {
            actions.push(Action::SetOverlayOffset(offset));
        }
    });
}

/// The statistics of the overlay's chosen metric against each fit, beside the
/// residuals: rmse, mean, median, std, min, max and count, the alignment's scale (sim3)
/// and the time offset (why there are none is said under the overlay's choices); a
/// spinner while the offset is searched for; then the colour bar of the view's colours.
pub fn statistics(app: &ViewerApp, ui: &mut Ui) {
    let state = app.overlay();
    if state.shown.is_none() {
        return;
    }
    for kind in FITS {
        // the reason there is none is shown under the overlay's choices; a search below
        if let Some(Ok(c)) = state.comparison(kind) {
            ui.label(
                RichText::new(format!(
                    "overlay vs {}: {}, {} aligned",
                    kind.name(),
                    c.scoring.metric.label(),
                    c.scoring.align.name()
                ))
                .strong(),
            );
            egui::Grid::new(("overlay statistics", kind.index()))
                .striped(true)
                .show(ui, |ui| {
                    let s = &c.stats;
                    for name in ["rmse", "mean", "median", "std", "min", "max", "count"] {
                        ui.label(name);
                    }
                    ui.end_row();
                    for v in [s.rmse, s.mean, s.median, s.std, s.min, s.max] {
                        ui.label(number(v));
                    }
                    ui.label(s.count.to_string());
                    ui.end_row();
                });
            let mut notes = Vec::new();
            if c.scoring.align == OverlayAlign::Sim3 {
                notes.push(format!("scale {:.6}", c.alignment.scale));
            }
            if let Some(o) = c.scoring.offset {
                notes.push(match o.std_error {
                    Some(std) => format!(
                        "time offset {} s ± {} s (estimated)",
                        number(o.seconds),
                        number(std)
                    ),
                    None => format!("time offset {} s", number(o.seconds)),
                });
            }
            if !notes.is_empty() {
                ui.label(notes.join(", "));
            }
        }
    }
    if state.searching() {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(OverlayProblem::OffsetPending.to_string());
        });
    }
    if let Some(c) = state.drawn() {
        colour_bar(ui, c);
    }
}

/// The colour map from the smallest error to the largest, as the view draws the
/// overlay, with its ends' values.
fn colour_bar(ui: &mut Ui, c: &Comparison) {
    ui.horizontal(|ui| {
        ui.label(number(c.stats.min));
        let (rect, _) = ui.allocate_exact_size(egui::vec2(160.0, 12.0), egui::Sense::hover());
        let steps = 32;
        let width = rect.width() / steps as f32;
        for k in 0..steps {
            let t = (k as f64 + 0.5) / f64::from(steps);
            let left = rect.left() + width * k as f32;
            let cell = egui::Rect::from_min_max(
                egui::pos2(left, rect.top()),
                egui::pos2(left + width + 0.5, rect.bottom()),
            );
            ui.painter()
                .rect_filled(cell, 0.0, colour32(error_colour(t)));
        }
        ui.label(format!(
            "{} {}",
            number(c.stats.max),
            unit(c.scoring.metric)
        ));
    })
    .response
    .on_hover_text(
        "the overlay's colours in the view: its error, smallest to largest (grey: not scored)",
    );
}

/// The unit of `metric`'s errors.
fn unit(metric: OverlayMetric) -> &'static str {
    match metric {
        OverlayMetric::ApeTranslation | OverlayMetric::RpeTranslation => "m",
        OverlayMetric::ApeRotation | OverlayMetric::RpeRotation => "°",
    }
}

/// A statistic for the panel: four decimals, or three significant digits for small
/// values.
pub fn number(v: f64) -> String {
    if v == 0.0 || v.abs() >= 1e-3 {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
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
            scoring: Default::default(),
            alignment: Default::default(),
            aligned: Vec::new(),
            scored: Vec::new(),
            summary: residuals.summary(),
            residuals,
            errors: vec![0.0],
            stats: motion_core::eval::Stats::new(&[0.0]).unwrap(),
            pose_errors: Vec::new(),
            series: Default::default(),
            dropped,
            in_gaps,
            total: 10,
        }
    }

    #[test]
    fn statistics_read_in_four_decimals_or_three_digits() {
        assert_eq!(number(0.0), "0.0000");
        assert_eq!(number(0.12345), "0.1235");
        assert_eq!(number(-2.5), "-2.5000");
        assert_eq!(number(1.234e-10), "1.234e-10");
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
