//! Render tests: the scene renderer draws offscreen (lavapipe in CI) and the pixels
//! are read back and checked where things project.

mod common;

use std::sync::{Mutex, MutexGuard, OnceLock};

use common::*;
use egui_kittest::{SnapshotOptions, image_snapshot_options};
use glam::{Vec2, Vec3};
use motion_core::Pose;
use motion_io::UpAxis;
use motion_viewer::app::scene::build_scene;
use motion_viewer::app::state::{Document, Settings};
use motion_viewer::headless::{DirectPass, Headless, compute_shown, framed_camera};
use motion_viewer::layers::{Layer, Layers, MotionKind};
use motion_viewer::render::gpu::{Underlay, clearing_pass, read_texture, texture};
use motion_viewer::render::scene::{BACKGROUND, highlight, pose_matrix, pose_origin};
use motion_viewer::render::{OrbitCamera, SceneData};

const SIZE: [u32; 2] = [640, 400];

/// One GPU device for the whole file (creating one per test is slow on lavapipe).
fn gpu() -> MutexGuard<'static, Headless> {
    static GPU: OnceLock<Mutex<Headless>> = OnceLock::new();
    GPU.get_or_init(|| Mutex::new(Headless::new().expect("a Vulkan adapter (lavapipe)")))
        .lock()
        .unwrap_or_else(|e| e.into_inner())
}

fn settings(layers: &[Layer]) -> Settings {
    Settings {
        layers: Layers::only(layers),
        ..Default::default()
    }
}

fn scene_of(doc: &Document, settings: &Settings) -> SceneData {
    let results = compute_shown(doc, settings).unwrap();
    build_scene(&doc.poses, settings, &results, None, 0)
}

/// The bundled poses' scene with `layers`, and the camera framing it.
fn bundled_view(layers: &[Layer]) -> (SceneData, OrbitCamera) {
    let s = settings(layers);
    let scene = scene_of(&Document::bundled(), &s);
    let camera = framed_camera(&scene, s.up, SIZE);
    (scene, camera)
}

/// How many pixels differ between two images of one size.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(a, b)| a != b).count()
}

fn render(doc: &Document, settings: &Settings) -> (image::RgbaImage, OrbitCamera, SceneData) {
    let scene = scene_of(doc, settings);
    let camera = framed_camera(&scene, settings.up, SIZE);
    let image = gpu().render(&scene, &camera, SIZE, None).unwrap();
    (image, camera, scene)
}

fn project(camera: &OrbitCamera, scene: &SceneData, p: Vec3) -> Vec2 {
    camera
        .project(p, Vec2::new(SIZE[0] as f32, SIZE[1] as f32), scene.radius())
        .expect("in front of the camera")
}

#[test]
fn data_poses_are_yellow_where_their_positions_project() {
    let doc = Document::bundled();
    let (image, camera, scene) = render(&doc, &settings(&[Layer::Data]));
    for pose in doc.poses.iter() {
        let p = project(&camera, &scene, pose_origin(pose));
        assert!(
            near(&image, p.x, p.y, 3, is_yellow),
            "no yellow at {p} for {:?}",
            pose.translation()
        );
    }
    // and nowhere far from them: the middle between poses 1 and 3 is background
    let a = project(&camera, &scene, pose_origin(&doc.poses[1]));
    let b = project(&camera, &scene, pose_origin(&doc.poses[3]));
    let mid = (a + b) / 2.0;
    assert!(!near(&image, mid.x, mid.y, 3, is_yellow));
    assert_eq!(count(&image, is_magenta, all(&image)), 0);
}

#[test]
fn moving_a_pose_moves_its_yellow_body() {
    let mut doc = Document::bundled();
    let s = settings(&[Layer::Data]);
    let scene = scene_of(&doc, &s);
    let camera = framed_camera(&scene, s.up, SIZE);
    let old = pose_origin(&doc.poses[2]);
    let moved = Pose::try_from_xyzw(doc.poses[2].rotation_xyzw(), [5.0, 2.0, 1.0]).unwrap();
    doc.set_pose(2, moved);
    let scene = build_scene(&doc.poses, &s, &Default::default(), None, 1);
    let image = gpu().render(&scene, &camera, SIZE, None).unwrap();
    let p_new = project(&camera, &scene, pose_origin(&moved));
    let p_old = project(&camera, &scene, old);
    assert!(near(&image, p_new.x, p_new.y, 3, is_yellow));
    assert!(!near(&image, p_old.x, p_old.y, 3, is_yellow));
}

