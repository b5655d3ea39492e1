//! The linear feedback `gain-search` tunes (METHOD.md 1.13): the nominal law of METHOD.md 2.1
//! with its step-1 gains as a full 2 × 3 matrix K on the robot-frame errors and its step-2 gain
//! k_velocity,
//!
//! ```text
//! α = α_ff + K [e1, e2, sin e3]ᵀ + α_safety,   τ = ĝ⁻¹(α̂' − f̂ − k_velocity ζ2) + τ_safety,
//! ```
//!
//! so that at ζ1 = 0 the feedback is α − α_ff ≈ −Kζ1 (ζ1 = −e, the LQR's convention). The nominal
//! law is K = [[k1, 0, 0], [0, k2 v_r, k3 v_r]] at the task's speed v_r (eq. 33's law; on a
//! reference of constant speed the two are the same law, bit for bit). For the arm's joint
//! errors (`error_model = "joint"`, e = q_r − q = −ζ1, no third error) K is 2 × 2, stored with a
//! zero third column that is not searched, and the nominal law is K = k·I
//! (`nominal.k_look_ahead`).

use super::lqr;
use nalgebra::{DMatrix, Vector2};
use serde::{Deserialize, Serialize};

/// K and k_velocity of the linear feedback, as `policy.json` stores them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearGains {
    /// K, row-major: row 0 the speed command, row 1 the turn rate; columns e1, e2, sin e3 (the
    /// joint model: rows the joints' rate commands, columns e1, e2, the third 0).
    pub k: [[f64; 3]; 2],
    /// Step 2's gain (1/s).
    pub k_velocity: f64,
}

