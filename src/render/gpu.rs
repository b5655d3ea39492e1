//! wgpu side of the renderer: a headless [`GpuContext`], the [`SceneRenderer`] (pipeline and
//! buffers); the off-screen target that reads frames back is [`super::offscreen`].
//!
//! The drawing ([`SceneRenderer::draw`]) takes any target view, so the same renderer serves a
//! window surface, a browser canvas or an [`Offscreen`](super::Offscreen) texture.

use bytemuck::{Pod, Zeroable};

use super::mesh::{Mesh, Vertex};
use super::scene::Scene;
use super::solid::solid_runs;
use super::tess::{tessellate, tessellate_magnifier};
use super::timestamps;

/// Format of [`Offscreen`](super::Offscreen) scene frames.
pub const SCENE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Errors of the renderer and the figure exporter.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No wgpu adapter: the message says what to install.
    #[error("{0}")]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("could not create a wgpu device on {adapter}: {source}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's reason.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// Reading a frame back from the GPU failed.
    #[error("frame readback failed: {0}")]
    Readback(String),
    /// A target size of zero or above the device's limit.
    #[error("invalid target size {width}x{height} (each side must be 1..={max})")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's maximum side.
        max: u32,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
}

/// Upload egui's new and changed textures (`delta.set`) to `renderer`. (Freeing `delta.free`
/// is the caller's, after the frame that still uses them is submitted.)
pub fn upload_egui_textures(
    renderer: &mut egui_wgpu::Renderer,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    delta: &egui::TexturesDelta,
) {
    // Order across ids does not matter; within an id the deltas are applied in order.
    #[expect(
        clippy::iter_over_hash_type,
        reason = "order across ids does not matter"
    )]
    for (id, images) in &delta.set {
        for image in images {
            renderer.update_texture(device, queue, *id, image);
        }
    }
}

/// Record egui's tessellated `prims` into `encoder`, drawn onto `view` after `load` (a clear
/// colour, or `Load` to draw over what is there).
/// Returns the renderer's own command buffers, to submit before `encoder`.
#[expect(
    clippy::too_many_arguments,
    reason = "egui-wgpu's render pass needs each of these; the window and the tests share it"
)]
pub fn encode_egui(
    renderer: &mut egui_wgpu::Renderer,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    prims: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
) -> Vec<wgpu::CommandBuffer> {
    // Solid-colour triangles on a pipeline that samples no texture: the same pixels.
    let prims = solid_runs(prims, screen.pixels_per_point);
    let user = renderer.update_buffers(device, queue, encoder, &prims, screen);
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        })
        .forget_lifetime();
    renderer.render(&mut pass, &prims, screen);
    user
}

/// The one-line message shown when no wgpu adapter exists (`detail` is wgpu's reason).
pub fn no_adapter_message(detail: &str) -> String {
    let detail = detail.replace(['\n', '\r'], " ");
    format!(
        "no GPU adapter found; for software rendering install Mesa's Vulkan driver: \
         apt-get install mesa-vulkan-drivers libvulkan1 (wgpu: {})",
        detail.trim()
    )
}

/// Instance, adapter, device and queue: one per process is plenty (share it).
pub struct GpuContext {
    /// The wgpu instance (keep it to create surfaces later).
    pub instance: wgpu::Instance,
    /// The adapter in use (lavapipe on machines without a GPU).
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.adapter_summary())
            .finish_non_exhaustive()
    }
}

