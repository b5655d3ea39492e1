//! `irl-pi`'s episodic training (METHOD.md 1.11): per task, iterations of policy evaluation
//! on short episodes from random starts and policy improvement by least squares (with the
//! Fisher prior of earlier tasks), each policy evaluated frozen; `proposed` and its ablations
//! learn online through the same episodes. Run in steps ([`PolicyIteration::step`]: the
//! references, then at most [`SLICE_STEPS`] simulation steps of an episode or an evaluation,
//! an improvement being a step of its own).

use super::evaluation::{
    Evaluating, Evaluation, TaskReference, episode_scenario, run_slice, start_episode,
};
use super::shared::{
    IterationRecord, Referencing, TrainingResult, base_record, check_budget, check_starts,
    start_offset,
};
use super::step::{EpisodePlayed, SLICE_STEPS, Step};
use crate::Simulation;
use crate::config::{ControllerKind, Scenario, ScenarioError};
use crate::controller::Controller;
use crate::controller::irl_pi;
use crate::controller::irl_pi::linear::LinearGains;
use crate::controller::irl_pi::lqr;
use crate::controller::irl_pi::quadratic::{
    NormalEquations, TaskAnchor, p_to_weights, weights_to_p,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What the next step does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    /// A slice of the task references (nominal law and LQR of each trained task).
    References,
    /// A slice of the frozen evaluation of the policy now (the learning curve's next row).
    Evaluate,
    /// A slice of one training episode of the current iteration.
    Episode,
    /// The iteration's policy improvement.
    Improve,
    Finished,
}

/// The learning-curve row an evaluation under way completes: the fit's verdict.
struct Pending {
    iteration: usize,
    task: usize,
    accepted: Option<bool>,
    rejection: Option<String>,
    step2_accepted: Option<bool>,
    training_violations: usize,
}

/// A training episode under way: its start, seed and simulation.
struct Playing {
    offset: [f64; 3],
    seed: u64,
    sim: crate::Simulation,
}

/// `irl-pi`'s (or `proposed`'s) training run, resumable in steps.
pub(super) struct PolicyIteration {
    s: Scenario,
    kind: ControllerKind,
    iterations: usize,
    optimum: Option<LinearGains>,
    tasks: Vec<usize>,
    distinct: Vec<usize>,
    references: Vec<TaskReference>,
    rng: ChaCha8Rng,
    controller: Controller,
    /// Policy 0, as training started from it (after [`Stage::Start`]).
    start: Option<Controller>,
    records: Vec<IterationRecord>,
    anchors: Vec<TaskAnchor>,
    last_data: Option<NormalEquations>,
    /// Iterations begun (over all tasks).
    iteration: usize,
    /// The task trained now (its index in `training.tasks`), its iterations done, and the
    /// current iteration's episodes played and violations.
    task_index: usize,
    in_task: usize,
    episode: usize,
    training_violations: usize,
    /// The evaluation under way and the row it completes.
    evaluating: Option<(Evaluating, Pending)>,
    /// The episode under way.
    playing: Option<Playing>,
    /// The references under way.
    referencing: Option<Referencing>,
    done: usize,
    total: usize,
    next: Stage,
}

impl PolicyIteration {
    /// The checks `train` makes (starts inside the tubes, the step budget), nothing run yet.
    pub(super) fn new(
        s: &Scenario,
        kind: ControllerKind,
        iterations: usize,
        optimum: Option<LinearGains>,
    ) -> Result<PolicyIteration, ScenarioError> {
        let t = &s.training;
        check_starts(s)?;
        check_budget(s, iterations)?;
        let tasks: Vec<usize> = t.tasks.clone();
        let mut distinct = tasks.clone();
        distinct.sort_unstable();
        distinct.dedup();
        let total = tasks.len() * iterations * (t.episodes + distinct.len()) + 3 * distinct.len();
        let mut controller = Simulation::new(s, kind).controller;
        if let Controller::IrlPi(c) = &mut controller {
            c.learn_step2 = t.learn_step2;
            // Policy 0 is the nominal law; the improved ones carry the option.
            let mut policy = c.policy.clone();
            policy.safety_in_improvement = t.safety_in_improvement;
            c.set_policy(policy);
        }
        Ok(PolicyIteration {
            s: s.clone(),
            kind,
            iterations,
            optimum,
            tasks,
            distinct,
            references: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(s.seed),
            controller,
            start: None,
            records: Vec::new(),
            anchors: Vec::new(),
            last_data: None,
            iteration: 0,
            task_index: 0,
            in_task: 0,
            episode: 0,
            training_violations: 0,
            evaluating: None,
            playing: None,
            referencing: None,
            done: 0,
            total,
            next: Stage::References,
        })
    }

