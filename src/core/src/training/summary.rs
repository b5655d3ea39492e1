//! The summary numbers of a training run (`summary.json`).

use super::shared::{Generation, IterationRecord, TrainingResult};
use crate::config::Scenario;
use crate::controller::irl_pi::linear::LinearGains;
use serde::Serialize;

/// The summary numbers of a training run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrainingSummary {
    pub controller: String,
    pub scenario: String,
    pub seed: u64,
    pub iterations: usize,
    pub final_relative_to_nominal: f64,
    /// Mean over the last 3 iterations (fewer if fewer ran).
    pub mean_last_relative_to_nominal: f64,
    /// Training and evaluation violations, total.
    pub violations: usize,
    pub lqr_relative_to_nominal: f64,
    /// The same three on step 1's part of the feedback cost (the cost `irl-pi` minimises).
    pub final_step1_relative_to_nominal: f64,
    pub mean_last_step1_relative_to_nominal: f64,
    pub lqr_step1_relative_to_nominal: f64,
    pub final_eval_cost_feedback: f64,
    pub final_eval_iae: f64,
    pub nominal_cost_feedback: f64,
    pub nominal_iae: f64,
    pub lqr_cost_feedback: f64,
    pub lqr_iae: f64,
    /// The step-1 LQR of the last trained task: P and K = R1⁻¹BᵀP, row-major.
    pub lqr_p: [[f64; 3]; 3],
    pub lqr_k: [[f64; 3]; 2],
    pub final_p_distance_to_lqr: Option<f64>,
    pub rejected_fits: usize,
    /// Final relative-to-nominal cost on every trained task (task, value).
    pub final_relative_by_task: Vec<(usize, f64)>,
    /// Each trained task's LQR relative to its nominal (task, value).
    pub lqr_relative_by_task: Vec<(usize, f64)>,
    /// Forgetting of each task trained before the last one: its final evaluation cost over
    /// its cost at the end of its own training, minus 1 (task, value).
    pub forgetting_by_task: Vec<(usize, f64)>,
    /// The discounted objective (the scenario's γ1, γ2; eq. 5, 16 without λ·ḃ) of the final
    /// policy and of the nominal law, and the final policy's relative to the nominal's; the
    /// same on step 1's part.
    pub final_eval_discounted: f64,
    pub nominal_discounted: f64,
    pub final_discounted_relative_to_nominal: f64,
    pub final_discounted_step1_relative_to_nominal: f64,
    /// With `train --optimum`: the optimum's evaluation cost, the final policy's cost relative
    /// to it and the distance of its step-1 gain to the optimum's.
    pub optimum_cost_feedback: Option<f64>,
    pub final_relative_to_optimum: Option<f64>,
    pub final_k_distance_to_optimum: Option<f64>,
    /// `gain-search`: the final law, and over the whole search the candidates tried, those
    /// not run (linearised loop not Hurwitz) and those rejected (an episode touched a tube).
    pub final_gains: Option<LinearGains>,
    pub candidates: Option<usize>,
    pub rejected_not_hurwitz: Option<usize>,
    pub rejected_touched_tube: Option<usize>,
}

impl TrainingResult {
    /// Forgetting of each task trained before the last one (task, value), as
    /// [`TrainingSummary::forgetting_by_task`].
    pub fn forgetting(&self) -> Vec<(usize, f64)> {
        let last = self.records.last().expect("iteration 0 is always recorded");
        let rel = |r: &IterationRecord, k: usize| {
            r.relative_by_task
                .iter()
                .find(|x| x.0 == k)
                .map(|x| 1.0 + x.1)
        };
        let mut out = Vec::new();
        for t in &self.references {
            if t.task == last.task {
                continue;
            }
            // The last iteration that trained task t.task.
            let Some(own) = self
                .records
                .iter()
                .rev()
                .find(|r| r.task == t.task && r.iteration > 0)
            else {
                continue;
            };
            if let (Some(a), Some(b)) = (rel(own, t.task), rel(last, t.task)) {
                out.push((t.task, b / a - 1.0));
            }
        }
        out
    }

    pub fn summary(&self, s: &Scenario) -> TrainingSummary {
        let last = self.records.last().expect("iteration 0 is always recorded");
        let task = last.task;
        let r = self.reference(task).expect("a reference per trained task");
        let mean_last_of = |f: fn(&IterationRecord) -> f64| {
            let tail: Vec<f64> = self.records.iter().skip(1).rev().take(3).map(f).collect();
            if tail.is_empty() {
                f(last)
            } else {
                tail.iter().sum::<f64>() / tail.len() as f64
            }
        };
        let mean_last = mean_last_of(|r| r.relative_to_nominal);
        let search_total = |f: fn(&Generation) -> usize| {
            let gens: Vec<usize> = self
                .records
                .iter()
                .filter_map(|r| r.search.as_ref().map(f))
                .collect();
            (!gens.is_empty()).then(|| gens.iter().sum())
        };
        let violations = self
            .records
            .iter()
            .map(|r| r.training_violations + r.eval.violations)
            .sum();
        TrainingSummary {
            controller: self.kind.name().to_string(),
            scenario: s.name.clone(),
            seed: s.seed,
            iterations: self.records.len() - 1,
            final_relative_to_nominal: last.relative_to_nominal,
            mean_last_relative_to_nominal: mean_last,
            violations,
            lqr_relative_to_nominal: r.lqr_relative(),
            final_step1_relative_to_nominal: last.relative_step1_to_nominal,
            mean_last_step1_relative_to_nominal: mean_last_of(|r| r.relative_step1_to_nominal),
            lqr_step1_relative_to_nominal: r.lqr_step1_relative(),
            final_eval_cost_feedback: last.eval.cost_feedback,
            final_eval_iae: last.eval.iae,
            nominal_cost_feedback: r.nominal.cost_feedback,
            nominal_iae: r.nominal.iae,
            lqr_cost_feedback: r.lqr.cost_feedback,
            lqr_iae: r.lqr.iae,
            lqr_p: r.lqr_p,
            lqr_k: r.lqr_k,
            final_p_distance_to_lqr: last.p_distance_to_lqr,
            // A fit policy iteration did not take (a generation of `gain-search` that kept its
            // incumbent is no rejected fit).
            rejected_fits: self
                .records
                .iter()
                .filter(|r| r.accepted == Some(false) && r.search.is_none())
                .count(),
            final_relative_by_task: last.relative_by_task.clone(),
            lqr_relative_by_task: self
                .references
                .iter()
                .map(|r| (r.task, r.lqr_relative()))
                .collect(),
            forgetting_by_task: self.forgetting(),
            final_eval_discounted: last.eval.cost_discounted,
            nominal_discounted: r.nominal.cost_discounted,
            final_discounted_relative_to_nominal: last.eval.cost_discounted
                / r.nominal.cost_discounted
                - 1.0,
            final_discounted_step1_relative_to_nominal: last.eval.cost_discounted_step1
                / r.nominal.cost_discounted_step1
                - 1.0,
            optimum_cost_feedback: r.optimum.map(|o| o.cost_feedback),
            final_relative_to_optimum: last.relative_to_optimum,
            final_k_distance_to_optimum: last.k_distance_to_optimum,
            final_gains: self.gains().copied(),
            candidates: search_total(|g| g.candidates),
            rejected_not_hurwitz: search_total(|g| g.not_hurwitz),
            rejected_touched_tube: search_total(|g| g.touched_tube),
        }
    }
}
