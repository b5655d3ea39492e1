//! The `safe-lirl` command line: it parses, then calls the library (the window, [`batch`] runs
//! and `compare`, the [`headless`] render pipeline); [`Failure`] says how it ended.

use clap::builder::PossibleValue;
use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{Args, Parser, Subcommand, ValueEnum};
use safe_lirl::exit::Failure;
use safe_lirl::figures::export as figure_export;
use safe_lirl::headless::{self, RenderOptions, RenderPlan};
use safe_lirl::render::overlay::HudLevel;
use safe_lirl::scenario::{self, ControllerKind, Scenario};
use safe_lirl::{batch, preflight, ui};
use std::error::Error as _;
use std::path::PathBuf;
use std::process::ExitCode;

mod flag_values;
mod train_cmd;

use flag_values::{
    Speed, parse_exit_after, parse_fps, parse_frames, parse_seed, parse_size, parse_speed,
    parse_start_at,
};

#[derive(Parser)]
#[command(
    name = "safe-lirl",
    version,
    about = "Safe lifelong integral reinforcement learning for optimal trajectory tracking: a simulator",
    long_about = "Safe lifelong integral reinforcement learning for optimal trajectory tracking: a \
wheeled robot follows a reference inside constraint tubes that shrink over time, actor-critic \
networks learn online from the integral Bellman error, a barrier keeps the errors in the tubes \
and a Fisher-information penalty keeps the critic from forgetting earlier tasks.\n\n\
Without a subcommand it opens the interactive window (`gui`, whose options it takes).\n\n\
Exit codes: 0 a completed run (violations are results), 1 a failed write or render after the \
run started (a full disk, a file-size limit), 2 bad input (refused before any work, including \
sizes past a limit), 3 a diverged run, 4 no display or graphics adapter for the window.",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Without a subcommand: the window, with `gui`'s options.
    #[command(flatten)]
    gui: GuiArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Open the interactive simulator (the default): live scene, tuning panels, task switches,
    /// plots, lessons. Keys: space play/pause, . one step, r reset, 1-9 switch task, k kick the
    /// robot; drag the robot (the arm: its tip) to push it.
    Gui(GuiArgs),
    /// List the built-in lessons (number, title, one line); open one with `gui --lesson N`.
    Lessons,
    /// Print a built-in scenario as TOML (copy it, edit it, pass it to --scenario).
    Scenario {
        /// Which built-in scenario: paper, paper-literal, forgetting, reverse-turn or arm.
        #[arg(default_value = "paper")]
        name: String,
    },
    /// Run one controller headless; write DIR/trace.csv and DIR/summary.json.
    Run(RunCmd),
    /// Train a controller in episodes (IRL policy iteration by default): DIR/learning.csv,
    /// DIR/policy.json (for `run --policy`), DIR/summary.json and DIR/learning-curve.png,
    /// measured against the nominal law and the step-1 LQR; with --landscape the nominal
    /// law's cost over k2 × k3, DIR/landscape.png.
    Train(train_cmd::TrainArgs),
    /// Run all six controllers on the same scenario and seed; write per-controller outputs
    /// and DIR/comparison.{csv,md}.
    Compare(CommonArgs),
    /// Render a run headless (no display, no GPU needed): DIR/frames/frame_NNNNN.png with their
    /// overlay (--hud), the paper's figures and the tube ratios DIR/figures/*.png or *.svg (the
    /// controller, lit and any ghost overlaid), and with --gif DIR/run.gif; or with --at only
    /// chosen instants, DIR/frames/t<T>.png (and with --ui the whole window, DIR/ui/t<T>.png).
    Render(RenderArgs),
    /// Many runs in parallel: a grid of --vary values × controllers × seeds × random admissible
    /// starts; DIR/runs.csv (one row per run), sweep.json, summary.md and summary.csv (rates
    /// with Wilson intervals, means with t intervals, costs relative to lit and nominal).
    /// `sweep merge DIR... --out DIR` joins shards.
    Sweep(sweep_cli::SweepCommand),
}

