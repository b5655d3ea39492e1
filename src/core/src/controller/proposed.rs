//! The proposed controller: two-step backstepping, each step's command = nominal + learned
//! (actor, eq. 13/24) + explicit safety term −(λ/2)R⁻¹ĝᵀ∇b (eq. 7/18); critics learn from the
//! integral Bellman error (eq. 14/25) with the LL pull; actors follow the critic's optimal
//! feedback −½R⁻¹ĝᵀ∇V̂ (Lemma 1). Ablations are settings of this one controller.

use super::{AlphaRate, Command, Step1, StepInput};
use crate::config::{ActorTarget, ControlPenalty, ControllerKind, LearningBounds, Scenario};
use crate::learning::actor::Actor;
use crate::learning::critic::Critic;
use crate::learning::features::Features;
use crate::learning::svd::SvdNoise;
use crate::math::isa;
use crate::math::portable;
use crate::reference::RefPose;
use crate::safety::Step1Barrier;
use crate::safety::frame::SafeBackstepping;
use nalgebra::Vector2;
use rand::Rng;

/// Everything of one backstepping step's learning that is computed per step.
#[derive(Clone, Debug)]
struct StepScratch {
    phi: Vec<f64>,
    phi_zero: Vec<f64>,
    jac_lin: [f64; 3],
    jac_quad: [f64; 3],
    jac_lin_zero: [f64; 3],
    jac_quad_zero: [f64; 3],
    grad_v: [f64; 3],
}

impl StepScratch {
    fn new(n_in: usize) -> StepScratch {
        StepScratch {
            phi: vec![0.0; n_in],
            phi_zero: vec![0.0; n_in],
            jac_lin: [0.0; 3],
            jac_quad: [0.0; 3],
            jac_lin_zero: [0.0; 3],
            jac_quad_zero: [0.0; 3],
            grad_v: [0.0; 3],
        }
    }

    #[inline(always)]
    fn features(&mut self, f: &Features, z: &[f64], ctx: &[f64], kappa: f64) {
        f.eval(
            z,
            ctx,
            kappa,
            &mut self.phi,
            &mut self.jac_lin,
            &mut self.jac_quad,
        );
        f.eval_zero(
            kappa,
            &self.phi,
            &mut self.phi_zero,
            &mut self.jac_lin_zero,
            &mut self.jac_quad_zero,
        );
    }

    /// The critic's centred ∇V̂ at this step's features (and, where it will `learn`, the
    /// window's oldest hidden pass with it).
    #[inline(always)]
    fn value_gradient(&mut self, critic: &mut Critic, learning: bool) {
        let n = critic.features.n_z;
        critic.centred_gradient(
            &self.phi,
            &self.jac_lin,
            &self.jac_quad,
            &self.phi_zero,
            &self.jac_lin_zero,
            &self.jac_quad_zero,
            &mut self.grad_v[..n],
            learning,
        );
    }
}

#[derive(Clone, Debug)]
pub struct Proposed {
    /// The nominal law, the barrier and both steps' costs.
    pub frame: SafeBackstepping,
    pub critic1: Critic,
    pub actor1: Actor,
    pub critic2: Critic,
    pub actor2: Actor,
    noise: SvdNoise,
    /// The actors learn (false for `nominal`: the learned part stays zero).
    learn_actor: bool,
    /// No tuning law runs (a trained policy evaluated frozen, `safe-lirl train`).
    pub frozen: bool,
    penalty: ControlPenalty,
    barrier_in_cost: bool,
    actor_target: ActorTarget,
    position_scale: f64,
    bounds: LearningBounds,
    alpha_rate: AlphaRate,
    s1: StepScratch,
    s2: StepScratch,
}

impl Proposed {
    /// Build from a scenario whose ablation settings are already applied.
    pub fn new(s: &Scenario, kind: ControllerKind, rng: &mut impl Rng) -> Proposed {
        let m = &s.method;
        let n1 = m.error_model.dim();
        let (ctx1, ctx2) = m.critic_inputs.context_len();
        let f1 = Features {
            map: m.input_map,
            n_z: n1,
            n_ctx: ctx1,
        };
        let f2 = Features {
            map: m.input_map,
            n_z: 2,
            n_ctx: ctx2,
        };
        let ll = &s.lifelong;
        let strength = (ll.rate_w * ll.lambda_w, ll.rate_v * ll.lambda_v);
        let steps = s.window_steps();
        let critic1 = Critic::new(
            f1,
            &s.critic,
            steps,
            s.dt,
            s.step1.gamma,
            m.bellman_scaling,
            strength,
            rng,
        );
        let actor1 = Actor::new(f1.n_in(), 2, &s.actor, rng);
        let critic2 = Critic::new(
            f2,
            &s.critic,
            steps,
            s.dt,
            s.step2.gamma,
            m.bellman_scaling,
            strength,
            rng,
        );
        let actor2 = Actor::new(f2.n_in(), 2, &s.actor, rng);
        Proposed {
            frame: SafeBackstepping::new(s),
            s1: StepScratch::new(f1.n_in()),
            s2: StepScratch::new(f2.n_in()),
            critic1,
            actor1,
            critic2,
            actor2,
            noise: SvdNoise::new(s.svd.delta0, s.svd.path),
            learn_actor: kind != ControllerKind::Nominal,
            frozen: false,
            penalty: m.control_penalty,
            barrier_in_cost: m.barrier_in_cost,
            actor_target: m.actor_target,
            position_scale: m.position_scale,
            bounds: s.bounds.clone(),
            alpha_rate: AlphaRate::default(),
        }
    }

