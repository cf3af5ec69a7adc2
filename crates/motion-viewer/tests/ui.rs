//! Interface tests: the whole app in egui_kittest with the wgpu renderer (lavapipe in
//! CI, no display needed). Clicks and drags go through egui's input like a user's.

mod common;

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use common::window::*;
use common::*;
use egui::accesskit::Role;
use egui::{Modifiers, Vec2};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::{Harness, SnapshotOptions};
use motion_core::design::KnotPlacement;
use motion_viewer::app::state::Source;
use motion_viewer::app::{Action, ExportChoice, edit};
use motion_viewer::layers::{Layer, MotionKind};
use motion_viewer::ui::panel::layer_label;
use motion_viewer::{Args, ViewerApp, ViewerError};

#[test]
fn the_panel_shows_the_papers_controls_and_the_default_poses() {
    let h = harness();
    h.get_by_label("Rational B-spline Motion");
    for layer in Layer::ALL {
        h.get_by_role_and_label(Role::CheckBox, layer_label(layer));
    }
    for slider in [
        "degree",
        "control points (interpolation)",
        "resolution",
        "u",
    ] {
        h.get_by_role_and_label(Role::Slider, slider);
    }
    h.get_by_label("Manual hyperspherical radius");
    h.get_by_label("Hemisphere alignment");
    let app = h.state();
    assert_eq!(app.doc().source, Source::Bundled);
    assert_eq!(app.doc().poses.len(), 4);
    assert!(app.motion(MotionKind::DualQuat).is_some());
    assert!(app.motion(MotionKind::Polar).is_some());
}

#[test]
fn each_checkbox_turns_its_layer_on_and_off_in_state_and_drawing() {
    let mut h = harness();
    for layer in Layer::ALL {
        let before = h.state().settings().layers.get(layer);
        let scene_before = h.state_mut().scene();
        h.get_by_role_and_label(Role::CheckBox, layer_label(layer))
            .click();
        settle(&mut h);
        let app = h.state_mut();
        assert_eq!(app.settings().layers.get(layer), !before, "{layer}");
        let scene = app.scene();
        match layer {
            Layer::Data => {
                assert_eq!(scene_before.triads.len(), 4);
                assert_eq!(scene.triads.len(), 0, "data off: no triads");
            }
            Layer::Polygon => assert!(scene.segments.len() > scene_before.segments.len()),
            Layer::BSpline => {
                assert!(app.motion(MotionKind::BSpline).is_some());
                assert_eq!(scene.bodies.len(), scene_before.bodies.len() + 101);
            }
            Layer::DualQuat | Layer::Polar => {
                assert_eq!(
                    scene.bodies.len() + 101,
                    scene_before.bodies.len(),
                    "{layer}"
                );
            }
        }
    }
}

#[test]
fn magenta_is_drawn_only_while_the_dq_checkbox_is_on() {
    let mut h = harness();
    assert!(magenta_in_view(&mut h) > 500, "dq is on by default");
    h.get_by_role_and_label(Role::CheckBox, "Dual quaternion")
        .click();
    settle(&mut h);
    assert_eq!(magenta_in_view(&mut h), 0);
    let image = h.render().unwrap();
    assert!(
        count(&image, is_polar_blue, view_region(&h)) > 500,
        "polar still drawn"
    );
    h.get_by_role_and_label(Role::CheckBox, "Polar decomposition")
        .click();
    settle(&mut h);
    let image = h.render().unwrap();
    assert_eq!(count(&image, is_polar_blue, view_region(&h)), 0);
    assert!(
        count(&image, is_yellow, view_region(&h)) > 100,
        "data still drawn"
    );
}

#[test]
fn the_degree_slider_changes_the_motions_and_the_picture() {
    let mut h = harness();
    let before = h.render().unwrap();
    assert_eq!(h.state().settings().degree_for(4), 3);
    move_slider(&mut h, "degree", 0.0);
    let app = h.state();
    assert_eq!(app.settings().design.curve.degree, Some(1));
    let dq = app.motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.design.motion.degree(), 1);
    let after = h.render().unwrap();
    assert!(differing(&before, &after, view_region(&h), 30) > 1000);
}

#[test]
fn the_control_point_slider_turns_interpolation_into_approximation() {
    let mut h = harness();
    // four poses of degree 3 only interpolate: lower the degree first
    move_slider(&mut h, "degree", 0.0);
    move_slider(&mut h, "control points (interpolation)", 0.0);
    let app = h.state();
    let ctrl = app
        .settings()
        .design
        .fit
        .ctrl
        .expect("fewer control points than poses");
    assert!(ctrl < 4);
    let dq = app.motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.design.motion.curve().control_points().len(), ctrl);
    let residuals = dq.residuals.as_ref().unwrap();
    assert!(
        residuals.max_translation() > 1e-3,
        "an approximation misses some pose"
    );
    // the label says which job it is
    h.get_by_role_and_label(Role::Slider, "control points (approximation)");
    h.get_all_by_label("approximation").next().unwrap();
}

#[test]
fn the_resolution_slider_sets_the_number_of_bodies_and_typing_goes_past_200() {
    let mut h = harness();
    move_slider(&mut h, "resolution", 0.0);
    assert_eq!(h.state().settings().resolution, Some(1));
    let bodies = h.state_mut().scene().bodies.len();
    assert_eq!(bodies, 4 + 2 * 2, "two frames per motion at resolution 1");
    // the number field takes values beyond the slider's 200
    type_into_field(&mut h, "1", "500");
    assert_eq!(h.state().settings().resolution, Some(500));
    let dq = h.state().motion(MotionKind::DualQuat).unwrap().frames.len();
    assert_eq!(dq, 501);
}

#[test]
fn the_u_slider_moves_the_playback_body_and_play_advances_it() {
    let mut h = harness();
    let start = h.state().playback_frame().unwrap().w_axis;
    move_slider(&mut h, "u", 0.5);
    let u = h.state().playback().u;
    assert!((0.3..=0.7).contains(&u), "{u}");
    let middle = h.state().playback_frame().unwrap().w_axis;
    assert!((middle - start).length() > 1.0);
    click(&mut h, Role::Button, "Play");
    h.run_steps(3);
    assert!(h.state().playback().playing);
    h.run_steps(5);
    assert_ne!(h.state().playback().u, u, "playing moves u");
    click(&mut h, Role::Button, "Pause");
    h.run_steps(2);
    assert!(!h.state().playback().playing);
}

#[test]
fn the_manual_radius_replaces_the_automatic_one() {
    let mut h = harness();
    let auto = h
        .state()
        .motion(MotionKind::Polar)
        .unwrap()
        .design
        .motion
        .radius();
    let expected = motion_core::space::auto_radius(&h.state().doc().poses);
    assert_eq!(auto, expected, "R = 24 L / pi");
    h.get_by_label_contains(&format!("R = {expected:.4} (automatic)"));
    click(&mut h, Role::CheckBox, "Manual hyperspherical radius");
    assert!(h.state().settings().design.curve.radius.is_some());
    let manual = h
        .state()
        .motion(MotionKind::Polar)
        .unwrap()
        .design
        .motion
        .radius();
    assert_eq!(Some(manual), h.state().settings().design.curve.radius);
    // ticking starts from the automatic radius shown, 24 L / pi for L = 10 of the
    // bundled poses' largest translation component
    assert_eq!(manual, auto);
    assert!(
        (manual - 240.0 / std::f64::consts::PI).abs() < 1e-9,
        "{manual}"
    );
    // then the field changes it
    drag_field(&mut h, "76.", 40.0);
    let dragged = h.state().settings().design.curve.radius.unwrap();
    assert!(dragged > manual, "{dragged}");
    let polar = h.state().motion(MotionKind::Polar).unwrap();
    assert_eq!(polar.design.motion.radius(), dragged);
}

