//! `irl-pi`: IRL policy iteration per backstepping step (Vrabie, Pastravanu, Abu-Khalaf &
//! Lewis, Automatica 2009), beside the paper's gradient-tuned networks. Step 1's critic is
//! quadratic, V1 = ζ1ᵀP1ζ1; the policy is α = α_ff − R1⁻¹g1(ζ1)ᵀP1ζ1 − (λ1/2)R1⁻¹g1ᵀ∇b1
//! (g1 the known geometry of eq. 33; policy 0 = the nominal law). While collecting, every
//! `stride` steps the last window T of (ζ, h) (h without λ·ḃ) adds one row to the normal
//! equations the training loop solves. Step 2 is the nominal law with its barrier term; an
//! optional step-2 learner fits V2 = ζ̄ᵀP2ζ̄ over ζ̄ = [ζ1, ζ2] and applies
//! τ_fb = −R2⁻¹ĝᵀ(P2ζ̄)_ζ2. With `training.safety_in_improvement` the improved policy's
//! learned part also cancels the linear part of the explicit safety term (METHOD.md 1.11), so
//! the loop's linear feedback is the greedy −R1⁻¹BᵀP1ζ1. A policy of `gain-search` runs the
//! nominal law with a full step-1 gain matrix and its own k_velocity instead ([`linear`]).

pub mod linear;
pub mod lqr;
pub mod quadratic;

use super::{AlphaRate, Command, StepInput};
use crate::config::Scenario;
use crate::controller::irl_pi::linear::LinearGains;
use crate::controller::irl_pi::quadratic::{NormalEquations, TaskAnchor};
use crate::math::portable;
use crate::reference::RefPose;
use crate::safety::frame::SafeBackstepping;
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The scenario a policy was trained on, as `policy.json` records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyScenario {
    /// The scenario's `name`.
    pub name: String,
    /// SHA-256 (hex) of the scenario's canonical TOML with the fields of a run rather than of
    /// the problem (name, seed, duration, record_every, initial state, on_violation,
    /// controller, schedule, training, edits) set to the `paper` scenario's: the same plant,
    /// tasks, tubes, costs and method give the same digest, whatever run they are used in.
    pub digest: String,
}

impl PolicyScenario {
    /// The record of `scenario`.
    pub fn of(scenario: &Scenario) -> PolicyScenario {
        use sha2::{Digest, Sha256};
        let run = Scenario::paper();
        let s = Scenario {
            name: run.name,
            seed: run.seed,
            duration: run.duration,
            record_every: run.record_every,
            initial_pose: run.initial_pose,
            initial_velocity: run.initial_velocity,
            on_violation: run.on_violation,
            controller: run.controller,
            schedule: run.schedule,
            training: run.training,
            edits: run.edits,
            ..scenario.clone()
        };
        let digest = Sha256::digest(s.to_toml().as_bytes());
        PolicyScenario {
            name: scenario.name.clone(),
            digest: digest.iter().map(|b| format!("{b:02x}")).collect(),
        }
    }
}

/// Symmetric within a relative 1e-9 and positive definite (a Cholesky factorisation exists).
fn check_spd(name: &str, p: &DMatrix<f64>) -> Result<(), String> {
    let scale = p.amax().max(f64::MIN_POSITIVE);
    let asym = (p - p.transpose()).amax();
    if asym > 1e-9 * scale {
        return Err(format!(
            "{name} is not symmetric (|{name} − {name}ᵀ| up to {asym:e}); a value function's matrix is"
        ));
    }
    if p.clone().cholesky().is_none() {
        return Err(format!(
            "{name} is not positive definite (no Cholesky factor); a value function's matrix is"
        ));
    }
    Ok(())
}

