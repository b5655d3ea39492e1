//! The strict-feedback plant (eq. 1) behind one interface, [`Plant`], that the simulation and
//! the metrics use and no controller names: the differential-drive mobile robot (`robot`, eq. 32,
//! METHOD.md 2.1) and the two-link planar arm (`arm`, M(q)q'' + C q' + G + F = τ).
//!
//! Dimensions: x1 has at most [`X1_MAX`] entries (the robot's pose [x, y, ψ]; the arm's q = [q1,
//! q2] with a third entry kept 0), x2 and u have [`X2`] (ν and wheel torques; q' and joint
//! torques). The fixed sizes keep the robot's numeric path the same operations as before.
//! What each plant supplies beyond its f and g: the step-1 error model its scenario must use
//! (`config::PlantKind::takes`), the identifier's input ([`Plant::identifier_input`]), the
//! reference torque of the metrics and what a trace sample records of its pose.

pub mod arm;
pub mod robot;

pub use arm::TwoLinkArm;
pub use robot::{MobileRobot, RobotParams};

use crate::config::{self, PlantKind};
use crate::reference::RefPose;
use nalgebra::{Matrix2, Matrix3x2, Vector2, Vector3};

/// The most entries x1 has (the robot's pose).
pub const X1_MAX: usize = 3;
/// The entries of x2 and of the input u, for both plants.
pub const X2: usize = 2;
/// The most inputs the identifier's features read (the arm's [q, q']).
pub const IDENTIFIER_INPUT_MAX: usize = 4;

/// ẋ1 = f1(x1) + g1(x1) x2, ẋ2 = f2(x̄2) + g2(x̄2) u (eq. 1). Only the simulator knows f and g.
pub trait StrictFeedbackPlant {
    /// x1 (first `n1` entries).
    fn x1(&self) -> Vector3<f64>;
    /// x2.
    fn x2(&self) -> Vector2<f64>;
    /// f1(x1) (zero for both plants: x1' = g1 x2).
    fn f1(&self) -> Vector3<f64>;
    /// g1(x1).
    fn g1(&self) -> Matrix3x2<f64>;
    /// f2(x̄2, t) at the plant's x1 and the given x2.
    fn f2(&self, x2: &Vector2<f64>, t: f64) -> Vector2<f64>;
    /// g2(x̄2).
    fn g2(&self) -> Matrix2<f64>;
    /// Advance by dt with u held constant (classic RK4).
    fn step(&mut self, u: &Vector2<f64>, t: f64, dt: f64);
}

/// The plant of a run.
#[derive(Clone, Debug, PartialEq)]
pub enum Plant {
    Robot(MobileRobot),
    Arm(TwoLinkArm),
}

/// What a trace sample records of the plant's configuration: the robot's pose, or the arm's
/// tip position with q1 as the "heading" (eq. 32's x, y, ψ fields of `run::trace::Sample`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub psi: f64,
}

impl Plant {
    /// The plant `spec` names with the task change `change` applied, at x1, x2.
    pub fn new(
        spec: &config::Plant,
        change: Option<&config::PlantChange>,
        x1: Vector3<f64>,
        x2: Vector2<f64>,
    ) -> Plant {
        let params = config::Plant::with_change(spec, change);
        match params.arm.clone() {
            Some(arm) if params.kind == PlantKind::Arm => Plant::Arm(TwoLinkArm {
                q: Vector2::new(x1.x, x1.y),
                dq: x2,
                params: arm,
                friction: params.friction,
                disturbance: params.disturbance,
            }),
            _ => Plant::Robot(MobileRobot {
                params,
                q: x1,
                nu: x2,
            }),
        }
    }

    /// Take a task's changes to the scenario's plant `spec`; the state is kept.
    pub fn change(&mut self, spec: &config::Plant, change: Option<&config::PlantChange>) {
        *self = Plant::new(spec, change, self.x1(), self.x2());
    }

    /// The number of entries of x1.
    pub fn n1(&self) -> usize {
        match self {
            Plant::Robot(_) => 3,
            Plant::Arm(_) => 2,
        }
    }

