//! The 3D view: the paint callback, camera controls, picking and the gizmo.

use egui::{Align2, Color32, PointerButton, Pos2, Rect, Sense, Vec2};

use super::gizmo::Gizmo;
use crate::app::{Action, Actions, CameraMove, GizmoDrag, ViewerApp, edit};
use crate::render::callback::SceneCallback;
use crate::render::scene::{highlight, pose_origin};
use motion_core::Pose;

/// Points within which a click selects a pose.
const PICK_RADIUS: f32 = 12.0;

/// The gizmo arrows' length relative to a data body.
const GIZMO_LENGTH: f32 = 2.6;

fn glam2(v: Vec2) -> glam::Vec2 {
    glam::Vec2::new(v.x, v.y)
}

/// The data pose nearest to `pointer` on screen, within 12 points.
pub fn pick(app: &ViewerApp, rect: Rect, pointer: Pos2, scene_radius: f32) -> Option<usize> {
    nearest(
        app,
        rect,
        pointer,
        scene_radius,
        app.doc().poses.iter().copied(),
    )
    .map(|(_, i)| i)
}

/// The pose nearest to `pointer` on screen, within 12 points, with its distance.
fn nearest(
    app: &ViewerApp,
    rect: Rect,
    pointer: Pos2,
    scene_radius: f32,
    poses: impl Iterator<Item = Pose>,
) -> Option<(f32, usize)> {
    let size = glam2(rect.size());
    let vp = app
        .camera()
        .view_proj(size.x / size.y.max(1.0), scene_radius);
    let mut best: Option<(f32, usize)> = None;
    for (i, pose) in poses.enumerate() {
        let clip = vp * pose_origin(&pose).extend(1.0);
        if clip.w <= 1e-6 {
            continue;
        }
        let ndc = clip.truncate() / clip.w;
        let p = rect.min + Vec2::new((ndc.x * 0.5 + 0.5) * size.x, (0.5 - ndc.y * 0.5) * size.y);
        let d = p.distance(pointer);
        if d < PICK_RADIUS && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, i));
        }
    }
    best
}

/// The pose a click selects: a data pose (when shown) or a control pose of the
/// refined control-point motion, whichever is nearer.
pub fn pick_any(app: &ViewerApp, rect: Rect, pointer: Pos2, scene_radius: f32) -> Option<Target> {
    let data = nearest(
        app,
        rect,
        pointer,
        scene_radius,
        app.doc().poses.iter().copied(),
    )
    .map(|(d, i)| (d, Target::Data(i)));
    let controls = app.refined_control_poses();
    let control = nearest(app, rect, pointer, scene_radius, controls.into_iter())
        .map(|(d, i)| (d, Target::Control(i)));
    match (data, control) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b.1 } else { a.1 }),
        (a, b) => a.or(b).map(|(_, t)| t),
    }
}

/// What is selected: a data pose, or a control pose of the refined control-point motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Data pose `i`.
    Data(usize),
    /// Control pose `i` of the refined control-point motion.
    Control(usize),
}

impl Target {
    /// The selection of `app`.
    pub fn of(app: &ViewerApp) -> Option<Self> {
        app.selected_control()
            .map(Target::Control)
            .or(app.selected().map(Target::Data))
    }

    /// The action that makes it the selection (`None`: nothing selected).
    pub fn select(target: Option<Self>) -> Action {
        match target {
            Some(Target::Control(i)) => Action::SelectControl(Some(i)),
            Some(Target::Data(i)) => Action::Select(Some(i)),
            None => Action::Select(None),
        }
    }

    /// Its pose now, if it is shown.
    pub fn pose(self, app: &ViewerApp) -> Option<Pose> {
        match self {
            Target::Data(i) => app
                .settings()
                .layers
                .data
                .then(|| app.doc().poses.get(i).copied())
                .flatten(),
            Target::Control(i) => app.control_pose(i),
        }
    }

    /// The action that moves it by `delta` (world).
    fn translate(self, pose: &Pose, delta: [f64; 3]) -> Option<Action> {
        match self {
            Target::Data(index) => {
                edit::translated(pose, delta).map(|pose| Action::MovePose { index, pose })
            }
            Target::Control(index) => Some(Action::MoveControl { index, delta }),
        }
    }

    /// The action that turns it by `angle` about world axis `axis`.
    fn rotate(self, pose: &Pose, axis: usize, angle: f64) -> Option<Action> {
        match self {
            Target::Data(index) => {
                edit::rotated(pose, axis, angle).map(|pose| Action::MovePose { index, pose })
            }
            Target::Control(index) => Some(Action::RotateControl { index, axis, angle }),
        }
    }
}

/// The gizmo of the selected pose, if one is selected and shown.
pub fn gizmo(app: &ViewerApp, rect: Rect, scene_radius: f32, body_size: f32) -> Option<Gizmo> {
    let pose = Target::of(app)?.pose(app)?;
    Gizmo::new(
        app.camera(),
        pose_origin(&pose),
        body_size * GIZMO_LENGTH,
        rect.min,
        rect.size(),
        scene_radius,
    )
}