/// A trained `irl-pi` policy, as `policy.json` stores it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Policy {
    /// The scenario it was trained on (absent in files written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<PolicyScenario>,
    /// P1 of step 1's critic, row-major; absent: the nominal law (policy 0). 3 × 3 over the
    /// robot-frame errors; over the arm's 2 joint errors the leading 2 × 2 block, the third row
    /// and column 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p1: Option<[[f64; 3]; 3]>,
    /// P2 over [ζ1, ζ2] of the optional step-2 learner, row-major 5 × 5; absent: nominal step 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p2: Option<Vec<Vec<f64>>>,
    /// Lifelong learning: the normal matrix and weights of step 1's fit stored per finished task.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub anchors: Vec<TaskAnchor>,
    /// P1's improvement cancels the linear part of the explicit safety term
    /// (`training.safety_in_improvement`, METHOD.md 1.11); absent: false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub safety_in_improvement: bool,
    /// A `gain-search` policy: the nominal law with this K and k_velocity (METHOD.md 1.13);
    /// exclusive with `p1` and `p2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<LinearGains>,
}

impl Policy {
    /// P1 as a matrix, if set.
    pub fn p1_matrix(&self) -> Option<Matrix3<f64>> {
        self.p1.map(|p| Matrix3::from_fn(|i, j| p[i][j]))
    }
    /// P2 as a matrix, if set.
    pub fn p2_matrix(&self) -> Option<DMatrix<f64>> {
        self.p2
            .as_ref()
            .map(|p| DMatrix::from_fn(5, 5, |i, j| p[i][j]))
    }
    /// Set P1 from an n × n matrix (n = 3, or 2 padded with zeros).
    pub fn set_p1(&mut self, p: &DMatrix<f64>) {
        let n = p.nrows();
        self.p1 = Some(std::array::from_fn(|i| {
            std::array::from_fn(|j| if i < n && j < n { p[(i, j)] } else { 0.0 })
        }));
    }
    /// The dimension of ζ1 P1 is over: 2 when its third row and column are 0, else 3.
    pub fn p1_dimension(&self) -> Option<usize> {
        self.p1.map(|p| {
            if (0..3).all(|i| p[2][i] == 0.0 && p[i][2] == 0.0) {
                2
            } else {
                3
            }
        })
    }
    /// P1 as its n × n matrix ([`Policy::p1_dimension`]).
    pub fn p1_block(&self) -> Option<DMatrix<f64>> {
        let p = self.p1?;
        let n = self.p1_dimension()?;
        Some(DMatrix::from_fn(n, n, |i, j| p[i][j]))
    }
    pub fn set_p2(&mut self, p: &DMatrix<f64>) {
        self.p2 = Some(
            (0..5)
                .map(|i| (0..5).map(|j| p[(i, j)]).collect())
                .collect(),
        );
    }
    /// Shapes and values usable: P1 3 × 3 (or its leading 2 × 2 block, the rest 0), P2 5 × 5,
    /// each symmetric and positive definite, anchors square and sized to P1's monomials (6 or
    /// 3), all finite.
    pub fn check(&self) -> Result<(), String> {
        let finite = |x: &f64| x.is_finite();
        if let Some(p) = &self.p1
            && !p.iter().flatten().all(finite)
        {
            return Err("p1 has a non-finite entry".into());
        }
        if let Some(p) = &self.p2
            && (p.len() != 5 || p.iter().any(|r| r.len() != 5 || !r.iter().all(finite)))
        {
            return Err("p2 must be 5 × 5 finite numbers".into());
        }
        if let Some(p) = self.p1_block() {
            check_spd("p1", &p)?;
        }
        if let Some(p) = self.p2_matrix() {
            check_spd("p2", &p)?;
        }
        if let Some(g) = &self.gains {
            if self.p1.is_some() || self.p2.is_some() {
                return Err(
                    "gains (a gain-search policy) with p1 or p2 (an irl-pi policy): give one"
                        .into(),
                );
            }
            g.check()?;
        }
        let m = quadratic::monomial_count(self.p1_dimension().unwrap_or(3));
        for a in &self.anchors {
            if a.weights.len() != m || a.normal.len() != m || a.normal.iter().any(|r| r.len() != m)
            {
                return Err(format!(
                    "anchor of task {}: must be {m} weights, {m} × {m}",
                    a.task
                ));
            }
            if !a
                .weights
                .iter()
                .chain(a.normal.iter().flatten())
                .all(finite)
            {
                return Err(format!("anchor of task {}: a non-finite entry", a.task));
            }
        }
        Ok(())
    }

