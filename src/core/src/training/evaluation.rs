//! One training episode, and the frozen evaluation of a policy from the fixed starts against
//! the nominal law and the step-1 LQR.

use crate::config::{ControllerKind, PlantKind, Scenario, ScenarioError, ScheduleSegment};
use crate::controller::Controller;
use crate::controller::irl_pi::lqr;
use crate::controller::irl_pi::{IrlPi, Policy};
use crate::reference::{RefPose, TaskSchedule};
use crate::{Simulation, Status};
use nalgebra::DMatrix;
use serde::Serialize;

/// The reference pose of task `task` at its t = 0 (the arm's: its joint reference q_r(0)).
pub fn start_pose(s: &Scenario, task: usize) -> RefPose {
    TaskSchedule::of(s).task_pose(task, 0.0)
}

/// The scenario of one episode: task `task` alone for `length` s from the reference pose at
/// t = 0 offset by `offset` = [Δx, Δy, Δψ] (the arm: [Δq1, Δq2] from q_r(0), the third entry
/// unused and the pose's third 0), ν(0) = α̂(0), no edits.
pub fn episode_scenario(
    base: &Scenario,
    task: usize,
    offset: [f64; 3],
    length: f64,
    seed: u64,
) -> Scenario {
    let mut s = base.clone();
    let r = start_pose(base, task);
    s.seed = seed;
    s.duration = length;
    s.edits.clear();
    s.initial_velocity = None;
    s.initial_pose = [
        r.jet.p.x + offset[0],
        r.jet.p.y + offset[1],
        if base.plant.kind == PlantKind::Arm {
            0.0
        } else {
            r.psi + offset[2]
        },
    ];
    s.schedule.segments = vec![ScheduleSegment {
        task,
        start: 0.0,
        end: length,
    }];
    s
}

/// One run of `controller` on `scenario` (as `kind`); the simulation, with the controller in it.
pub fn run_episode(
    scenario: &Scenario,
    kind: ControllerKind,
    controller: Controller,
) -> Simulation {
    let mut sim = start_episode(scenario, kind, controller);
    sim.run();
    sim
}

/// [`run_episode`] before its first step (stepped a slice at a time by the [`Trainer`](super::Trainer)).
pub fn start_episode(
    scenario: &Scenario,
    kind: ControllerKind,
    mut controller: Controller,
) -> Simulation {
    controller.reset_episode();
    let mut sim = Simulation::new(scenario, kind);
    sim.replace_controller(controller);
    sim
}

/// Step `sim` at most `budget` steps (taken from it); true once it is over.
pub(super) fn run_slice(sim: &mut Simulation, budget: &mut usize) -> bool {
    while *budget > 0 {
        *budget -= 1;
        if !sim.step() {
            return true;
        }
    }
    sim.status != Status::Running
}

/// Feedback cost, IAE and violations summed over evaluation runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Evaluation {
    pub cost_feedback: f64,
    /// Step 1's part of `cost_feedback` (ζ1 and α − α_ff: the cost `irl-pi` minimises).
    pub cost_feedback_step1: f64,
    /// Step 2's part (ζ2 and τ − τ_ref).
    pub cost_feedback_step2: f64,
    /// The discounted objective with the scenario's γ1, γ2: ∫ e^(−γ1 t)h1 + e^(−γ2 t)h2 dt
    /// (eq. 5, 16 without λ·ḃ), summed over the runs.
    pub cost_discounted: f64,
    /// Its step-1 part, ∫ e^(−γ1 t)h1 dt (the objective `irl-pi`'s step 1 minimises).
    pub cost_discounted_step1: f64,
    pub iae: f64,
    pub violations: usize,
    /// Largest ‖ζ1‖/κ1 seen.
    pub max_tube_ratio_1: f64,
    /// A run diverged.
    pub diverged: bool,
}

/// Evaluate `controller` frozen on task `task` from each of the scenario's evaluation starts.
pub fn evaluate(
    s: &Scenario,
    task: usize,
    kind: ControllerKind,
    controller: &Controller,
) -> Evaluation {
    evaluate_from(s, task, kind, controller, &s.training.eval_starts)
}

