//! The side panel "Rational B-spline Motion": input, what is shown, the design
//! controls, residuals, playback, pose editing and export.

use egui::{Color32, RichText, Slider, SliderClamping, Ui};
use motion_args::Weights;
use motion_core::Method;
use motion_core::design::{KnotPlacement, Parametrization, max_degree};
use motion_core::io::OutputFormat;

use super::plot::{self, colour32};
use crate::app::ViewerApp;
use crate::app::state::{RESOLUTION_SLIDER_MAX, Source};

/// The largest resolution the panel takes: a body is drawn per frame, and a million
/// per motion is already more than a view can show.
const RESOLUTION_MAX: usize = 1_000_000;
use crate::input::dialog::Purpose;
use crate::layers::{Layer, MotionKind};
use crate::render::UpAxis;

/// Colour of error messages.
const ERROR: Color32 = Color32::from_rgb(255, 110, 100);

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

/// Shows the panel.
pub fn show(app: &mut ViewerApp, ui: &mut Ui) {
    egui::ScrollArea::vertical().show(ui, |ui| {
        ui.heading("Rational B-spline Motion");
        ui.add_space(4.0);
        input(app, ui);
        ui.separator();
        layers(app, ui);
        ui.separator();
        design(app, ui);
        ui.separator();
        residuals(app, ui);
        ui.separator();
        playback(app, ui);
        ui.separator();
        editing(app, ui);
        ui.separator();
        export(app, ui);
        ui.separator();
        view(app, ui);
    });
}

fn input(app: &mut ViewerApp, ui: &mut Ui) {
    // Widths are fixed, not taken from the available width: a resizable panel grows to
    // its content, and content sized from the panel would grow it every frame.
    ui.label("Input file:");
    ui.horizontal(|ui| {
        let field = ui.add(
            egui::TextEdit::singleline(&mut app.path_text)
                .hint_text("path of a pose file")
                .desired_width(250.0),
        );
        let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("Load").clicked() || enter) && !app.path_text.trim().is_empty() {
            let path = std::path::PathBuf::from(app.path_text.trim());
            app.open_path(path);
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Open…").clicked() {
            app.open_dialog(Purpose::Open);
        }
        if ui
            .add_enabled(app.doc.source.path().is_some(), egui::Button::new("Reload"))
            .clicked()
        {
            app.reload();
        }
        if ui
            .add_enabled(
                app.doc.source != Source::Bundled,
                egui::Button::new("Default poses"),
            )
            .clicked()
        {
            app.open_bundled();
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
    if let Some(span) = t.time_span() {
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

fn layers(app: &mut ViewerApp, ui: &mut Ui) {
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
                *app.settings.layers.get_mut(layer) = on;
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

fn design(app: &mut ViewerApp, ui: &mut Ui) {
    let count = app.doc.poses.len();
    let has_time = app.doc.timestamps().is_some();
    let auto_radius = app.doc.auto_radius;
    let s = &mut app.settings;
    let max = max_degree(count).max(1);
    let mut degree = s.degree_for(count);
    if ui
        .add_enabled(count >= 2, Slider::new(&mut degree, 1..=max).text("degree"))
        .changed()
    {
        s.design.curve.degree = Some(degree);
    }
    let degree = s.degree_for(count);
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
        s.design.fit.ctrl = (ctrl < count).then_some(ctrl);
    }
    super::smoothing::show(app, ui, degree);
    let s = &mut app.settings;
    let mut resolution = s.resolution;
    if ui
        .add(
            Slider::new(&mut resolution, 1..=RESOLUTION_SLIDER_MAX)
                .clamping(SliderClamping::Never)
                .text("resolution"),
        )
        .on_hover_text("1 to 200 by dragging; type a larger number into the field")
        .changed()
    {
        s.resolution = resolution.clamp(1, RESOLUTION_MAX);
    }
    ui.horizontal(|ui| {
        let mut manual = s.design.curve.radius.is_some();
        let check = ui.checkbox(&mut manual, "Manual hyperspherical radius");
        if check.changed() {
            s.design.curve.radius = manual.then_some(s.remembered_radius);
        }
        if let Some(radius) = &mut s.design.curve.radius {
            let speed = radius.abs().max(1e-3) * 0.01;
            if ui
                .add(egui::DragValue::new(radius).range(1e-6..=1e12).speed(speed))
                .labelled_by(check.id)
                .changed()
            {
                s.remembered_radius = *radius;
            }
        } else {
            ui.label(format!("R = {auto_radius:.4} (automatic)"));
        }
    });
    ui.horizontal(|ui| {
        let label = ui.label("parameters");
        let params = &mut s.design.fit.params;
        let auto = format!("auto ({})", Parametrization::default_for(has_time).name());
        let current = params.map_or_else(|| auto.clone(), |p| p.to_string());
        egui::ComboBox::from_id_salt("params")
            .selected_text(current)
            .show_ui(ui, |ui| {
                ui.selectable_value(params, None, auto);
                for p in Parametrization::ALL {
                    ui.selectable_value(params, Some(p), p.name());
                }
            })
            .response
            .labelled_by(label.id);
    });
    knots(&mut s.design.curve.knots, &mut app.knots_draft, ui);
    let s = &mut app.settings;
    ui.horizontal(|ui| {
        let approximating = s.ctrl_for(count) < count;
        ui.add_enabled(
            approximating,
            egui::Checkbox::new(&mut s.design.fit.free_ends, "Free ends"),
        )
        .on_hover_text("approximations: let the ends move off the first and last pose");
        let mut align = !s.design.curve.no_align;
        if ui.checkbox(&mut align, "Hemisphere alignment").changed() {
            s.design.curve.no_align = !align;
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
                        s.design.curve.method = Some(method);
                    }
                }
            })
            .response
            .labelled_by(label.id);
    });
    weights(app, ui);
    super::knots::show(app, ui);
}

/// The knots: a preset, or a vector typed into `draft` (kept while it does not parse,
/// so typing is not interrupted; the design keeps the last vector that did).
fn knots(knots: &mut Option<KnotPlacement>, draft: &mut Option<String>, ui: &mut Ui) {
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
                        *knots = k;
                        *draft = None;
                    }
                }
                if ui.selectable_label(given, "given vector").clicked() && !given {
                    *knots = Some(KnotPlacement::Given(vec![0., 0., 0., 0., 1., 1., 1., 1.]));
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
                if let Ok(k @ KnotPlacement::Given(_)) = text.parse() {
                    *knots = Some(k);
                }
                *draft = Some(text);
            }
        }
    });
    if let Some(text) = draft
        && let Err(e) = text.parse::<KnotPlacement>()
    {
        ui.colored_label(ERROR, e);
    }
}