    pub(super) fn done(&self) -> bool {
        self.next == Stage::Finished
    }

    pub(super) fn progress(&self) -> (usize, usize) {
        (self.done, self.total)
    }

    pub(super) fn iteration(&self) -> (usize, usize) {
        let finished = self.records.len().saturating_sub(1);
        (finished, self.tasks.len() * self.iterations)
    }

    pub(super) fn kind(&self) -> ControllerKind {
        self.kind
    }

    pub(super) fn start_controller(&self) -> Option<&Controller> {
        self.start.as_ref()
    }

    pub(super) fn records(&self) -> &[IterationRecord] {
        &self.records
    }

    fn tick(&mut self, n: usize) -> Option<(usize, usize)> {
        self.done += n;
        Some((self.done, self.total))
    }

    /// Begin the frozen evaluation of the controller now on every trained task, for `row`.
    fn begin_evaluation(&mut self, row: Pending) {
        let e = Evaluating::new(&self.s, &self.distinct, self.kind, &self.controller);
        self.evaluating = Some((e, row));
        self.next = Stage::Evaluate;
    }

    /// Begin the next iteration of the current task (at a new task, first store the finished
    /// task's Fisher information, its normal matrix, and weights).
    fn begin_iteration(&mut self) {
        let ti = self.task_index;
        if self.in_task == 0
            && ti > 0
            && let (Some(data), Controller::IrlPi(c)) = (&self.last_data, &self.controller)
            && let Some(p) = c.policy.p1_block()
        {
            let w = p_to_weights(&p);
            self.anchors.retain(|a| a.task != self.tasks[ti - 1]);
            self.anchors.push(data.anchor(self.tasks[ti - 1], &w));
        }
        self.iteration += 1;
        if let Controller::IrlPi(c) = &mut self.controller {
            c.data1 = NormalEquations::new(c.n1);
            c.data2 = NormalEquations::new(5);
            c.collect = true;
        }
        self.training_violations = 0;
        self.episode = 0;
        self.next = Stage::Episode;
    }

    pub(super) fn step(&mut self) -> Result<Step, ScenarioError> {
        let mut out = Step::default();
        match self.next {
            Stage::References => {
                let mut r = match self.referencing.take() {
                    Some(r) => r,
                    None => Referencing::new(&self.s, &self.distinct, self.optimum.as_ref())?,
                };
                let mut budget = SLICE_STEPS;
                if !r.advance(&self.s, &mut budget) {
                    self.referencing = Some(r);
                    return Ok(out);
                }
                self.references = r.result();
                out.progress = self.tick(3 * self.distinct.len());
                self.start = Some(self.controller.clone());
                self.begin_evaluation(Pending {
                    iteration: 0,
                    task: self.tasks[0],
                    accepted: None,
                    rejection: None,
                    step2_accepted: None,
                    training_violations: 0,
                });
            }
            Stage::Evaluate => {
                if let Some(r) = self.evaluate_slice() {
                    let first = r.iteration == 0;
                    out.record = Some(r);
                    if first {
                        if self.iterations == 0 {
                            self.next = Stage::Finished;
                        } else {
                            self.begin_iteration();
                        }
                    } else {
                        out.progress = self.tick(self.distinct.len());
                        self.in_task += 1;
                        if self.in_task == self.iterations {
                            self.in_task = 0;
                            self.task_index += 1;
                        }
                        if self.task_index == self.tasks.len() {
                            self.next = Stage::Finished;
                        } else {
                            self.begin_iteration();
                        }
                    }
                }
            }
            Stage::Episode => {
                if let Some(played) = self.episode_slice() {
                    out.episodes.push(played);
                    out.progress = self.tick(1);
                }
            }
            Stage::Improve => {
                let row = self.improve();
                self.begin_evaluation(row);
            }
            Stage::Finished => {}
        }
        Ok(out)
    }

    /// A slice of the evaluation under way; its row once it is done.
    fn evaluate_slice(&mut self) -> Option<IterationRecord> {
        let (e, _) = self.evaluating.as_mut()?;
        let mut budget = SLICE_STEPS;
        if !e.advance(&self.s, &mut budget) {
            return None;
        }
        let (e, p) = self.evaluating.take()?;
        let evals = e.result();
        let r = IterationRecord {
            accepted: p.accepted,
            rejection: p.rejection,
            training_violations: p.training_violations,
            step2_accepted: p.step2_accepted,
            ..self.record(p.iteration, p.task, &evals)
        };
        self.records.push(r.clone());
        Some(r)
    }