#[test]
fn a_bad_file_shows_its_line_and_column_and_keeps_the_data() {
    let dir = temp_dir();
    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "0 0 0 1\n0 0 oops 1\n").unwrap();
    let mut h = harness();
    let before = h.render().unwrap();
    load_via_path_field(&mut h, bad.to_str().unwrap());
    let message = h
        .state()
        .load_error()
        .as_ref()
        .expect("an error")
        .to_string();
    assert!(message.contains("line 2, column 5"), "{message}");
    h.get_by_label_contains("line 2, column 5: expected a number, found `oops`");
    let app = h.state();
    assert_eq!(
        app.doc().source,
        Source::Bundled,
        "the last good data stays"
    );
    assert_eq!(app.doc().poses.len(), 4);
    let after = h.render().unwrap();
    assert!(count(&after, is_yellow, view_region(&h)) > 100);
    assert!(count(&after, is_magenta, view_region(&h)) > 500);
    assert!(
        differing(&before, &after, view_region(&h), 8) < 50,
        "the view is unchanged"
    );

    // a missing file too
    load_via_path_field(&mut h, &format!("{}-missing", bad.display()));
    let message = h.state().load_error().as_ref().unwrap().to_string();
    assert!(message.contains("bad.txt-missing"), "{message}");
    assert_eq!(h.state().doc().poses.len(), 4);
}

#[test]
fn a_good_file_loads_and_reloads_when_it_changes_on_disk() {
    let dir = temp_dir();
    let path = dir.path().join("helix.tum");
    std::fs::write(&path, helix_tum(12)).unwrap();
    let mut h = harness_with(Args {
        file: Some(path.clone()),
        ..Default::default()
    });
    let app = h.state();
    assert_eq!(app.doc().source, Source::File(path.clone()));
    assert_eq!(app.doc().poses.len(), 12);
    let dq = app.motion(MotionKind::DualQuat).unwrap();
    assert_eq!(
        dq.spec.fit_options().unwrap().params,
        motion_core::design::Parametrization::Time,
        "timestamps: time parameters by default"
    );
    std::fs::write(&path, helix_tum(20)).unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    while h.state().doc().poses.len() != 20 {
        assert!(std::time::Instant::now() < deadline, "no reload");
        std::thread::sleep(Duration::from_millis(50));
        h.step();
        settle(&mut h);
    }
    // a broken save keeps the 20 poses and says what is wrong
    std::fs::write(&path, "0 1 2 3 0 0 0 1\n0.1 1 2\n").unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    while h.state().load_error().is_none() {
        assert!(std::time::Instant::now() < deadline, "no reload");
        std::thread::sleep(Duration::from_millis(50));
        h.step();
        settle(&mut h);
    }
    assert!(
        h.state()
            .load_error()
            .unwrap()
            .to_string()
            .contains("line 2")
    );
    assert_eq!(h.state().doc().poses.len(), 20);
}

#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn a_file_dropped_on_the_window_opens() {
    let dir = temp_dir();
    let path = dir.path().join("dropped.tum");
    std::fs::write(&path, helix_tum(7)).unwrap();
    let mut h = harness();
    h.input_mut()
        .dropped_files
        .push(Arc::new(Dropped(path.clone())));
    h.step();
    settle(&mut h);
    assert_eq!(h.state().doc().source, Source::File(path));
    assert_eq!(h.state().doc().poses.len(), 7);
}

#[test]
fn clicking_a_pose_selects_it_and_the_gizmo_moves_it_and_the_motions_follow() {
    let mut h = harness();
    let rect = h.state().view_rect().unwrap();
    let app = h.state_mut();
    let radius = app.scene().radius();
    let size = glam::Vec2::new(rect.width(), rect.height());
    // the pose nearest the middle of the view, so its gizmo is in view
    let screen = |app: &ViewerApp, i: usize| {
        let t = app.doc().poses[i].translation();
        let p = glam::Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32);
        let s = app.camera().project(p, size, radius).unwrap();
        rect.min + Vec2::new(s.x, s.y)
    };
    let index = (0..4)
        .min_by(|&a, &b| {
            let d = |i| screen(app, i).distance(rect.center());
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let at = screen(app, index);
    click_at(&mut h, at);
    settle(&mut h);
    assert_eq!(h.state().selected(), Some(index));
    assert_eq!(
        h.state_mut().scene().bodies[index][16..19],
        motion_viewer::render::scene::SELECTED_COLOUR
    );
    // clicking empty space deselects, clicking the pose again selects it
    click_at(&mut h, rect.min + Vec2::new(5.0, 5.0));
    settle(&mut h);
    assert_eq!(h.state().selected(), None);
    click_at(&mut h, at);
    settle(&mut h);
    assert_eq!(h.state().selected(), Some(index));

    // drag a gizmo arrow outwards along its screen direction
    let before = h.state().doc().poses[index];
    let axis = drag_gizmo_arrow(&mut h);
    let after = h.state().doc().poses[index];
    let (tb, ta) = (before.translation(), after.translation());
    assert!(
        ta[axis] - tb[axis] > 0.3,
        "moved along axis {axis}: {tb:?} -> {ta:?}"
    );
    for other in (0..3).filter(|&i| i != axis) {
        assert!((ta[other] - tb[other]).abs() < 1e-9, "only along the arrow");
    }
    assert_eq!(
        h.state().selected(),
        Some(index),
        "dragging the gizmo keeps the selection"
    );
    assert!(h.state().doc().edited);
    // the interpolations pass through the moved pose
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.spec.poses_version, h.state().doc().version);
    assert!(dq.residuals.as_ref().unwrap().max_translation() < 1e-9);
    let u = dq.design.params.as_ref().unwrap()[index];
    let on = dq.design.motion.pose_at(u).unwrap();
    assert!((on.translation() - after.translation()).norm() < 1e-9);

    // dragging along a ring turns the pose about that axis, keeping its origin
    let app = h.state_mut();
    let scene = app.scene();
    let g = motion_viewer::ui::view::gizmo(app, rect, scene.radius(), scene.body_size).unwrap();
    let (ring, from, to) = (0..3)
        .find_map(|i| {
            let points = &g.rings[i];
            (0..points.len() - 4).find_map(|k| {
                let (a, b) = (points[k], points[k + 4]);
                let clear = g.hit(a) == Some(motion_viewer::app::GizmoDrag::Rotate(i))
                    && rect.shrink(5.0).contains(a)
                    && rect.shrink(5.0).contains(b)
                    && (b - a).length() > 15.0;
                clear.then_some((i, a, b))
            })
        })
        .expect("a ring with room to drag");
    let moved = h.state().doc().poses[index];
    drag(&mut h, from, to);
    settle(&mut h);
    let turned = h.state().doc().poses[index];
    assert!(
        turned.angle_to(&moved) > 0.05,
        "ring {ring} turned the pose"
    );
    assert!((turned.translation() - moved.translation()).norm() < 1e-9);
    let axis = {
        let (a, b) = (moved.rotation(), turned.rotation());
        (b * a.inverse()).axis().unwrap().into_inner()
    };
    assert!(
        axis[ring].abs() > 0.999,
        "about world axis {ring}: {axis:?}"
    );
    let after = turned;

    // the rotation fields turn it, the motions follow, and Revert undoes it all
    h.state_mut().apply(Action::SetEuler {
        index,
        degrees: [10.0, 20.0, 30.0],
    });
    settle(&mut h);
    let turned = h.state().doc().poses[index];
    assert!(turned.angle_to(&after) > 0.1);
    assert_eq!(h.state().euler_of(index), Some([10.0, 20.0, 30.0]));
    click(&mut h, Role::Button, "Revert edits");
    assert_eq!(h.state().doc().poses[index], before);
    assert!(!h.state().doc().edited);
}

