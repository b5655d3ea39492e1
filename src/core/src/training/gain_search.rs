//! `gain-search` (METHOD.md 1.13): episodic policy search over the linear feedback the nominal
//! law parametrises, the full step-1 gain matrix K (2 × 3 on robot-frame errors, 2 × 2 on the
//! arm's joint errors) and k_velocity
//! ([`LinearGains`]), started from the scenario's nominal law. Each candidate is scored with
//! exactly the cost the evaluation reports ([`evaluate_from`]: the undiscounted feedback cost of
//! both steps, the safety terms in the loop) on `training.search_starts` training starts drawn
//! once per task from the evaluation starts' range; the evaluation starts stay held out.
//! One concept over 600 lines: the search, its safety rules and their tests.
//!
//! Safe by construction: a candidate runs only if the cascade linearised at ζ = 0 is Hurwitz
//! ([`LinearGains::is_hurwitz`]); a candidate one of whose episodes touches a tube (‖ζ‖/κ ≥ 1)
//! or diverges is rejected and counted, never kept; the incumbent is kept unless a candidate
//! costs strictly less. The optimiser is argmin's Nelder–Mead (deterministic; the initial
//! simplex is drawn from the run's one seeded RNG), stepped one iteration per generation
//! ([`Search::step`]: the references, the start's evaluation, a task's start, one vertex of its
//! initial simplex scored, one generation).

use super::evaluation::{Evaluation, TaskReference, episode_scenario, evaluate, evaluate_from};
use super::shared::{
    Generation, IterationRecord, Referencing, TrainingResult, base_record, gain_search_controller,
    start_offset,
};
use super::step::{EpisodePlayed, SLICE_STEPS, Step};
use crate::config::{ControllerKind, MAX_TRAINING_STEPS, Scenario, ScenarioError};
use crate::controller::Controller;
use crate::controller::irl_pi::PolicyScenario;
use crate::controller::irl_pi::linear::LinearGains;
use crate::controller::irl_pi::lqr;
use argmin::core::{CostFunction, Error, IterState, Problem, Solver, State};
use argmin::solver::neldermead::NelderMead;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::RefCell;

/// The searched numbers for a ζ1 of dimension `n`: K (2 × n) and k_velocity (7 for the
/// robot-frame errors, 5 for the arm's joint errors).
fn dim(n: usize) -> usize {
    2 * n + 1
}
/// A Nelder–Mead iteration scores at most this many candidates (reflection, contraction, and a
/// shrink of the other dim vertices): the robot's, the larger.
const CANDIDATES_PER_ITERATION: u64 = 7 + 2;

/// The evaluation starts' range: offsets of length min‖(Δx, Δy)‖ to max‖(Δx, Δy)‖ at any angle,
/// heading offsets within ±max|Δψ| (the training starts are drawn from it).
pub fn start_range(s: &Scenario) -> ([f64; 2], f64) {
    let starts = &s.training.eval_starts;
    let rho = |x: &[f64; 3]| x[0].hypot(x[1]);
    let lo = starts.iter().map(rho).fold(f64::INFINITY, f64::min);
    let hi = starts.iter().map(rho).fold(0.0, f64::max);
    let heading = starts.iter().map(|x| x[2].abs()).fold(0.0, f64::max);
    ([lo, hi], heading)
}

