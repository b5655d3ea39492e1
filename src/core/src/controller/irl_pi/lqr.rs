//! The LQR reference of step 1 (README, "IRL policy iteration"): the discounted continuous-time
//! algebraic Riccati equation (CARE) of the linearised error dynamics, solved by Kleinman's
//! iteration (policy iteration on the model, each step one Lyapunov equation). It is the
//! physical limit a step-1 learner with a quadratic critic is measured against.

use crate::config::{ErrorModel, Nominal};
use nalgebra::{DMatrix, DVector, Matrix2, Matrix2x3, Matrix3, Matrix3x2};

/// Why a Riccati or Lyapunov solve failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LqrError {
    #[error("the initial gain does not stabilise the (discounted) system")]
    NotStabilising,
    #[error("the Lyapunov equation is singular")]
    Singular,
    #[error("Kleinman's iteration did not converge in {0} iterations")]
    NoConvergence(usize),
}

/// Solve the Lyapunov equation AᵀP + PA + M = 0 for P (A Hurwitz), by the Kronecker form
/// (I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = −vec M.
pub fn lyapunov(a: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<DMatrix<f64>, LqrError> {
    let n = a.nrows();
    let at = a.transpose();
    let eye = DMatrix::<f64>::identity(n, n);
    let l = eye.kronecker(&at) + at.kronecker(&eye);
    let rhs = -DVector::from_column_slice(m.as_slice());
    let x = l.lu().solve(&rhs).ok_or(LqrError::Singular)?;
    let p = DMatrix::from_column_slice(n, n, x.as_slice());
    Ok((&p + p.transpose()) * 0.5)
}

/// All eigenvalues of `a` have negative real part (Hurwitz).
pub fn is_hurwitz(a: &DMatrix<f64>) -> bool {
    a.complex_eigenvalues().iter().all(|l| l.re < 0.0)
}

/// The solution of the discounted CARE, with its gain.
#[derive(Clone, Debug, PartialEq)]
pub struct Lqr {
    /// P: (A − γ/2·I)ᵀP + P(A − γ/2·I) − PBR⁻¹BᵀP + Q = 0.
    pub p: DMatrix<f64>,
    /// K = R⁻¹BᵀP (u = −Kζ).
    pub k: DMatrix<f64>,
    /// Kleinman iterations used.
    pub iterations: usize,
}

/// Discounted LQR for ∫ e^(−γt)(ζᵀQζ + uᵀRu) dt on ζ' = Aζ + Bu: the undiscounted CARE of
/// A − γ/2·I, by Kleinman's iteration from the stabilising gain `k0`.
pub fn discounted_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    gamma: f64,
    k0: &DMatrix<f64>,
) -> Result<Lqr, LqrError> {
    let n = a.nrows();
    let ag = a - DMatrix::<f64>::identity(n, n) * (gamma / 2.0);
    let r_inv = r.clone().try_inverse().ok_or(LqrError::Singular)?;
    let mut k = k0.clone();
    if !is_hurwitz(&(&ag - b * &k)) {
        return Err(LqrError::NotStabilising);
    }
    let mut p_prev: Option<DMatrix<f64>> = None;
    const MAX: usize = 100;
    for i in 1..=MAX {
        let ac = &ag - b * &k;
        let m = q + k.transpose() * r * &k;
        let p = lyapunov(&ac, &m)?;
        k = &r_inv * b.transpose() * &p;
        if let Some(prev) = &p_prev
            && (&p - prev).norm() <= 1e-12 * p.norm().max(1.0)
        {
            return Ok(Lqr {
                p,
                k,
                iterations: i,
            });
        }
        p_prev = Some(p);
    }
    Err(LqrError::NoConvergence(MAX))
}

/// Step 1's error dynamics (robot frame, eq. 33) linearised at ζ1 = 0 on a reference of constant
/// speed `v_r` and turn rate `omega_r`, with the feedback part u = α − α_ff as input:
/// ζ1' ≈ Aζ1 + Bu, A = [[0, ω_r, 0], [−ω_r, 0, v_r], [0, 0, 0]], B = g1(0) = [[1, 0], [0, 0], [0, 1]].
pub fn step1_linearisation(v_r: f64, omega_r: f64) -> (Matrix3<f64>, Matrix3x2<f64>) {
    let a = Matrix3::new(0.0, omega_r, 0.0, -omega_r, 0.0, v_r, 0.0, 0.0, 0.0);
    let b = Matrix3x2::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    (a, b)
}

/// Step 1 of an error model linearised at ζ1 = 0 with an ideal inner loop (ν = α), with the
/// feedback part u = α − α_ff as input: ζ1' ≈ Aζ1 + Bu (METHOD.md 1.11). The robot's
/// (`robot_frame`, eq. 33) depends on the reference's (v_r, ω_r); the joint errors' (`joint`,
/// ζ1 = q − q_r, g1 = I) is exact and the same on every reference: ζ1' = q' − q_r' = u, a pure
/// integrator per joint (with step 2, a double-integrator-like cascade).
#[derive(Clone, Debug, PartialEq)]
pub struct Step1Model {
    /// The dimension of ζ1 (3 robot frame, 2 joint).
    pub n: usize,
    /// A (n × n).
    pub a: DMatrix<f64>,
    /// B = g1(0) (n × 2).
    pub b: DMatrix<f64>,
}