#[test]
fn the_translation_drag_values_edit_the_selected_pose() {
    let mut h = harness();
    click(&mut h, Role::CheckBox, "Selected pose");
    assert_eq!(h.state().selected(), Some(0));
    drag_field(&mut h, "x ", 50.0);
    let t = h.state().doc().poses[0].translation()[0];
    assert!(t > 0.0, "dragging the x field moves pose 0: {t}");
}

#[test]
fn exports_and_saved_poses_are_what_the_cli_writer_writes() {
    let dir = temp_dir();
    let mut h = harness();
    let app = h.state_mut();
    let export = |app: &mut ViewerApp, kind, format, path: &Path| {
        app.apply(Action::SetExport(ExportChoice {
            kind,
            format,
            scene: false,
        }));
        app.apply(Action::Export(path.to_path_buf()));
        app.status().unwrap().to_owned()
    };
    let csv = dir.path().join("dq.csv");
    let note = export(
        app,
        MotionKind::DualQuat,
        motion_io::OutputFormat::Csv,
        &csv,
    );
    assert!(note.contains("101 frames"), "{note}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("u,m00,m01"));
    assert_eq!(text.lines().count(), 102);
    let json = dir.path().join("polar.json");
    let note = export(app, MotionKind::Polar, motion_io::OutputFormat::Json, &json);
    assert!(note.contains("wrote"), "{note}");
    let text = std::fs::read_to_string(&json).unwrap();
    assert!(text.contains("\"method\":\"polar\"") && text.contains("\"residuals\""));
    let note = export(app, MotionKind::BSpline, motion_io::OutputFormat::Csv, &csv);
    assert_eq!(
        note,
        ViewerError::NotComputed(MotionKind::BSpline.label()).to_string(),
        "a hidden motion is not exported"
    );

    let pose = edit::translated(&app.doc().poses[1], [0.5, 0.0, 0.0]).unwrap();
    app.apply(Action::MovePose { index: 1, pose });
    let saved = dir.path().join("edited.txt");
    app.apply(Action::SavePoses(saved.clone()));
    let note = app.status().unwrap();
    assert!(note.contains("4 poses"), "{note}");
    settle(&mut h);
    let read = motion_io::parse_poses(&std::fs::read(&saved).unwrap(), None).unwrap();
    assert_eq!(read.format, motion_io::InputFormat::Seed);
    assert_eq!(read.poses.as_slice(), h.state().doc().poses.as_slice());
    assert_eq!(
        h.state().doc().source,
        Source::File(saved),
        "the saved file is shown"
    );
    assert!(!h.state().doc().edited);
}

#[test]
fn settings_and_the_last_file_persist() {
    let dir = temp_dir();
    let path = dir.path().join("helix.tum");
    std::fs::write(&path, helix_tum(9)).unwrap();
    let mut h = harness_with(Args {
        file: Some(path.clone()),
        ..Default::default()
    });
    click(&mut h, Role::CheckBox, "Control polygon");
    let saved = h.state().persisted();
    assert!(saved.settings.layers.polygon);
    assert_eq!(saved.last_file, Some(path.clone()));
    // through eframe's storage and back
    let mut storage = MemoryStorage::default();
    eframe::set_value(&mut storage, eframe::APP_KEY, &saved);
    let storage: &'static MemoryStorage = Box::leak(Box::new(storage));
    let mut h = Harness::builder()
        .with_size(SIZE)
        .wgpu()
        .build_eframe(move |cc| {
            cc.storage = Some(storage);
            ViewerApp::new(cc, &Args::default())
        });
    settle(&mut h);
    let app = h.state();
    assert!(app.settings().layers.polygon);
    assert_eq!(app.doc().source, Source::File(path));
    assert_eq!(app.doc().poses.len(), 9);
    assert_eq!(*app.camera(), saved.camera.unwrap());
}

#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn command_line_options_open_the_window_in_that_state() {
    let args = Args::try_parse_from_cli(&[
        "--show",
        "data,polygon,bspline",
        "--degree",
        "2",
        "--method",
        "polar",
        "--weights",
        "1,3,1,1",
    ]);
    let h = harness_with(args);
    let app = h.state();
    assert!(app.settings().layers.bspline && !app.settings().layers.dq);
    let b = app.motion(MotionKind::BSpline).unwrap();
    assert_eq!(b.design.motion.degree(), 2);
    assert_eq!(b.design.motion.method(), motion_core::Method::Polar);
    assert_eq!(b.design.motion.curve().weights(), &[1.0, 3.0, 1.0, 1.0]);
}

trait ParseCli {
    fn try_parse_from_cli(args: &[&str]) -> Args;
}

impl ParseCli for Args {
    fn try_parse_from_cli(args: &[&str]) -> Args {
        use clap::Parser as _;
        Args::try_parse_from(std::iter::once("motion-viewer").chain(args.iter().copied()))
            .expect("valid options")
    }
}

#[test]
fn snapshot_of_the_default_window() {
    let mut h = harness();
    // fit timings differ from run to run
    let timings: Vec<egui::Rect> = h
        .get_all_by_label_contains(" ms")
        .map(|n| n.rect())
        .collect();
    assert_eq!(timings.len(), 2, "one timing per shown motion");
    for rect in timings {
        h.mask(rect);
    }
    h.snapshot_options(
        "default_window",
        &SnapshotOptions::new().threshold(1.5).max_failed_pixels(400),
    );
}

/// Clicks the node labelled `label` (any role), scrolling to it first.
fn click_label(h: &mut Harness<'static, ViewerApp>, label: &str) {
    // as before: click even if scrolling never brought it fully into view
    scroll_to(h, |h| h.get_by_label(label).rect());
    h.get_by_label(label).click();
    h.step();
    settle(h);
}

