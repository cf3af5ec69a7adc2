//! The panel's view options: body size, up axis, camera, how much is drawn.

use egui::{RichText, Slider, Ui};
use motion_io::UpAxis;

use crate::app::{Action, Actions, CameraMove, ViewerApp};
use crate::render::UpAxisView;

/// Shows the view options; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    egui::CollapsingHeader::new("View")
        .id_salt("view")
        .show(ui, |ui| {
            let mut scale = app.settings().body_scale;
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
                        .selectable_label(app.settings().up == up, up.label())
                        .clicked()
                    {
                        actions.push(Action::SetUp(up));
                    }
                }
            });
            if ui.button("Reset camera").clicked() {
                actions.push(Action::Camera(CameraMove::Reset));
            }
            let mut most = app.settings().max_bodies;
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
                    "{} triads, {} bodies, {}{} segments",
                    scene.triads.len(),
                    scene.bodies.len(),
                    match scene.markers.len() {
                        0 => String::new(),
                        n => format!("{n} overlay markers, "),
                    },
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
