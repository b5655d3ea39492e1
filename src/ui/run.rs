//! The run state of the interactive simulator ([`RunState`]): the scenario, its live and draft
//! copies, the main run and its ghost, and the clock. Views read it through its accessors;
//! every change goes through its methods (rerun's `AppState` beside the view's `App`).

use crate::clock::{Instant, STEP_BUDGET_S};
use crate::scenario::{ControllerKind, EditAction, LiveEdit, Scenario, ScenarioError};
use crate::sim::{Simulation, Status};

/// The live trace keeps at most this many samples (it halves its resolution when full), so the
/// plots, the trail and memory stay bounded however long the app runs.
pub const LIVE_TRACE_CAP: usize = 8192;

/// The simulations, the ghost, the clock and the edits.
pub struct RunState {
    /// The scenario as loaded or last reset (before ablations, without edits).
    scenario: Scenario,
    /// `scenario` with every live edit so far: what the tuning panel shows.
    live: Scenario,
    /// Changes that apply at the next reset (tasks, schedule, seed, network sizes, …).
    draft: Scenario,
    /// The controller of the main run.
    kind: ControllerKind,
    sim: Simulation,
    /// The ghost run's controller, if one runs beside.
    ghost_kind: Option<ControllerKind>,
    ghost: Option<Simulation>,
    playing: bool,
    /// Simulated seconds per wall second.
    speed: f64,
    /// Step as fast as the frame budget allows.
    max_speed: bool,
    /// Stop at the scenario's `duration` (else run on, open-ended).
    stop_at_duration: bool,
    /// Simulated seconds owed to the clock.
    owed: f64,
    /// Measured real-time factor (smoothed), once the clock has run.
    real_time_factor: Option<f64>,
    /// Counts restarts, so views can tell a new run from the old one at the same time.
    generation: u64,
    /// Before the main run's first step, a copy of it stepped once
    /// ([`Simulation::first_step_preview`]): what the views show at t = 0.
    preview: Option<Simulation>,
    /// The same for the ghost.
    ghost_preview: Option<Simulation>,
}

impl RunState {
    /// `kind` running on `scenario` (validated), paused at t = 0.
    pub fn new(scenario: Scenario, kind: ControllerKind) -> RunState {
        let sim = Self::build(&scenario, kind, true);
        let preview = sim.first_step_preview();
        RunState {
            live: scenario.clone(),
            draft: scenario.clone(),
            scenario,
            kind,
            sim,
            ghost_kind: None,
            ghost: None,
            playing: false,
            speed: 1.0,
            max_speed: false,
            stop_at_duration: true,
            owed: 0.0,
            real_time_factor: None,
            generation: 0,
            preview,
            ghost_preview: None,
        }
    }

    /// Show the start before the first step: refresh the copies stepped once (after a restart,
    /// a replaced controller, a live edit or a push at t = 0; none once the runs have stepped).
    fn refresh_preview(&mut self) {
        self.preview = self.sim.first_step_preview();
        self.ghost_preview = self.ghost.as_ref().and_then(Simulation::first_step_preview);
    }

    /// What the views draw (scene, overlay, readouts, arrows, plots): the main run, or before
    /// its first step the copy stepped once, so the start (robot, reference, constraint and the
    /// command at t = 0) shows before Play. The clock, the controls and the exports read
    /// [`RunState::sim`].
    pub fn shown(&self) -> &Simulation {
        match &self.preview {
            Some(p) if self.sim.step_index == 0 => p,
            _ => &self.sim,
        }
    }

    /// What the views draw of the ghost run, like [`RunState::shown`].
    pub fn shown_ghost(&self) -> Option<&Simulation> {
        let g = self.ghost.as_ref()?;
        match &self.ghost_preview {
            Some(p) if g.step_index == 0 => Some(p),
            _ => Some(g),
        }
    }

    fn build(scenario: &Scenario, kind: ControllerKind, stop_at_duration: bool) -> Simulation {
        let mut s = scenario.clone();
        s.edits.clear();
        let mut sim = Simulation::new(&s, kind);
        sim.set_trace_cap(Some(LIVE_TRACE_CAP));
        sim.set_open_ended(!stop_at_duration);
        sim
    }

    /// The scenario as loaded or last reset (before ablations, without edits).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The scenario with every live edit so far: what the tuning panel shows.
    pub fn live(&self) -> &Scenario {
        &self.live
    }

    /// Changes that apply at the next reset.
    pub fn draft(&self) -> &Scenario {
        &self.draft
    }