    /// A slice of the training episode under way (one from a random start drawn from the
    /// run's RNG begun first); the episode once it is over.
    fn episode_slice(&mut self) -> Option<EpisodePlayed> {
        let t = &self.s.training;
        let task = self.tasks[self.task_index];
        let playing = match &mut self.playing {
            Some(p) => p,
            None => {
                let rho = self.rng.random_range(t.start_offset[0]..=t.start_offset[1]);
                let theta = self.rng.random_range(0.0..std::f64::consts::TAU);
                let dpsi = self.rng.random_range(-t.start_heading..=t.start_heading);
                let seed: u64 = self.rng.random();
                let offset = start_offset(rho, theta, dpsi);
                let es = episode_scenario(&self.s, task, offset, t.episode_length, seed);
                let sim = start_episode(&es, self.kind, self.controller.clone());
                self.playing.insert(Playing { offset, seed, sim })
            }
        };
        let mut budget = SLICE_STEPS;
        if !run_slice(&mut playing.sim, &mut budget) {
            return None;
        }
        let Playing { offset, seed, sim } = self.playing.take()?;
        self.training_violations += sim.metrics.whole.totals.violations;
        let played = EpisodePlayed {
            iteration: self.iteration,
            index: self.episode,
            of: t.episodes,
            policy: self.iteration - 1,
            task,
            offset,
            length: t.episode_length,
            seed,
            kind: self.kind,
            controller: std::mem::replace(&mut self.controller, sim.controller),
        };
        self.episode += 1;
        if self.episode == t.episodes {
            self.next = Stage::Improve;
        }
        Some(played)
    }

    /// The iteration's policy improvement (step 1's critic by least squares with the prior of
    /// the finished tasks; step 2's with `learn_step2`): the verdict for its row.
    fn improve(&mut self) -> Pending {
        let t = &self.s.training;
        let task = self.tasks[self.task_index];
        let (mut accepted, mut rejection, mut step2_accepted) = (None, None, None);
        if let Controller::IrlPi(c) = &mut self.controller {
            let refr = self.references.iter().find(|r| r.task == task);
            let (v_r, omega_r) = refr.map_or((f64::NAN, f64::NAN), |r| (r.v_r, r.omega_r));
            c.collect = false;
            let mut policy = c.policy.clone();
            // The error model has a linear model (checked when training began).
            let model = lqr::Step1Model::of(self.s.method.error_model, v_r, omega_r);
            let verdict = match (c.data1.solve(t.ridge, &self.anchors, t.ewc_lambda), model) {
                (Some(w), Some(model)) => {
                    let p = weights_to_p(c.n1, &w);
                    irl_pi::accept_step1(&p, self.s.step1.r, &model).map(|()| p)
                }
                _ => Err(irl_pi::Rejection::NotPositiveDefinite),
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
            policy.anchors = self.anchors.clone();
            c.set_policy(policy);
            self.last_data = Some(c.data1.clone());
        }
        Pending {
            iteration: self.iteration,
            task,
            accepted,
            rejection,
            step2_accepted,
            training_violations: self.training_violations,
        }
    }

    fn record(
        &self,
        iteration: usize,
        task: usize,
        evals: &[(usize, Evaluation)],
    ) -> IterationRecord {
        base_record(
            &self.s,
            &self.references,
            self.optimum.as_ref(),
            iteration,
            task,
            &self.controller,
            evals,
        )
    }

    /// The result: the last task's anchor stored in the policy, which names its scenario.
    pub(super) fn finish(self) -> TrainingResult {
        let PolicyIteration {
            s,
            kind,
            tasks,
            mut controller,
            last_data,
            records,
            references,
            ..
        } = self;
        if let (Some(data), Controller::IrlPi(c)) = (&last_data, &mut controller)
            && let Some(p) = c.policy.p1_block()
            && let Some(&last) = tasks.last()
        {
            let w = p_to_weights(&p);
            let mut policy = c.policy.clone();
            policy.anchors.retain(|a| a.task != last);
            policy.anchors.push(data.anchor(last, &w));
            c.set_policy(policy);
        }
        if let Controller::IrlPi(c) = &mut controller {
            c.policy.scenario = Some(irl_pi::PolicyScenario::of(&s));
        }
        TrainingResult {
            kind,
            records,
            references,
            controller,
        }
    }
}
