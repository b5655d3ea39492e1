//! The two-link arm's kinematics (issue 23): forward kinematics, Jacobian and the inverse on one
//! elbow ([`ArmKinematics`]), the joint jet of a tip path (the arm's joint references q_r(t) and
//! their derivatives by inverse kinematics, METHOD.md 1.2 for the arm), and the reach check of a
//! scenario's tip paths ([`check_reach`]).

use super::{Jet, eval};
use crate::config::{Arm, Plant, PlantKind, ReferenceSpec, Scenario};
use crate::math::portable;
use nalgebra::{Matrix2, Vector2};

/// The least reach margin ([`ArmKinematics::reach_margin`]) an arm's task path may come to: the
/// inverse kinematics' q_r' = J⁻¹p' grows without bound at the stretched or folded arm.
pub const MIN_REACH_MARGIN: f64 = 0.01;

/// For an arm, every task's tip path is inside its reach with [`MIN_REACH_MARGIN`] over the
/// run (sampled every 10 ms on [0, duration]; a blend of two reachable paths is not checked);
/// nothing to check for the robot. Called by `Scenario::check`.
pub fn check_reach(s: &Scenario) -> Result<(), crate::config::ScenarioError> {
    let Some(kin) = ArmKinematics::of_plant(&s.plant) else {
        return Ok(());
    };
    let samples = (s.duration / 0.01).ceil().clamp(1.0, 1e7) as u64;
    for (k, task) in s.tasks.iter().enumerate() {
        for i in 0..=samples {
            let t = s.duration * i as f64 / samples as f64;
            let p = eval(&task.reference, t).p;
            let margin = kin.reach_margin(&p);
            if margin.is_nan() || margin < MIN_REACH_MARGIN {
                return Err(crate::config::ScenarioError(format!(
                    "field `tasks[{k}].reference` = {} at {:?}: the tip path reaches [{:.4}, {:.4}] at t = {t:.2} s, {:.4} m from the base, out of the arm's reach {:.4} to {:.4} m (margin {margin:.4} < {MIN_REACH_MARGIN})",
                    ReferenceSpec::KINDS[task.reference.kind()],
                    task.reference.anchor(),
                    p.x,
                    p.y,
                    p.norm(),
                    (kin.l1 - kin.l2).abs(),
                    kin.l1 + kin.l2,
                )));
            }
        }
    }
    Ok(())
}

/// The tip's kinematics: p = [l1 c1 + l2 c12, l1 s1 + l2 s12], with the inverse on one elbow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmKinematics {
    pub l1: f64,
    pub l2: f64,
    /// +1: q2 ≥ 0 (elbow up), −1: q2 ≤ 0.
    pub elbow: f64,
}

impl ArmKinematics {
    /// The kinematics of a scenario's plant when it is the two-link arm (`None`: the robot).
    pub fn of_plant(plant: &Plant) -> Option<ArmKinematics> {
        plant
            .arm
            .as_ref()
            .filter(|_| plant.kind == PlantKind::Arm)
            .map(ArmKinematics::of)
    }

    pub fn of(arm: &Arm) -> ArmKinematics {
        ArmKinematics {
            l1: arm.lengths[0],
            l2: arm.lengths[1],
            elbow: arm.elbow,
        }
    }

    /// The tip position at q.
    pub fn tip(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let (s1, c1) = portable::sin_cos(q.x);
        let (s12, c12) = portable::sin_cos(q.x + q.y);
        Vector2::new(self.l1 * c1 + self.l2 * c12, self.l1 * s1 + self.l2 * s12)
    }

    /// The Jacobian ∂p/∂q.
    pub fn jacobian(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let (s1, c1) = portable::sin_cos(q.x);
        let (s12, c12) = portable::sin_cos(q.x + q.y);
        Matrix2::new(
            -self.l1 * s1 - self.l2 * s12,
            -self.l2 * s12,
            self.l1 * c1 + self.l2 * c12,
            self.l2 * c12,
        )
    }

    /// The elbow's position (the end of link 1) at joint angle q1.
    pub fn elbow(&self, q1: f64) -> Vector2<f64> {
        let (s1, c1) = portable::sin_cos(q1);
        Vector2::new(self.l1 * c1, self.l1 * s1)
    }

    /// The joint angles of the arm whose link 1 is at `q1` and whose tip is at `tip` (a trace
    /// sample's q1 and tip position): q2 = atan2 of the tip seen from the elbow − q1, wrapped
    /// to (−π, π]. Exact for any elbow branch (no inverse kinematics choice).
    pub fn joints(&self, q1: f64, tip: &Vector2<f64>) -> Vector2<f64> {
        let d = tip - self.elbow(q1);
        let mut q2 = libm::atan2(d.y, d.x) - q1;
        let tau = std::f64::consts::TAU;
        q2 -= tau * ((q2 + std::f64::consts::PI) / tau).floor();
        if q2 <= -std::f64::consts::PI {
            q2 += tau;
        }
        Vector2::new(q1, q2)
    }