    /// The draft to edit (tasks, schedule, seed, network sizes): nothing runs it before
    /// [`RunState::reset`].
    pub fn draft_mut(&mut self) -> &mut Scenario {
        &mut self.draft
    }

    /// Forget the draft's changes.
    pub fn discard_draft(&mut self) {
        self.draft = self.scenario.clone();
    }

    /// The controller of the main run.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The main run.
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The ghost run's controller, if one runs beside.
    pub fn ghost_kind(&self) -> Option<ControllerKind> {
        self.ghost_kind
    }

    /// The ghost run, if one runs beside.
    pub fn ghost(&self) -> Option<&Simulation> {
        self.ghost.as_ref()
    }

    /// The clock runs.
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// Start or stop the clock.
    pub fn set_playing(&mut self, playing: bool) {
        self.playing = playing;
    }

    /// Simulated seconds per wall second.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Set the clock's speed (simulated seconds per wall second).
    pub fn set_speed(&mut self, speed: f64) {
        self.speed = speed;
    }

    /// Step as fast as the frame budget allows.
    pub fn max_speed(&self) -> bool {
        self.max_speed
    }

    /// Step as fast as the frame budget allows (or at [`RunState::speed`]).
    pub fn set_max_speed(&mut self, max: bool) {
        self.max_speed = max;
    }

    /// Stop at the scenario's `duration` (else run on, open-ended).
    pub fn stop_at_duration(&self) -> bool {
        self.stop_at_duration
    }

    /// Measured real-time factor (smoothed), once the clock has run.
    pub fn real_time_factor(&self) -> Option<f64> {
        self.real_time_factor
    }

    /// How many times the runs restarted.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Start again from t = 0 with the draft (seed, tasks, sizes, …) and the current live
    /// values; the edit history is cleared. A draft that does not validate changes nothing.
    pub fn reset(&mut self) -> Result<(), ScenarioError> {
        let mut next = self.draft.clone();
        for t in crate::scenario::LIVE_TUNABLES {
            if let (Some(v), Some(slot)) = (self.live.live_value(t.key), next.live_value_mut(t.key))
            {
                *slot = v;
            }
        }
        next.edits.clear();
        next.check()?;
        self.check_suits(&next)?;
        self.scenario = next.clone();
        self.draft = next;
        self.restart();
        Ok(())
    }

    /// Restart the runs of the current scenario (no setting changes).
    fn restart(&mut self) {
        self.sim = Self::build(&self.scenario, self.kind, self.stop_at_duration);
        self.ghost = self
            .ghost_kind
            .map(|k| Self::build(&self.scenario, k, self.stop_at_duration));
        self.live = self.scenario.clone();
        self.owed = 0.0;
        self.generation += 1;
        self.refresh_preview();
    }

    /// Whether `scenario` suits the main and the ghost controller
    /// (`config::check_controllers`: γ = 0 is refused for the online critic).
    pub fn check_suits(&self, scenario: &Scenario) -> Result<(), ScenarioError> {
        crate::sim::config::check_controllers(
            scenario,
            std::iter::once(self.kind).chain(self.ghost_kind),
        )
    }

    /// Change the main controller (restarts the run); true if it changed. A controller the
    /// scenario does not suit (`config::check_controller`: γ = 0 for the online critic) is
    /// refused and nothing changes.
    pub fn set_controller(&mut self, kind: ControllerKind) -> Result<bool, ScenarioError> {
        crate::sim::config::check_controller(&self.scenario, kind)?;
        let changed = kind != self.kind;
        if changed {
            self.kind = kind;
            self.restart();
        }
        Ok(changed)
    }

    /// [`RunState::set_ghost`], refused (nothing changes) for a controller the scenario does not
    /// suit (`config::check_controller`).
    pub fn try_set_ghost(&mut self, kind: Option<ControllerKind>) -> Result<(), ScenarioError> {
        if let Some(k) = kind {
            crate::sim::config::check_controller(&self.scenario, k)?;
        }
        self.set_ghost(kind);
        Ok(())
    }

    /// Put `controller` in place of the main run's (a trained policy, at t = 0).
    pub fn replace_controller(&mut self, controller: crate::sim::controller::Controller) {
        self.sim.replace_controller(controller);
        self.refresh_preview();
    }

    /// Put `controller` in place of the ghost run's, if one runs (a policy to compare, at t = 0).
    pub fn replace_ghost_controller(&mut self, controller: crate::sim::controller::Controller) {
        if let Some(g) = &mut self.ghost {
            g.replace_controller(controller);
            self.refresh_preview();
        }
    }

