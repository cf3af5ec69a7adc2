//! The panel's smoothing control (docs/math.md §11): off, a weight `lambda` on a log
//! scale, or `lambda` chosen by generalized cross-validation, with the value chosen.

use egui::{RichText, Slider, Ui};
use motion_core::bspline::{AUTO_LOG10_RANGE, Smoothing};

use crate::app::ViewerApp;
use crate::layers::MotionKind;

/// The weight a fresh `lambda` slider starts at, when no automatic choice is known.
const START_LAMBDA: f64 = 1e-4;

/// Whether `smoothing` changes the fits: a weight above 0 or the automatic one (a
/// weight of 0 is the plain fit).
pub fn is_on(smoothing: Option<Smoothing>) -> bool {
    match smoothing {
        None => false,
        Some(Smoothing::Fixed(lambda)) => lambda > 0.0,
        Some(Smoothing::Auto) => true,
    }
}

/// The three settings of the control, as the combo box names them.
fn name(smoothing: Option<Smoothing>) -> &'static str {
    match smoothing {
        None => "off",
        Some(Smoothing::Fixed(_)) => "lambda",
        Some(Smoothing::Auto) => "auto (GCV)",
    }
}

/// Shows the control, editing `smooth` (a copy of the design's); `degree` is the
/// degree in effect (smoothing needs 2 or more).
pub fn show(app: &ViewerApp, ui: &mut Ui, degree: usize, smooth: &mut Option<Smoothing>) {
    // the automatic choice of a shown fit, to start the slider from
    let chosen = [MotionKind::DualQuat, MotionKind::Polar]
        .into_iter()
        .find_map(|k| app.motion(k)?.design.smoothing.map(|s| s.lambda))
        .filter(|l| *l > 0.0);
    ui.horizontal(|ui| {
        let label = ui.label("smoothing");
        ui.add_enabled_ui(degree >= 2, |ui| {
            egui::ComboBox::from_id_salt("smoothing")
                .selected_text(name(*smooth))
                .show_ui(ui, |ui| {
                    let fixed = match *smooth {
                        Some(Smoothing::Fixed(l)) => Smoothing::Fixed(l),
                        _ => Smoothing::Fixed(chosen.unwrap_or(START_LAMBDA)),
                    };
                    for choice in [None, Some(fixed), Some(Smoothing::Auto)] {
                        if ui
                            .selectable_label(name(*smooth) == name(choice), name(choice))
                            .clicked()
                        {
                            *smooth = choice;
                        }
                    }
                })
                .response
                .labelled_by(label.id)
                .on_hover_text(
                    "penalised least squares: the fits trade closeness to the poses for \
                     a small integral of |C''|^2; auto chooses lambda by generalized \
                     cross-validation",
                )
        })
        .response
        .on_disabled_hover_text("smoothing needs degree 2 or more");
    });
    if let Some(Smoothing::Fixed(lambda)) = smooth {
        let (lo, hi) = AUTO_LOG10_RANGE;
        let mut value = lambda.max(10f64.powf(lo));
        if ui
            .add(
                Slider::new(&mut value, 10f64.powf(lo)..=10f64.powf(hi))
                    .logarithmic(true)
                    .custom_formatter(|v, _| format!("{v:.3e}"))
                    .text("lambda (smoothing)"),
            )
            .changed()
        {
            *lambda = value;
        }
    }
    if smooth.is_some() {
        for kind in [MotionKind::DualQuat, MotionKind::Polar] {
            let Some(score) = app.motion(kind).and_then(|r| r.design.smoothing) else {
                continue;
            };
            let gcv = score
                .gcv
                .map_or_else(|| "undefined".to_owned(), |g| format!("{g:.3e}"));
            ui.label(
                RichText::new(format!(
                    "{}: lambda = {:.3e}, GCV = {gcv}",
                    kind.name(),
                    score.lambda
                ))
                .small(),
            );
        }
    }
}