    /// The joint step dq = J(q)⁻¹ d that moves the tip by `d` to first order (a push on the
    /// tip mapped to the joint angles); `None` at the singular stretched or folded arm.
    pub fn joint_step(&self, q: &Vector2<f64>, d: &Vector2<f64>) -> Option<Vector2<f64>> {
        let j = self.jacobian(q);
        if j.determinant().abs() < 1e-9 * (self.l1 * self.l2) {
            return None;
        }
        j.try_inverse().map(|ji| ji * d)
    }

    /// How far `p` is inside the workspace annulus |l1 − l2| ≤ ‖p‖ ≤ l1 + l2, as the margin
    /// of cos q2 from ±1 (negative: out of reach; near 0: near the singular stretched or folded
    /// arm).
    pub fn reach_margin(&self, p: &Vector2<f64>) -> f64 {
        1.0 - self.cos_q2(p).abs()
    }

    fn cos_q2(&self, p: &Vector2<f64>) -> f64 {
        (p.norm_squared() - self.l1 * self.l1 - self.l2 * self.l2) / (2.0 * self.l1 * self.l2)
    }

    /// q with tip(q) = p on this elbow (p inside the workspace).
    pub fn inverse(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let c2 = self.cos_q2(p).clamp(-1.0, 1.0);
        let s2 = self.elbow * (1.0 - c2 * c2).sqrt();
        let q2 = libm::atan2(s2, c2);
        let q1 = libm::atan2(p.y, p.x) - libm::atan2(self.l2 * s2, self.l1 + self.l2 * c2);
        Vector2::new(q1, q2)
    }

    /// The joint jet [q_r, q_r', q_r'', q_r'''] of the tip path's jet: q' = J⁻¹p',
    /// q'' = J⁻¹(p'' − J'q'), q''' = J⁻¹(p''' − 2J'q'' − J''q') (C² where the path is, away
    /// from the singular arm).
    pub fn joint_jet(&self, p: &Jet) -> Jet {
        let q = self.inverse(&p.p);
        let (s1, c1) = portable::sin_cos(q.x);
        let (s12, c12) = portable::sin_cos(q.x + q.y);
        let (l1, l2) = (self.l1, self.l2);
        let j = Matrix2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12);
        let ji = j.try_inverse().unwrap_or_else(Matrix2::zeros);
        let dq = ji * p.dp;
        let w12 = dq.x + dq.y;
        let jd = Matrix2::new(
            -l1 * c1 * dq.x - l2 * c12 * w12,
            -l2 * c12 * w12,
            -l1 * s1 * dq.x - l2 * s12 * w12,
            -l2 * s12 * w12,
        );
        let ddq = ji * (p.ddp - jd * dq);
        let a12 = ddq.x + ddq.y;
        let jdd = Matrix2::new(
            l1 * s1 * dq.x * dq.x - l1 * c1 * ddq.x + l2 * s12 * w12 * w12 - l2 * c12 * a12,
            l2 * s12 * w12 * w12 - l2 * c12 * a12,
            -l1 * c1 * dq.x * dq.x - l1 * s1 * ddq.x - l2 * c12 * w12 * w12 - l2 * s12 * a12,
            -l2 * c12 * w12 * w12 - l2 * s12 * a12,
        );
        let dddq = ji * (p.dddp - jd * ddq * 2.0 - jdd * dq);
        Jet {
            p: q,
            dp: dq,
            ddp: ddq,
            dddp: dddq,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `joints` recovers q from q1 and the tip on both elbows (q2 wrapped), `elbow` is link
    /// 1's end, and `joint_step` moves the tip by the asked displacement to first order.
    #[test]
    fn arm_joints_from_the_tip_and_the_joint_step() {
        let k = ArmKinematics {
            l1: 1.0,
            l2: 0.8,
            elbow: 1.0,
        };
        for &(q1, q2) in &[(0.3, 1.1), (-2.0, -0.7), (7.1, 2.9), (1.0, -3.0)] {
            let q = Vector2::new(q1, q2);
            let got = k.joints(q1, &k.tip(&q));
            assert_eq!(got.x, q1);
            assert!((got.y - q2).abs() < 1e-12, "{got} vs {q}");
            let e = k.elbow(q1);
            assert!((e - Vector2::new(q1.cos(), q1.sin())).norm() < 1e-12);
            assert!(((k.tip(&q) - e).norm() - 0.8).abs() < 1e-12);
            let d = Vector2::new(1e-6, -2e-6);
            let dq = k.joint_step(&q, &d).expect("not singular");
            assert!((k.jacobian(&q) * dq - d).norm() < 1e-15);
            assert!((k.tip(&(q + dq)) - k.tip(&q) - d).norm() < 1e-10);
        }
        assert_eq!(
            k.joint_step(&Vector2::new(0.4, 0.0), &Vector2::new(0.1, 0.0)),
            None,
            "the stretched arm is singular"
        );
    }
}
