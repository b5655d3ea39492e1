//! What a lesson's learning gives its check: the training a preset asks for (`[preset.train]`,
//! `safe-lirl train` with the same scenario and seed, TRAINING.md) with its numbers against the
//! tuned law, and the discounted step-1 LQR at the live γ1 against the same law
//! (`training::task_reference`, METHOD.md 1.11). The tuned law is the preset scenario's own
//! nominal law: its file or built-in without the preset's `set`.

use super::Lesson;
pub use super::numbers::{LqrNow, Trained};
use crate::scenario::{ControllerKind, LIVE_TUNABLES, Scenario, ScenarioError};
use crate::sim::Simulation;
use crate::sim::controller::Controller;
use crate::sim::controller::irl_pi::linear::LinearGains;
use crate::sim::controller::irl_pi::{IrlPi, Policy};
use crate::sim::training::{self, TrainingResult};

/// The lesson's tuned law's scenario: the preset's without its `set`.
pub fn tuned_base(lesson: &Lesson) -> Result<Scenario, ScenarioError> {
    crate::scenario::load(&lesson.preset.scenario, &[])
        .map_err(|e| ScenarioError(format!("lesson field `preset.scenario`: {e}")))
}

/// `base` with the live values of `live` (γ1, λ1, … as the sliders have them) and its seed.
fn with_live(base: &Scenario, live: &Scenario) -> Scenario {
    let mut s = base.clone();
    for t in LIVE_TUNABLES {
        if let (Some(v), Some(slot)) = (live.live_value(t.key), s.live_value_mut(t.key)) {
            *slot = v;
        }
    }
    s.seed = live.seed;
    s
}

/// The LQR at `live`'s γ1 against the tuned law of `base` (a few frozen evaluation runs).
pub fn lqr_now(base: &Scenario, live: &Scenario) -> Result<LqrNow, ScenarioError> {
    if live.plant.kind == crate::scenario::PlantKind::Arm {
        // The panel's LQR is set against the robot's tuned gain family (`train` has the arm's).
        return Err(ScenarioError(
            "field `plant.kind` = \"arm\": the panel's LQR is against the robot's gain family; `safe-lirl train --scenario arm` gives the arm's".into(),
        ));
    }
    let s = with_live(base, live);
    let r = training::task_reference(&s, 0)?;
    let tuned_k = LinearGains::nominal(&s.nominal, r.v_r).k;
    Ok(LqrNow {
        gamma: s.step1.gamma,
        k: r.lqr_k,
        tuned_k,
        p: r.lqr_p,
        cost: r.lqr.cost_feedback,
        tuned_cost: r.nominal.cost_feedback,
    })
}

/// The controller running `policy` (`irl-pi` or `gain-search`) on `s`, from t = 0.
pub fn controller(s: &Scenario, policy: &Policy) -> Controller {
    let mut c = IrlPi::new(s);
    c.set_policy(policy.clone());
    Controller::IrlPi(Box::new(c))
}

fn forgetting(r: &TrainingResult) -> Option<f64> {
    r.forgetting().first().map(|x| x.1)
}

/// The scenario of the training without the prior: `s` with `training.ewc_lambda = 0`.
pub fn without_prior(s: &Scenario) -> Scenario {
    let mut s0 = s.clone();
    s0.training.ewc_lambda = 0.0;
    s0
}

/// What the preset's training `result` (and `without`, the same without the prior) on `s`
/// give the lesson: the policies and their numbers against the tuned law.
pub fn trained(
    lesson: &Lesson,
    s: &Scenario,
    result: &TrainingResult,
    without: Option<&TrainingResult>,
) -> Result<Trained, ScenarioError> {
    let last = result
        .records
        .last()
        .ok_or_else(|| ScenarioError("lesson training: no iteration recorded".into()))?;
    let tuned_s = with_live(&tuned_base(lesson)?, s);
    let nominal = Simulation::new(&tuned_s, ControllerKind::Nominal).controller;
    let tuned_cost =
        training::evaluate(&tuned_s, last.task, ControllerKind::Nominal, &nominal).cost_feedback;
    let start_cost = result
        .reference(last.task)
        .map_or(f64::NAN, |r| r.nominal.cost_feedback);
    let policy = result
        .policy()
        .cloned()
        .ok_or_else(|| ScenarioError("lesson training: the trainer left no policy".into()))?;
    Ok(Trained {
        kind: result.kind,
        iterations: lesson.preset.train.as_ref().map_or(0, |t| t.iterations),
        policy,
        policy_without_prior: without.and_then(|r| r.policy().cloned()),
        relative_cost: last.eval.cost_feedback / tuned_cost - 1.0,
        start_relative: start_cost / tuned_cost - 1.0,
        forgetting_with: forgetting(result),
        forgetting_without: without.and_then(forgetting),
    })
}
