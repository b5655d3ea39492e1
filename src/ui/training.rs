//! The app's side of training beside the frame (GUI.md, "Learning"): start, cancel and read a
//! [`TrainingJob`] (a thread natively, frames in the browser: [`Runner::PLATFORM`]), each
//! frame's share of it ([`App::pump_training`]), the replay of its episodes in the scene (the
//! robot restarting from each training start with the policy of its iteration, run again as
//! core simulations), and "Run policy" beside a ghost of the start law. The lessons read
//! [`App::trained_summary`].

pub use super::state::training::{
    REPLAY_EPISODE_S, REPLAY_PER_ITERATION, Replay, ReplayLabel, Runner, TRAIN_BUDGET_S,
    TrainingJob, replayed,
};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::controller::Controller;
use crate::sim::training::TrainingResult;

/// What a lesson's check reads of the last training run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainedSummary {
    pub kind: ControllerKind,
    /// Iterations (generations) trained.
    pub iterations: usize,
    /// The final policy's evaluation cost relative to the nominal law's, minus 1 (−0.1 = 10 %
    /// cheaper), and the best over the iterations.
    pub relative_to_nominal: f64,
    pub best_relative_to_nominal: f64,
    /// The step-1 LQR's, on the first trained task (the limit `irl-pi` converges to).
    pub lqr_relative_to_nominal: Option<f64>,
}

impl TrainedSummary {
    fn of(r: &TrainingResult) -> Option<TrainedSummary> {
        let last = r.records.last()?;
        Some(TrainedSummary {
            kind: r.kind,
            iterations: r.records.len() - 1,
            relative_to_nominal: last.relative_to_nominal,
            best_relative_to_nominal: r
                .records
                .iter()
                .map(|x| x.relative_to_nominal)
                .fold(f64::INFINITY, f64::min),
            lqr_relative_to_nominal: r.references.first().map(|t| t.lqr_relative()),
        })
    }
}

impl crate::ui::App {
    /// Start training `kind` (`irl-pi`, `gain-search`, `proposed`) for `iterations` per task
    /// on the current scenario and seed, beside the frame ([`Runner::PLATFORM`]); the scene
    /// replays its episodes as they come (unless turned off). Refused (the reason also in the
    /// notice) while one runs, or for a scenario `train` refuses.
    pub fn start_training(
        &mut self,
        kind: ControllerKind,
        iterations: usize,
    ) -> Result<(), String> {
        self.start_training_in(kind, iterations, Runner::PLATFORM)
    }

    /// [`App::start_training`] where `runner` says (the tests step the browser's way natively).
    pub fn start_training_in(
        &mut self,
        kind: ControllerKind,
        iterations: usize,
        runner: Runner,
    ) -> Result<(), String> {
        if self.view.learning.job.is_some() {
            return Err("training already runs (Cancel it first)".into());
        }
        self.stop_replay();
        let scenario = self.run.scenario().clone();
        let job = TrainingJob::start(&scenario, kind, iterations, runner).map_err(|e| {
            self.view.notice = Some(format!("not trained: {e}"));
            e
        })?;
        let l = &mut self.view.learning;
        l.job = Some(job);
        l.trained_on = Some(scenario);
        l.result = None;
        l.start_law = None;
        l.episodes.clear();
        l.replay = l.replay_while_training.then(Replay::default);
        self.view.notice = Some(format!("training {} ({iterations} per task)…", kind.name()));
        Ok(())
    }

    /// Stop the training under way (its result is dropped; the episodes played stay for a
    /// replay).
    pub fn cancel_training(&mut self) {
        if let Some(job) = self.view.learning.job.take() {
            job.cancel();
            self.view.notice = Some("training cancelled".into());
        }
    }

    /// The part of the training under way done, 0 to 1 (None when none runs).
    pub fn training_progress(&self) -> Option<f64> {
        self.view.learning.job.as_ref().map(|j| j.fraction)
    }

    /// The training under way.
    pub fn training(&self) -> Option<&TrainingJob> {
        self.view.learning.job.as_ref()
    }

    /// The last finished training run.
    pub fn training_result(&self) -> Option<&TrainingResult> {
        self.view.learning.result.as_ref()
    }

    /// The last finished training run in a few numbers.
    pub fn trained_summary(&self) -> Option<TrainedSummary> {
        self.training_result().and_then(TrainedSummary::of)
    }

    /// The frame's training work ([`App::ui`] calls it first): collect (or, in the browser,
    /// do) a bounded share of the training, then move the replay on.
    pub fn pump_training(&mut self, ctx: &egui::Context) {
        let l = &mut self.view.learning;
        if let Some(job) = &mut l.job {
            let pumped = job.pump();
            l.episodes
                .extend(pumped.episodes.into_iter().filter(replayed));
            if l.start_law.is_none() {
                l.start_law.clone_from(&job.start_law);
            }
            ctx.request_repaint();
            if let Some(outcome) = pumped.outcome {
                let kind = job.kind;
                l.job = None;
                self.view.notice = Some(match outcome {
                    Ok(r) => {
                        let n = r.records.len() - 1;
                        let rel = r.records.last().map_or(0.0, |x| x.relative_to_nominal);
                        l.result = Some(r);
                        format!(
                            "trained {} for {n} iterations: {:+.1} % vs nominal",
                            kind.name(),
                            100.0 * rel
                        )
                    }
                    Err(e) => format!("not trained: {e}"),
                });
            }
        }
        self.advance_replay();
    }