impl GpuContext {
    /// A headless context (no window, no display). Any adapter is accepted, including a CPU
    /// one such as Mesa's lavapipe. Backends follow `WGPU_BACKEND` etc. from the environment.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new_headless() -> Result<Self, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::None,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter(no_adapter_message(&e.to_string())))?;
        Self::from_adapter(instance, adapter)
    }

    /// Create the device and queue on a chosen adapter.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn from_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<Self, RenderError> {
        pollster::block_on(Self::request(instance, adapter))
    }

    /// Create the device and queue on a chosen adapter (WebGL2-level limits, so the same code
    /// runs in the browser); async for the browser, where nothing may block.
    pub async fn request(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<Self, RenderError> {
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        // Timestamp queries for the profile's pass times, only where the adapter offers them.
        let features = if adapter.features().contains(timestamps::FEATURES) {
            timestamps::FEATURES
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("safe-lirl device"),
                required_features: features,
                required_limits: limits,
                ..Default::default()
            })
            .await
            .map_err(|source| RenderError::Device {
                adapter: adapter.get_info().name,
                source,
            })?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)" of the adapter, for logs and reports.
    pub fn adapter_summary(&self) -> String {
        adapter_summary(&self.adapter.get_info())
    }
}

/// "name (backend, device type)" of an adapter.
pub fn adapter_summary(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// The graphics API a backend is, by name (in the browser, `Gl` is WebGL2).
pub fn graphics_api(backend: wgpu::Backend) -> &'static str {
    match backend {
        wgpu::Backend::BrowserWebGpu => "WebGPU",
        wgpu::Backend::Gl if cfg!(target_arch = "wasm32") => "WebGL2",
        wgpu::Backend::Gl => "OpenGL",
        wgpu::Backend::Vulkan => "Vulkan",
        wgpu::Backend::Metal => "Metal",
        wgpu::Backend::Dx12 => "Direct3D 12",
        wgpu::Backend::Noop => "no-op",
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    encode_srgb: u32,
    _pad: [u32; 3],
}

/// Draws [`Scene`]s into any single-sample colour target of the format it was made for.
///
/// Edges are anti-aliased by the tessellation (one-pixel alpha fringes, see
/// [`super::tess`]), so no multisampling is needed: on a CPU rasteriser such as lavapipe,
/// 4× MSAA cost three times as much per frame. Keeps its vertex buffer (grown on demand) and
/// uniform buffer between frames.
pub struct SceneRenderer {
    format: wgpu::TextureFormat,
    pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// The magnifier inset's view (its own camera).
    inset_globals: wgpu::Buffer,
    inset_bind_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    vertex_capacity: u64,
    mesh: Mesh,
    inset_mesh: Mesh,
}

impl SceneRenderer {
    /// A renderer for targets of `format` (e.g. [`SCENE_FORMAT`] or a surface's format).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene globals layout"),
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
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene layout"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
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
        let uniforms = |label: &'static str| {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: std::mem::size_of::<Globals>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &bgl,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffer.as_entire_binding(),
                }],
            });
            (buffer, group)
        };
        let (globals, bind_group) = uniforms("scene globals");
        let (inset_globals, inset_bind_group) = uniforms("magnifier globals");
        let vertex_capacity = 64 * 1024;
        let vertices = Self::vertex_buffer(device, vertex_capacity);
        Self {
            format,
            pipeline,
            globals,
            bind_group,
            inset_globals,
            inset_bind_group,
            vertices,
            vertex_capacity,
            mesh: Mesh::new(),
            inset_mesh: Mesh::new(),
        }
    }

    fn vertex_buffer(device: &wgpu::Device, vertices: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene vertices"),
            size: vertices * std::mem::size_of::<Vertex>() as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// The target format this renderer draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Number of vertices of the last frame drawn, magnifier included (for diagnostics).
    pub fn last_vertex_count(&self) -> usize {
        self.mesh.vertices.len() + self.inset_mesh.vertices.len()
    }

    /// Record one frame of `scene` into `encoder`: clears `target_view` (a `size.0`×`size.1`
    /// single-sample view of [`Self::format`]) to the scene's background and draws into it. Uploads happen through `queue` before the encoder is submitted.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target_view: &wgpu::TextureView,
        size: (u32, u32),
        scene: &Scene,
    ) {
        self.draw_at(device, queue, encoder, target_view, (0, 0), size, scene);
    }

    /// [`Self::draw`] into the `size` rectangle at pixel `origin` of a larger `target_view`
    /// (the window's surface, under egui's pass): the whole target is cleared to the scene's
    /// background, and the scene is drawn inside the rectangle only (viewport and scissor).
    #[expect(
        clippy::too_many_arguments,
        reason = "the target, its rectangle and the scene are each needed; `draw` is the short form"
    )]
    pub fn draw_at(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target_view: &wgpu::TextureView,
        origin: (u32, u32),
        size: (u32, u32),
        scene: &Scene,
    ) {
        let (w, h) = (size.0.max(1), size.1.max(1));
        let (x0, y0) = origin;
        tessellate(&mut self.mesh, scene, w, h);
        let inset = tessellate_magnifier(&mut self.inset_mesh, scene, w, h);
        let n = self.mesh.vertices.len() as u64;
        let n_inset = self.inset_mesh.vertices.len() as u64;
        let stride = std::mem::size_of::<Vertex>() as u64;
        if n + n_inset > self.vertex_capacity {
            self.vertex_capacity = (n + n_inset).next_power_of_two();
            self.vertices = Self::vertex_buffer(device, self.vertex_capacity);
        }
        if n > 0 {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&self.mesh.vertices));
        }
        if n_inset > 0 {
            queue.write_buffer(
                &self.vertices,
                n * stride,
                bytemuck::cast_slice(&self.inset_mesh.vertices),
            );
        }
        let aspect = w as f32 / h as f32;
        let encode_srgb = u32::from(!self.format.is_srgb());
        let globals = Globals {
            view_proj: scene.camera.view_proj(aspect).to_cols_array_2d(),
            encode_srgb,
            _pad: [0; 3],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        if let Some(m) = &inset {
            let globals = Globals {
                view_proj: m.camera.view_proj(1.0).to_cols_array_2d(),
                encode_srgb,
                _pad: [0; 3],
            };
            queue.write_buffer(&self.inset_globals, 0, bytemuck::bytes_of(&globals));
        }

        let bg = scene.style.background.to_linear();
        let clear = if self.format.is_srgb() {
            bg
        } else {
            let c = scene.style.background.0;
            [
                f32::from(c[0]) / 255.0,
                f32::from(c[1]) / 255.0,
                f32::from(c[2]) / 255.0,
                f32::from(c[3]) / 255.0,
            ]
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: f64::from(clear[0]),
                        g: f64::from(clear[1]),
                        b: f64::from(clear[2]),
                        a: f64::from(clear[3]),
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        if n + n_inset > 0 {
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, self.vertices.slice(0..(n + n_inset) * stride));
        }
        pass.set_viewport(x0 as f32, y0 as f32, w as f32, h as f32, 0.0, 1.0);
        pass.set_scissor_rect(x0, y0, w, h);
        if n > 0 {
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.draw(0..n as u32, 0..1);
        }
        if let Some(m) = inset.filter(|_| n_inset > 0) {
            // The inset: its own camera in its own square (integer pixels inside the target).
            let side = m.side_px.min(w).min(h);
            let x = (m.min_px.x.max(0.0) as u32).min(w - side);
            let y = (m.min_px.y.max(0.0) as u32).min(h - side);
            let (x, y) = (x0 + x, y0 + y);
            pass.set_viewport(x as f32, y as f32, side as f32, side as f32, 0.0, 1.0);
            pass.set_scissor_rect(x, y, side, side);
            pass.set_bind_group(0, &self.inset_bind_group, &[]);
            pass.draw(n as u32..(n + n_inset) as u32, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_adapter_message_is_one_line_and_says_what_to_install() {
        let m = no_adapter_message("No suitable adapter\nfound");
        assert!(!m.contains('\n'));
        assert!(m.contains("apt-get install mesa-vulkan-drivers libvulkan1"));
        assert!(m.contains("No suitable adapter found"));
    }
}
