//! The differential-drive mobile robot (eq. 32, METHOD.md 2.1): kinematics q' = S(q)ν into
//! dynamics Mν' + F(ν) = Bτ (+ a bounded disturbance), RK4.

use super::StrictFeedbackPlant;
use crate::config::{Plant, PlantChange};
use crate::math::isa;
use crate::math::portable;
use nalgebra::{Matrix2, Matrix3x2, Vector2, Vector3};

/// The robot's physical parameters in force: the scenario's plant with the active task's
/// changes applied.
pub type RobotParams = Plant;

impl Plant {
    /// The base parameters with a task's changes applied.
    pub fn with_change(base: &Plant, change: Option<&PlantChange>) -> Plant {
        let mut p = base.clone();
        if let Some(c) = change {
            if let Some(m) = c.mass {
                p.mass = m;
            }
            if let Some(i) = c.inertia {
                p.inertia = i;
            }
            if let Some(f) = &c.friction {
                p.friction = f.clone();
            }
            if let Some(d) = &c.disturbance {
                p.disturbance = d.clone();
            }
            if let (Some(m), Some(arm)) = (c.payload, p.arm.as_mut()) {
                arm.payload = m;
            }
        }
        p
    }

    /// B = (1/r) [[1, 1], [R, −R]].
    pub fn b(&self) -> Matrix2<f64> {
        let (r, ha) = (self.wheel_radius, self.half_axle);
        Matrix2::new(1.0, 1.0, ha, -ha) / r
    }

    /// g2 = M⁻¹B.
    pub fn g2(&self) -> Matrix2<f64> {
        let b = self.b();
        Matrix2::new(
            b[(0, 0)] / self.mass,
            b[(0, 1)] / self.mass,
            b[(1, 0)] / self.inertia,
            b[(1, 1)] / self.inertia,
        )
    }

    /// F(ν) = viscous ⊙ ν + coulomb ⊙ tanh(sharpness ν).
    #[inline(always)]
    pub fn friction(&self, nu: &Vector2<f64>) -> Vector2<f64> {
        let f = &self.friction;
        Vector2::new(
            f.viscous[0] * nu.x + f.coulomb[0] * portable::tanh(f.sharpness * nu.x),
            f.viscous[1] * nu.y + f.coulomb[1] * portable::tanh(f.sharpness * nu.y),
        )
    }

    /// The bounded disturbance on ν' at time t.
    pub fn disturbance(&self, t: f64) -> Vector2<f64> {
        let d = &self.disturbance;
        let tau = 2.0 * std::f64::consts::PI;
        Vector2::new(
            d.amplitude[0] * portable::sin_cos(tau * d.frequency[0] * t + d.phase[0]).0,
            d.amplitude[1] * portable::sin_cos(tau * d.frequency[1] * t + d.phase[1]).0,
        )
    }

    /// The torque that makes the robot follow reference velocities ν_r with rates ν_r'
    /// exactly: τ = B⁻¹(M ν_r' + F(ν_r)). Used by the metrics only.
    pub fn reference_torque(&self, nu_r: &Vector2<f64>, dnu_r: &Vector2<f64>) -> Vector2<f64> {
        let force = Vector2::new(self.mass * dnu_r.x, self.inertia * dnu_r.y) + self.friction(nu_r);
        self.b()
            .try_inverse()
            .map_or(Vector2::zeros(), |bi| bi * force)
    }
}

/// The differential-drive robot with its centre of mass on the axle.
#[derive(Clone, Debug, PartialEq)]
pub struct MobileRobot {
    pub params: RobotParams,
    /// q = [x, y, ψ].
    pub q: Vector3<f64>,
    /// ν = [v, ω].
    pub nu: Vector2<f64>,
}

impl MobileRobot {
    #[inline(always)]
    fn derivative(
        &self,
        q: &Vector3<f64>,
        nu: &Vector2<f64>,
        tau: &Vector2<f64>,
        t: f64,
    ) -> (Vector3<f64>, Vector2<f64>) {
        let (sin, cos) = portable::sin_cos(q.z);
        let dq = Vector3::new(nu.x * cos, nu.x * sin, nu.y);
        let dnu = self.f2(nu, t) + self.params.g2() * tau;
        (dq, dnu)
    }
}