/// Shows the view in the remaining space; camera moves, picks and gizmo drags are
/// pushed to `actions`.
pub fn show(app: &ViewerApp, ui: &mut egui::Ui, actions: &mut Actions) {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    actions.push(Action::ViewLaidOut(rect));
    let scene = app.current_scene().clone();
    let radius = scene.radius();

    // Camera and gizmo input.
    let gizmo_now = gizmo(app, rect, radius, scene.body_size);
    // the drag as this frame sees it (the action takes effect after it)
    let mut drag = app.gizmo();
    if response.drag_started_by(PointerButton::Primary) {
        let origin = ui.input(|i| i.pointer.press_origin());
        drag = origin.zip(gizmo_now.as_ref()).and_then(|(p, g)| g.hit(p));
        actions.push(Action::SetGizmo(drag));
    }
    let delta = response.drag_delta();
    if response.dragged_by(PointerButton::Primary) {
        let target = Target::of(app).and_then(|t| Some((t, t.pose(app)?)));
        let action = match (drag, &gizmo_now, target) {
            (Some(GizmoDrag::Translate(axis)), Some(g), Some((target, pose))) => {
                let mut d = [0.0; 3];
                d[axis] = f64::from(g.translation(axis, delta));
                target.translate(&pose, d)
            }
            (Some(GizmoDrag::Rotate(axis)), Some(g), Some((target, pose))) => {
                response.interact_pointer_pos().and_then(|to| {
                    let angle = g.rotation(axis, to - delta, to);
                    target.rotate(&pose, axis, f64::from(angle))
                })
            }
            _ => Some(Action::Camera(CameraMove::Orbit(glam2(delta)))),
        };
        actions.push_some(action);
    } else if response.dragged_by(PointerButton::Secondary)
        || response.dragged_by(PointerButton::Middle)
    {
        actions.push(Action::Camera(CameraMove::Pan {
            delta: glam2(delta),
            height: rect.height(),
        }));
    }
    if response.drag_stopped() {
        drag = None;
        actions.push(Action::SetGizmo(None));
    }
    if response.hovered() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        if scroll != 0.0 {
            actions.push(Action::Camera(CameraMove::Zoom(scroll)));
        }
        if zoom != 1.0 {
            actions.push(Action::Camera(CameraMove::Zoom(zoom.ln() * 500.0)));
        }
    }
    if response.double_clicked() {
        actions.push(Action::Camera(CameraMove::FrameAll));
    } else if response.clicked_by(PointerButton::Primary)
        && let Some(p) = response.interact_pointer_pos()
    {
        actions.push(Target::select(pick_any(app, rect, p, radius)));
    }

    let playback = app.playback_frame().map(|f| highlight(f, scene.body_size));
    if app.has_gpu() {
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            SceneCallback {
                rect,
                camera: *app.camera(),
                scene: scene.clone(),
                highlight: playback,
                moving: app.camera_moving(),
            },
        ));
    } else {
        ui.painter().rect_filled(rect, 0.0, Color32::from_gray(24));
        ui.painter().text(
            rect.center(),
            Align2::CENTER_CENTER,
            "the 3D view needs the wgpu renderer",
            egui::FontId::proportional(16.0),
            Color32::LIGHT_GRAY,
        );
    }

    // Overlays: the gizmo, labels, and the frame-all button.
    let painter = ui.painter_at(rect);
    if let Some(g) = gizmo(app, rect, radius, scene.body_size) {
        g.paint(&painter, drag);
    }
    if let Some(target) = Target::of(app)
        && let Some(pose) = target.pose(app)
    {
        let size = glam2(rect.size());
        if let Some(p) = app.camera().project(pose_origin(&pose), size, radius) {
            let name = match target {
                Target::Data(i) => format!("pose {i}"),
                Target::Control(i) => format!("control pose {i}"),
            };
            painter.text(
                rect.min + Vec2::new(p.x + 10.0, p.y - 18.0),
                Align2::LEFT_BOTTOM,
                name,
                egui::FontId::proportional(13.0),
                Color32::from_rgb(255, 160, 60),
            );
        }
    }
    let hint = "left drag: orbit · right/middle drag: pan · scroll: zoom · double-click: frame all · click a pose: select";
    painter.text(
        rect.left_bottom() + Vec2::new(8.0, -6.0),
        Align2::LEFT_BOTTOM,
        hint,
        egui::FontId::proportional(11.0),
        Color32::from_gray(150),
    );
    if playback.is_some() {
        painter.text(
            rect.left_top() + Vec2::new(8.0, 8.0),
            Align2::LEFT_TOP,
            match app.playback_time() {
                Some(axis) => format!(
                    "{:.3} s (u = {:.3}) along the {} motion, {}x",
                    axis.seconds_at(app.playback().u),
                    app.playback().u,
                    app.settings().playback.label(),
                    app.playback().speed
                ),
                None => format!(
                    "u = {:.3} along the {} motion",
                    app.playback().u,
                    app.settings().playback.label()
                ),
            },
            egui::FontId::proportional(13.0),
            Color32::WHITE,
        );
    }
    let button = Rect::from_min_size(
        rect.right_top() + Vec2::new(-92.0, 8.0),
        Vec2::new(84.0, 22.0),
    );
    if ui.put(button, egui::Button::new("Frame all")).clicked() {
        actions.push(Action::Camera(CameraMove::FrameAll));
    }
}

/// Darkens the window and says what happens while a file is dragged over it.
pub fn drop_overlay(ctx: &egui::Context) {
    let hovering = ctx.input(|i| !i.raw.hovered_files.is_empty());
    if !hovering {
        return;
    }
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::unique("drop overlay"),
    ));
    let screen = ctx.content_rect();
    painter.rect_filled(screen, 0.0, Color32::from_black_alpha(170));
    painter.text(
        screen.center(),
        Align2::CENTER_CENTER,
        "drop a pose file to open it",
        egui::FontId::proportional(22.0),
        Color32::WHITE,
    );
}
