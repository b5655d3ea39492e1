//! What both trainers (`irl-pi`'s policy iteration and `gain-search`) share: the learning
//! curve's rows and the result, one search generation, the start and budget checks, the task
//! references, and the gain-search controller.

use super::evaluation::{Evaluating, Evaluation, TaskReference, episode_scenario, reference_laws};
use crate::config::{ControllerKind, ErrorModel, Scenario, ScenarioError};
use crate::controller::Controller;
use crate::controller::irl_pi::linear::LinearGains;
use crate::controller::irl_pi::{IrlPi, Policy};
use crate::math::portable;
use nalgebra::DMatrix;
use serde::Serialize;
use std::collections::VecDeque;

/// One row of the learning curve: the policy after `iteration` improvements (0 = the start).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IterationRecord {
    pub iteration: usize,
    /// The task trained in this iteration (and evaluated in the main columns).
    pub task: usize,
    pub eval: Evaluation,
    pub nominal_cost_feedback: f64,
    pub relative_to_nominal: f64,
    /// The nominal's step-1 feedback cost, and this policy's relative to it.
    pub nominal_cost_step1: f64,
    pub relative_step1_to_nominal: f64,
    /// The fit of this iteration was taken (None for iteration 0).
    pub accepted: Option<bool>,
    /// Why it was not.
    pub rejection: Option<String>,
    /// ‖P1 − P_LQR‖/‖P_LQR‖ of the policy evaluated (None for a policy without P1).
    pub p_distance_to_lqr: Option<f64>,
    /// Violations during this iteration's training episodes.
    pub training_violations: usize,
    /// The step-2 fit (with `learn_step2`) was positive definite and taken.
    pub step2_accepted: Option<bool>,
    /// Relative-to-nominal cost on every trained task (task, value), for forgetting.
    pub relative_by_task: Vec<(usize, f64)>,
    /// P1 of the policy evaluated.
    pub p1: Option<[[f64; 3]; 3]>,
    /// This policy's cost over the best law `gain-search` found (`train --optimum`), minus 1.
    pub relative_to_optimum: Option<f64>,
    /// ‖K − K*‖_F/‖K*‖_F of this policy's step-1 gain (`irl-pi`: R1⁻¹BᵀP1, the nominal's for
    /// policy 0; `gain-search`: its K) to the optimum's K* (`train --optimum`).
    pub k_distance_to_optimum: Option<f64>,
    /// `gain-search`: the incumbent and what this generation tried.
    pub search: Option<Generation>,
}

/// The step-1 gain of a policy: `gain-search`'s K; `irl-pi`'s R1⁻¹BᵀP1 (B = g1(0)), or the
/// nominal law's K at `v_r` for policy 0.
pub fn step1_gain(c: &Controller, s: &Scenario, v_r: f64) -> Option<LinearGains> {
    let Controller::IrlPi(c) = c else {
        return None;
    };
    let model = s.method.error_model;
    let nominal = match crate::controller::irl_pi::lqr::Step1Model::of(model, v_r, 0.0) {
        Some(m) => LinearGains::nominal_of(&m, &s.nominal, v_r),
        None => LinearGains::nominal(&s.nominal, v_r),
    };
    Some(match (&c.policy.gains, c.policy.p1) {
        (Some(g), _) => *g,
        (None, Some(p)) => LinearGains {
            k: p1_gain(&p, s.step1.r, model),
            k_velocity: s.nominal.k_velocity,
        },
        (None, None) => nominal,
    })
}

/// The step-1 gain K = R1⁻¹BᵀP1 of a quadratic critic P1, row-major: for the robot-frame
/// errors B = g1(0) = [[1, 0], [0, 0], [0, 1]] (rows 0 and 2 of P1 over r); for the joint
/// errors B = I (rows 0 and 1, the third column 0).
pub fn p1_gain(p: &[[f64; 3]; 3], r: f64, model: ErrorModel) -> [[f64; 3]; 2] {
    match model {
        ErrorModel::Joint => [p[0].map(|x| x / r), p[1].map(|x| x / r)],
        ErrorModel::RobotFrame | ErrorModel::LookAhead => {
            [p[0].map(|x| x / r), p[2].map(|x| x / r)]
        }
    }
}

