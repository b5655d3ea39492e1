//! What a step of a [`Trainer`](super::Trainer) does and reports: its bound, the episodes it
//! played (enough to replay each bit for bit) and its progress.

use super::evaluation::episode_scenario;
use super::shared::IterationRecord;
use crate::config::{ControllerKind, Scenario};
use crate::controller::Controller;

/// Simulation steps a [`Trainer::step`](super::Trainer::step) takes at most (`irl-pi`,
/// `proposed`: the references, an episode or an evaluation run go on over several steps):
/// about 2 ms natively, 8 ms in a browser.
pub const SLICE_STEPS: usize = 500;

/// One episode a training step played, enough to play it again bit for bit: task `task`'s
/// episode from `offset` for `length` s with `seed` ([`episode_scenario`]), run by `controller`
/// as it was at the episode's start.
#[derive(Clone, Debug)]
pub struct EpisodePlayed {
    /// The iteration (`gain-search`: generation) it belongs to, from 1 (0: the start law).
    pub iteration: usize,
    /// Its place among the iteration's episodes, from 0, and their number.
    pub index: usize,
    pub of: usize,
    /// The policy it ran: the one after this many improvements (`gain-search`: the incumbent
    /// after this many generations).
    pub policy: usize,
    pub task: usize,
    /// [Δx, Δy, Δψ] from the reference pose at t = 0.
    pub offset: [f64; 3],
    pub length: f64,
    pub seed: u64,
    pub kind: ControllerKind,
    /// The controller at the episode's start (frozen for a `gain-search` evaluation).
    pub controller: Controller,
}

impl EpisodePlayed {
    /// The episode's scenario (from the trained scenario `base`), controller kind and
    /// controller ready to run, as training ran it ([`run_episode`](super::run_episode)).
    pub fn start(&self, base: &Scenario) -> (Scenario, ControllerKind, Controller) {
        let s = episode_scenario(base, self.task, self.offset, self.length, self.seed);
        let mut c = self.controller.clone();
        c.reset_episode();
        (s, self.kind, c)
    }
}

/// What one [`Trainer::step`](super::Trainer::step) did.
#[derive(Clone, Debug, Default)]
pub struct Step {
    /// (episodes and evaluations done, total) (`gain-search`: generations), when this step
    /// moved it: what `train`'s progress callback is given.
    pub progress: Option<(usize, usize)>,
    /// The episodes it played (`gain-search`: a new incumbent scored on the task's training
    /// starts), for replaying.
    pub episodes: Vec<EpisodePlayed>,
    /// The learning-curve row it completed.
    pub record: Option<IterationRecord>,
}
