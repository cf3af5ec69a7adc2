//! The side panel "Rational B-spline Motion": input, what is shown, the design
//! controls, residuals, playback, pose editing and export.

use egui::{Color32, RichText, Slider, SliderClamping, Ui};
use motion_args::{DesignArgs, Weights};
use motion_core::Method;
use motion_core::design::{KnotPlacement, Parametrization, max_degree};
use motion_io::OutputFormat;

use super::plot::{self, colour32};
use crate::app::state::{DEFAULT_RESOLUTION, FRAMES_PER_SPAN, RESOLUTION_SLIDER_MAX, Source};
use crate::app::{Action, Actions, CameraMove, ExportChoice, ViewerApp};

/// The largest resolution the panel takes: a body is drawn per frame, and a million
/// per motion is already more than a view can show.
const RESOLUTION_MAX: usize = 1_000_000;
use crate::app::edit;
use crate::input::dialog::Purpose;
use crate::layers::{Layer, MotionKind};
use crate::render::UpAxis;

/// Colour of error messages.
pub(super) const ERROR: Color32 = Color32::from_rgb(255, 110, 100);

/// The checkbox label of each layer.
pub fn layer_label(layer: Layer) -> &'static str {
    match layer {
        Layer::Data => "Uploaded data",
        Layer::Polygon => "Control polygon",
        Layer::BSpline => "B-spline motion (poses as control points)",
        Layer::DualQuat => "Dual quaternion",
        Layer::Polar => "Polar decomposition",
    }
}

fn swatch(ui: &mut Ui, colour: Color32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    ui.painter().rect_filled(rect, 3.0, colour);
}

/// Shows the panel; what the user changes is pushed to `actions`.
pub fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    egui::ScrollArea::vertical().show(ui, |ui| {
        ui.heading("Rational B-spline Motion");
        ui.add_space(4.0);
        input(app, ui, actions);
        ui.separator();
        layers(app, ui, actions);
        ui.separator();
        design(app, ui, actions);
        ui.separator();
        residuals(app, ui, actions);
        ui.separator();
        super::overlay::show(app, ui, actions);
        ui.separator();
        playback(app, ui, actions);
        ui.separator();
        editing(app, ui, actions);
        ui.separator();
        export(app, ui, actions);
        ui.separator();
        view(app, ui, actions);
    });
}

/// What the user did with a path field.
pub(super) struct PathField {
    /// The text, when it was edited this frame.
    pub typed: Option<String>,
    /// The path to read, when the button was clicked or Enter pressed on a non-blank text.
    pub load: Option<std::path::PathBuf>,
}

/// A one-line path field holding `text`, with a `button` that loads what it says
/// (Enter in the field does too).
pub(super) fn path_field(ui: &mut Ui, text: &str, hint: &str, button: &str) -> PathField {
    ui.horizontal(|ui| {
        let mut text = text.to_owned();
        let field = ui.add(
            egui::TextEdit::singleline(&mut text)
                .hint_text(hint)
                .desired_width(250.0),
        );
        let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        let load = ((ui.button(button).clicked() || enter) && !text.trim().is_empty())
            .then(|| std::path::PathBuf::from(text.trim()));
        PathField {
            typed: field.changed().then_some(text),
            load,
        }
    })
    .inner
}

