//! The comparison method "Lit" (paper ref. [6], Wen, Ge & Tu, METHOD.md 2.2): per step, single-layer
//! networks on fixed Gaussian RBFs S(z), learned part −R⁻¹ĝᵀ(β z + ½ Ŵaᵀ S(z)) on top of the
//! same nominal law, laws Ŵc' = −γ_c S Sᵀ Ŵc, Ŵa' = −S Sᵀ[γ_a (Ŵa − Ŵc) + γ_c Ŵc]; no barrier,
//! no lifelong learning.

use super::{AlphaRate, Command, NominalLaw, StepInput};
use crate::config::{RbfGrid, Scenario};
use crate::math::portable;
use nalgebra::{DMatrix, Vector2};
use rand::{Rng, RngExt};

/// Gaussian RBFs S_k(z) = exp(−‖z − c_k‖²/η²) on a regular grid.
#[derive(Clone, Debug)]
pub struct Rbf {
    /// Centres, one row per basis function.
    pub centres: DMatrix<f64>,
    pub width: f64,
    s: Vec<f64>,
}

impl Rbf {
    pub fn grid(n_z: usize, g: &RbfGrid) -> Rbf {
        let p = g.points_per_axis;
        let count = p.pow(n_z as u32);
        let coord = |i: usize| {
            if p == 1 {
                0.0
            } else {
                -g.span + 2.0 * g.span * i as f64 / (p - 1) as f64
            }
        };
        let centres = DMatrix::from_fn(count, n_z, |k, d| coord((k / p.pow(d as u32)) % p));
        Rbf {
            centres,
            width: g.width,
            s: vec![0.0; count],
        }
    }

    fn eval(&mut self, z: &[f64]) {
        let w2 = self.width * self.width;
        for k in 0..self.s.len() {
            let d2: f64 = z
                .iter()
                .enumerate()
                .map(|(d, x)| (x - self.centres[(k, d)]).powi(2))
                .sum();
            self.s[k] = portable::exp(-d2 / w2);
        }
    }
}

/// One step's critic and actor weights (N × n_z each).
#[derive(Clone, Debug)]
pub struct LitStep {
    pub rbf: Rbf,
    pub critic: DMatrix<f64>,
    pub actor: DMatrix<f64>,
}

impl LitStep {
    fn new(n_z: usize, g: &RbfGrid, init: f64, rng: &mut impl Rng) -> LitStep {
        let rbf = Rbf::grid(n_z, g);
        let n = rbf.s.len();
        LitStep {
            critic: DMatrix::from_fn(n, n_z, |_, _| rng.random_range(-init..=init)),
            actor: DMatrix::zeros(n, n_z),
            rbf,
        }
    }

    /// β z + ½ Ŵaᵀ S(z) at the current weights.
    fn output(&mut self, z: &[f64], beta: f64) -> [f64; 3] {
        self.rbf.eval(z);
        let s = &self.rbf.s;
        let mut out = [0.0; 3];
        for d in 0..z.len() {
            let wa_s: f64 = (0..s.len()).map(|k| self.actor[(k, d)] * s[k]).sum();
            out[d] = beta * z[d] + 0.5 * wa_s;
        }
        out
    }

    /// β z + ½ Ŵaᵀ S(z), then one Euler step of both laws.
    fn step(&mut self, z: &[f64], beta: f64, gamma_c: f64, gamma_a: f64, dt: f64) -> [f64; 3] {
        let out = self.output(z, beta);
        let s = &self.rbf.s;
        let n_z = z.len();
        for d in 0..n_z {
            let sc: f64 = (0..s.len()).map(|k| s[k] * self.critic[(k, d)]).sum();
            let sa: f64 = (0..s.len()).map(|k| s[k] * self.actor[(k, d)]).sum();
            // Sᵀ[γ_a(Ŵa − Ŵc) + γ_c Ŵc] for column d.
            let mix = gamma_a * (sa - sc) + gamma_c * sc;
            for k in 0..s.len() {
                self.critic[(k, d)] -= dt * gamma_c * s[k] * sc;
                self.actor[(k, d)] -= dt * s[k] * mix;
            }
        }
        out
    }
}

#[derive(Clone, Debug)]
pub struct Lit {
    pub nominal: NominalLaw,
    pub step1: LitStep,
    pub step2: LitStep,
    beta: f64,
    gamma_c: f64,
    gamma_a: f64,
    r: [f64; 2],
    alpha_rate: AlphaRate,
}

impl Lit {
    pub fn new(s: &Scenario, rng: &mut impl Rng) -> Lit {
        let n1 = s.method.error_model.dim();
        Lit {
            nominal: NominalLaw::of(s),
            step1: LitStep::new(n1, &s.lit.step1, s.lit.init_range, rng),
            step2: LitStep::new(2, &s.lit.step2, s.lit.init_range, rng),
            beta: s.lit.beta,
            gamma_c: s.lit.gamma_c,
            gamma_a: s.lit.gamma_a,
            r: [s.step1.r, s.step2.r],
            alpha_rate: AlphaRate::default(),
        }
    }

    /// Live retune: the control weights R1, R2 (the method's other numbers are its own).
    pub fn retune(&mut self, s: &Scenario) {
        self.r = [s.step1.r, s.step2.r];
    }

    /// α̂ now, learning nothing.
    pub fn virtual_control(
        &mut self,
        q: &nalgebra::Vector3<f64>,
        r: &crate::reference::RefPose,
    ) -> Vector2<f64> {
        let st1 = self.nominal.step1(q, r);
        let p1 = self.step1.output(st1.z(), self.beta);
        st1.alpha_ff + st1.alpha_fb + st1.gt_times(&p1[..st1.n]) * (-1.0 / self.r[0])
    }

    pub fn step(&mut self, inp: &StepInput) -> Command {
        let st1 = self.nominal.step1(&inp.q, inp.reference);
        let p1 = self
            .step1
            .step(st1.z(), self.beta, self.gamma_c, self.gamma_a, inp.dt);
        let alpha_learned = st1.gt_times(&p1[..st1.n]) * (-1.0 / self.r[0]);
        let alpha_nominal = st1.alpha_ff + st1.alpha_fb;
        let alpha = alpha_nominal + alpha_learned;
        let alpha_rate = self.alpha_rate.update(alpha, inp.dt);
        let z2 = inp.nu - alpha;
        let (tau_ff, tau_fb) = self.nominal.step2(&z2, &alpha_rate, &inp.estimate);
        let p2 = self
            .step2
            .step(z2.as_slice(), self.beta, self.gamma_c, self.gamma_a, inp.dt);
        let tau_learned =
            inp.estimate.g.transpose() * Vector2::new(p2[0], p2[1]) * (-1.0 / self.r[1]);
        let tau_nominal = tau_ff + tau_fb;
        Command {
            step1: st1,
            alpha_nominal,
            alpha_learned,
            alpha_safety: Vector2::zeros(),
            alpha,
            z2,
            tau_nominal,
            tau_learned,
            tau_safety: Vector2::zeros(),
            tau: tau_nominal + tau_learned,
            bellman: [0.0; 2],
        }
    }

    pub fn weight_norms(&self) -> [f64; 4] {
        [
            self.step1.critic.norm(),
            self.step1.actor.norm(),
            self.step2.critic.norm(),
            self.step2.actor.norm(),
        ]
    }

    pub fn is_finite(&self) -> bool {
        [
            &self.step1.critic,
            &self.step1.actor,
            &self.step2.critic,
            &self.step2.actor,
        ]
        .iter()
        .all(|m| m.iter().all(|x| x.is_finite()))
    }
}