    /// Restart from t = 0 with `main` as the main run's controller (of `kind`) and `ghost`
    /// beside it as a ghost of `ghost_kind`: a trained policy beside the law its training
    /// started from. A controller the scenario does not suit is refused and nothing changes.
    pub fn run_pair(
        &mut self,
        kind: ControllerKind,
        main: crate::sim::controller::Controller,
        ghost_kind: ControllerKind,
        ghost: crate::sim::controller::Controller,
    ) -> Result<(), ScenarioError> {
        crate::sim::config::check_controllers(&self.scenario, [kind, ghost_kind])?;
        self.kind = kind;
        self.ghost_kind = Some(ghost_kind);
        self.restart();
        self.sim.replace_controller(main);
        if let Some(g) = &mut self.ghost {
            g.replace_controller(ghost);
        }
        self.refresh_preview();
        Ok(())
    }

    /// Run a ghost of `kind` beside the main run (restarts both so they stay in step).
    pub fn set_ghost(&mut self, kind: Option<ControllerKind>) {
        if kind != self.ghost_kind {
            self.ghost_kind = kind;
            self.restart();
        }
    }

    /// Run on past the scenario's duration (or stop there).
    pub fn set_stop_at_duration(&mut self, stop: bool) {
        self.stop_at_duration = stop;
        self.sim.set_open_ended(!stop);
        if let Some(g) = &mut self.ghost {
            g.set_open_ended(!stop);
        }
    }

    /// Apply a live edit to the main run (and the ghost) at the next step boundary; the
    /// live scenario's value follows.
    pub fn edit(&mut self, edit: &LiveEdit) -> Result<(), ScenarioError> {
        self.sim.apply(edit)?;
        if let Some(g) = &mut self.ghost {
            let _ = g.apply(edit);
        }
        if let Ok(EditAction::Set(key, value)) = edit.action() {
            let _ = self.live.set_live(key, value);
        }
        if self.sim.step_index == 0 {
            self.refresh_preview();
        }
        Ok(())
    }

    /// Advance both runs by one step; false once the main run is over.
    pub fn step_once(&mut self) -> bool {
        let more = self.sim.step();
        if let Some(g) = &mut self.ghost {
            g.step();
        }
        more
    }

    /// Advance by `n` steps (stops early when the run ends).
    pub fn step_n(&mut self, n: usize) {
        for _ in 0..n {
            if !self.step_once() {
                break;
            }
        }
    }
    /// The clock: `wall_dt` seconds of wall time passed; step what is owed at the current
    /// speed, spending at most [`STEP_BUDGET_S`] of wall time. Returns the steps taken.
    pub fn advance(&mut self, wall_dt: f64) -> usize {
        if !self.playing || self.sim.status != Status::Running {
            self.owed = 0.0;
            return 0;
        }
        let dt = self.sim.scenario.dt;
        let start = Instant::now();
        let mut steps = 0;
        if self.max_speed {
            while start.elapsed().as_secs_f64() < STEP_BUDGET_S {
                for _ in 0..64 {
                    if !self.step_once() {
                        break;
                    }
                    steps += 1;
                }
                if self.sim.status != Status::Running {
                    break;
                }
            }
        } else {
            self.owed += wall_dt.clamp(0.0, 0.25) * self.speed;
            // (A relative tolerance, so 0.05 s owed at dt = 1 ms is 50 steps, not 49.)
            while self.owed >= dt * (1.0 - 1e-9) {
                if !self.step_once() {
                    break;
                }
                steps += 1;
                self.owed -= dt;
                if steps % 64 == 0 && start.elapsed().as_secs_f64() > STEP_BUDGET_S {
                    self.owed = 0.0;
                    break;
                }
            }
        }
        if wall_dt > 0.0 {
            let rtf = steps as f64 * dt / wall_dt;
            self.real_time_factor = Some(match self.real_time_factor {
                Some(old) => 0.9 * old + 0.1 * rtf,
                None => rtf,
            });
        }
        if self.sim.status != Status::Running {
            self.playing = false;
        }
        steps
    }

    /// The scenario that `safe-lirl run` replays to this run: the scenario at reset with the
    /// controller, the ghost-free settings and every live edit with its step. A run that went
    /// past `duration` exports a duration (and a last segment) long enough for its steps.
    pub fn export_scenario(&self) -> Scenario {
        let mut s = self.scenario.clone();
        s.controller = self.kind;
        s.edits = self.sim.edits.clone();
        let ran = self.sim.time();
        if ran > s.duration {
            s.duration = ran;
            if let Some(last) = s.schedule.segments.last_mut() {
                last.end = last.end.max(ran);
            }
        }
        s
    }
}
