//! The recorded trace of a run: decimated samples plus the schedule, read by every view
//! (scene renderer, figures, CSV, UI). Views only read it.

use serde::Serialize;

/// One recorded sample of the closed loop at time `t`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Sample {
    /// Simulated time (s).
    pub t: f64,
    /// Index of the active task in the scenario's task list.
    pub task: usize,
    /// Robot pose (m, m, rad; heading unwrapped as integrated); the arm's tip position and q1.
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    /// Reference pose of the active (blended) reference (the arm: its tip path and q_r1).
    pub x_ref: f64,
    pub y_ref: f64,
    pub psi_ref: f64,
    /// Robot-frame tracking errors e = Rot(ψ)ᵀ(q_r − q), eq. 33 (e3 wrapped to (−π, π]); the
    /// arm's joint errors q_r − q (e3 = 0).
    pub e1: f64,
    pub e2: f64,
    pub e3: f64,
    /// ‖ζ1‖ of the error model in use and its tube κ1(t).
    pub z1_norm: f64,
    pub kappa1: f64,
    /// Velocity tracking error ζ2 = ν − α̂ (m/s, rad/s), its norm and its tube κ2(t).
    pub z2_v: f64,
    pub z2_omega: f64,
    pub z2_norm: f64,
    pub kappa2: f64,
    /// Measured velocities ν = [v, ω] (the arm: q1', q2').
    pub v: f64,
    pub omega: f64,
    /// Virtual control α̂ = [v_c, ω_c] (the step-1 command).
    pub v_cmd: f64,
    pub omega_cmd: f64,
    /// Parts of α̂: nominal law, learned (actor) residual, explicit safety term (eq. 13).
    pub v_nominal: f64,
    pub omega_nominal: f64,
    /// ω part of the nominal's feedback (k2·v_r·e2 + k3·v_r·sin e3 for `robot_frame`).
    pub omega_feedback: f64,
    pub v_learned: f64,
    pub omega_learned: f64,
    pub v_safety: f64,
    pub omega_safety: f64,
    /// Wheel torques τ = [τ_right, τ_left] (N·m); the arm's joint torques [τ1, τ2].
    pub tau_r: f64,
    pub tau_l: f64,
    /// Safety part of the torque (eq. 24's barrier term, semi-implicit, METHOD.md 1.10).
    pub tau_safety_r: f64,
    pub tau_safety_l: f64,
    /// ‖α_safety‖.
    pub alpha_safety_norm: f64,
    /// Integral Bellman errors ε̂_B1, ε̂_B2 (eq. 14, 25), in the run's scaling.
    pub bellman_error_1: f64,
    pub bellman_error_2: f64,
    /// Frobenius norms of the weights [V̂, Ŵ] of each network.
    pub critic1_norm: f64,
    pub actor1_norm: f64,
    pub critic2_norm: f64,
    pub actor2_norm: f64,
    /// Running integrals up to `t`: IAE of ζ1, IAE of ζ2, whole-command cost, feedback cost.
    pub iae: f64,
    pub iae_velocity: f64,
    pub cumulative_cost: f64,
    pub cumulative_cost_feedback: f64,
    /// Step 1's and step 2's parts of the running feedback cost.
    pub cumulative_cost_feedback_step1: f64,
    pub cumulative_cost_feedback_step2: f64,
}

/// A scheduled or live task segment, as it actually ran.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Segment {
    pub task: usize,
    pub start: f64,
    pub end: f64,
}

/// A recorded run: what every view reads.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Controller label (e.g. "proposed", "lit").
    pub label: String,
    pub samples: Vec<Sample>,
    /// Times at which the active task changed (s).
    pub task_switches: Vec<f64>,
    /// The plant that ran (SPEC's robot or the two-link arm): the views' units follow it.
    pub plant: crate::config::PlantKind,
}
