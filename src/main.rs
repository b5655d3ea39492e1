//! The `safe-lirl` command line: run, compare, print the default scenario.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use safe_lirl::output::{self, Summary};
use safe_lirl::scenario::{self, ControllerKind, Scenario, ScenarioError};
use safe_lirl::sim::{Simulation, Status};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Exit code for bad input (a bad scenario, flag or file).
const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a run that diverged (written up to the step it diverged).
const EXIT_DIVERGED: u8 = 3;

#[derive(Parser)]
#[command(
    name = "safe-lirl",
    version,
    about = "Safe lifelong integral reinforcement learning for optimal trajectory tracking: a simulator",
    long_about = "Safe lifelong integral reinforcement learning for optimal trajectory tracking: a \
wheeled robot follows a reference inside constraint tubes that shrink over time, actor-critic \
networks learn online from the integral Bellman error, a barrier keeps the errors in the tubes \
and a Fisher-information penalty keeps the critic from forgetting earlier tasks.\n\n\
Without a subcommand it runs the built-in paper scenario headless into ./out.\n\n\
Exit codes: 0 a completed run (violations are results), 2 bad input, 3 a diverged run."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print a built-in scenario as TOML (copy it, edit it, pass it to --scenario).
    Scenario {
        /// Which built-in scenario: paper, paper-literal or forgetting.
        #[arg(default_value = "paper")]
        name: String,
    },
    /// Run one controller headless; write DIR/trace.csv and DIR/summary.json.
    Run(RunArgs),
    /// Run all six controllers on the same scenario and seed; write per-controller outputs
    /// and DIR/comparison.{csv,md}.
    Compare(CommonArgs),
}

#[derive(Args, Clone)]
struct CommonArgs {
    /// Scenario file, or a built-in name: paper (default), paper-literal, forgetting.
    #[arg(long, default_value = "paper")]
    scenario: String,
    /// Seed of the run's one RNG (overrides the scenario's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Override a scenario value by its dotted TOML key, e.g. --set step1.lambda=0.2
    /// --set initial_pose=[1,2,0.4] --set tasks.1.plant.mass=14 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Output folder.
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
    /// Controller: proposed, lit, no-barrier, no-ll, no-svd, nominal (default: the scenario's).
    #[arg(long)]
    controller: Option<String>,
}

/// An error already explained to the user, with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Failure {
            code: EXIT_BAD_INPUT,
            message: e.to_string(),
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure {
            code: 1,
            message: format!("{e:#}"),
        }
    }
}

fn builtin(name: &str) -> Option<&'static str> {
    match name {
        "paper" => Some(scenario::PAPER_TOML),
        "paper-literal" => Some(scenario::PAPER_LITERAL_TOML),
        "forgetting" => Some(scenario::FORGETTING_TOML),
        _ => None,
    }
}

fn load(args: &CommonArgs) -> Result<Scenario, Failure> {
    let mut sets = args.sets.clone();
    if let Some(seed) = args.seed {
        sets.push(format!("seed={seed}"));
    }
    let scenario = match builtin(&args.scenario) {
        Some(text) => Scenario::from_toml_str(text, &sets)?,
        None => Scenario::from_file(std::path::Path::new(&args.scenario), &sets)?,
    };
    Ok(scenario)
}

fn parse_controller(name: &str) -> Result<ControllerKind, Failure> {
    ControllerKind::parse(name).ok_or_else(|| Failure {
        code: EXIT_BAD_INPUT,
        message: format!(
            "--controller `{name}`: must be one of {}",
            ControllerKind::ALL.map(|k| k.name()).join(", ")
        ),
    })
}

/// Run one controller to the end; the summary and whether it diverged.
fn simulate(scenario: &Scenario, kind: ControllerKind) -> (Simulation, Summary) {
    let start = Instant::now();
    let mut sim = Simulation::new(scenario, kind);
    sim.run();
    let wall = start.elapsed().as_secs_f64();
    let summary = Summary::of(&sim, wall);
    (sim, summary)
}