#[test]
fn a_new_scene_version_is_drawn_though_the_camera_stays() {
    let mut doc = Document::bundled();
    let s = settings(&[Layer::Data]);
    let scene = build_scene(&doc.poses, &s, &Default::default(), None, 1);
    let camera = framed_camera(&scene, s.up, SIZE);
    let old = pose_origin(&doc.poses[2]);
    let moved = Pose::try_from_xyzw(doc.poses[2].rotation_xyzw(), [5.0, 2.0, 1.0]).unwrap();
    doc.set_pose(2, moved);
    let mut gpu = gpu();
    // as the window draws: the GPU keeps the scene of a version and the last frame
    gpu.forget_scene();
    gpu.draw(&scene, &camera, SIZE, None).unwrap();
    let p_old = project(&camera, &scene, old);
    let p_new = project(&camera, &scene, pose_origin(&moved));
    // the same version is taken to be the same scene: nothing is uploaded or drawn
    let same_version = build_scene(&doc.poses, &s, &Default::default(), None, 1);
    let image = gpu.draw(&same_version, &camera, SIZE, None).unwrap();
    assert!(near(&image, p_old.x, p_old.y, 3, is_yellow));
    assert!(!near(&image, p_new.x, p_new.y, 3, is_yellow));
    // a new version is drawn at once, with the camera as it was
    let next = build_scene(&doc.poses, &s, &Default::default(), None, 2);
    let image = gpu.draw(&next, &camera, SIZE, None).unwrap();
    assert!(near(&image, p_new.x, p_new.y, 3, is_yellow));
    assert!(!near(&image, p_old.x, p_old.y, 3, is_yellow));
}

#[test]
fn a_dense_trajectory_draws_its_small_bodies_as_lines_where_they_are() {
    // 5000 poses 1.9 mm apart round a circle of radius 3: a few pixels each
    let poses: Vec<Pose> = (0..5000)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 5000.0;
            let (s, c) = (a / 2.0).sin_cos();
            Pose::try_from_xyzw([0.0, 0.0, s, c], [3.0 * a.cos(), 3.0 * a.sin(), 1.0]).unwrap()
        })
        .collect();
    let s = settings(&[Layer::Data]);
    let scene = build_scene(&poses, &s, &Default::default(), None, 1);
    let mut camera = framed_camera(&scene, s.up, SIZE);
    let mut gpu = gpu();
    let image = gpu.render(&scene, &camera, SIZE, None).unwrap();
    let drawn = gpu.detail_counts();
    assert_eq!(drawn.body_meshes, 0, "{drawn:?}");
    // 10^4 triads and bodies: one sample a pixel
    assert_eq!(gpu.samples(), 1);
    // neighbours within a pixel are drawn once: far fewer than 4 segments a pose
    assert!(drawn.lines > 100 && drawn.lines < 2 * 5000, "{drawn:?}");
    for k in [0, 1250, 2500, 3750] {
        let p = project(&camera, &scene, pose_origin(&poses[k]));
        assert!(near(&image, p.x, p.y, 3, is_yellow), "pose {k} at {p}");
    }
    // close up, the bodies in view are meshes again and the rest is left out
    camera.target = pose_origin(&poses[2500]);
    camera.distance = scene.body_size * 8.0;
    let image = gpu.draw(&scene, &camera, SIZE, None).unwrap();
    let close = gpu.detail_counts();
    assert!(
        close.body_meshes > 0 && close.body_meshes < 500,
        "{close:?}"
    );
    let centre = Vec2::new(SIZE[0] as f32, SIZE[1] as f32) * 0.5;
    assert!(near(&image, centre.x, centre.y, 3, is_yellow));
}

