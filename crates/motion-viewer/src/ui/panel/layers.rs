//! The panel's layers: what is shown, and each motion's state.

use egui::{RichText, Ui};

use crate::app::{Action, Actions, ViewerApp};
use crate::layers::{Layer, MotionKind};
use crate::ui::plot::colour32;
use crate::ui::widgets::{ERROR, swatch};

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

/// Shows the layers; what the user changes is pushed to `actions`.
pub(super) fn show(app: &ViewerApp, ui: &mut Ui, actions: &mut Actions) {
    let count = app.doc().poses.len();
    let ctrl = app.settings().ctrl_for(count);
    let mode = if crate::ui::smoothing::is_on(app.settings().design.fit.smooth) {
        "smoothing"
    } else if ctrl >= count {
        "interpolation"
    } else {
        "approximation"
    };
    for layer in Layer::ALL {
        ui.horizontal(|ui| {
            swatch(ui, colour32(layer.colour()));
            let mut on = app.settings().layers.get(layer);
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