/// `training.search_starts` starts drawn from [`start_range`], each checked admissible (inside
/// the tube at t = 0 of `task`).
fn draw_starts(
    s: &Scenario,
    task: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<[f64; 3]>, ScenarioError> {
    let ([lo, hi], heading) = start_range(s);
    let mut out = Vec::with_capacity(s.training.search_starts);
    for _ in 0..s.training.search_starts {
        let rho = rng.random_range(lo..=hi);
        let theta = rng.random_range(0.0..std::f64::consts::TAU);
        let dpsi = rng.random_range(-heading..=heading);
        let start = start_offset(rho, theta, dpsi);
        let es = episode_scenario(s, task, start, s.training.eval_length, s.seed);
        crate::safety::initial_state::check(&es).map_err(|e| {
            ScenarioError(format!(
                "field `training.eval_starts` = {:?}: the training start {start:?} drawn from their range is outside the tube of task {task} ({})",
                s.training.eval_starts, e.0
            ))
        })?;
        out.push(start);
    }
    Ok(out)
}

/// The search's steps, `iterations` × tasks × [`CANDIDATES_PER_ITERATION`] × (training + evaluation
/// starts) × one run's steps, at most [`MAX_TRAINING_STEPS`], counted before anything runs.
pub fn check_budget(s: &Scenario, iterations: usize) -> Result<(), ScenarioError> {
    let t = &s.training;
    let run = crate::config::whole_steps(t.eval_length, s.dt)
        .unwrap_or_else(|n| n.ceil().max(0.0) as u64);
    let total = (iterations as u64)
        .checked_mul(t.tasks.len() as u64)
        .and_then(|n| n.checked_mul(CANDIDATES_PER_ITERATION))
        .and_then(|n| n.checked_mul((t.search_starts + t.eval_starts.len()) as u64))
        .and_then(|n| n.checked_mul(run));
    match total {
        Some(n) if n <= MAX_TRAINING_STEPS => Ok(()),
        _ => Err(ScenarioError(format!(
            "--iterations `{iterations}`: gain-search would run up to {} steps ({iterations} generations × {} tasks × {CANDIDATES_PER_ITERATION} candidates × {} starts × {run} steps); at most {MAX_TRAINING_STEPS} — fewer iterations or training.search_starts",
            total.map_or_else(|| "too many".to_string(), |n| n.to_string()),
            t.tasks.len(),
            t.search_starts + t.eval_starts.len(),
        ))),
    }
}

/// What the objective saw since the last generation, and the incumbent.
struct Tally {
    best: (LinearGains, f64),
    improved: bool,
    candidates: usize,
    not_hurwitz: usize,
    touched_tube: usize,
    violations: usize,
}

/// The cost of one candidate on the training starts of one task; `+∞` for a candidate not run
/// or rejected (Nelder–Mead only compares costs, so it moves away from them).
struct Objective {
    s: Scenario,
    task: usize,
    /// Step 1's linear model (the robot's at the task's (v_r, ω_r)): the Hurwitz test's.
    model: lqr::Step1Model,
    starts: Vec<[f64; 3]>,
    tally: RefCell<Tally>,
    /// Costs scored ahead of the solver asking (the initial simplex, one vertex a step),
    /// handed back once each when it asks.
    scored: RefCell<Vec<(Vec<f64>, f64)>>,
}

impl CostFunction for Objective {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, Error> {
        let ahead = self.scored.borrow().iter().position(|(p, _)| p == x);
        if let Some(i) = ahead {
            return Ok(self.scored.borrow_mut().remove(i).1);
        }
        let gains = LinearGains::from_searched(x, self.model.n);
        let mut tally = self.tally.borrow_mut();
        tally.candidates += 1;
        if !gains.is_hurwitz(&self.model) {
            tally.not_hurwitz += 1;
            return Ok(f64::INFINITY);
        }
        let c = gain_search_controller(&self.s, gains);
        let e = evaluate_from(
            &self.s,
            self.task,
            ControllerKind::GainSearch,
            &c,
            &self.starts,
        );
        if e.violations > 0 || e.diverged || !e.cost_feedback.is_finite() {
            tally.touched_tube += 1;
            tally.violations += e.violations;
            return Ok(f64::INFINITY);
        }
        if e.cost_feedback < tally.best.1 {
            tally.best = (gains, e.cost_feedback);
            tally.improved = true;
        }
        Ok(e.cost_feedback)
    }
}

/// The initial simplex: the start law and dim vertices each moving one number by ±(0.5 … 1.5)
/// × its step (0.3 × max(|x|, 1) for K, 0.3 × k_velocity), signs and sizes drawn from `rng`.
fn simplex(start: &LinearGains, n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    let x0 = start.searched(n);
    let dim = dim(n);
    let mut out = vec![x0.clone()];
    for i in 0..dim {
        let scale = if i < dim - 1 {
            0.3 * x0[i].abs().max(1.0)
        } else {
            0.3 * x0[i]
        };
        let size: f64 = rng.random_range(0.5..1.5);
        let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let mut v = x0.clone();
        v[i] += sign * size * scale;
        out.push(v);
    }
    out
}

/// One task's Nelder–Mead: the problem (its training starts and tally), the solver, its
/// initial simplex and the vertices scored so far, and its state (once initialised).
struct TaskSearch {
    task: usize,
    problem: Problem<Objective>,
    solver: NelderMead<Vec<f64>, f64>,
    vertices: Vec<Vec<f64>>,
    scored: usize,
    state: Option<IterState<Vec<f64>, (), (), (), (), f64>>,
}

/// What the next step does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    /// The task references (nominal law and LQR of each trained task).
    References,
    /// The start law's evaluation (the learning curve's first row).
    Start,
    /// Draw the next task's training starts and its initial simplex.
    BeginTask,
    /// Score one vertex of the simplex (after the last, initialise the solver).
    Score,
    /// One generation of the current task's search.
    Generation,
    Finished,
}