fn input(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    // Widths are fixed, not taken from the available width: a resizable panel grows to
    // its content, and content sized from the panel would grow it every frame.
    ui.label("Input file:");
    let field = path_field(ui, &app.path_text, "path of a pose file", "Load");
    actions.push_some(field.typed.map(Action::SetPathText));
    actions.push_some(field.load.map(Action::Open));
    ui.horizontal(|ui| {
        if ui.button("Open…").clicked() {
            actions.push(Action::OpenDialog(Purpose::Open));
        }
        if ui
            .add_enabled(app.doc.source.path().is_some(), egui::Button::new("Reload"))
            .clicked()
        {
            actions.push(Action::Reload);
        }
        if ui
            .add_enabled(
                app.doc.source != Source::Bundled,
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
    let t = &app.doc.trajectory;
    let mut info = format!(
        "{}: {} poses, {} format",
        app.doc.source.describe(),
        app.doc.poses.len(),
        t.format
    );
    if let Some(span) = app.doc.timestamps().and_then(|t| t.span()) {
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
    if let Some(e) = &app.load_error {
        ui.colored_label(ERROR, e.to_string());
        ui.label(RichText::new("(showing the last poses that loaded)").small());
    }
    if let Some(s) = &app.status {
        ui.label(RichText::new(s).small().italics());
    }
}

fn layers(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let count = app.doc.poses.len();
    let ctrl = app.settings.ctrl_for(count);
    let mode = if super::smoothing::is_on(app.settings.design.fit.smooth) {
        "smoothing"
    } else if ctrl >= count {
        "interpolation"
    } else {
        "approximation"
    };
    for layer in Layer::ALL {
        ui.horizontal(|ui| {
            swatch(ui, colour32(layer.colour()));
            let mut on = app.settings.layers.get(layer);
            if ui.checkbox(&mut on, layer_label(layer)).changed() {
                actions.push(Action::SetLayer(layer, on));
            }
            if matches!(layer, Layer::DualQuat | Layer::Polar) {
                ui.label(RichText::new(mode).weak());
            }
            let kind = match layer {
                Layer::BSpline => Some(MotionKind::BSpline),
                Layer::DualQuat => Some(MotionKind::DualQuat),
                Layer::Polar => Some(MotionKind::Polar),
                _ => None,
            };
            if let Some(kind) = kind
                && on
                && app.computing(kind)
            {
                ui.spinner();
            }
        });
        let kind = match layer {
            Layer::BSpline => MotionKind::BSpline,
            Layer::DualQuat => MotionKind::DualQuat,
            Layer::Polar => MotionKind::Polar,
            _ => continue,
        };
        if let Some(e) = app.motion_error(kind) {
            ui.colored_label(ERROR, e.to_string());
        } else if let Some(r) = app.motion(kind) {
            ui.label(
                RichText::new(format!(
                    "{} control points, {} frames, {:.1} ms",
                    r.design.motion.curve().control_points().len(),
                    r.frames.len(),
                    r.elapsed.as_secs_f64() * 1e3
                ))
                .small()
                .weak(),
            );
        }
    }
}

fn design(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let count = app.doc.poses.len();
    let has_time = app.doc.timestamps().is_some();
    let s = &app.settings;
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
    let ctrl_text = if super::smoothing::is_on(s.design.fit.smooth) {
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
    super::smoothing::show(app, ui, degree, &mut d.fit.smooth);
    resolution(app, ui, actions);
    ui.horizontal(|ui| {
        let mut manual = s.design.curve.radius.is_some();
        let check = ui.checkbox(&mut manual, "Manual hyperspherical radius");
        if check.changed() {
            // the manual radius starts from the automatic one shown
            actions.push(Action::SetRadius(manual.then_some(app.doc.auto_radius)));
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
            ui.label(format!("R = {:.4} (automatic)", app.doc.auto_radius));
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
            approximating,
            egui::Checkbox::new(&mut d.fit.free_ends, "Free ends"),
        )
        .on_hover_text("approximations: let the ends move off the first and last pose");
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
    super::knots::show(app, ui, actions);
}

/// The resolution: as set, or automatic (the largest of the shown motions' then).
fn resolution(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let set = app.settings.resolution;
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
    let knots = &app.settings.design.curve.knots;
    let draft = &app.knots_draft;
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
                .clone()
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
    let count = app.doc.poses.len();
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

fn residuals(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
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
            super::overlay::table_rows(app, ui);
        });
    ui.horizontal(|ui| {
        let mut rotation = app.plot_rotation;
        ui.selectable_value(&mut rotation, false, "translation");
        ui.selectable_value(&mut rotation, true, "rotation");
        if rotation != app.plot_rotation {
            actions.push(Action::SetPlotRotation(rotation));
        }
    });
    let which = usize::from(app.plot_rotation);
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
    let overlay = super::overlay::error_series(app);
    lines.extend(overlay.iter().map(|(kind, name, c)| plot::Series {
        name,
        colour: kind.colour(),
        dashed: true,
        points: &c.series[which],
    }));
    let seconds = fits.iter().any(|r| r.time.is_some());
    plot::show(ui, &lines, app.plot_rotation, seconds);
}

/// The max and RMS cells of a residual table row, and the row's end.
pub(super) fn residual_cells(ui: &mut Ui, r: &motion_core::design::ResidualSummary) {
    ui.label(format!("{:.3e}", r.max_translation));
    ui.label(format!("{:.3e}", r.rms_translation));
    ui.label(format!("{:.3e}", r.max_rotation_deg));
    ui.label(format!("{:.3e}", r.rms_rotation_deg));
    ui.end_row();
}

fn shown_motions(app: &ViewerApp) -> Vec<MotionKind> {
    MotionKind::ALL
        .into_iter()
        .filter(|k| app.settings.layers.motion(*k))
        .collect()
}

/// A combo box of `choices`; the one picked, when the user picks one.
fn motion_combo(
    ui: &mut Ui,
    label: &str,
    id: &str,
    value: MotionKind,
    choices: &[MotionKind],
) -> Option<MotionKind> {
    let label = ui.label(label);
    let mut picked = None;
    egui::ComboBox::from_id_salt(id)
        .selected_text(value.label())
        .show_ui(ui, |ui| {
            for k in choices {
                if ui.selectable_label(value == *k, k.label()).clicked() {
                    picked = Some(*k);
                }
            }
        })
        .response
        .labelled_by(label.id);
    picked
}

/// `current` if it is among `shown`, else the first shown (what the app switches to
/// before the next frame).
fn among(current: MotionKind, shown: &[MotionKind]) -> MotionKind {
    if shown.contains(&current) {
        current
    } else {
        shown[0]
    }
}

fn playback(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let shown = shown_motions(app);
    ui.label(RichText::new("Playback").strong());
    if shown.is_empty() {
        ui.label(RichText::new("show a motion to play it").weak());
        return;
    }
    let along = among(app.settings.playback, &shown);
    ui.horizontal(|ui| {
        let label = if app.playback.playing {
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
    super::timeline::position(app, ui, actions);
    super::timeline::plot(app, ui, actions);
}

fn editing(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    ui.label(RichText::new("Edit poses").strong());
    let count = app.doc.poses.len();
    ui.horizontal(|ui| {
        let mut index = app.selected.unwrap_or(0);
        let mut selected = app.selected.is_some();
        let check = ui.checkbox(&mut selected, "Selected pose");
        if check.changed() {
            actions.push(Action::Select(
                selected.then_some(index.min(count.saturating_sub(1))),
            ));
        }
        if selected
            && ui
                .add(egui::DragValue::new(&mut index).range(0..=count.saturating_sub(1)))
                .labelled_by(check.id)
                .changed()
        {
            actions.push(Action::Select(Some(index)));
        }
    });
    if let Some(index) = app.selected.filter(|&i| i < count) {
        if let Some(line) = app.doc.line_of(index) {
            ui.label(
                RichText::new(format!("line {line} of the file"))
                    .small()
                    .weak(),
            );
        }
        let pose = app.doc.poses[index];
        if let Some(d) = translation_fields(ui, &pose, app.doc.body_size)
            && let Some(pose) = edit::translated(&pose, d)
        {
            actions.push(Action::MovePose { index, pose });
        }
        if let Some(mut e) = app.euler_of(index) {
            ui.horizontal(|ui| {
                let label = ui.label("rotation °");
                let mut changed = false;
                for (v, name) in e.iter_mut().zip(["roll ", "pitch ", "yaw "]) {
                    changed |= ui
                        .add(
                            egui::DragValue::new(v)
                                .speed(0.5)
                                .prefix(name)
                                .max_decimals(2),
                        )
                        .labelled_by(label.id)
                        .changed();
                }
                if changed {
                    actions.push(Action::SetEuler { index, degrees: e });
                }
            });
        }
        ui.label(
            RichText::new("or drag the gizmo's arrows (move) and rings (turn) in the view")
                .small()
                .weak(),
        );
    }
    ui.horizontal(|ui| {
        undo_redo(app, ui, actions);
        ui.separator();
        insert_delete(app, ui, actions);
    });
    super::knots::edit_control(app, ui, actions);
    ui.horizontal(|ui| {
        if ui
            .add_enabled(app.doc.edited, egui::Button::new("Revert edits"))
            .clicked()
        {
            actions.push(Action::RevertEdits);
        }
        if ui.button("Save poses…").clicked() {
            actions.push(Action::OpenDialog(Purpose::SavePoses));
        }
        if app.doc.edited {
            ui.label(RichText::new("edited").italics());
        }
    });
}

/// The Undo and Redo buttons, named by the step they undo or redo.
fn undo_redo(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let history = app.history();
    let (undo, redo) = (history.undo_label(), history.redo_label());
    let button = ui
        .add_enabled(undo.is_some(), egui::Button::new("Undo"))
        .on_hover_text(format!("undo {} (Ctrl+Z)", undo.unwrap_or_default()))
        .on_disabled_hover_text("nothing to undo");
    if button.clicked() {
        actions.push(Action::Undo);
    }
    let button = ui
        .add_enabled(redo.is_some(), egui::Button::new("Redo"))
        .on_hover_text(format!(
            "redo {} (Ctrl+Shift+Z or Ctrl+Y)",
            redo.unwrap_or_default()
        ))
        .on_disabled_hover_text("nothing to redo");
    if button.clicked() {
        actions.push(Action::Redo);
    }
}

/// Insert a pose after the selected one, delete the selected one.
fn insert_delete(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let insertion = app.insertion();
    let button = ui
        .add_enabled(insertion.is_ok(), egui::Button::new("Insert pose after"))
        .on_hover_text(
            "a new pose on the shown motion halfway to the next pose (Insert); \
             after the last pose, one more step like the last",
        );
    let button = match &insertion {
        Err(why) => button.on_disabled_hover_text(why.to_string()),
        Ok(_) => button,
    };
    if button.clicked() {
        actions.push(Action::InsertPose);
    }
    let deletion = app.deletion_blocked();
    let button = ui
        .add_enabled(deletion.is_none(), egui::Button::new("Delete pose"))
        .on_hover_text("delete the selected pose (Delete)");
    let button = match &deletion {
        Some(why) => button.on_disabled_hover_text(why.as_str()),
        None => button,
    };
    if button.clicked() {
        actions.push(Action::DeletePose);
    }
}

fn export(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    ui.label(RichText::new("Export").strong());
    let shown = shown_motions(app);
    if shown.is_empty() {
        ui.label(RichText::new("show a motion to export it").weak());
        return;
    }
    let mut choice = ExportChoice {
        kind: among(app.export.kind, &shown),
        ..app.export
    };
    ui.horizontal(|ui| {
        if let Some(k) = motion_combo(ui, "motion", "export motion", choice.kind, &shown) {
            choice.kind = k;
        }
        let label = ui.label("as");
        egui::ComboBox::from_id_salt("export format")
            .selected_text(choice.format.name())
            .show_ui(ui, |ui| {
                for f in OutputFormat::ALL {
                    ui.selectable_value(&mut choice.format, f, f.name());
                }
            })
            .response
            .labelled_by(label.id);
        if choice != app.export {
            actions.push(Action::SetExport(choice));
        }
        let ready = if choice.is_scene() {
            shown.iter().any(|k| app.motion(*k).is_some())
        } else {
            app.motion(choice.kind).is_some()
        };
        if ui
            .add_enabled(ready, egui::Button::new("Export…"))
            .clicked()
        {
            actions.push(Action::OpenDialog(Purpose::Export));
        }
    });
    if matches!(choice.format, OutputFormat::Glb | OutputFormat::Gltf) {
        let mut scene = choice.scene;
        if ui
            .checkbox(
                &mut scene,
                "Every shown motion in one file, with the data poses",
            )
            .on_hover_text(
                "each motion its own node and animation, named and coloured as here; \
                 the data poses as static markers",
            )
            .changed()
        {
            actions.push(Action::SetExport(ExportChoice { scene, ..choice }));
        }
    }
}

fn view(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    egui::CollapsingHeader::new("View")
        .id_salt("view")
        .show(ui, |ui| {
            let mut scale = app.settings.body_scale;
            if ui
                .add(
                    Slider::new(&mut scale, 0.05..=10.0)
                        .logarithmic(true)
                        .text("body size"),
                )
                .changed()
            {
                actions.push(Action::SetBodyScale(scale));
            }
            ui.horizontal(|ui| {
                ui.label("up axis");
                for up in UpAxis::ALL {
                    if ui
                        .selectable_label(app.settings.up == up, up.label())
                        .clicked()
                    {
                        actions.push(Action::SetUp(up));
                    }
                }
            });
            if ui.button("Reset camera").clicked() {
                actions.push(Action::Camera(CameraMove::Reset));
            }
            let mut most = app.settings.max_bodies;
            if ui
                .add(
                    Slider::new(&mut most, 100..=1_000_000)
                        .logarithmic(true)
                        .text("most bodies per layer"),
                )
                .on_hover_text(
                    "beyond this many poses or samples, every k-th is drawn; paths stay whole",
                )
                .changed()
            {
                actions.push(Action::SetMaxBodies(most));
            }
            let scene = app.current_scene();
            ui.label(
                RichText::new(format!(
                    "{} triads, {} bodies, {} segments",
                    scene.triads.len(),
                    scene.bodies.len(),
                    scene.segments.len()
                ))
                .small()
                .weak(),
            );
            if scene.data_stride > 1 || scene.sample_stride > 1 {
                ui.label(
                    RichText::new(format!(
                        "drawing {}, {}",
                        every(scene.data_stride, "data pose"),
                        every(scene.sample_stride, "motion sample")
                    ))
                    .small(),
                );
            }
        });
}

/// "every pose", "every 2nd pose", "every 11th pose"...
fn every(n: usize, what: &str) -> String {
    if n <= 1 {
        return format!("every {what}");
    }
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("every {n}{suffix} {what}")
}

/// The x, y and z fields of `pose`'s translation (dragged in steps of a fiftieth of
/// `body_size`); the change, when one was made.
pub(super) fn translation_fields(
    ui: &mut Ui,
    pose: &motion_core::Pose,
    body_size: f32,
) -> Option<[f64; 3]> {
    let t = pose.translation();
    let speed = f64::from(body_size) * 0.02;
    let mut moved = [t[0], t[1], t[2]];
    ui.horizontal(|ui| {
        let label = ui.label("translation");
        let mut changed = false;
        for (v, name) in moved.iter_mut().zip(["x", "y", "z"]) {
            changed |= ui
                .add(
                    egui::DragValue::new(v)
                        .speed(speed)
                        .prefix(format!("{name} ")),
                )
                .labelled_by(label.id)
                .changed();
        }
        changed.then(|| [moved[0] - t[0], moved[1] - t[1], moved[2] - t[2]])
    })
    .inner
}
