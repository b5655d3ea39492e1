//! What the Learning panel keeps between frames.

use super::training::{Replay, TrainingJob};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::controller::Controller;
use crate::sim::training::{EpisodePlayed, TrainingResult};

/// What the Learning panel keeps between frames.
pub struct LearningState {
    /// The learner "Train" trains: `irl-pi` or `gain-search`.
    pub learner: ControllerKind,
    /// `irl-pi`'s iterations per press of "Train".
    pub iterations: usize,
    /// `gain-search`'s generations per press of "Train".
    pub generations: usize,
    /// Replay the training episodes in the scene while training runs.
    pub replay_while_training: bool,
    /// The training run under way.
    pub job: Option<TrainingJob>,
    /// The last training run's result.
    pub result: Option<TrainingResult>,
    /// The scenario the last (or current) training run trained on.
    pub trained_on: Option<Scenario>,
    /// The law it started from.
    pub start_law: Option<Controller>,
    /// Its episodes that a replay shows ([`super::training::replayed`]).
    pub episodes: Vec<EpisodePlayed>,
    /// The replay under way.
    pub replay: Option<Replay>,
    /// The run generation whose ghost runs the start law ("Run policy").
    pub ghost_start_law: Option<u64>,
    /// Where policies are loaded from and saved to (native).
    pub policy_path: String,
}

impl Default for LearningState {
    fn default() -> Self {
        LearningState {
            learner: ControllerKind::IrlPi,
            iterations: 5,
            generations: 30,
            replay_while_training: true,
            job: None,
            result: None,
            trained_on: None,
            start_law: None,
            episodes: Vec::new(),
            replay: None,
            ghost_start_law: None,
            policy_path: String::new(),
        }
    }
}
