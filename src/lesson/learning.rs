//! What a lesson's learning gives its check: the training a preset asks for (`[preset.train]`,
//! `safe-lirl train` with the same scenario and seed, TRAINING.md) with its numbers against the
//! tuned law, and the discounted step-1 LQR at the live γ1 against the same law
//! (`training::task_reference`, METHOD.md 1.11). The tuned law is the preset scenario's own
//! nominal law: its file or built-in without the preset's `set`.

use super::Lesson;
use crate::scenario::{ControllerKind, LIVE_TUNABLES, Scenario, ScenarioError};
use crate::sim::Simulation;
use crate::sim::controller::Controller;
use crate::sim::controller::irl_pi::linear::LinearGains;
use crate::sim::controller::irl_pi::{IrlPi, Policy};
use crate::sim::training::{self, TrainingResult};

/// What `[preset.train]` produced: the trained policy, the one trained without the prior (when
/// asked), and the numbers the message's placeholders show.
#[derive(Clone, Debug)]
pub struct Trained {
    /// The trainer (`irl-pi` or `gain-search`) and its iterations per task.
    pub kind: ControllerKind,
    pub iterations: usize,
    /// The trained policy (the main run's).
    pub policy: Policy,
    /// The same training with `training.ewc_lambda = 0` (the ghost's), with
    /// `ghost_without_prior`.
    pub policy_without_prior: Option<Policy>,
    /// The trained law's evaluation cost on the last trained task over the tuned law's, − 1.
    pub relative_cost: f64,
    /// The start law's (the preset scenario's nominal) over the tuned law's, − 1.
    pub start_relative: f64,
    /// Task 1's forgetting (its final cost over its cost at the end of its own training, − 1)
    /// with the prior and without it.
    pub forgetting_with: Option<f64>,
    pub forgetting_without: Option<f64>,
}

/// The discounted step-1 LQR at one γ1 (the optimum of the objective `irl-pi` minimises,
/// eq. 5 without λ·ḃ) against the tuned law, on task 1 from the evaluation starts.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrNow {
    /// γ1 (1/s) it was computed at.
    pub gamma: f64,
    /// K = R1⁻¹BᵀP, row-major (rows: speed, turn rate; columns e1, e2, sin e3).
    pub k: [[f64; 3]; 2],
    /// The tuned law's K at the same v_r.
    pub tuned_k: [[f64; 3]; 2],
    /// P of the discounted CARE (the `irl-pi` policy that runs it).
    pub p: [[f64; 3]; 3],
    /// Its evaluation cost (undiscounted feedback cost, both steps) and the tuned law's.
    pub cost: f64,
    pub tuned_cost: f64,
}

impl LqrNow {
    /// The LQR's cost over the tuned law's, − 1.
    pub fn relative(&self) -> f64 {
        self.cost / self.tuned_cost - 1.0
    }

    /// `irl-pi` running this LQR's P1 (what policy iteration converges to).
    pub fn policy(&self, s: &Scenario) -> Policy {
        let mut policy = Policy {
            safety_in_improvement: s.training.safety_in_improvement,
            ..Policy::default()
        };
        policy.set_p1(&nalgebra::DMatrix::from_fn(3, 3, |i, j| self.p[i][j]));
        policy
    }
}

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
