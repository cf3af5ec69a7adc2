//! The egui_wgpu paint callback of the 3D view. The GPU objects live in
//! `CallbackResources` ([`ViewResources`]); the callback itself only carries data:
//! the camera, the scene (with its version) and the playback highlight. The scene is
//! rendered with depth into an offscreen texture in `prepare` and composited into
//! egui's pass in `paint`; in eframe's window, whose pass has a depth buffer, a frame
//! of one sample (the camera moving, or a dense scene) is drawn in `paint` itself.

use std::sync::Arc;

use egui::epaint::ViewportInPixels;
use egui_wgpu::{CallbackResources, CallbackTrait, ScreenDescriptor};

use super::camera::OrbitCamera;
use super::gpu::{DEPTH_FORMAT, DrawCounts, SceneRenderer, Underlay, supported_samples};
use super::scene::{MeshInstance, SceneData};

/// What the 3D view keeps in egui_wgpu's callback resources.
#[derive(Debug)]
pub struct ViewResources {
    /// The scene renderer.
    pub renderer: SceneRenderer,
    /// egui's target format, which the composite pipeline draws into.
    pub target_format: wgpu::TextureFormat,
    /// How egui's pass is made.
    pub egui_pass: EguiPass,
}

/// How egui's pass is made: egui_kittest's has no depth buffer and is cleared to
/// transparent; eframe's window sets its own (see `window.rs` and [`set_egui_pass`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EguiPass {
    /// Its depth buffer, if any. When it is [`DEPTH_FORMAT`], frames of one sample are
    /// drawn straight into the pass (see [`SceneRenderer::prepare_direct`]).
    pub depth: Option<wgpu::TextureFormat>,
    /// It is cleared to the view's background and egui draws nothing under the view,
    /// so a frame drawn straight into it draws no background of its own
    /// ([`Underlay::Cleared`]).
    pub cleared_to_background: bool,
}

/// Creates the view's GPU objects in the render state's callback resources.
pub fn install(render_state: &egui_wgpu::RenderState) {
    let renderer = SceneRenderer::new(
        &render_state.device,
        supported_samples(&render_state.adapter),
    );
    render_state
        .renderer
        .write()
        .callback_resources
        .insert(ViewResources {
            renderer,
            target_format: render_state.target_format,
            egui_pass: EguiPass::default(),
        });
}

/// Says how egui's pass is made, as eframe's window makes it (see `window.rs`). Call
/// after [`install`].
pub fn set_egui_pass(render_state: &egui_wgpu::RenderState, pass: EguiPass) {
    if let Some(view) = render_state
        .renderer
        .write()
        .callback_resources
        .get_mut::<ViewResources>()
    {
        view.egui_pass = pass;
    }
}

/// The draw counts of the last upload, when the view's resources exist.
pub fn draw_counts(render_state: &egui_wgpu::RenderState) -> Option<DrawCounts> {
    render_state
        .renderer
        .read()
        .callback_resources
        .get::<ViewResources>()
        .map(|r| r.renderer.counts())
}

/// One frame of the 3D view.
#[derive(Debug, Clone)]
pub struct SceneCallback {
    /// The view's rectangle in points (the same rectangle the callback paints).
    pub rect: egui::Rect,
    /// The camera.
    pub camera: OrbitCamera,
    /// The scene; re-uploaded only when its version changes.
    pub scene: Arc<SceneData>,
    /// The playback highlight's triad and body.
    pub highlight: Option<(MeshInstance, MeshInstance)>,
    /// The camera is moving: draw with one sample a pixel (see
    /// [`SceneRenderer::render`]).
    pub moving: bool,
}

impl CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(view) = resources.get_mut::<ViewResources>() else {
            return Vec::new();
        };
        let viewport = ViewportInPixels::from_points(
            &self.rect,
            screen.pixels_per_point,
            screen.size_in_pixels,
        );
        if viewport.width_px <= 0 || viewport.height_px <= 0 {
            return Vec::new();
        }
        let size = [viewport.width_px as u32, viewport.height_px as u32];
        let renderer = &mut view.renderer;
        renderer.upload(device, queue, &self.scene);
        renderer.set_highlight(queue, self.highlight);
        let pass = view.egui_pass;
        if pass.depth == Some(DEPTH_FORMAT) && renderer.frame_samples(self.moving) == 1 {
            let underlay = if pass.cleared_to_background {
                Underlay::Cleared
            } else {
                Underlay::Fill
            };
            let format = view.target_format;
            renderer.prepare_direct(device, queue, &self.camera, size, format, underlay);
        } else {
            renderer.render(device, queue, encoder, &self.camera, size, self.moving);
            renderer.prepare_composite(device, view.target_format, pass.depth);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(view) = resources.get::<ViewResources>() {
            view.renderer.paint(pass);
        }
    }
}
