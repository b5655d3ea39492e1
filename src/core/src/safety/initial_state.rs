//! The initial-state check (Assumption 3): the run must start strictly inside both tubes,
//! judged with the same nominal law, tube generators and barrier the controller uses.

use crate::config::{Scenario, ScenarioError, err};
use crate::reference::TaskSchedule;
use crate::safety::barrier::{self, TubeGenerator};
use crate::safety::frame::SafeBackstepping;

/// ‖ζ1(0)‖ < κ1(0) around the first task's reference and, when ν(0) is given,
/// ‖ν(0) − α̂(0)‖ < κ2(0) with α̂(0) the admissible start (nominal + safety term).
pub fn check(scenario: &Scenario) -> Result<(), ScenarioError> {
    let schedule = TaskSchedule::of(scenario);
    let r = schedule.pose(0.0);
    let q = nalgebra::Vector3::new(
        scenario.initial_pose[0],
        scenario.initial_pose[1],
        scenario.initial_pose[2],
    );
    let frame = SafeBackstepping::new(scenario);
    let st1 = frame.nominal.step1(&q, &r);
    let k1 = TubeGenerator::from(&scenario.constraints.tube1).kappa(0.0);
    let b1 = barrier::evaluate(st1.z(), k1, scenario.constraints.clamp_ratio);
    if b1.violated {
        return Err(err(
            "initial_pose",
            format!("{:?}", scenario.initial_pose),
            &format!(
                "‖ζ1(0)‖ = {:.4} is outside the tube κ1(0) = {k1:.4} around the first task's reference",
                b1.ratio * k1
            ),
        ));
    }
    if let Some(nu) = scenario.initial_velocity {
        // α̂(0) of the admissible start: nominal + safety (the actor's output is zero).
        let safety = frame
            .step1_barrier(&st1, k1)
            .safety_term(frame.lambda[0], frame.r[0]);
        let alpha = st1.alpha_ff + st1.alpha_fb + safety;
        let z2 = (nalgebra::Vector2::new(nu[0], nu[1]) - alpha).norm();
        let k2 = TubeGenerator::from(&scenario.constraints.tube2).kappa(0.0);
        if z2 >= k2 {
            return Err(err(
                "initial_velocity",
                format!("{nu:?}"),
                &format!("‖ζ2(0)‖ = ‖ν(0) − α̂(0)‖ = {z2:.4} is outside the tube κ2(0) = {k2:.4}"),
            ));
        }
    }
    Ok(())
}
