//! The two-link planar arm (issue 23): q = [q1, q2] (q1 from the x axis, q2 relative to link 1),
//! M(q)q'' + C(q, q')q' + G(q) + F(q') = τ (+ a bounded disturbance on q''), point or uniform
//! link masses, an optional tip payload, viscous + Coulomb joint friction, gravity along −y
//! (0 for a horizontal plane); RK4. In eq. 1's terms x1 = q, x2 = q', f1 = 0, g1 = I,
//! f2 = −M⁻¹(C q' + G + F), g2 = M⁻¹. Its kinematics (the tip, inverse kinematics, the joint
//! references) are `reference::ArmKinematics`.

use super::StrictFeedbackPlant;
use crate::config::{Arm, Disturbance, Friction, MassDistribution};
use crate::math::portable;
use crate::reference::ArmKinematics;
use nalgebra::{Matrix2, Matrix3x2, Vector2, Vector3};

/// The arm's lumped inertial constants: M = [[a + 2b c2, d + b c2], [d + b c2, d]],
/// C = b s2 [[−q2', −(q1' + q2')], [q1', 0]], G = [g1 c1 + g2 c12, g2 c12].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmCoefficients {
    pub a: f64,
    pub b: f64,
    pub d: f64,
    /// g (m1 lc1 + (m2 + mp) l1).
    pub g1: f64,
    /// g (m2 lc2 + mp l2).
    pub g2: f64,
}

impl ArmCoefficients {
    /// The constants of `arm`: each link's centre of mass lc and inertia I about it by the
    /// mass distribution (point: lc = l, I = 0; uniform: lc = l/2, I = m l²/12), the payload a
    /// point mass at the tip.
    pub fn of(arm: &Arm) -> ArmCoefficients {
        let [l1, l2] = arm.lengths;
        let [m1, m2] = arm.masses;
        let mp = arm.payload;
        let (lc, inertia) = match arm.mass_distribution {
            MassDistribution::Point => ([l1, l2], [0.0, 0.0]),
            MassDistribution::Uniform => (
                [l1 / 2.0, l2 / 2.0],
                [m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0],
            ),
        };
        let g = arm.gravity;
        ArmCoefficients {
            a: inertia[0]
                + inertia[1]
                + m1 * lc[0] * lc[0]
                + m2 * (l1 * l1 + lc[1] * lc[1])
                + mp * (l1 * l1 + l2 * l2),
            b: m2 * l1 * lc[1] + mp * l1 * l2,
            d: inertia[1] + m2 * lc[1] * lc[1] + mp * l2 * l2,
            g1: g * (m1 * lc[0] + (m2 + mp) * l1),
            g2: g * (m2 * lc[1] + mp * l2),
        }
    }

    /// M(q).
    #[inline(always)]
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let c2 = portable::sin_cos(q.y).1;
        let off = self.d + self.b * c2;
        Matrix2::new(self.a + 2.0 * self.b * c2, off, off, self.d)
    }

    /// C(q, q') of the Christoffel symbols (M' − 2C is skew-symmetric).
    #[inline(always)]
    pub fn coriolis(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> Matrix2<f64> {
        let h = self.b * portable::sin_cos(q.y).0;
        Matrix2::new(-h * dq.y, -h * (dq.x + dq.y), h * dq.x, 0.0)
    }

    /// G(q).
    #[inline(always)]
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let c1 = portable::sin_cos(q.x).1;
        let c12 = portable::sin_cos(q.x + q.y).1;
        Vector2::new(self.g1 * c1 + self.g2 * c12, self.g2 * c12)
    }

    /// The potential energy P(q), G = ∂P/∂q.
    pub fn potential(&self, q: &Vector2<f64>) -> f64 {
        self.g1 * portable::sin_cos(q.x).0 + self.g2 * portable::sin_cos(q.x + q.y).0
    }
}

