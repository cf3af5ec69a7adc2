//! The window: eframe's frame loop. Each frame the app gets ready, the interface
//! draws it (reading the app, pushing actions) and the app applies the actions.

use std::time::Instant;

use crate::app::{Actions, ViewerApp};
use crate::cli::Args;
use crate::error::ViewerError;
use crate::render::callback::EguiPass;
use crate::render::scene::BACKGROUND;

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.begin_frame(&ctx);
        let mut actions = Actions::default();
        crate::ui::keys::shortcuts(&ctx, &mut actions);
        let app: &ViewerApp = self;
        let panel = egui::Panel::left("controls")
            .frame(egui::Frame::side_top_panel(ui.style()))
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| crate::ui::panel::show(app, ui, &mut actions));
        // The panel rarely changes while the 3D view does (orbiting, playback): the
        // painter keeps it in a texture and draws it again only when it changes.
        egui_wgpu::winit::keep_region(&ctx, panel.response.rect);
        egui::CentralPanel::no_frame().show(ui, |ui| crate::ui::view::show(app, ui, &mut actions));
        crate::ui::view::drop_overlay(&ctx);
        self.end_frame(&ctx, actions, start.elapsed());
    }

    /// The 3D view's background: a frame of the view drawn straight into egui's pass
    /// draws no background of its own, which a software rasteriser would shade pixel
    /// by pixel (two thirds of the window) every frame. The panel paints its own, and
    /// the painter keeps the panel in a texture while it stays the same.
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        BACKGROUND.map(|c| c as f32)
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.persisted());
    }
}

/// The bits of the depth buffer of egui's pass: a `Depth32Float` one, the format of
/// the 3D view's own (`render::gpu::DEPTH_FORMAT`).
const EGUI_DEPTH_BITS: u8 = 32;

/// Opens the window.
///
/// # Errors
/// [`ViewerError::Window`] when no window can be opened.
pub fn run_window(args: Args) -> Result<(), ViewerError> {
    let size = args.size.unwrap_or([1400, 900]);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("motion-viewer")
            .with_inner_size([size[0] as f32, size[1] as f32])
            .with_min_inner_size([480.0, 320.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        // A depth buffer (Depth32Float) lets the 3D view draw its frames of one sample
        // into egui's pass (see render::callback); its MSAA frames have their own.
        depth_buffer: EGUI_DEPTH_BITS,
        multisampling: 0,
        // an explicit --size wins over the saved window geometry
        persist_window: args.size.is_none(),
        ..Default::default()
    };
    eframe::run_native(
        "motion-viewer",
        options,
        Box::new(move |cc| {
            let app = ViewerApp::new(cc, &args);
            if let Some(render_state) = &cc.wgpu_render_state {
                let pass = EguiPass {
                    depth: egui_wgpu::depth_format_from_bits(EGUI_DEPTH_BITS, 0),
                    // see `clear_color`
                    cleared_to_background: true,
                };
                crate::render::callback::set_egui_pass(render_state, pass);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(ViewerError::Window)
}
