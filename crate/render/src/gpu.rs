//! The wgpu state, created once per canvas: device, queue, surface, one
//! pipeline, a static buffer for the terrain and a dynamic one for the
//! moving parts. A frame writes the dynamic buffer and the two view
//! uniforms, then records one render pass with one viewport per view.

use super::camera::{terrain_box, viewports, CameraPose, Layout, TopPan, TopView, Viewport};
use super::mesh::{
    colour, crosses, dynamic_mesh, failure_marks, ghost_mesh, terrain_mesh, MeshBuilder, Selection, VERTEX_BYTES,
};
use super::snapshot::Snapshot;
use glam::{Mat4, Vec2, Vec3};
use sttw_core::terrain::Terrain;
use wgpu::util::DeviceExt;

/// Vertices the dynamic buffer holds (bike, trail, grid).
const DYNAMIC_CAPACITY: usize = 64 * 1024;
/// Half the size of an evaluation's failure cross, m: visible in the top
/// view of a 100 m runway.
const FAIL_MARK_HALF_M: f32 = 0.6;
/// Bytes of one view's uniform block (padded).
const UNIFORM_BYTES: u64 = 256;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;
const SKY: wgpu::Color = wgpu::Color { r: 0.52, g: 0.66, b: 0.80, a: 1.0 };

/// Which browser API draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    WebGpu,
    WebGl2,
}

impl Backend {
    pub fn as_str(self) -> &'static str {
        match self {
            Backend::WebGpu => "webgpu",
            Backend::WebGl2 => "webgl2",
        }
    }
}

/// Per-frame choices of the page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameOptions {
    pub layout: Layout,
    pub show_grid: bool,
    /// Where the hand has put the top view (zoom, centre).
    pub top: TopPan,
    pub selection: Selection,
    /// The map box the top view fits, (min, max); `None`: the terrain's.
    /// The page holds the box across edits so the view does not jump.
    pub top_box: Option<(Vec2, Vec2)>,
}

impl Default for FrameOptions {
    fn default() -> Self {
        Self {
            layout: Layout::Split,
            show_grid: true,
            top: TopPan::default(),
            selection: Selection::None,
            top_box: None,
        }
    }
}

impl FrameOptions {
    /// The top view of `terrain` in `viewport` for these options (`focus`:
    /// the bike, which a zoom with no pan centres on).
    pub fn top_view(&self, terrain: &Terrain, viewport: Viewport, focus: Option<Vec2>) -> TopView {
        let (min, max) = self.top_box.unwrap_or_else(|| terrain_box(terrain));
        TopView::of_pan(min, max, terrain.max_surface_z_m() as f32, viewport, &self.top, focus)
    }
}