/// The arm in motion: its joint state and parameters in force.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoLinkArm {
    /// q = [q1, q2] (rad).
    pub q: Vector2<f64>,
    /// q' (rad/s).
    pub dq: Vector2<f64>,
    pub params: Arm,
    /// F(q') = viscous ⊙ q' + coulomb ⊙ tanh(sharpness q').
    pub friction: Friction,
    /// Added to q'': amplitude ⊙ sin(2π frequency t + phase).
    pub disturbance: Disturbance,
}

impl TwoLinkArm {
    /// The inertial constants of the parameters in force.
    pub fn coefficients(&self) -> ArmCoefficients {
        ArmCoefficients::of(&self.params)
    }

    /// The tip's kinematics.
    pub fn kinematics(&self) -> ArmKinematics {
        ArmKinematics::of(&self.params)
    }

    /// F(q').
    #[inline(always)]
    pub fn friction(&self, dq: &Vector2<f64>) -> Vector2<f64> {
        let f = &self.friction;
        Vector2::new(
            f.viscous[0] * dq.x + f.coulomb[0] * portable::tanh(f.sharpness * dq.x),
            f.viscous[1] * dq.y + f.coulomb[1] * portable::tanh(f.sharpness * dq.y),
        )
    }

    /// The disturbance on q'' at time t.
    fn disturbance(&self, t: f64) -> Vector2<f64> {
        let d = &self.disturbance;
        let tau = 2.0 * std::f64::consts::PI;
        Vector2::new(
            d.amplitude[0] * portable::sin_cos(tau * d.frequency[0] * t + d.phase[0]).0,
            d.amplitude[1] * portable::sin_cos(tau * d.frequency[1] * t + d.phase[1]).0,
        )
    }

    /// The total energy ½ q'ᵀM(q)q' + P(q).
    pub fn energy(&self) -> f64 {
        let k = self.coefficients();
        0.5 * self.dq.dot(&(k.mass_matrix(&self.q) * self.dq)) + k.potential(&self.q)
    }

    /// τ = M(q)q'' + C(q, q')q' + G(q) + F(q') (the metrics' reference torque).
    pub fn inverse_dynamics(
        &self,
        q: &Vector2<f64>,
        dq: &Vector2<f64>,
        ddq: &Vector2<f64>,
    ) -> Vector2<f64> {
        let k = self.coefficients();
        k.mass_matrix(q) * ddq + k.coriolis(q, dq) * dq + k.gravity(q) + self.friction(dq)
    }

    /// q'' = M⁻¹(τ − C q' − G − F) + disturbance.
    #[inline(always)]
    fn acceleration(
        &self,
        k: &ArmCoefficients,
        q: &Vector2<f64>,
        dq: &Vector2<f64>,
        tau: &Vector2<f64>,
        t: f64,
    ) -> Vector2<f64> {
        let rhs = tau - k.coriolis(q, dq) * dq - k.gravity(q) - self.friction(dq);
        let ddq = solve2(&k.mass_matrix(q), &rhs);
        if self.disturbance.amplitude == [0.0; 2] {
            return ddq;
        }
        ddq + self.disturbance(t)
    }
}

/// M⁻¹ v for the symmetric positive definite 2 × 2 M (Cramer's rule).
#[inline(always)]
fn solve2(m: &Matrix2<f64>, v: &Vector2<f64>) -> Vector2<f64> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    Vector2::new(
        (m[(1, 1)] * v.x - m[(0, 1)] * v.y) / det,
        (m[(0, 0)] * v.y - m[(1, 0)] * v.x) / det,
    )
}