#[test]
fn an_overlays_poses_are_markers_of_another_shape_than_the_data_bodies() {
    use motion_viewer::app::overlay::draw;
    let poses: Vec<Pose> = (0..3)
        .map(|k| Pose::try_from_xyzw([0.0, 0.0, 0.0, 1.0], [k as f64 * 2.0, 0.0, 0.0]).unwrap())
        .collect();
    let overlay = motion_io::Trajectory::from_poses(poses, None);
    let mut scene = SceneData {
        body_size: 1.0,
        ..Default::default()
    };
    draw(&mut scene, &overlay, None, 100);
    assert_eq!((scene.markers.len(), scene.bodies.len()), (3, 0));
    let camera = framed_camera(&scene, Settings::default().up, SIZE);
    let mut gpu = gpu();
    let markers = gpu.render(&scene, &camera, SIZE, None).unwrap();
    let drawn = gpu.detail_counts();
    assert_eq!(
        (drawn.marker_meshes, drawn.body_meshes),
        (3, 0),
        "{drawn:?}"
    );
    // the same instances drawn as bodies, the data's shape
    let mut as_bodies = scene.clone();
    as_bodies.bodies = std::mem::take(&mut as_bodies.markers);
    as_bodies.version += 1;
    let bodies = gpu.render(&as_bodies, &camera, SIZE, None).unwrap();
    let (m, b) = (
        count(&markers, is_cyan, all(&markers)),
        count(&bodies, is_cyan, all(&bodies)),
    );
    assert!(m > 300 && b > 300, "markers {m}, bodies {b} cyan pixels");
    // the silhouettes differ: many pixels are cyan in one picture and not the other
    let apart = markers
        .pixels()
        .zip(bodies.pixels())
        .filter(|(x, y)| {
            let c = |p: &image::Rgba<u8>| is_cyan([p[0], p[1], p[2]].map(f32::from));
            c(x) != c(y)
        })
        .count();
    assert!(apart * 4 > m.min(b), "{apart} of {m} and {b} pixels apart");
}

#[test]
fn magenta_appears_only_with_dq_and_blue_only_with_polar() {
    let doc = Document::bundled();
    let cases: [(&[Layer], bool, bool); 4] = [
        (&[Layer::Data], false, false),
        (&[Layer::Data, Layer::DualQuat], true, false),
        (&[Layer::Data, Layer::Polar], false, true),
        (&[Layer::Data, Layer::DualQuat, Layer::Polar], true, true),
    ];
    for (layers, magenta, blue) in cases {
        let (image, camera, scene) = render(&doc, &settings(layers));
        let m = count(&image, is_magenta, all(&image));
        let b = count(&image, is_polar_blue, all(&image));
        assert_eq!(m > 200, magenta, "{layers:?}: {m} magenta pixels");
        assert_eq!(b > 200, blue, "{layers:?}: {b} blue pixels");
        if !magenta {
            assert_eq!(m, 0, "{layers:?}");
        }
        if !blue {
            assert_eq!(b, 0, "{layers:?}");
        }
        // the path passes the projected sample points of the motion
        if magenta && !blue {
            let results = compute_shown(&doc, &settings(layers)).unwrap();
            let dq = results[MotionKind::DualQuat.index()].as_ref().unwrap();
            let hits = dq
                .frames
                .iter()
                .step_by(5)
                .filter(|f| {
                    let p = project(&camera, &scene, f.w_axis.truncate());
                    near(&image, p.x, p.y, 2, is_magenta)
                })
                .count();
            let total = dq.frames.len().div_ceil(5);
            assert!(
                hits * 10 >= total * 8,
                "{hits} of {total} samples are magenta"
            );
        }
    }
}

