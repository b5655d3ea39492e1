//! The `[training]` section of a scenario and its validation.

use crate::config::ScenarioError;
use serde::{Deserialize, Serialize};

/// The `[training]` section of a scenario; defaults as the study of the method ran it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Training {
    /// Length of one training episode (s).
    pub episode_length: f64,
    /// Episodes per iteration.
    pub episodes: usize,
    /// Start offset from the reference position at t = 0, uniform in [min, max] (m), at a
    /// uniform angle.
    pub start_offset: [f64; 2],
    /// Start heading offset, uniform in [−this, this] (rad).
    pub start_heading: f64,
    /// Fixed evaluation starts [Δx, Δy, Δψ] from the reference pose at t = 0 (m, m, rad).
    pub eval_starts: Vec<[f64; 3]>,
    /// Length of one evaluation run (s).
    pub eval_length: f64,
    /// One IRL window every this many seconds (windows of `method.window` overlap).
    pub stride: f64,
    /// Ridge of the least-squares solve, relative to the mean diagonal of the normal matrix.
    pub ridge: f64,
    /// The tasks trained, in order, `iterations` each (lifelong learning between them).
    pub tasks: Vec<usize>,
    /// λ of the lifelong prior (N_B + λN_A)w = Φ_Bᵀy_B + λN_A w_A; 0: plain least squares.
    pub ewc_lambda: f64,
    /// Fit a step-2 critic over [ζ1, ζ2] too (off: step 2 stays the nominal law).
    pub learn_step2: bool,
    /// `irl-pi`: the improved policy's learned part also cancels the linear part of the
    /// explicit step-1 safety term, so the loop's linear feedback is the greedy −R1⁻¹BᵀP1ζ1
    /// (METHOD.md 1.11); off: the safety term is added outside the improvement.
    pub safety_in_improvement: bool,
    /// `gain-search`: training starts drawn once per task from the evaluation starts' range
    /// (METHOD.md 1.13); every candidate is scored on all of them.
    pub search_starts: usize,
    /// `irl-pi`: IRL windows are collected from this time of an episode on (s; 0: from the
    /// first full window). Each episode starts a fresh identifier, and the arm's f̂ starts at 0
    /// against gravity: its first fraction of a second is a velocity-loop transient, not the
    /// step-1 dynamics the quadratic critic fits (TRAINING.md, "The arm").
    #[serde(skip_serializing_if = "is_zero")]
    pub warmup: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for Training {
    fn default() -> Self {
        Training {
            episode_length: 4.0,
            episodes: 8,
            start_offset: [0.05, 0.1125],
            start_heading: 0.0875,
            eval_starts: vec![[0.4, -0.25, 0.3], [-0.3, 0.35, -0.35]],
            eval_length: 4.0,
            stride: 0.005,
            ridge: 1e-9,
            tasks: vec![0],
            ewc_lambda: 0.0,
            learn_step2: false,
            safety_in_improvement: false,
            search_starts: 8,
            warmup: 0.0,
        }
    }
}

impl Training {
    /// The section is absent from a file that leaves every default.
    pub fn is_default(&self) -> bool {
        *self == Training::default()
    }

    /// One-line errors naming the field (`training.…`) and the value.
    pub fn validate(&self, tasks: usize, dt: f64) -> Result<(), ScenarioError> {
        let bad = |f: &str, v: String, allowed: &str| {
            Err(ScenarioError(format!(
                "field `training.{f}` = {v}: {allowed}"
            )))
        };
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(self.episode_length) || self.episode_length < 2.0 * dt {
            return bad(
                "episode_length",
                self.episode_length.to_string(),
                "must be a time > 2 dt (s)",
            );
        }
        if self.episodes == 0 {
            return bad("episodes", "0".into(), "must be at least 1");
        }
        if self.search_starts == 0 {
            return bad("search_starts", "0".into(), "must be at least 1");
        }
        if !(self.warmup.is_finite() && 0.0 <= self.warmup && self.warmup < self.episode_length) {
            return bad(
                "warmup",
                self.warmup.to_string(),
                "must be 0 ≤ warmup < training.episode_length (s)",
            );
        }
        let [lo, hi] = self.start_offset;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
            return bad(
                "start_offset",
                format!("[{lo}, {hi}]"),
                "must be [min, max] with 0 ≤ min ≤ max (m)",
            );
        }
        if !(self.start_heading.is_finite()
            && (0.0..=std::f64::consts::PI).contains(&self.start_heading))
        {
            return bad(
                "start_heading",
                self.start_heading.to_string(),
                "must be 0 to π (rad)",
            );
        }
        if self.eval_starts.is_empty() {
            return bad("eval_starts", "[]".into(), "must hold at least one start");
        }
        if let Some(s) = self
            .eval_starts
            .iter()
            .find(|s| !s.iter().all(|x| x.is_finite()))
        {
            return bad("eval_starts", format!("{s:?}"), "must be finite numbers");
        }
        if !pos(self.eval_length) || self.eval_length < 2.0 * dt {
            return bad(
                "eval_length",
                self.eval_length.to_string(),
                "must be a time > 2 dt (s)",
            );
        }
        if !pos(self.stride) || self.stride < dt {
            return bad("stride", self.stride.to_string(), "must be ≥ dt (s)");
        }
        if let Err(n) = crate::config::whole_steps(self.stride, dt) {
            return bad(
                "stride",
                self.stride.to_string(),
                &format!("must be a whole number of steps of dt = {dt} (it is {n} steps)"),
            );
        }
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return bad("ridge", self.ridge.to_string(), "must be ≥ 0");
        }
        if self.tasks.is_empty() {
            return bad("tasks", "[]".into(), "must name at least one task");
        }
        if let Some(t) = self.tasks.iter().find(|&&t| t >= tasks) {
            return bad(
                "tasks",
                t.to_string(),
                &format!("must name tasks 0..{}", tasks.saturating_sub(1)),
            );
        }
        if let Some(w) = self.tasks.windows(2).find(|w| w[0] == w[1]) {
            return bad(
                "tasks",
                format!("{:?}", self.tasks),
                &format!(
                    "task {} twice in a row would train once; raise --iterations instead",
                    w[0]
                ),
            );
        }
        if !(self.ewc_lambda.is_finite() && self.ewc_lambda >= 0.0) {
            return bad("ewc_lambda", self.ewc_lambda.to_string(), "must be ≥ 0");
        }
        Ok(())
    }
}
