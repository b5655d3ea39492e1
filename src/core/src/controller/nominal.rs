//! Step-1 error models (eq. 33 and the look-ahead point) and the admissible nominal laws of
//! both backstepping steps (METHOD.md 1.9, 2.1).

use crate::config::{ErrorModel, Nominal, Scenario};
use crate::learning::identifier::Estimate;
use crate::math::portable;
use crate::reference::RefPose;
use nalgebra::{Matrix2, Vector2, Vector3};

/// Wrap an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut x = a % two_pi;
    if x <= -std::f64::consts::PI {
        x += two_pi;
    } else if x > std::f64::consts::PI {
        x -= two_pi;
    }
    x
}

/// Step 1 at one instant: ζ1 = f1 + g1 ν dynamics and the nominal virtual control.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step1 {
    /// Dimension of ζ1 (3 robot frame, 2 look-ahead and joint).
    pub n: usize,
    /// ζ1 (first `n` entries).
    pub z: [f64; 3],
    /// g1: ζ1' = drift + g1 ν (rows 0..n).
    pub g: [[f64; 2]; 3],
    /// The part of ζ1' that does not depend on ν (from the reference).
    pub drift: [f64; 3],
    /// Robot-frame errors e = Rot(ψ)ᵀ(q_r − q), e3 wrapped (eq. 33); the arm's q_r − q.
    pub e: Vector3<f64>,
    /// Nominal law: reference feed-forward and feedback parts.
    pub alpha_ff: Vector2<f64>,
    pub alpha_fb: Vector2<f64>,
}

impl Step1 {
    pub fn z(&self) -> &[f64] {
        &self.z[..self.n]
    }
    /// g1ᵀ x for x of length n.
    pub fn gt_times(&self, x: &[f64]) -> Vector2<f64> {
        let mut out = Vector2::zeros();
        for i in 0..self.n {
            out.x += self.g[i][0] * x[i];
            out.y += self.g[i][1] * x[i];
        }
        out
    }
    /// ζ1' = drift + g1 ν.
    pub fn z_rate(&self, nu: &Vector2<f64>) -> [f64; 3] {
        let mut out = [0.0; 3];
        for i in 0..self.n {
            out[i] = self.drift[i] + self.g[i][0] * nu.x + self.g[i][1] * nu.y;
        }
        out
    }
}

/// The nominal (admissible) laws.
#[derive(Clone, Debug, PartialEq)]
pub struct NominalLaw {
    pub model: ErrorModel,
    pub look_ahead_distance: f64,
    pub gains: Nominal,
}

impl NominalLaw {
    /// The nominal law of `s`: its error model and `[nominal]` gains.
    pub fn of(s: &Scenario) -> NominalLaw {
        NominalLaw {
            model: s.method.error_model,
            look_ahead_distance: s.method.look_ahead_distance,
            gains: s.nominal.clone(),
        }
    }

    /// Step-1 errors and the kinematic tracking law of the error model.
    pub fn step1(&self, q: &Vector3<f64>, r: &RefPose) -> Step1 {
        match self.model {
            ErrorModel::Joint => self.joint(q, r),
            ErrorModel::RobotFrame | ErrorModel::LookAhead => self.robot(q, r),
        }
    }

    /// The robot's errors (eq. 33 or the look-ahead point) and law.
    fn robot(&self, q: &Vector3<f64>, r: &RefPose) -> Step1 {
        let (s, c) = portable::sin_cos(q.z);
        let (dx, dy) = (r.jet.p.x - q.x, r.jet.p.y - q.y);
        let e = Vector3::new(c * dx + s * dy, -s * dx + c * dy, wrap_angle(r.psi - q.z));
        let k = &self.gains;
        match self.model {
            ErrorModel::RobotFrame => {
                // ζ1 = −e; ζ1' = [v + ζ₂ω − v_r cos e3, −ζ₁ω − v_r sin e3, ω − ω_r].
                let z = [-e.x, -e.y, -e.z];
                let (sin_e3, cos_e3) = portable::sin_cos(e.z);
                let alpha_ff = Vector2::new(r.v * cos_e3, r.omega);
                let alpha_fb = Vector2::new(k.k1 * e.x, k.k2 * r.v * e.y + k.k3 * r.v * sin_e3);
                Step1 {
                    n: 3,
                    z,
                    g: [[1.0, z[1]], [0.0, -z[0]], [0.0, 1.0]],
                    drift: [-r.v * cos_e3, -r.v * sin_e3, -r.omega],
                    e,
                    alpha_ff,
                    alpha_fb,
                }
            }
            // (`step1` takes Joint to `joint`; it shares this arm only for exhaustiveness.)
            ErrorModel::LookAhead | ErrorModel::Joint => {
                // ζ1 = p − p_r, p = [x, y] + d [cos ψ, sin ψ]; ζ1' = g1 ν − ṗ_r.
                let d = self.look_ahead_distance;
                let z = [q.x + d * c - r.jet.p.x, q.y + d * s - r.jet.p.y, 0.0];
                let g = [[c, -d * s], [s, d * c], [0.0, 0.0]];
                // g1⁻¹ = [[c, s], [−s/d, c/d]].
                let ginv = Matrix2::new(c, s, -s / d, c / d);
                let alpha_ff = ginv * r.jet.dp;
                let alpha_fb = ginv * Vector2::new(z[0], z[1]) * -k.k_look_ahead;
                Step1 {
                    n: 2,
                    z,
                    g,
                    drift: [-r.jet.dp.x, -r.jet.dp.y, 0.0],
                    e,
                    alpha_ff,
                    alpha_fb,
                }
            }
        }
    }

    /// The arm's joint errors (issue 23): ζ1 = q − q_r, ζ1' = q' − q_r' (g1 = I, every
    /// direction actuated), the PD-like law α = q_r' − k ζ1 (the look-ahead's gain).
    fn joint(&self, q: &Vector3<f64>, r: &RefPose) -> Step1 {
        let z = [q.x - r.jet.p.x, q.y - r.jet.p.y, 0.0];
        let k = self.gains.k_look_ahead;
        Step1 {
            n: 2,
            z,
            g: [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]],
            drift: [-r.jet.dp.x, -r.jet.dp.y, 0.0],
            e: Vector3::new(-z[0], -z[1], 0.0),
            alpha_ff: r.jet.dp,
            alpha_fb: Vector2::new(z[0], z[1]) * -k,
        }
    }

    /// Step 2: τ = ĝ⁻¹(α̂' − f̂ − k_v ζ2) as (feed-forward, feedback).
    pub fn step2(
        &self,
        z2: &Vector2<f64>,
        alpha_rate: &Vector2<f64>,
        est: &Estimate,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let ginv = est.g.try_inverse().unwrap_or_else(Matrix2::zeros);
        (
            ginv * (alpha_rate - est.f),
            ginv * z2 * -self.gains.k_velocity,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_is_in_half_open_interval() {
        let pi = std::f64::consts::PI;
        for (a, w) in [
            (0.1, 0.1),
            (pi, pi),
            (-pi, pi),
            (3.0 * pi, pi),
            (2.0 * pi + 0.2, 0.2),
            (-0.5, -0.5),
        ] {
            assert!((wrap_angle(a) - w).abs() < 1e-12, "{a}");
        }
    }
}