fn weights(app: &mut ViewerApp, ui: &mut Ui) {
    let count = app.doc.poses.len();
    egui::CollapsingHeader::new("Weights (control-point motion)")
        .id_salt("weights")
        .show(ui, |ui| {
            let weights = &mut app.settings.design.control.weights;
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

fn residuals(app: &mut ViewerApp, ui: &mut Ui) {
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
        .filter_map(|r| r.residuals.as_ref().map(|res| (r.spec.kind, res)))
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
                ui.label(format!("{:.3e}", r.max_translation()));
                ui.label(format!("{:.3e}", r.rms_translation()));
                ui.label(format!("{:.3e}", r.max_rotation_deg()));
                ui.label(format!("{:.3e}", r.rms_rotation_deg()));
                ui.end_row();
            }
        });
    ui.horizontal(|ui| {
        ui.selectable_value(&mut app.plot_rotation, false, "translation");
        ui.selectable_value(&mut app.plot_rotation, true, "rotation");
    });
    let lines: Vec<_> = fits
        .iter()
        .map(|r| {
            let [translation, rotation] = &r.residual_series;
            let series = if app.plot_rotation {
                rotation
            } else {
                translation
            };
            (r.spec.kind, series.as_slice())
        })
        .collect();
    plot::show(ui, &lines, app.plot_rotation);
}

fn shown_motions(app: &ViewerApp) -> Vec<MotionKind> {
    MotionKind::ALL
        .into_iter()
        .filter(|k| app.settings.layers.motion(*k))
        .collect()
}

fn motion_combo(
    ui: &mut Ui,
    label: &str,
    id: &str,
    value: &mut MotionKind,
    choices: &[MotionKind],
) {
    let label = ui.label(label);
    egui::ComboBox::from_id_salt(id)
        .selected_text(value.label())
        .show_ui(ui, |ui| {
            for k in choices {
                ui.selectable_value(value, *k, k.label());
            }
        })
        .response
        .labelled_by(label.id);
}

fn playback(app: &mut ViewerApp, ui: &mut Ui) {
    let shown = shown_motions(app);
    ui.label(RichText::new("Playback").strong());
    if shown.is_empty() {
        ui.label(RichText::new("show a motion to play it").weak());
        return;
    }
    if !shown.contains(&app.settings.playback) {
        app.settings.playback = shown[0];
    }
    ui.horizontal(|ui| {
        let label = if app.playback.playing {
            "Pause"
        } else {
            "Play"
        };
        if ui.button(label).clicked() {
            app.playback.playing = !app.playback.playing;
        }
        motion_combo(
            ui,
            "along",
            "playback motion",
            &mut app.settings.playback,
            &shown,
        );
    });
    ui.add(Slider::new(&mut app.playback.u, 0.0..=1.0).text("u"));
    ui.add(
        Slider::new(&mut app.settings.play_seconds, 0.5..=60.0)
            .logarithmic(true)
            .text("seconds per pass"),
    );
}