#[derive(Args, Clone)]
struct GuiArgs {
    #[command(flatten)]
    input: ScenarioArgs,
    /// Open a lesson: a built-in's number (`safe-lirl lessons` lists them) or a lesson TOML
    /// file. Its preset (scenario, controller, ghost, speed) replaces those options.
    #[arg(long, value_name = "N|FILE")]
    lesson: Option<String>,
    /// Controller (default: the scenario's).
    #[arg(long)]
    controller: Option<ControllerArg>,
    /// Run a second controller beside it as a ghost robot (an outline in its controller's colour) on the same reference.
    #[arg(long)]
    ghost: Option<ControllerArg>,
    /// Start playing at once.
    #[arg(long)]
    play: bool,
    /// Simulated seconds per wall second (0.1 to 100), or `max`.
    #[arg(long, default_value = "1", allow_negative_numbers = true, value_parser = parse_speed)]
    speed: Speed,
    /// Simulate up to this time (s, a whole number of steps) before the window opens (runs on
    /// past the duration).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_start_at)]
    start_at: Option<f64>,
    /// Close after this many seconds and print a frame-time report (for benchmarks; the run
    /// goes on past the scenario's duration).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_exit_after)]
    exit_after: Option<f64>,
    /// Time the parts of this many frames (simulation, scene, egui layout, egui tessellation,
    /// upload, GPU, and the GPU's scene and egui passes where the adapter has timestamp
    /// queries), print their min/median/max and close (for benchmarks; the run goes on past
    /// the scenario's duration).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    profile_frames: Option<u64>,
    /// Window size, WIDTHxHEIGHT in points (as `render --size`).
    #[arg(long, default_value = "1280x720", allow_hyphen_values = true, value_parser = parse_size)]
    size: (u32, u32),
}

#[derive(Args, Clone)]
struct RenderArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", allow_hyphen_values = true, value_parser = parse_size)]
    size: (u32, u32),
    /// Frames per simulated second (at most the trace's samples per second, 1/(dt·record_every)).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true, value_parser = parse_fps)]
    fps: f64,
    /// Number of frames (default: the whole run at --fps; never past the run's end, at most 100000).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_frames)]
    frames: Option<usize>,
    /// Only the figures, no frames.
    #[arg(long)]
    figures_only: bool,
    /// Also write DIR/run.gif (480 px wide, 10 frames per simulated second).
    #[arg(long)]
    gif: bool,
    /// Overlay the ablations (no-barrier, no-ll, no-svd, nominal) on the figures too.
    #[arg(long)]
    ablations: bool,
    /// Only these instants (s, comma-separated, e.g. --at 16,45): DIR/frames/t16.000.png …,
    /// each the recorded sample nearest to it (samples every record_every steps, 10 ms in the
    /// built-in scenarios), the same pixels as that frame of a whole-run render; the run is
    /// simulated only up to the last instant, and no figures are written.
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        value_name = "T[,T2,…]",
        conflicts_with_all = [
            "frames", "figures_only", "gif", "ablations", "fps", "figure_size", "dpi", "figure_format"
        ]
    )]
    at: Vec<f64>,
    /// A second controller on the same reference, drawn as the ghost robot in the frames (its
    /// margins in the overlay) and overlaid on the figures.
    #[arg(long)]
    ghost: Option<ControllerArg>,
    /// With --at: also write the whole window (panels, plots, scene and overlay) at each
    /// instant, drawn off-screen by the window's own code, as DIR/ui/t<T>.png.
    #[arg(long, requires = "at")]
    ui: bool,
    /// The frames' overlay: none (the scene alone), minimal (time and the margin gauges) or
    /// full (also task, controller, κ, legend, scale bar, switch labels, error-space insets).
    #[arg(long, default_value = "full")]
    hud: HudArg,
    /// Time the parts of the frames (scene, egui layout, egui tessellation, upload, GPU with
    /// the readback, and the GPU's scene and egui passes where the adapter has timestamp
    /// queries) after the first two, render only N, print their min/median/max.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    profile_frames: Option<u64>,
    #[command(flatten)]
    figure: FigureArgs,
}

/// `--hud` as a command-line value.
#[derive(Clone, Copy)]
struct HudArg(HudLevel);

impl ValueEnum for HudArg {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            HudArg(HudLevel::None),
            HudArg(HudLevel::Minimal),
            HudArg(HudLevel::Full),
        ]
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()))
    }
}

/// Size, resolution and format of the figures.
#[derive(Args, Clone)]
struct FigureArgs {
    /// Figure size, WIDTHxHEIGHT in inches or pixels, e.g. 6x4in or 1600x1000px
    /// (default 960x640px).
    #[arg(
        long,
        value_name = "WxH[in|px]",
        allow_hyphen_values = true,
        value_parser = figure_export::parse_figure_size
    )]
    figure_size: Option<figure_export::FigureSize>,
    /// Figure resolution (dots per inch, 50 to 1200; default 96): text and lines keep their
    /// printed size, the PNG's pHYs chunk carries it.
    #[arg(long, allow_negative_numbers = true, value_parser = figure_export::parse_dpi)]
    dpi: Option<f64>,
    /// Figure file format: png, or svg (vector, text as text; DIR/figures/<name>.svg).
    #[arg(long, default_value = "png", value_parser = figure_export::FigureFormat::parse)]
    figure_format: figure_export::FigureFormat,
}

