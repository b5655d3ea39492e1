//! The headless render pipeline (no display; any adapter, lavapipe included): the paper's
//! figures with the chosen controller and `lit` overlaid, PNG frames of the run with their
//! overlay ([`crate::render::overlay`]), a GIF; or just chosen instants (`--at`), as frames
//! and as the whole window ([`crate::headless_ui`]).
//!
//! A frame depends only on the run up to its instant (the camera fits the task paths, the
//! start pose and the widest tube; the switch marks, the trail and the overlay read the trace
//! up to the frame's sample), so
//! `--at T` gives the same pixels as the frame at T of a whole-run render.

use crate::batch::simulate_all;
use crate::exit::{self, Failure};
use crate::figures::Figure;
use crate::figures::export::{FigureOptions, FigureWriter};
use crate::headless_ui::UiCapture;
use crate::profile::{FrameTimes, Part, Profile, Stopwatch};
use crate::render::from_trace::{FrameView, RunScene, nearest_index, trail};
use crate::render::overlay::{FrameGeometry, Hud, HudLevel};
use crate::render::{Camera, GpuContext, HudFrameRenderer, Scene, encode_png};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::run::trace::Trace;
use crate::sim::{Simulation, Status};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

pub mod plan;

pub use plan::{Frames, GIF_FPS, RenderOptions, RenderPlan, instant_file_name};

/// Size of the GIF (px).
const GIF_SIZE: (u16, u16) = (480, 270);