struct View {
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// Everything the renderer owns.
pub struct Gpu {
    pub backend: Backend,
    pub adapter_name: String,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    srgb: bool,
    pipeline: wgpu::RenderPipeline,
    depth: wgpu::TextureView,
    views: [View; 2],
    terrain_buffer: wgpu::Buffer,
    terrain_vertices: u32,
    /// Which terrain (and selection) the static buffer holds.
    terrain_key: Option<(u64, Selection)>,
    dynamic_buffer: wgpu::Buffer,
}

fn depth_view(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

impl Gpu {
    /// Sets up drawing into `canvas` with WebGPU (`webgpu`) or WebGL2.
    /// The surface is created before the adapter (WebGL2 needs it to pick one).
    pub async fn new(canvas: web_sys::HtmlCanvasElement, backend: Backend) -> Result<Self, String> {
        let (width, height) = (canvas.width().max(1), canvas.height().max(1));
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = match backend {
            Backend::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
            Backend::WebGl2 => wgpu::Backends::GL,
        };
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
            .map_err(|e| format!("cannot draw into the canvas with {}: {e}", backend.as_str()))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::default(),
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| format!("no {} adapter: {e}", backend.as_str()))?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("sttw"),
                required_features: wgpu::Features::empty(),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::MemoryUsage,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| format!("no {} device: {e}", backend.as_str()))?;
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or("the canvas offers no colour format")?;
        let mut config =
            surface.get_default_config(&adapter, width, height).ok_or("the canvas is not supported by the adapter")?;
        config.format = format;
        surface.configure(&device, &config);

        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view"),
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
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: VERTEX_BYTES,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let make_view = |label| {
            let uniform = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: UNIFORM_BYTES,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &layout,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
            });
            View { uniform, bind_group }
        };
        let views = [make_view("3d view"), make_view("top view")];
        let dynamic_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("moving parts"),
            size: DYNAMIC_CAPACITY as u64 * VERTEX_BYTES,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let terrain_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("terrain"),
            size: VERTEX_BYTES,
            usage: wgpu::BufferUsages::VERTEX,
            mapped_at_creation: false,
        });
        let depth = depth_view(&device, width, height);
        Ok(Self {
            backend,
            adapter_name: adapter.get_info().name,
            surface,
            srgb: format.is_srgb(),
            device,
            queue,
            config,
            pipeline,
            depth,
            views,
            terrain_buffer,
            terrain_vertices: 0,
            terrain_key: None,
            dynamic_buffer,
        })
    }

    /// Follows a canvas resize (pixels).
    pub fn resize(&mut self, width: u32, height: u32) {
        let (width, height) = (width.max(1), height.max(1));
        if (width, height) == (self.config.width, self.config.height) {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.device, &self.config);
        self.depth = depth_view(&self.device, width, height);
    }

    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// The top view for these options on this canvas, if shown.
    pub fn top_view(&self, terrain: &Terrain, opts: &FrameOptions, focus: Option<Vec2>) -> Option<TopView> {
        let (_, top) = viewports(opts.layout, self.config.width as f32, self.config.height as f32);
        top.map(|vp| opts.top_view(terrain, vp, focus))
    }

    fn write_view(&self, view: usize, view_proj: Mat4) {
        let sun = Vec3::new(0.35, -0.45, 0.82).normalize();
        let mut block = [0f32; 24];
        block[..16].copy_from_slice(&view_proj.to_cols_array());
        block[16..19].copy_from_slice(&sun.to_array());
        block[20] = if self.srgb { 1.0 } else { 0.0 };
        self.queue.write_buffer(&self.views[view].uniform, 0, bytemuck::cast_slice(&block[..]));
    }

    /// Draws one frame, the 3D view from `camera`. `terrain_generation`
    /// changes whenever the terrain does; `ghost` is a second controller's
    /// scene and trail.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        terrain: &Terrain,
        terrain_generation: u64,
        snap: &Snapshot,
        trail: &[Vec3],
        plan: &[Vec3],
        ghost: Option<(&Snapshot, &[Vec3])>,
        marks: &[Vec3],
        step_marks: &[Vec3],
        camera: &CameraPose,
        opts: &FrameOptions,
    ) -> Result<(), String> {
        let key = (terrain_generation, opts.selection);
        if self.terrain_key != Some(key) {
            let mesh = terrain_mesh(terrain, opts.selection);
            self.terrain_buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("terrain"),
                contents: bytemuck::cast_slice(&mesh.vertices[..]),
                usage: wgpu::BufferUsages::VERTEX,
            });
            self.terrain_vertices = mesh.len() as u32;
            self.terrain_key = Some(key);
        }
        let mut moving: MeshBuilder = dynamic_mesh(snap, trail, plan, opts.show_grid);
        if let Some((g, g_trail)) = ghost {
            ghost_mesh(&mut moving, g, g_trail);
        }
        failure_marks(&mut moving, marks, FAIL_MARK_HALF_M);
        crosses(&mut moving, step_marks, FAIL_MARK_HALF_M, colour::STEP_MARK);
        moving.vertices.truncate(DYNAMIC_CAPACITY);
        self.queue.write_buffer(&self.dynamic_buffer, 0, bytemuck::cast_slice(&moving.vertices[..]));
        let moving_vertices = moving.len() as u32;

        let (w, h) = (self.config.width as f32, self.config.height as f32);
        let (main, top) = viewports(opts.layout, w, h);
        if let Some(vp) = main {
            self.write_view(0, camera.view_proj(vp.aspect()));
        }
        let focus = Some(Vec2::new(snap.bike.rear_contact.x, snap.bike.rear_contact.y));
        if let Some(vp) = top {
            self.write_view(1, opts.top_view(terrain, vp, focus).view_proj());
        }

        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let target = frame.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(SKY), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            for (i, vp) in [main, top].into_iter().enumerate() {
                let Some(vp) = vp else { continue };
                pass.set_viewport(vp.x, vp.y, vp.w, vp.h, 0.0, 1.0);
                pass.set_bind_group(0, &self.views[i].bind_group, &[]);
                pass.set_vertex_buffer(0, self.terrain_buffer.slice(..));
                pass.draw(0..self.terrain_vertices, 0..1);
                if moving_vertices > 0 {
                    pass.set_vertex_buffer(0, self.dynamic_buffer.slice(..));
                    pass.draw(0..moving_vertices, 0..1);
                }
            }
        }
        self.queue.submit(Some(encoder.finish()));
        self.queue.present(frame);
        Ok(())
    }
}