/// [`evaluate`] from the given starts ([Δx, Δy, Δψ] from the reference pose at t = 0), each
/// run `training.eval_length` s: `gain-search` scores a candidate with it on its training starts.
pub fn evaluate_from(
    s: &Scenario,
    task: usize,
    kind: ControllerKind,
    controller: &Controller,
    starts: &[[f64; 3]],
) -> Evaluation {
    let mut e = Evaluation::default();
    for start in starts {
        e.add(&run_episode(
            &evaluation_scenario(s, task, *start),
            kind,
            frozen(controller),
        ));
    }
    e
}

/// An evaluation run's scenario: task `task` from `start` for `training.eval_length` s.
fn evaluation_scenario(s: &Scenario, task: usize, start: [f64; 3]) -> Scenario {
    episode_scenario(s, task, start, s.training.eval_length, s.seed)
}

fn frozen(controller: &Controller) -> Controller {
    let mut c = controller.clone();
    c.freeze(true);
    c
}

impl Evaluation {
    /// Add one finished evaluation run.
    fn add(&mut self, sim: &Simulation) {
        let m = &sim.metrics.whole;
        self.cost_feedback += m.totals.cumulative_cost_feedback;
        self.cost_feedback_step1 += m.totals.cumulative_cost_feedback_step1;
        self.cost_feedback_step2 += m.totals.cumulative_cost_feedback_step2;
        self.cost_discounted += m.totals.discounted_cost_feedback;
        self.cost_discounted_step1 += m.totals.discounted_cost_feedback_step1;
        self.iae += m.totals.iae;
        self.violations += m.totals.violations;
        self.max_tube_ratio_1 = self.max_tube_ratio_1.max(m.totals.max_tube_ratio_1);
        self.diverged |= matches!(sim.status, Status::Diverged { .. });
    }
}

/// [`evaluate`] of one controller on several tasks, played a slice at a time: the same runs
/// in the same order, summed the same way.
pub(super) struct Evaluating {
    kind: ControllerKind,
    controller: Controller,
    /// (task, start) of every run, in order, and the next to start.
    runs: Vec<(usize, [f64; 3])>,
    next: usize,
    current: Option<Simulation>,
    out: Vec<(usize, Evaluation)>,
}

impl Evaluating {
    /// The evaluation of `controller` (as `kind`) on each of `tasks` from the evaluation starts.
    pub(super) fn new(
        s: &Scenario,
        tasks: &[usize],
        kind: ControllerKind,
        controller: &Controller,
    ) -> Evaluating {
        let starts = &s.training.eval_starts;
        Evaluating {
            kind,
            controller: controller.clone(),
            runs: tasks
                .iter()
                .flat_map(|&k| starts.iter().map(move |x| (k, *x)))
                .collect(),
            next: 0,
            current: None,
            out: tasks.iter().map(|&k| (k, Evaluation::default())).collect(),
        }
    }

    /// Step the runs at most `budget` steps (taken from it); true once every run is done.
    pub(super) fn advance(&mut self, s: &Scenario, budget: &mut usize) -> bool {
        while *budget > 0 {
            let sim = match &mut self.current {
                Some(sim) => sim,
                None => {
                    let Some(&(task, start)) = self.runs.get(self.next) else {
                        return true;
                    };
                    self.next += 1;
                    let es = evaluation_scenario(s, task, start);
                    self.current
                        .insert(start_episode(&es, self.kind, frozen(&self.controller)))
                }
            };
            if run_slice(sim, budget) {
                let task = self.runs[self.next - 1].0;
                if let (Some(sim), Some(e)) = (
                    self.current.take(),
                    self.out.iter_mut().find(|(k, _)| *k == task),
                ) {
                    e.1.add(&sim);
                }
            }
        }
        self.current.is_none() && self.next == self.runs.len()
    }

    /// Every task's evaluation (once [`Evaluating::advance`] said done).
    pub(super) fn result(self) -> Vec<(usize, Evaluation)> {
        self.out
    }
}