    /// [`Policy::check`], P1 over the scenario's ζ1 (3 robot-frame errors, 2 joint errors),
    /// and every anchor names a task of `scenario`.
    pub fn check_for(&self, scenario: &Scenario) -> Result<(), String> {
        self.check()?;
        let n = scenario.method.error_model.dim();
        if let Some(d) = self.p1_dimension()
            && d != n
        {
            return Err(format!(
                "p1 is over {d} errors; method.error_model = {} has {n}",
                scenario.method.error_model.name()
            ));
        }
        if self.p1.is_none()
            && let Some(a) = self
                .anchors
                .iter()
                .find(|a| a.weights.len() != quadratic::monomial_count(n))
        {
            return Err(format!(
                "anchor of task {}: method.error_model = {} needs {} weights",
                a.task,
                scenario.method.error_model.name(),
                quadratic::monomial_count(n)
            ));
        }
        let tasks = scenario.tasks.len();
        if let Some(a) = self.anchors.iter().find(|a| a.task >= tasks) {
            return Err(format!(
                "anchor of task {}: the scenario has tasks 0..{}",
                a.task,
                tasks - 1
            ));
        }
        Ok(())
    }
}

/// Why a fitted P is not taken (the acceptance test of policy iteration).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejection {
    /// P is not positive definite.
    NotPositiveDefinite,
    /// The linearised closed loop A − BR⁻¹BᵀP is not Hurwitz.
    NotHurwitz,
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Rejection::NotPositiveDefinite => "P not positive definite",
            Rejection::NotHurwitz => "linearised closed loop not Hurwitz",
        })
    }
}

/// The smallest eigenvalue of the symmetric part of P.
pub fn min_eigenvalue(p: &DMatrix<f64>) -> f64 {
    let s = (p + p.transpose()) * 0.5;
    s.symmetric_eigenvalues().min()
}

/// The acceptance test of step 1: P1 (n × n) positive definite and A − BR1⁻¹BᵀP1 Hurwitz for
/// the error dynamics of `model` (the robot's linearised at the task's (v_r, ω_r)).
pub fn accept_step1(p: &DMatrix<f64>, r: f64, model: &lqr::Step1Model) -> Result<(), Rejection> {
    if min_eigenvalue(p) <= 0.0 {
        return Err(Rejection::NotPositiveDefinite);
    }
    let (a, b) = (&model.a, &model.b);
    let closed = a - b * b.transpose() * p / r;
    if lqr::is_hurwitz(&closed) {
        Ok(())
    } else {
        Err(Rejection::NotHurwitz)
    }
}

/// The `irl-pi` controller.
#[derive(Clone, Debug)]
pub struct IrlPi {
    /// The nominal law (policy 0), the barrier and both steps' costs.
    pub frame: SafeBackstepping,
    pub policy: Policy,
    p1: Option<Matrix3<f64>>,
    p2: Option<DMatrix<f64>>,
    gains: Option<LinearGains>,
    /// Collect IRL windows into `data1` (and `data2` with the step-2 learner on).
    pub collect: bool,
    /// Fit step 2 too (off by default: step 2 is the nominal law).
    pub learn_step2: bool,
    pub data1: NormalEquations,
    pub data2: NormalEquations,
    /// The dimension of ζ1 of the scenario's error model (3 robot frame, 2 joint).
    pub n1: usize,
    dt: f64,
    window: usize,
    stride: usize,
    /// Steps of an episode before its windows are collected (`training.warmup`).
    warmup: usize,
    alpha_rate: AlphaRate,
    buf1: VecDeque<([f64; 3], f64)>,
    buf2: VecDeque<([f64; 5], f64)>,
    steps: usize,
}

