//! Rendering without a window: a GPU device of its own, the same scene renderer as
//! the window, and a PNG out. Used by `--screenshot` and by the render tests.

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context as _, bail};
use image::RgbaImage;

use crate::app::compute::{JobSpec, compute};
use crate::app::scene::{Results, build_scene};
use crate::app::state::{Document, Settings, Source};
use crate::cli::Args;
use crate::error::{GpuProblem, ViewerError};
use crate::input::load::load_path_with;
use crate::layers::MotionKind;
use crate::render::gpu::{
    DEPTH_FORMAT, SCENE_FORMAT, Underlay, clearing_pass, read_texture, supported_samples, texture,
};
use crate::render::scene::MeshInstance;
use crate::render::{DetailCounts, OrbitCamera, SceneData, SceneRenderer};
use motion_io::UpAxis;

/// The default screenshot size.
pub const DEFAULT_SIZE: [u32; 2] = [1280, 800];

/// The pass [`Headless::draw_direct`] draws into, as egui's in the window.
#[derive(Debug, Clone, Copy)]
pub struct DirectPass {
    /// Where the view's viewport starts in the target, in pixels.
    pub offset: [u32; 2],
    /// The target's size in pixels.
    pub target: [u32; 2],
    /// The colour the target is cleared to.
    pub clear: [u8; 4],
    /// What the scene is drawn over.
    pub underlay: Underlay,
}

/// A GPU device and a scene renderer, with no window.
#[derive(Debug)]
pub struct Headless {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter's name and backend, for messages.
    pub adapter: String,
    renderer: SceneRenderer,
    max_size: u32,
}

impl Headless {
    /// Opens the first adapter of the primary backends (Vulkan here; `WGPU_BACKEND`
    /// overrides). No adapter is an error that says what to install.
    ///
    /// # Errors
    /// [`GpuProblem::NoAdapter`] or [`GpuProblem::NoDevice`].
    pub fn new() -> Result<Self, ViewerError> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
        descriptor.backends = wgpu::Backends::PRIMARY;
        let instance = wgpu::Instance::new(descriptor.with_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| GpuProblem::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("motion-viewer headless"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| GpuProblem::NoDevice {
            adapter: info.name.clone(),
            reason: e.to_string(),
        })?;
        let renderer = SceneRenderer::new(&device, supported_samples(&adapter));
        let max_size = device.limits().max_texture_dimension_2d;
        Ok(Self {
            device,
            queue,
            adapter: format!("{} ({:?})", info.name, info.backend),
            renderer,
            max_size,
        })
    }

    /// The device, for tests that draw with egui_wgpu's renderer too.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The device's queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The MSAA sample count in use.
    pub fn sample_count(&self) -> u32 {
        self.renderer.sample_count()
    }

    /// Forgets the scene the GPU holds, so the next [`draw`](Self::draw) takes its
    /// scene whatever its version.
    pub fn forget_scene(&mut self) {
        self.renderer.forget_upload();
    }

    /// The MSAA sample count of the scene last drawn (1 for dense ones).
    pub fn samples(&self) -> u32 {
        self.renderer.samples()
    }

    /// The sample count the last frame was drawn with (1 while the camera moves).
    pub fn drawn_samples(&self) -> Option<u32> {
        self.renderer.drawn_samples()
    }

    /// What the last frame drew, by level of detail.
    pub fn detail_counts(&self) -> DetailCounts {
        self.renderer.detail_counts()
    }

    /// Renders `scene` seen by `camera` into an image of `size` pixels.
    ///
    /// # Errors
    /// [`GpuProblem::TooLarge`] beyond the adapter's largest image, or the readback's
    /// failure.
    pub fn render(
        &mut self,
        scene: &SceneData,
        camera: &OrbitCamera,
        size: [u32; 2],
        highlight: Option<(MeshInstance, MeshInstance)>,
    ) -> Result<RgbaImage, ViewerError> {
        // one-off frames of unrelated scenes: versions say nothing here
        self.renderer.forget_upload();
        self.draw(scene, camera, size, highlight)
    }