#[test]
fn the_parameter_knot_and_alignment_controls_reach_the_fits() {
    let mut h = harness();
    // parameters: the combo shows the automatic choice, the popup lists all four
    click(&mut h, Role::ComboBox, "parameters");
    click_label(&mut h, "centripetal");
    let dq = h.state().motion(MotionKind::DualQuat).unwrap().clone();
    assert_eq!(
        dq.spec.fit_options().unwrap().params,
        motion_core::design::Parametrization::Centripetal
    );
    let chordal = motion_core::design::parameters(
        &h.state().doc().poses,
        motion_core::design::Parametrization::Centripetal,
        dq.design.motion.radius(),
        None,
    )
    .unwrap();
    assert_eq!(dq.design.params.as_deref(), Some(chordal.as_slice()));

    // hemisphere alignment off reaches both fits
    click(&mut h, Role::CheckBox, "Hemisphere alignment");
    for kind in [MotionKind::DualQuat, MotionKind::Polar] {
        assert!(
            !h.state()
                .motion(kind)
                .unwrap()
                .spec
                .fit_options()
                .unwrap()
                .align,
            "{kind:?}"
        );
    }

    // a given knot vector: valid ones are used, bad ones are reported
    click(&mut h, Role::ComboBox, "knots");
    click_label(&mut h, "given vector");
    assert_eq!(
        h.state().settings().design.curve.knots,
        Some(KnotPlacement::Given(vec![0., 0., 0., 0., 1., 1., 1., 1.]))
    );
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(
        dq.design.motion.curve().knots().as_slice(),
        &[0., 0., 0., 0., 1., 1., 1., 1.]
    );
    // a vector being typed that does not parse yet: the field keeps it and says why,
    // the motions keep the last vector that did
    h.get_by_role_and_label(Role::TextInput, "knots").click();
    h.step();
    h.get_by_role_and_label(Role::TextInput, "knots")
        .type_text("x");
    settle(&mut h);
    let draft = h
        .state()
        .knots_draft()
        .map(str::to_owned)
        .expect("the typed text is kept");
    assert!(draft.contains('x'), "{draft}");
    h.get_all_by_label_contains("give uniform, average, or numbers")
        .next()
        .expect("the parse error is shown");
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(
        dq.design.motion.curve().knots().as_slice(),
        &[0., 0., 0., 0., 1., 1., 1., 1.]
    );
    h.state_mut()
        .apply(Action::SetKnots(Some(KnotPlacement::Given(vec![
            0., 0., 0., 1., 1., 1.,
        ]))));
    settle(&mut h);
    let e = h
        .state()
        .motion_error(MotionKind::DualQuat)
        .unwrap()
        .to_string();
    assert!(e.contains("knots"), "{e}");
    h.get_all_by_label_contains("knots given")
        .next()
        .expect("the error is shown");
}

#[test]
fn free_ends_space_weights_and_body_size_controls_work() {
    let mut h = harness();
    move_slider(&mut h, "degree", 0.0);
    move_slider(&mut h, "control points (interpolation)", 0.0);
    click(&mut h, Role::CheckBox, "Free ends");
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(
        dq.spec.fit_options().unwrap().ends,
        motion_core::bspline::Ends::Free
    );
    // free ends let the fit leave the first pose
    let first = dq.design.motion.pose_at(0.0).unwrap();
    assert!((first.translation() - h.state().doc().poses[0].translation()).norm() > 1e-6);

    click(&mut h, Role::CheckBox, layer_label(Layer::BSpline));
    click(&mut h, Role::ComboBox, "B-spline motion space");
    click(&mut h, Role::Button, "polar");
    let b = h.state().motion(MotionKind::BSpline).unwrap();
    assert_eq!(b.design.motion.method(), motion_core::Method::Polar);

    click_label(&mut h, "Weights (control-point motion)");
    let field = h
        .get_by_role_and_label(Role::SpinButton, "w1")
        .rect()
        .center();
    drag(&mut h, field, field + Vec2::new(80.0, 0.0));
    settle(&mut h);
    let weights = h
        .state()
        .settings()
        .design
        .control
        .weights
        .clone()
        .expect("edited weights")
        .0;
    assert!(weights[1] > 1.0, "{weights:?}");
    let b = h.state().motion(MotionKind::BSpline).unwrap();
    assert_eq!(b.design.motion.curve().weights(), weights.as_slice());

    click_label(&mut h, "View");
    let before = h.state_mut().scene().body_size;
    move_slider(&mut h, "body size", 1.0);
    let after = h.state_mut().scene().body_size;
    assert!(after > before * 3.0, "{before} -> {after}");
}

#[test]
fn the_gltf_export_holds_every_shown_motion_and_the_data_poses() {
    let dir = temp_dir();
    let mut h = harness();
    // the scene checkbox appears with a glTF format
    click(&mut h, Role::ComboBox, "as");
    click_label(&mut h, "glb");
    assert_eq!(
        h.state().export_choice().format,
        motion_io::OutputFormat::Glb
    );
    reveal(
        &mut h,
        Role::CheckBox,
        "Every shown motion in one file, with the data poses",
    );
    assert!(h.state().export_choice().is_scene());
    let shown: Vec<MotionKind> = MotionKind::ALL
        .into_iter()
        .filter(|k| h.state().motion(*k).is_some())
        .collect();
    assert_eq!(shown.len(), 2, "the default view shows the two fits");
    for name in ["all.glb", "all.gltf"] {
        let path = dir.path().join(name);
        h.state_mut().apply(Action::Export(path.clone()));
        let note = h.state().status().unwrap();
        assert!(
            note.contains("2 motions") && note.contains("4 data poses"),
            "{note}"
        );
        let gltf = gltf::Gltf::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let names: Vec<_> = gltf
            .animations()
            .map(|a| a.name().unwrap().to_owned())
            .collect();
        let want: Vec<_> = shown.iter().map(|k| k.label().to_owned()).collect();
        assert_eq!(
            names, want,
            "one animation per shown motion, named after it"
        );
        let markers = gltf
            .nodes()
            .filter(|n| n.name().is_some_and(|s| s.starts_with("data poses ")))
            .count();
        assert_eq!(markers, 4);
    }
    // nothing but the two files: no temporary left behind
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    // with every motion hidden there is nothing to write, and nothing is written
    for kind in shown {
        h.state_mut().apply(Action::SetLayer(kind.layer(), false));
    }
    let path = dir.path().join("none.glb");
    h.state_mut().apply(Action::Export(path.clone()));
    assert_eq!(
        h.state().status(),
        Some(ViewerError::NothingToExport.to_string().as_str())
    );
    assert!(!path.exists());
}

/// Every matrix of `motion` at `resolution`, as rows of 16.
fn matrices(motion: &motion_core::Motion, resolution: usize) -> Vec<[f64; 16]> {
    motion
        .sample(resolution)
        .unwrap()
        .iter()
        .map(|m| m.as_slice().try_into().unwrap())
        .collect()
}