/// The search, resumable in steps: `iterations` generations per task of `training.tasks`,
/// each task's search started from the incumbent of the one before (the first from the
/// nominal law).
pub(super) struct Search {
    s: Scenario,
    iterations: usize,
    optimum: Option<LinearGains>,
    distinct: Vec<usize>,
    references: Vec<TaskReference>,
    rng: ChaCha8Rng,
    gains: LinearGains,
    evals: Vec<(usize, Evaluation)>,
    records: Vec<IterationRecord>,
    /// Generations done (over all tasks).
    iteration: usize,
    task_index: usize,
    in_task: usize,
    current: Option<TaskSearch>,
    /// The references under way.
    referencing: Option<Referencing>,
    start: Option<Controller>,
    total: usize,
    next: Stage,
}

/// Step 1's linear model of `s`'s error model at (v_r, ω_r).
fn step1_model(s: &Scenario, v_r: f64, omega_r: f64) -> Result<lqr::Step1Model, ScenarioError> {
    lqr::Step1Model::of(s.method.error_model, v_r, omega_r).ok_or_else(|| {
        ScenarioError(format!(
            "field `method.error_model` = {}: gain-search searches robot_frame's or joint's gains",
            s.method.error_model.name()
        ))
    })
}

fn bad(e: &Error) -> ScenarioError {
    ScenarioError(format!("gain-search: Nelder–Mead failed: {e}"))
}

impl Search {
    /// The checks `train` makes (the step budget, the evaluation starts), nothing run yet.
    pub(super) fn new(
        s: &Scenario,
        iterations: usize,
        optimum: Option<LinearGains>,
    ) -> Result<Search, ScenarioError> {
        check_budget(s, iterations)?;
        super::check_eval_starts(s)?;
        Ok(Search {
            s: s.clone(),
            iterations,
            optimum,
            distinct: super::shared::distinct_tasks(s),
            references: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(s.seed),
            gains: LinearGains::nominal(&s.nominal, 0.0),
            evals: Vec::new(),
            records: Vec::new(),
            iteration: 0,
            task_index: 0,
            in_task: 0,
            current: None,
            referencing: None,
            start: None,
            total: s.training.tasks.len() * iterations,
            next: Stage::References,
        })
    }

    pub(super) fn done(&self) -> bool {
        self.next == Stage::Finished
    }

    pub(super) fn progress(&self) -> (usize, usize) {
        (self.iteration, self.total)
    }

    pub(super) fn iteration(&self) -> (usize, usize) {
        (self.iteration, self.total)
    }

    pub(super) fn start_controller(&self) -> Option<&Controller> {
        self.start.as_ref()
    }

    pub(super) fn records(&self) -> &[IterationRecord] {
        &self.records
    }

    fn reference(&self, task: usize) -> Result<&TaskReference, ScenarioError> {
        self.references
            .iter()
            .find(|r| r.task == task)
            .ok_or_else(|| ScenarioError(format!("gain-search: no reference of task {task}")))
    }

    fn evaluate_all(&self) -> Vec<(usize, Evaluation)> {
        let c = gain_search_controller(&self.s, self.gains);
        self.distinct
            .iter()
            .map(|&k| (k, evaluate(&self.s, k, ControllerKind::GainSearch, &c)))
            .collect()
    }

    fn record(&self, iteration: usize, task: usize) -> IterationRecord {
        base_record(
            &self.s,
            &self.references,
            self.optimum.as_ref(),
            iteration,
            task,
            &gain_search_controller(&self.s, self.gains),
            &self.evals,
        )
    }

    /// The incumbent scored on the current task's training starts (as the objective ran it),
    /// as episodes to replay.
    fn incumbent_episodes(&self, task: usize, starts: &[[f64; 3]]) -> Vec<EpisodePlayed> {
        let mut c = gain_search_controller(&self.s, self.gains);
        c.freeze(true);
        starts
            .iter()
            .enumerate()
            .map(|(index, &offset)| EpisodePlayed {
                iteration: self.iteration,
                index,
                of: starts.len(),
                policy: self.iteration,
                task,
                offset,
                length: self.s.training.eval_length,
                seed: self.s.seed,
                kind: ControllerKind::GainSearch,
                controller: c.clone(),
            })
            .collect()
    }