/// Which scenario, with which seed and overrides.
#[derive(Args, Clone)]
struct ScenarioArgs {
    /// Scenario file, or a built-in name: paper (default), paper-literal, forgetting,
    /// reverse-turn, arm (the two-link arm).
    #[arg(long, default_value = "paper")]
    scenario: String,
    /// Seed of the run's one RNG, 0 to 18446744073709551615 (overrides the scenario's `seed`).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_seed)]
    seed: Option<u64>,
    /// Override a scenario value by its dotted TOML key, e.g. --set step1.lambda=0.2
    /// --set initial_pose=[1,2,0.4] --set tasks.1.plant.mass=14 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    sets: Vec<String>,
}

#[derive(Args, Clone)]
struct CommonArgs {
    #[command(flatten)]
    input: ScenarioArgs,
    /// Output folder (created if missing; without --out: ./out).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args, Clone)]
struct RunArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Controller (default: the scenario's).
    #[arg(long)]
    controller: Option<ControllerArg>,
}

#[derive(Args, Clone)]
struct RunCmd {
    #[command(flatten)]
    run: RunArgs,
    /// Run the `irl-pi` or `gain-search` policy in this file (a `train` output's policy.json,
    /// at most 1 MiB, checked before anything is written); implies --controller irl-pi, or
    /// gain-search for a policy with `gains`. A policy trained on
    /// another scenario runs after a one-line warning; summary.json records which ran.
    #[arg(long, value_name = "FILE")]
    policy: Option<PathBuf>,
}

/// A controller as a command-line value: the names of [`ControllerKind::SELECTABLE`].
#[derive(Clone, Copy)]
struct ControllerArg(ControllerKind);

/// [`ControllerKind::SELECTABLE`] as command-line values, in the same order.
const CONTROLLER_ARGS: [ControllerArg; ControllerKind::SELECTABLE.len()] = {
    let mut args = [ControllerArg(ControllerKind::Proposed); ControllerKind::SELECTABLE.len()];
    let mut i = 0;
    while i < args.len() {
        args[i] = ControllerArg(ControllerKind::SELECTABLE[i]);
        i += 1;
    }
    args
};

impl ValueEnum for ControllerArg {
    fn value_variants<'a>() -> &'a [Self] {
        &CONTROLLER_ARGS
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()))
    }
}

/// A refused flag value as one line, `--flag `value`: what is allowed` (the shape of every
/// bad-input message); `None` for clap's other errors (help, usage), which clap prints itself.
fn flag_failure(e: &clap::Error) -> Option<Failure> {
    if !matches!(
        e.kind(),
        ErrorKind::InvalidValue | ErrorKind::ValueValidation
    ) {
        return None;
    }
    let (Some(ContextValue::String(arg)), Some(ContextValue::String(value))) = (
        e.get(ContextKind::InvalidArg),
        e.get(ContextKind::InvalidValue),
    ) else {
        return None;
    };
    let flag = arg.split(' ').next().unwrap_or(arg);
    let allowed = match (e.get(ContextKind::ValidValue), e.source()) {
        (Some(ContextValue::Strings(valid)), _) => format!("must be one of {}", valid.join(", ")),
        (_, Some(reason)) => reason.to_string(),
        _ => return None,
    };
    Some(Failure::BadInput(format!("{flag} `{value}`: {allowed}")))
}

fn load(args: &ScenarioArgs) -> Result<Scenario, Failure> {
    let mut scenario = scenario::load(&args.scenario, &args.sets)?;
    // Set after parsing: a TOML integer stops at i64::MAX, a seed is any u64.
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    Ok(scenario)
}

/// The controller flag, or the scenario's own.
fn kind_or_default(arg: Option<ControllerArg>, scenario: &Scenario) -> ControllerKind {
    arg.map_or(scenario.controller, |c| c.0)
}

fn print_scenario(name: &str) -> Result<u8, Failure> {
    let text = scenario::builtin(name).ok_or_else(|| {
        Failure::BadInput(format!(
            "scenario `{name}`: must be one of {}",
            scenario::BUILTIN_NAMES.join(", ")
        ))
    })?;
    print!("{text}");
    Ok(0)
}

