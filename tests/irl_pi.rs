//! IRL policy iteration (`irl-pi`) and episodic training on the built-in scenarios. Each
//! training run is 5 iterations of 8 episodes of 4 s plus evaluations (about 0.4 s in release).

use crate::common::fixtures::paper;
use safe_lirl::scenario::{self, ControllerKind, Scenario};
use safe_lirl::sim::training::{self, TrainingResult};

fn train(s: &Scenario, iterations: usize) -> TrainingResult {
    training::train(s, ControllerKind::IrlPi, iterations, &mut |_, _| {}).expect("trains")
}

/// Against the nominal gains the study ran (k1 = 1, k2 = 10, k3 = 4, i.e. K = [[1, 0, 0],
/// [0, 5, 2]] at v_r = 0.5), policy iteration ends at least 12 % cheaper than the nominal law
/// on the evaluation starts, with no violation in training or evaluation, on 3 seeds.
#[test]
fn irl_pi_beats_the_studys_nominal_law_after_5_iterations() {
    for seed in [1, 2, 3] {
        let s = paper(&[
            &format!("seed={seed}"),
            "nominal.k1=1",
            "nominal.k2=10",
            "nominal.k3=4",
        ]);
        let r = train(&s, 5);
        let sum = r.summary(&s);
        assert!(
            sum.final_relative_to_nominal <= -0.12,
            "seed {seed}: {:+.1} % vs nominal",
            100.0 * sum.final_relative_to_nominal
        );
        assert_eq!(sum.violations, 0, "seed {seed}");
        assert_eq!(sum.rejected_fits, 0, "seed {seed}");
    }
}

/// With this repository's default nominal gains (k1 = 2, k2 = 4, k3 = 4) the learner still
/// converges to the LQR of the linearised step 1 — which costs more than that nominal law on
/// the evaluation starts. The learner is judged against the LQR: within 12 % of its P and
/// 8 % of its cost.
#[test]
fn irl_pi_converges_to_the_lqr_with_the_default_nominal() {
    let s = paper(&[]);
    let r = train(&s, 5);
    let sum = r.summary(&s);
    let last = r.records.last().unwrap();
    let d = last.p_distance_to_lqr.unwrap();
    assert!(d < 0.12, "‖P − P_LQR‖/‖P_LQR‖ = {d}");
    let vs_lqr = last.eval.cost_feedback / sum.lqr_cost_feedback - 1.0;
    assert!(vs_lqr.abs() < 0.08, "{:+.1} % vs LQR", 100.0 * vs_lqr);
    assert_eq!(sum.violations, 0);
    // Iteration 0 is the nominal law itself, exactly.
    assert_eq!(r.records[0].relative_to_nominal, 0.0);
}

/// Training is a pure function of the scenario and seed.
#[test]
fn training_is_deterministic() {
    let s = paper(&["seed=7"]);
    let a = train(&s, 2);
    let b = train(&s, 2);
    assert_eq!(a.records, b.records);
    assert_eq!(a.policy(), b.policy());
}

/// `[training]` is validated with one line naming the field.
#[test]
fn bad_training_fields_are_named() {
    for (set, field) in [
        ("training.episodes=0", "training.episodes"),
        ("training.start_offset=[0.2, 0.1]", "training.start_offset"),
        ("training.tasks=[5]", "training.tasks"),
        ("training.stride=0", "training.stride"),
    ] {
        let e = Scenario::from_toml_str(scenario::PAPER_TOML, &[set.to_string()]).unwrap_err();
        assert!(e.to_string().contains(field), "{set}: {e}");
    }
}

/// C3 on `reverse-turn.toml`: after training on task 2 (the clockwise circle), task 1's cost
/// rises less with the Fisher prior (λ = 1) than without it.
#[test]
fn the_fisher_prior_reduces_forgetting_on_reverse_turn() {
    let text = include_str!("../assets/scenarios/reverse-turn.toml");
    let forgetting = |lambda: f64| {
        let s = Scenario::from_toml_str(text, &[format!("training.ewc_lambda={lambda}")])
            .expect("valid");
        let r = train(&s, 3);
        let sum = r.summary(&s);
        assert_eq!(sum.violations, 0, "λ = {lambda}");
        sum.forgetting_by_task[0].1
    };
    let (plain, prior) = (forgetting(0.0), forgetting(1.0));
    assert!(
        plain > 0.05,
        "task 1 is forgotten without the prior: {plain:+.3}"
    );
    assert!(
        prior < 0.6 * plain,
        "with λ = 1: {prior:+.3} vs {plain:+.3}"
    );
}

/// With the default nominal gains the gap is mostly on step 1's own cost, not step 2's: on
/// step 1's part of the feedback cost (the cost `irl-pi` minimises) the learner and its LQR
/// are still above the nominal (measured +11.6 … +13.7 % and +9.9 %, seeds 1–5), less than on
/// the whole feedback cost (+17.9 … +20.8 %, LQR +14.7 %), and the parts add up to the whole.
#[test]
fn on_step_1s_own_cost_irl_pi_still_loses_to_the_default_nominal() {
    for seed in [1, 2, 3] {
        let s = paper(&[&format!("seed={seed}")]);
        let r = train(&s, 5);
        let sum = r.summary(&s);
        let last = r.records.last().unwrap();
        let e = &last.eval;
        assert!(
            (e.cost_feedback_step1 + e.cost_feedback_step2 - e.cost_feedback).abs()
                < 1e-9 * e.cost_feedback,
            "seed {seed}: the step parts add up to the whole"
        );
        assert!(
            sum.final_step1_relative_to_nominal > 0.05,
            "seed {seed}: step 1 {:+.1} % vs nominal",
            100.0 * sum.final_step1_relative_to_nominal
        );
        assert!(sum.lqr_step1_relative_to_nominal > 0.05, "seed {seed}");
        assert!(
            sum.final_step1_relative_to_nominal < sum.final_relative_to_nominal,
            "seed {seed}: step 2 adds to the gap"
        );
        assert_eq!(sum.violations, 0, "seed {seed}");
    }
}
