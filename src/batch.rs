//! Headless runs: one controller, or all six on the same scenario and seed, with their
//! outputs written (trace CSV, summary JSON, comparison tables). The command line, and any
//! other front end, calls these.

use crate::exit::{self, Failure};
use crate::output::{self, Summary};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::Simulation;
use anyhow::Context;
use std::path::Path;
use web_time::Instant;

/// Run one controller to the end; the simulation and its summary.
pub fn simulate(scenario: &Scenario, kind: ControllerKind) -> (Simulation, Summary) {
    let start = Instant::now();
    let mut sim = Simulation::new(scenario, kind);
    sim.run();
    let wall = start.elapsed().as_secs_f64();
    let summary = Summary::of(&sim, wall);
    (sim, summary)
}

/// Run each of `kinds` on `scenario`, one thread each, in the order given.
pub fn simulate_all(scenario: &Scenario, kinds: &[ControllerKind]) -> Vec<(Simulation, Summary)> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = kinds
            .iter()
            .map(|&kind| scope.spawn(move || simulate(scenario, kind)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    })
}

/// A finished `run`: the summary, and the exit code (3 if it diverged).
pub struct RunOutcome {
    pub summary: Summary,
    pub code: u8,
}

/// Run one controller and write `out/trace.csv` (streamed as it runs) and `out/summary.json`.
pub fn run(scenario: &Scenario, kind: ControllerKind, out: &Path) -> Result<RunOutcome, Failure> {
    let (sim, summary) = run_streaming(Simulation::new(scenario, kind), out)?;
    let code = exit::runs_code([&sim]);
    Ok(RunOutcome { summary, code })
}

/// Run `sim` to the end, writing each trace row to `dir/trace.csv` as it is recorded (the
/// trace is not kept, so memory stays flat however long the run), then `dir/summary.json`.
/// The digest is the simulation's own, taken step by step. A write that fails ends the run
/// there with what was written kept (exit 1).
pub fn run_streaming(sim: Simulation, dir: &Path) -> Result<(Simulation, Summary), Failure> {
    run_streaming_with(sim, dir, None)
}

/// [`run_streaming`], recording in `summary.json` the policy that ran (`run --policy`).
pub fn run_streaming_with(
    mut sim: Simulation,
    dir: &Path,
    policy: Option<crate::output::PolicyUsed>,
) -> Result<(Simulation, Summary), Failure> {
    let start = Instant::now();
    let path = dir.join("trace.csv");
    let writing = || format!("writing {}", path.display());
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let file = std::fs::File::create(&path).with_context(writing)?;
    let mut csv = csv::Writer::from_writer(std::io::BufWriter::new(file));
    loop {
        let more = sim.step();
        for sample in sim.trace.samples.drain(..) {
            csv.serialize(sample).with_context(writing)?;
        }
        if !more {
            break;
        }
    }
    csv.flush().with_context(writing)?;
    let mut summary = Summary::of(&sim, start.elapsed().as_secs_f64());
    summary.policy = policy;
    output::write_summary(&summary, dir)?;
    Ok((sim, summary))
}

/// A finished `compare`: the table as the console shows it, and the exit code.
pub struct CompareOutcome {
    pub console_table: String,
    pub code: u8,
}

/// Run all six controllers on the same scenario and seed; write one folder per controller and
/// `out/comparison.{csv,md}`.
pub fn compare(scenario: &Scenario, out: &Path) -> Result<CompareOutcome, Failure> {
    // One thread per controller, each streaming its trace into its own folder.
    let results: Vec<(Simulation, Summary)> = std::thread::scope(|scope| {
        let handles: Vec<_> = ControllerKind::ALL
            .iter()
            .map(|&kind| {
                let dir = out.join(kind.name());
                scope.spawn(move || run_streaming(Simulation::new(scenario, kind), &dir))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect::<Result<_, _>>()
    })?;
    let code = exit::runs_code(results.iter().map(|(sim, _)| sim));
    let summaries: Vec<Summary> = results.into_iter().map(|(_, s)| s).collect();
    let rows = output::comparison(&summaries);
    let title = format!("`{}`, seed {}", scenario.name, scenario.seed);
    output::write_comparison(&rows, &title, out)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(CompareOutcome {
        console_table: output::comparison_console(&rows),
        code,
    })
}