fn editing(app: &mut ViewerApp, ui: &mut Ui) {
    ui.label(RichText::new("Edit poses").strong());
    let count = app.doc.poses.len();
    ui.horizontal(|ui| {
        let mut index = app.selected.unwrap_or(0);
        let mut selected = app.selected.is_some();
        let check = ui.checkbox(&mut selected, "Selected pose");
        if check.changed() {
            app.selected = selected.then_some(index.min(count.saturating_sub(1)));
            app.selected_control = None;
        }
        if selected
            && ui
                .add(egui::DragValue::new(&mut index).range(0..=count.saturating_sub(1)))
                .labelled_by(check.id)
                .changed()
        {
            app.selected = Some(index);
        }
    });
    if let Some(index) = app.selected.filter(|&i| i < count) {
        if let Some(line) = app.doc.trajectory.line_of(index) {
            ui.label(
                RichText::new(format!("line {line} of the file"))
                    .small()
                    .weak(),
            );
        }
        let pose = app.doc.poses[index];
        if let Some(d) = translation_fields(ui, &pose, app.doc.body_size) {
            app.translate_pose(index, d);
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
                    app.set_euler(index, e);
                }
            });
        }
        ui.label(
            RichText::new("or drag the gizmo's arrows (move) and rings (turn) in the view")
                .small()
                .weak(),
        );
    }
    super::knots::edit_control(app, ui);
    ui.horizontal(|ui| {
        if ui
            .add_enabled(app.doc.edited, egui::Button::new("Revert edits"))
            .clicked()
        {
            app.doc.revert();
        }
        if ui.button("Save poses…").clicked() {
            app.open_dialog(Purpose::SavePoses);
        }
        if app.doc.edited {
            ui.label(RichText::new("edited").italics());
        }
    });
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

fn export(app: &mut ViewerApp, ui: &mut Ui) {
    ui.label(RichText::new("Export").strong());
    let shown = shown_motions(app);
    if shown.is_empty() {
        ui.label(RichText::new("show a motion to export it").weak());
        return;
    }
    if !shown.contains(&app.export.kind) {
        app.export.kind = shown[0];
    }
    ui.horizontal(|ui| {
        motion_combo(ui, "motion", "export motion", &mut app.export.kind, &shown);
        let label = ui.label("as");
        egui::ComboBox::from_id_salt("export format")
            .selected_text(app.export.format.name())
            .show_ui(ui, |ui| {
                for f in OutputFormat::ALL {
                    ui.selectable_value(&mut app.export.format, f, f.name());
                }
            })
            .response
            .labelled_by(label.id);
        let ready = if app.export.is_scene() {
            shown.iter().any(|k| app.motion(*k).is_some())
        } else {
            app.motion(app.export.kind).is_some()
        };
        if ui
            .add_enabled(ready, egui::Button::new("Export…"))
            .clicked()
        {
            app.open_dialog(Purpose::Export);
        }
    });
    if matches!(app.export.format, OutputFormat::Glb | OutputFormat::Gltf) {
        ui.checkbox(
            &mut app.export.scene,
            "Every shown motion in one file, with the data poses",
        )
        .on_hover_text(
            "each motion its own node and animation, named and coloured as here; \
             the data poses as static markers",
        );
    }
}

fn view(app: &mut ViewerApp, ui: &mut Ui) {
    egui::CollapsingHeader::new("View")
        .id_salt("view")
        .show(ui, |ui| {
            ui.add(
                Slider::new(&mut app.settings.body_scale, 0.05..=10.0)
                    .logarithmic(true)
                    .text("body size"),
            );
            ui.horizontal(|ui| {
                ui.label("up axis");
                for up in UpAxis::ALL {
                    if ui
                        .selectable_label(app.settings.up == up, up.label())
                        .clicked()
                    {
                        app.settings.up = up;
                        app.frame_request = true;
                    }
                }
            });
            if ui.button("Reset camera").clicked() {
                app.camera = crate::render::OrbitCamera {
                    up: app.settings.up,
                    ..Default::default()
                };
                app.frame_request = true;
            }
            ui.add(
                Slider::new(&mut app.settings.max_bodies, 100..=1_000_000)
                    .logarithmic(true)
                    .text("most bodies per layer"),
            )
            .on_hover_text(
                "beyond this many poses or samples, every k-th is drawn; paths stay whole",
            );
            let scene = app.scene();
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
