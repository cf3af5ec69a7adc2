//! The scene renderer: pipelines, meshes, instance buffers and the offscreen depth
//! (and MSAA) targets. The window keeps one in egui_wgpu's `CallbackResources`; the
//! headless screenshot makes its own. Both draw through [`SceneRenderer::render`].

use std::sync::mpsc;
use std::time::Duration;

use wgpu::util::DeviceExt as _;

use super::camera::{OrbitCamera, UpAxisView as _};
use super::lod::{Screen, Shape, Split};
use super::mesh::{Mesh, Vertex};
use super::scene::{BACKGROUND, MeshInstance, SceneData, SegmentInstance};
use crate::error::GpuProblem;

/// Colour format of the offscreen scene: plain 8-bit RGBA, so the colours written are
/// the colours read back (and composited into egui's gamma-space target unchanged).
pub const SCENE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth format of the offscreen scene.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// MSAA sample count asked for when the adapter has it.
const MSAA: u32 = 4;

/// How long a readback waits for the GPU (lavapipe is slow, but not this slow).
const READBACK_TIMEOUT: Duration = Duration::from_secs(30);

const MESH_STRIDE: u64 = std::mem::size_of::<MeshInstance>() as u64;
const SEGMENT_STRIDE: u64 = std::mem::size_of::<SegmentInstance>() as u64;

/// The frame uniform: view-projection, light direction, viewport size.
type FrameUniform = [f32; 24];

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

impl GpuMesh {
    fn new(device: &wgpu::Device, mesh: &Mesh, label: &str) -> Self {
        Self {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            count: mesh.indices.len() as u32,
        }
    }
}

/// A buffer of instances that grows by doubling, never per frame: a vertex buffer of
/// mesh instances, or a storage buffer of segments with its bind group (the segment
/// shader reads its segment by vertex index, see [`SceneRenderer::render`]).
struct InstanceBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
    /// The storage buffer's layout, and its bind group for the current buffer.
    storage: Option<(wgpu::BindGroupLayout, wgpu::BindGroup)>,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &'static str, capacity: u64) -> Self {
        Self {
            buffer: Self::create(device, label, capacity, wgpu::BufferUsages::VERTEX),
            capacity,
            label,
            storage: None,
        }
    }

    fn new_storage(
        device: &wgpu::Device,
        label: &'static str,
        capacity: u64,
        layout: &wgpu::BindGroupLayout,
    ) -> Self {
        let buffer = Self::create(device, label, capacity, wgpu::BufferUsages::STORAGE);
        let bind_group = Self::bind(device, layout, &buffer);
        Self {
            buffer,
            capacity,
            label,
            storage: Some((layout.clone(), bind_group)),
        }
    }

    fn create(
        device: &wgpu::Device,
        label: &str,
        size: u64,
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        buffer: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("segments"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        })
    }

    /// The bind group of a storage buffer.
    fn bind_group(&self) -> Option<&wgpu::BindGroup> {
        self.storage.as_ref().map(|(_, group)| group)
    }

    /// Writes as many whole `stride`-byte instances of `bytes` as the device's largest
    /// buffer holds; returns how many.
    fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bytes: &[u8],
        stride: u64,
    ) -> u32 {
        let limits = device.limits();
        let limit = match self.storage {
            Some(_) => limits
                .max_buffer_size
                .min(limits.max_storage_buffer_binding_size),
            None => limits.max_buffer_size,
        };
        let fit = (limit / stride * stride).min(bytes.len() as u64);
        let bytes = &bytes[..fit as usize];
        if fit > self.capacity {
            self.capacity = fit.next_power_of_two().clamp(256, limit);
            let usage = match self.storage {
                Some(_) => wgpu::BufferUsages::STORAGE,
                None => wgpu::BufferUsages::VERTEX,
            };
            self.buffer = Self::create(device, self.label, self.capacity, usage);
            if let Some((layout, group)) = &mut self.storage {
                *group = Self::bind(device, layout, &self.buffer);
            }
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        (fit / stride) as u32
    }
}

