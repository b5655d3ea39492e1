//! The lesson being taught, its check's state, its training and the LQR at the live γ1.

use super::training::TrainingJob;
use crate::lesson::learning::{LqrNow, Trained};
use crate::lesson::{Fired, Lesson};
use crate::scenario::Scenario;
use crate::sim::training::TrainingResult;

/// A lesson's training under way beside the frame: the job, the scenario it trains on, and
/// the run with the prior once done (while the one without it trains).
pub struct LessonJob {
    pub job: TrainingJob,
    pub scenario: Scenario,
    pub with_prior: Option<TrainingResult>,
    /// Where the trainings run.
    pub(crate) runner: super::training::Runner,
}

/// The lesson being taught, if any, and its check's state.
#[derive(Default)]
pub struct LessonState {
    /// The lesson and its built-in number (1-based; None for a lesson file).
    pub current: Option<(Lesson, Option<usize>)>,
    /// The check's feedback once it fired (cleared when the run restarts).
    pub fired: Option<Fired>,
    /// The run generation the feedback belongs to.
    pub(crate) generation: u64,
    /// The lesson's training once done, and the run generation its policies run in (a reset
    /// returns to the untrained law).
    pub trained: Option<(Trained, u64)>,
    /// The lesson's training under way (Train), if any.
    pub job: Option<LessonJob>,
    /// The LQR and what it was computed for: the live values, the seed and the run generation
    /// (the Learning panel's, a message's).
    pub lqr: Option<(Vec<f64>, LqrNow)>,
    /// A lesson file to open (native).
    #[cfg(not(target_arch = "wasm32"))]
    pub file: String,
}
