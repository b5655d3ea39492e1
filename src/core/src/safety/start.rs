//! Admissible starts (Assumption 3): initial poses drawn uniformly inside a fraction of the
//! initial tube κ1(0), in robot-frame error space (e1, e2, e3) around the first task's
//! reference pose at t = 0, heading error included (the arm: in joint-error space around
//! q_r(0)). A safety claim is only as good as the
//! set of starts it holds from.

use crate::config::{PlantKind, Scenario};
use crate::math::portable;
use crate::reference::TaskSchedule;
use crate::safety::barrier::TubeGenerator;
use rand::{Rng, RngExt};

/// A pose q0 = [x, y, ψ] whose robot-frame error e = Rot(ψ)ᵀ(q_r − q) (eq. 33) is uniform in
/// the ball ‖e‖ ≤ `fraction` · κ1(0) (rejection from the cube; `fraction` in (0, 1)).
pub fn random_admissible_pose(scenario: &Scenario, fraction: f64, rng: &mut impl Rng) -> [f64; 3] {
    let r = TaskSchedule::of(scenario).pose(0.0);
    let radius = fraction * TubeGenerator::from(&scenario.constraints.tube1).kappa(0.0);
    if scenario.plant.kind == PlantKind::Arm {
        // The arm's joint errors q − q_r uniform in the disc ‖·‖ ≤ radius (ζ1, issue 23).
        let e = loop {
            let e: [f64; 2] = std::array::from_fn(|_| rng.random_range(-1.0..=1.0));
            if e[0] * e[0] + e[1] * e[1] <= 1.0 {
                break e.map(|x| x * radius);
            }
        };
        return [r.jet.p.x + e[0], r.jet.p.y + e[1], 0.0];
    }
    let e = loop {
        let e: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..=1.0));
        if e.iter().map(|x| x * x).sum::<f64>() <= 1.0 {
            break e.map(|x| x * radius);
        }
    };
    // ψ = ψ_r − e3; [x, y] = p_r − Rot(ψ) [e1, e2].
    let psi = r.psi - e[2];
    let (s, c) = portable::sin_cos(psi);
    [
        r.jet.p.x - (c * e[0] - s * e[1]),
        r.jet.p.y - (s * e[0] + c * e[1]),
        psi,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ErrorModel, Scenario};
    use crate::controller::NominalLaw;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn starts_lie_inside_the_fraction_of_the_initial_tube_and_validate() {
        let mut s = Scenario::paper();
        s.method.error_model = ErrorModel::RobotFrame;
        let law = NominalLaw::of(&s);
        let r = TaskSchedule::new(
            s.tasks.iter().map(|t| t.reference.clone()).collect(),
            &s.schedule,
        )
        .pose(0.0);
        let k0 = TubeGenerator::from(&s.constraints.tube1).kappa(0.0);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut largest: f64 = 0.0;
        for _ in 0..200 {
            let q = random_admissible_pose(&s, 0.9, &mut rng);
            let e = law.step1(&nalgebra::Vector3::new(q[0], q[1], q[2]), &r).e;
            assert!(e.norm() <= 0.9 * k0 + 1e-12, "{e:?}");
            largest = largest.max(e.norm() / k0);
            s.initial_pose = q;
            assert!(s.check().is_ok(), "{q:?}");
        }
        assert!(largest > 0.8, "the samples fill the ball: {largest}");
    }
}
