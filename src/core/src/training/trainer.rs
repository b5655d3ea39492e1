//! Training resumable in steps ([`Trainer`]): the same run as [`train`](super::train), cut into
//! bounded units (the task references; then `irl-pi`'s at most [`SLICE_STEPS`] simulation steps
//! of an episode or an evaluation, or a policy improvement; `gain-search`'s start, a task's
//! initial simplex, one Nelder–Mead generation), so a window can train beside its frame and
//! replay the episodes as they are played. `train` is a loop over it: both give the same result.

use super::gain_search::Search;
use super::irl_pi::PolicyIteration;
use super::shared::{IterationRecord, Progress, TrainingResult};
use super::step::Step;
use crate::config::{ControllerKind, Scenario, ScenarioError};
use crate::controller::Controller;
use crate::controller::irl_pi::IrlPi;
use crate::controller::irl_pi::linear::LinearGains;

/// A training run in progress: `irl-pi`'s policy iteration (and `proposed`'s online learning
/// through the same episodes) or `gain-search`'s Nelder–Mead.
pub struct Trainer {
    run: Run,
}

enum Run {
    PolicyIteration(Box<PolicyIteration>),
    Search(Box<Search>),
}

impl Trainer {
    /// A run training `kind` for `iterations` per task of `training.tasks` on `s`, measured
    /// against `optimum` (`train --optimum`); every check `train` makes is made here, before
    /// anything runs.
    pub fn new(
        s: &Scenario,
        kind: ControllerKind,
        iterations: usize,
        optimum: Option<LinearGains>,
    ) -> Result<Trainer, ScenarioError> {
        if kind == ControllerKind::Lit {
            return Err(ScenarioError(
                "--controller lit: `train` trains irl-pi, gain-search, proposed or its ablations"
                    .into(),
            ));
        }
        crate::config::check_controller(s, kind)?;
        if matches!(kind, ControllerKind::IrlPi | ControllerKind::GainSearch) && !IrlPi::supports(s)
        {
            return Err(ScenarioError(format!(
                "field `method.error_model` = {}: {kind} trains on robot_frame (the robot) or joint (the arm)",
                s.method.error_model.name()
            )));
        }
        let run = if kind == ControllerKind::GainSearch {
            Run::Search(Box::new(Search::new(s, iterations, optimum)?))
        } else {
            Run::PolicyIteration(Box::new(PolicyIteration::new(
                s, kind, iterations, optimum,
            )?))
        };
        Ok(Trainer { run })
    }

    /// Do the next bounded unit of work; nothing once [`Trainer::done`].
    pub fn step(&mut self) -> Result<Step, ScenarioError> {
        match &mut self.run {
            Run::PolicyIteration(r) => r.step(),
            Run::Search(r) => r.step(),
        }
    }

    /// Every unit is done: [`Trainer::finish`] returns at once.
    pub fn done(&self) -> bool {
        match &self.run {
            Run::PolicyIteration(r) => r.done(),
            Run::Search(r) => r.done(),
        }
    }

    /// The part done, 0 to 1 (what `train`'s progress bar shows).
    pub fn fraction(&self) -> f64 {
        let (done, total) = match &self.run {
            Run::PolicyIteration(r) => r.progress(),
            Run::Search(r) => r.progress(),
        };
        if self.done() {
            1.0
        } else {
            done as f64 / total.max(1) as f64
        }
    }

    /// Iterations (generations) completed, and the whole run's.
    pub fn iteration(&self) -> (usize, usize) {
        match &self.run {
            Run::PolicyIteration(r) => r.iteration(),
            Run::Search(r) => r.iteration(),
        }
    }

    /// The controller trained.
    pub fn kind(&self) -> ControllerKind {
        match &self.run {
            Run::PolicyIteration(r) => r.kind(),
            Run::Search(_) => ControllerKind::GainSearch,
        }
    }

    /// The law training started from (policy 0: the nominal law as `irl-pi` runs it, or
    /// `gain-search`'s start gains, `proposed`'s untrained networks), as it ran before training,
    /// once the start's evaluation is done.
    pub fn start_controller(&self) -> Option<&Controller> {
        match &self.run {
            Run::PolicyIteration(r) => r.start_controller(),
            Run::Search(r) => r.start_controller(),
        }
    }

    /// The learning curve so far.
    pub fn records(&self) -> &[IterationRecord] {
        match &self.run {
            Run::PolicyIteration(r) => r.records(),
            Run::Search(r) => r.records(),
        }
    }

    /// Run what is left and return what [`train`](super::train) returns.
    pub fn finish(mut self) -> Result<TrainingResult, ScenarioError> {
        while !self.done() {
            self.step()?;
        }
        match self.run {
            Run::PolicyIteration(r) => Ok(r.finish()),
            Run::Search(r) => Ok(r.finish()),
        }
    }
}