fn run(cmd: &RunCmd) -> Result<u8, Failure> {
    let args = &cmd.run;
    let scenario = load(&args.common.input)?;
    let out = &args.common.out;
    // The policy is checked before the output folder is made.
    let policy = match &cmd.policy {
        Some(path) => {
            let kind = args.controller.map(|c| c.0);
            Some(safe_lirl::train::prepare_policy(&scenario, kind, path)?)
        }
        None => None,
    };
    let kind = policy
        .as_ref()
        .map_or_else(|| kind_or_default(args.controller, &scenario), |p| p.kind);
    safe_lirl::sim::config::check_controller(&scenario, kind)?;
    preflight::out_dir(out, &["trace.csv", "summary.json"])?;
    let outcome = match policy {
        Some(p) => {
            if let Some(w) = &p.warning {
                eprintln!("safe-lirl: {w}");
            }
            safe_lirl::train::run_policy(&scenario, p, out)?
        }
        None => batch::run(&scenario, kind, out)?,
    };
    if !args.common.quiet {
        print!("{}", outcome.summary.table());
        println!("wrote {}/trace.csv and summary.json", out.display());
    }
    Ok(outcome.code)
}

fn compare(args: &CommonArgs) -> Result<u8, Failure> {
    let scenario = load(&args.input)?;
    // Every controller runs, the paper's online critic among them.
    safe_lirl::sim::config::check_controllers(&scenario, ControllerKind::ALL)?;
    preflight::out_dir(&args.out, &["comparison.csv", "comparison.md"])?;
    let outcome = batch::compare(&scenario, &args.out)?;
    if !args.quiet {
        print!("{}", outcome.console_table);
        println!(
            "wrote {}/comparison.csv, comparison.md and one folder per controller",
            args.out.display()
        );
    }
    Ok(outcome.code)
}

fn render(args: &RenderArgs) -> Result<u8, Failure> {
    let common = &args.run.common;
    let scenario = load(&common.input)?;
    let kind = kind_or_default(args.run.controller, &scenario);
    let f = &args.figure;
    let figures = figure_export::FigureOptions::new(f.figure_size, f.dpi, f.figure_format)
        .map_err(Failure::BadInput)?;
    let opts = RenderOptions {
        size: args.size,
        fps: args.fps,
        frames: args.frames,
        figures_only: args.figures_only,
        gif: args.gif,
        ablations: args.ablations,
        quiet: common.quiet,
        at: args.at.clone(),
        ghost: args.ghost.map(|g| g.0),
        ui: args.ui,
        hud: args.hud.0,
        profile_frames: args.profile_frames.map(|n| n as usize),
        figures,
    };
    let plan = RenderPlan::new(&scenario, kind, &opts)?;
    preflight::out_dir(&common.out, &["run.gif"])?;
    let code = headless::render(&scenario, &plan, &common.out)?;
    if !common.quiet && !args.at.is_empty() {
        // A run that diverged before an instant leaves that frame unwritten (said on stderr).
        let names: Vec<String> = args
            .at
            .iter()
            .map(|t| headless::instant_file_name(*t))
            .filter(|n| common.out.join("frames").join(n).exists())
            .collect();
        println!(
            "wrote {}/frames/{{{}}}{}",
            common.out.display(),
            names.join(","),
            if args.ui {
                " and ui/ (the same names)"
            } else {
                ""
            }
        );
    } else if !common.quiet {
        println!(
            "wrote {}/figures/*.{}{}{}",
            common.out.display(),
            figures.format.extension(),
            if args.figures_only { "" } else { ", frames/" },
            if args.gif { ", run.gif" } else { "" }
        );
    }
    Ok(code)
}