    /// x1 (padded to [`X1_MAX`]).
    #[inline(always)]
    pub fn x1(&self) -> Vector3<f64> {
        match self {
            Plant::Robot(r) => r.q,
            Plant::Arm(a) => Vector3::new(a.q.x, a.q.y, 0.0),
        }
    }

    /// x2.
    #[inline(always)]
    pub fn x2(&self) -> Vector2<f64> {
        match self {
            Plant::Robot(r) => r.nu,
            Plant::Arm(a) => a.dq,
        }
    }

    /// Set x2 (ν(0) = α̂(0), METHOD.md 1.9).
    pub fn set_x2(&mut self, x2: Vector2<f64>) {
        match self {
            Plant::Robot(r) => r.nu = x2,
            Plant::Arm(a) => a.dq = x2,
        }
    }

    /// Move x1's first two entries by `d` (a live push: the robot's position, the arm's joint
    /// angles).
    pub fn push(&mut self, d: [f64; 2]) {
        match self {
            Plant::Robot(r) => {
                r.q.x += d[0];
                r.q.y += d[1];
            }
            Plant::Arm(a) => {
                a.q.x += d[0];
                a.q.y += d[1];
            }
        }
    }

    /// The identifier's input (first `n` entries) at measured x1, x2: ν for the robot (its f2
    /// and g2 depend on ν only), [q, q'] for the arm (M, C, G depend on q).
    #[inline(always)]
    pub fn identifier_input(
        kind: PlantKind,
        x1: &Vector3<f64>,
        x2: &Vector2<f64>,
    ) -> [f64; IDENTIFIER_INPUT_MAX] {
        match kind {
            PlantKind::Robot => [x2.x, x2.y, 0.0, 0.0],
            PlantKind::Arm => [x1.x, x1.y, x2.x, x2.y],
        }
    }

    /// The number of identifier inputs of `kind`.
    pub fn identifier_inputs(kind: PlantKind) -> usize {
        match kind {
            PlantKind::Robot => 2,
            PlantKind::Arm => 4,
        }
    }

    /// The true g2 in force (for showing ĝ against g; no controller reads it).
    pub fn g2(&self) -> Matrix2<f64> {
        match self {
            Plant::Robot(r) => r.g2(),
            Plant::Arm(a) => a.g2(),
        }
    }

    /// Advance by dt with u held (RK4).
    #[inline(always)]
    pub fn step(&mut self, u: &Vector2<f64>, t: f64, dt: f64) {
        match self {
            Plant::Robot(r) => r.step(u, t, dt),
            Plant::Arm(a) => a.step(u, t, dt),
        }
    }

    /// The input that makes the plant follow the reference exactly (used by the metrics only):
    /// the robot's B⁻¹(M ν_r' + F(ν_r)), the arm's M(q_r)q_r'' + C q_r' + G(q_r) + F(q_r').
    #[inline(always)]
    pub fn reference_input(&self, r: &RefPose) -> Vector2<f64> {
        match self {
            Plant::Robot(p) => p
                .params
                .reference_torque(&Vector2::new(r.v, r.omega), &Vector2::new(r.dv, r.domega)),
            Plant::Arm(a) => a.inverse_dynamics(&r.jet.p, &r.jet.dp, &r.jet.ddp),
        }
    }

    /// The configuration a trace sample records, and the same of the reference `r`.
    pub fn pose(&self, r: &RefPose, psi_ref_robot: f64) -> (Pose, Pose) {
        match self {
            Plant::Robot(p) => (
                Pose {
                    x: p.q.x,
                    y: p.q.y,
                    psi: p.q.z,
                },
                Pose {
                    x: r.jet.p.x,
                    y: r.jet.p.y,
                    psi: psi_ref_robot,
                },
            ),
            Plant::Arm(a) => {
                let k = a.kinematics();
                let (tip, tip_ref) = (k.tip(&a.q), k.tip(&r.jet.p));
                (
                    Pose {
                        x: tip.x,
                        y: tip.y,
                        psi: a.q.x,
                    },
                    Pose {
                        x: tip_ref.x,
                        y: tip_ref.y,
                        psi: r.jet.p.x,
                    },
                )
            }
        }
    }
}