/// [`train`](super::train), with each policy measured against `optimum`, the best law
/// `gain-search` found (`train --optimum`): `relative_to_optimum` and `k_distance_to_optimum`
/// of every record. A loop over [`Trainer::step`].
pub fn train_against(
    s: &Scenario,
    kind: ControllerKind,
    iterations: usize,
    optimum: Option<&LinearGains>,
    progress: Progress,
) -> Result<TrainingResult, ScenarioError> {
    let mut t = Trainer::new(s, kind, iterations, optimum.copied())?;
    while !t.done() {
        if let Some((done, total)) = t.step()?.progress {
            progress(done, total);
        }
    }
    t.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::training::{EpisodePlayed, run_episode, train};

    /// `paper` with short episodes and runs (each over two slices), two tasks trained in turn
    /// (lifelong anchors).
    fn quick() -> Scenario {
        let mut s = Scenario::paper();
        s.training.episodes = 2;
        s.training.episode_length = 0.75;
        s.training.eval_length = 0.75;
        s.training.search_starts = 2;
        s.training.tasks = vec![0, 1];
        s
    }

    /// Step a trainer to its end by hand: its result, the progress it reported and the
    /// episodes it played.
    fn stepped(
        s: &Scenario,
        kind: ControllerKind,
        iterations: usize,
    ) -> (
        TrainingResult,
        Vec<(usize, usize)>,
        Vec<EpisodePlayed>,
        usize,
    ) {
        let mut t = Trainer::new(s, kind, iterations, None).expect("starts");
        let (mut progress, mut episodes) = (Vec::new(), Vec::new());
        let (mut last, mut steps) = (0.0, 0);
        while !t.done() {
            steps += 1;
            let step = t.step().expect("steps");
            progress.extend(step.progress);
            episodes.extend(step.episodes);
            assert!(t.fraction() >= last, "the fraction done never falls");
            last = t.fraction();
        }
        assert_eq!(t.fraction(), 1.0);
        (t.finish().expect("finishes"), progress, episodes, steps)
    }

    /// Bit for bit: `{:?}` prints every f64 so that it reads back to the same bits.
    fn same(a: &TrainingResult, b: &TrainingResult) {
        assert_eq!(a.kind, b.kind);
        assert_eq!(format!("{:?}", a.records), format!("{:?}", b.records));
        assert_eq!(format!("{:?}", a.references), format!("{:?}", b.references));
        assert_eq!(format!("{:?}", a.controller), format!("{:?}", b.controller));
    }

    #[test]
    fn stepped_irl_pi_is_train_bit_for_bit_and_its_episodes_replay() {
        let s = quick();
        let mut calls = Vec::new();
        let whole =
            train(&s, ControllerKind::IrlPi, 2, &mut |d, n| calls.push((d, n))).expect("trains");
        let (r, progress, episodes, steps) = stepped(&s, ControllerKind::IrlPi, 2);
        same(&whole, &r);
        assert_eq!(calls, progress);
        // Each 750-step run over two slices: 8 episodes, 5 evaluations of 2 runs, the
        // references and 4 improvements.
        assert!(steps >= 2 * (8 + 5 * 2) + 1 + 4, "{steps} steps");
        // 2 tasks × 2 iterations × 2 episodes, each with the policy of its iteration.
        assert_eq!(episodes.len(), 8);
        assert_eq!(
            episodes
                .iter()
                .map(|e| (e.iteration, e.index, e.policy, e.task))
                .collect::<Vec<_>>(),
            [
                (1, 0, 0, 0),
                (1, 1, 0, 0),
                (2, 0, 1, 0),
                (2, 1, 1, 0),
                (3, 0, 2, 1),
                (3, 1, 2, 1),
                (4, 0, 3, 1),
                (4, 1, 3, 1)
            ]
        );
        // Replaying an episode's start ends with the controller the next episode started with.
        for pair in episodes
            .windows(2)
            .filter(|p| p[0].iteration == p[1].iteration)
        {
            let (es, kind, c) = pair[0].start(&s);
            let sim = run_episode(&es, kind, c);
            assert_eq!(
                format!("{:?}", sim.controller),
                format!("{:?}", pair[1].controller)
            );
        }
    }

    #[test]
    fn stepped_gain_search_is_train_bit_for_bit() {
        let s = quick();
        let mut calls = Vec::new();
        let whole = train(&s, ControllerKind::GainSearch, 4, &mut |d, n| {
            calls.push((d, n))
        })
        .expect("searches");
        let (r, progress, episodes, _) = stepped(&s, ControllerKind::GainSearch, 4);
        same(&whole, &r);
        assert_eq!(calls, progress);
        assert_eq!(progress.last(), Some(&(8, 8)));
        // The start law on the first task's training starts, then each new incumbent on them.
        assert_eq!(episodes[0].policy, 0);
        let improved = r
            .records
            .iter()
            .filter(|x| x.accepted == Some(true))
            .count();
        assert_eq!(episodes.len(), 2 * (1 + improved));
        assert!(improved > 0);
    }

    #[test]
    fn stepped_proposed_is_train_bit_for_bit() {
        let mut s = quick();
        s.training.tasks = vec![0];
        let whole = train(&s, ControllerKind::Proposed, 1, &mut |_, _| {}).expect("trains");
        same(&whole, &stepped(&s, ControllerKind::Proposed, 1).0);
    }
}