#[test]
fn inserting_a_knot_adds_a_control_pose_keeps_the_motion_and_the_pose_drags() {
    for method in ["dq", "polar"] {
        let args = Args::try_parse_from_cli(&[
            "--show",
            "data,polygon,bspline",
            "--method",
            method,
            "--weights",
            "1,2,1,0.5",
        ]);
        let mut h = harness_with(args);
        h.state_mut().apply(Action::SetPlaybackU(0.37));
        settle(&mut h);
        let before = h.state().motion(MotionKind::BSpline).unwrap().clone();
        let count = before.control_poses.len();
        click(&mut h, Role::Button, "Insert knot at playback position");
        let app = h.state();
        let after = app.motion(MotionKind::BSpline).unwrap().clone();
        assert_eq!(
            after.control_poses.len(),
            count + 1,
            "{method}: one more pose"
        );
        let knots = after.design.motion.curve().knots().as_slice();
        assert_eq!(knots.iter().filter(|&&k| k == 0.37).count(), 1);
        for (a, b) in matrices(&before.design.motion, 400)
            .iter()
            .zip(&matrices(&after.design.motion, 400))
        {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-9, "{method}: the same motion");
            }
        }
        let index = app
            .selected_control()
            .expect("the new control pose is selected");
        assert_eq!(app.selected(), None);
        assert!(app.status().unwrap().contains("the same motion"));

        // drag the selected control pose's gizmo arrow: the motion changes
        let moved_from = h.state().control_pose(index).unwrap();
        let axis = drag_gizmo_arrow(&mut h);
        let app = h.state();
        let moved_to = app.control_pose(index).unwrap();
        let (a, b) = (moved_from.translation(), moved_to.translation());
        assert!(
            b[axis] - a[axis] > 0.1,
            "{method}: moved along {axis}: {a:?} -> {b:?}"
        );
        assert!(
            moved_to.angle_to(&moved_from) < 1e-9,
            "a move does not turn it"
        );
        let dragged = app.motion(MotionKind::BSpline).unwrap();
        assert_eq!(dragged.control_poses.len(), count + 1);
        let changed = matrices(&after.design.motion, 400)
            .iter()
            .zip(&matrices(&dragged.design.motion, 400))
            .map(|(x, y)| {
                (x[12] - y[12])
                    .abs()
                    .max((x[13] - y[13]).abs())
                    .max((x[14] - y[14]).abs())
            })
            .fold(0.0, f64::max);
        assert!(
            changed > 1e-3,
            "{method}: the motion follows the moved pose ({changed})"
        );
        assert!(!app.doc().edited, "the data poses stay as they were");

        // back to the poses as control points
        click(&mut h, Role::Button, "Poses as control points");
        let back = h.state().motion(MotionKind::BSpline).unwrap();
        assert_eq!(back.control_poses.len(), count);
        assert_eq!(h.state().selected_control(), None);
    }
}

#[test]
fn the_smoothing_control_changes_the_fits_and_auto_shows_its_choice() {
    use motion_core::bspline::Smoothing;
    let dir = temp_dir();
    let path = dir.path().join("helix.tum");
    std::fs::write(&path, helix_tum(40)).unwrap();
    let mut h = harness_with(Args::try_parse_from_cli(&[path.to_str().unwrap()]));
    let plain = h.state().motion(MotionKind::DualQuat).unwrap().clone();
    assert!(plain.design.smoothing.is_none());
    assert!(plain.residuals.as_ref().unwrap().max_translation() < 1e-9);

    click(&mut h, Role::ComboBox, "smoothing");
    click_label(&mut h, "lambda");
    let Some(Smoothing::Fixed(start)) = h.state().settings().design.fit.smooth else {
        panic!("a fixed weight");
    };
    let light = h.state().motion(MotionKind::DualQuat).unwrap().clone();
    assert_eq!(light.design.smoothing.unwrap().lambda, start);
    // drag the log-scale slider far right: a heavy weight, a much smoother, farther fit
    move_slider(&mut h, "lambda (smoothing)", 0.95);
    let Some(Smoothing::Fixed(heavy_lambda)) = h.state().settings().design.fit.smooth else {
        panic!("a fixed weight");
    };
    assert!(heavy_lambda > 1e3, "{heavy_lambda}");
    for kind in [MotionKind::DualQuat, MotionKind::Polar] {
        let heavy = h.state().motion(kind).unwrap();
        assert_eq!(heavy.design.smoothing.unwrap().lambda, heavy_lambda);
        let far = heavy.residuals.as_ref().unwrap().max_translation();
        assert!(far > 1e-2, "{kind:?}: {far}");
    }
    let heavy = h.state().motion(MotionKind::DualQuat).unwrap();
    assert!(
        heavy.residuals.as_ref().unwrap().max_translation()
            > 10.0 * light.residuals.as_ref().unwrap().max_translation()
    );
    assert!(h.get_all_by_label_contains("GCV = ").count() >= 2);
    assert!(
        h.get_all_by_label_contains("smoothing").count() >= 3,
        "the fits say so"
    );

    // auto: GCV's choice, shown in the panel
    click(&mut h, Role::ComboBox, "smoothing");
    click_label(&mut h, "auto (GCV)");
    assert_eq!(
        h.state().settings().design.fit.smooth,
        Some(Smoothing::Auto)
    );
    let auto = h.state().motion(MotionKind::DualQuat).unwrap().clone();
    let score = auto.design.smoothing.unwrap();
    assert!(score.lambda > 0.0 && score.lambda <= 1e6, "{score:?}");
    let gcv = score.gcv.expect("a GCV score");
    let shown = format!("dq: lambda = {:.3e}, GCV = {gcv:.3e}", score.lambda);
    // the panel shows exactly that choice (panics if not)
    h.get_by_label(&shown);

    // off again: the plain interpolation
    click(&mut h, Role::ComboBox, "smoothing");
    click_label(&mut h, "off");
    let off = h.state().motion(MotionKind::DualQuat).unwrap();
    assert!(off.design.smoothing.is_none());
    assert_eq!(off.frames, plain.frames);

    // the command line's spelling opens the window smoothing
    let h = harness_with(Args::try_parse_from_cli(&[
        "--smooth",
        "auto",
        path.to_str().unwrap(),
    ]));
    assert_eq!(
        h.state().settings().design.fit.smooth,
        Some(Smoothing::Auto)
    );
    let cli = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(cli.design.smoothing.unwrap().lambda, score.lambda);
}

/// Presses `key` with `modifiers`, then lets the app apply it.
fn press(h: &mut Harness<'static, ViewerApp>, modifiers: Modifiers, key: egui::Key) {
    h.key_press_modifiers(modifiers, key);
    h.step();
    settle(h);
}

/// Whether button `label` is disabled.
fn disabled(h: &Harness<'static, ViewerApp>, label: &str) -> bool {
    use egui_kittest::kittest::NodeT as _;
    h.get_by_role_and_label(Role::Button, label)
        .accesskit_node()
        .is_disabled()
}

fn undo_steps(h: &Harness<'static, ViewerApp>) -> (usize, usize) {
    h.state().history().len()
}

