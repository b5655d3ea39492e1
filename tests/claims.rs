//! The paper's claims on the built-in scenarios (METHOD.md 2.3), and the core's learning and
//! determinism properties. Each run is a whole 50 s simulation: run in release
//! (`cargo test --release`).

use crate::common::fixtures::paper;
use safe_lirl::output::Summary;
use safe_lirl::scenario::{self, ControllerKind, Scenario};
use safe_lirl::sim::{Simulation, Status};

fn run(s: &Scenario, kind: ControllerKind) -> (Simulation, Summary) {
    let mut sim = Simulation::new(s, kind);
    sim.run();
    let summary = Summary::of(&sim, 0.0);
    (sim, summary)
}

/// C1: the proposed controller never leaves either tube, with both error models.
#[test]
fn c1_proposed_stays_inside_both_tubes_with_both_error_models() {
    for model in ["robot_frame", "look_ahead"] {
        let s = paper(&[&format!("method.error_model=\"{model}\"")]);
        let (sim, sum) = run(&s, ControllerKind::Proposed);
        assert_eq!(sim.status, Status::Finished, "{model}");
        assert_eq!(
            sum.totals.violations, 0,
            "{model}: first violation at {:?}",
            sum.totals.first_violation_time_s
        );
        assert!(sum.totals.max_tube_ratio_1 < 1.0 && sum.totals.max_tube_ratio_2 < 1.0);
    }
}

/// C1': without the barrier the same controller, learning unbounded as in the paper, leaves a
/// tube in the default scenario. (With the default learning bounds it stays inside from this
/// start: README, "Safe under learning".)
#[test]
fn c1_prime_no_barrier_leaves_a_tube() {
    let (_, sum) = run(&paper(&["bounds.enabled=false"]), ControllerKind::NoBarrier);
    assert!(
        sum.totals.violations > 0,
        "no-barrier stayed inside: ratios {} {}",
        sum.totals.max_tube_ratio_1,
        sum.totals.max_tube_ratio_2
    );
}

/// C2: proposed is cheaper than lit on the cost it minimises (feedback-only penalty).
#[test]
fn c2_proposed_costs_less_than_lit_on_the_feedback_cost() {
    let s = paper(&[]);
    let (_, p) = run(&s, ControllerKind::Proposed);
    let (_, l) = run(&s, ControllerKind::Lit);
    assert!(!l.diverged);
    println!(
        "feedback cost ratio {:.3}, whole-command {:.3}, IAE ratio {:.3}",
        p.totals.cumulative_cost_feedback / l.totals.cumulative_cost_feedback,
        p.totals.cumulative_cost / l.totals.cumulative_cost,
        p.totals.iae / l.totals.iae
    );
    assert!(p.totals.cumulative_cost_feedback < l.totals.cumulative_cost_feedback);
}

/// C3 (weights): in `forgetting.toml` lifelong learning keeps the critics closer to their
/// task-1 anchor through task 2 and the revisit than `no-ll` does.
#[test]
fn c3_lifelong_learning_keeps_the_critic_near_its_task_1_anchor() {
    let s = Scenario::from_toml_str(scenario::FORGETTING_TOML, &[]).unwrap();
    let (_, ll) = run(&s, ControllerKind::Proposed);
    let (_, no) = run(&s, ControllerKind::NoLl);
    for seg in 1..ll.tasks.len() {
        let (a, b) = (
            ll.tasks[seg].critic_distance_to_first_task_anchor.unwrap(),
            no.tasks[seg].critic_distance_to_first_task_anchor.unwrap(),
        );
        println!(
            "segment {seg}: distance to the task-1 anchor {a:.4} (LL) vs {b:.4} (no LL); revisit IAE {:.5} vs {:.5}",
            ll.tasks[seg].totals.iae, no.tasks[seg].totals.iae
        );
        assert!(a < b, "segment {seg}: {a} vs {b}");
    }
}