#[test]
fn the_depth_buffer_hides_what_is_behind() {
    // two data poses on one line of sight; the selected one is drawn orange
    let camera = OrbitCamera::default();
    let toward_eye = (camera.eye() - camera.target).normalize();
    let near_pose =
        Pose::try_from_xyzw([0., 0., 0., 1.], (toward_eye * 2.0).as_dvec3().into()).unwrap();
    let far_pose =
        Pose::try_from_xyzw([0., 0., 0., 1.], (-toward_eye * 2.0).as_dvec3().into()).unwrap();
    let poses = vec![near_pose, far_pose];
    let s = settings(&[Layer::Data]);
    let orange = |p: [f32; 3]| {
        let (h, sat) = hue_saturation(p);
        (18.0..=34.0).contains(&h) && sat > 0.6
    };
    let centre = Vec2::new(SIZE[0] as f32 / 2.0, SIZE[1] as f32 / 2.0);
    for (selected, centre_is_orange) in [(0, true), (1, false)] {
        let scene = build_scene(&poses, &s, &Default::default(), Some(selected), 0);
        let image = gpu().render(&scene, &camera, SIZE, None).unwrap();
        let p = rgb(&image, centre.x as u32, centre.y as u32);
        assert_eq!(orange(p), centre_is_orange, "selected {selected}: {p:?}");
        assert_eq!(
            is_yellow(p),
            !centre_is_orange,
            "selected {selected}: {p:?}"
        );
    }
}

#[test]
fn the_playback_body_is_drawn_at_pose_u() {
    let doc = Document::bundled();
    let s = settings(&[Layer::DualQuat]);
    let results = compute_shown(&doc, &s).unwrap();
    let scene = build_scene(&doc.poses, &s, &results, None, 0);
    let camera = framed_camera(&scene, UpAxis::PlusZ, SIZE);
    let dq = results[MotionKind::DualQuat.index()].as_ref().unwrap();
    let pose = dq.design.motion.pose_at(0.37).unwrap();
    let white = |p: [f32; 3]| p.iter().all(|c| *c > 150.0) && hue_saturation(p).1 < 0.15;
    let at = project(&camera, &scene, pose_origin(&pose));
    let image = gpu()
        .render(
            &scene,
            &camera,
            SIZE,
            Some(highlight(pose_matrix(&pose), scene.body_size)),
        )
        .unwrap();
    assert!(near(&image, at.x, at.y, 3, white), "white body at u = 0.37");
    let without = gpu().render(&scene, &camera, SIZE, None).unwrap();
    assert!(!near(&without, at.x, at.y, 3, white));
}

#[test]
fn rendering_uses_msaa_when_the_adapter_has_it() {
    // lavapipe supports 4x; edges then have blended pixels between path and background
    let mut gpu = gpu();
    assert_eq!(gpu.sample_count(), 4, "{}", gpu.adapter);
    let (scene, camera) = bundled_view(&[Layer::Data, Layer::DualQuat]);
    gpu.render(&scene, &camera, SIZE, None).unwrap();
    assert_eq!(gpu.samples(), 4);
}

/// How many different colours `image` holds.
fn colours(image: &image::RgbaImage) -> usize {
    image
        .pixels()
        .map(|p| p.0)
        .collect::<std::collections::HashSet<_>>()
        .len()
}

#[test]
fn a_moving_camera_draws_one_sample_and_the_next_still_frame_four_again() {
    let mut gpu = gpu();
    let (scene, camera) = bundled_view(&[Layer::Data, Layer::Polygon, Layer::DualQuat]);
    gpu.forget_scene();
    let still = gpu.draw(&scene, &camera, SIZE, None).unwrap();
    assert_eq!(gpu.drawn_samples(), Some(4));
    let moving = gpu.draw_moving(&scene, &camera, SIZE, None).unwrap();
    assert_eq!(gpu.drawn_samples(), Some(1));
    // the same picture, without the blends of the edges' samples
    let (aliased, smooth) = (colours(&moving), colours(&still));
    assert!(
        aliased * 2 < smooth,
        "{aliased} colours moving, {smooth} still"
    );
    let changed = differing(&moving, &still);
    assert!(
        changed < (SIZE[0] * SIZE[1] / 10) as usize,
        "{changed} pixels differ"
    );
    // stopping draws the antialiased frame again, the very same
    let stopped = gpu.draw(&scene, &camera, SIZE, None).unwrap();
    assert_eq!(gpu.drawn_samples(), Some(4));
    assert!(stopped == still, "the still frame after moving differs");
}