impl IrlPi {
    /// Policy 0 (the nominal law), collecting nothing.
    pub fn new(s: &Scenario) -> IrlPi {
        let window = s.window_steps();
        let n1 = s.method.error_model.dim();
        IrlPi {
            frame: SafeBackstepping::new(s),
            policy: Policy::default(),
            p1: None,
            p2: None,
            gains: None,
            collect: false,
            learn_step2: false,
            data1: NormalEquations::new(n1),
            data2: NormalEquations::new(5),
            n1,
            dt: s.dt,
            window,
            stride: ((s.training.stride / s.dt).round() as usize).max(1),
            warmup: (s.training.warmup / s.dt).round() as usize,
            alpha_rate: AlphaRate::default(),
            buf1: VecDeque::with_capacity(window + 1),
            buf2: VecDeque::with_capacity(window + 1),
            steps: 0,
        }
    }

    /// `irl-pi` (and `gain-search`) train on an error model whose step 1 has a constant linear
    /// model ([`lqr::Step1Model`]): the robot's `robot_frame` and the arm's `joint`, not
    /// `look_ahead`.
    pub fn supports(s: &Scenario) -> bool {
        lqr::Step1Model::of(s.method.error_model, 0.0, 0.0).is_some()
    }

    /// Run `policy` from now on.
    pub fn set_policy(&mut self, policy: Policy) {
        self.p1 = policy.p1_matrix();
        self.p2 = policy.p2_matrix();
        self.gains = policy.gains;
        self.policy = policy;
    }

    /// Start an episode: fresh windows and α̂' history; the policy and collected data stay.
    pub fn reset_episode(&mut self) {
        self.alpha_rate = AlphaRate::default();
        self.buf1.clear();
        self.buf2.clear();
        self.steps = 0;
    }

    /// Live retune: costs, λ, γ and the window; the policy is kept.
    pub fn retune(&mut self, s: &Scenario) {
        self.frame = SafeBackstepping::new(s);
        if s.window_steps() != self.window {
            self.window = s.window_steps();
            self.buf1.clear();
            self.buf2.clear();
        }
    }

    /// Step 1: (errors, [nominal, learned, safety]) with learned = this policy's feedback minus
    /// the nominal's, so the three parts add up to α̂.
    fn step1(
        &self,
        q: &Vector3<f64>,
        r: &RefPose,
        kappa1: f64,
    ) -> (super::Step1, [Vector2<f64>; 3]) {
        let (st1, b1, alpha_safety) = self.frame.step1(q, r, kappa1);
        let learned = match (&self.p1, &self.gains) {
            (Some(p), _) => {
                // ζ1 padded to 3 (the joint errors' third entry 0, P1's third row and column 0).
                let pz = p * Vector3::new(st1.z[0], st1.z[1], st1.z[2]);
                let mut greedy = st1.gt_times(pz.as_slice()) * (-1.0 / self.frame.r[0]);
                if self.policy.safety_in_improvement {
                    // The safety term −(λ1/R1)·gξᵀξ/(κ1² − ‖ξ‖²) is linear near ξ = 0 with
                    // −(λ1/(R1κ1²))·gξᵀξ; adding its negative makes the loop's linear feedback
                    // the greedy one, leaving the safety term's excess over its linear part.
                    let mut gxi = Vector2::zeros();
                    for i in 0..b1.n {
                        gxi.x += b1.g[i][0] * b1.xi[i];
                        gxi.y += b1.g[i][1] * b1.xi[i];
                    }
                    greedy += gxi * (self.frame.lambda[0] / (self.frame.r[0] * kappa1 * kappa1));
                }
                greedy - st1.alpha_fb
            }
            (None, Some(g)) => {
                let (sin_e3, _) = portable::sin_cos(st1.e.z);
                g.step1_feedback(st1.e.x, st1.e.y, sin_e3) - st1.alpha_fb
            }
            (None, None) => Vector2::zeros(),
        };
        (st1, [st1.alpha_ff + st1.alpha_fb, learned, alpha_safety])
    }

