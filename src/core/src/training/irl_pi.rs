//! `irl-pi`'s episodic training (METHOD.md 1.11): per task, iterations of policy evaluation
//! on short episodes from random starts and policy improvement by least squares (with the
//! Fisher prior of earlier tasks), each policy evaluated frozen; `proposed` and its ablations
//! learn online through the same episodes.

use super::evaluation::{Evaluation, episode_scenario, evaluate, run_episode};
use super::gain_search;
use super::shared::{
    IterationRecord, Progress, TrainingResult, base_record, check_budget, check_starts,
    references_of, start_offset,
};
use crate::Simulation;
use crate::config::{ControllerKind, Scenario, ScenarioError};
use crate::controller::Controller;
use crate::controller::irl_pi::linear::LinearGains;
use crate::controller::irl_pi::quadratic::{
    NormalEquations, TaskAnchor, p_to_weights, weights_to_p,
};
use crate::controller::irl_pi::{self, IrlPi};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// [`train`], with each policy measured against `optimum`, the best law `gain-search` found
/// (`train --optimum`): `relative_to_optimum` and `k_distance_to_optimum` of every record.
pub fn train_against(
    s: &Scenario,
    kind: ControllerKind,
    iterations: usize,
    optimum: Option<&LinearGains>,
    progress: Progress,
) -> Result<TrainingResult, ScenarioError> {
    let t = &s.training;
    if kind == ControllerKind::Lit {
        return Err(ScenarioError(
            "--controller lit: `train` trains irl-pi, gain-search, proposed or its ablations"
                .into(),
        ));
    }
    crate::config::check_controller(s, kind)?;
    if matches!(kind, ControllerKind::IrlPi | ControllerKind::GainSearch) && !IrlPi::supports(s) {
        return Err(ScenarioError(format!(
            "field `method.error_model` = {}: {kind} needs robot_frame",
            s.method.error_model.name()
        )));
    }
    if kind == ControllerKind::GainSearch {
        return gain_search::search(s, iterations, optimum, progress);
    }
    check_starts(s)?;
    check_budget(s, iterations)?;
    let tasks: Vec<usize> = t.tasks.clone();
    let mut distinct = tasks.clone();
    distinct.sort_unstable();
    distinct.dedup();
    let total = tasks.len() * iterations * (t.episodes + distinct.len()) + 3 * distinct.len();
    let mut done = 0;
    let mut tick = |n: usize, progress: &mut dyn FnMut(usize, usize)| {
        done += n;
        progress(done, total);
    };
    let references = references_of(s, &distinct, optimum)?;
    tick(3 * distinct.len(), progress);
    let reference = |task: usize| {
        references
            .iter()
            .find(|r| r.task == task)
            .expect("a reference per trained task")
    };
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut controller = Simulation::new(s, kind).controller;
    if let Controller::IrlPi(c) = &mut controller {
        c.learn_step2 = t.learn_step2;
        // Policy 0 is the nominal law; the improved ones carry the option.
        let mut policy = c.policy.clone();
        policy.safety_in_improvement = t.safety_in_improvement;
        c.set_policy(policy);
    }
    let record = |iteration: usize,
                  task: usize,
                  c: &Controller,
                  accepted: Option<bool>,
                  rejection: Option<String>,
                  training_violations: usize,
                  step2_accepted: Option<bool>,
                  evals: &[(usize, Evaluation)]| IterationRecord {
        accepted,
        rejection,
        training_violations,
        step2_accepted,
        ..base_record(s, &references, optimum, iteration, task, c, evals)
    };
    let evaluate_all = |c: &Controller| -> Vec<(usize, Evaluation)> {
        distinct
            .iter()
            .map(|&k| (k, evaluate(s, k, kind, c)))
            .collect()
    };
    let mut records = vec![record(
        0,
        tasks[0],
        &controller,
        None,
        None,
        0,
        None,
        &evaluate_all(&controller),
    )];
    let mut anchors: Vec<TaskAnchor> = Vec::new();
    let mut last_data: Option<NormalEquations> = None;
    let mut iteration = 0;
    for (ti, &task) in tasks.iter().enumerate() {
        if ti > 0
            && let (Some(data), Controller::IrlPi(c)) = (&last_data, &controller)
            && let Some(p) = c.policy.p1_matrix()
        {
            // The finished task's Fisher information (its normal matrix) and weights.
            let w = p_to_weights(&DMatrix::from_column_slice(3, 3, p.as_slice()));
            anchors.retain(|a| a.task != tasks[ti - 1]);
            anchors.push(data.anchor(tasks[ti - 1], &w));
        }
        let refr = reference(task);
        let (v_r, omega_r) = (refr.v_r, refr.omega_r);
        for _ in 0..iterations {
            iteration += 1;
            if let Controller::IrlPi(c) = &mut controller {
                c.data1 = NormalEquations::new(3);
                c.data2 = NormalEquations::new(5);
                c.collect = true;
            }
            let mut training_violations = 0;
            for _ in 0..t.episodes {
                let rho = rng.random_range(t.start_offset[0]..=t.start_offset[1]);
                let theta = rng.random_range(0.0..std::f64::consts::TAU);
                let dpsi = rng.random_range(-t.start_heading..=t.start_heading);
                let seed: u64 = rng.random();
                let es = episode_scenario(
                    s,
                    task,
                    start_offset(rho, theta, dpsi),
                    t.episode_length,
                    seed,
                );
                let sim = run_episode(&es, kind, controller);
                training_violations += sim.metrics.whole.totals.violations;
                controller = sim.controller;
                tick(1, progress);
            }
            let (mut accepted, mut rejection, mut step2_accepted) = (None, None, None);
            if let Controller::IrlPi(c) = &mut controller {
                c.collect = false;
                let mut policy = c.policy.clone();
                let verdict = match c.data1.solve(t.ridge, &anchors, t.ewc_lambda) {
                    Some(w) => {
                        let p = weights_to_p(3, &w);
                        irl_pi::accept_step1(&p, s.step1.r, v_r, omega_r).map(|()| p)
                    }
                    None => Err(irl_pi::Rejection::NotPositiveDefinite),
                };
                match verdict {
                    Ok(p) => {
                        policy.set_p1(&p);
                        accepted = Some(true);
                    }
                    Err(why) => {
                        accepted = Some(false);
                        rejection = Some(why.to_string());
                    }
                }
                if t.learn_step2 {
                    let ok = c
                        .data2
                        .solve(t.ridge, &[], 0.0)
                        .map(|w| weights_to_p(5, &w))
                        .filter(|p| irl_pi::min_eigenvalue(p) > 0.0);
                    step2_accepted = Some(ok.is_some());
                    if let Some(p) = ok {
                        policy.set_p2(&p);
                    }
                }
                policy.anchors = anchors.clone();
                c.set_policy(policy);
                last_data = Some(c.data1.clone());
            }
            let evals = evaluate_all(&controller);
            tick(distinct.len(), progress);
            records.push(record(
                iteration,
                task,
                &controller,
                accepted,
                rejection,
                training_violations,
                step2_accepted,
                &evals,
            ));
        }
    }
    if let (Some(data), Controller::IrlPi(c)) = (&last_data, &mut controller)
        && let Some(p) = c.policy.p1_matrix()
    {
        let last = *tasks.last().expect("at least one task");
        let w = p_to_weights(&DMatrix::from_column_slice(3, 3, p.as_slice()));
        let mut policy = c.policy.clone();
        policy.anchors.retain(|a| a.task != last);
        policy.anchors.push(data.anchor(last, &w));
        c.set_policy(policy);
    }
    if let Controller::IrlPi(c) = &mut controller {
        c.policy.scenario = Some(irl_pi::PolicyScenario::of(s));
    }
    Ok(TrainingResult {
        kind,
        records,
        references,
        controller,
    })
}
