//! The panel's design controls: degree, control points, smoothing, resolution,
//! radius, parameters, knots, ends, closed loops, alignment, the B-spline motion's space
//! and weights.

use egui::{RichText, Slider, SliderClamping, Ui};
use motion_args::{DesignArgs, Weights};
use motion_core::Method;
use motion_core::design::{KnotPlacement, Parametrization, max_degree};

use crate::app::state::{DEFAULT_RESOLUTION, FRAMES_PER_SPAN, RESOLUTION_SLIDER_MAX};
use crate::app::{Action, Actions, ViewerApp};
use crate::layers::MotionKind;
use crate::ui::widgets::ERROR;

/// The largest resolution the panel takes: a body is drawn per frame, and a million
/// per motion is already more than a view can show.
const RESOLUTION_MAX: usize = 1_000_000;

/// Shows the design controls; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let count = app.doc().poses.len();
    let has_time = app.doc().timestamps().is_some();
    let s = app.settings();
    // each control edits a copy of the options; a change is one action
    let mut d = s.design.clone();
    let max = max_degree(count).max(1);
    let mut degree = s.degree_for(count);
    if ui
        .add_enabled(count >= 2, Slider::new(&mut degree, 1..=max).text("degree"))
        .changed()
    {
        d.curve.degree = Some(degree);
    }
    let degree = d.curve.degree_for(count).0;
    let mut ctrl = s.ctrl_for(count);
    let low = (degree + 1).min(count);
    let ctrl_text = if crate::ui::smoothing::is_on(s.design.fit.smooth) {
        "control points (smoothing)"
    } else if ctrl >= count {
        "control points (interpolation)"
    } else {
        "control points (approximation)"
    };
    if ui
        .add_enabled(
            count > low,
            Slider::new(&mut ctrl, low..=count.max(low)).text(ctrl_text),
        )
        .changed()
    {
        d.fit.ctrl = (ctrl < count).then_some(ctrl);
    }
    crate::ui::smoothing::show(app, ui, degree, &mut d.fit.smooth);
    resolution(app, ui, actions);
    ui.horizontal(|ui| {
        let mut manual = s.design.curve.radius.is_some();
        let check = ui.checkbox(&mut manual, "Manual hyperspherical radius");
        if check.changed() {
            // the manual radius starts from the automatic one shown
            actions.push(Action::SetRadius(manual.then_some(app.doc().auto_radius)));
        }
        if let Some(mut radius) = s.design.curve.radius {
            let speed = radius.abs().max(1e-3) * 0.01;
            if ui
                .add(
                    egui::DragValue::new(&mut radius)
                        .range(1e-6..=1e12)
                        .speed(speed),
                )
                .labelled_by(check.id)
                .changed()
            {
                actions.push(Action::SetRadius(Some(radius)));
            }
        } else {
            ui.label(format!("R = {:.4} (automatic)", app.doc().auto_radius));
        }
    });
    ui.horizontal(|ui| {
        let label = ui.label("parameters");
        let current = d.fit.params.map_or_else(
            || format!("auto ({})", s.params_for(has_time)),
            |p| p.to_string(),
        );
        egui::ComboBox::from_id_salt("params")
            .selected_text(current)
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut d.fit.params,
                    None,
                    format!("auto ({})", if has_time { "time" } else { "chord" }),
                );
                for p in Parametrization::ALL {
                    ui.selectable_value(&mut d.fit.params, Some(p), p.name());
                }
            })
            .response
            .labelled_by(label.id);
    });
    knots(app, ui, actions);
    ui.horizontal(|ui| {
        let approximating = s.ctrl_for(count) < count;
        ui.add_enabled(
            approximating && !d.curve.closed,
            egui::Checkbox::new(&mut d.fit.free_ends, "Free ends"),
        )
        .on_hover_text("approximations: let the ends move off the first and last pose");
        if ui
            .add_enabled(
                count >= 3,
                egui::Checkbox::new(&mut d.curve.closed, "Closed"),
            )
            .on_hover_text(
                "a loop back to the first pose, without a seam: periodic knots, every \
                 derivative below the degree continuous (3 poses or more)",
            )
            .changed()
            && d.curve.closed
        {
            // a loop has no ends: free ends would only be refused
            d.fit.free_ends = false;
        }
        let mut align = !d.curve.no_align;
        if ui.checkbox(&mut align, "Hemisphere alignment").changed() {
            d.curve.no_align = !align;
        }
    });
    ui.horizontal(|ui| {
        let label = ui.label("B-spline motion space");
        let mut method = s.bspline_method();
        egui::ComboBox::from_id_salt("bspline method")
            .selected_text(method.name())
            .show_ui(ui, |ui| {
                for m in Method::ALL {
                    if ui.selectable_value(&mut method, m, m.name()).changed() {
                        d.curve.method = Some(method);
                    }
                }
            })
            .response
            .labelled_by(label.id);
    });
    weights(app, ui, &mut d);
    if d != s.design {
        actions.push(Action::SetDesign(d));
    }
    crate::ui::knots::show(app, ui, actions);
}