/// One row of the learning curve of `c` on `task`, with the evaluations `evals` of every
/// trained task (the fit's verdict and violations left for the caller).
pub(super) fn base_record(
    s: &Scenario,
    references: &[TaskReference],
    optimum: Option<&LinearGains>,
    iteration: usize,
    task: usize,
    c: &Controller,
    evals: &[(usize, Evaluation)],
) -> IterationRecord {
    let reference = |k: usize| references.iter().find(|r| r.task == k);
    let relative = |k: usize, e: &Evaluation| {
        reference(k).map_or(f64::NAN, |r| {
            e.cost_feedback / r.nominal.cost_feedback - 1.0
        })
    };
    let eval = evals
        .iter()
        .find(|(k, _)| *k == task)
        .map(|e| e.1)
        .unwrap_or_default();
    let refr = reference(task);
    let nominal = refr.map(|r| r.nominal).unwrap_or_default();
    let p_distance = match c {
        Controller::IrlPi(c) => c.policy.p1_matrix().zip(refr).map(|(p, r)| {
            let lqr = r.lqr_p_matrix();
            (DMatrix::from_column_slice(3, 3, p.as_slice()) - &lqr).norm() / lqr.norm()
        }),
        _ => None,
    };
    let v_r = refr.map_or(0.0, |r| r.v_r);
    IterationRecord {
        iteration,
        task,
        eval,
        nominal_cost_feedback: nominal.cost_feedback,
        relative_to_nominal: relative(task, &eval),
        nominal_cost_step1: nominal.cost_feedback_step1,
        relative_step1_to_nominal: eval.cost_feedback_step1 / nominal.cost_feedback_step1 - 1.0,
        accepted: None,
        rejection: None,
        p_distance_to_lqr: p_distance,
        training_violations: 0,
        step2_accepted: None,
        relative_by_task: evals.iter().map(|(k, e)| (*k, relative(*k, e))).collect(),
        p1: match c {
            Controller::IrlPi(c) => c.policy.p1,
            _ => None,
        },
        relative_to_optimum: refr
            .and_then(|r| r.optimum)
            .map(|o| eval.cost_feedback / o.cost_feedback - 1.0),
        k_distance_to_optimum: optimum
            .zip(step1_gain(c, s, v_r))
            .map(|(o, g)| g.k_distance(o)),
        search: None,
    }
}

/// Everything `train` produces.
#[derive(Clone, Debug)]
pub struct TrainingResult {
    pub kind: ControllerKind,
    pub records: Vec<IterationRecord>,
    pub references: Vec<TaskReference>,
    /// The final controller (its policy for `irl-pi`).
    pub controller: Controller,
}

impl TrainingResult {
    /// The final `irl-pi` policy.
    pub fn policy(&self) -> Option<&Policy> {
        match &self.controller {
            Controller::IrlPi(c) => Some(&c.policy),
            _ => None,
        }
    }
    /// The final `gain-search` law.
    pub fn gains(&self) -> Option<&LinearGains> {
        self.policy().and_then(|p| p.gains.as_ref())
    }
    pub fn reference(&self, task: usize) -> Option<&TaskReference> {
        self.references.iter().find(|r| r.task == task)
    }
}

/// A training start's offset from the reference pose: `rho` m at angle `theta`, heading offset
/// `dpsi` (what `train` draws and [`check_starts`] checks at its farthest).
pub(crate) fn start_offset(rho: f64, theta: f64, dpsi: f64) -> [f64; 3] {
    let (s, c) = portable::sin_cos(theta);
    [rho * c, rho * s, dpsi]
}

/// Task `task`'s episode from `offset` is admissible (inside the tube κ1(0), as `initial_pose`
/// is checked); the reason if not.
pub(super) fn admissible(s: &Scenario, task: usize, offset: [f64; 3]) -> Result<(), String> {
    let es = episode_scenario(s, task, offset, s.training.episode_length, s.seed);
    crate::safety::initial_state::check(&es).map_err(|e| {
        // The check names `initial_pose`; say which training start it was.
        e.0.split_once(": ")
            .map_or(e.0.clone(), |(_, why)| why.to_string())
    })
}

pub(super) fn distinct_tasks(s: &Scenario) -> Vec<usize> {
    let mut distinct = s.training.tasks.clone();
    distinct.sort_unstable();
    distinct.dedup();
    distinct
}

/// Every evaluation start of every trained task passes the scenario's initial-state check
/// (what `gain-search` needs: its training starts are drawn from their range and checked one
/// by one).
pub fn check_eval_starts(s: &Scenario) -> Result<(), ScenarioError> {
    for task in distinct_tasks(s) {
        for (i, start) in s.training.eval_starts.iter().enumerate() {
            if let Err(why) = admissible(s, task, *start) {
                return Err(ScenarioError(format!(
                    "field `training.eval_starts[{i}]` = {start:?}: outside the tube at the start of task {task} ({why}); an evaluation start must be admissible"
                )));
            }
        }
    }
    Ok(())
}

