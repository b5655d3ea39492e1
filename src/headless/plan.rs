//! `render`'s plan: its options read once against the scenario into what it will do (which
//! controllers it simulates, which frames it draws, whether it writes figures and a GIF), or
//! refused with one line naming the option (exit 2) before anything is simulated or any
//! folder is made. The pipeline ([`super::render`]) takes a [`RenderPlan`] and checks nothing.

use crate::exit::Failure;
use crate::figures::export::{FigureFormat, FigureOptions};
use crate::render::overlay::HudLevel;
use crate::scenario::{ControllerKind, Scenario};

/// Frames per simulated second of the GIF.
pub const GIF_FPS: f64 = 10.0;
/// At most this many frames in one `render` (`--frames`, or the run at `--fps`), and in its GIF.
pub const MAX_FRAMES: u64 = 100_000;
/// At most this many trace rows held in memory by one `render`, over all its controllers
/// (about 420 bytes a row).
pub const MAX_RENDER_TRACE_ROWS: u64 = 1_000_000;

/// What `render` was asked for, as the command line says it.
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
    /// Only these instants (s): `frames/t<T>.png` (and `ui/t<T>.png` with `ui`); empty: the
    /// whole run.
    pub at: Vec<f64>,
    /// A second controller on the same reference, drawn as the ghost robot.
    pub ghost: Option<ControllerKind>,
    /// Also write the whole window at each instant of `at`.
    pub ui: bool,
    /// How much of the overlay the frames show.
    pub hud: HudLevel,
    /// Time the parts of this many frames (after the first two), print them and stop there.
    pub profile_frames: Option<usize>,
}

/// Which frames a render draws.
#[derive(Clone, Debug, PartialEq)]
pub enum Frames {
    /// None (`--figures-only`).
    None,
    /// The run from its start: `count` frames, frame i at i / `fps` simulated seconds, as
    /// `frames/frame_NNNNN.png`.
    Run {
        /// Frames per simulated second.
        fps: f64,
        /// How many.
        count: usize,
    },
    /// Only these instants (s, each inside the run, no two in the same millisecond), as
    /// `frames/t<T>.png`, and with `ui` the whole window at each as `ui/t<T>.png`; the run is
    /// simulated only up to the last of them and no figures are written.
    Instants {
        /// The instants, in the order given.
        at: Vec<f64>,
        /// Also the whole window.
        ui: bool,
    },
}

/// A render that passed every check: what the pipeline does, and nothing it must check again.
#[derive(Clone, Debug)]
pub struct RenderPlan {
    /// The controller drawn (the first simulated).
    pub kind: ControllerKind,
    /// Every controller simulated, `kind` first: for a whole run also `lit` and (with
    /// `--ablations`) the rest, all overlaid on the figures; the ghost last.
    pub kinds: Vec<ControllerKind>,
    /// The ghost robot's controller.
    pub ghost: Option<ControllerKind>,
    /// Frame size (px).
    pub size: (u32, u32),
    /// How much of the overlay the frames show.
    pub hud: HudLevel,
    /// The frames.
    pub frames: Frames,
    /// The figures and how they are written (none for instants).
    pub figures: Option<FigureOptions>,
    /// Also write `run.gif` ([`GIF_FPS`]).
    pub gif: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Time the parts of this many frames (after the first two), print them and stop there.
    pub profile_frames: Option<usize>,
}

impl RenderPlan {
    /// The plan of a `render` of `kind` on `scenario` with `opts`, or the first option it
    /// refuses: `--at`'s instants inside the run and apart, the traces of every controller
    /// simulated within [`MAX_RENDER_TRACE_ROWS`], frames never past the run's end nor faster
    /// than its trace records and at most [`MAX_FRAMES`] (frames and GIF), and every controller
    /// simulated suited to the scenario (`config::check_controllers`).
    pub fn new(
        scenario: &Scenario,
        kind: ControllerKind,
        opts: &RenderOptions,
    ) -> Result<Self, Failure> {
        let instants = !opts.at.is_empty();
        check_instants(&opts.at, scenario.duration)?;
        let figure_kinds = render_kinds(kind, opts.ablations);
        check_trace_rows(scenario, figure_kinds.len())?;
        let (frames, gif) = if instants {
            let (at, ui) = (opts.at.clone(), opts.ui);
            (Frames::Instants { at, ui }, false)
        } else if opts.figures_only {
            (Frames::None, opts.gif)
        } else {
            let count = check_run_frames(scenario, opts.fps, opts.frames)?;
            let fps = opts.fps;
            (Frames::Run { fps, count }, opts.gif)
        };
        if gif {
            check_gif(scenario)?;
        }
        let mut kinds = if instants { vec![kind] } else { figure_kinds };
        if let Some(g) = opts.ghost
            && !kinds.contains(&g)
        {
            kinds.push(g);
        }
        crate::sim::config::check_controllers(scenario, kinds.iter().copied())?;
        Ok(RenderPlan {
            kind,
            kinds,
            ghost: opts.ghost,
            size: opts.size,
            hud: opts.hud,
            frames,
            figures: (!instants).then_some(opts.figures),
            gif,
            quiet: opts.quiet,
            profile_frames: opts.profile_frames,
        })
    }