fn run(args: &RunArgs) -> Result<u8, Failure> {
    let scenario = load(&args.common)?;
    let kind = match &args.controller {
        Some(name) => parse_controller(name)?,
        None => scenario.controller,
    };
    let (sim, summary) = simulate(&scenario, kind);
    output::write_run(&sim, &summary, &args.common.out)
        .with_context(|| format!("writing {}", args.common.out.display()))?;
    if !args.common.quiet {
        print!("{}", summary.table());
        println!(
            "wrote {}/trace.csv and summary.json",
            args.common.out.display()
        );
    }
    Ok(exit_for(&sim))
}

fn exit_for(sim: &Simulation) -> u8 {
    match &sim.status {
        Status::Diverged { step, t, reason } => {
            eprintln!(
                "safe-lirl: {} diverged at step {step} (t = {t:.3} s): {reason}",
                sim.kind
            );
            EXIT_DIVERGED
        }
        _ => 0,
    }
}

fn compare(args: &CommonArgs) -> Result<u8, Failure> {
    let scenario = load(args)?;
    let results: Vec<(Simulation, Summary)> = std::thread::scope(|scope| {
        let handles: Vec<_> = ControllerKind::ALL
            .iter()
            .map(|&kind| {
                let scenario = &scenario;
                scope.spawn(move || simulate(scenario, kind))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    });
    let mut code = 0;
    for (sim, summary) in &results {
        let dir = args.out.join(sim.kind.name());
        output::write_run(sim, summary, &dir)
            .with_context(|| format!("writing {}", dir.display()))?;
        code = code.max(exit_for(sim));
    }
    let summaries: Vec<Summary> = results.into_iter().map(|(_, s)| s).collect();
    let rows = output::comparison(&summaries);
    let title = format!("`{}`, seed {}", scenario.name, scenario.seed);
    output::write_comparison(&rows, &title, &args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    if !args.quiet {
        println!(
            "{:<11} {:>8} {:>8} {:>10} {:>7} {:>10} {:>7} {:>8} {:>8} {:>5} {:>10}",
            "controller",
            "IAE ζ1",
            "IAE ζ2",
            "cost(fb)",
            "vs lit",
            "cost(all)",
            "vs lit",
            "‖ζ1‖/κ1",
            "‖ζ2‖/κ2",
            "viol",
            "revisit IAE"
        );
        for r in &rows {
            println!(
                "{:<11} {:>8.4} {:>8.4} {:>10.4} {:>7.3} {:>10.4} {:>7.3} {:>8.3} {:>8.3} {:>5} {:>10.4}",
                r.controller,
                r.iae,
                r.iae_velocity,
                r.cumulative_cost_feedback,
                r.cost_feedback_vs_lit,
                r.cumulative_cost,
                r.cost_vs_lit,
                r.max_tube_ratio_1,
                r.max_tube_ratio_2,
                r.violations,
                r.last_segment_iae
            );
        }
        println!(
            "wrote {}/comparison.csv, comparison.md and one folder per controller",
            args.out.display()
        );
    }
    Ok(code)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Scenario { name }) => match builtin(&name) {
            Some(text) => {
                print!("{text}");
                Ok(0)
            }
            None => Err(Failure {
                code: EXIT_BAD_INPUT,
                message: format!(
                    "scenario `{name}`: must be one of paper, paper-literal, forgetting"
                ),
            }),
        },
        Some(Command::Run(args)) => run(&args),
        Some(Command::Compare(args)) => compare(&args),
        None => run(&RunArgs {
            common: CommonArgs {
                scenario: "paper".into(),
                seed: None,
                sets: Vec::new(),
                out: PathBuf::from("out"),
                quiet: false,
            },
            controller: None,
        }),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("safe-lirl: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