/// Offscreen targets of one viewport size and sample count.
struct Targets {
    size: [u32; 2],
    samples: u32,
    msaa: Option<wgpu::TextureView>,
    colour: wgpu::Texture,
    colour_view: wgpu::TextureView,
    depth: wgpu::TextureView,
    composite: Option<wgpu::BindGroup>,
}

/// What a frame shows: the instance buffers and the frame uniform hold one view.
#[derive(Debug, Clone, PartialEq)]
struct View {
    version: Option<u64>,
    camera: OrbitCamera,
    size: [u32; 2],
    highlight: Option<(MeshInstance, MeshInstance)>,
}

/// What the offscreen texture holds.
#[derive(Debug, Clone, PartialEq)]
struct Drawn {
    view: View,
    samples: u32,
}

/// What [`SceneRenderer::paint`] draws into egui's pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Paint {
    /// The offscreen texture, by the composite pipeline of this index.
    Composite(usize),
    /// The scene itself, by the direct pipelines of this index, over its background
    /// when `fill`.
    Direct { index: usize, fill: bool },
}

/// What a frame drawn straight into egui's pass ([`SceneRenderer::prepare_direct`])
/// draws the scene over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Underlay {
    /// The view's background, drawn first over whatever the pass holds there.
    Fill,
    /// Nothing: the pass was cleared to [`BACKGROUND`] and nothing is drawn in the
    /// view before the scene (eframe's window, see `window.rs`). On a software
    /// rasteriser that saves shading every pixel of the view once more.
    Cleared,
}

/// The scene's pipelines for drawing straight into a pass of egui's target format
/// with a [`DEPTH_FORMAT`] depth attachment, one sample a pixel, and the fill that
/// stands in for the offscreen texture's clear.
struct Direct {
    format: wgpu::TextureFormat,
    pipelines: ScenePipelines,
    fill: wgpu::RenderPipeline,
}

/// The pipeline that draws the offscreen scene into egui's render pass, for one target
/// format and scene sample count.
struct Composite {
    format: wgpu::TextureFormat,
    depth: Option<wgpu::TextureFormat>,
    samples: u32,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
}

impl Composite {
    fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        depth: Option<wgpu::TextureFormat>,
        samples: u32,
    ) -> Self {
        let multisampled = samples > 1;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite"),
            entries: &[wgpu::BindGroupLayoutEntry {
                // composite.wgsl: `scene` at 0, `scene_msaa` at 1
                binding: u32::from(multisampled),
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float {
                        filterable: !multisampled,
                    },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled,
                },
                count: None,
            }],
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("composite"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders/composite.wgsl").into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("composite"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let constants = [("SAMPLES", f64::from(samples))];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("composite"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_composite"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: depth.map(behind_everything),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some(if multisampled {
                    "fs_composite_msaa"
                } else {
                    "fs_composite"
                }),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: if multisampled { &constants } else { &[] },
                    ..Default::default()
                },
                targets: &[Some(wgpu::ColorTargetState::from(format))],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            format,
            depth,
            samples,
            layout,
            pipeline,
        }
    }
}

/// Counts of what the last upload holds (for tests and the status line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DrawCounts {
    /// Line segments.
    pub segments: u32,
    /// Triads.
    pub triads: u32,
    /// Bodies.
    pub bodies: u32,
    /// Markers (an overlay's poses).
    pub markers: u32,
}

/// What the last frame drew of the triads and bodies, by level of detail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DetailCounts {
    /// Triads drawn as meshes.
    pub triad_meshes: u32,
    /// Bodies drawn as meshes.
    pub body_meshes: u32,
    /// Markers drawn as meshes.
    pub marker_meshes: u32,
    /// Segments drawn instead of the other triads (three each) and bodies (one each).
    pub lines: u32,
    /// The scene's segments drawn, their paths' short runs joined.
    pub segments: u32,
}

/// The scene's pipelines for one MSAA sample count.
struct ScenePipelines {
    samples: u32,
    mesh: wgpu::RenderPipeline,
    segment: wgpu::RenderPipeline,
    /// Segments under `lod::THIN` pixels wide, as lines.
    thin: wgpu::RenderPipeline,
}

