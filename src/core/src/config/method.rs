//! The method's sections: the structural choices where the paper is silent, the step costs,
//! the networks, the SVD noise, lifelong learning, the identifier, the nominal law and the
//! comparison method; each with its `validate` beside it.

use super::validate::{Validator, err};
use serde::{Deserialize, Serialize};

/// Step-1 error model (METHOD.md 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorModel {
    /// ζ1 = −e, e = Rot(ψ)ᵀ(q_r − q) (eq. 33), 3-dim.
    RobotFrame,
    /// ζ1 = position of the point `look_ahead_distance` ahead of the axle minus the reference.
    LookAhead,
    /// The arm's joint errors ζ1 = q − q_r, ζ1' = q' − q_r' (g1 = I), 2-dim.
    Joint,
}

impl ErrorModel {
    /// Its name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            ErrorModel::RobotFrame => "robot_frame",
            ErrorModel::LookAhead => "look_ahead",
            ErrorModel::Joint => "joint",
        }
    }

    /// The dimension of ζ1.
    pub fn dim(self) -> usize {
        match self {
            ErrorModel::RobotFrame => 3,
            ErrorModel::LookAhead | ErrorModel::Joint => 2,
        }
    }
}

/// What the control term of the cost penalises (METHOD.md 1.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlPenalty {
    /// (u − u_ff)ᵀR(u − u_ff): the feedback part only.
    Feedback,
    /// uᵀRu on the whole command, as the paper prints it.
    Whole,
}

/// How the tracking error enters the critic and actor (METHOD.md 1.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputMap {
    /// σ(ζ̄), as in the paper.
    Squashed,
    /// ζ/κ, no squashing.
    Scaled,
    /// [ζ/κ, ζ⊙ζ/κ²].
    Quadratic,
}

/// Scaling of the integral Bellman error (METHOD.md 1.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BellmanScaling {
    /// ε̂_B/T with regressor Δσ̂/T.
    PerUnitTime,
    /// ε̂_B and Δσ̂ as printed.
    Literal,
}

/// What the actor learns (METHOD.md 2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActorTarget {
    /// The penalised part of nominal + learned equals the critic's −½R⁻¹ĝᵀ∇V̂.
    Consistent,
    /// The learned part alone equals −½R⁻¹ĝᵀ∇V̂, on top of the whole nominal law.
    Residual,
}

/// How the stiff step-2 safety term is evaluated (METHOD.md 1.10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Step2Safety {
    /// τ_s = −(I + dt K_s ĝᵀĝ)⁻¹ K_s ĝᵀ ζ2, at the end of the step.
    SemiImplicit,
    /// τ_s = −K_s ĝᵀ ζ2 (unstable at dt = 1 ms once κ2 is small).
    Explicit,
}

/// Which SVD path modifies the activation Jacobians (METHOD.md 1.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SvdPath {
    /// Element-wise activation: the Jacobian is diagonal, its SVD is a sort.
    Diagonal,
    /// nalgebra's general SVD of the dense Jacobian.
    General,
}

/// Which error the step-1 barrier b(·, κ1) is taken of (eq. 3, 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BarrierKind {
    /// b(ζ1, κ1), as in the paper: the lateral error has relative degree two in ω.
    Paper,
    /// b(ξ, κ1) with ξ = [ζ1,1, ζ1,2 + c sin ζ1,3, ζ1,3] (c = `method.heading_fold`): the
    /// lateral entry is the lateral error of a point c ahead of the axle, as a high-order
    /// barrier folds ḣ into h, so ∂ξ̇2/∂ω = c cos ζ1,3 − ζ1,1 ≠ 0 at ζ1,1 = 0 (relative degree
    /// one). For `look_ahead` ζ1 already has relative degree one and ξ = ζ1.
    HeadingFolded,
}

/// What the critics and actors see (METHOD.md 1.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CriticInputs {
    /// ζ̄ = [ζ, context, κ]: step 1 with the reference pose, step 2 with α̂ (the paper's ζ̄).
    Paper,
    /// ζ̄ = [ζ, κ]: the errors and the tube only.
    Errors,
}

impl CriticInputs {
    /// Context inputs of step 1 and step 2.
    pub fn context_len(self) -> (usize, usize) {
        match self {
            CriticInputs::Paper => (4, 2),
            CriticInputs::Errors => (0, 0),
        }
    }
}

