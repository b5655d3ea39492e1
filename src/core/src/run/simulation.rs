//! [`Simulation`]: the plant, the task schedule, the tubes, the identifier and the controller
//! built from one seeded RNG; `step()` advances one `dt` (RK4 for the plant with τ held over the
//! step; explicit Euler at the same `dt` for every weight ODE and the identifier).

use super::metrics::{Metrics, SegmentMetrics, StepMetrics};
use super::trace::{Sample, Trace};
use crate::config;
use crate::config::{ControllerKind, EditAction, LiveEdit, OnViolation, Scenario, ScenarioError};
use crate::controller::{self, Controller, StepInput};
use crate::learning::identifier::Identifier;
use crate::math::isa;
use crate::plant::Plant;
use crate::reference::TaskSchedule;
use crate::safety::barrier::TubeGenerator;
use nalgebra::{Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};

use super::{
    DIVERGENCE_BOUND, Snapshot, Status, TRACE_RESERVE, TUBE_RATIO_BOUND, effective_scenario,
};

#[derive(Clone)]
pub struct Simulation {
    /// The scenario as it runs (ablation applied).
    pub scenario: Scenario,
    pub kind: ControllerKind,
    pub step_index: usize,
    /// The plant (robot or arm); no controller reads it.
    pub plant: Plant,
    pub schedule: TaskSchedule,
    pub tube1: TubeGenerator,
    pub tube2: TubeGenerator,
    pub controller: Controller,
    pub identifier: Identifier,
    pub metrics: Metrics,
    pub trace: Trace,
    pub status: Status,
    pub last: Snapshot,
    /// The live edits applied so far, each with the step it applied at (replayed from
    /// `scenario.edits`, then any applied live).
    pub edits: Vec<LiveEdit>,
    rng: ChaCha8Rng,
    digest: Sha256,
    first_task: usize,
    total_steps: usize,
    /// Index into `scenario.edits` of the next edit to replay.
    next_edit: usize,
    /// Keep at most this many trace samples (halving the resolution when full); `None`: all.
    trace_cap: Option<usize>,
    /// Record every `record_every · record_stride` steps (the stride doubles at each halving).
    record_stride: usize,
    /// Whether trace samples are recorded at all (a sweep keeps only metrics and the digest).
    recording: bool,
}

impl Simulation {
    /// A run of `kind` on `scenario` (validated), seeded by `scenario.seed`.
    pub fn new(scenario: &Scenario, kind: ControllerKind) -> Simulation {
        let s = effective_scenario(scenario, kind);
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        let schedule = TaskSchedule::of(&s);
        let first_task = schedule.current_task();
        let q = Vector3::new(s.initial_pose[0], s.initial_pose[1], s.initial_pose[2]);
        // The identifier first, so every controller sees the same identifier features.
        let mut identifier = Identifier::new(&s.identifier, s.plant.kind, &mut rng);
        let mut controller = match kind {
            ControllerKind::Lit => {
                Controller::Lit(Box::new(controller::lit::Lit::new(&s, &mut rng)))
            }
            ControllerKind::IrlPi | ControllerKind::GainSearch => {
                Controller::IrlPi(Box::new(controller::irl_pi::IrlPi::new(&s)))
            }
            _ => Controller::Proposed(Box::new(controller::proposed::Proposed::new(
                &s, kind, &mut rng,
            ))),
        };
        let tube1 = TubeGenerator::from(&s.constraints.tube1);
        let tube2 = TubeGenerator::from(&s.constraints.tube2);
        // ν(0) = α̂(0) unless given (METHOD.md 1.9).
        let nu0 = match s.initial_velocity {
            Some(nu) => Vector2::new(nu[0], nu[1]),
            None => {
                let r = schedule.pose(0.0);
                controller.virtual_control(&q, &r, tube1.kappa(0.0))
            }
        };
        identifier.nu_hat = nu0;
        let mut metrics = Metrics::default();
        metrics.segments.push(SegmentMetrics::new(
            first_task,
            &s.tasks[first_task].name,
            0.0,
        ));
        let total_steps = s.steps();
        Simulation {
            plant: Plant::new(&s.plant, s.tasks[first_task].plant.as_ref(), q, nu0),
            trace: Trace {
                label: kind.name().to_string(),
                samples: Vec::with_capacity((total_steps / s.record_every + 1).min(TRACE_RESERVE)),
                task_switches: Vec::new(),
                plant: s.plant.kind,
            },
            scenario: s,
            kind,
            step_index: 0,
            schedule,
            tube1,
            tube2,
            controller,
            identifier,
            metrics,
            status: Status::Running,
            last: Snapshot::default(),
            edits: Vec::new(),
            rng,
            digest: Sha256::new(),
            first_task,
            total_steps,
            next_edit: 0,
            trace_cap: None,
            record_stride: 1,
            recording: true,
        }
    }