    /// [`draw`](Self::draw) as the window draws while its camera is `moving` (orbited,
    /// panned, zoomed): with one sample a pixel (see [`SceneRenderer::render`]).
    ///
    /// # Errors
    /// As [`render`](Self::render).
    pub fn draw_moving(
        &mut self,
        scene: &SceneData,
        camera: &OrbitCamera,
        size: [u32; 2],
        highlight: Option<(MeshInstance, MeshInstance)>,
    ) -> Result<RgbaImage, ViewerError> {
        self.draw_as(scene, camera, size, highlight, true)
    }

    /// Renders as the window does, keeping what the GPU holds: the scene is taken
    /// again only when its version is new, and a frame like the last one is not
    /// drawn again (its image is read back as it was).
    ///
    /// # Errors
    /// As [`render`](Self::render).
    pub fn draw(
        &mut self,
        scene: &SceneData,
        camera: &OrbitCamera,
        size: [u32; 2],
        highlight: Option<(MeshInstance, MeshInstance)>,
    ) -> Result<RgbaImage, ViewerError> {
        self.draw_as(scene, camera, size, highlight, false)
    }

    /// Draws a frame of one sample as eframe's window does: straight into a pass with a
    /// depth buffer, as egui's (`pass`), through a viewport of `size` pixels (see
    /// [`SceneRenderer::prepare_direct`]). Returns the whole target; within the
    /// viewport it is [`draw_moving`](Self::draw_moving)'s frame (with
    /// [`Underlay::Cleared`], when the pass is cleared to the view's background).
    ///
    /// # Errors
    /// [`ViewerError`]: the viewport does not fit the target, or the GPU failed.
    pub fn draw_direct(
        &mut self,
        scene: &SceneData,
        camera: &OrbitCamera,
        size: [u32; 2],
        pass: DirectPass,
    ) -> Result<RgbaImage, ViewerError> {
        let DirectPass {
            offset,
            target,
            clear,
            underlay,
        } = pass;
        let inside = offset[0] + size[0] <= target[0] && offset[1] + size[1] <= target[1];
        self.check_size(target, inside)?;
        self.renderer.upload(&self.device, &self.queue, scene);
        self.renderer.set_highlight(&self.queue, None);
        self.renderer.prepare_direct(
            &self.device,
            &self.queue,
            camera,
            size,
            SCENE_FORMAT,
            underlay,
        );
        let label = "egui's pass, as the window's";
        let colour = texture(
            &self.device,
            label,
            target,
            SCENE_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture(
            &self.device,
            label,
            target,
            DEPTH_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let (colour_view, depth_view) = (
            colour.create_view(&Default::default()),
            depth.create_view(&Default::default()),
        );
        let [r, g, b, a] = clear.map(|c| f64::from(c) / 255.0);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = clearing_pass(
                &mut encoder,
                label,
                &colour_view,
                wgpu::Color { r, g, b, a },
                &depth_view,
            );
            // as egui_wgpu sets them for a paint callback
            pass.set_viewport(
                offset[0] as f32,
                offset[1] as f32,
                size[0] as f32,
                size[1] as f32,
                0.0,
                1.0,
            );
            pass.set_scissor_rect(offset[0], offset[1], size[0], size[1]);
            self.renderer.paint(&mut pass);
        }
        Ok(read_texture(&self.device, &self.queue, encoder, &colour)?)
    }

    /// [`GpuProblem::TooLarge`] unless a target of `size` pixels is within the device's
    /// limit and `fits` (what it holds fits in it).
    fn check_size(&self, size: [u32; 2], fits: bool) -> Result<(), ViewerError> {
        if fits && size[0] <= self.max_size && size[1] <= self.max_size {
            return Ok(());
        }
        Err(GpuProblem::TooLarge {
            width: size[0],
            height: size[1],
            max: self.max_size,
        }
        .into())
    }

    fn draw_as(
        &mut self,
        scene: &SceneData,
        camera: &OrbitCamera,
        size: [u32; 2],
        highlight: Option<(MeshInstance, MeshInstance)>,
        moving: bool,
    ) -> Result<RgbaImage, ViewerError> {
        self.check_size(size, true)?;
        self.renderer.upload(&self.device, &self.queue, scene);
        self.renderer.set_highlight(&self.queue, highlight);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.renderer.render(
            &self.device,
            &self.queue,
            &mut encoder,
            camera,
            size,
            moving,
        );
        self.queue.submit([encoder.finish()]);
        Ok(self.renderer.read_pixels(&self.device, &self.queue)?)
    }
}

/// A camera looking from the default direction, framing everything in `scene`.
pub fn framed_camera(scene: &SceneData, up: UpAxis, size: [u32; 2]) -> OrbitCamera {
    let mut camera = OrbitCamera {
        up,
        ..Default::default()
    };
    scene.frame(&mut camera, size[0] as f32 / size[1].max(1) as f32);
    camera
}

/// Computes every shown motion of `doc` now, on this thread. The first failure is
/// the error, prefixed with the motion's name.
///
/// # Errors
/// The first shown motion that cannot be computed: its design options refused or
/// its fit failed, with core's reason.
pub fn compute_shown(doc: &Document, settings: &Settings) -> anyhow::Result<Results> {
    let mut results: Results = Default::default();
    for kind in MotionKind::ALL {
        if !settings.layers.motion(kind) {
            continue;
        }
        let spec = JobSpec::new(
            kind,
            settings,
            doc.poses.len(),
            doc.timestamps().is_some(),
            doc.version,
        );
        let result = compute(&spec, &doc.poses, doc.timestamps()).with_context(|| kind.label())?;
        results[kind.index()] = Some(Arc::new(result));
    }
    Ok(results)
}

/// `--screenshot`: loads, computes, renders and writes the PNG.
///
/// # Errors
/// The pose file or overlay cannot be read, a shown motion cannot be computed
/// ([`compute_shown`]), no GPU adapter renders the frame, or the PNG cannot be
/// written (its directory missing, the file system's reason).
pub fn run(args: &Args, out: &Path) -> anyhow::Result<()> {
    let doc = match &args.file {
        Some(path) => Document::new(
            Source::File(path.clone()),
            load_path_with(path, &args.read_options())?,
            0,
        ),
        None => Document::bundled(),
    };
    let mut settings = Settings::default();
    args.apply(&mut settings);
    let results = compute_shown(&doc, &settings)?;
    let mut scene = build_scene(&doc.poses, &settings, &results, None, 1);
    if let Some(path) = &args.overlay {
        let overlay = load_path_with(path, &args.overlay_read_options()).context("--overlay")?;
        // aligned and coloured by its error against the first shown fit, as the
        // window draws it by default; as read where it cannot be compared
        let scoring = crate::app::overlay::Scoring {
            up: settings.up,
            ..Default::default()
        };
        let compared = [MotionKind::DualQuat, MotionKind::Polar]
            .into_iter()
            .filter_map(|k| results[k.index()].as_deref())
            .find_map(|r| {
                let (motion, gaps) = (&r.design.motion, r.gaps.as_deref());
                crate::app::overlay::compare(motion, r.time.as_ref(), gaps, &overlay, &scoring).ok()
            });
        crate::app::overlay::draw(&mut scene, &overlay, compared.as_ref(), settings.max_bodies);
    }
    let size = args.size.unwrap_or(DEFAULT_SIZE);
    let camera = framed_camera(&scene, settings.up, size);
    let mut gpu = Headless::new()?;
    let image = gpu.render(&scene, &camera, size, None)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        bail!(
            "cannot write {}: {} is not a directory",
            out.display(),
            dir.display()
        );
    }
    image
        .save_with_format(out, image::ImageFormat::Png)
        .with_context(|| format!("cannot write {}", out.display()))?;
    Ok(())
}
