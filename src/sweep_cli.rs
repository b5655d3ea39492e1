//! `safe-lirl sweep` and `safe-lirl sweep merge`: the command line around `batch::sweep`.

use super::ScenarioArgs;
use clap::{Args, Subcommand};
use safe_lirl::exit::Failure;
use safe_lirl::sweep::{self, SweepOptions};
use std::path::PathBuf;

#[derive(Args, Clone)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepCommand {
    #[command(subcommand)]
    merge: Option<SweepSub>,
    #[command(flatten)]
    args: SweepArgs,
}

#[derive(Subcommand, Clone)]
enum SweepSub {
    /// Join the runs.csv of shards (or partial sweeps) of one sweep into one runs.csv and its
    /// summaries, identical to the sweep run in one piece (wall times aside).
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Also draw the figures into DIR/figures/.
        #[arg(long)]
        figures: bool,
    },
}

#[derive(Args, Clone)]
struct SweepArgs {
    #[command(flatten)]
    input: ScenarioArgs,
    /// A grid axis, repeatable (grid = every combination, the first axis outermost):
    /// KEY=V1,V2,... (a list of TOML values), KEY=START:STOP:COUNT (linear) or
    /// KEY=log:START:STOP:COUNT (log-spaced), e.g. --vary step1.lambda=0.05,0.13,0.3
    /// --vary critic.beta_w=0.5:4:8. At most 100000 values an axis, 10000 grid points and
    /// 1000000 rows (points × controllers × seeds × starts).
    #[arg(long, value_name = "KEY=VALUES", allow_hyphen_values = true)]
    vary: Vec<String>,
    /// Controllers, comma-separated (default: all six).
    #[arg(long, allow_hyphen_values = true)]
    controllers: Option<String>,
    /// Seeds: A..B (inclusive), N for 1..N, or a list 1,5,9, at most 1000000 of them
    /// (default: the scenario's seed).
    #[arg(long, allow_hyphen_values = true)]
    seeds: Option<String>,
    /// Random admissible starts per seed: initial poses with robot-frame errors uniform in
    /// the ball of radius --start-fraction·κ1(0) around the reference at t = 0, drawn from the
    /// seed, at most 100000 (default 0: the scenario's initial_pose).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_random_starts)]
    random_starts: Option<usize>,
    /// Part of the initial tube κ1(0) the random starts are drawn inside, in (0, 1) (default
    /// 0.9; only with --random-starts).
    #[arg(long, allow_negative_numbers = true)]
    start_fraction: Option<f64>,
    /// A built-in sweep: `claims` (the claims table of assets/docs/RESULTS.md: proposed,
    /// no-barrier, no-ll, lit and nominal over seeds 1..30 × 20 random starts) or `arm-claims`
    /// (with --scenario assets/scenarios/arm.toml: proposed, no-barrier, no-ll and lit over seeds 1..5
    /// × 20 random starts, --vary bounds.enabled=true,false); explicit flags override its parts.
    #[arg(long)]
    preset: Option<String>,
    /// Run only the K-th of N deterministic slices of the rows (row index mod N = K − 1);
    /// join the shards with `sweep merge`.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    shard: Option<String>,
    /// Skip the rows already in DIR/runs.csv (of the same sweep) and run the rest (not with
    /// --traces). Without it, an --out holding another sweep is refused.
    #[arg(long)]
    resume: bool,
    /// Also write each run's trace, DIR/traces/row_NNNNNN.csv.
    #[arg(long)]
    traces: bool,
    /// Draw the figures into DIR/figures/: box and strip plots of costs and IAE, the rate of
    /// leaving a tube against the first varied key, heat maps for two keys.
    #[arg(long)]
    figures: bool,
    /// Worker threads, 1 to 256 (default: every core, or RAYON_NUM_THREADS, which must then
    /// be a whole number 0 to 256).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_threads)]
    threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "sweep")]
    out: PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn parse_threads(text: &str) -> Result<usize, String> {
    let max = sweep::plan::MAX_THREADS;
    match text.parse::<usize>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        _ => Err(format!("must be a whole number 1 to {max}")),
    }
}

fn parse_random_starts(text: &str) -> Result<usize, String> {
    let max = sweep::plan::MAX_RANDOM_STARTS;
    match text.parse::<usize>() {
        Ok(n) if n <= max => Ok(n),
        _ => Err(format!(
            "must be a whole number 0 to {max} (starts per seed)"
        )),
    }
}

fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// The files a sweep writes in `--out` (checked before it starts).
const SWEEP_FILES: [&str; 4] = ["runs.csv", "sweep.json", "summary.md", "summary.csv"];

pub fn sweep(cmd: &SweepCommand) -> Result<u8, Failure> {
    if let Some(SweepSub::Merge { dirs, out, figures }) = &cmd.merge {
        safe_lirl::preflight::out_dir_unmade(out, &SWEEP_FILES)?;
        let rows = sweep::merge(dirs, out, &command_line(), *figures)?;
        println!(
            "merged {} rows into {}/runs.csv, summary.md and summary.csv",
            rows.len(),
            out.display()
        );
        return Ok(0);
    }
    let a = &cmd.args;
    let opts = SweepOptions {
        scenario: a.input.scenario.clone(),
        seed: a.input.seed,
        sets: a.input.sets.clone(),
        vary: a.vary.clone(),
        controllers: a.controllers.clone(),
        seeds: a.seeds.clone(),
        random_starts: a.random_starts,
        start_fraction: a.start_fraction,
        preset: a.preset.clone(),
        shard: a.shard.clone(),
        resume: a.resume,
        traces: a.traces,
        figures: a.figures,
        threads: a.threads,
        out: a.out.clone(),
        quiet: a.quiet,
        command: command_line(),
    };
    safe_lirl::preflight::out_dir_unmade(&a.out, &SWEEP_FILES)?;
    let outcome = sweep::sweep(&opts)?;
    if !a.quiet {
        print!("{}", sweep::console_summary(&outcome.plan, &outcome.rows));
        println!(
            "ran {} runs in {:.1} s on {} threads ({:.2} runs/s); wrote {}/runs.csv, sweep.json, summary.md, summary.csv{}",
            outcome.ran,
            outcome.wall_s,
            outcome.threads,
            outcome.ran as f64 / outcome.wall_s.max(1e-9),
            a.out.display(),
            if a.figures { ", figures/" } else { "" }
        );
    }
    Ok(0)
}
