//! The paper's figures, drawn with egui_plot (axes, ticks, grid) and egui shapes (the series)
//! from recorded [`Trace`]s.
//!
//! The same figure code serves the live UI ([`show_figure`] inside any `egui::Ui`), PNG export
//! ([`FigureRenderer`]: egui → egui-wgpu off-screen, at any size and DPI) and SVG export
//! ([`svg`]: the same egui shapes written as SVG elements). Every figure overlays all traces in
//! one colour per controller, marks the task switches, labels each panel's axis with its unit,
//! has a title and a legend of line samples above the axes. [`export`] writes them to files.

use egui::Color32;

use crate::render::{GpuContext, Offscreen, RenderError, encode_png};
use crate::sim::run::trace::Trace;

pub mod catalog;
mod content;
mod decimate;
pub mod draw;
pub mod export;
pub mod svg;
pub mod ticks;
pub mod training;

pub use catalog::{Figure, TRANSIENT_S, controller_colour, trace_colour};
pub use content::switch_times;
pub use ticks::{dense_grid_spacer, nice_grid_spacer, tick_label};

/// At most this many points per line (longer traces are strided, keeping the last sample).
const MAX_POINTS: usize = 4000;
/// The same for the small live plots (a few hundred pixels wide).
const COMPACT_POINTS: usize = 300;

/// Draw `fig` for `traces` into `ui` (title, legend, then the panels filling the rest). Works
/// in the live UI and off-screen alike.
pub fn show_figure(ui: &mut egui::Ui, fig: Figure, traces: &[&Trace]) {
    ui.vertical_centered(|ui| {
        ui.heading(fig.title());
    });
    let layout = content::layout(fig, traces, MAX_POINTS, false);
    draw::show_layout(ui, fig.stem(), &layout, false, false);
}

/// The layout of `fig` for the live plot grid (fewer points, the transient kept in the panel):
/// what [`show_figure_compact`] draws, for the grid to size its cells by.
pub fn compact_layout(fig: Figure, traces: &[&Trace]) -> draw::Layout {
    content::layout(fig, traces, COMPACT_POINTS, true)
}

/// [`show_figure`] with a small title and no legend, for the live plot grid: `layout` from
/// [`compact_layout`], its panels stacked as laid out or, with `one_row`, side by side (a short
/// wide cell). The panels' data areas on screen.
pub fn show_figure_compact(
    ui: &mut egui::Ui,
    fig: Figure,
    layout: &draw::Layout,
    one_row: bool,
) -> Vec<egui::Rect> {
    ui.vertical_centered(|ui| {
        ui.label(egui::RichText::new(fig.title()).strong());
    });
    draw::show_layout(ui, fig.stem(), layout, true, one_row)
}

/// Number of egui passes run before the last one is rendered (layout and fonts settle).
pub const FIGURE_PASSES: usize = 3;

/// Off-screen figure renderer: an egui-wgpu renderer (predictable options) and a target,
/// reused between figures of the same size.
pub struct FigureRenderer {
    renderer: egui_wgpu::Renderer,
    target: Option<Offscreen>,
}

/// Format of figure images (egui blends in gamma space, so a non-sRGB target).
pub const FIGURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

impl FigureRenderer {
    /// A figure renderer on `gpu`'s device.
    pub fn new(gpu: &GpuContext) -> Self {
        Self {
            renderer: egui_wgpu::Renderer::new(
                &gpu.device,
                FIGURE_FORMAT,
                egui_wgpu::RendererOptions::PREDICTABLE,
            ),
            target: None,
        }
    }

    /// Render `fig` for `traces` at `w`×`h` pixels into RGBA bytes (row 0 on top).
    ///
    /// A fresh egui context is used for each figure, so the output depends only on the inputs.
    pub fn render_rgba(
        &mut self,
        gpu: &GpuContext,
        fig: Figure,
        traces: &[&Trace],
        w: u32,
        h: u32,
    ) -> Result<Vec<u8>, RenderError> {
        self.render_ui_rgba(gpu, w, h, &|ui| show_figure(ui, fig, traces))
    }

    /// [`Self::render_rgba`] at `ppp` pixels per point.
    pub fn render_rgba_scaled(
        &mut self,
        gpu: &GpuContext,
        fig: Figure,
        traces: &[&Trace],
        (w, h): (u32, u32),
        ppp: f32,
    ) -> Result<Vec<u8>, RenderError> {
        self.render_ui_rgba_scaled(gpu, w, h, ppp, &|ui| show_figure(ui, fig, traces))
    }

