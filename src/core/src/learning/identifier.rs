//! Single-layer NN identifier of the velocity dynamics ν' = f2 + g2 τ (eq. 26-28, METHOD.md 1.7):
//! x̂' = Ẑᵀσ(ξ)ᾱ + K(x − x̂), Ẑ' = Γ σ(ξ)ᾱ eᵀ − α_v Ẑ, with fixed random hidden features, its
//! own rates Γ_f, Γ_g (the input part normalized by 1 + ‖σ‖²‖τ‖²) and a rough prior ĝ(0). The controller reads f̂ and ĝ, never f and g.

use crate::config::{Identifier as IdentifierSpec, PlantKind};
use crate::learning::activation;
use crate::math::isa;
use crate::plant::{IDENTIFIER_INPUT_MAX, Plant};
use nalgebra::{DMatrix, Matrix2, Vector2};
use rand::{Rng, RngExt};

/// What the controller may know of the velocity dynamics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// f̂(ν).
    pub f: Vector2<f64>,
    /// ĝ(ν), rows [v, ω], columns [τ_r, τ_l].
    pub g: Matrix2<f64>,
    /// K(ν − ν̂): the observer's correction, part of the estimate of ν'.
    pub correction: Vector2<f64>,
}

impl Estimate {
    /// ν̂' = f̂ + ĝτ + K(ν − ν̂).
    pub fn nu_rate(&self, tau: &Vector2<f64>) -> Vector2<f64> {
        self.f + self.g * tau + self.correction
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Identifier {
    /// Fixed hidden layer: σ_k(x) = σ(a_kᵀ x/scale + b_k), a, b uniform in [−1, 1], on the
    /// plant's identifier input x (the robot's ν, the arm's [q, q'], `Plant::identifier_input`).
    a: DMatrix<f64>,
    /// The entries of x.
    n_in: usize,
    b: Vec<f64>,
    /// Ẑ_f (N × 2): f̂ = Ẑ_fᵀσ.
    z_f: DMatrix<f64>,
    /// Ẑ_g,c (N × 2) for each input c: column c of ĝ is g_prior[:, c] + Ẑ_g,cᵀσ.
    z_g: [DMatrix<f64>; 2],
    /// ν̂.
    pub nu_hat: Vector2<f64>,
    spec: IdentifierSpec,
    sigma: Vec<f64>,
    /// The input at which `sigma` was last evaluated.
    sigma_at: [f64; IDENTIFIER_INPUT_MAX],
}

/// The identifier's input, `Plant::identifier_input`.
pub type IdentifierInput = [f64; IDENTIFIER_INPUT_MAX];

impl Identifier {
    /// The identifier of a `kind` plant, its features at x = 0 and ν̂ = 0.
    pub fn new(spec: &IdentifierSpec, kind: PlantKind, rng: &mut impl Rng) -> Identifier {
        let n = spec.neurons;
        let n_in = Plant::identifier_inputs(kind);
        let a = DMatrix::from_fn(n, n_in, |_, _| rng.random_range(-1.0..=1.0));
        let b = (0..n).map(|_| rng.random_range(-1.0..=1.0)).collect();
        let mut id = Identifier {
            a,
            n_in,
            b,
            z_f: DMatrix::zeros(n, 2),
            z_g: [DMatrix::zeros(n, 2), DMatrix::zeros(n, 2)],
            nu_hat: Vector2::zeros(),
            spec: spec.clone(),
            sigma: vec![0.0; n],
            sigma_at: [0.0; IDENTIFIER_INPUT_MAX],
        };
        id.evaluate_features(&[0.0; IDENTIFIER_INPUT_MAX]);
        id
    }

    /// σ(x), reusing the last evaluation at the same x (`update` follows `estimate` at the
    /// measured state of the same step).
    #[inline(always)]
    fn features(&mut self, x: &IdentifierInput) {
        if x[..self.n_in] != self.sigma_at[..self.n_in] {
            self.evaluate_features(x);
        }
    }

    /// σ_k(x) on the networks' portable σ, the layer at once (it vectorises).
    #[inline(always)]
    fn evaluate_features(&mut self, x: &IdentifierInput) {
        self.sigma_at = *x;
        let s = self.spec.velocity_scale;
        let n = self.spec.neurons;
        let a = self.a.as_slice();
        let (a0, rest) = a.split_at(n);
        let (a1, rest) = rest.split_at(n);
        if self.n_in == 2 {
            for (((sk, a0), a1), b) in self.sigma.iter_mut().zip(a0).zip(a1).zip(&self.b) {
                *sk = activation::sigmoid(a0 * x[0] / s + a1 * x[1] / s + b);
            }
            return;
        }
        let (a2, a3) = rest.split_at(n);
        for (((((sk, a0), a1), a2), a3), b) in self
            .sigma
            .iter_mut()
            .zip(a0)
            .zip(a1)
            .zip(a2)
            .zip(a3)
            .zip(&self.b)
        {
            *sk = activation::sigmoid(
                a0 * x[0] / s + a1 * x[1] / s + a2 * x[2] / s + a3 * x[3] / s + b,
            );
        }
    }

    #[inline(always)]
    fn project(&self, z: &DMatrix<f64>) -> Vector2<f64> {
        let mut out = Vector2::zeros();
        for k in 0..self.spec.neurons {
            out.x += z[(k, 0)] * self.sigma[k];
            out.y += z[(k, 1)] * self.sigma[k];
        }
        out
    }

    /// ĝ at the features last computed.
    #[inline(always)]
    fn g_hat(&self) -> Matrix2<f64> {
        let p = &self.spec.g_prior;
        let c0 = self.project(&self.z_g[0]);
        let c1 = self.project(&self.z_g[1]);
        Matrix2::new(
            p[0][0] + c0.x,
            p[0][1] + c1.x,
            p[1][0] + c0.y,
            p[1][1] + c1.y,
        )
    }

    /// f̂(x), ĝ(x) and the observer correction at the measured input x and velocities ν.
    #[inline(always)]
    pub fn estimate(&mut self, x: &IdentifierInput, nu: &Vector2<f64>) -> Estimate {
        self.features(x);
        Estimate {
            f: self.project(&self.z_f),
            g: self.g_hat(),
            correction: (nu - self.nu_hat) * self.spec.gain,
        }
    }

    /// One explicit-Euler step of eq. 27-28 with the applied torque τ.
    pub fn update(&mut self, x: &IdentifierInput, nu: &Vector2<f64>, tau: &Vector2<f64>, dt: f64) {
        isa::dispatch!(
            self.update_avx2(x, nu, tau, dt),
            self.update_body(x, nu, tau, dt)
        )
    }

    /// [`Identifier::update`] for AVX2 + FMA (`isa`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn update_avx2(&mut self, x: &IdentifierInput, nu: &Vector2<f64>, tau: &Vector2<f64>, dt: f64) {
        self.update_body(x, nu, tau, dt)
    }

    #[inline(always)]
    fn update_body(&mut self, x: &IdentifierInput, nu: &Vector2<f64>, tau: &Vector2<f64>, dt: f64) {
        let est = self.estimate(x, nu);
        let e = nu - self.nu_hat;
        self.nu_hat += est.nu_rate(tau) * dt;
        let (gf, leak) = (self.spec.rate_f, self.spec.leak);
        // The input part's regressor σ ⊗ τ is normalized, Γ_g/(1 + ‖σ‖²‖τ‖²): large torques
        // (a violent transient) would otherwise make the explicit step unstable.
        let ss: f64 = self.sigma.iter().map(|x| x * x).sum();
        let gg = self.spec.rate_g / (1.0 + ss * tau.norm_squared());
        for k in 0..self.spec.neurons {
            let s = self.sigma[k];
            for j in 0..2 {
                let zf = &mut self.z_f[(k, j)];
                *zf += dt * (gf * s * e[j] - leak * *zf);
                for c in 0..2 {
                    let zg = &mut self.z_g[c][(k, j)];
                    *zg += dt * (gg * s * tau[c] * e[j] - leak * *zg);
                }
            }
        }
    }

    /// All weights and the estimate finite.
    pub fn is_finite(&self) -> bool {
        self.nu_hat.iter().all(|x| x.is_finite())
            && self
                .z_f
                .iter()
                .chain(self.z_g[0].iter())
                .chain(self.z_g[1].iter())
                .all(|x| x.is_finite())
    }
}
