//! The window: eframe's frame loop. Each frame the app gets ready, the interface
//! draws it (reading the app, pushing actions) and the app applies the actions.

use std::time::Instant;

use crate::app::{Actions, ViewerApp};
use crate::cli::Args;
use crate::error::ViewerError;

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.begin_frame(&ctx);
        let mut actions = Actions::default();
        crate::ui::keys::shortcuts(&ctx, &mut actions);
        let app: &ViewerApp = self;
        let mut frame = egui::Frame::side_top_panel(ui.style());
        if self.panel_on_clear {
            // the window's clear colour is the panel's (see `clear_color`)
            frame = frame.fill(egui::Color32::TRANSPARENT);
        }
        egui::Panel::left("controls")
            .frame(frame)
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| crate::ui::panel::show(app, ui, &mut actions));
        egui::CentralPanel::no_frame().show(ui, |ui| crate::ui::view::show(app, ui, &mut actions));
        crate::ui::view::drop_overlay(&ctx);
        self.end_frame(&ctx, actions, start.elapsed());
    }

    /// The panel's colour: the panel is drawn on it without a background of its own,
    /// which a software rasteriser would shade pixel by pixel (a quarter of the window)
    /// every frame. The 3D view covers the rest.
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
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
            let mut app = ViewerApp::new(cc, &args);
            if let Some(render_state) = &cc.wgpu_render_state {
                crate::render::callback::set_egui_depth(
                    render_state,
                    egui_wgpu::depth_format_from_bits(EGUI_DEPTH_BITS, 0),
                );
            }
            // eframe clears the window to the panel's colour (egui_kittest clears to
            // transparent, so its harness keeps the panel's own background)
            app.panel_on_clear = true;
            Ok(Box::new(app))
        }),
    )
    .map_err(ViewerError::Window)
}