    /// Whether the plan draws anything on a graphics adapter (SVG figures alone need none).
    pub fn needs_gpu(&self) -> bool {
        self.frames != Frames::None
            || self.gif
            || self.figures.is_some_and(|f| f.format != FigureFormat::Svg)
    }
}

/// The file name of the frame at instant `t`: `t<seconds, 3 decimals>.png`.
pub fn instant_file_name(t: f64) -> String {
    format!("t{t:.3}.png")
}

/// The controllers a render simulates for its figures: `kind`, then `lit`, then (with
/// ablations) the rest.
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

/// A number as a person writes it: `1e308`, not three hundred digits.
fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// `--at`'s instants against a run of `duration` seconds: each finite, inside [0, duration],
/// and no two with the same file name (the same millisecond).
fn check_instants(at: &[f64], duration: f64) -> Result<(), Failure> {
    let mut names = std::collections::BTreeMap::new();
    for &t in at {
        if !t.is_finite() || t < 0.0 || t > duration {
            return Err(Failure::BadInput(format!(
                "--at `{t}`: must be a time inside the run, 0 to {duration} s"
            )));
        }
        if let Some(other) = names.insert(instant_file_name(t), t) {
            return Err(Failure::BadInput(format!(
                "--at `{t}`: the same millisecond as `{other}` (both would be {})",
                instant_file_name(t)
            )));
        }
    }
    Ok(())
}

/// The traces of `controllers` whole runs within [`MAX_RENDER_TRACE_ROWS`].
fn check_trace_rows(scenario: &Scenario, controllers: usize) -> Result<(), Failure> {
    let rows_each = (scenario.steps() as u64).div_ceil(scenario.record_every as u64);
    let rows = rows_each.saturating_mul(controllers as u64);
    if rows > MAX_RENDER_TRACE_ROWS {
        return Err(Failure::BadInput(format!(
            "render: {controllers} traces of {rows_each} rows ({rows} in memory); at most \
             {MAX_RENDER_TRACE_ROWS} — raise record_every, shorten duration or drop --ablations"
        )));
    }
    Ok(())
}

/// Frames at `fps` over the whole run, `frames` of them if given: no faster than the trace
/// records, at most [`MAX_FRAMES`], never past the run's end. How many.
fn check_run_frames(
    scenario: &Scenario,
    fps: f64,
    frames: Option<usize>,
) -> Result<usize, Failure> {
    let sample_rate = 1.0 / (scenario.dt * scenario.record_every as f64);
    if fps > sample_rate * (1.0 + 1e-9) {
        return Err(Failure::BadInput(format!(
            "--fps `{}`: at most the trace's {sample_rate} samples per simulated second \
             (1 / (dt · record_every))",
            num(fps)
        )));
    }
    let whole = (scenario.duration * fps).round();
    if whole > MAX_FRAMES as f64 {
        return Err(Failure::BadInput(format!(
            "--fps `{}`: {whole} frames over the run's {} s; at most {MAX_FRAMES} — lower \
             --fps or pass --frames",
            num(fps),
            scenario.duration
        )));
    }
    match frames {
        Some(n) if n as f64 > whole => Err(Failure::BadInput(format!(
            "--frames `{n}`: the run has {whole} frames at --fps {fps} ({} s); a render stops \
             at the run's end",
            scenario.duration
        ))),
        Some(n) => Ok(n),
        None => Ok(whole as usize),
    }
}

/// The GIF's frames ([`GIF_FPS`] over the run) at most [`MAX_FRAMES`].
fn check_gif(scenario: &Scenario) -> Result<(), Failure> {
    let n = (scenario.duration * GIF_FPS).round();
    if n > MAX_FRAMES as f64 {
        return Err(Failure::BadInput(format!(
            "--gif: {n} frames at {GIF_FPS} per simulated second; at most {MAX_FRAMES} — \
             shorten duration"
        )));
    }
    Ok(())
}