impl ScenePipelines {
    fn new(
        device: &wgpu::Device,
        shader: &wgpu::ShaderModule,
        layout: &wgpu::PipelineLayout,
        segment_layout: &wgpu::PipelineLayout,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        let depth = Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        });
        let multisample = wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        };
        let target = [Some(wgpu::ColorTargetState::from(format))];
        let mesh_attributes =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
        let mesh_instance_attributes = wgpu::vertex_attr_array![
            3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4
        ];
        let mesh_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("meshes"),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: shader,
                entry_point: Some("vs_mesh"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &mesh_attributes,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: MESH_STRIDE,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &mesh_instance_attributes,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: depth.clone(),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: shader,
                entry_point: Some("fs_mesh"),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        });
        // the segments' two pipelines differ only in how the vertices make primitives
        let segments = |label, entry_point, topology| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(segment_layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(entry_point),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    ..Default::default()
                },
                depth_stencil: depth.clone(),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some("fs_segment"),
                    compilation_options: Default::default(),
                    targets: &target,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let segment_pipeline = segments(
            "segments",
            "vs_segment",
            wgpu::PrimitiveTopology::TriangleList,
        );
        let thin = segments(
            "thin segments",
            "vs_thin",
            wgpu::PrimitiveTopology::LineList,
        );
        Self {
            samples,
            mesh: mesh_pipeline,
            segment: segment_pipeline,
            thin,
        }
    }
}

/// Renders [`SceneData`] with depth: into an offscreen texture that egui's pass
/// composites, or, for a frame of one sample, straight into egui's pass.
pub struct SceneRenderer {
    sample_count: u32,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    segment_layout: wgpu::PipelineLayout,
    /// One set per sample count: the supported one, and 1.
    pipelines: Vec<ScenePipelines>,
    /// Pipelines for drawing into egui's pass, by its target format.
    direct: Vec<Direct>,
    /// What the next [`paint`](Self::paint) draws.
    paint: Option<Paint>,
    /// The sample count of the scene held (see [`samples_for`]).
    samples: u32,
    triad_mesh: GpuMesh,
    body_mesh: GpuMesh,
    marker_mesh: GpuMesh,
    segments: InstanceBuffer,
    triads: InstanceBuffer,
    bodies: InstanceBuffer,
    markers: InstanceBuffer,
    /// The segments standing in for meshes small on screen (see [`super::lod`]).
    lines: InstanceBuffer,
    counts: DrawCounts,
    /// The scene's triads and bodies, split by detail for each new view.
    segment_data: Vec<SegmentInstance>,
    thin: InstanceBuffer,
    thin_count: u32,
    triad_data: Vec<MeshInstance>,
    body_data: Vec<MeshInstance>,
    marker_data: Vec<MeshInstance>,
    split: Split,
    /// What the last drawn frame drew: meshes and the segments standing in for them.
    drawn_counts: DetailCounts,
    /// The playback highlight, always drawn as meshes after the split ones.
    highlight: Option<(MeshInstance, MeshInstance)>,
    /// The view the instance buffers and the frame uniform hold.
    written: Option<View>,
    /// What the offscreen texture holds now; an unchanged frame is not drawn again.
    drawn: Option<Drawn>,
    /// The sample count of the last frame, offscreen or direct.
    last_samples: Option<u32>,
    version: Option<u64>,
    scene_radius: f32,
    /// The targets drawn into now, and the other sample count's of the same size, kept
    /// for when the camera starts or stops moving.
    targets: Option<Targets>,
    spare_targets: Option<Targets>,
    /// Composite pipelines by target format and sample count, and which one the
    /// current targets' bind group was made for.
    composites: Vec<Composite>,
    composite: Option<usize>,
}

impl std::fmt::Debug for SceneRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneRenderer")
            .field("sample_count", &self.sample_count)
            .field("counts", &self.counts)
            .field("version", &self.version)
            .finish_non_exhaustive()
    }
}

/// Triads and bodies beyond which a scene is drawn with one sample a pixel: its meshes
/// are then mostly lines a pixel wide (see [`super::lod`]), where 4x MSAA costs a
/// software rasteriser a third of the frame and shows little.
pub const DENSE: usize = 5000;