impl StrictFeedbackPlant for MobileRobot {
    fn x1(&self) -> Vector3<f64> {
        self.q
    }
    fn x2(&self) -> Vector2<f64> {
        self.nu
    }
    fn f1(&self) -> Vector3<f64> {
        Vector3::zeros()
    }
    fn g1(&self) -> Matrix3x2<f64> {
        let (s, c) = portable::sin_cos(self.q.z);
        Matrix3x2::new(c, 0.0, s, 0.0, 0.0, 1.0)
    }
    /// f2(ν, t) = −M⁻¹F(ν) + disturbance.
    #[inline(always)]
    fn f2(&self, nu: &Vector2<f64>, t: f64) -> Vector2<f64> {
        let f = self.params.friction(nu);
        let drift = Vector2::new(-f.x / self.params.mass, -f.y / self.params.inertia);
        if self.params.disturbance.amplitude == [0.0; 2] {
            // No disturbance: skip the two sines (their product with zero adds nothing).
            return drift;
        }
        drift + self.params.disturbance(t)
    }
    /// g2 = M⁻¹B.
    fn g2(&self) -> Matrix2<f64> {
        self.params.g2()
    }
    /// Classic RK4 with τ held over the step.
    fn step(&mut self, tau: &Vector2<f64>, t: f64, dt: f64) {
        isa::dispatch!(self.step_avx2(tau, t, dt), self.step_body(tau, t, dt))
    }
}

impl MobileRobot {
    /// [`StrictFeedbackPlant::step`] for AVX2 + FMA (`isa`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_avx2(&mut self, tau: &Vector2<f64>, t: f64, dt: f64) {
        self.step_body(tau, t, dt)
    }

    #[inline(always)]
    fn step_body(&mut self, tau: &Vector2<f64>, t: f64, dt: f64) {
        let (q0, n0) = (self.q, self.nu);
        let (k1q, k1n) = self.derivative(&q0, &n0, tau, t);
        let h = dt / 2.0;
        let (k2q, k2n) = self.derivative(&(q0 + k1q * h), &(n0 + k1n * h), tau, t + h);
        let (k3q, k3n) = self.derivative(&(q0 + k2q * h), &(n0 + k2n * h), tau, t + h);
        let (k4q, k4n) = self.derivative(&(q0 + k3q * dt), &(n0 + k3n * dt), tau, t + dt);
        self.q = q0 + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
        self.nu = n0 + (k1n + k2n * 2.0 + k3n * 2.0 + k4n) * (dt / 6.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scenario;

    /// RK4 is fourth order: halving dt cuts the error against a fine reference ~16×.
    #[test]
    fn rk4_converges_at_fourth_order() {
        let s = Scenario::paper();
        let run = |dt: f64| {
            let mut r = MobileRobot {
                params: s.plant.clone(),
                q: Vector3::new(1.0, 2.0, 0.4),
                nu: Vector2::new(0.5, 0.2),
            };
            let n = (1.0 / dt).round() as usize;
            for k in 0..n {
                let t = k as f64 * dt;
                let _ = t;
                let tau = Vector2::new(0.05, -0.03);
                r.step(&tau, t, dt);
            }
            r.q
        };
        let fine = run(1e-4);
        let e1 = (run(0.02) - fine).norm();
        let e2 = (run(0.01) - fine).norm();
        assert!(e1 / e2 > 12.0, "error ratio {}", e1 / e2);
    }

    #[test]
    fn reference_torque_holds_a_steady_circle() {
        let s = Scenario::paper();
        let p = s.plant.clone();
        let nu = Vector2::new(0.5, 0.2);
        let tau = p.reference_torque(&nu, &Vector2::zeros());
        let robot = MobileRobot {
            params: p.clone(),
            q: Vector3::zeros(),
            nu,
        };
        let dnu = robot.f2(&nu, 0.0) + p.g2() * tau;
        assert!(dnu.norm() < 1e-12);
    }
}