    pub(super) fn step(&mut self) -> Result<Step, ScenarioError> {
        let mut out = Step::default();
        let tasks = &self.s.training.tasks;
        match self.next {
            Stage::References => {
                let mut r = match self.referencing.take() {
                    Some(r) => r,
                    None => Referencing::new(&self.s, &self.distinct, self.optimum.as_ref())?,
                };
                let mut budget = SLICE_STEPS;
                if r.advance(&self.s, &mut budget) {
                    self.references = r.result();
                    self.next = Stage::Start;
                } else {
                    self.referencing = Some(r);
                }
            }
            Stage::Start => {
                let first = self
                    .references
                    .iter()
                    .find(|r| r.task == tasks[0])
                    .ok_or_else(|| {
                        ScenarioError("gain-search: no reference of the first task".into())
                    })?;
                let model = step1_model(&self.s, first.v_r, first.omega_r)?;
                self.gains = LinearGains::nominal_of(&model, &self.s.nominal, first.v_r);
                self.evals = self.evaluate_all();
                let r = self.record(0, tasks[0]);
                out.record = Some(r.clone());
                self.records.push(r);
                self.start = Some(gain_search_controller(&self.s, self.gains));
                self.next = Stage::BeginTask;
            }
            Stage::BeginTask => {
                let task = tasks[self.task_index];
                let refr = self.reference(task)?;
                let model = step1_model(&self.s, refr.v_r, refr.omega_r)?;
                let starts = draw_starts(&self.s, task, &mut self.rng)?;
                if self.task_index == 0 {
                    out.episodes = self.incumbent_episodes(task, &starts);
                }
                let tally = RefCell::new(Tally {
                    best: (self.gains, f64::INFINITY),
                    improved: false,
                    candidates: 0,
                    not_hurwitz: 0,
                    touched_tube: 0,
                    violations: 0,
                });
                let problem = Problem::new(Objective {
                    s: self.s.clone(),
                    task,
                    model: model.clone(),
                    starts,
                    tally,
                    scored: RefCell::new(Vec::new()),
                });
                let vertices = simplex(&self.gains, model.n, &mut self.rng);
                self.current = Some(TaskSearch {
                    task,
                    problem,
                    solver: NelderMead::new(vertices.clone()),
                    vertices,
                    scored: 0,
                    state: None,
                });
                self.next = Stage::Score;
            }
            Stage::Score => {
                // `init` scores the simplex in order, the start law first (here one vertex a
                // step, in the same order; `init` gets the costs back): its tally goes to
                // generation 1.
                let Some(ts) = self.current.as_mut() else {
                    return Err(ScenarioError("gain-search: no search under way".into()));
                };
                let Some(objective) = ts.problem.problem.as_ref() else {
                    return Err(ScenarioError("gain-search: the problem was taken".into()));
                };
                let x = &ts.vertices[ts.scored];
                let c = objective.cost(x).map_err(|e| bad(&e))?;
                objective.scored.borrow_mut().push((x.clone(), c));
                ts.scored += 1;
                if ts.scored == ts.vertices.len() {
                    let start: IterState<Vec<f64>, (), (), (), (), f64> = IterState::new();
                    let (state, _) = ts
                        .solver
                        .init(&mut ts.problem, start)
                        .map_err(|e| bad(&e))?;
                    ts.state = Some(state);
                    self.in_task = 0;
                    self.next_of_task();
                }
            }
            Stage::Generation => {
                let Some(mut ts) = self.current.take() else {
                    return Err(ScenarioError("gain-search: no search under way".into()));
                };
                self.iteration += 1;
                let Some(state) = ts.state.take() else {
                    return Err(ScenarioError(
                        "gain-search: the solver is not initialised".into(),
                    ));
                };
                ts.state = Some(
                    ts.solver
                        .next_iter(&mut ts.problem, state)
                        .map_err(|e| bad(&e))?
                        .0,
                );
                let Some(objective) = ts.problem.problem.as_ref() else {
                    return Err(ScenarioError("gain-search: the problem was taken".into()));
                };
                let mut tl = objective.tally.borrow_mut();
                if tl.improved {
                    self.gains = tl.best.0;
                    self.evals = self.evaluate_all();
                    out.episodes = self.incumbent_episodes(ts.task, &objective.starts);
                }
                let mut r = self.record(self.iteration, ts.task);
                r.accepted = Some(tl.improved);
                r.training_violations = tl.violations;
                r.search = Some(Generation {
                    gains: self.gains,
                    train_cost: tl.best.1,
                    candidates: tl.candidates,
                    not_hurwitz: tl.not_hurwitz,
                    touched_tube: tl.touched_tube,
                });
                out.record = Some(r.clone());
                self.records.push(r);
                (tl.improved, tl.candidates, tl.not_hurwitz, tl.touched_tube) = (false, 0, 0, 0);
                tl.violations = 0;
                drop(tl);
                out.progress = Some((self.iteration, self.total));
                self.current = Some(ts);
                self.in_task += 1;
                self.next_of_task();
            }
            Stage::Finished => {}
        }
        Ok(out)
    }

