//! The whole window off-screen: [`ui::App`](crate::ui::App) driven headless through the same
//! egui code the window runs (panels, plots, the scene view with its overlay), drawn by
//! egui-wgpu into a texture on a shared device and read back (`render --ui`).

use crate::render::{GpuContext, Offscreen, RenderError};
use crate::ui::App;
use crate::ui::scene_view::SceneView;

/// egui passes per captured image: the first lays out (and sizes the scene view), the scene
/// is drawn into its texture, the later ones show it with the layout settled.
pub const UI_PASSES: usize = 3;

/// Format of captured window images (egui blends in gamma space, as on the window's surface).
const UI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Captures the app's whole window at one size, image after image.
pub struct UiCapture {
    ctx: egui::Context,
    renderer: egui_wgpu::Renderer,
    scene: SceneView,
    target: Offscreen,
}

impl UiCapture {
    /// A `width`×`height` capture (one pixel per point) on `gpu`'s device.
    pub fn new(gpu: &GpuContext, width: u32, height: u32) -> Result<Self, RenderError> {
        let ctx = egui::Context::default();
        // The light theme (a window follows the system's; an image should not depend on the
        // machine), no animation or cursor blink (each image is one instant).
        ctx.set_theme(egui::Theme::Light);
        ctx.all_styles_mut(|style| {
            style.animation_time = 0.0;
            style.visuals.text_cursor.blink = false;
        });
        Ok(Self {
            ctx,
            renderer: egui_wgpu::Renderer::new(
                &gpu.device,
                UI_FORMAT,
                egui_wgpu::RendererOptions::PREDICTABLE,
            ),
            scene: SceneView::new(&gpu.adapter, &gpu.device),
            target: Offscreen::new(&gpu.device, width, height, UI_FORMAT)?,
        })
    }

    /// The app's whole window now, as tightly packed RGBA bytes (row 0 on top).
    pub fn capture(&mut self, gpu: &GpuContext, app: &mut App) -> Result<Vec<u8>, RenderError> {
        let (w, h) = self.target.size();
        let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w as f32, h as f32));
        let mut deltas = Vec::new();
        let mut last = None;
        for _ in 0..UI_PASSES {
            let input = egui::RawInput {
                screen_rect: Some(rect),
                time: Some(0.0),
                predicted_dt: 1.0 / 60.0,
                max_texture_side: Some(gpu.device.limits().max_texture_dimension_2d as usize),
                ..Default::default()
            };
            let output = self.ctx.run_ui(input, |ui| app.ui(ui));
            let mut encoder = gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("ui capture scene"),
                });
            self.scene.update(
                &gpu.device,
                &gpu.queue,
                &mut encoder,
                &mut self.renderer,
                app,
                output.pixels_per_point,
            );
            gpu.queue.submit([encoder.finish()]);
            deltas.push(output.textures_delta.clone());
            last = Some(output);
        }
        let Some(output) = last else {
            return Err(RenderError::Readback("egui produced no output".into()));
        };
        let encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("ui capture"),
            });
        self.target.draw_egui_and_read(
            gpu,
            &mut self.renderer,
            &self.ctx,
            encoder,
            wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            &deltas,
            output,
            None,
            None,
        )
    }
}