    /// Replay the last training run's episodes from its first (after it, the run returns).
    pub fn start_replay(&mut self) -> Result<(), String> {
        if self.view.learning.episodes.is_empty() {
            return Err("no training episodes to replay: press Train first".into());
        }
        self.stop_replay();
        self.view.learning.replay = Some(Replay::default());
        self.advance_replay();
        Ok(())
    }

    /// End the replay: the run it stood in for comes back as it was.
    pub fn stop_replay(&mut self) {
        if let Some(saved) = self.view.learning.replay.take().and_then(|r| r.saved) {
            self.swap_run(saved);
            self.view.notice = Some("replay over: back to the run".into());
        }
    }

    /// The run the user sees outside a replay: the one a replay stands in for, else the run
    /// (the link and exports describe it).
    pub fn user_run(&self) -> &crate::ui::RunState {
        self.view
            .learning
            .replay
            .as_ref()
            .and_then(|r| r.saved.as_ref())
            .unwrap_or(&self.run)
    }

    /// The episode the replay shows, if one does.
    pub fn replaying(&self) -> Option<ReplayLabel> {
        self.view.learning.replay.as_ref().and_then(|r| r.current)
    }

    /// Once the replayed episode is over, start the next (or, with none left and training
    /// over, end the replay).
    fn advance_replay(&mut self) {
        let Some(mut replay) = self.view.learning.replay.take() else {
            return;
        };
        let l = &self.view.learning;
        let over = replay.current.is_none() || self.run.sim().status != crate::sim::Status::Running;
        let live = l.job.is_some();
        let next = if over {
            replay
                .pick(&l.episodes, live)
                .zip(l.trained_on.as_ref())
                .map(|(i, base)| (l.episodes[i].start(base), l.episodes[i].length))
        } else {
            None
        };
        match next {
            Some(((s, kind, c), length)) => {
                let mut run = crate::ui::RunState::new(s, kind);
                run.replace_controller(c);
                let (lo, hi) = crate::clock::SPEED_RANGE;
                run.set_speed((length / REPLAY_EPISODE_S).clamp(lo, hi));
                run.set_playing(true);
                let mut old = self.swap_run(run);
                if replay.saved.is_none() {
                    old.set_playing(false);
                    replay.saved = Some(old);
                }
                self.view.learning.replay = Some(replay);
            }
            None if over && !live => {
                self.view.learning.replay = Some(replay);
                self.stop_replay();
            }
            None => self.view.learning.replay = Some(replay),
        }
    }

    /// Run the last trained policy as the main controller from t = 0, with a ghost beside it
    /// running the law training started from (the difference side by side), playing.
    pub fn run_trained_policy_with_ghost(&mut self) -> Result<(), String> {
        self.stop_replay();
        let l = &self.view.learning;
        let (Some(r), Some(start)) = (&l.result, &l.start_law) else {
            return Err("no trained policy: press Train first".into());
        };
        let kind = r.kind;
        let scenario = self.run.scenario();
        let (main, ghost) = (fresh(&r.controller, scenario), fresh(start, scenario));
        if let Err(e) = self.run.run_pair(kind, main, kind, ghost) {
            let e = format!("policy not run: {e}");
            self.view.notice = Some(e.clone());
            return Err(e);
        }
        self.run.set_playing(true);
        self.view.learning.ghost_start_law = Some(self.run.generation());
        self.view.notice = Some(format!(
            "{} runs the trained policy from t = 0; the ghost runs the start law (a reset returns to it)",
            kind.name()
        ));
        Ok(())
    }

    /// The ghost runs the law the last training started from ("Run policy").
    pub fn ghost_runs_start_law(&self) -> bool {
        self.view.learning.ghost_start_law == Some(self.run.generation())
            && self.run.ghost().is_some()
    }
}

/// `c` ready to run from t = 0 on `s`: an `irl-pi` policy in a new controller of `s` (as a
/// loaded policy runs), any other controller with its episode state reset (as training's
/// episodes start).
fn fresh(c: &Controller, s: &Scenario) -> Controller {
    match c {
        Controller::IrlPi(c) => {
            let mut n = crate::sim::controller::irl_pi::IrlPi::new(s);
            n.set_policy(c.policy.clone());
            Controller::IrlPi(Box::new(n))
        }
        other => {
            let mut c = other.clone();
            c.reset_episode();
            c
        }
    }
}
