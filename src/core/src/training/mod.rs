//! Episodic training (README, "Training"): a policy learns over iterations of short episodes
//! from small random starts, and after each iteration it is evaluated frozen from fixed starts
//! against the nominal law and the step-1 LQR of the linearised error dynamics. Plant, clock,
//! tubes, identifier and windows reset each episode; the policy (or the learned weights) carry
//! over. Every episode start is drawn from the run's one seeded RNG. [`Trainer`] runs it in
//! steps (a window trains beside its frames); [`train`] is a loop over it.

mod evaluation;
pub mod gain_search;
mod irl_pi;
pub mod landscape;
mod shared;
mod step;
mod summary;
mod trainer;

pub use crate::config::training::Training;
pub use evaluation::*;
pub use shared::*;
pub use step::{EpisodePlayed, SLICE_STEPS, Step};
pub use summary::TrainingSummary;
pub use trainer::{Trainer, train_against};

use crate::config::{ControllerKind, Scenario, ScenarioError};

/// Train `kind` (`irl-pi`, `gain-search`, or `proposed` and its ablations, whose networks
/// learn online through the episodes) for `iterations` per task of `training.tasks`.
pub fn train(
    s: &Scenario,
    kind: ControllerKind,
    iterations: usize,
    progress: Progress,
) -> Result<TrainingResult, ScenarioError> {
    train_against(s, kind, iterations, None, progress)
}