/// A task's references: the nominal law and the step-1 LQR of its error model (the robot's at
/// the task's (v_r, ω_r)). The arm's joint model: P and K 2 × 2, padded with zeros to the
/// robot's shapes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskReference {
    pub task: usize,
    pub v_r: f64,
    pub omega_r: f64,
    /// P of the discounted CARE, row-major (the joint model's in the leading 2 × 2).
    pub lqr_p: [[f64; 3]; 3],
    /// K = R1⁻¹BᵀP, row-major.
    pub lqr_k: [[f64; 3]; 2],
    pub nominal: Evaluation,
    pub lqr: Evaluation,
    /// The best law `gain-search` found (`train --optimum`), evaluated the same way.
    pub optimum: Option<Evaluation>,
}

impl TaskReference {
    pub fn lqr_p_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_fn(3, 3, |i, j| self.lqr_p[i][j])
    }
    /// LQR cost relative to the nominal's (−0.176 = 17.6 % cheaper).
    pub fn lqr_relative(&self) -> f64 {
        self.lqr.cost_feedback / self.nominal.cost_feedback - 1.0
    }
    /// The same on step 1's part of the feedback cost.
    pub fn lqr_step1_relative(&self) -> f64 {
        self.lqr.cost_feedback_step1 / self.nominal.cost_feedback_step1 - 1.0
    }
}

/// The LQR reference of task `task` (of the scenario's error model).
pub fn task_reference(s: &Scenario, task: usize) -> Result<TaskReference, ScenarioError> {
    let (mut r, [nominal, lqr]) = reference_laws(s, task)?;
    r.nominal = evaluate(s, task, ControllerKind::Nominal, &nominal);
    r.lqr = evaluate(s, task, ControllerKind::IrlPi, &lqr);
    Ok(r)
}

/// Task `task`'s reference before its evaluations (left at their defaults), and the laws they
/// evaluate: the nominal law and the LQR's P1 run as `irl-pi`'s improved policies run.
pub(super) fn reference_laws(
    s: &Scenario,
    task: usize,
) -> Result<(TaskReference, [Controller; 2]), ScenarioError> {
    let r = start_pose(s, task);
    let model = step1_model(s, &r)?;
    let k0 = model.nominal_gain(&s.nominal, r.v);
    let (p, k) = model
        .lqr(s.step1.q, s.step1.r, s.step1.gamma, &k0)
        .map_err(|e| ScenarioError(format!("the LQR reference of task {task}: {e}")))?;
    let n = model.n;
    let mut lqr_c = IrlPi::new(s);
    // The limit `irl-pi` converges to: the LQR's P1 run as its improved policies run.
    let mut policy = Policy {
        safety_in_improvement: s.training.safety_in_improvement,
        ..Policy::default()
    };
    policy.set_p1(&p);
    lqr_c.set_policy(policy);
    let reference = TaskReference {
        task,
        v_r: r.v,
        omega_r: r.omega,
        lqr_p: std::array::from_fn(|i| {
            std::array::from_fn(|j| if i < n && j < n { p[(i, j)] } else { 0.0 })
        }),
        lqr_k: std::array::from_fn(|i| {
            std::array::from_fn(|j| if j < n { k[(i, j)] } else { 0.0 })
        }),
        nominal: Evaluation::default(),
        lqr: Evaluation::default(),
        optimum: None,
    };
    Ok((
        reference,
        [nominal_controller(s), Controller::IrlPi(Box::new(lqr_c))],
    ))
}

/// Step 1's linear model of `s`'s error model at the reference pose `r` (the robot's
/// linearised at its (v_r, ω_r)); refused in one line for an error model without one.
pub fn step1_model(s: &Scenario, r: &RefPose) -> Result<lqr::Step1Model, ScenarioError> {
    lqr::Step1Model::of(s.method.error_model, r.v, r.omega).ok_or_else(|| {
        ScenarioError(format!(
            "field `method.error_model` = {}: irl-pi and gain-search train on robot_frame (the robot) or joint (the arm)",
            s.method.error_model.name()
        ))
    })
}

fn nominal_controller(s: &Scenario) -> Controller {
    Simulation::new(s, ControllerKind::Nominal).controller
}