#[test]
fn options_given_with_a_file_hold_for_that_file_in_the_window() {
    let dir = temp_dir();
    let path = dir.path().join("long.tum");
    std::fs::write(&path, helix_tum(400)).unwrap();
    let file = path.to_str().unwrap();
    // degree 5 and 300 control points are more than the four bundled poses allow
    let args = Args::try_parse_from_cli(&[
        "--ctrl",
        "300",
        "--degree",
        "5",
        "--params",
        "chord",
        "--free-ends",
        "--radius",
        "7.5",
        "--up",
        "-y",
        file,
    ]);
    let h = harness_with(args);
    let app = h.state();
    assert_eq!(app.doc().poses.len(), 400);
    let d = &app.settings().design;
    assert_eq!((d.fit.ctrl, d.curve.degree), (Some(300), Some(5)));
    assert!(d.fit.free_ends);
    for kind in [MotionKind::DualQuat, MotionKind::Polar] {
        let r = app.motion(kind).unwrap();
        let motion = &r.design.motion;
        assert_eq!(motion.curve().control_points().len(), 300, "{kind:?}");
        assert_eq!(motion.degree(), 5);
        assert_eq!(motion.radius(), 7.5);
        assert_eq!(
            r.spec.fit_options().unwrap().params,
            motion_core::design::Parametrization::Chord
        );
        // the resolution was not set: 4 frames per knot span (300 - 5 spans)
        assert_eq!(r.frames.len(), 4 * 295 + 1, "{kind:?}");
    }
    assert_eq!(app.settings().up, motion_io::UpAxis::MinusY);

    // a resolution given is kept as given
    let args = Args::try_parse_from_cli(&["--ctrl", "300", "--resolution", "50", file]);
    let h = harness_with(args);
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.design.motion.curve().control_points().len(), 300);
    assert_eq!(dq.frames.len(), 51);
    // few knot spans: the default resolution is the floor
    let h = harness();
    assert_eq!(
        h.state().motion(MotionKind::DualQuat).unwrap().frames.len(),
        101
    );

    // a file that does not load leaves the options fitted to the poses shown
    let args = Args::try_parse_from_cli(&["--degree", "5", "missing.tum"]);
    let h = harness_with(args);
    assert!(h.state().load_error().is_some());
    assert_eq!(h.state().settings().design.curve.degree, Some(3));
    assert!(h.state().motion(MotionKind::DualQuat).is_some());
}

#[test]
fn a_gizmo_drag_is_one_step_and_the_keys_undo_and_redo_it() {
    let mut h = harness();
    assert!(disabled(&h, "Undo"), "nothing to undo");
    h.state_mut().apply(Action::Select(Some(1)));
    settle(&mut h);
    assert_eq!(undo_steps(&h), (0, 0), "selecting is no step");
    let before = h.state().doc().poses.clone();
    drag_gizmo_arrow(&mut h);
    let after = h.state().doc().poses.clone();
    assert_ne!(before[1], after[1]);
    assert_eq!(undo_steps(&h), (1, 0), "one step for the whole drag");
    assert_eq!(h.state().history().undo_label(), Some("move pose 1"));

    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert_eq!(h.state().doc().poses, before);
    assert!(!h.state().doc().edited);
    assert_eq!(undo_steps(&h), (0, 1));
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(
        dq.spec.poses_version,
        h.state().doc().version,
        "the fit follows"
    );
    press(&mut h, Modifiers::COMMAND | Modifiers::SHIFT, egui::Key::Z);
    assert_eq!(h.state().doc().poses, after);
    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert_eq!(h.state().doc().poses, before);
    press(&mut h, Modifiers::COMMAND, egui::Key::Y);
    assert_eq!(h.state().doc().poses, after);
    assert_eq!(undo_steps(&h), (1, 0));
    // the motions pass through the redone pose
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert!(dq.residuals.as_ref().unwrap().max_translation() < 1e-9);
    // the camera is no step
    h.state_mut()
        .apply(Action::Camera(motion_viewer::app::CameraMove::Zoom(10.0)));
    assert_eq!(undo_steps(&h), (1, 0));
}

#[test]
fn a_typed_angle_is_one_step() {
    let mut h = harness();
    click(&mut h, Role::CheckBox, "Selected pose");
    let before = h.state().doc().poses[0];
    type_into_field(&mut h, "yaw ", "45");
    let e = h.state().euler_of(0).unwrap();
    assert!((e[2] - 45.0).abs() < 1e-9, "{e:?}");
    assert_eq!(undo_steps(&h), (1, 0), "one step for the typing");
    assert_eq!(h.state().history().undo_label(), Some("turn pose 0"));
    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert_eq!(h.state().doc().poses[0], before);
    press(&mut h, Modifiers::COMMAND, egui::Key::Y);
    let turned = h.state().doc().poses[0];
    assert!((motion_viewer::app::edit::euler_degrees(&turned)[2] - 45.0).abs() < 1e-9);
}

#[test]
fn design_changes_undo_and_redo_with_the_buttons() {
    let mut h = harness();
    move_slider(&mut h, "degree", 0.0);
    assert_eq!(h.state().settings().design.curve.degree, Some(1));
    assert_eq!(undo_steps(&h), (1, 0), "one step for the slider drag");
    click(&mut h, Role::CheckBox, "Manual hyperspherical radius");
    assert!(h.state().settings().design.curve.radius.is_some());
    assert_eq!(undo_steps(&h), (2, 0));
    click(&mut h, Role::Button, "Undo");
    assert_eq!(h.state().settings().design.curve.radius, None);
    click(&mut h, Role::Button, "Undo");
    assert_eq!(h.state().settings().design.curve.degree, None);
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.design.motion.degree(), 3, "the fits follow");
    assert!(disabled(&h, "Undo"));
    click(&mut h, Role::Button, "Redo");
    assert_eq!(h.state().settings().design.curve.degree, Some(1));
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.design.motion.degree(), 1);
    // a new change drops what could be redone
    h.state_mut().apply(Action::SetResolution(Some(30)));
    settle(&mut h);
    assert_eq!(undo_steps(&h), (2, 0));
    assert!(disabled(&h, "Redo"));
    // opening a file forgets the history
    let dir = temp_dir();
    let path = dir.path().join("helix.tum");
    std::fs::write(&path, helix_tum(9)).unwrap();
    h.state_mut().apply(Action::Open(path));
    settle(&mut h);
    assert_eq!(undo_steps(&h), (0, 0));
}