impl Step1Model {
    /// The linearisation of `model` on a reference of constant speed `v_r` and turn rate
    /// `omega_r` (read by `robot_frame` only); `None` for `look_ahead`, whose g1 turns with the
    /// heading (no constant B: `irl-pi` and `gain-search` do not take it).
    pub fn of(model: ErrorModel, v_r: f64, omega_r: f64) -> Option<Step1Model> {
        match model {
            ErrorModel::RobotFrame => {
                let (a, b) = step1_linearisation(v_r, omega_r);
                Some(Step1Model {
                    n: 3,
                    a: DMatrix::from_column_slice(3, 3, a.as_slice()),
                    b: DMatrix::from_column_slice(3, 2, b.as_slice()),
                })
            }
            ErrorModel::Joint => Some(Step1Model {
                n: 2,
                a: DMatrix::zeros(2, 2),
                b: DMatrix::identity(2, 2),
            }),
            ErrorModel::LookAhead => None,
        }
    }

    /// The nominal law's feedback gain K (2 × n) at ζ1 = 0, α_fb ≈ −Kζ1: the robot's
    /// [[k1, 0, 0], [0, k2 v_r, k3 v_r]] (METHOD.md 2.1's law, linearised), the joint law's
    /// k·I (α = q_r' − kζ1, k = `nominal.k_look_ahead`, exactly).
    pub fn nominal_gain(&self, n: &Nominal, v_r: f64) -> DMatrix<f64> {
        if self.n == 3 {
            let k = nominal_gain(n.k1, n.k2, n.k3, v_r);
            DMatrix::from_column_slice(2, 3, k.as_slice())
        } else {
            DMatrix::identity(2, self.n) * n.k_look_ahead
        }
    }

    /// The step-1 LQR of this model for Q1 = q·I, R1 = r·I and discount γ1, started from the
    /// stabilising gain `k0` (2 × n): (P, K), n × n and 2 × n. For the joint model it is
    /// diagonal: P = p·I, p = r(√(γ²/4 + q/r) − γ/2), K = (p/r)·I.
    pub fn lqr(
        &self,
        q: f64,
        r: f64,
        gamma: f64,
        k0: &DMatrix<f64>,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
        let sol = discounted_care(
            &self.a,
            &self.b,
            &(DMatrix::identity(self.n, self.n) * q),
            &DMatrix::from_column_slice(2, 2, (Matrix2::identity() * r).as_slice()),
            gamma,
            k0,
        )?;
        Ok((sol.p, sol.k))
    }
}

/// The nominal kinematic law's feedback gain at ζ1 = 0: α_fb ≈ −K ζ1 with
/// K = [[k1, 0, 0], [0, k2 v_r, k3 v_r]] (METHOD.md 2.1's law, linearised).
pub fn nominal_gain(k1: f64, k2: f64, k3: f64, v_r: f64) -> Matrix2x3<f64> {
    Matrix2x3::new(k1, 0.0, 0.0, 0.0, k2 * v_r, k3 * v_r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_discounted_care_matches_the_closed_form() {
        // ζ' = aζ + bu: (a − γ/2)·2p − p²b²/r + q = 0 ⇒ p = r(a_γ + √(a_γ² + b²q/r))/b².
        let (a, b, q, r, gamma) = (0.7, 2.0, 3.0, 0.5, 0.4);
        let d = |x: f64| DMatrix::from_element(1, 1, x);
        let sol = discounted_care(&d(a), &d(b), &d(q), &d(r), gamma, &d(5.0)).unwrap();
        let ag: f64 = a - gamma / 2.0;
        let p = r * (ag + (ag * ag + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (sol.p[(0, 0)] - p).abs() < 1e-10,
            "{} vs {p}",
            sol.p[(0, 0)]
        );
        assert!((sol.k[(0, 0)] - b * p / r).abs() < 1e-10);
    }

    #[test]
    fn double_integrator_matches_the_textbook_solution() {
        // x'' = u, Q = I, R = 1: P = [[√3, 1], [1, √3]], K = [1, √3].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let k0 = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let sol = discounted_care(
            &a,
            &b,
            &DMatrix::identity(2, 2),
            &DMatrix::identity(1, 1),
            0.0,
            &k0,
        )
        .unwrap();
        let s3 = 3f64.sqrt();
        let want = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
        assert!((&sol.p - want).norm() < 1e-10, "{}", sol.p);
        assert!((sol.k[(0, 0)] - 1.0).abs() < 1e-10 && (sol.k[(0, 1)] - s3).abs() < 1e-10);
    }

    #[test]
    fn the_joint_models_lqr_is_the_closed_form_per_joint() {
        let m = Step1Model::of(ErrorModel::Joint, 0.3, -0.7).expect("joint");
        let n = crate::config::Scenario::paper().nominal;
        let k0 = m.nominal_gain(&n, 0.3);
        assert_eq!(k0, DMatrix::identity(2, 2) * n.k_look_ahead);
        let (q, r, gamma) = (5.0, 0.4, 0.95);
        let (p, k) = m.lqr(q, r, gamma, &k0).expect("solves");
        let want = r * ((gamma * gamma / 4.0 + q / r).sqrt() - gamma / 2.0);
        assert!((&p - DMatrix::identity(2, 2) * want).norm() < 1e-10, "{p}");
        assert!(
            (&k - DMatrix::identity(2, 2) * (want / r)).norm() < 1e-10,
            "{k}"
        );
        assert!(Step1Model::of(ErrorModel::LookAhead, 0.5, 0.2).is_none());
    }

    #[test]
    fn an_unstabilising_start_is_refused() {
        let d = |x: f64| DMatrix::from_element(1, 1, x);
        assert_eq!(
            discounted_care(&d(1.0), &d(1.0), &d(1.0), &d(1.0), 0.0, &d(0.5)),
            Err(LqrError::NotStabilising)
        );
    }
}
