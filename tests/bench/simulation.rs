//! `cargo bench --bench simulation`: one controller step, and a whole default run (50 s at
//! dt = 1 ms) for each controller.

use safe_lirl::scenario::{ControllerKind, Scenario};
use safe_lirl::sim::Simulation;

fn main() {
    divan::main();
}

/// One step of the proposed controller in the middle of the default run.
#[divan::bench]
fn proposed_step(bencher: divan::Bencher) {
    let s = Scenario::paper();
    let mut sim = Simulation::new(&s, ControllerKind::Proposed);
    for _ in 0..5_000 {
        sim.step();
    }
    bencher.bench_local(|| divan::black_box(sim.step()));
}

/// The whole default run (50 000 steps) of each controller.
#[divan::bench(args = ["proposed", "lit", "nominal"], sample_count = 5)]
fn whole_run(name: &str) {
    let s = Scenario::paper();
    let kind = ControllerKind::parse(name).expect("a controller name");
    let mut sim = Simulation::new(&s, kind);
    sim.run();
    divan::black_box(sim.trace_digest());
}