#[test]
fn a_pose_inserted_lies_on_the_motion_halfway_and_delete_removes_it() {
    let mut h = harness();
    let original = h.state().doc().poses.clone();
    h.state_mut().apply(Action::Select(Some(1)));
    settle(&mut h);
    let dq = h.state().motion(MotionKind::DualQuat).unwrap().clone();
    let params = dq.design.params.clone().unwrap();
    let u = 0.5 * (params[1] + params[2]);
    let expected = dq.design.motion.pose_at(u).unwrap();
    click(&mut h, Role::Button, "Insert pose after");
    let app = h.state();
    assert_eq!(app.doc().poses.len(), 5);
    assert_eq!(app.selected(), Some(2), "the new pose is selected");
    let inserted = app.doc().poses[2];
    assert!(inserted.approx_eq(&expected, 1e-12), "{inserted:?}");
    // on the drawn motion: near its densely sampled path, and off the straight line
    let dense = dq.design.motion.sample(20_000).unwrap();
    let t = inserted.translation();
    let nearest = dense
        .iter()
        .map(|m| (m.fixed_view::<3, 1>(0, 3) - t).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(nearest < 2e-3, "{nearest}");
    let chord = (original[1].translation() + original[2].translation()) * 0.5;
    assert!((t - chord).norm() > 0.1, "a curve, not the chord");
    assert!(app.status().unwrap().contains("inserted pose 2"));
    // the interpolations pass through all five poses
    let dq = app.motion(MotionKind::DualQuat).unwrap();
    assert_eq!(dq.design.motion.curve().control_points().len(), 5);
    assert!(dq.residuals.as_ref().unwrap().max_translation() < 1e-9);

    // Delete removes the selected pose: the poses of the file again
    press(&mut h, Modifiers::NONE, egui::Key::Delete);
    let app = h.state();
    assert_eq!(app.doc().poses, original);
    assert!(!app.doc().edited);
    assert_eq!(app.selected(), Some(2));
    assert_eq!(undo_steps(&h), (2, 0));
    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert_eq!(h.state().doc().poses.len(), 5);
    assert_eq!(h.state().doc().poses[2], inserted);
    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert_eq!(h.state().doc().poses, original);
    press(&mut h, Modifiers::COMMAND, egui::Key::Y);
    assert_eq!(h.state().doc().poses[2], inserted);

    // delete down to what the design needs, then a clear refusal
    for left in [4, 3, 2] {
        press(&mut h, Modifiers::NONE, egui::Key::Delete);
        assert_eq!(h.state().doc().poses.len(), left);
    }
    press(&mut h, Modifiers::NONE, egui::Key::Delete);
    assert_eq!(h.state().doc().poses.len(), 2);
    let status = h.state().status().unwrap();
    assert!(status.contains("at least 2 poses"), "{status}");
    assert!(disabled(&h, "Delete pose"));
}

#[test]
fn a_pose_inserted_on_the_control_point_motion_is_at_the_greville_midpoint() {
    let mut h = harness_with(Args::try_parse_from_cli(&["--show", "data,bspline"]));
    h.state_mut().apply(Action::Select(Some(1)));
    settle(&mut h);
    // cubic on four poses, knots 0,0,0,0,1,1,1,1: Greville abscissae 0, 1/3, 2/3, 1
    let b = h.state().motion(MotionKind::BSpline).unwrap().clone();
    let expected = b.design.motion.pose_at(0.5).unwrap();
    click(&mut h, Role::Button, "Insert pose after");
    let app = h.state();
    assert_eq!(app.doc().poses.len(), 5);
    assert!(app.doc().poses[2].approx_eq(&expected, 1e-12));
    let status = app.status().unwrap();
    assert!(status.contains("at u = 0.5000"), "{status}");
}

#[test]
fn a_set_degree_keeps_its_poses_and_an_insertion_after_the_last_extends() {
    let mut h = harness_with(Args::try_parse_from_cli(&["--degree", "3"]));
    h.state_mut().apply(Action::Select(Some(0)));
    settle(&mut h);
    press(&mut h, Modifiers::NONE, egui::Key::Delete);
    assert_eq!(h.state().doc().poses.len(), 4);
    let status = h.state().status().unwrap();
    assert!(
        status.contains("degree 3 needs at least 4 poses"),
        "{status}"
    );
    assert_eq!(undo_steps(&h), (0, 0), "a refusal is no step");

    // after the last pose: one more step like the last, P2 P1^-1 P2 as matrices
    h.state_mut().apply(Action::Select(Some(3)));
    settle(&mut h);
    let poses = h.state().doc().poses.clone();
    press(&mut h, Modifiers::NONE, egui::Key::Insert);
    let app = h.state();
    assert_eq!(app.doc().poses.len(), 5);
    let (m2, m3) = (poses[2].to_matrix(), poses[3].to_matrix());
    let want = m3 * m2.try_inverse().unwrap() * m3;
    let got = app.doc().poses[4].to_matrix();
    assert!((got - want).norm() < 1e-9, "{got} vs {want}");
}

#[test]
fn inserted_poses_get_times_between_their_neighbours() {
    let dir = temp_dir();
    let path = dir.path().join("helix.tum");
    std::fs::write(&path, helix_tum(9)).unwrap();
    let mut h = harness_with(Args {
        file: Some(path),
        ..Default::default()
    });
    h.state_mut().apply(Action::Select(Some(3)));
    settle(&mut h);
    let params = h
        .state()
        .motion(MotionKind::DualQuat)
        .unwrap()
        .design
        .params
        .clone()
        .unwrap();
    click(&mut h, Role::Button, "Insert pose after");
    let app = h.state();
    let times = app.doc().timestamps().unwrap();
    assert_eq!(times.len(), 10);
    let seconds = times.to_seconds();
    assert!((seconds[4] - 0.35).abs() < 1e-12, "{seconds:?}");
    // time parameters: the midpoint in time is the midpoint in u
    assert!((0.5 * (params[3] + params[4]) - 0.35 / 0.8).abs() < 1e-12);
    assert_eq!(app.doc().line_of(4), None, "inserted, not from the file");
    assert_eq!(app.doc().line_of(5), Some(6), "file pose 4, its line");
    // the fit takes the new times: pose 4 sits at u = 0.35 / 0.8
    let dq = app.motion(MotionKind::DualQuat).unwrap();
    let u = dq.design.params.as_ref().unwrap()[4];
    assert!((u - 0.35 / 0.8).abs() < 1e-12, "{u}");
    // after the last: the last time step once more
    h.state_mut().apply(Action::Select(Some(9)));
    settle(&mut h);
    click(&mut h, Role::Button, "Insert pose after");
    let seconds = h.state().doc().timestamps().unwrap().to_seconds();
    assert_eq!(seconds.len(), 11);
    assert!((seconds[10] - 0.9).abs() < 1e-12, "{seconds:?}");
    // saved with the times
    let saved = dir.path().join("saved.tum");
    h.state_mut().apply(Action::SavePoses(saved.clone()));
    let note = h.state().status().unwrap();
    assert!(note.starts_with("saved 11 poses"), "{note}");
    let read = motion_io::parse_poses(&std::fs::read(&saved).unwrap(), None).unwrap();
    assert_eq!(read.timestamps.unwrap().to_seconds(), seconds);
}

#[test]
fn knot_insertion_and_control_pose_moves_undo() {
    let args = Args::try_parse_from_cli(&["--show", "data,polygon,bspline"]);
    let mut h = harness_with(args);
    h.state_mut().apply(Action::SetPlaybackU(0.4));
    settle(&mut h);
    click(&mut h, Role::Button, "Insert knot at playback position");
    let index = h.state().selected_control().unwrap();
    let refined = h.state().control_pose(index).unwrap();
    h.state_mut().apply(Action::MoveControl {
        index,
        delta: [0.0, 0.0, 2.0],
    });
    settle(&mut h);
    let moved = h.state().control_pose(index).unwrap();
    assert!((moved.translation()[2] - refined.translation()[2] - 2.0).abs() < 1e-9);
    assert_eq!(undo_steps(&h), (2, 0));
    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert!(
        h.state()
            .control_pose(index)
            .unwrap()
            .approx_eq(&refined, 1e-12)
    );
    press(&mut h, Modifiers::COMMAND, egui::Key::Z);
    assert!(h.state().control_net().is_none());
    assert_eq!(
        h.state()
            .motion(MotionKind::BSpline)
            .unwrap()
            .control_poses
            .len(),
        4
    );
    press(&mut h, Modifiers::COMMAND, egui::Key::Y);
    press(&mut h, Modifiers::COMMAND, egui::Key::Y);
    // the restored refinement is still the control-point motion drawn
    let app = h.state();
    assert!(app.control_net().is_some());
    assert!(app.control_pose(index).unwrap().approx_eq(&moved, 1e-12));
    let b = app.motion(MotionKind::BSpline).unwrap();
    assert_eq!(b.control_poses.len(), 5);
    assert_eq!(b.spec, app.spec(MotionKind::BSpline));
}

#[test]
fn the_view_moves_with_one_sample_and_is_antialiased_again_once_the_camera_stops() {
    use egui::{Event, PointerButton, Pos2};
    let mut h = harness();
    assert!(!h.state().camera_moving());
    // an orbit from the view's top left corner, where nothing is drawn
    let [x0, y0, ..] = view_region(&h);
    let from = Pos2::new(x0 as f32 + 30.0, y0 as f32 + 30.0);
    let button = |pos, pressed| Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    };
    h.event(Event::PointerMoved(from));
    h.step();
    h.event(button(from, true));
    h.step();
    let camera = *h.state().camera();
    let to = from + Vec2::new(40.0, 10.0);
    h.event(Event::PointerMoved(to));
    h.step();
    assert_ne!(*h.state().camera(), camera, "the drag orbits");
    assert!(h.state().camera_moving());
    h.event(button(to, false));
    h.step();
    assert!(!h.state().camera_moving());
    // the frame with antialiasing again is asked for, and then nothing more
    settle(&mut h);
    assert!(!h.state().camera_moving());
    assert!(h.state().is_idle());
}

