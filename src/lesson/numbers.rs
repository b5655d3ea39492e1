//! What a lesson's learning hands its check: the numbers of a finished `[preset.train]` and
//! of the discounted step-1 LQR at the live γ1 (computed in [`super::learning`]; apart so that
//! the check reads them without depending on the lesson format).

use crate::scenario::{ControllerKind, Scenario};
use crate::sim::controller::irl_pi::Policy;

/// What `[preset.train]` produced: the trained policy, the one trained without the prior (when
/// asked), and the numbers the message's placeholders show.
#[derive(Clone, Debug)]
pub struct Trained {
    /// The trainer (`irl-pi` or `gain-search`) and its iterations per task.
    pub kind: ControllerKind,
    pub iterations: usize,
    /// The trained policy (the main run's).
    pub policy: Policy,
    /// The same training with `training.ewc_lambda = 0` (the ghost's), with
    /// `ghost_without_prior`.
    pub policy_without_prior: Option<Policy>,
    /// The trained law's evaluation cost on the last trained task over the tuned law's, − 1.
    pub relative_cost: f64,
    /// The start law's (the preset scenario's nominal) over the tuned law's, − 1.
    pub start_relative: f64,
    /// Task 1's forgetting (its final cost over its cost at the end of its own training, − 1)
    /// with the prior and without it.
    pub forgetting_with: Option<f64>,
    pub forgetting_without: Option<f64>,
}

/// The discounted step-1 LQR at one γ1 (the optimum of the objective `irl-pi` minimises,
/// eq. 5 without λ·ḃ) against the tuned law, on task 1 from the evaluation starts.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrNow {
    /// γ1 (1/s) it was computed at.
    pub gamma: f64,
    /// K = R1⁻¹BᵀP, row-major (rows: speed, turn rate; columns e1, e2, sin e3).
    pub k: [[f64; 3]; 2],
    /// The tuned law's K at the same v_r.
    pub tuned_k: [[f64; 3]; 2],
    /// P of the discounted CARE (the `irl-pi` policy that runs it).
    pub p: [[f64; 3]; 3],
    /// Its evaluation cost (undiscounted feedback cost, both steps) and the tuned law's.
    pub cost: f64,
    pub tuned_cost: f64,
}

impl LqrNow {
    /// The LQR's cost over the tuned law's, − 1.
    pub fn relative(&self) -> f64 {
        self.cost / self.tuned_cost - 1.0
    }

    /// `irl-pi` running this LQR's P1 (what policy iteration converges to).
    pub fn policy(&self, s: &Scenario) -> Policy {
        let mut policy = Policy {
            safety_in_improvement: s.training.safety_in_improvement,
            ..Policy::default()
        };
        policy.set_p1(&nalgebra::DMatrix::from_fn(3, 3, |i, j| self.p[i][j]));
        policy
    }
}