/// The starts of training: every evaluation start and the farthest training starts (offset
/// `start_offset[1]` at 16 angles, heading offset 0 and ±`start_heading`) of every trained task
/// pass the scenario's initial-state check (inside the tube κ1(0)), as its `initial_pose` does.
/// A start outside the tube would train and evaluate on violations from the first step.
pub fn check_starts(s: &Scenario) -> Result<(), ScenarioError> {
    check_eval_starts(s)?;
    let t = &s.training;
    for task in distinct_tasks(s) {
        let rho = t.start_offset[1];
        for k in 0..16 {
            let theta = std::f64::consts::TAU * f64::from(k) / 16.0;
            for dpsi in [0.0, -t.start_heading, t.start_heading] {
                if let Err(why) = admissible(s, task, start_offset(rho, theta, dpsi)) {
                    return Err(ScenarioError(format!(
                        "field `training.start_offset` = {:?}: a start {rho} m away (heading offset {dpsi}) is outside the tube of task {task} ({why}); lower the maximum",
                        t.start_offset
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The whole training's steps, `iterations` × trained tasks × one iteration's steps (the
/// validator bounds one iteration), at most [`MAX_TRAINING_STEPS`](crate::config::MAX_TRAINING_STEPS)
/// (about an hour), counted with checked arithmetic before anything runs.
pub fn check_budget(s: &Scenario, iterations: usize) -> Result<(), ScenarioError> {
    use crate::config::{MAX_TRAINING_STEPS, Needs};
    let per = Needs::of(s).training_steps;
    let tasks = s.training.tasks.len() as u64;
    let total = per
        .and_then(|p| p.checked_mul(iterations as u64))
        .and_then(|p| p.checked_mul(tasks));
    match total {
        Some(n) if n <= MAX_TRAINING_STEPS => Ok(()),
        _ => Err(ScenarioError(format!(
            "--iterations `{iterations}`: {iterations} iterations × {tasks} tasks × {} steps = {} training steps; at most {MAX_TRAINING_STEPS} — fewer iterations, training.episodes or shorter episodes",
            per.map_or_else(|| "too many".to_string(), |p| p.to_string()),
            total.map_or_else(|| "too many".to_string(), |n| n.to_string()),
        ))),
    }
}

/// Progress: (episodes and evaluations done, total).
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize);

/// The task references of the trained tasks, with `optimum` (a `gain-search` law) evaluated
/// beside the nominal law and the LQR: every evaluation run a slice at a time, in order.
pub(super) struct Referencing {
    out: Vec<TaskReference>,
    /// The evaluations left: (reference, which: nominal, LQR or optimum, the evaluation).
    queue: VecDeque<(usize, Law, Evaluating)>,
}

/// Which law of a task reference an evaluation is of.
#[derive(Clone, Copy)]
enum Law {
    Nominal,
    Lqr,
    Optimum,
}

impl Referencing {
    /// The references' LQRs solved (a task's failure is the error), their evaluations to run.
    pub(super) fn new(
        s: &Scenario,
        distinct: &[usize],
        optimum: Option<&LinearGains>,
    ) -> Result<Referencing, ScenarioError> {
        let (mut out, mut queue) = (Vec::new(), VecDeque::new());
        for (i, &task) in distinct.iter().enumerate() {
            let (r, [nominal, lqr]) = reference_laws(s, task)?;
            out.push(r);
            let of = |kind, c: &Controller| Evaluating::new(s, &[task], kind, c);
            queue.push_back((i, Law::Nominal, of(ControllerKind::Nominal, &nominal)));
            queue.push_back((i, Law::Lqr, of(ControllerKind::IrlPi, &lqr)));
            if let Some(g) = optimum {
                let c = gain_search_controller(s, *g);
                queue.push_back((i, Law::Optimum, of(ControllerKind::GainSearch, &c)));
            }
        }
        Ok(Referencing { out, queue })
    }

    /// Step the evaluations at most `budget` steps (taken from it); true once all are done.
    pub(super) fn advance(&mut self, s: &Scenario, budget: &mut usize) -> bool {
        while *budget > 0 {
            let Some((_, _, e)) = self.queue.front_mut() else {
                return true;
            };
            if e.advance(s, budget)
                && let Some((i, law, e)) = self.queue.pop_front()
            {
                let ev = e.result().first().map(|x| x.1).unwrap_or_default();
                let r = &mut self.out[i];
                match law {
                    Law::Nominal => r.nominal = ev,
                    Law::Lqr => r.lqr = ev,
                    Law::Optimum => r.optimum = Some(ev),
                }
            }
        }
        self.queue.is_empty()
    }

    /// The references (once [`Referencing::advance`] said done).
    pub(super) fn result(self) -> Vec<TaskReference> {
        self.out
    }
}

/// One generation (Nelder–Mead iteration) of the search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Generation {
    /// The incumbent after this generation.
    pub gains: LinearGains,
    /// Its cost on the training starts.
    pub train_cost: f64,
    /// Candidates this generation proposed.
    pub candidates: usize,
    /// Of them, not run: the linearised loop was not Hurwitz.
    pub not_hurwitz: usize,
    /// Of them, run and rejected: an episode touched a tube or diverged.
    pub touched_tube: usize,
}

/// The `gain-search` controller running `gains` (the nominal law with them).
pub fn gain_search_controller(s: &Scenario, gains: LinearGains) -> Controller {
    let mut c = IrlPi::new(s);
    c.set_policy(Policy {
        gains: Some(gains),
        ..Policy::default()
    });
    Controller::IrlPi(Box::new(c))
}