/// The resolution: as set, or automatic (the largest of the shown motions' then).
fn resolution(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let set = app.settings().resolution;
    let mut resolution = set.unwrap_or_else(|| {
        MotionKind::ALL
            .into_iter()
            .filter_map(|k| app.motion(k).map(|r| r.resolution))
            .max()
            .unwrap_or(DEFAULT_RESOLUTION)
    });
    ui.horizontal(|ui| {
        if ui
            .add(
                Slider::new(&mut resolution, 1..=RESOLUTION_SLIDER_MAX)
                    .clamping(SliderClamping::Never)
                    .text("resolution"),
            )
            .on_hover_text("1 to 200 by dragging; type a larger number into the field")
            .changed()
        {
            actions.push(Action::SetResolution(Some(
                resolution.clamp(1, RESOLUTION_MAX),
            )));
        }
        let auto = format!(
            "automatic: {FRAMES_PER_SPAN} frames per knot span, at least {DEFAULT_RESOLUTION}"
        );
        if set.is_none() {
            ui.label(RichText::new("auto").weak()).on_hover_text(auto);
        } else if ui.small_button("auto").on_hover_text(auto).clicked() {
            actions.push(Action::SetResolution(None));
        }
    });
}

/// The knots: a preset, or a vector typed into a field (kept as typed while it does
/// not parse, so typing is not interrupted; the design keeps the last vector that
/// did).
fn knots(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let knots = &app.settings().design.curve.knots;
    let draft = app.knots_draft();
    ui.horizontal(|ui| {
        let label = ui.label("knots");
        // `None` is each job's default: average for the fits, uniform for control points
        let presets = [
            (None, "default"),
            (Some(KnotPlacement::Average), "average"),
            (Some(KnotPlacement::Uniform), "uniform"),
        ];
        let given = draft.is_some() || matches!(knots, Some(KnotPlacement::Given(_)));
        let shown = if given {
            "given vector"
        } else {
            presets
                .iter()
                .find(|(k, _)| k == knots)
                .map_or("default", |(_, name)| name)
        };
        egui::ComboBox::from_id_salt("knots")
            .selected_text(shown)
            .show_ui(ui, |ui| {
                for (k, name) in presets {
                    if ui.selectable_label(!given && *knots == k, name).clicked() {
                        actions.push(Action::SetKnots(k));
                    }
                }
                if ui.selectable_label(given, "given vector").clicked() && !given {
                    let vector = KnotPlacement::Given(vec![0., 0., 0., 0., 1., 1., 1., 1.]);
                    actions.push(Action::SetKnots(Some(vector)));
                }
            })
            .response
            .on_hover_text("default: average knots for the fits, uniform for the control points")
            .labelled_by(label.id);
        if given {
            let mut text = draft
                .map(str::to_owned)
                .unwrap_or_else(|| knots.as_ref().map(ToString::to_string).unwrap_or_default());
            if ui
                .add(
                    egui::TextEdit::singleline(&mut text)
                        .hint_text("v0,v1,...")
                        .desired_width(150.0),
                )
                .labelled_by(label.id)
                .changed()
            {
                actions.push(Action::TypeKnots(text));
            }
        }
    });
    if let Some(text) = draft
        && let Err(e) = text.parse::<KnotPlacement>()
    {
        ui.colored_label(ERROR, e);
    }
}

/// The weights of the control-point motion, edited in `design`.
fn weights(app: &ViewerApp, ui: &mut Ui, design: &mut DesignArgs) {
    let count = app.doc().poses.len();
    egui::CollapsingHeader::new("Weights (control-point motion)")
        .id_salt("weights")
        .show(ui, |ui| {
            let weights = &mut design.control.weights;
            ui.horizontal(|ui| {
                if ui.button("All 1").clicked() {
                    *weights = None;
                }
                if let Some(Weights(w)) = weights
                    && w.len() != count
                {
                    ui.colored_label(ERROR, format!("{} weights for {count} poses", w.len()));
                }
            });
            let row = ui.spacing().interact_size.y + 2.0;
            egui::ScrollArea::vertical()
                .max_height(160.0)
                .id_salt("weights list")
                .show_rows(ui, row, count, |ui, rows| {
                    for i in rows {
                        ui.horizontal(|ui| {
                            let mut w = weights
                                .as_ref()
                                .and_then(|w| w.0.get(i).copied())
                                .unwrap_or(1.0);
                            let label = ui.label(format!("w{i}"));
                            if ui
                                .add(egui::DragValue::new(&mut w).range(1e-3..=1e3).speed(0.01))
                                .labelled_by(label.id)
                                .changed()
                            {
                                let list =
                                    &mut weights.get_or_insert_with(|| Weights(vec![1.0; count])).0;
                                list.resize(count, 1.0);
                                list[i] = w;
                            }
                        });
                    }
                });
        });
}
