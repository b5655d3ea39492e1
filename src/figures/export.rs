//! Writing figures to files: size (pixels, or inches at a DPI), resolution and format (PNG with
//! its DPI in the pHYs chunk, or SVG from the same egui shapes), validated before any work.
//!
//! One egui point is 1/96 in: a figure at `dpi` is drawn at `dpi / 96` pixels per point, so
//! text and line widths keep their printed size (a 6×4 in figure at 300 dpi has 1800×1200
//! pixels and 576×384 points, whatever its DPI).

use std::path::{Path, PathBuf};

use super::{Figure, FigureRenderer, run_passes, show_figure, svg};
use crate::render::png::{PngOptions, encode_png_with};
use crate::render::{GpuContext, RenderError};
use crate::sim::run::trace::Trace;

/// Points per inch of the figure page (egui points as CSS pixels).
pub const POINTS_PER_INCH: f64 = 96.0;
/// Allowed resolutions (dots per inch).
pub const DPI_RANGE: (f64, f64) = (50.0, 1200.0);
/// Allowed sides in pixels.
pub const PIXEL_RANGE: (u32, u32) = (200, 10_000);
/// Allowed sides in inches.
pub const INCH_RANGE: (f64, f64) = (1.0, 40.0);
/// The smallest page in points (the layout of axes, ticks and legend needs room).
pub const MIN_POINTS: (f64, f64) = (240.0, 160.0);
/// The default figure: 960×640 px at 96 dpi (one pixel per point).
pub const DEFAULT_SIZE_PX: (u32, u32) = (960, 640);
/// The default resolution.
pub const DEFAULT_DPI: f64 = 96.0;

/// A figure size as given: inches or pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FigureSize {
    Inches(f64, f64),
    Pixels(u32, u32),
}

/// The file format of the figures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FigureFormat {
    #[default]
    Png,
    Svg,
}

impl FigureFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
        }
    }

    /// Parse `png` or `svg`.
    pub fn parse(text: &str) -> Result<FigureFormat, String> {
        match text {
            "png" => Ok(FigureFormat::Png),
            "svg" => Ok(FigureFormat::Svg),
            _ => Err("must be png or svg".into()),
        }
    }
}

/// Parse `WxH` followed by `in` or `px`, e.g. `6x4in`, `1600x1000px` (the unit is required).
pub fn parse_figure_size(text: &str) -> Result<FigureSize, String> {
    const HELP: &str = "expected WIDTHxHEIGHT followed by in or px, e.g. 6x4in or 1600x1000px";
    let (dims, inches) = if let Some(d) = text.strip_suffix("in") {
        (d, true)
    } else if let Some(d) = text.strip_suffix("px") {
        (d, false)
    } else {
        return Err(HELP.into());
    };
    let Some((w, h)) = dims.split_once('x') else {
        return Err(HELP.into());
    };
    if inches {
        let (Ok(w), Ok(h)) = (w.parse::<f64>(), h.parse::<f64>()) else {
            return Err(HELP.into());
        };
        let (lo, hi) = INCH_RANGE;
        if !(w.is_finite() && h.is_finite() && (lo..=hi).contains(&w) && (lo..=hi).contains(&h)) {
            return Err(format!("each side must be {lo} to {hi} in"));
        }
        Ok(FigureSize::Inches(w, h))
    } else {
        let (Ok(w), Ok(h)) = (w.parse::<u32>(), h.parse::<u32>()) else {
            return Err(HELP.into());
        };
        let (lo, hi) = PIXEL_RANGE;
        if !((lo..=hi).contains(&w) && (lo..=hi).contains(&h)) {
            return Err(format!("each side must be {lo} to {hi} px"));
        }
        Ok(FigureSize::Pixels(w, h))
    }
}

/// Parse a DPI within [`DPI_RANGE`].
pub fn parse_dpi(text: &str) -> Result<f64, String> {
    let (lo, hi) = DPI_RANGE;
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!(
            "must be a number from {lo} to {hi} (dots per inch)"
        )),
    }
}