/// Bounds on what learning can do (robust adaptive control; README "Safe under learning").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningBounds {
    /// false: the learned command and the weights are unbounded (the paper).
    pub enabled: bool,
    /// ‖learned‖ ≤ ratio · ‖nominal feedback‖ per step; below 1 the sum keeps a positive
    /// share of the nominal feedback: (u_fb + u_l)ᵀu_fb ≥ (1 − ratio)‖u_fb‖².
    pub learned_ratio: f64,
    /// Each actor's weights [V̂a, Ŵa] are projected onto the ball of this Frobenius radius.
    pub actor_radius: f64,
    /// Each critic's weights [V̂c, Ŵc] are projected onto the ball of this Frobenius radius.
    pub critic_radius: f64,
}

/// The method's structural choices (METHOD.md 1.3-1.6, 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Method {
    pub error_model: ErrorModel,
    /// d (m) for `look_ahead`.
    pub look_ahead_distance: f64,
    pub control_penalty: ControlPenalty,
    pub input_map: InputMap,
    /// λ·ḃ in the critic's reward (the paper) or not (METHOD.md 1.3).
    pub barrier_in_cost: bool,
    pub bellman_scaling: BellmanScaling,
    pub step2_safety: Step2Safety,
    pub actor_target: ActorTarget,
    /// IRL window T (s); must be an integer number of steps.
    pub window: f64,
    /// Reference positions enter the nets divided by this (m).
    pub position_scale: f64,
    /// The step-1 barrier: `paper` (on ζ1) or `heading_folded` (relative degree one).
    pub barrier: BarrierKind,
    /// c (m) of `heading_folded`: ξ2 = ζ1,2 + c sin ζ1,3.
    pub heading_fold: f64,
    /// What the critics and actors see: `paper` (errors, context, κ) or `errors` (errors, κ).
    pub critic_inputs: CriticInputs,
}

/// Cost weights of one backstepping step (eq. 5, 16).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepCost {
    /// Q (scalar times identity).
    pub q: f64,
    /// R (scalar times identity).
    pub r: f64,
    /// λ: optimality-safety trade-off.
    pub lambda: f64,
    /// γ: discount (1/s).
    pub gamma: f64,
}

/// A two-layer network and its tuning law (Lemma 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetSpec {
    pub neurons: usize,
    /// β for the output layer Ŵ.
    pub beta_w: f64,
    /// β for the hidden layer V̂.
    pub beta_v: f64,
    /// σ-modification leakage on Ŵ.
    pub leak_w: f64,
    /// σ-modification leakage on V̂.
    pub leak_v: f64,
    /// Initial weights uniform in [−init_range, init_range] (the actor's Ŵ starts at zero).
    pub init_range: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Svd {
    /// δ0: singular values are scaled by (1 + δ), δ uniform in [−δ0, δ0].
    pub delta0: f64,
    pub path: SvdPath,
}

/// Online EWC from the Bellman error (eq. 30-31).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lifelong {
    pub lambda_w: f64,
    pub lambda_v: f64,
    /// α_w, α_v: the learning rates in O = α λ Ω̄.
    pub rate_w: f64,
    pub rate_v: f64,
}

/// Single-layer NN identifier of the velocity dynamics (eq. 26-28, METHOD.md 1.7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Identifier {
    pub neurons: usize,
    /// K: observer gain (1/s).
    pub gain: f64,
    /// Γ_f, Γ_g: learning rates of the drift and input parts.
    pub rate_f: f64,
    pub rate_g: f64,
    /// α_v: σ-modification leakage.
    pub leak: f64,
    /// ĝ(0): a rough prior of the robot's M⁻¹B (rows [v, ω], columns [τ_r, τ_l]) or the arm's
    /// M⁻¹ (rows [q1'', q2''], columns [τ1, τ2]).
    pub g_prior: [[f64; 2]; 2],
    /// The identifier's input (the robot's ν, the arm's [q, q']) enters the features divided
    /// by this.
    pub velocity_scale: f64,
}

/// The admissible nominal policy (METHOD.md 1.9, 2.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nominal {
    /// Kinematic law v_c = v_r cos e3 + k1 e1, ω_c = ω_r + k2 v_r e2 + k3 v_r sin e3.
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    /// Law α = g1⁻¹(ṗ_r − k_p ζ1) of the look-ahead and the arm's joint model (g1 = I there).
    pub k_look_ahead: f64,
    /// Step 2: τ = ĝ⁻¹(α̂' − f̂ − k_v ζ2).
    pub k_velocity: f64,
}

/// The comparison method "Lit" (METHOD.md 2.2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lit {
    pub beta: f64,
    pub gamma_c: f64,
    pub gamma_a: f64,
    pub init_range: f64,
    pub step1: RbfGrid,
    pub step2: RbfGrid,
}

/// Gaussian RBFs on a regular grid over [−span, span] in every error dimension.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RbfGrid {
    pub points_per_axis: usize,
    pub span: f64,
    pub width: f64,
}