#[test]
fn a_frame_drawn_into_egui_s_pass_is_the_moving_frame_where_the_view_is() {
    // the window draws frames of one sample straight into egui's pass, through the
    // view's viewport; the pixels must be those of the offscreen frame it replaces
    let mut gpu = gpu();
    let (scene, camera) = bundled_view(&[Layer::Data, Layer::Polygon, Layer::DualQuat]);
    gpu.forget_scene();
    let moving = gpu.draw_moving(&scene, &camera, SIZE, None).unwrap();
    let (offset, target) = ([37, 21], [SIZE[0] + 60, SIZE[1] + 40]);
    let panel = [200, 10, 30, 255];
    let pass = DirectPass {
        offset,
        target,
        clear: panel,
        underlay: Underlay::Fill,
    };
    let window = gpu.draw_direct(&scene, &camera, SIZE, pass).unwrap();
    let view = image::imageops::crop_imm(&window, offset[0], offset[1], SIZE[0], SIZE[1]);
    // eframe's window clears its pass to the view's background and draws none: the
    // same pixels as drawing it
    let cleared = DirectPass {
        clear: BACKGROUND.map(|c| (c * 255.0).round() as u8),
        underlay: Underlay::Cleared,
        ..pass
    };
    let cleared = gpu.draw_direct(&scene, &camera, SIZE, cleared).unwrap();
    let cleared_view =
        image::imageops::crop_imm(&cleared, offset[0], offset[1], SIZE[0], SIZE[1]).to_image();
    assert!(
        cleared_view == view.to_image(),
        "the view differs without its fill"
    );
    // The same pixels, up to a level of rounding where the viewport's offset changes
    // how colours are interpolated, and a few where two things meet at one depth.
    let worst = |a: &image::Rgba<u8>, b: &image::Rgba<u8>| {
        a.0.iter().zip(b.0).map(|(a, b)| a.abs_diff(b)).max()
    };
    let view = view.to_image();
    let pairs = || view.pixels().zip(moving.pixels());
    let rounded = pairs().filter(|(a, b)| worst(a, b) == Some(1)).count();
    let other = pairs().filter(|(a, b)| worst(a, b) > Some(1)).count();
    assert!(
        rounded < (SIZE[0] * SIZE[1] / 50) as usize && other <= 10,
        "{rounded} pixels a level apart, {other} more"
    );
    assert!(colours(&moving) > 20, "{} colours drawn", colours(&moving));
    // nothing is drawn outside the view
    let inside = |x: u32, y: u32| {
        (offset[0]..offset[0] + SIZE[0]).contains(&x)
            && (offset[1]..offset[1] + SIZE[1]).contains(&y)
    };
    let outside = window
        .enumerate_pixels()
        .filter(|&(x, y, p)| !inside(x, y) && p.0 != panel)
        .count();
    assert_eq!(outside, 0, "pixels outside the view were drawn");
    assert_eq!(gpu.drawn_samples(), Some(1));
}

fn snapshot(name: &str, image: &image::RgbaImage) {
    image_snapshot_options(
        image,
        name,
        &SnapshotOptions::new().threshold(1.0).max_failed_pixels(150),
    );
}

#[test]
fn snapshots_of_the_main_views() {
    let doc = Document::bundled();
    let views: [(&str, &[Layer]); 4] = [
        ("view_data", &[Layer::Data]),
        (
            "view_bspline_polygon",
            &[Layer::Data, Layer::Polygon, Layer::BSpline],
        ),
        (
            "view_dq_polar",
            &[Layer::Data, Layer::DualQuat, Layer::Polar],
        ),
        (
            "view_all",
            &[
                Layer::Data,
                Layer::Polygon,
                Layer::BSpline,
                Layer::DualQuat,
                Layer::Polar,
            ],
        ),
    ];
    for (name, layers) in views {
        let (image, _, _) = render(&doc, &settings(layers));
        snapshot(name, &image);
    }
}

/// egui's frame drawn by egui_wgpu's renderer, as is or through a region cache (as
/// eframe's window draws its side panel, see `window.rs`).
struct EguiPainter {
    renderer: egui_wgpu::Renderer,
    cache: Option<egui_wgpu::RegionCache>,
}

impl EguiPainter {
    const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
    const CLEAR: [f32; 4] = [0.09, 0.095, 0.11, 1.0];

