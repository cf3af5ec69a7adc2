//! Widgets the panel's sections share: fields, combo boxes and table cells.

use egui::{Color32, Ui};

use crate::app::ViewerApp;
use crate::input::load::BagTopics;
use crate::layers::MotionKind;

/// Colour of error messages.
pub(crate) const ERROR: Color32 = Color32::from_rgb(255, 110, 100);

pub(crate) fn swatch(ui: &mut Ui, colour: Color32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    ui.painter().rect_filled(rect, 3.0, colour);
}

/// What the user did with a path field.
pub(crate) struct PathField {
    /// The text, when it was edited this frame.
    pub typed: Option<String>,
    /// The path to read, when the button was clicked or Enter pressed on a non-blank text.
    pub load: Option<std::path::PathBuf>,
}

/// A one-line path field holding `text`, with a `button` that loads what it says
/// (Enter in the field does too).
pub(crate) fn path_field(ui: &mut Ui, text: &str, hint: &str, button: &str) -> PathField {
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

/// The max and RMS cells of a residual table row, and the row's end.
pub(crate) fn residual_cells(ui: &mut Ui, r: &motion_core::design::ResidualSummary) {
    ui.label(format!("{:.3e}", r.max_translation));
    ui.label(format!("{:.3e}", r.rms_translation));
    ui.label(format!("{:.3e}", r.max_rotation_deg));
    ui.label(format!("{:.3e}", r.rms_rotation_deg));
    ui.end_row();
}

pub(crate) fn shown_motions(app: &ViewerApp) -> Vec<MotionKind> {
    MotionKind::ALL
        .into_iter()
        .filter(|k| app.settings().layers.motion(*k))
        .collect()
}

/// A combo box of `choices`; the one picked, when the user picks one.
pub(crate) fn motion_combo(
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
pub(crate) fn among(current: MotionKind, shown: &[MotionKind]) -> MotionKind {
    if shown.contains(&current) {
        current
    } else {
        shown.first().copied().unwrap_or(current)
    }
}

/// The x, y and z fields of `pose`'s translation (dragged in steps of a fiftieth of
/// `body_size`); the change, when one was made.
pub(crate) fn translation_fields(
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

/// The label of the topic chooser's combo box.
pub const TOPIC_COMBO: &str = "topic";

/// A combo box of `bag`'s topics of poses, the chosen one selected (none chosen: a
/// prompt to choose, as reading it needs); the topic picked this frame, if any. `id`
/// tells the input's chooser from the overlay's (whose loader lists its bag's topics
/// too).
pub(crate) fn topic_chooser(ui: &mut Ui, id: &str, bag: &BagTopics) -> Option<Option<String>> {
    ui.horizontal(|ui| {
        let label = ui.label(TOPIC_COMBO);
        let mut picked = None;
        let shown = bag.chosen.as_deref().unwrap_or("choose a topic of poses");
        egui::ComboBox::from_id_salt(id)
            .selected_text(shown)
            .width(250.0)
            .show_ui(ui, |ui| {
                for t in &bag.topics {
                    let text = format!("{} ({}, {} messages)", t.name, t.message_type, t.messages);
                    let chosen = bag.chosen.as_deref() == Some(t.name.as_str());
                    if ui.selectable_label(chosen, text).clicked() && !chosen {
                        picked = Some(Some(t.name.clone()));
                    }
                }
            })
            .response
            .labelled_by(label.id);
        picked
    })
    .inner
}
