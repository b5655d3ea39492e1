//! Off-screen frames with the overlay: the [`SceneRenderer`] draws the scene into a texture,
//! then egui-wgpu draws the [`overlay`](super::overlay) over it on the same device, and the
//! frame is read back as RGBA bytes. The overlay is the window's code ([`overlay::paint`]), in
//! egui's gamma-space blending as in the window; the scene underneath is byte for byte what
//! [`FrameRenderer`](super::FrameRenderer) gives.

use super::gpu::{GpuContext, RenderError, SCENE_FORMAT, SceneRenderer};
use super::offscreen::Offscreen;
use super::overlay::{self, Hud, HudLevel};
use super::scene::Scene;
use super::timestamps::PassTimer;
use crate::profile::{FrameTimes, Part, Stopwatch};

/// Frame height (px) at which the overlay is drawn at one pixel per point; taller frames
/// scale it up (a 1080p frame looks like the 720p one), shorter ones down to half.
pub const HUD_REFERENCE_HEIGHT: f32 = 720.0;

/// The overlay's pixels per point on a frame `height` pixels high.
pub fn hud_pixels_per_point(height: u32) -> f32 {
    (height as f32 / HUD_REFERENCE_HEIGHT).clamp(0.5, 4.0)
}

/// Scene + overlay frames of one size, reused frame after frame.
pub struct HudFrameRenderer {
    scene: SceneRenderer,
    egui: egui_wgpu::Renderer,
    ctx: egui::Context,
    target: Offscreen,
    placement: Option<overlay::Placement>,
    /// The scene and egui passes' GPU time, where the adapter has timestamp queries (used only
    /// while profiling).
    timer: Option<PassTimer>,
}

impl HudFrameRenderer {
    /// A `width`×`height` frame renderer on `gpu`'s device.
    pub fn new(gpu: &GpuContext, width: u32, height: u32) -> Result<Self, RenderError> {
        let target = Offscreen::new_with_srgb_view(&gpu.device, width, height)?;
        let ctx = egui::Context::default();
        ctx.set_theme(egui::Theme::Light);
        Ok(Self {
            scene: SceneRenderer::new(&gpu.device, SCENE_FORMAT),
            egui: egui_wgpu::Renderer::new(
                &gpu.device,
                target.format(),
                egui_wgpu::RendererOptions::PREDICTABLE,
            ),
            ctx,
            target,
            placement: None,
            timer: PassTimer::new(&gpu.device),
        })
    }

    /// Frame size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.target.size()
    }

    /// Where the last frame's overlay boxes went (points; None before a frame with an overlay).
    pub fn placement(&self) -> Option<&overlay::Placement> {
        self.placement.as_ref()
    }

    /// The egui context the overlay is laid out in (e.g. to add fonts to it).
    pub fn context(&self) -> &egui::Context {
        &self.ctx
    }

    /// Draw `scene`, then the overlay of `hud` at `level` (none: the scene alone), and read
    /// the frame back as tightly packed RGBA bytes (sRGB, row 0 on top). With `times`, each
    /// part's time is added to it (the scene's tessellation and recording to its scene part,
    /// the overlay's egui run to its layout part, and so on; the passes' GPU time from
    /// timestamp queries where the adapter has them).
    pub fn render(
        &mut self,
        gpu: &GpuContext,
        scene: &Scene,
        hud: Option<&Hud>,
        level: HudLevel,
        mut times: Option<&mut FrameTimes>,
    ) -> Result<Vec<u8>, RenderError> {
        let mut clock = Stopwatch::start();
        let (w, h) = self.target.size();
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("hud frame"),
            });
        // Timestamps only while profiling.
        let mut timer = self.timer.as_mut().filter(|_| times.is_some());
        if let Some(t) = timer.as_deref_mut() {
            t.mark(&mut encoder);
        }
        self.scene.draw(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            self.target.srgb_view(),
            (w, h),
            scene,
        );
        if let Some(t) = timer.as_deref_mut() {
            t.mark(&mut encoder);
        }
        if let Some(t) = times.as_deref_mut() {
            clock.lap(t, Part::Scene);
        }
        self.placement = None;
        let Some(hud) = hud.filter(|_| level != HudLevel::None) else {
            let timed = timer.as_deref_mut().is_some_and(|t| t.finish(&mut encoder));
            let rgba = self
                .target
                .submit_and_read(&gpu.device, &gpu.queue, encoder, Vec::new());
            if let Some(t) = times {
                if let Some(timer) = timer.filter(|_| timed) {
                    t.passes = timer.read(&gpu.device, &gpu.queue);
                }
                clock.lap(t, Part::Gpu);
            }
            return rgba;
        };
        let ppp = hud_pixels_per_point(h);
        let points = egui::vec2(w as f32 / ppp, h as f32 / ppp);
        let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, points);
        let mut input = egui::RawInput {
            screen_rect: Some(rect),
            time: Some(0.0),
            predicted_dt: 1.0 / 60.0,
            max_texture_side: Some(gpu.device.limits().max_texture_dimension_2d as usize),
            ..Default::default()
        };
        if let Some(vp) = input.viewports.get_mut(&egui::ViewportId::ROOT) {
            vp.native_pixels_per_point = Some(ppp);
        }
        let mut placement = None;
        let mut output = self.ctx.run_ui(input, |ui| {
            let painter = egui::Painter::new(
                ui.ctx().clone(),
                egui::LayerId::new(egui::Order::Foreground, egui::Id::unique("hud")),
                rect,
            );
            placement = Some(overlay::paint(&painter, rect, hud, level, None));
        });
        self.placement = placement;
        let deltas = [std::mem::take(&mut output.textures_delta)];
        if let Some(t) = times.as_deref_mut() {
            clock.lap(t, Part::Layout);
        }
        self.target.draw_egui_and_read(
            gpu,
            &mut self.egui,
            &self.ctx,
            encoder,
            wgpu::LoadOp::Load,
            &deltas,
            output,
            times,
            timer,
        )
    }
}