    /// Run `controller` in place of the one built, before the first step (training episodes
    /// carry a policy or learned weights over; `run --policy`): ν(0) = α̂(0) is recomputed with
    /// it unless the scenario gives ν(0).
    pub fn replace_controller(&mut self, controller: Controller) {
        self.controller = controller;
        if self.step_index == 0 && self.scenario.initial_velocity.is_none() {
            let r = self.schedule.pose(0.0);
            let nu0 = self
                .controller
                .virtual_control(&self.plant.x1(), &r, self.tube1.kappa(0.0));
            self.plant.set_x2(nu0);
            self.identifier.nu_hat = nu0;
        }
    }

    /// Run on past the scenario's `duration` until stopped (the interactive simulator): the
    /// last scheduled task goes on and the tubes keep their final width.
    pub fn set_open_ended(&mut self, open: bool) {
        self.total_steps = if open {
            usize::MAX
        } else {
            self.scenario.steps()
        };
    }

    /// Bound the trace to `cap` samples (≥ 2): when it is full every other sample is dropped
    /// and recording continues at half the rate, so memory stays flat however long it runs
    /// while the whole history stays visible.
    pub fn set_trace_cap(&mut self, cap: Option<usize>) {
        self.trace_cap = cap.map(|c| c.max(2));
    }

    /// Record trace samples (the default) or none: metrics, divergence checks and the digest
    /// are the same either way.
    pub fn set_recording(&mut self, on: bool) {
        self.recording = on;
    }

    /// Apply a live edit now, at the boundary before step `step_index` (its `step` field is
    /// ignored and recorded as now). A `set` re-applies the controller's ablation (so
    /// `no-barrier` keeps λ = 0) and retunes without touching learned weights.
    pub fn apply(&mut self, edit: &LiveEdit) -> Result<(), ScenarioError> {
        let now = LiveEdit {
            step: self.step_index,
            ..edit.clone()
        };
        match edit.action()? {
            EditAction::Set(key, value) => {
                self.scenario.set_live(key, value)?;
                self.scenario = effective_scenario(&self.scenario, self.kind);
                self.controller.retune(&self.scenario);
                self.tube1 = TubeGenerator::from(&self.scenario.constraints.tube1);
                self.tube2 = TubeGenerator::from(&self.scenario.constraints.tube2);
            }
            EditAction::SwitchTask(task) => {
                if task >= self.scenario.tasks.len() {
                    return Err(ScenarioError(format!(
                        "switch_task = {task}: must name a task 0..{}",
                        self.scenario.tasks.len()
                    )));
                }
                if !self.switch_task(task) {
                    return Err(ScenarioError(format!(
                        "switch_task = {task}: already the current task, or the run is over"
                    )));
                }
            }
            EditAction::Push(d) => self.push(d)?,
        }
        self.edits.push(now);
        Ok(())
    }

    /// ‖ζ1‖/κ1 now (at this step boundary) if the robot's position were moved by `d` (m, world
    /// frame): the margin a push would leave (eq. 3; 1 is the tube wall).
    pub fn margin_after_push(&self, d: [f64; 2]) -> f64 {
        let t = self.time();
        let mut q = self.plant.x1();
        q.x += d[0];
        q.y += d[1];
        let r = self.schedule.pose(t);
        let z = controller::NominalLaw::of(&self.scenario).step1(&q, &r);
        let norm = z.z().iter().map(|x| x * x).sum::<f64>().sqrt();
        norm / self.tube1.kappa(t)
    }