/// Simulate, then write what `plan` says: `out/figures/*.png` (or `.svg`),
/// `out/frames/frame_NNNNN.png` or the instants' `out/frames/t<T>.png` (and `out/ui/`), and
/// `out/run.gif`; the exit code of the runs (3 if any diverged).
pub fn render(scenario: &Scenario, plan: &RenderPlan, out: &Path) -> Result<u8, Failure> {
    if let Frames::Instants { at, ui } = &plan.frames {
        return render_instants(scenario, plan, at, *ui, out);
    }
    let gpu = if plan.needs_gpu() {
        Some(GpuContext::new_headless()?)
    } else {
        None
    };
    let runs = simulate_all(scenario, &plan.kinds);
    let code = exit::runs_code(runs.iter().map(|(sim, _)| sim));
    let traces: Vec<&Trace> = runs.iter().map(|(sim, _)| &sim.trace).collect();
    if let Some(figures) = &plan.figures {
        write_figures(gpu.as_ref(), &traces, &out.join("figures"), figures)?;
    }
    let (sim, _) = &runs[0];
    let ghost = plan
        .ghost
        .and_then(|g| runs.iter().find(|(s, _)| s.kind == g))
        .map(|(s, _)| s);
    let Some(gpu) = &gpu else {
        return Ok(code);
    };
    if let Frames::Run { fps, count } = plan.frames {
        let frames = FrameSource::new(sim, ghost, plan.size);
        frames.write_all(
            gpu,
            fps,
            count,
            out,
            plan.hud,
            plan.quiet,
            plan.profile_frames,
        )?;
    }
    if plan.gif {
        write_gif(gpu, sim, ghost, &out.join("run.gif"))?;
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

/// Run the plan's controllers until each has recorded a sample at or after the last instant
/// of `at`, then write `frames/t<T>.png` (and with `ui`, `ui/t<T>.png`) for each; the
/// exit code of the runs. Each frame is the recorded sample nearest to its instant (every
/// `record_every` steps: 10 ms in the built-in scenarios), as in a whole-run render.
fn render_instants(
    scenario: &Scenario,
    plan: &RenderPlan,
    at: &[f64],
    ui: bool,
    out: &Path,
) -> Result<u8, Failure> {
    let gpu = GpuContext::new_headless()?;
    let until = at.iter().copied().fold(0.0, f64::max);
    let sims: Vec<Simulation> = std::thread::scope(|scope| {
        let handles: Vec<_> = plan
            .kinds
            .iter()
            .map(|&k| scope.spawn(move || simulate_until(scenario, k, until)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    });
    let sim = &sims[0];
    let ghost = sims.get(1);
    // A run that diverged before the last instant: the frames up to its end are written, the
    // later instants are not, and it is said in one line per run with exit 3 (as a whole-run
    // render of a diverged run).
    let mut reach = f64::INFINITY;
    let mut short = false;
    for s in &sims {
        let last = s.trace.samples.last().map_or(0.0, |x| x.t);
        let end = last + s.scenario.dt * (s.scenario.record_every as f64);
        if s.status != Status::Running && end < until {
            if let Status::Diverged { step, t, reason } = &s.status {
                let later: Vec<String> = at
                    .iter()
                    .filter(|&&x| x > end)
                    .map(|&x| instant_file_name(x))
                    .collect();
                eprintln!(
                    "safe-lirl: {} diverged at step {step} (t = {t:.3} s): {reason}; no frame after it ({} not written)",
                    s.kind,
                    later.join(", ")
                );
                reach = reach.min(end);
                short = true;
                continue;
            }
            return Err(Failure::Failed(format!(
                "--at {until}: the {} run ended at t = {last:.3} s ({})",
                s.kind.name(),
                match &s.status {
                    Status::Stopped { .. } =>
                        "it left a tube and on_violation = \"stop\"".to_string(),
                    Status::Diverged { reason, .. } => format!("diverged: {reason}"),
                    Status::Running | Status::Finished => "finished".to_string(),
                }
            )));
        }
    }
    let code = if short {
        exit::EXIT_DIVERGED
    } else {
        exit::runs_code(sims.iter())
    };
    let dir = out.join("frames");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let frames = FrameSource::new(sim, ghost, plan.size);
    let mut renderer = frame_renderer(&gpu, plan.size)?;
    for &t in at.iter().filter(|&&t| t <= reach) {
        let Some(idx) = nearest_index(&sim.trace, t) else {
            continue;
        };
        let rgba = frames.render(&gpu, &mut renderer, idx, plan.hud, None)?;
        let path = dir.join(instant_file_name(t));
        let png = encode_png(plan.size.0, plan.size.1, &rgba)?;
        std::fs::write(&path, png).with_context(|| format!("writing {}", path.display()))?;
    }
    if ui {
        write_ui(&gpu, scenario, plan, at, &out.join("ui"))?;
    }
    Ok(code)
}

/// Run `kind` on `scenario` until its trace holds a sample more than one recording interval
/// after `t` (or it ends): the sample nearest `t` and the one after it (which the scene reads
/// for a switch at `t`) are then recorded.
pub fn simulate_until(scenario: &Scenario, kind: ControllerKind, t: f64) -> Simulation {
    let mut sim = Simulation::new(scenario, kind);
    let interval = sim.scenario.dt * sim.scenario.record_every as f64;
    while sim.trace.samples.last().is_none_or(|s| s.t <= t + interval) && sim.step() {}
    sim
}

/// The whole window at each instant of `at` (in time order), as `dir/t<T>.png`: the app
/// steps the run to each instant and draws its panels headless.
fn write_ui(
    gpu: &GpuContext,
    scenario: &Scenario,
    plan: &RenderPlan,
    at: &[f64],
    dir: &Path,
) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut app = crate::ui::App::new(scenario.clone(), plan.kind);
    app.run.set_ghost(plan.ghost);
    app.view.hud = plan.hud;
    let mut capture = UiCapture::new(gpu, plan.size.0, plan.size.1)?;
    let mut at = at.to_vec();
    at.sort_by(f64::total_cmp);
    let dt = app.run.sim().scenario.dt;
    for t in at {
        let target = (t / dt).round() as usize;
        let now = app.run.sim().step_index;
        app.run.step_n(target.saturating_sub(now));
        let rgba = capture.capture(gpu, &mut app)?;
        let path = dir.join(instant_file_name(t));
        let png = encode_png(plan.size.0, plan.size.1, &rgba)?;
        std::fs::write(&path, png).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// A frame renderer of `size` whose overlay has the window's fonts.
pub fn frame_renderer(gpu: &GpuContext, size: (u32, u32)) -> Result<HudFrameRenderer, Failure> {
    let renderer = HudFrameRenderer::new(gpu, size.0, size.1)?;
    crate::ui::fonts::install(renderer.context());
    Ok(renderer)
}

/// What every frame of one run shares: the run (and ghost), the fixed part of the scene.
pub struct FrameSource<'a> {
    sim: &'a Simulation,
    ghost: Option<&'a Simulation>,
    scene: RunScene,
    camera: Camera,
    size: (u32, u32),
}

impl<'a> FrameSource<'a> {
    /// Frames of `sim` (with `ghost` as the ghost robot) at `size`. The camera is the fit the
    /// scene would make of the task paths and the start pose alone (with its room for the
    /// widest tube and the robot), so no frame depends on the run after it.
    pub fn new(sim: &'a Simulation, ghost: Option<&'a Simulation>, size: (u32, u32)) -> Self {
        let aspect = size.0 as f32 / size.1.max(1) as f32;
        let start = Trace {
            label: sim.trace.label.clone(),
            samples: sim.trace.samples.iter().take(1).copied().collect(),
            task_switches: Vec::new(),
            plant: sim.trace.plant,
        };
        FrameSource {
            sim,
            ghost,
            scene: RunScene::new(&sim.scenario, &sim.trace, aspect),
            camera: RunScene::new(&sim.scenario, &start, aspect).camera(),
            size,
        }
    }

    /// The scene and overlay at recorded sample `index`: the whole trail so far, the switch
    /// marks reached, the ghost (drawn as in the window) at the same time.
    pub fn frame(&self, index: usize) -> (Scene, Option<Hud>) {
        let trace = &self.sim.trace;
        let mut scene = self.scene.frame(trace, index, f64::INFINITY);
        scene.camera = self.camera;
        let t = trace.samples[index].t;
        let ghost = self.ghost.and_then(|g| {
            let gi = nearest_index(&g.trace, t)?;
            let gs = &g.trace.samples[gi];
            self.scene
                .set_ghost(&mut scene, gs, FrameView::default().robot_scale);
            scene.ghost_trail = trail(&g.trace.samples[..=gi], f64::NEG_INFINITY);
            Some(Trace {
                label: g.trace.label.clone(),
                samples: vec![*gs],
                task_switches: Vec::new(),
                plant: g.trace.plant,
            })
        });
        let hud = Hud::from_trace(
            &self.sim.scenario,
            self.sim.kind.name(),
            trace,
            index,
            ghost.as_ref(),
            FrameGeometry::of(&scene, self.size.0, self.size.1),
        );
        (scene, hud)
    }

    /// Render the frame at sample `index` with the overlay at `level`; with `times`, the time
    /// of each part is added to it (building the scene and overlay from the trace counts to
    /// the scene).
    pub fn render(
        &self,
        gpu: &GpuContext,
        renderer: &mut HudFrameRenderer,
        index: usize,
        level: HudLevel,
        mut times: Option<&mut FrameTimes>,
    ) -> Result<Vec<u8>, Failure> {
        let mut clock = Stopwatch::start();
        let (scene, hud) = self.frame(index);
        if let Some(t) = times.as_deref_mut() {
            clock.lap(t, Part::Scene);
        }
        Ok(renderer.render(gpu, &scene, hud.as_ref(), level, times)?)
    }

    /// Render `n` frames at `fps` on this thread into `out/frames/frame_NNNNN.png`; PNG
    /// encoding and writing on another. With `profile` = N, only the first N + 2 frames, and
    /// the min/median/max of each part of the last N printed ([`Profile::table`]).
    #[expect(
        clippy::too_many_arguments,
        reason = "the plan's frame options, each a separate choice of the command line"
    )]
    pub fn write_all(
        &self,
        gpu: &GpuContext,
        fps: f64,
        n: usize,
        out: &Path,
        level: HudLevel,
        quiet: bool,
        profile: Option<usize>,
    ) -> Result<(), Failure> {
        let n = profile.map_or(n, |p| n.min(p + 2));
        let mut table = Profile::new();
        let (w, h) = self.size;
        let dir = out.join("frames");
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut renderer = frame_renderer(gpu, (w, h))?;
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
                let Some(idx) = nearest_index(&self.sim.trace, i as f64 / fps) else {
                    break;
                };
                // The first two frames (pipelines, fonts) are left out of a profile.
                let mut times = FrameTimes::default();
                let timed = profile.is_some() && i >= 2;
                let rgba =
                    self.render(gpu, &mut renderer, idx, level, timed.then_some(&mut times))?;
                if timed {
                    table.push(times, None);
                }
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
        if profile.is_some() {
            print!("{}", table.table());
        }
        Ok(())
    }
}

/// The whole run as a looping GIF, [`GIF_SIZE`] at [`GIF_FPS`] frames per simulated second: the
/// frames' scenes (the same camera, marks and ghost) without the overlay, too small to read
/// at this size.
pub fn write_gif(
    gpu: &GpuContext,
    sim: &Simulation,
    ghost: Option<&Simulation>,
    path: &Path,
) -> Result<(), Failure> {
    let (w, h) = GIF_SIZE;
    let source = FrameSource::new(sim, ghost, (u32::from(w), u32::from(h)));
    let mut frames = HudFrameRenderer::new(gpu, u32::from(w), u32::from(h))?;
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
        let mut rgba = source.render(gpu, &mut frames, idx, HudLevel::None, None)?;
        let mut frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, 20);
        frame.delay = (100.0 / GIF_FPS) as u16;
        enc.write_frame(&frame).context("writing a GIF frame")?;
    }
    Ok(())
}