    /// Render whatever `draw` puts in a white panel at `w`×`h` pixels into RGBA bytes (row 0
    /// on top), with a fresh egui context.
    pub fn render_ui_rgba(
        &mut self,
        gpu: &GpuContext,
        w: u32,
        h: u32,
        draw: &dyn Fn(&mut egui::Ui),
    ) -> Result<Vec<u8>, RenderError> {
        self.render_ui_rgba_scaled(gpu, w, h, 1.0, draw)
    }

    /// [`Self::render_ui_rgba`] at `ppp` pixels per point (text and lines scale with it:
    /// `ppp` = DPI / 96 for a figure meant for print).
    pub fn render_ui_rgba_scaled(
        &mut self,
        gpu: &GpuContext,
        w: u32,
        h: u32,
        ppp: f32,
        draw: &dyn Fn(&mut egui::Ui),
    ) -> Result<Vec<u8>, RenderError> {
        if self.target.as_ref().is_none_or(|t| t.size() != (w, h)) {
            self.target = Some(Offscreen::new(&gpu.device, w, h, FIGURE_FORMAT)?);
        }
        let Some(target) = &self.target else {
            return Err(RenderError::Readback("no figure target".into()));
        };
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let (ctx, deltas, output) = run_passes((w, h), ppp, max_side, draw);

        let encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("figure"),
            });
        target.draw_egui_and_read(
            gpu,
            &mut self.renderer,
            &ctx,
            encoder,
            wgpu::LoadOp::Clear(wgpu::Color::WHITE),
            &deltas,
            output,
            None,
            None,
        )
    }

    /// Render `fig` for `traces` at `w`×`h` pixels into PNG bytes.
    pub fn render_png(
        &mut self,
        gpu: &GpuContext,
        fig: Figure,
        traces: &[&Trace],
        w: u32,
        h: u32,
    ) -> Result<Vec<u8>, RenderError> {
        let rgba = self.render_rgba(gpu, fig, traces, w, h)?;
        encode_png(w, h, &rgba)
    }
}

/// Run the egui passes of a figure: `draw` on a white page of `w`×`h` pixels at `ppp` pixels
/// per point (a fresh context, so the output depends only on the inputs); the context, every
/// pass's texture changes and the last pass's output. No GPU: the SVG backend uses it alone.
pub fn run_passes(
    (w, h): (u32, u32),
    ppp: f32,
    max_texture_side: usize,
    draw: &dyn Fn(&mut egui::Ui),
) -> (egui::Context, Vec<egui::TexturesDelta>, egui::FullOutput) {
    let ctx = egui::Context::default();
    ctx.set_theme(egui::Theme::Light);
    // The UI's fonts, math fallback included (‖ζ1‖/κ1, ε̂_B).
    crate::ui::fonts::install(&ctx);
    let screen =
        egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w as f32 / ppp, h as f32 / ppp));
    let mut deltas = Vec::new();
    let mut output = egui::FullOutput::default();
    for _ in 0..FIGURE_PASSES {
        let mut input = egui::RawInput {
            screen_rect: Some(screen),
            time: Some(0.0),
            predicted_dt: 1.0 / 60.0,
            max_texture_side: Some(max_texture_side),
            ..Default::default()
        };
        input.viewports.insert(
            egui::ViewportId::ROOT,
            egui::ViewportInfo {
                native_pixels_per_point: Some(ppp),
                ..Default::default()
            },
        );
        let out = ctx.run_ui(input, |ui| {
            egui::CentralPanel::default()
                .frame(
                    egui::Frame::new()
                        .fill(Color32::WHITE)
                        .inner_margin(egui::Margin::same(8)),
                )
                .show(ui, draw);
        });
        deltas.push(out.textures_delta.clone());
        output = out;
    }
    (ctx, deltas, output)
}

/// Render one figure to PNG bytes off-screen (creates a [`FigureRenderer`]; keep one around
/// when exporting many figures).
pub fn render_figure_png(
    ctx: &GpuContext,
    fig: Figure,
    traces: &[&Trace],
    w: u32,
    h: u32,
) -> Result<Vec<u8>, RenderError> {
    FigureRenderer::new(ctx).render_png(ctx, fig, traces, w, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_are_unique_and_round_trip() {
        for f in Figure::ALL {
            assert_eq!(Figure::from_stem(f.stem()), Some(f));
        }
        assert_eq!(Figure::from_stem("nope"), None);
    }

    #[test]
    fn switch_times_merge() {
        let a = Trace {
            task_switches: vec![10.0, 20.0],
            ..Default::default()
        };
        let b = Trace {
            task_switches: vec![20.0, 5.0],
            ..Default::default()
        };
        assert_eq!(switch_times(&[&a, &b]), vec![5.0, 10.0, 20.0]);
    }
}