    /// α̂ now, collecting nothing.
    pub fn virtual_control(&self, q: &Vector3<f64>, r: &RefPose, kappa1: f64) -> Vector2<f64> {
        let (_, [n, l, s]) = self.step1(q, r, kappa1);
        n + l + s
    }

    pub fn step(&mut self, inp: &StepInput) -> Command {
        let (st1, [alpha_nominal, alpha_learned, alpha_safety]) =
            self.step1(&inp.q, inp.reference, inp.kappa1);
        let alpha = alpha_nominal + alpha_learned + alpha_safety;
        let alpha_rate = self.alpha_rate.update(alpha, inp.dt);

        // Step 2: the nominal law + semi-implicit barrier term (as `proposed`), optionally
        // with the step-2 learner's feedback in place of the nominal one.
        let est = &inp.estimate;
        let z2 = inp.nu - alpha;
        let (tau_ff, tau_fb) = self.frame.nominal.step2(&z2, &alpha_rate, est);
        let (_, tau_safety) = self.frame.step2(&z2, inp.kappa2, &est.g, inp.dt);
        let gt = est.g.transpose();
        let z1 = st1.z();
        // ζ1 padded to 3 (a 2-dim ζ1, look-ahead or the arm's, has a zero third entry; the
        // step-1 fit reads its first n1).
        let z1p = st1.z;
        let zbar = [z1p[0], z1p[1], z1p[2], z2.x, z2.y];
        let tau_learned = match (&self.p2, &self.gains) {
            (Some(p), _) => {
                let pz = p * nalgebra::DVector::from_column_slice(&zbar);
                gt * Vector2::new(pz[3], pz[4]) * (-1.0 / self.frame.r[1]) - tau_fb
            }
            // ĝ⁻¹ζ2·(−k_velocity) as the nominal law's step 2 computes it, minus the nominal's.
            (None, Some(g)) => {
                let ginv = est.g.try_inverse().unwrap_or_else(nalgebra::Matrix2::zeros);
                ginv * z2 * -g.k_velocity - tau_fb
            }
            (None, None) => Vector2::zeros(),
        };
        let tau_nominal = tau_ff + tau_fb;
        let tau = tau_nominal + tau_learned + tau_safety;

        if self.collect {
            // h_j without λ·ḃ (the explicit term alone carries safety).
            let zz1: f64 = z1.iter().map(|x| x * x).sum();
            let h1 =
                self.frame.q[0] * zz1 + self.frame.r[0] * (alpha - st1.alpha_ff).norm_squared();
            let h2 = self.frame.q[1] * z2.norm_squared()
                + self.frame.r[1] * (tau - tau_ff).norm_squared();
            self.record(&z1p, h1, &zbar, h2);
        }

        Command {
            step1: st1,
            alpha_nominal,
            alpha_learned,
            alpha_safety,
            alpha,
            z2,
            tau_nominal,
            tau_learned,
            tau_safety,
            tau,
            bellman: [0.0; 2],
        }
    }

    /// Push this step's samples; every `stride` steps, once a full window is stored and the
    /// episode is past its warm-up, add the window's row to the normal equations.
    fn record(&mut self, z1: &[f64; 3], h1: f64, zbar: &[f64; 5], h2: f64) {
        let w = self.window;
        if self.buf1.len() > w {
            self.buf1.pop_front();
            self.buf2.pop_front();
        }
        self.buf1.push_back((*z1, h1));
        self.buf2.push_back((*zbar, h2));
        self.steps += 1;
        if self.buf1.len() == w + 1
            && self.steps.is_multiple_of(self.stride)
            && self.steps > self.warmup
        {
            let t = w as f64 * self.dt;
            let y1 = crate::controller::irl_pi::quadratic::discounted_trapezoid(
                self.buf1.iter().map(|s| s.1),
                self.dt,
                self.frame.gamma[0],
            );
            let (start, end) = (&self.buf1[0].0[..self.n1], &self.buf1[w].0[..self.n1]);
            self.data1
                .add_window(start, end, portable::exp(-self.frame.gamma[0] * t), y1);
            if self.learn_step2 {
                let y2 = crate::controller::irl_pi::quadratic::discounted_trapezoid(
                    self.buf2.iter().map(|s| s.1),
                    self.dt,
                    self.frame.gamma[1],
                );
                let (start, end) = (&self.buf2[0].0, &self.buf2[w].0);
                self.data2
                    .add_window(start, end, portable::exp(-self.frame.gamma[1] * t), y2);
            }
        }
    }