fn gui(args: &GuiArgs) -> Result<u8, Failure> {
    let lesson = args
        .lesson
        .as_deref()
        .map(safe_lirl::lesson::load)
        .transpose()?;
    let scenario = load(&args.input)?;
    if let Some(t) = args.start_at {
        preflight::start_at(&scenario, t)?;
    }
    let kind = kind_or_default(args.controller, &scenario);
    safe_lirl::sim::config::check_controllers(
        &scenario,
        std::iter::once(kind).chain(args.ghost.map(|g| g.0)),
    )?;
    preflight::display()?;
    let mut app = ui::App::new(scenario, kind);
    app.run.set_ghost(args.ghost.map(|g| g.0));
    match args.speed {
        Speed::Factor(v) => app.run.set_speed(v),
        Speed::Max => app.run.set_max_speed(true),
    }
    if let Some(l) = lesson {
        let number = args.lesson.as_deref().and_then(|n| n.parse().ok());
        app.open_lesson(l, number)?;
    }
    // A benchmark, or a start past the duration, runs on past the scenario's end.
    if args.exit_after.is_some()
        || args.profile_frames.is_some()
        || args
            .start_at
            .is_some_and(|t| t > app.run.scenario().duration)
    {
        app.run.set_stop_at_duration(false);
    }
    if let Some(t) = args.start_at {
        let dt = app.run.sim().scenario.dt;
        app.run.step_n((t / dt).round() as usize);
    }
    app.run.set_playing(args.play);
    let profile = args.profile_frames.map(|n| n as usize);
    let report = safe_lirl::native::run(app, args.size, args.exit_after, profile)
        .map_err(Failure::NoWindow)?;
    if let Some(r) = report {
        println!("{r}");
    }
    Ok(0)
}

mod sweep_cli;

/// Headless commands keep Mesa's Vulkan device-select layer from trying a Wayland connection
/// that cannot exist (no `XDG_RUNTIME_DIR`), which prints `error: XDG_RUNTIME_DIR is invalid
/// …` on every GPU start; `RUST_LOG` set keeps every driver message. Runs before any thread.
fn quiet_graphics_drivers(cli: &Cli) {
    let headless = matches!(cli.command, Some(ref c) if !matches!(c, Command::Gui(_)));
    let unset = |var: &str| std::env::var_os(var).is_none_or(|v| v.is_empty());
    if headless && unset("RUST_LOG") && unset("XDG_RUNTIME_DIR") && unset("NODEVICE_SELECT") {
        // SAFETY: called first in `main`, while the process has one thread.
        #[expect(
            unsafe_code,
            reason = "set_var is unsafe in edition 2024; main is still single-threaded"
        )]
        unsafe {
            std::env::set_var("NODEVICE_SELECT", "1");
        }
    }
}

/// A file-size limit (`ulimit -f`) sends SIGXFSZ, whose default kills the process with no
/// word (exit 153). Ignored, the write fails with EFBIG instead and is reported as any failed
/// write: one line naming the file, exit 1. Runs first in `main`, before any thread.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN installs no handler code; called
    // first in `main`, while the process has one thread.
    #[expect(unsafe_code, reason = "signal(2) has no safe wrapper in std")]
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// glibc hands the freed top of a thread's heap back to the system past its trim threshold
/// (128 KiB at first), and Mesa's lavapipe frees a ~4 MiB block on its queue thread every
/// frame: each frame of the window then faulted ~1000 pages back in (~10 % of its CPU samples,
/// `perf stat -e page-faults`). A 64 MiB trim threshold keeps the block. Setting it stops
/// glibc raising its mmap threshold by itself, so that is set too (32 MiB, its largest): else
/// every frame's ~3.7 MB read-back in `render` is a fresh mapping, faulted in and unmapped.
/// Runs first in `main`.
fn keep_freed_heap_blocks() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters; called first in `main`, while the
    // process has one thread.
    #[expect(unsafe_code, reason = "mallopt(3) has no safe wrapper in std")]
    unsafe {
        libc::mallopt(libc::M_TRIM_THRESHOLD, 64 << 20);
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
    }
}

fn main() -> ExitCode {
    ignore_file_size_signal();
    keep_freed_heap_blocks();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match flag_failure(&e) {
            Some(f) => return fail(&f),
            None => e.exit(),
        },
    };
    quiet_graphics_drivers(&cli);
    if let Err(e) = safe_lirl::sim::math::isa::requested() {
        return fail(&Failure::BadInput(e));
    }
    let result = match cli.command {
        Some(Command::Lessons) => {
            print!("{}", safe_lirl::lesson::listing());
            Ok(0)
        }
        Some(Command::Scenario { name }) => print_scenario(&name),
        Some(Command::Run(args)) => run(&args),
        Some(Command::Train(args)) => train_cmd::train(&args),
        Some(Command::Compare(args)) => compare(&args),
        Some(Command::Render(args)) => render(&args),
        Some(Command::Gui(args)) => gui(&args),
        Some(Command::Sweep(args)) => sweep_cli::sweep(&args),
        None => gui(&cli.gui),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => fail(&f),
    }
}

/// Say the failure in one line on stderr; its exit code.
fn fail(f: &Failure) -> ExitCode {
    eprintln!("safe-lirl: {f}");
    ExitCode::from(f.code())
}