/// A 2D texture of `size` pixels, one mip level.
pub fn texture(
    device: &wgpu::Device,
    label: &str,
    size: [u32; 2],
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A pass drawing into `colour`, cleared to `clear`, with the depth buffer `depth`
/// cleared to 1 and not kept: the scene's offscreen pass, and (in
/// [`Headless::draw_direct`](crate::headless::Headless::draw_direct)) egui's.
pub fn clearing_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    colour: &wgpu::TextureView,
    clear: wgpu::Color,
    depth: &wgpu::TextureView,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: colour,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The depth state of a draw into a pass with a depth buffer of `format` that neither
/// tests nor writes depth (as egui's own).
fn behind_everything(format: wgpu::TextureFormat) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(false),
        depth_compare: Some(wgpu::CompareFunction::Always),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// The pipeline of [`Direct::fill`]: the background over the viewport, behind
/// everything (no depth test, no depth written).
fn fill_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let [r, g, b, a] = BACKGROUND;
    let constants = [
        ("BACKGROUND_R", r),
        ("BACKGROUND_G", g),
        ("BACKGROUND_B", b),
        ("BACKGROUND_A", a),
    ];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("background"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_fill"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(behind_everything(DEPTH_FORMAT)),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some("fs_fill"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            },
            targets: &[Some(wgpu::ColorTargetState::from(format))],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The MSAA sample count for a scene of `instances` triads and bodies on an adapter
/// that supports `supported`: that, or 1 beyond [`DENSE`].
pub fn samples_for(instances: usize, supported: u32) -> u32 {
    if instances > DENSE { 1 } else { supported }
}

/// The MSAA sample count the adapter supports for the scene's formats: 4, or 1.
pub fn supported_samples(adapter: &wgpu::Adapter) -> u32 {
    let ok = |f| {
        adapter
            .get_texture_format_features(f)
            .flags
            .sample_count_supported(MSAA)
    };
    if ok(SCENE_FORMAT) && ok(DEPTH_FORMAT) {
        MSAA
    } else {
        1
    }
}

impl SceneRenderer {
    /// Pipelines and buffers for `sample_count` (see [`supported_samples`]).
    pub fn new(device: &wgpu::Device, sample_count: u32) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("motion-viewer scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders/scene.wgsl").into()),
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });
        let segments_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("segments"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(SEGMENT_STRIDE),
                },
                count: None,
            }],
        });
        let segment_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene segments"),
            bind_group_layouts: &[Some(&frame_layout), Some(&segments_layout)],
            immediate_size: 0,
        });
        // the supported count, and one sample for dense scenes
        let pipelines = [sample_count, 1]
            .into_iter()
            .filter(|&n| n == sample_count || sample_count > 1)
            .map(|n| {
                ScenePipelines::new(device, &shader, &layout, &segment_layout, SCENE_FORMAT, n)
            })
            .collect();
        Self {
            sample_count,
            frame_buffer,
            frame_bind_group,
            shader,
            layout,
            segment_layout,
            pipelines,
            direct: Vec::new(),
            paint: None,
            samples: sample_count,
            triad_mesh: GpuMesh::new(device, &Mesh::triad(), "triad"),
            body_mesh: GpuMesh::new(device, &Mesh::body(), "body"),
            marker_mesh: GpuMesh::new(device, &Mesh::marker(), "marker"),
            segments: InstanceBuffer::new_storage(device, "segments", 4096, &segments_layout),
            triads: InstanceBuffer::new(device, "triads", 4096),
            bodies: InstanceBuffer::new(device, "bodies", 4096),
            markers: InstanceBuffer::new(device, "markers", 1024),
            lines: InstanceBuffer::new_storage(device, "detail lines", 4096, &segments_layout),
            counts: DrawCounts::default(),
            segment_data: Vec::new(),
            thin: InstanceBuffer::new_storage(device, "thin lines", 4096, &segments_layout),
            thin_count: 0,
            triad_data: Vec::new(),
            body_data: Vec::new(),
            marker_data: Vec::new(),
            split: Split::default(),
            drawn_counts: DetailCounts::default(),
            highlight: None,
            written: None,
            drawn: None,
            last_samples: None,
            version: None,
            scene_radius: 1.0,
            targets: None,
            spare_targets: None,
            composites: Vec::new(),
            composite: None,
        }
    }

    /// The MSAA sample count of sparse scenes (the adapter's, see
    /// [`supported_samples`]).
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// The MSAA sample count the scene held is drawn with (see [`samples_for`]).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The sample count the last frame was drawn with: [`samples`](Self::samples), or 1
    /// while the camera moves.
    pub fn drawn_samples(&self) -> Option<u32> {
        self.last_samples
    }

    /// The sample count of a frame: [`samples`](Self::samples), or 1 while the camera
    /// is `moving`. A frame of one sample can be drawn straight into egui's pass
    /// ([`prepare_direct`](Self::prepare_direct)).
    pub fn frame_samples(&self, moving: bool) -> u32 {
        if moving { 1 } else { self.samples }
    }

    /// What the last upload holds.
    pub fn counts(&self) -> DrawCounts {
        self.counts
    }

    /// What the last frame drew, by level of detail.
    pub fn detail_counts(&self) -> DetailCounts {
        self.drawn_counts
    }

    /// Forgets which scene version is on the GPU, so the next upload writes.
    pub fn forget_upload(&mut self) {
        self.version = None;
        self.written = None;
        self.drawn = None;
    }

    /// Takes the scene's instance arrays, unless this version is already held; they go
    /// to the GPU with each new view: the triads and bodies split by their size on
    /// screen, the segments with their paths' short runs joined.
    pub fn upload(&mut self, device: &wgpu::Device, _queue: &wgpu::Queue, scene: &SceneData) {
        self.scene_radius = scene.radius();
        if self.version == Some(scene.version) {
            return;
        }
        self.version = Some(scene.version);
        // More than the device's largest buffer is cut off rather than failing.
        let most = (device.limits().max_buffer_size / MESH_STRIDE).saturating_sub(1) as usize;
        self.triad_data.clear();
        self.triad_data
            .extend_from_slice(&scene.triads[..scene.triads.len().min(most)]);
        self.body_data.clear();
        self.body_data
            .extend_from_slice(&scene.bodies[..scene.bodies.len().min(most)]);
        self.marker_data.clear();
        self.marker_data
            .extend_from_slice(&scene.markers[..scene.markers.len().min(most)]);
        let most = (device.limits().max_storage_buffer_binding_size / SEGMENT_STRIDE) as usize;
        self.segment_data.clear();
        self.segment_data
            .extend_from_slice(&scene.segments[..scene.segments.len().min(most)]);
        self.samples = samples_for(
            self.triad_data.len() + self.body_data.len() + self.marker_data.len(),
            self.sample_count,
        );
        self.counts = DrawCounts {
            segments: self.segment_data.len() as u32,
            triads: self.triad_data.len() as u32,
            bodies: self.body_data.len() as u32,
            markers: self.marker_data.len() as u32,
        };
    }

    /// Sets (or clears) the playback highlight: one triad and one body drawn after the
    /// scene's, always as meshes.
    pub fn set_highlight(
        &mut self,
        _queue: &wgpu::Queue,
        highlight: Option<(MeshInstance, MeshInstance)>,
    ) {
        self.highlight = highlight;
    }

    /// Splits the triads and bodies by their size on `screen` and writes the parts.
    fn write_split(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, screen: &Screen) {
        self.split.build(
            screen,
            [
                (Shape::Triad, &self.triad_data),
                (Shape::Body, &self.body_data),
                (Shape::Marker, &self.marker_data),
            ],
        );
        self.split.join(screen, &self.segment_data);
        if let Some((triad, body)) = self.highlight {
            self.split.triads.push(triad);
            self.split.bodies.push(body);
        }
        let thin = self.thin.write(
            device,
            queue,
            bytemuck::cast_slice(&self.split.thin),
            SEGMENT_STRIDE,
        );
        self.thin_count = thin;
        self.drawn_counts = DetailCounts {
            triad_meshes: self.triads.write(
                device,
                queue,
                bytemuck::cast_slice(&self.split.triads),
                MESH_STRIDE,
            ),
            body_meshes: self.bodies.write(
                device,
                queue,
                bytemuck::cast_slice(&self.split.bodies),
                MESH_STRIDE,
            ),
            marker_meshes: self.markers.write(
                device,
                queue,
                bytemuck::cast_slice(&self.split.markers),
                MESH_STRIDE,
            ),
            lines: self.lines.write(
                device,
                queue,
                bytemuck::cast_slice(&self.split.lines),
                SEGMENT_STRIDE,
            ) + thin,
            segments: self.segments.write(
                device,
                queue,
                bytemuck::cast_slice(&self.split.segments),
                SEGMENT_STRIDE,
            ),
        };
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: [u32; 2], samples: u32) {
        let fits = |t: &Option<Targets>| {
            t.as_ref()
                .is_some_and(|t| t.size == size && t.samples == samples)
        };
        if fits(&self.targets) {
            return;
        }
        self.drawn = None;
        if fits(&self.spare_targets) {
            std::mem::swap(&mut self.targets, &mut self.spare_targets);
            return;
        }
        let colour = texture(
            device,
            "scene colour",
            size,
            SCENE_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let msaa = (samples > 1).then(|| {
            texture(
                device,
                "scene msaa",
                size,
                SCENE_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            )
            .create_view(&Default::default())
        });
        let depth = texture(
            device,
            "scene depth",
            size,
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&Default::default());
        let colour_view = colour.create_view(&Default::default());
        self.spare_targets = self.targets.take().filter(|t| t.size == size);
        self.targets = Some(Targets {
            size,
            samples,
            msaa,
            colour,
            colour_view,
            depth,
            composite: None,
        });
    }

    /// Writes the instance buffers and the frame uniform for `camera` over a viewport of
    /// `size` pixels, unless they hold that view already.
    /// The view `camera` gives of the scene held over a viewport of `size` pixels.
    fn view(&self, camera: &OrbitCamera, size: [u32; 2]) -> View {
        View {
            version: self.version,
            camera: *camera,
            size,
            highlight: self.highlight,
        }
    }

    /// Writes the instance buffers and the frame uniform for `view`, unless they hold
    /// it already.
    fn write_view(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, view: View) {
        if self.written.as_ref() == Some(&view) {
            return;
        }
        let (camera, size) = (view.camera, view.size);
        self.written = Some(view);
        let aspect = size[0] as f32 / size[1] as f32;
        let projection = camera.projection(aspect, self.scene_radius);
        let view_proj = projection * camera.view();
        self.write_split(
            device,
            queue,
            &Screen::new(view_proj, projection.y_axis.y, size),
        );
        // light from over the viewer's shoulder
        let light = ((camera.eye() - camera.target).normalize_or_zero()
            + camera.up.up_vec3() * 0.8)
            .normalize_or_zero();
        let mut uniform: FrameUniform = [0.0; 24];
        uniform[..16].copy_from_slice(&view_proj.to_cols_array());
        uniform[16..19].copy_from_slice(&light.to_array());
        uniform[20] = size[0] as f32;
        uniform[21] = size[1] as f32;
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::cast_slice(&uniform));
    }

    /// Encodes the scene pass into `encoder`, drawing into the offscreen target of
    /// `size` pixels seen by `camera`; [`paint`](Self::paint) then composites it. Call
    /// [`upload`](Self::upload) first. A frame like the last one is not drawn again:
    /// egui repaints for every hover in the panel, and a large scene on a software
    /// rasteriser takes long to draw.
    ///
    /// While the camera is `moving` the scene is drawn with one sample a pixel: 4x
    /// MSAA halves a software rasteriser's frame rate, and the frame after the camera
    /// stops is drawn with it again.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        camera: &OrbitCamera,
        size: [u32; 2],
        moving: bool,
    ) {
        let size = [size[0].max(1), size[1].max(1)];
        let samples = self.frame_samples(moving);
        self.last_samples = Some(samples);
        self.ensure_targets(device, size, samples);
        let view = self.view(camera, size);
        let drawn = Drawn {
            view: view.clone(),
            samples,
        };
        if self.drawn.as_ref() == Some(&drawn) {
            return;
        }
        self.write_view(device, queue, view);
        self.drawn = Some(drawn);

        let Some(targets) = &self.targets else { return };
        let [r, g, b, a] = BACKGROUND;
        // An MSAA frame stays unresolved: the composite averages its samples, and
        // [`read_pixels`](Self::read_pixels) resolves it when asked.
        let colour = targets.msaa.as_ref().unwrap_or(&targets.colour_view);
        let mut pass = clearing_pass(
            encoder,
            "scene",
            colour,
            wgpu::Color { r, g, b, a },
            &targets.depth,
        );
        if let Some(pipelines) = self.pipelines.iter().find(|p| p.samples == samples) {
            self.draw_scene(&mut pass, pipelines);
        }
    }

    /// Encodes the scene's draws into `pass`: one per kind of thing, the scene's
    /// segments, those standing in for small meshes, the triad, body and marker meshes.
    fn draw_scene(&self, pass: &mut wgpu::RenderPass<'_>, pipelines: &ScenePipelines) {
        pass.set_bind_group(0, &self.frame_bind_group, &[]);
        let counts = self.drawn_counts;
        // Segments are not instanced: each is six vertices of one draw, its data read
        // by vertex index. lavapipe runs its vertex pipeline once per instance, with a
        // call and an allocation each (a third of the main thread's malloc at 10^4).
        pass.set_pipeline(&pipelines.segment);
        for (instances, count) in [
            (&self.segments, counts.segments),
            (&self.lines, counts.lines - self.thin_count),
        ] {
            if count > 0
                && let Some(group) = instances.bind_group()
            {
                pass.set_bind_group(1, group, &[]);
                pass.draw(0..6 * count, 0..1);
            }
        }
        let thin = self.thin_count;
        if thin > 0
            && let Some(group) = self.thin.bind_group()
        {
            pass.set_pipeline(&pipelines.thin);
            pass.set_bind_group(1, group, &[]);
            pass.draw(0..2 * thin, 0..1);
        }
        pass.set_pipeline(&pipelines.mesh);
        for (mesh, instances, count) in [
            (&self.triad_mesh, &self.triads, counts.triad_meshes),
            (&self.body_mesh, &self.bodies, counts.body_meshes),
            (&self.marker_mesh, &self.markers, counts.marker_meshes),
        ] {
            if count == 0 {
                continue;
            }
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_vertex_buffer(1, instances.buffer.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, 0..count);
        }
    }

    /// Prepares [`paint`](Self::paint) to draw the scene seen by `camera` straight into
    /// egui's pass, over its viewport of `size` pixels: a pass of `format` with a
    /// [`DEPTH_FORMAT`] depth attachment cleared to 1 and one sample a pixel (eframe's
    /// window, see `window.rs`). Call [`upload`](Self::upload) first.
    ///
    /// This is how a frame of one sample is drawn in the window. The pixels are those
    /// of [`render`](Self::render) and its composite, without the offscreen texture:
    /// on a software rasteriser that saves clearing it and copying it, and the wait
    /// between its pass and egui's, which reads it.
    pub fn prepare_direct(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        camera: &OrbitCamera,
        size: [u32; 2],
        format: wgpu::TextureFormat,
        underlay: Underlay,
    ) {
        let size = [size[0].max(1), size[1].max(1)];
        self.last_samples = Some(1);
        self.write_view(device, queue, self.view(camera, size));
        let index = match self.direct.iter().position(|d| d.format == format) {
            Some(index) => index,
            None => {
                let pipelines = ScenePipelines::new(
                    device,
                    &self.shader,
                    &self.layout,
                    &self.segment_layout,
                    format,
                    1,
                );
                let fill = fill_pipeline(device, &self.shader, &self.layout, format);
                self.direct.push(Direct {
                    format,
                    pipelines,
                    fill,
                });
                self.direct.len() - 1
            }
        };
        self.paint = Some(Paint::Direct {
            index,
            fill: underlay == Underlay::Fill,
        });
    }

    /// Prepares [`paint`](Self::paint) to composite the last [`render`](Self::render)
    /// into a pass of `format` (egui's target) with a depth buffer of `depth`, if any.
    pub fn prepare_composite(
        &mut self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        depth: Option<wgpu::TextureFormat>,
    ) {
        self.paint = None;
        let Some(targets) = &mut self.targets else {
            return;
        };
        let samples = targets.samples;
        let index = match self
            .composites
            .iter()
            .position(|c| c.format == format && c.depth == depth && c.samples == samples)
        {
            Some(index) => index,
            None => {
                self.composites
                    .push(Composite::new(device, format, depth, samples));
                self.composites.len() - 1
            }
        };
        if self.composite != Some(index) {
            self.composite = Some(index);
            targets.composite = None;
        }
        if targets.composite.is_none() {
            // the MSAA texture itself when there is one: the composite resolves it
            let (binding, view) = match &targets.msaa {
                Some(msaa) => (1, msaa),
                None => (0, &targets.colour_view),
            };
            targets.composite = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("composite"),
                layout: &self.composites[index].layout,
                entries: &[wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(view),
                }],
            }));
        }
        self.paint = Some(Paint::Composite(index));
    }

    /// Draws the scene over the pass's viewport (set by egui to the view's rectangle),
    /// as the last [`prepare_composite`](Self::prepare_composite) or
    /// [`prepare_direct`](Self::prepare_direct) made ready.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        match self.paint {
            Some(Paint::Direct { index, fill }) => {
                let direct = &self.direct[index];
                if fill {
                    pass.set_pipeline(&direct.fill);
                    pass.set_bind_group(0, &self.frame_bind_group, &[]);
                    pass.draw(0..3, 0..1);
                }
                self.draw_scene(pass, &direct.pipelines);
            }
            Some(Paint::Composite(index)) => {
                let Some(Targets {
                    composite: Some(bind_group),
                    ..
                }) = &self.targets
                else {
                    return;
                };
                pass.set_pipeline(&self.composites[index].pipeline);
                pass.set_bind_group(0, bind_group, &[]);
                pass.draw(0..3, 0..1);
            }
            None => {}
        }
    }

    /// Reads the last rendered frame back as RGBA rows, top row first.
    ///
    /// # Errors
    /// [`GpuProblem`]: nothing rendered yet, or the GPU failed to hand the frame back.
    pub fn read_pixels(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<image::RgbaImage, GpuProblem> {
        let targets = self.targets.as_ref().ok_or(GpuProblem::NothingRendered)?;
        let mut encoder = device.create_command_encoder(&Default::default());
        if let Some(msaa) = &targets.msaa {
            // an empty pass that resolves the samples into the single-sample texture
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("resolve"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: msaa,
                    depth_slice: None,
                    resolve_target: Some(&targets.colour_view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        }
        read_texture(device, queue, encoder, &targets.colour)
    }
}

/// Reads `texture` (8-bit RGBA, one sample) back as rows, top row first, after the
/// commands already in `encoder`.
///
/// # Errors
/// [`GpuProblem`]: the GPU failed to hand the texture back.
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> Result<image::RgbaImage, GpuProblem> {
    let (width, height) = (texture.width(), texture.height());
    let unpadded = width as usize * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
    let padded = unpadded.div_ceil(align) * align;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: (padded * height as usize) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: None,
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    let submission = queue.submit([encoder.finish()]);
    let (send, receive) = mpsc::channel();
    buffer
        .slice(..)
        .map_async(wgpu::MapMode::Read, move |r| drop(send.send(r)));
    device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: Some(READBACK_TIMEOUT),
        })
        .map_err(|e| GpuProblem::Wait(e.to_string()))?;
    receive
        .recv()
        .map_err(|e| GpuProblem::Readback(e.to_string()))?
        .map_err(|e| GpuProblem::Readback(e.to_string()))?;
    let data = {
        let view = buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| GpuProblem::Readback(e.to_string()))?;
        view.chunks_exact(padded)
            .flat_map(|row| &row[..unpadded])
            .copied()
            .collect::<Vec<u8>>()
    };
    buffer.unmap();
    image::RgbaImage::from_raw(width, height, data).ok_or(GpuProblem::WrongSize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_scenes_are_drawn_with_one_sample() {
        assert_eq!(samples_for(0, 4), 4);
        assert_eq!(samples_for(DENSE, 4), 4);
        assert_eq!(samples_for(DENSE + 1, 4), 1);
        assert_eq!(samples_for(10, 1), 1);
    }
}
