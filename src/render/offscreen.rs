//! Off-screen rendering: the [`Offscreen`] target that reads frames back to RGBA bytes, the
//! [`FrameRenderer`] that bundles it with a [`SceneRenderer`], and PNG encoding and decoding.

use crate::profile::{FrameTimes, Part, Stopwatch};
use std::sync::mpsc;

use super::gpu::{
    GpuContext, RenderError, SCENE_FORMAT, SceneRenderer, encode_egui, upload_egui_textures,
};
use super::scene::Scene;
use super::timestamps::PassTimer;

/// An off-screen colour target of W×H with a readback buffer; reused frame after frame.
pub struct Offscreen {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    format: wgpu::TextureFormat,
    /// An `Rgba8UnormSrgb` view of an `Rgba8Unorm` target ([`Offscreen::new_with_srgb_view`]).
    srgb_view: Option<wgpu::TextureView>,
}

impl Offscreen {
    /// A `width`×`height` target of `format` (4 bytes per pixel formats only, e.g.
    /// [`SCENE_FORMAT`] or `Rgba8Unorm`).
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        Self::create(device, width, height, format, &[])
    }

    /// A `width`×`height` `Rgba8Unorm` target with a second, `Rgba8UnormSrgb` view of the same
    /// bytes: the scene draws through [`Offscreen::srgb_view`] (as into [`SCENE_FORMAT`]) and
    /// egui over it through [`Offscreen::view`] (egui blends in gamma space, as in the window).
    pub fn new_with_srgb_view(
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let srgb = wgpu::TextureFormat::Rgba8UnormSrgb;
        let mut target = Self::create(
            device,
            width,
            height,
            wgpu::TextureFormat::Rgba8Unorm,
            &[srgb],
        )?;
        target.srgb_view = Some(target.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(srgb),
            ..Default::default()
        }));
        Ok(target)
    }

    fn create(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        view_formats: &[wgpu::TextureFormat],
    ) -> Result<Self, RenderError> {
        let max = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size { width, height, max });
        }
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats,
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Self {
            texture,
            view,
            readback,
            width,
            height,
            padded_row,
            format,
            srgb_view: None,
        })
    }

    /// Target size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Texture format.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// The view to draw into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// The sRGB view of a [`Offscreen::new_with_srgb_view`] target (else the one view).
    pub fn srgb_view(&self) -> &wgpu::TextureView {
        self.srgb_view.as_ref().unwrap_or(&self.view)
    }

    /// Draw egui's `output` onto this target after `load` and read it back: upload every pass's
    /// texture changes `deltas` first, record into `encoder` (which may already hold a scene
    /// pass), submit, read, then free the textures the passes released. With `times`, the
    /// texture uploads and tessellation, the recording and the submit, wait and readback are
    /// added to its tessellation, upload and GPU parts, and with `timer` (which marked the
    /// passes before egui's) the passes' GPU times to its [`FrameTimes::passes`]. The headless
    /// figures, overlay frames and window captures share it.
    #[expect(
        clippy::too_many_arguments,
        reason = "the egui context, renderer and output, the pass's encoder and load, and the \
                  profile's timers"
    )]
    pub fn draw_egui_and_read(
        &self,
        gpu: &GpuContext,
        renderer: &mut egui_wgpu::Renderer,
        ctx: &egui::Context,
        mut encoder: wgpu::CommandEncoder,
        load: wgpu::LoadOp<wgpu::Color>,
        deltas: &[egui::TexturesDelta],
        output: egui::FullOutput,
        mut times: Option<&mut FrameTimes>,
        mut timer: Option<&mut PassTimer>,
    ) -> Result<Vec<u8>, RenderError> {
        let mut clock = Stopwatch::start();
        let mut lap = |times: &mut Option<&mut FrameTimes>, part| {
            if let Some(t) = times.as_deref_mut() {
                clock.lap(t, part);
            }
        };
        for d in deltas {
            upload_egui_textures(renderer, &gpu.device, &gpu.queue, d);
        }
        let ppp = output.pixels_per_point;
        let prims = ctx.tessellate(output.shapes, ppp);
        lap(&mut times, Part::Tessellate);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.width, self.height],
            pixels_per_point: ppp,
        };
        let user = encode_egui(
            renderer,
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            &self.view,
            load,
            &prims,
            &screen,
        );
        let timed = timer.as_deref_mut().is_some_and(|t| t.finish(&mut encoder));
        lap(&mut times, Part::Upload);
        let rgba = self.submit_and_read(&gpu.device, &gpu.queue, encoder, user)?;
        if let (Some(t), Some(timer)) = (times.as_deref_mut(), timer.filter(|_| timed)) {
            t.passes = timer.read(&gpu.device, &gpu.queue);
        }
        lap(&mut times, Part::Gpu);
        for d in deltas {
            #[expect(
                clippy::iter_over_hash_type,
                reason = "freeing textures does not depend on their order"
            )]
            for id in &d.free {
                renderer.free_texture(id);
            }
        }
        Ok(rgba)
    }

    /// Append the copy to the readback buffer to `encoder`, submit it (with `extra` command
    /// buffers first), wait, and return the image as tightly packed RGBA bytes (row 0 on top).
    pub fn submit_and_read(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mut encoder: wgpu::CommandEncoder,
        extra: Vec<wgpu::CommandBuffer>,
    ) -> Result<Vec<u8>, RenderError> {
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
        queue.submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        let slice = self.readback.slice(..);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let row = self.width as usize * 4;
        let mut out = Vec::with_capacity(row * self.height as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for r in data.chunks_exact(self.padded_row as usize) {
                out.extend_from_slice(&r[..row]);
            }
        }
        self.readback.unmap();
        Ok(out)
    }

    /// Draw `scene` with `renderer` into this target and read it back as RGBA bytes.
    pub fn render_scene(
        &self,
        gpu: &GpuContext,
        renderer: &mut SceneRenderer,
        scene: &Scene,
    ) -> Result<Vec<u8>, RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("scene frame"),
            });
        renderer.draw(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            &self.view,
            (self.width, self.height),
            scene,
        );
        self.submit_and_read(&gpu.device, &gpu.queue, encoder, Vec::new())
    }
}

/// A scene renderer bundled with its off-screen target: the simplest way to turn scenes into
/// RGBA frames (e.g. the CLI's `render` command, golden tests).
pub struct FrameRenderer {
    /// The scene renderer (format [`SCENE_FORMAT`]).
    pub renderer: SceneRenderer,
    /// The off-screen target frames are read back from.
    pub target: Offscreen,
}

impl FrameRenderer {
    /// A `width`×`height` frame renderer in [`SCENE_FORMAT`].
    pub fn new(gpu: &GpuContext, width: u32, height: u32) -> Result<Self, RenderError> {
        Ok(Self {
            renderer: SceneRenderer::new(&gpu.device, SCENE_FORMAT),
            target: Offscreen::new(&gpu.device, width, height, SCENE_FORMAT)?,
        })
    }

    /// Frame size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.target.size()
    }

    /// Render one scene to tightly packed RGBA bytes (sRGB, row 0 on top).
    pub fn render(&mut self, gpu: &GpuContext, scene: &Scene) -> Result<Vec<u8>, RenderError> {
        self.target.render_scene(gpu, &mut self.renderer, scene)
    }
}