/// Initial weights are drawn from [−init_range, init_range]: at most this (far past any
/// weight a run keeps; the width of the range must stay finite).
pub const MAX_INIT_RANGE: f64 = 1e6;

impl Method {
    /// Positive lengths and window; the window a whole number of steps of `dt`.
    pub(crate) fn validate(&self, v: &mut Validator, dt: f64) {
        v.pos("method.look_ahead_distance", self.look_ahead_distance);
        v.pos("method.window", self.window);
        v.pos("method.position_scale", self.position_scale);
        v.pos("method.heading_fold", self.heading_fold);
        if v.first.is_none() {
            let n = self.window / dt;
            if n.round() < 1.0 || (n - n.round()).abs() > 1e-6 {
                v.fail(err(
                    "dt",
                    dt,
                    &format!("must divide the IRL window method.window = {}", self.window),
                ));
            }
        }
    }
}

impl LearningBounds {
    /// A non-negative ratio and positive radii.
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.nonneg("bounds.learned_ratio", self.learned_ratio);
        v.pos("bounds.actor_radius", self.actor_radius);
        v.pos("bounds.critic_radius", self.critic_radius);
    }
}

impl StepCost {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        v.pos(&format!("{f}.q"), self.q);
        v.pos(&format!("{f}.r"), self.r);
        v.nonneg(&format!("{f}.lambda"), self.lambda);
        // γ = 0 (undiscounted, as Vrabie et al.) is for irl-pi, gain-search and the laws that
        // learn nothing; `check_controller` refuses it for the paper's online critic.
        v.nonneg(&format!("{f}.gamma"), self.gamma);
    }
}

impl NetSpec {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        v.count(&format!("{f}.neurons"), self.neurons);
        v.pos(&format!("{f}.beta_w"), self.beta_w);
        v.pos(&format!("{f}.beta_v"), self.beta_v);
        v.nonneg(&format!("{f}.leak_w"), self.leak_w);
        v.nonneg(&format!("{f}.leak_v"), self.leak_v);
        v.pos_at_most(&format!("{f}.init_range"), self.init_range, MAX_INIT_RANGE);
    }
}

impl Svd {
    /// δ0 in [0, 1): a singular value scaled by (1 + δ) stays positive.
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.nonneg("svd.delta0", self.delta0);
        if self.delta0 >= 1.0 {
            v.fail(err("svd.delta0", self.delta0, "must be below 1"));
        }
    }
}

impl Lifelong {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.nonneg("lifelong.lambda_w", self.lambda_w);
        v.nonneg("lifelong.lambda_v", self.lambda_v);
        v.nonneg("lifelong.rate_w", self.rate_w);
        v.nonneg("lifelong.rate_v", self.rate_v);
    }
}

impl Identifier {
    /// Positive gains and rates; ĝ(0) finite and invertible (the step-2 law inverts it).
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.count("identifier.neurons", self.neurons);
        v.pos("identifier.gain", self.gain);
        v.pos("identifier.rate_f", self.rate_f);
        v.pos("identifier.rate_g", self.rate_g);
        v.nonneg("identifier.leak", self.leak);
        v.pos("identifier.velocity_scale", self.velocity_scale);
        for (i, row) in self.g_prior.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                v.finite(&format!("identifier.g_prior[{i}][{j}]"), *x);
            }
        }
        let gp = self.g_prior;
        let det = gp[0][0] * gp[1][1] - gp[0][1] * gp[1][0];
        if v.first.is_none() && det.abs() < 1e-12 {
            v.fail(err(
                "identifier.g_prior",
                format!("{gp:?}"),
                "must be invertible",
            ));
        }
    }
}

impl Nominal {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.pos("nominal.k1", self.k1);
        v.pos("nominal.k2", self.k2);
        v.pos("nominal.k3", self.k3);
        v.pos("nominal.k_look_ahead", self.k_look_ahead);
        v.pos("nominal.k_velocity", self.k_velocity);
    }
}

impl Lit {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.pos("lit.beta", self.beta);
        v.pos("lit.gamma_c", self.gamma_c);
        v.pos("lit.gamma_a", self.gamma_a);
        v.pos_at_most("lit.init_range", self.init_range, MAX_INIT_RANGE);
        self.step1.validate(v, "lit.step1");
        self.step2.validate(v, "lit.step2");
    }
}

impl RbfGrid {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        v.count(&format!("{f}.points_per_axis"), self.points_per_axis);
        v.pos(&format!("{f}.span"), self.span);
        v.pos(&format!("{f}.width"), self.width);
    }
}