    fn new(gpu: &Headless, cached: bool) -> Self {
        let options = egui_wgpu::RendererOptions {
            msaa_samples: 1,
            depth_stencil_format: Some(wgpu::TextureFormat::Depth32Float),
            ..Default::default()
        };
        Self {
            renderer: egui_wgpu::Renderer::new(gpu.device(), Self::FORMAT, options),
            cache: cached.then(egui_wgpu::RegionCache::new),
        }
    }

    /// Draws one frame; `region` is the one kept, when cached.
    fn paint(
        &mut self,
        gpu: &Headless,
        output: &EguiFrame,
        region: egui::Rect,
    ) -> image::RgbaImage {
        let (device, queue) = (gpu.device(), gpu.queue());
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: SIZE,
            pixels_per_point: output.pixels_per_point,
        };
        for (id, deltas) in &output.textures.set {
            for delta in deltas {
                self.renderer.update_texture(device, queue, *id, delta);
            }
        }
        let target = egui_wgpu::RegionTarget {
            format: Self::FORMAT,
            depth: Some(wgpu::TextureFormat::Depth32Float),
            msaa_samples: 1,
        };
        let plan = self.cache.as_mut().and_then(|cache| {
            cache.plan(
                device,
                region,
                &output.primitives,
                &screen,
                target,
                Self::CLEAR,
                !output.textures.set.is_empty(),
            )
        });
        let (jobs, frame_jobs) = match &plan {
            Some(plan) => (&plan.jobs[..], plan.frame_jobs()),
            None => (&output.primitives[..], 0..output.primitives.len()),
        };
        let mut encoder = device.create_command_encoder(&Default::default());
        let commands = self
            .renderer
            .update_buffers(device, queue, &mut encoder, jobs, &screen);
        queue.submit(commands);
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let colour = texture(device, "egui", SIZE, Self::FORMAT, 1, usage);
        let depth = texture(
            device,
            "egui depth",
            SIZE,
            wgpu::TextureFormat::Depth32Float,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth_view = depth.create_view(&Default::default());
        if let (Some(plan), Some(cache)) = (&plan, &self.cache) {
            let depth = Some((&depth_view, wgpu::TextureFormat::Depth32Float));
            cache.encode(
                &mut encoder,
                &self.renderer,
                plan,
                &screen,
                Self::CLEAR,
                depth,
            );
        }
        {
            let [r, g, b, a] = Self::CLEAR.map(f64::from);
            let view = colour.create_view(&Default::default());
            let pass = clearing_pass(
                &mut encoder,
                "egui",
                &view,
                wgpu::Color { r, g, b, a },
                &depth_view,
            );
            let mut pass = pass.forget_lifetime();
            if let (Some(_), Some(cache)) = (&plan, &self.cache) {
                cache.composite(&mut pass);
            }
            self.renderer
                .render_range(&mut pass, jobs, frame_jobs, &screen);
        }
        read_texture(device, queue, encoder, &colour).unwrap()
    }

    fn stats(&self) -> egui_wgpu::RegionCacheStats {
        self.cache.as_ref().map(|c| c.stats()).unwrap_or_default()
    }
}

/// One frame of egui's output, tessellated.
struct EguiFrame {
    primitives: Vec<egui::ClippedPrimitive>,
    textures: egui::TexturesDelta,
    pixels_per_point: f32,
}