    /// Push the robot's position by `d` (a live edit): refused if the run is over or the push
    /// would put ‖ζ1‖ at or beyond κ1 (a push shows the barrier at work; it does not break it).
    fn push(&mut self, d: [f64; 2]) -> Result<(), ScenarioError> {
        if self.status != Status::Running {
            return Err(ScenarioError("push: the run is over".into()));
        }
        let len = d[0].hypot(d[1]);
        if !len.is_finite() || len > config::MAX_PUSH {
            return Err(ScenarioError(format!(
                "push = [{}, {}]: must be finite and at most {} m long",
                d[0],
                d[1],
                config::MAX_PUSH
            )));
        }
        let margin = self.margin_after_push(d);
        if margin >= 1.0 {
            return Err(ScenarioError(format!(
                "push = [{:.3}, {:.3}]: would leave the tube (‖ζ1‖/κ1 = {margin:.3})",
                d[0], d[1]
            )));
        }
        self.plant.push(d);
        Ok(())
    }

    /// The scenario's recorded edits due at this step boundary.
    fn replay_edits(&mut self) {
        while let Some(e) = self.scenario.edits.get(self.next_edit) {
            if e.step != self.step_index {
                break;
            }
            let e = e.clone();
            self.next_edit += 1;
            // Validation already checked these; one that cannot apply (a switch to the task
            // already running) is skipped, exactly as it was live.
            let _ = self.apply(&e);
        }
    }

    /// This run as its first step leaves it, on a copy (this run does not advance): the copy's
    /// trace holds the t = 0 sample (the scenario's initial state, the reference, κ1, κ2 and
    /// the command there) and its `last` that step's snapshot, so a view can show the start
    /// before anything ran. `None` once this run has stepped, or if that step diverges.
    pub fn first_step_preview(&self) -> Option<Simulation> {
        if self.step_index != 0 || self.status != Status::Running {
            return None;
        }
        let mut preview = self.clone();
        preview.recording = true;
        preview.step();
        (!preview.trace.samples.is_empty()).then_some(preview)
    }

    /// Simulated time now.
    pub fn time(&self) -> f64 {
        self.step_index as f64 * self.scenario.dt
    }

    pub fn total_steps(&self) -> usize {
        self.total_steps
    }

    /// Run to the end (or until stopped or diverged).
    pub fn run(&mut self) -> &Status {
        while self.step() {}
        &self.status
    }

    /// Switch to task `k` now (a live edit at a step boundary): the reference blends into it,
    /// the plant takes the task's changes and the finished segment stores its LL anchor.
    pub fn switch_task(&mut self, k: usize) -> bool {
        let t = self.time();
        if self.status != Status::Running || !self.schedule.switch_now(k, t) {
            return false;
        }
        self.begin_segment(k, t);
        true
    }

    fn begin_segment(&mut self, task: usize, t: f64) {
        if let Some(seg) = self.metrics.segments.last_mut() {
            self.controller.end_segment(seg.task);
            seg.critic_distance_to_first_task_anchor =
                self.controller.anchor_distance(self.first_task);
        }
        self.metrics.segments.push(SegmentMetrics::new(
            task,
            &self.scenario.tasks[task].name,
            t,
        ));
        self.plant.change(
            &self.scenario.plant,
            self.scenario.tasks[task].plant.as_ref(),
        );
        self.trace.task_switches.push(t);
    }

    /// Advance one step; false once the run is over.
    pub fn step(&mut self) -> bool {
        isa::dispatch!(self.step_avx2(), self.step_body())
    }

