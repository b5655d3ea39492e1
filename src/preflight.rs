//! Pre-flight checks: everything a command can refuse is refused before any simulation starts
//! (exit 2, one line naming the option): the output folder (created, writable, no folder
//! where a file goes), the work of `render` (frames, frame rate, traces held in memory), a
//! `gui --start-at` and whether there is a display at all. The scenario's own bounds are the
//! validator's (`sim::config::bounds`).

use crate::exit::Failure;
use crate::headless::{GIF_FPS, RenderOptions, render_kinds};
use crate::scenario::{ControllerKind, MAX_STEPS, Scenario};
use std::path::Path;

/// At most this many frames in one `render` (`--frames`, or the run at `--fps`), and in its GIF.
pub const MAX_FRAMES: u64 = 100_000;
/// At most this many trace rows held in memory by one `render`, over all its controllers
/// (about 420 bytes a row).
pub const MAX_RENDER_TRACE_ROWS: u64 = 1_000_000;

/// A number as a person writes it: `1e308`, not three hundred digits.
fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// Create `dir` (and its parents) and check that it is a writable folder in which none of
/// `files` is a folder: a bad `--out` is bad input, found before any work.
pub fn out_dir(dir: &Path, files: &[&str]) -> Result<(), Failure> {
    let bad = |why: String| Failure::BadInput(format!("--out `{}`: {why}", dir.display()));
    if dir.exists() && !dir.is_dir() {
        return Err(bad("is a file, not a folder".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| bad(format!("cannot create it ({e})")))?;
    let probe = dir.join(format!(".safe-lirl-write-test-{}", std::process::id()));
    std::fs::File::create(&probe).map_err(|e| bad(format!("cannot write in it ({e})")))?;
    // The probe is ours; failing to remove it loses nothing.
    let _ = std::fs::remove_file(&probe);
    for f in files {
        if dir.join(f).is_dir() {
            return Err(bad(format!("`{f}` in it is a folder, where a file goes")));
        }
    }
    Ok(())
}

/// [`out_dir`] without creating anything new: for a command that validates its own input
/// later and must leave no folder behind when it refuses (`sweep`). A missing `dir` must lie
/// under a writable folder (its nearest existing ancestor).
pub fn out_dir_unmade(dir: &Path, files: &[&str]) -> Result<(), Failure> {
    if dir.exists() {
        return out_dir(dir, files);
    }
    let bad = |why: String| Failure::BadInput(format!("--out `{}`: {why}", dir.display()));
    let ancestor = dir
        .ancestors()
        .skip(1)
        .map(|a| {
            if a.as_os_str().is_empty() {
                Path::new(".")
            } else {
                a
            }
        })
        .find(|a| a.exists());
    match ancestor {
        Some(a) if !a.is_dir() => Err(bad(format!(
            "cannot create it (`{}` is a file, not a folder)",
            a.display()
        ))),
        Some(a) => {
            let probe = a.join(format!(".safe-lirl-write-test-{}", std::process::id()));
            std::fs::File::create(&probe)
                .map_err(|e| bad(format!("cannot create it in `{}` ({e})", a.display())))?;
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        None => Ok(()),
    }
}

/// Frame counts and rates of a `render` of `kind` on `scenario`, before anything is simulated:
/// frames never past the run's end nor faster than its trace records, at most [`MAX_FRAMES`],
/// and the traces of every controller it simulates within [`MAX_RENDER_TRACE_ROWS`].
pub fn render(
    scenario: &Scenario,
    kind: ControllerKind,
    opts: &RenderOptions,
) -> Result<(), Failure> {
    let controllers = render_kinds(kind, opts.ablations).len();
    let (fps, frames, figures_only) = (opts.fps, opts.frames, opts.figures_only);
    let gif_fps = opts.gif.then_some(GIF_FPS);
    let rows_each = (scenario.steps() as u64).div_ceil(scenario.record_every as u64);
    let rows = rows_each.saturating_mul(controllers as u64);
    if rows > MAX_RENDER_TRACE_ROWS {
        return Err(Failure::BadInput(format!(
            "render: {controllers} traces of {rows_each} rows ({rows} in memory); at most \
             {MAX_RENDER_TRACE_ROWS} — raise record_every, shorten duration or drop --ablations"
        )));
    }
    let sample_rate = 1.0 / (scenario.dt * scenario.record_every as f64);
    let run_frames = |rate: f64| (scenario.duration * rate).round();
    if !figures_only {
        if fps > sample_rate * (1.0 + 1e-9) {
            return Err(Failure::BadInput(format!(
                "--fps `{}`: at most the trace's {sample_rate} samples per simulated second \
                 (1 / (dt · record_every))",
                num(fps)
            )));
        }
        let whole = run_frames(fps);
        if whole > MAX_FRAMES as f64 {
            return Err(Failure::BadInput(format!(
                "--fps `{}`: {whole} frames over the run's {} s; at most {MAX_FRAMES} — lower \
                 --fps or pass --frames",
                num(fps),
                scenario.duration
            )));
        }
        if let Some(n) = frames
            && n as f64 > whole
        {
            return Err(Failure::BadInput(format!(
                "--frames `{n}`: the run has {whole} frames at --fps {fps} ({} s); a render stops \
                 at the run's end",
                scenario.duration
            )));
        }
    }
    if let Some(rate) = gif_fps
        && run_frames(rate) > MAX_FRAMES as f64
    {
        return Err(Failure::BadInput(format!(
            "--gif: {} frames at {rate} per simulated second; at most {MAX_FRAMES} — shorten \
             duration",
            run_frames(rate)
        )));
    }
    Ok(())
}

/// `gui --start-at T`: a whole number of steps (like `duration`), at most [`MAX_STEPS`] of
/// them simulated before the window opens.
pub fn start_at(scenario: &Scenario, t: f64) -> Result<(), Failure> {
    if let Err(n) = crate::sim::config::whole_steps(t, scenario.dt) {
        return Err(Failure::BadInput(format!(
            "--start-at `{t}`: must be a whole number of steps of dt = {} (it is {} steps)",
            scenario.dt,
            num(n)
        )));
    }
    let steps = t / scenario.dt;
    if steps > MAX_STEPS as f64 {
        return Err(Failure::BadInput(format!(
            "--start-at `{t}`: {steps:e} steps of dt = {}; at most {MAX_STEPS}",
            scenario.dt
        )));
    }
    Ok(())
}

/// The window needs a display: on Linux and the BSDs an X11 or Wayland one named by the
/// environment. Checked before anything is simulated (exit 4).
pub fn display() -> Result<(), Failure> {
    if cfg!(all(unix, not(target_os = "macos"), not(target_os = "ios"))) {
        let set = |var: &str| std::env::var_os(var).is_some_and(|v| !v.is_empty());
        if !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
            return Err(Failure::NoWindow(
                "no display (neither DISPLAY nor WAYLAND_DISPLAY is set); use `safe-lirl run` or \
                 `safe-lirl render` for headless runs"
                    .into(),
            ));
        }
    }
    Ok(())
}