    /// ‖P1‖ and ‖P2‖ (Frobenius; 0 for the nominal parts).
    pub fn weight_norms(&self) -> [f64; 4] {
        [
            self.p1.map_or(0.0, |p| p.norm()),
            0.0,
            self.p2.as_ref().map_or(0.0, |p| p.norm()),
            0.0,
        ]
    }

    pub fn is_finite(&self) -> bool {
        self.p1.is_none_or(|p| p.iter().all(|x| x.is_finite()))
            && self
                .p2
                .as_ref()
                .is_none_or(|p| p.iter().all(|x| x.is_finite()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_acceptance_test_rejects_an_indefinite_fit() {
        let model = lqr::Step1Model::of(crate::config::ErrorModel::RobotFrame, 0.5, 0.2)
            .expect("robot frame");
        let k0 = DMatrix::from_column_slice(2, 3, lqr::nominal_gain(1.0, 5.0, 2.0, 0.5).as_slice());
        let (p, _) = model.lqr(5.0, 0.4, 0.95, &k0).unwrap();
        assert_eq!(accept_step1(&p, 0.4, &model), Ok(()));
        // The same P with a wrong-signed cross term large enough to make it indefinite (the
        // failure mode of full-size training starts).
        let mut bad = p.clone();
        bad[(1, 2)] = -3.0 * (p[(1, 1)] * p[(2, 2)]).sqrt();
        bad[(2, 1)] = bad[(1, 2)];
        assert!(min_eigenvalue(&bad) < 0.0);
        assert_eq!(
            accept_step1(&bad, 0.4, &model),
            Err(Rejection::NotPositiveDefinite)
        );
        // Positive definite, but the heading command pulls the wrong way on the lateral
        // error (P23 < 0): the linearised loop is unstable.
        let flat = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 10.0, -2.0, 0.0, -2.0, 1.0]);
        assert!(min_eigenvalue(&flat) > 0.0);
        assert_eq!(accept_step1(&flat, 0.4, &model), Err(Rejection::NotHurwitz));
    }

    #[test]
    fn a_joint_policy_is_a_padded_two_by_two_and_checked_against_the_error_model() {
        let joint = lqr::Step1Model::of(crate::config::ErrorModel::Joint, 0.0, 0.0).expect("joint");
        let p = DMatrix::from_row_slice(2, 2, &[1.2, 0.1, 0.1, 0.9]);
        assert_eq!(accept_step1(&p, 0.4, &joint), Ok(()));
        // Positive definite and still not Hurwitz is impossible for A = 0, B = I (−P/r); an
        // indefinite fit is refused.
        let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(
            accept_step1(&bad, 0.4, &joint),
            Err(Rejection::NotPositiveDefinite)
        );
        let mut policy = Policy::default();
        policy.set_p1(&p);
        assert_eq!(policy.p1_dimension(), Some(2));
        assert_eq!(policy.p1_block(), Some(p));
        assert!(policy.check().is_ok());
        let arm = Scenario::from_toml_str(
            include_str!("../../../../../assets/scenarios/arm.toml"),
            &[],
        )
        .expect("arm.toml");
        assert!(policy.check_for(&arm).is_ok());
        let e = policy.check_for(&Scenario::paper()).expect_err("3 errors");
        assert!(e.contains("p1") && e.contains("robot_frame"), "{e}");
    }
}