    /// [`Simulation::step`] for AVX2 + FMA (`isa`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_avx2(&mut self) -> bool {
        self.step_body()
    }

    #[inline(always)]
    fn step_body(&mut self) -> bool {
        if self.status != Status::Running {
            return false;
        }
        self.replay_edits();
        let dt = self.scenario.dt;
        let k = self.step_index;
        let t = self.time();
        if let Some(task) = self.schedule.advance(t) {
            self.begin_segment(task, t);
        }
        let reference = self.schedule.pose(t);
        let (q, nu) = (self.plant.x1(), self.plant.x2());
        let (kappa1, kappa2) = (self.tube1.kappa(t), self.tube2.kappa(t));
        let input = StepInput {
            t,
            dt,
            q,
            nu,
            reference: &reference,
            kappa1,
            kappa1_rate: self.tube1.rate_at(kappa1),
            kappa2,
            kappa2_rate: self.tube2.rate_at(kappa2),
            estimate: self.identifier.estimate(
                &Plant::identifier_input(self.scenario.plant.kind, &q, &nu),
                &nu,
            ),
        };
        let cmd = self.controller.step(&input, &mut self.rng);
        let sane = cmd
            .alpha
            .iter()
            .chain(cmd.tau.iter())
            .chain(cmd.bellman.iter())
            .all(|x| x.is_finite() && x.abs() < DIVERGENCE_BOUND);
        if !sane {
            return self.diverge(k, t, "command or Bellman error non-finite or beyond 1e6");
        }

        let z1_norm = cmd.step1.z().iter().map(|x| x * x).sum::<f64>().sqrt();
        let z2_norm = cmd.z2.norm();
        let (ratio1, ratio2) = (z1_norm / input.kappa1, z2_norm / input.kappa2);
        let violated = ratio1 >= 1.0 || ratio2 >= 1.0;
        let m1 = &self.scenario.step1;
        let m2 = &self.scenario.step2;
        let tau_ref = self.plant.reference_input(&reference);
        let states = m1.q * z1_norm * z1_norm + m2.q * z2_norm * z2_norm;
        let step = StepMetrics {
            t,
            dt,
            z1_norm,
            z2_norm,
            ratio1,
            ratio2,
            violated,
            cost: states + m1.r * cmd.alpha.norm_squared() + m2.r * cmd.tau.norm_squared(),
            cost_feedback: states
                + m1.r * (cmd.alpha - cmd.step1.alpha_ff).norm_squared()
                + m2.r * (cmd.tau - tau_ref).norm_squared(),
            cost_feedback_step1: m1.q * z1_norm * z1_norm
                + m1.r * (cmd.alpha - cmd.step1.alpha_ff).norm_squared(),
            cost_feedback_step2: m2.q * z2_norm * z2_norm
                + m2.r * (cmd.tau - tau_ref).norm_squared(),
            discount: [
                crate::math::portable::exp(-m1.gamma * t),
                crate::math::portable::exp(-m2.gamma * t),
            ],
            tau: [cmd.tau.x, cmd.tau.y],
        };
        self.metrics.add(&step);
        self.last = Snapshot {
            t,
            reference,
            command: cmd,
            kappa1: input.kappa1,
            kappa2: input.kappa2,
        };
        if k.is_multiple_of(self.scenario.record_every) {
            if !self.controller.is_finite() || !self.identifier.is_finite() {
                return self.diverge(k, t, "non-finite network weights");
            }
            if self.recording && k.is_multiple_of(self.scenario.record_every * self.record_stride) {
                self.record(z1_norm, z2_norm);
            }
        }
        // The step's 64 bytes in one update (the same byte stream as eight of 8 bytes).
        let mut bytes = [0u8; 64];
        for (b, x) in bytes
            .chunks_exact_mut(8)
            .zip([t, q.x, q.y, q.z, nu.x, nu.y, cmd.tau.x, cmd.tau.y])
        {
            b.copy_from_slice(&x.to_le_bytes());
        }
        self.digest.update(bytes);
        if let Some((tube, ratio)) = [(1, ratio1), (2, ratio2)]
            .into_iter()
            .find(|(_, r)| r.is_nan() || *r > TUBE_RATIO_BOUND)
        {
            return self.diverge(
                k,
                t,
                &format!(
                    "‖ζ{tube}‖/κ{tube} = {ratio:.4}: beyond {TUBE_RATIO_BOUND} times the tube"
                ),
            );
        }
        if violated && self.scenario.on_violation == OnViolation::Stop {
            self.status = Status::Stopped { step: k, t };
            self.finish_segments();
            return false;
        }

        self.identifier.update(
            &Plant::identifier_input(self.scenario.plant.kind, &q, &nu),
            &nu,
            &cmd.tau,
            dt,
        );
        self.plant.step(&cmd.tau, t, dt);
        let (x1, x2) = (self.plant.x1(), self.plant.x2());
        if !x1
            .iter()
            .chain(x2.iter())
            .all(|x| x.is_finite() && x.abs() < DIVERGENCE_BOUND)
        {
            return self.diverge(k, t, "plant state non-finite or beyond 1e6");
        }
        self.step_index += 1;
        if self.step_index >= self.total_steps {
            self.status = Status::Finished;
            self.finish_segments();
            return false;
        }
        true
    }

    fn finish_segments(&mut self) {
        let d = self.controller.anchor_distance(self.first_task);
        if let Some(seg) = self.metrics.segments.last_mut() {
            seg.critic_distance_to_first_task_anchor = d;
        }
    }

    fn diverge(&mut self, step: usize, t: f64, reason: &str) -> bool {
        self.status = Status::Diverged {
            step,
            t,
            reason: reason.to_string(),
        };
        self.finish_segments();
        false
    }

    fn record(&mut self, z1_norm: f64, z2_norm: f64) {
        if let Some(cap) = self.trace_cap
            && self.trace.samples.len() >= cap
        {
            let mut i = 0;
            self.trace.samples.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.record_stride *= 2;
            let every = self.scenario.record_every * self.record_stride;
            if !self.step_index.is_multiple_of(every) {
                return;
            }
        }
        let s = &self.last;
        let c = &s.command;
        let nu = self.plant.x2();
        let (pose, pose_ref) = self
            .plant
            .pose(&s.reference, self.plant.x1().z + c.step1.e.z);
        let w = self.controller.weight_norms();
        let m = &self.metrics.whole;
        self.trace.samples.push(Sample {
            t: s.t,
            task: self.schedule.current_task(),
            x: pose.x,
            y: pose.y,
            psi: pose.psi,
            x_ref: pose_ref.x,
            y_ref: pose_ref.y,
            psi_ref: pose_ref.psi,
            e1: c.step1.e.x,
            e2: c.step1.e.y,
            e3: c.step1.e.z,
            z1_norm,
            kappa1: s.kappa1,
            z2_v: c.z2.x,
            z2_omega: c.z2.y,
            z2_norm,
            kappa2: s.kappa2,
            v: nu.x,
            omega: nu.y,
            v_cmd: c.alpha.x,
            omega_cmd: c.alpha.y,
            v_nominal: c.alpha_nominal.x,
            omega_nominal: c.alpha_nominal.y,
            omega_feedback: c.step1.alpha_fb.y,
            v_learned: c.alpha_learned.x,
            omega_learned: c.alpha_learned.y,
            v_safety: c.alpha_safety.x,
            omega_safety: c.alpha_safety.y,
            tau_r: c.tau.x,
            tau_l: c.tau.y,
            tau_safety_r: c.tau_safety.x,
            tau_safety_l: c.tau_safety.y,
            alpha_safety_norm: c.alpha_safety.norm(),
            bellman_error_1: c.bellman[0],
            bellman_error_2: c.bellman[1],
            critic1_norm: w[0],
            actor1_norm: w[1],
            critic2_norm: w[2],
            actor2_norm: w[3],
            iae: m.totals.iae,
            iae_velocity: m.totals.iae_velocity,
            cumulative_cost: m.totals.cumulative_cost,
            cumulative_cost_feedback: m.totals.cumulative_cost_feedback,
            cumulative_cost_feedback_step1: m.totals.cumulative_cost_feedback_step1,
            cumulative_cost_feedback_step2: m.totals.cumulative_cost_feedback_step2,
        });
    }

    /// SHA-256 of the full-resolution trajectory (t, q, ν, τ of every step), hex.
    pub fn trace_digest(&self) -> String {
        let d = self.digest.clone().finalize();
        d.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The true g2 in force (for showing ĝ against g; the controller never reads it).
    pub fn true_g2(&self) -> nalgebra::Matrix2<f64> {
        self.plant.g2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The preview is the first step, taken on a copy: its t = 0 sample and snapshot equal the
    /// run's own after that step, bit for bit, and the run itself has not moved.
    #[test]
    fn the_first_step_preview_is_the_first_step_without_taking_it() {
        let mut sim = Simulation::new(&Scenario::paper(), ControllerKind::Proposed);
        let preview = sim.first_step_preview().expect("a preview at t = 0");
        assert_eq!(sim.step_index, 0);
        assert!(sim.trace.samples.is_empty());
        assert_eq!(preview.trace.samples.len(), 1);
        assert_eq!(preview.trace.samples[0].t, 0.0);
        sim.step();
        assert_eq!(preview.trace.samples, sim.trace.samples);
        assert_eq!(preview.trace_digest(), sim.trace_digest());
        assert!(
            sim.first_step_preview().is_none(),
            "none once the run has stepped"
        );
    }
}