    /// Start a training episode: a fresh α̂' history and empty IRL windows; weights are kept.
    pub fn reset_episode(&mut self) {
        self.alpha_rate = AlphaRate::default();
        self.critic1.window.clear();
        self.critic2.window.clear();
    }

    /// λ1, λ2 as the controller runs them (eq. 7, 18).
    pub fn lambda(&self) -> [f64; 2] {
        self.frame.lambda
    }

    /// Live retune from a scenario whose ablation is applied: costs, λ, δ0 and the networks'
    /// rates, leaks, windows and LL strengths; every learned weight is kept.
    pub fn retune(&mut self, s: &Scenario) {
        self.frame = SafeBackstepping::new(s);
        self.noise.delta0 = s.svd.delta0;
        let ll = &s.lifelong;
        let strength = (ll.rate_w * ll.lambda_w, ll.rate_v * ll.lambda_v);
        let steps = s.window_steps();
        let scaling = s.method.bellman_scaling;
        for (critic, gamma) in [
            (&mut self.critic1, s.step1.gamma),
            (&mut self.critic2, s.step2.gamma),
        ] {
            critic.retune(&s.critic, steps, s.dt, gamma, scaling, strength);
        }
        self.actor1.retune(&s.actor);
        self.actor2.retune(&s.actor);
    }

    /// Step 1 (eq. 13): the errors, the barrier, and α̂'s nominal, learned and safety parts.
    #[inline(always)]
    fn step1(
        &mut self,
        q: &nalgebra::Vector3<f64>,
        r: &RefPose,
        kappa1: f64,
    ) -> (Step1, Step1Barrier, [Vector2<f64>; 3]) {
        let (st1, b1, alpha_safety) = self.frame.step1(q, r, kappa1);
        let z1 = st1.z();
        let ctx1 = self.step1_context(r);
        let n_ctx = self.critic1.features.n_ctx;
        self.s1
            .features(&self.critic1.features, z1, &ctx1[..n_ctx], kappa1);
        let a1 = self.actor1.command(&self.s1.phi);
        let alpha_learned = self
            .bounds
            .bound_learned(Vector2::new(a1[0], a1[1]), st1.alpha_fb);
        (
            st1,
            b1,
            [st1.alpha_ff + st1.alpha_fb, alpha_learned, alpha_safety],
        )
    }

    /// The context the step-1 networks read beside ζ1 (METHOD.md 1.4): the reference position
    /// over `position_scale` and sin, cos ψ_r (the critic uses the first `n_ctx`).
    #[inline(always)]
    pub fn step1_context(&self, r: &RefPose) -> [f64; 4] {
        let (sp, cp) = portable::sin_cos(r.psi);
        [
            r.jet.p.x / self.position_scale,
            r.jet.p.y / self.position_scale,
            sp,
            cp,
        ]
    }

    /// α̂ now, learning nothing.
    pub fn virtual_control(
        &mut self,
        q: &nalgebra::Vector3<f64>,
        r: &RefPose,
        kappa1: f64,
    ) -> Vector2<f64> {
        let (_, _, [n, l, s]) = self.step1(q, r, kappa1);
        n + l + s
    }

    /// One step of the controller: the command and, unless frozen, one Euler step of every
    /// tuning law.
    pub fn step(&mut self, inp: &StepInput, rng: &mut impl Rng) -> Command {
        isa::dispatch!(self.step_avx2(inp, rng), self.step_body(inp, rng))
    }