    /// After a generation (or a task's start): the next generation, the next task, or the end.
    fn next_of_task(&mut self) {
        if self.in_task < self.iterations {
            self.next = Stage::Generation;
            return;
        }
        self.current = None;
        self.task_index += 1;
        self.next = if self.task_index < self.s.training.tasks.len() {
            Stage::BeginTask
        } else {
            Stage::Finished
        };
    }

    /// The result: the incumbent, whose policy names its scenario.
    pub(super) fn finish(self) -> TrainingResult {
        let mut c = gain_search_controller(&self.s, self.gains);
        if let Controller::IrlPi(c) = &mut c {
            c.policy.scenario = Some(PolicyScenario::of(&self.s));
        }
        TrainingResult {
            kind: ControllerKind::GainSearch,
            records: self.records,
            references: self.references,
            controller: c,
        }
    }
}

/// Run the whole search ([`Search`] stepped to its end).
#[cfg(test)]
fn search(
    s: &Scenario,
    iterations: usize,
    optimum: Option<&LinearGains>,
) -> Result<TrainingResult, ScenarioError> {
    let mut run = Search::new(s, iterations, optimum.copied())?;
    while !run.done() {
        run.step()?;
    }
    Ok(run.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `paper` with short runs and few training starts (a fast search).
    fn small() -> Scenario {
        let mut s = Scenario::paper();
        s.training.search_starts = 2;
        s.training.eval_length = 1.0;
        s
    }

    #[test]
    fn it_improves_a_rough_law_and_keeps_no_violating_candidate() {
        let mut s = small();
        // The study's gains: +42 % over the tuned law on the evaluation starts.
        (s.nominal.k1, s.nominal.k2, s.nominal.k3) = (1.0, 10.0, 4.0);
        let r = search(&s, 4, None).expect("searches");
        let first = &r.records[0];
        let last = r.records.last().expect("records");
        assert_eq!(r.records.len(), 5);
        // Measured: 0.59 × after 4 generations.
        assert!(
            last.eval.cost_feedback < 0.9 * first.eval.cost_feedback,
            "{} vs {}",
            last.eval.cost_feedback,
            first.eval.cost_feedback
        );
        // The incumbent's training cost never rises, and every kept law ran inside the tubes.
        let costs: Vec<f64> = r.records[1..]
            .iter()
            .map(|x| x.search.expect("a generation").train_cost)
            .collect();
        assert!(costs.windows(2).all(|w| w[1] <= w[0]), "{costs:?}");
        assert!(r.records.iter().all(|x| x.eval.violations == 0));
        let gains = r.gains().expect("a gain-search policy");
        assert_eq!(gains, &last.search.expect("a generation").gains);
        // Deterministic from the seed.
        let again = search(&s, 4, None).expect("searches");
        assert_eq!(again.gains(), r.gains());
    }

    #[test]
    fn a_candidate_that_touches_a_tube_is_rejected_and_never_kept() {
        let mut s = small();
        // A tube that closes within the first second: every start leaves it (and each episode
        // ends at its first violation).
        s.constraints.tube1.rate = 20.0;
        s.on_violation = crate::config::OnViolation::Stop;
        let r = search(&s, 3, None).expect("searches");
        let start = LinearGains::nominal(&s.nominal, 0.5);
        let gens: Vec<Generation> = r.records[1..]
            .iter()
            .map(|x| x.search.expect("a generation"))
            .collect();
        let tried: usize = gens.iter().map(|g| g.candidates).sum();
        let touched: usize = gens.iter().map(|g| g.touched_tube + g.not_hurwitz).sum();
        assert!(tried > 0);
        assert_eq!(touched, tried, "every candidate run left the tube");
        assert!(
            gens.iter()
                .all(|g| g.gains == start && g.train_cost.is_infinite())
        );
        assert!(r.records[1..].iter().all(|x| x.accepted == Some(false)));
        assert!(r.records[1..].iter().any(|x| x.training_violations > 0));
        assert_eq!(r.gains(), Some(&start));
    }
}