impl StrictFeedbackPlant for TwoLinkArm {
    fn x1(&self) -> Vector3<f64> {
        Vector3::new(self.q.x, self.q.y, 0.0)
    }
    fn x2(&self) -> Vector2<f64> {
        self.dq
    }
    fn f1(&self) -> Vector3<f64> {
        Vector3::zeros()
    }
    /// g1 = I (rows 0..2).
    fn g1(&self) -> Matrix3x2<f64> {
        Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    }
    /// f2 = −M⁻¹(C q' + G + F) + disturbance.
    fn f2(&self, dq: &Vector2<f64>, t: f64) -> Vector2<f64> {
        self.acceleration(&self.coefficients(), &self.q, dq, &Vector2::zeros(), t)
    }
    /// g2 = M⁻¹.
    fn g2(&self) -> Matrix2<f64> {
        self.coefficients()
            .mass_matrix(&self.q)
            .try_inverse()
            .unwrap_or_else(Matrix2::zeros)
    }
    /// Classic RK4 with τ held over the step.
    fn step(&mut self, tau: &Vector2<f64>, t: f64, dt: f64) {
        let k = self.coefficients();
        let (q0, w0) = (self.q, self.dq);
        let h = dt / 2.0;
        let k1 = self.acceleration(&k, &q0, &w0, tau, t);
        let (q2, w2) = (q0 + w0 * h, w0 + k1 * h);
        let k2 = self.acceleration(&k, &q2, &w2, tau, t + h);
        let (q3, w3) = (q0 + w2 * h, w0 + k2 * h);
        let k3 = self.acceleration(&k, &q3, &w3, tau, t + h);
        let (q4, w4) = (q0 + w3 * dt, w0 + k3 * dt);
        let k4 = self.acceleration(&k, &q4, &w4, tau, t + dt);
        self.q = q0 + (w0 + w2 * 2.0 + w3 * 2.0 + w4) * (dt / 6.0);
        self.dq = w0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ReferenceSpec;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn arm(distribution: MassDistribution, gravity: f64, payload: f64) -> TwoLinkArm {
        TwoLinkArm {
            q: Vector2::new(0.3, 0.9),
            dq: Vector2::new(0.8, -1.1),
            params: Arm {
                lengths: [1.0, 0.8],
                masses: [2.0, 1.5],
                mass_distribution: distribution,
                gravity,
                payload,
                elbow: 1.0,
            },
            friction: Friction {
                viscous: [0.0; 2],
                coulomb: [0.0; 2],
                sharpness: 10.0,
            },
            disturbance: Disturbance {
                amplitude: [0.0; 2],
                frequency: [0.0; 2],
                phase: [0.0; 2],
            },
        }
    }

    /// M(q) is symmetric positive definite and M' − 2C skew-symmetric (M' by a central
    /// difference along q') at random states, for both distributions and with a payload.
    #[test]
    fn mass_matrix_is_spd_and_m_dot_minus_2c_is_skew() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        for (dist, payload) in [
            (MassDistribution::Point, 0.0),
            (MassDistribution::Uniform, 0.0),
            (MassDistribution::Uniform, 1.2),
        ] {
            let k = arm(dist, 9.81, payload).coefficients();
            for _ in 0..200 {
                let q = Vector2::new(rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0));
                let dq = Vector2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
                let m = k.mass_matrix(&q);
                assert_eq!(m[(0, 1)], m[(1, 0)]);
                assert!(m[(0, 0)] > 0.0 && m.determinant() > 0.0, "{m} at {q}");
                let h = 1e-6;
                let m_dot =
                    (k.mass_matrix(&(q + dq * h)) - k.mass_matrix(&(q - dq * h))) / (2.0 * h);
                let s = m_dot - k.coriolis(&q, &dq) * 2.0;
                assert!((s + s.transpose()).norm() < 1e-7, "{s} at {q}, {dq}");
            }
        }
    }

    /// Without friction, torque and gravity (and, a stronger check, with gravity) the total
    /// energy stays constant to 1e-6 relative over 10 s at the arm scenario's dt = 1 ms.
    #[test]
    fn energy_is_conserved_without_friction_and_torque() {
        for gravity in [0.0, 9.81] {
            let mut a = arm(MassDistribution::Uniform, gravity, 0.5);
            let e0 = a.energy();
            let mut worst: f64 = 0.0;
            let dt = 1e-3;
            for k in 0..10_000 {
                a.step(&Vector2::zeros(), k as f64 * dt, dt);
                worst = worst.max((a.energy() - e0).abs() / e0.abs());
            }
            assert!(worst < 1e-6, "g = {gravity}: drift {worst:e}");
            assert!(a.dq.norm() > 0.1, "it moved");
        }
    }

    /// With friction the energy only falls (viscous + Coulomb dissipate).
    #[test]
    fn friction_dissipates() {
        let mut a = arm(MassDistribution::Point, 9.81, 0.0);
        a.friction = Friction {
            viscous: [0.4, 0.3],
            coulomb: [0.2, 0.1],
            sharpness: 10.0,
        };
        let mut e = a.energy();
        for k in 0..2000 {
            a.step(&Vector2::zeros(), k as f64 * 1e-3, 1e-3);
            let now = a.energy();
            assert!(now <= e + 1e-12, "energy rose at step {k}");
            e = now;
        }
    }

    /// The torque of the inverse dynamics produces exactly the requested acceleration.
    #[test]
    fn inverse_dynamics_inverts_the_forward_dynamics() {
        let mut a = arm(MassDistribution::Uniform, 9.81, 0.7);
        a.friction.viscous = [0.5, 0.2];
        a.friction.coulomb = [0.3, 0.1];
        let ddq = Vector2::new(-0.4, 1.3);
        let tau = a.inverse_dynamics(&a.q, &a.dq, &ddq);
        let got = a.acceleration(&a.coefficients(), &a.q, &a.dq, &tau, 0.0);
        assert!((got - ddq).norm() < 1e-12, "{got}");
        // eq. 1's split: q'' = f2 + g2 τ.
        let split = a.f2(&a.dq, 0.0) + a.g2() * tau;
        assert!((split - ddq).norm() < 1e-12, "{split}");
    }

    /// RK4 is fourth order on the arm too.
    #[test]
    fn rk4_converges_at_fourth_order() {
        let run = |dt: f64| {
            let mut a = arm(MassDistribution::Uniform, 9.81, 0.0);
            let n = (1.0 / dt).round() as usize;
            for k in 0..n {
                a.step(&Vector2::new(0.5, -0.2), k as f64 * dt, dt);
            }
            a.q
        };
        let fine = run(1e-4);
        let (e1, e2) = ((run(0.02) - fine).norm(), (run(0.01) - fine).norm());
        assert!(e1 / e2 > 12.0, "error ratio {}", e1 / e2);
    }

    /// Inverse kinematics puts the tip on the path to 1e-9 m on both elbows, and the joint
    /// jet's derivatives are the path's: J q' = p' exactly, q'' and q''' central differences.
    #[test]
    fn inverse_kinematics_reproduces_the_path() {
        let specs = [
            ReferenceSpec::Circle {
                center: [0.9, 0.5],
                radius: 0.4,
                angular_rate: 0.8,
                phase: 0.3,
                weave: None,
            },
            ReferenceSpec::Lemniscate {
                center: [1.0, 0.3],
                amplitude: 0.5,
                angular_rate: 0.6,
                phase: 0.0,
            },
        ];
        for elbow in [1.0, -1.0] {
            let k = ArmKinematics {
                l1: 1.0,
                l2: 0.8,
                elbow,
            };
            for spec in &specs {
                let mut t = 0.0;
                while t < 12.0 {
                    let p = crate::reference::eval(spec, t);
                    let j = k.joint_jet(&p);
                    assert!((k.tip(&j.p) - p.p).norm() < 1e-9, "{spec:?} at {t}");
                    assert!(j.p.y * elbow >= 0.0, "elbow {elbow}");
                    assert!((k.jacobian(&j.p) * j.dp - p.dp).norm() < 1e-9);
                    let h = 1e-5;
                    let (a, b) = (
                        k.joint_jet(&crate::reference::eval(spec, t + h)),
                        k.joint_jet(&crate::reference::eval(spec, t - h)),
                    );
                    assert!(
                        ((a.dp - b.dp) / (2.0 * h) - j.ddp).norm() < 1e-6,
                        "q'' at {t}"
                    );
                    assert!(
                        ((a.ddp - b.ddp) / (2.0 * h) - j.dddp).norm() < 1e-5,
                        "q''' at {t}"
                    );
                    t += 0.37;
                }
            }
        }
    }
}