/// A window of a side panel (text, widgets, a plot) and a rectangle moving across the
/// rest, at frame `frame`; `label` is one of the panel's lines, `tooltip` one shown
/// over the panel, `under` a rectangle painted under everything first.
fn egui_frame(
    ctx: &egui::Context,
    frame: usize,
    label: &str,
    tooltip: bool,
    under: bool,
) -> (EguiFrame, egui::Rect) {
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(SIZE[0] as f32, SIZE[1] as f32),
        )),
        ..Default::default()
    };
    let mut region = egui::Rect::NOTHING;
    let output = ctx.run_ui(input, |ui| {
        if under {
            ui.painter()
                .rect_filled(ui.max_rect(), 0.0, egui::Color32::from_rgb(90, 20, 20));
        }
        let panel = egui::Panel::left("panel")
            .frame(egui::Frame::side_top_panel(ui.style()))
            .default_size(220.0)
            .show(ui, |ui| {
                ui.heading("Residuals");
                ui.label(label);
                let mut on = true;
                ui.checkbox(&mut on, "Polar decomposition");
                let _ = ui.button("Frame all");
                let points: egui_plot::PlotPoints = (0..200)
                    .map(|i| [i as f64, (i as f64 / 17.0).sin()])
                    .collect();
                egui_plot::Plot::new("plot")
                    .height(120.0)
                    .show(ui, |plot| plot.line(egui_plot::Line::new("sin", points)));
            });
        region = panel.response.rect;
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let x = 240.0 + 7.0 * frame as f32;
            ui.painter().rect_filled(
                egui::Rect::from_min_size(egui::pos2(x, 100.0), egui::vec2(60.0, 40.0)),
                4.0,
                egui::Color32::from_rgb(40, 200, 120),
            );
        });
        if tooltip {
            egui::Area::new(egui::Id::unique("tooltip"))
                .fixed_pos(egui::pos2(150.0, 60.0))
                .show(ui.ctx(), |ui| {
                    egui::Frame::popup(ui.style()).show(ui, |ui| ui.label("Frame all"))
                });
        }
    });
    let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
    let frame = EguiFrame {
        primitives,
        textures: output.textures_delta,
        pixels_per_point: output.pixels_per_point,
    };
    (frame, region)
}

#[test]
fn a_kept_region_is_drawn_from_its_texture_with_the_same_pixels() {
    let gpu = gpu();
    let ctx = egui::Context::default();
    let (mut plain, mut cached) = (EguiPainter::new(&gpu, false), EguiPainter::new(&gpu, true));
    // (label, tooltip, painted under) for each frame, and the stats after it: the
    // region is drawn into the texture once it holds still for a frame, and from it
    // while it stays the same
    let frames: [(&str, bool, bool, (u64, u64)); 9] = [
        ("max 2.589e-15", false, false, (0, 0)), // nothing to compare with yet
        ("max 2.589e-15", false, false, (0, 1)), // still: drawn into the texture
        ("max 2.589e-15", false, false, (1, 1)), // from the texture
        ("max 2.589e-15", true, false, (2, 1)),  // a tooltip over it is drawn after
        ("max 3.100e-15", false, false, (2, 1)), // changed: drawn as it is
        ("max 3.100e-15", false, false, (2, 2)),
        ("max 3.100e-15", false, false, (3, 2)),
        ("max 3.100e-15", false, true, (3, 2)), // drawn under it first: as it is
        ("max 3.100e-15", false, false, (4, 2)),
    ];
    // the plot's axes take a frame to settle
    let mut settling = egui::TexturesDelta::default();
    for _ in 0..2 {
        let (mut frame, _) = egui_frame(&ctx, 0, frames[0].0, false, false);
        settling.append(std::mem::take(&mut frame.textures));
    }
    let mut moved = 0;
    let mut last: Option<image::RgbaImage> = None;
    for (i, (label, tooltip, under, stats)) in frames.into_iter().enumerate() {
        let (mut frame, region) = egui_frame(&ctx, i, label, tooltip, under);
        if i == 0 {
            let newer = std::mem::take(&mut frame.textures);
            frame.textures = std::mem::take(&mut settling);
            frame.textures.append(newer);
        }
        assert!(region.width() > 100.0, "{region:?}");
        let expected = plain.paint(&gpu, &frame, region);
        let drawn = cached.paint(&gpu, &frame, region);
        let differ = differing(&expected, &drawn);
        assert_eq!(differ, 0, "frame {i}: {differ} pixels differ");
        let s = cached.stats();
        frame.textures.clear(); // both renderers have them
        assert_eq!((s.hits, s.misses), stats, "frame {i}");
        if let Some(last) = &last {
            moved += usize::from(*last != expected);
        }
        last = Some(expected);
    }
    // the frames do change (the rectangle moves), and the panel was drawn
    assert_eq!(moved, frames.len() - 1);
    assert!(colours(last.as_ref().unwrap()) > 20);
}