#[test]
fn the_topic_chooser_lists_a_bags_topics_and_reads_the_one_picked() {
    let dir = temp_dir();
    let bag = two_topic_bag(dir.path());
    let mut h = harness();
    h.state_mut().apply(Action::Open(bag.clone()));
    settle(&mut h);
    let e = h.state().load_error().map(ToString::to_string);
    assert!(
        e.as_deref()
            .is_some_and(|e| e.contains("several topics of poses")),
        "{e:?}"
    );
    click(&mut h, Role::ComboBox, "topic");
    click_label(&mut h, "/b (geometry_msgs/msg/PoseStamped, 3 messages)");
    assert!(
        h.state().load_error().is_none(),
        "{:?}",
        h.state().load_error()
    );
    assert_eq!(h.state().doc().source, Source::File(bag));
    let t = h.state().doc().poses[2].translation();
    assert_eq!([t[0], t[1], t[2]], [0.0, 2.0, 0.0], "the poses of /b");
}

#[test]
fn the_pace_and_export_combos_reach_the_app() {
    let mut h = harness();
    click(&mut h, Role::ComboBox, "pace");
    click_label(&mut h, "constant speed (arc length)");
    assert_eq!(h.state().playback().spacing, motion_core::arc::Spacing::Arc);
    // the export's frames and camera
    click(&mut h, Role::ComboBox, "as");
    click_label(&mut h, "usda");
    click(&mut h, Role::ComboBox, "animate");
    click_label(&mut h, "a camera, OpenCV (+z ahead, -y up)");
    click(&mut h, Role::ComboBox, "frames");
    click_label(&mut h, "equal arc length");
    let options = h.state().export_options();
    assert_eq!(
        (options.spacing, options.camera),
        (
            motion_core::arc::Spacing::Arc,
            Some(motion_io::CameraConvention::OpenCv)
        )
    );
}

#[test]
fn the_closed_toggle_makes_the_fits_loops_without_a_seam_and_undoes() {
    let mut h = harness();
    click(&mut h, Role::CheckBox, "Closed");
    settle(&mut h);
    assert!(h.state().settings().design.curve.closed);
    assert_eq!(undo_steps(&h), (1, 0), "one step");
    for kind in [MotionKind::DualQuat, MotionKind::Polar] {
        let r = h.state().motion(kind).unwrap();
        assert!(r.design.motion.is_closed(), "{kind:?}");
        // the drawn path ends on the frame it starts with
        let (first, last) = (r.frames[0], *r.frames.last().unwrap());
        assert!(first.abs_diff_eq(last, 1e-5), "{kind:?}: {first} vs {last}");
    }
    click(&mut h, Role::Button, "Undo");
    settle(&mut h);
    assert!(!h.state().settings().design.curve.closed);
    let dq = h.state().motion(MotionKind::DualQuat).unwrap();
    assert!(!dq.design.motion.is_closed());
}

#[test]
fn a_closed_loop_smooths_with_gcv_and_keeps_its_seam() {
    use motion_core::bspline::Smoothing;
    let dir = temp_dir();
    let path = dir.path().join("helix.tum");
    std::fs::write(&path, helix_tum(40)).unwrap();
    let mut h = harness_with(Args::try_parse_from_cli(&[path.to_str().unwrap()]));
    click(&mut h, Role::CheckBox, "Closed");
    settle(&mut h);
    click(&mut h, Role::ComboBox, "smoothing");
    click_label(&mut h, "auto (GCV)");
    settle(&mut h);
    assert_eq!(
        h.state().settings().design.fit.smooth,
        Some(Smoothing::Auto)
    );
    for kind in [MotionKind::DualQuat, MotionKind::Polar] {
        let r = h.state().motion(kind).unwrap();
        assert!(r.design.motion.is_closed(), "{kind:?}");
        let score = r.design.smoothing.expect("a smoothed loop");
        assert!(
            score.lambda > 0.0 && score.gcv.is_some(),
            "{kind:?}: {score:?}"
        );
        assert_eq!(
            score.data_terms, 40,
            "{kind:?}: every pose counts in a loop"
        );
        let (first, last) = (r.frames[0], *r.frames.last().unwrap());
        assert!(first.abs_diff_eq(last, 1e-5), "{kind:?}: {first} vs {last}");
    }
    let score = h
        .state()
        .motion(MotionKind::DualQuat)
        .unwrap()
        .design
        .smoothing
        .unwrap();
    h.get_by_label(&format!(
        "dq: lambda = {:.3e}, GCV = {:.3e}",
        score.lambda,
        score.gcv.unwrap()
    ));
}

#[test]
fn the_overlays_topic_chooser_lists_its_bags_topics_and_reads_the_one_picked() {
    let dir = temp_dir();
    let bag = two_topic_bag(dir.path());
    let mut h = harness();
    h.state_mut().apply(Action::OpenOverlay(bag.clone()));
    settle(&mut h);
    let e = h.state().overlay().error.as_ref().map(ToString::to_string);
    assert!(
        e.as_deref()
            .is_some_and(|e| e.contains("several topics of poses")),
        "{e:?}"
    );
    // the input is the bundled poses, so the one topic combo is the overlay's
    click(&mut h, Role::ComboBox, "topic");
    click_label(&mut h, "/a (geometry_msgs/msg/PoseStamped, 3 messages)");
    let overlay = h.state().overlay();
    assert!(overlay.error.is_none(), "{:?}", overlay.error);
    let shown = overlay.shown.as_ref().expect("the overlay read");
    assert_eq!(shown.path, bag);
    let t = shown.trajectory.poses[2].translation();
    assert_eq!([t[0], t[1], t[2]], [2.0, 0.0, 0.0], "the poses of /a");
    assert_eq!(
        overlay.bag_topics().and_then(|b| b.chosen.as_deref()),
        Some("/a")
    );
}
