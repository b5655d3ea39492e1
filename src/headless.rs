//! The headless render pipeline (no display; any adapter, lavapipe included): the paper's
//! figures with the chosen controller and `lit` overlaid, PNG frames of the run, and a GIF.

use crate::batch::simulate_all;
use crate::exit::{self, Failure};
use crate::figures::Figure;
use crate::figures::export::{FigureFormat, FigureOptions, FigureWriter};
use crate::render::from_trace::{RunScene, nearest_index};
use crate::render::{FrameRenderer, GpuContext, encode_png};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::Simulation;
use crate::sim::trace::Trace;
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

/// Size of the GIF (px) and its frames per simulated second.
const GIF_SIZE: (u16, u16) = (480, 270);
pub const GIF_FPS: f64 = 10.0;

/// What `render` writes.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Frame size (px).
    pub size: (u32, u32),
    /// Frames per simulated second.
    pub fps: f64,
    /// Number of frames (default: the whole run at `fps`).
    pub frames: Option<usize>,
    /// Only the figures, no frames.
    pub figures_only: bool,
    /// Also write `run.gif`.
    pub gif: bool,
    /// Overlay the ablations on the figures too.
    pub ablations: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Size, resolution and format of the figures.
    pub figures: FigureOptions,
}

/// The controllers a render simulates: `kind`, then `lit`, then (with ablations) the rest.
pub fn render_kinds(kind: ControllerKind, ablations: bool) -> Vec<ControllerKind> {
    let mut kinds = vec![kind];
    if kind != ControllerKind::Lit {
        kinds.push(ControllerKind::Lit);
    }
    if ablations {
        for k in ControllerKind::ALL {
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
    }
    kinds
}

/// Simulate, then write `out/figures/*.png` (or `.svg`), `out/frames/frame_NNNNN.png` (unless figures
/// only) and `out/run.gif` (if asked); the exit code of the runs (3 if any diverged).
pub fn render(
    scenario: &Scenario,
    kind: ControllerKind,
    opts: &RenderOptions,
    out: &Path,
) -> Result<u8, Failure> {
    crate::preflight::render(scenario, kind, opts)?;
    // SVG figures alone need no graphics adapter.
    let svg_only = opts.figures_only && !opts.gif && opts.figures.format == FigureFormat::Svg;
    let gpu = if svg_only {
        None
    } else {
        Some(GpuContext::new_headless()?)
    };
    let runs = simulate_all(scenario, &render_kinds(kind, opts.ablations));
    let code = exit::runs_code(runs.iter().map(|(sim, _)| sim));
    let traces: Vec<&Trace> = runs.iter().map(|(sim, _)| &sim.trace).collect();
    write_figures(gpu.as_ref(), &traces, &out.join("figures"), &opts.figures)?;
    let (sim, _) = &runs[0];
    let Some(gpu) = &gpu else {
        return Ok(code);
    };
    if !opts.figures_only {
        let n = opts
            .frames
            .unwrap_or((sim.scenario.duration * opts.fps).round() as usize);
        write_frames(gpu, sim, opts.size, opts.fps, n, out, opts.quiet)?;
    }
    if opts.gif {
        write_gif(gpu, sim, &out.join("run.gif"))?;
    }
    Ok(code)
}

/// Every figure, the traces overlaid, as `dir/STEM.png` or `dir/STEM.svg` (`gpu` is needed
/// for PNG).
pub fn write_figures(
    gpu: Option<&GpuContext>,
    traces: &[&Trace],
    dir: &Path,
    opts: &FigureOptions,
) -> Result<(), Failure> {
    FigureWriter::new(gpu, *opts).write_all(&Figure::ALL, traces, dir)?;
    Ok(())
}

/// Render `n` frames at `fps` on this thread; PNG encoding and writing on another.
pub fn write_frames(
    gpu: &GpuContext,
    sim: &Simulation,
    (w, h): (u32, u32),
    fps: f64,
    n: usize,
    out: &Path,
    quiet: bool,
) -> Result<(), Failure> {
    let dir = out.join("frames");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let scene = RunScene::new(&sim.scenario, &sim.trace, w as f32 / h as f32);
    let mut frames = FrameRenderer::new(gpu, w, h)?;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(n as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames {per_sec} eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let (tx, rx) = std::sync::mpsc::sync_channel::<(usize, Vec<u8>)>(4);
    std::thread::scope(|scope| -> Result<(), Failure> {
        let dir = &dir;
        let writer = scope.spawn(move || -> anyhow::Result<()> {
            for (i, rgba) in rx {
                let png = encode_png(w, h, &rgba)?;
                std::fs::write(dir.join(format!("frame_{i:05}.png")), png)?;
            }
            Ok(())
        });
        for i in 0..n {
            let Some(idx) = nearest_index(&sim.trace, i as f64 / fps) else {
                break;
            };
            let rgba = frames.render(gpu, &scene.frame(&sim.trace, idx, f64::INFINITY))?;
            if tx.send((i, rgba)).is_err() {
                break;
            }
            bar.inc(1);
        }
        drop(tx);
        writer
            .join()
            .expect("the PNG writer panicked")
            .context("writing frames")?;
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(())
}

/// The whole run as a looping GIF, [`GIF_SIZE`] at [`GIF_FPS`] frames per simulated second.
pub fn write_gif(gpu: &GpuContext, sim: &Simulation, path: &Path) -> Result<(), Failure> {
    let (w, h) = GIF_SIZE;
    let scene = RunScene::new(&sim.scenario, &sim.trace, w as f32 / h as f32);
    let mut frames = FrameRenderer::new(gpu, w as u32, h as u32)?;
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut enc =
        gif::Encoder::new(std::io::BufWriter::new(file), w, h, &[]).context("starting the GIF")?;
    enc.set_repeat(gif::Repeat::Infinite)
        .context("GIF repeat")?;
    let n = (sim.scenario.duration * GIF_FPS).round() as usize;
    for i in 0..n {
        let Some(idx) = nearest_index(&sim.trace, i as f64 / GIF_FPS) else {
            break;
        };
        let mut rgba = frames.render(gpu, &scene.frame(&sim.trace, idx, f64::INFINITY))?;
        let mut frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, 20);
        frame.delay = (100.0 / GIF_FPS) as u16;
        enc.write_frame(&frame).context("writing a GIF frame")?;
    }
    Ok(())
}