    /// [`Proposed::step`] for AVX2 + FMA (`isa`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_avx2(&mut self, inp: &StepInput, rng: &mut impl Rng) -> Command {
        self.step_body(inp, rng)
    }

    #[inline(always)]
    fn step_body(&mut self, inp: &StepInput, rng: &mut impl Rng) -> Command {
        // ---- Step 1: the virtual control α̂ (eq. 13).
        let (st1, b1, [alpha_nominal, alpha_learned, alpha_safety]) =
            self.step1(&inp.q, inp.reference, inp.kappa1);
        let z1 = st1.z();
        let alpha = alpha_nominal + alpha_learned + alpha_safety;
        let alpha_rate = self.alpha_rate.update(alpha, inp.dt);

        // ---- Step 2: the torque τ (eq. 24).
        let est = &inp.estimate;
        let z2 = inp.nu - alpha;
        let (tau_ff, tau_fb) = self.frame.nominal.step2(&z2, &alpha_rate, est);
        let (b2, tau_safety) = self.frame.step2(&z2, inp.kappa2, &est.g, inp.dt);
        let gt = est.g.transpose();
        let ctx2 = [alpha.x, alpha.y];
        let n_ctx = self.critic2.features.n_ctx;
        self.s2.features(
            &self.critic2.features,
            z2.as_slice(),
            &ctx2[..n_ctx],
            inp.kappa2,
        );
        let a2 = self.actor2.command(&self.s2.phi);
        let tau_learned = self
            .bounds
            .bound_learned(Vector2::new(a2[0], a2[1]), tau_fb);
        let tau_nominal = tau_ff + tau_fb;
        let tau = tau_nominal + tau_learned + tau_safety;

        // ---- Instantaneous costs h_j (eq. 5, 16), with λ·ḃ if the scenario says so.
        let (alpha_pen, mut alpha_nom_pen, tau_pen, mut tau_nom_pen) = match self.penalty {
            ControlPenalty::Feedback => (alpha - st1.alpha_ff, st1.alpha_fb, tau - tau_ff, tau_fb),
            ControlPenalty::Whole => (alpha, alpha_nominal, tau, tau_nominal),
        };
        if self.actor_target == ActorTarget::Residual {
            alpha_nom_pen = Vector2::zeros();
            tau_nom_pen = Vector2::zeros();
        }
        let db1 = b1.rate(&inp.nu, inp.kappa1_rate);
        let z2_rate = est.nu_rate(&tau) - alpha_rate;
        let db2 = b2.rate(z2.as_slice(), z2_rate.as_slice(), inp.kappa2_rate);
        let zz1: f64 = z1.iter().map(|x| x * x).sum();
        let mut h1 = self.frame.q[0] * zz1 + self.frame.r[0] * alpha_pen.norm_squared();
        let mut h2 = self.frame.q[1] * z2.norm_squared() + self.frame.r[1] * tau_pen.norm_squared();
        if self.barrier_in_cost {
            h1 += self.frame.lambda[0] * db1;
            h2 += self.frame.lambda[1] * db2;
        }

        // ---- Learning (Lemma 1, Theorem 1): critics first read ∇V̂ at the weights that made
        // the command, then learn; actors chase the critic's optimal feedback.
        self.s1.value_gradient(&mut self.critic1, !self.frozen);
        self.s2.value_gradient(&mut self.critic2, !self.frozen);
        if !self.frozen {
            self.critic1
                .learn(&self.s1.phi, h1, &self.noise, inp.dt, rng);
            self.critic2
                .learn(&self.s2.phi, h2, &self.noise, inp.dt, rng);
            if self.learn_actor {
                // u_e = (learned + nominal's penalised part) − (−½R⁻¹ĝᵀ∇V̂): the total penalised
                // feedback should equal the critic's optimal one (METHOD.md 2.3, "consistent target");
                // with the residual target the nominal part is left out.
                let opt1 = st1.gt_times(&self.s1.grad_v[..st1.n]) * (-0.5 / self.frame.r[0]);
                // The actors learn on their own outputs; the bound acts on the command only.
                let raw1 = Vector2::new(self.actor1.output[0], self.actor1.output[1]);
                let ue1 = raw1 + alpha_nom_pen - opt1;
                let opt2 = gt
                    * Vector2::new(self.s2.grad_v[0], self.s2.grad_v[1])
                    * (-0.5 / self.frame.r[1]);
                let raw2 = Vector2::new(self.actor2.output[0], self.actor2.output[1]);
                let ue2 = raw2 + tau_nom_pen - opt2;
                self.actor1
                    .learn(&self.s1.phi, ue1.as_slice(), &self.noise, inp.dt, rng);
                self.actor2
                    .learn(&self.s2.phi, ue2.as_slice(), &self.noise, inp.dt, rng);
                if let Some(radius) = self.bounds.actor_ball() {
                    self.actor1.project(radius);
                    self.actor2.project(radius);
                }
            }
        }
        if let Some(radius) = self.bounds.critic_ball() {
            self.critic1.project(radius);
            self.critic2.project(radius);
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
            bellman: [self.critic1.bellman_error, self.critic2.bellman_error],
        }
    }

    pub fn weight_norms(&self) -> [f64; 4] {
        [
            self.critic1.net().norm(),
            self.actor1.net().norm(),
            self.critic2.net().norm(),
            self.actor2.net().norm(),
        ]
    }

    pub fn is_finite(&self) -> bool {
        self.critic1.net().is_finite()
            && self.actor1.net().is_finite()
            && self.critic2.net().is_finite()
            && self.actor2.net().is_finite()
    }
}
