//! The window in egui_kittest: a harness of the whole app, and a user's input (clicks,
//! drags, the panel's scrolling, typing into fields), shared by the interface tests.

use std::time::Duration;

use egui::accesskit::Role;
use egui::{Event, Modifiers, PointerButton, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use motion_viewer::app::Action;
use motion_viewer::{Args, ViewerApp};

use super::*;

/// The window's size in the tests.
pub const SIZE: Vec2 = Vec2::new(1280.0, 800.0);

/// The window of `args`, settled.
pub fn harness_with(args: Args) -> Harness<'static, ViewerApp> {
    let mut h = Harness::builder()
        .with_size(SIZE)
        .with_max_steps(50)
        .wgpu()
        .build_eframe(move |cc| ViewerApp::new(cc, &args));
    settle(&mut h);
    h
}

/// The window with the bundled poses, settled.
pub fn harness() -> Harness<'static, ViewerApp> {
    harness_with(Args::default())
}

/// Steps until loads and fits are done and the UI stops asking for frames.
pub fn settle(h: &mut Harness<'static, ViewerApp>) {
    for _ in 0..20 {
        assert!(
            h.state_mut().wait_idle(Duration::from_secs(60)),
            "background work did not finish"
        );
        h.run_ok();
        if h.state().is_idle() {
            break;
        }
    }
    h.run_ok();
}

/// The 3D view's pixels, as last laid out.
pub fn view_region(h: &Harness<'static, ViewerApp>) -> [u32; 4] {
    let r = h.state().view_rect().expect("the view was laid out");
    [
        r.min.x.ceil() as u32,
        r.min.y.ceil() as u32,
        r.max.x.floor() as u32,
        r.max.y.floor() as u32,
    ]
}

/// A click of the primary button at `pos`.
pub fn click_at(h: &mut Harness<'static, ViewerApp>, pos: Pos2) {
    h.event(Event::PointerMoved(pos));
    h.step();
    for pressed in [true, false] {
        h.event(Event::PointerButton {
            pos,
            button: PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
        h.step();
    }
}

/// A drag with the primary button from `from` to `to`, in eight moves.
pub fn drag(h: &mut Harness<'static, ViewerApp>, from: Pos2, to: Pos2) {
    h.event(Event::PointerMoved(from));
    h.step();
    h.event(Event::PointerButton {
        pos: from,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    h.step();
    for i in 1..=8 {
        h.event(Event::PointerMoved(from + (to - from) * (i as f32 / 8.0)));
        h.step();
    }
    h.event(Event::PointerButton {
        pos: to,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.step();
}

/// Drags the number field whose text starts with `start` by `dx` points to the right.
pub fn drag_field(h: &mut Harness<'static, ViewerApp>, start: &str, dx: f32) {
    let r = h
        .get_all_by_role(Role::SpinButton)
        .find(|n| n.value().is_some_and(|v| v.starts_with(start)))
        .unwrap_or_else(|| panic!("no field showing {start}…"))
        .rect();
    drag(h, r.center(), r.center() + Vec2::new(dx, 0.0));
    settle(h);
}

/// Focuses the number field whose text starts with `start`, clears it and types
/// `text` one key at a time, then Enter.
pub fn type_into_field(h: &mut Harness<'static, ViewerApp>, start: &str, text: &str) {
    h.get_all_by_role(Role::SpinButton)
        .find(|n| n.value().is_some_and(|v| v.starts_with(start)))
        .unwrap_or_else(|| panic!("no field showing {start}…"))
        .focus();
    h.run_steps(2);
    for _ in 0..8 {
        h.key_press(egui::Key::Backspace);
        h.step();
    }
    // typed into the focused field (the panel has more text fields than this one)
    for c in text.chars() {
        h.event(egui::Event::Text(c.to_string()));
        h.step();
    }
    h.key_press(egui::Key::Enter);
    h.step();
    settle(h);
}

/// Drags slider `label` to `fraction` of its rail.
pub fn move_slider(h: &mut Harness<'static, ViewerApp>, label: &str, fraction: f32) {
    reveal(h, Role::Slider, label);
    let rect = h.get_by_role_and_label(Role::Slider, label).rect();
    let y = rect.center().y;
    // the handle sits somewhere on the rail: press on it at its value, then drag
    let from = Pos2::new(rect.left() + 2.0, y);
    let to = Pos2::new(rect.left() + rect.width() * fraction, y);
    drag(h, from, to);
    settle(h);
}

/// Drags an arrow of the selected pose's gizmo outwards along its screen direction (one
/// with room to drag); returns its world axis.
pub fn drag_gizmo_arrow(h: &mut Harness<'static, ViewerApp>) -> usize {
    let rect = h.state().view_rect().expect("the view was laid out");
    let app = h.state_mut();
    let scene = app.scene();
    let g = motion_viewer::ui::view::gizmo(app, rect, scene.radius(), scene.body_size)
        .expect("a gizmo on the selected pose");
    let axis = (0..3)
        .find(|&i| {
            g.tips[i].is_some_and(|tip| {
                let far = tip + (tip - g.centre).normalized() * 60.0;
                (tip - g.centre).length() > 20.0 && rect.shrink(5.0).contains(far)
            })
        })
        .expect("an arrow with room to drag");
    let tip = g.tips[axis].unwrap();
    let dir = (tip - g.centre).normalized();
    drag(h, tip - dir * 3.0, tip + dir * 60.0);
    settle(h);
    axis
}

/// Scrolls the panel with the mouse wheel until the node is in the window.
pub fn reveal(h: &mut Harness<'static, ViewerApp>, role: Role, label: &str) {
    if !scroll_to(h, |h| h.get_by_role_and_label(role, label).rect()) {
        panic!("cannot scroll to {label}");
    }
}

/// Scrolls the panel until the rect `find` gives lies in the window; false if it never does.
pub fn scroll_to(
    h: &mut Harness<'static, ViewerApp>,
    find: impl Fn(&Harness<'static, ViewerApp>) -> egui::Rect,
) -> bool {
    for _ in 0..30 {
        let rect = find(h);
        if rect.top() >= 0.0 && rect.bottom() <= SIZE.y {
            return true;
        }
        let over_panel = Pos2::new(120.0, SIZE.y / 2.0);
        h.event(Event::PointerMoved(over_panel));
        h.event(Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: Vec2::new(
                0.0,
                if rect.bottom() > SIZE.y {
                    -150.0
                } else {
                    150.0
                },
            ),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: Modifiers::NONE,
        });
        h.step();
        h.run_ok();
    }
    false
}

/// Scrolls the panel to the node with `role` and `label`, then clicks it.
pub fn click(h: &mut Harness<'static, ViewerApp>, role: Role, label: &str) {
    reveal(h, role, label);
    h.get_by_role_and_label(role, label).click();
    h.step();
    settle(h);
}

/// Clicks into the path field, replaces its text and presses Load.
pub fn load_via_path_field(h: &mut Harness<'static, ViewerApp>, path: &str) {
    h.state_mut().apply(Action::SetPathText(String::new()));
    h.step();
    // the input file's field is the panel's first (the overlay's is further down)
    h.get_all_by_role(Role::TextInput).next().unwrap().click();
    h.step();
    h.get_all_by_role(Role::TextInput)
        .next()
        .unwrap()
        .type_text(path);
    h.step();
    click(h, Role::Button, "Load");
}

/// The dual-quaternion magenta pixels in the view.
pub fn magenta_in_view(h: &mut Harness<'static, ViewerApp>) -> usize {
    let image = h.render().expect("a frame");
    count(&image, is_magenta, view_region(h))
}