impl LinearGains {
    /// The nominal law's gains at reference speed `v_r` (METHOD.md 2.1).
    pub fn nominal(n: &crate::config::Nominal, v_r: f64) -> LinearGains {
        let k = lqr::nominal_gain(n.k1, n.k2, n.k3, v_r);
        LinearGains {
            k: std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])),
            k_velocity: n.k_velocity,
        }
    }

    /// The nominal law's gains of `model` (the robot's at reference speed `v_r`, the joint
    /// law's k·I), K padded to 2 × 3.
    pub fn nominal_of(
        model: &lqr::Step1Model,
        n: &crate::config::Nominal,
        v_r: f64,
    ) -> LinearGains {
        let k = model.nominal_gain(n, v_r);
        LinearGains {
            k: std::array::from_fn(|i| {
                std::array::from_fn(|j| if j < k.ncols() { k[(i, j)] } else { 0.0 })
            }),
            k_velocity: n.k_velocity,
        }
    }

    /// The numbers searched for a ζ1 of dimension `n`: K's first `n` columns row-major, then
    /// k_velocity (7 for the robot, 5 for the joint model).
    pub fn searched(&self, n: usize) -> Vec<f64> {
        let mut v: Vec<f64> = self.k.iter().flat_map(|r| r[..n].iter().copied()).collect();
        v.push(self.k_velocity);
        v
    }

    /// The inverse of [`LinearGains::searched`] (a slice of 2n + 1); K's other columns 0.
    pub fn from_searched(x: &[f64], n: usize) -> LinearGains {
        let mut k = [[0.0; 3]; 2];
        for (i, row) in k.iter_mut().enumerate() {
            row[..n].copy_from_slice(&x[i * n..(i + 1) * n]);
        }
        LinearGains {
            k,
            k_velocity: x[2 * n],
        }
    }

    /// The 7 numbers `learning.csv` writes: K row-major (2 × 3), then k_velocity.
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.k.iter().flatten().copied().collect();
        v.push(self.k_velocity);
        v
    }

    /// Step 1's feedback K [e1, e2, sin e3]ᵀ, with `sin_e3` as the nominal law computes it.
    pub fn step1_feedback(&self, e1: f64, e2: f64, sin_e3: f64) -> Vector2<f64> {
        let row = |r: &[f64; 3]| r[0] * e1 + r[1] * e2 + r[2] * sin_e3;
        Vector2::new(row(&self.k[0]), row(&self.k[1]))
    }

    /// ‖K − K'‖_F / ‖K'‖_F: the distance of this step-1 gain to `other`'s.
    pub fn k_distance(&self, other: &LinearGains) -> f64 {
        let (mut d, mut n) = (0.0, 0.0);
        for (a, b) in self.k.iter().flatten().zip(other.k.iter().flatten()) {
            d += (a - b) * (a - b);
            n += b * b;
        }
        (d / n.max(f64::MIN_POSITIVE)).sqrt()
    }

    /// All finite and k_velocity > 0.
    pub fn check(&self) -> Result<(), String> {
        if !self.k.iter().flatten().all(|x| x.is_finite()) {
            return Err("gains.k has a non-finite entry".into());
        }
        if !(self.k_velocity.is_finite() && self.k_velocity > 0.0) {
            return Err(format!(
                "gains.k_velocity = {}: must be greater than 0",
                self.k_velocity
            ));
        }
        Ok(())
    }

    /// The cascade linearised at ζ = 0 (`model`: the robot's at a reference of constant
    /// (v_r, ω_r), the joint errors' exactly) with an exact identifier and α̂':
    /// ζ1' = (A − BK)ζ1 + Bζ2, ζ2' = −k_velocity ζ2 is Hurwitz. The barrier's terms are left
    /// out (their linear part adds damping, (λ/Rκ²)·BᵀJᵀJ).
    pub fn is_hurwitz(&self, model: &lqr::Step1Model) -> bool {
        let (a, b, n) = (&model.a, &model.b, model.n);
        let mut m = DMatrix::<f64>::zeros(n + 2, n + 2);
        for i in 0..n {
            for j in 0..n {
                let bk: f64 = (0..2).map(|l| b[(i, l)] * self.k[l][j]).sum();
                m[(i, j)] = a[(i, j)] - bk;
            }
            for l in 0..2 {
                m[(i, n + l)] = b[(i, l)];
            }
        }
        m[(n, n)] = -self.k_velocity;
        m[(n + 1, n + 1)] = -self.k_velocity;
        lqr::is_hurwitz(&m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nominal_gains_are_hurwitz_and_a_wrong_signed_heading_gain_is_not() {
        let n = crate::config::Scenario::paper().nominal;
        let robot = lqr::Step1Model::of(crate::config::ErrorModel::RobotFrame, 0.5, 0.2)
            .expect("robot frame");
        let g = LinearGains::nominal(&n, 0.5);
        assert_eq!(g.k, [[2.0, 0.0, 0.0], [0.0, 2.0, 2.0]]);
        assert_eq!(LinearGains::nominal_of(&robot, &n, 0.5), g);
        assert!(g.is_hurwitz(&robot));
        assert_eq!(g.searched(3), g.to_vec());
        assert_eq!(LinearGains::from_searched(&g.searched(3), 3), g);
        let mut bad = g;
        bad.k[1][2] = -2.0; // trace(A − BK) = 0: not all eigenvalues in the left half-plane
        assert!(!bad.is_hurwitz(&robot));
        let mut slow = g;
        slow.k_velocity = -1.0;
        assert!(!slow.is_hurwitz(&robot));
        assert!(slow.check().is_err());
    }

    #[test]
    fn the_joint_models_nominal_gains_are_k_times_the_identity_and_hurwitz() {
        let joint = lqr::Step1Model::of(crate::config::ErrorModel::Joint, 0.0, 0.0).expect("joint");
        let n = crate::config::Scenario::paper().nominal;
        let g = LinearGains::nominal_of(&joint, &n, 0.0);
        let k = n.k_look_ahead;
        assert_eq!(g.k, [[k, 0.0, 0.0], [0.0, k, 0.0]]);
        assert_eq!(g.searched(2), vec![k, 0.0, 0.0, k, n.k_velocity]);
        assert_eq!(LinearGains::from_searched(&g.searched(2), 2), g);
        assert!(g.is_hurwitz(&joint));
        // A cross gain that turns one joint's feedback around: K = [[2, 3], [3, 2]] has the
        // eigenvalue −1, so A − BK = −K is not Hurwitz.
        let mut bad = g;
        bad.k = [[2.0, 3.0, 0.0], [3.0, 2.0, 0.0]];
        assert!(!bad.is_hurwitz(&joint));
    }
}