/// How figures are written: pixel size, resolution and format.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureOptions {
    pub size_px: (u32, u32),
    pub dpi: f64,
    pub format: FigureFormat,
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            size_px: DEFAULT_SIZE_PX,
            dpi: DEFAULT_DPI,
            format: FigureFormat::Png,
        }
    }
}

impl FigureOptions {
    /// The options of a size (default 960×640 px) at a DPI (default 96), checked: the pixel
    /// size within [`PIXEL_RANGE`] and the page at least [`MIN_POINTS`]. The error is the
    /// one-line reason, naming the flags.
    pub fn new(
        size: Option<FigureSize>,
        dpi: Option<f64>,
        format: FigureFormat,
    ) -> Result<FigureOptions, String> {
        let dpi = dpi.unwrap_or(DEFAULT_DPI);
        let size_px = match size {
            None => DEFAULT_SIZE_PX,
            Some(FigureSize::Pixels(w, h)) => (w, h),
            Some(FigureSize::Inches(w, h)) => ((w * dpi).round() as u32, (h * dpi).round() as u32),
        };
        let (lo, hi) = PIXEL_RANGE;
        if !((lo..=hi).contains(&size_px.0) && (lo..=hi).contains(&size_px.1)) {
            return Err(format!(
                "--figure-size at --dpi {dpi}: {}x{} px, each side must be {lo} to {hi} px",
                size_px.0, size_px.1
            ));
        }
        let opts = FigureOptions {
            size_px,
            dpi,
            format,
        };
        let (pw, ph) = opts.size_points();
        if pw < MIN_POINTS.0 || ph < MIN_POINTS.1 {
            return Err(format!(
                "--figure-size at --dpi {dpi}: {pw:.0}x{ph:.0} points ({:.2}x{:.2} in), at least {}x{} points ({:.1}x{:.1} in) are needed",
                pw / POINTS_PER_INCH,
                ph / POINTS_PER_INCH,
                MIN_POINTS.0,
                MIN_POINTS.1,
                MIN_POINTS.0 / POINTS_PER_INCH,
                MIN_POINTS.1 / POINTS_PER_INCH
            ));
        }
        Ok(opts)
    }

    /// Pixels per egui point.
    pub fn pixels_per_point(&self) -> f32 {
        (self.dpi / POINTS_PER_INCH) as f32
    }

    /// The page in points.
    pub fn size_points(&self) -> (f64, f64) {
        let s = POINTS_PER_INCH / self.dpi;
        (self.size_px.0 as f64 * s, self.size_px.1 as f64 * s)
    }

    /// The page in inches.
    pub fn size_inches(&self) -> (f64, f64) {
        (
            self.size_px.0 as f64 / self.dpi,
            self.size_px.1 as f64 / self.dpi,
        )
    }
}

/// `fig` for `traces` as an SVG document at `opts`' page size (no GPU).
pub fn figure_svg(fig: Figure, traces: &[&Trace], opts: &FigureOptions) -> String {
    ui_svg(&|ui| show_figure(ui, fig, traces), opts)
}

/// Whatever `draw` paints as an SVG document at `opts`' page size (no GPU).
pub fn ui_svg(draw: &dyn Fn(&mut egui::Ui), opts: &FigureOptions) -> String {
    let ppp = opts.pixels_per_point();
    let (ctx, _, output) = run_passes(opts.size_px, ppp, 16_384, draw);
    drop(ctx);
    let (pw, ph) = opts.size_points();
    svg::to_svg(
        &output.shapes,
        egui::vec2(pw as f32, ph as f32),
        opts.size_inches(),
    )
}

/// Writes figures as files: a PNG renderer made on first use (SVG needs no GPU).
pub struct FigureWriter<'g> {
    gpu: Option<&'g GpuContext>,
    renderer: Option<FigureRenderer>,
    pub opts: FigureOptions,
}

