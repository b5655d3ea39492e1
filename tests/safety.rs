//! Safe under learning from random admissible starts (README "Safe under learning"): the
//! default `proposed`, `no-ll` and `no-svd` stay inside both tubes from a fixed set of random
//! starts; with both fixes switched off the mechanism of the failure is reproduced; with the
//! projection no weight norm exceeds its bound. Run in release (`cargo test --release`).

use crate::common::fixtures::paper;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use safe_lirl::output::Summary;
use safe_lirl::scenario::{ControllerKind, Scenario};
use safe_lirl::sim::safety::start::random_admissible_pose;
use safe_lirl::sim::{Simulation, Status};

/// Start i of a set: pose and run seeded by `base + i`.
fn start(base: &Scenario, seed: u64) -> Scenario {
    let mut s = base.clone();
    s.initial_pose = random_admissible_pose(base, 0.9, &mut ChaCha8Rng::seed_from_u64(seed));
    s.seed = seed;
    s
}

/// The example: with both fixes off, `proposed` diverges after ~16 s from here.
const FAILING: [&str; 2] = ["initial_pose=[0.6973,2.6166,0.7673]", "seed=102"];
const FIXES_OFF: [&str; 2] = ["method.barrier=\"paper\"", "bounds.enabled=false"];

#[test]
fn defaults_stay_inside_both_tubes_from_random_admissible_starts() {
    let base = paper(&[]);
    let starts: Vec<Scenario> = (0..20).map(|i| start(&base, 500 + i)).collect();
    for kind in [
        ControllerKind::Proposed,
        ControllerKind::NoLl,
        ControllerKind::NoSvd,
    ] {
        let bad: Vec<String> = starts
            .par_iter()
            .filter_map(|s| {
                let mut sim = Simulation::new(s, kind);
                sim.run();
                let sum = Summary::of(&sim, 0.0);
                (sim.status != Status::Finished || sum.totals.violations > 0).then(|| {
                    format!(
                        "{kind} from {:?} seed {}: {:?}, {} violating steps",
                        s.initial_pose, s.seed, sim.status, sum.totals.violations
                    )
                })
            })
            .collect();
        assert!(bad.is_empty(), "{bad:#?}");
    }
}

#[test]
fn the_defaults_are_safe_from_the_failing_start() {
    let s = paper(&FAILING);
    let mut sim = Simulation::new(&s, ControllerKind::Proposed);
    sim.run();
    assert_eq!(sim.status, Status::Finished);
    assert_eq!(sim.metrics.whole.totals.violations, 0);
}

/// With both fixes off: the learned ω cancels the nominal's ω feedback, the safety term has no
/// ω part while the lateral error parks, and the run leaves the tube and diverges.
#[test]
fn with_the_fixes_off_learning_cancels_the_nominal_and_the_barrier_cannot_push() {
    let mut sets = FAILING.to_vec();
    sets.extend(FIXES_OFF);
    let s = paper(&sets);
    let mut sim = Simulation::new(&s, ControllerKind::Proposed);
    sim.run();
    assert!(
        matches!(sim.status, Status::Diverged { .. }),
        "{:?}",
        sim.status
    );
    assert!(sim.metrics.whole.totals.max_tube_ratio_1 > 1.0);
    let parked: Vec<_> = sim
        .trace
        .samples
        .iter()
        .filter(|x| x.t >= 8.0 && x.t <= 16.0)
        .collect();
    assert!(!parked.is_empty());
    for x in &parked {
        // The lateral error parks at a sideways offset; e1 and e3 are near zero.
        assert!(
            x.e2.abs() > 0.15 && x.e1.abs() < 0.05 && x.e3.abs() < 0.05,
            "{x:?}"
        );
        // The learned ω cancels the nominal's ω feedback (to within 10 %)...
        assert!(
            (x.omega_learned + x.omega_feedback).abs() < 0.1 * x.omega_feedback.abs(),
            "t = {}: learned {} vs feedback {}",
            x.t,
            x.omega_learned,
            x.omega_feedback
        );
        // ...and the paper's safety term has no ω part to push the lateral error back.
        assert!(
            x.omega_safety.abs() < 0.01,
            "t = {}: {}",
            x.t,
            x.omega_safety
        );
    }
    // The learning bound alone keeps this start inside both tubes...
    let mut sets = FAILING.to_vec();
    sets.push("method.barrier=\"paper\"");
    let mut sim = Simulation::new(&paper(&sets), ControllerKind::Proposed);
    sim.run();
    assert_eq!(sim.status, Status::Finished, "bound only");
    assert_eq!(sim.metrics.whole.totals.violations, 0, "bound only");
    // ...the heading-folded barrier alone (default c = 0.05) holds tube 1, where the paper's
    // barrier let ‖ζ1‖/κ1 run past 1 (tube 2 is lost later: README, "Safe under learning").
    let mut sets = FAILING.to_vec();
    sets.push("bounds.enabled=false");
    let mut sim = Simulation::new(&paper(&sets), ControllerKind::Proposed);
    sim.run();
    assert!(
        sim.metrics.whole.totals.max_tube_ratio_1 < 1.0,
        "folded barrier only: ‖ζ1‖/κ1 up to {}",
        sim.metrics.whole.totals.max_tube_ratio_1
    );
}

/// Property over random runs: with the projection on, no network's weight norm ever exceeds
/// its ball (radii and starts drawn at random; every recorded sample checked).
#[test]
fn projected_weight_norms_never_exceed_their_bounds() {
    use rand::RngExt;
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let cases: Vec<(Scenario, f64, f64)> = (0..8)
        .map(|i| {
            let actor = rng.random_range(2.0..6.0);
            let critic = rng.random_range(3.0..7.0);
            let base = paper(&[
                "duration=10",
                &format!("bounds.actor_radius={actor}"),
                &format!("bounds.critic_radius={critic}"),
            ]);
            (start(&base, 900 + i), actor, critic)
        })
        .collect();
    cases.par_iter().for_each(|(s, actor, critic)| {
        let mut sim = Simulation::new(s, ControllerKind::Proposed);
        sim.run();
        let tol = 1e-9;
        for x in &sim.trace.samples {
            assert!(x.actor1_norm <= actor + tol && x.actor2_norm <= actor + tol);
            assert!(x.critic1_norm <= critic + tol && x.critic2_norm <= critic + tol);
        }
        // The balls are small enough to bite: some network sat on its bound.
        let w = sim.controller.weight_norms();
        assert!(
            w.iter()
                .zip([critic, actor, critic, actor])
                .any(|(n, r)| *n > 0.99 * r),
            "{w:?} vs {actor} / {critic}"
        );
    });
}
