//! Keyboard shortcuts of the editor: Ctrl+Z undoes, Ctrl+Shift+Z and Ctrl+Y redo
//! (Cmd on macOS), Delete deletes the selected pose and Insert inserts one after it.
//! While a text field has the focus the keys are its own (its undo, its delete).

use egui::{Key, Modifiers};

use crate::app::{Action, Actions};

/// Pushes the actions of the shortcuts pressed this frame.
pub fn shortcuts(ctx: &egui::Context, actions: &mut Actions) {
    if ctx.text_edit_focused() {
        return;
    }
    ctx.input_mut(|i| {
        // the most specific first: Ctrl+Z also matches Ctrl+Shift+Z
        let redo = i.consume_key(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)
            || i.consume_key(Modifiers::COMMAND, Key::Y);
        if redo {
            actions.push(Action::Redo);
        } else if i.consume_key(Modifiers::COMMAND, Key::Z) {
            actions.push(Action::Undo);
        }
        if i.consume_key(Modifiers::NONE, Key::Delete) {
            actions.push(Action::DeletePose);
        }
        if i.consume_key(Modifiers::NONE, Key::Insert) {
            actions.push(Action::InsertPose);
        }
    });
}