impl<'g> FigureWriter<'g> {
    /// A writer with `opts`; `gpu` is needed for PNG.
    pub fn new(gpu: Option<&'g GpuContext>, opts: FigureOptions) -> Self {
        FigureWriter {
            gpu,
            renderer: None,
            opts,
        }
    }

    /// The bytes of `fig` for `traces` in the writer's format.
    pub fn bytes(&mut self, fig: Figure, traces: &[&Trace]) -> Result<Vec<u8>, RenderError> {
        match self.opts.format {
            FigureFormat::Svg => Ok(figure_svg(fig, traces, &self.opts).into_bytes()),
            FigureFormat::Png => self.png(&|ui| show_figure(ui, fig, traces)),
        }
    }

    /// Whatever `draw` paints as PNG at the writer's size and DPI.
    pub fn png(&mut self, draw: &dyn Fn(&mut egui::Ui)) -> Result<Vec<u8>, RenderError> {
        let Some(gpu) = self.gpu else {
            return Err(RenderError::Readback(
                "PNG figures need a GPU context".into(),
            ));
        };
        let renderer = self
            .renderer
            .get_or_insert_with(|| FigureRenderer::new(gpu));
        let (w, h) = self.opts.size_px;
        let rgba = renderer.render_ui_rgba_scaled(gpu, w, h, self.opts.pixels_per_point(), draw)?;
        encode_png_with(w, h, &rgba, PngOptions::figure(self.opts.dpi))
    }

    /// Write every figure of `figures` for `traces` into `dir` as `STEM.EXT`; their paths.
    pub fn write_all(
        &mut self,
        figures: &[Figure],
        traces: &[&Trace],
        dir: &Path,
    ) -> anyhow::Result<Vec<PathBuf>> {
        use anyhow::Context as _;
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut written = Vec::new();
        for &fig in figures {
            let bytes = self.bytes(fig, traces)?;
            let path = dir.join(format!("{}.{}", fig.stem(), self.opts.format.extension()));
            std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
            written.push(path);
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_figure_size("6x4in"), Ok(FigureSize::Inches(6.0, 4.0)));
        assert_eq!(
            parse_figure_size("1600x1000px"),
            Ok(FigureSize::Pixels(1600, 1000))
        );
        for bad in [
            "6x4", "6x4cm", "x4in", "0x4in", "100x4in", "10x10px", "axbpx", "-6x4in",
        ] {
            assert!(parse_figure_size(bad).is_err(), "{bad}");
        }
        assert!(parse_dpi("300").is_ok());
        for bad in ["0", "-1", "5000", "nan", "inf", "x"] {
            assert!(parse_dpi(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn inches_at_a_dpi_give_pixels_and_keep_the_points() {
        let o = FigureOptions::new(
            Some(FigureSize::Inches(6.0, 4.0)),
            Some(300.0),
            FigureFormat::Png,
        )
        .expect("valid");
        assert_eq!(o.size_px, (1800, 1200));
        assert_eq!(o.size_points(), (576.0, 384.0));
        assert!((o.pixels_per_point() - 3.125).abs() < 1e-6);
        assert_eq!(
            FigureOptions::new(None, None, FigureFormat::Png),
            Ok(FigureOptions::default())
        );
        // Too many pixels, or a page too small to lay out.
        let big = FigureOptions::new(
            Some(FigureSize::Inches(40.0, 40.0)),
            Some(1200.0),
            FigureFormat::Png,
        );
        assert!(big.is_err_and(|e| e.contains("--figure-size") && !e.contains('\n')));
        let tiny = FigureOptions::new(
            Some(FigureSize::Pixels(400, 300)),
            Some(600.0),
            FigureFormat::Png,
        );
        assert!(tiny.is_err_and(|e| e.contains("points")));
    }
}