/// A frozen policy (`nominal`: the actors never learn): the critics' Bellman error falls.
#[test]
fn frozen_policy_critic_bellman_error_falls() {
    let s = paper(&[
        "duration=20.0",
        "schedule.segments=[{task=0,start=0.0,end=20.0}]",
    ]);
    let mut sim = Simulation::new(&s, ControllerKind::Nominal);
    sim.run();
    let samples = &sim.trace.samples;
    let mean = |a: f64, b: f64, f: fn(&safe_lirl::sim::run::trace::Sample) -> f64| {
        let xs: Vec<f64> = samples
            .iter()
            .filter(|x| x.t >= a && x.t < b)
            .map(f)
            .collect();
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    for (name, f) in [
        (
            "ε̂_B1",
            (|x: &safe_lirl::sim::run::trace::Sample| x.bellman_error_1.abs()) as fn(&_) -> f64,
        ),
        ("ε̂_B2", |x: &safe_lirl::sim::run::trace::Sample| {
            x.bellman_error_2.abs()
        }),
    ] {
        let (early, late) = (mean(0.06, 1.0, f), mean(15.0, 20.0, f));
        println!("{name}: mean |ε| {early:.5} → {late:.5}");
        assert!(late < 0.5 * early, "{name}: {early} → {late}");
    }
}

/// The identifier's estimate converges on the robot with the default friction, and ĝ keeps
/// the sign pattern of g = M⁻¹B = [[+, +], [+, −]].
#[test]
fn identifier_converges_and_keeps_the_sign_of_g() {
    let s = paper(&[
        "duration=20.0",
        "schedule.segments=[{task=0,start=0.0,end=20.0}]",
    ]);
    let mut sim = Simulation::new(&s, ControllerKind::Nominal);
    let mut worst_late = 0.0f64;
    while sim.step() {
        if sim.time() > 5.0 {
            worst_late = worst_late.max((sim.plant.x2() - sim.identifier.nu_hat).norm());
        }
    }
    assert!(worst_late < 1e-3, "‖ν − ν̂‖ after 5 s up to {worst_late}");
    let (q, nu) = (sim.plant.x1(), sim.plant.x2());
    let input = safe_lirl::sim::plant::Plant::identifier_input(sim.scenario.plant.kind, &q, &nu);
    let est = sim.identifier.estimate(&input, &nu);
    let g = sim.true_g2();
    for i in 0..2 {
        for j in 0..2 {
            assert_eq!(
                est.g[(i, j)].signum(),
                g[(i, j)].signum(),
                "ĝ{i}{j} = {} vs g = {}",
                est.g[(i, j)],
                g[(i, j)]
            );
        }
    }
}

/// Same scenario and seed: the same digest; another seed: another digest.
#[test]
fn same_seed_same_digest_other_seed_other_digest() {
    let s = paper(&[
        "duration=5.0",
        "schedule.segments=[{task=0,start=0.0,end=5.0}]",
    ]);
    let (a, _) = run(&s, ControllerKind::Proposed);
    let (b, _) = run(&s, ControllerKind::Proposed);
    assert_eq!(a.trace_digest(), b.trace_digest());
    let mut s2 = s.clone();
    s2.seed += 1;
    let (c, _) = run(&s2, ControllerKind::Proposed);
    assert_ne!(a.trace_digest(), c.trace_digest());
}

/// The semi-implicit step-2 safety term at dt = 1 ms tracks an explicit run at dt = 0.2 ms.
#[test]
fn semi_implicit_safety_matches_a_fine_explicit_run() {
    let base = [
        "duration=20.0",
        "schedule.segments=[{task=0,start=0.0,end=20.0}]",
        "step2.lambda=1.0",
    ];
    let mut a = base.to_vec();
    a.push("method.step2_safety=\"semi_implicit\"");
    let mut b = base.to_vec();
    b.extend([
        "method.step2_safety=\"explicit\"",
        "dt=0.0002",
        "record_every=50",
    ]);
    let (sa, ra) = run(&paper(&a), ControllerKind::Nominal);
    let (sb, rb) = run(&paper(&b), ControllerKind::Nominal);
    assert_eq!(sa.status, Status::Finished);
    assert_eq!(sb.status, Status::Finished);
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-12);
    assert!(
        rel(ra.totals.iae, rb.totals.iae) < 0.01,
        "IAE {} vs {}",
        ra.totals.iae,
        rb.totals.iae
    );
    assert!(
        rel(ra.totals.iae_velocity, rb.totals.iae_velocity) < 0.05,
        "IAE ζ2 {} vs {}",
        ra.totals.iae_velocity,
        rb.totals.iae_velocity
    );
    let (pa, pb) = (sa.plant.x1(), sb.plant.x1());
    assert!((pa - pb).norm() < 1e-3, "final pose {pa} vs {pb}");
}

/// C5 (curvature): once it has learned, the step-1 critic's value curves upward around zero
/// error, V̂(+d) + V̂(−d) − 2V̂(0) > 0 along each error axis (the slope is printed, not asserted:
/// README, claims table).
#[test]
fn c5_learned_critic_value_grows_with_the_error() {
    let s = paper(&[
        "duration=20.0",
        "schedule.segments=[{task=0,start=0.0,end=20.0}]",
    ]);
    let mut sim = Simulation::new(&s, ControllerKind::Nominal);
    sim.run();
    let safe_lirl::sim::controller::Controller::Proposed(c) = &sim.controller else {
        unreachable!()
    };
    let r = sim.last.reference;
    let kappa = sim.last.kappa1;
    let f = c.critic1.features;
    let (sp, cp) = r.psi.sin_cos();
    let ctx = [
        r.jet.p.x / s.method.position_scale,
        r.jet.p.y / s.method.position_scale,
        sp,
        cp,
    ];
    let value = |z: [f64; 3]| {
        let mut phi = vec![0.0; f.n_in()];
        let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
        f.eval(&z, &ctx, kappa, &mut phi, &mut a, &mut b);
        c.critic1.value(&phi)
    };
    let v0 = value([0.0; 3]);
    for axis in 0..3 {
        let d = 0.5 * kappa;
        let (mut zp, mut zm) = ([0.0; 3], [0.0; 3]);
        zp[axis] = d;
        zm[axis] = -d;
        let (vp, vm) = (value(zp) - v0, value(zm) - v0);
        let curvature = (vp + vm) / (d * d);
        println!(
            "axis {axis}: V̂(+d) − V̂0 = {vp:.6}, V̂(−d) − V̂0 = {vm:.6}, curvature {curvature:.6}"
        );
        assert!(curvature > 0.0, "axis {axis}: curvature {curvature}");
    }
}
