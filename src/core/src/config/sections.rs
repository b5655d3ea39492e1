//! The scenario's physical sections: the plant, the constraint tubes, the tasks with their
//! references, and the schedule; each with its `validate` beside it.

use super::validate::{Validator, err};
use serde::{Deserialize, Serialize};

/// The plant's dynamics (unknown to the controller): the differential-drive robot (METHOD.md
/// 2.1, the default) or the two-link arm (`kind = "arm"` with `[plant.arm]`). `friction` and
/// `disturbance` act on x2 of either (wheel velocities ν or joint rates q').
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// Which plant: "robot" (absent) or "arm".
    #[serde(default, skip_serializing_if = "PlantKind::is_robot")]
    pub kind: PlantKind,
    /// m (kg), robot only (absent for the arm).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mass: f64,
    /// I (kg m²), robot only.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub inertia: f64,
    /// R: half the axle (m), robot only.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub half_axle: f64,
    /// r: wheel radius (m), robot only.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wheel_radius: f64,
    pub friction: Friction,
    pub disturbance: Disturbance,
    /// The arm's links, gravity and payload (`kind = "arm"` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm: Option<Arm>,
}

/// Serde's skip test for the robot's scalars, absent for the arm (a robot's are positive).
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The plants a scenario can name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// The differential-drive mobile robot (eq. 32).
    #[default]
    Robot,
    /// The two-link planar arm M(q)q'' + C(q, q')q' + G(q) + F(q') = τ.
    Arm,
}

impl PlantKind {
    pub fn is_robot(&self) -> bool {
        *self == PlantKind::Robot
    }
    /// Whether step 1's error model `m` is one of this plant's (robot_frame and look_ahead the
    /// robot's, joint the arm's).
    pub fn takes(self, m: super::ErrorModel) -> bool {
        (self == PlantKind::Arm) == (m == super::ErrorModel::Joint)
    }
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Robot => "robot",
            PlantKind::Arm => "arm",
        }
    }
}

/// How a link's mass is distributed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassDistribution {
    /// A point mass at the link's far end (l_c = l, I = 0).
    Point,
    /// A uniform rod (l_c = l/2, I = m l²/12).
    Uniform,
}

/// The two-link planar arm: q = [q1, q2] from the x axis and relative, gravity along −y.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    /// l1, l2 (m).
    pub lengths: [f64; 2],
    /// m1, m2 (kg).
    pub masses: [f64; 2],
    pub mass_distribution: MassDistribution,
    /// g (m/s²): 9.81 in a vertical plane, 0 in a horizontal one.
    pub gravity: f64,
    /// A point mass at the tip (kg).
    pub payload: f64,
    /// The inverse kinematics' elbow: +1 elbow up (q2 > 0), −1 elbow down.
    pub elbow: f64,
}

/// F_v = c_v v + k_v tanh(s v), F_ω = c_ω ω + k_ω tanh(s ω).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// [c_v (N s/m), c_ω (N m s)].
    pub viscous: [f64; 2],
    /// [k_v (N), k_ω (N m)].
    pub coulomb: [f64; 2],
    /// s (s/m): sharpness of the Coulomb tanh.
    pub sharpness: f64,
}

/// Bounded disturbance added to ν': amplitude ⊙ sin(2π frequency t + phase).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// [m/s², rad/s²].
    pub amplitude: [f64; 2],
    /// Hz.
    pub frequency: [f64; 2],
    /// rad.
    pub phase: [f64; 2],
}

/// The two constraint tubes and the barrier's behaviour on the wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constraints {
    pub tube1: Tube,
    pub tube2: Tube,
    /// On or past the wall the barrier is evaluated at ‖ζ‖ = clamp_ratio · κ.
    pub clamp_ratio: f64,
}

/// κ(t) = (initial − final) e^(−rate t) + final: the generator κ' = −rate (κ − final).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tube {
    pub initial: f64,
    pub r#final: f64,
    pub rate: f64,
}

/// One task: a reference and optional plant changes while it runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    pub name: String,
    pub reference: ReferenceSpec,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantChange>,
}

/// Plant changes a task brings (a robot's mass and inertia, an arm's payload, other friction, a
/// disturbance).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantChange {
    /// The arm's tip payload (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<Friction>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<Disturbance>,
}

/// An analytic reference path; position and its first three derivatives are exact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// c + ρ(t)[cos θ, sin θ], θ = angular_rate t + phase; ρ = radius (+ optional weave).
    Circle {
        center: [f64; 2],
        radius: f64,
        angular_rate: f64,
        phase: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        weave: Option<Weave>,
    },
    /// Figure eight (Gerono): c + [a sin θ, (a/2) sin 2θ], θ = angular_rate t + phase.
    Lemniscate {
        center: [f64; 2],
        amplitude: f64,
        angular_rate: f64,
        phase: f64,
    },
    /// Along `heading` at `speed`, with a lateral sin of `amplitude` and `wavelength` (m).
    Sinusoid {
        start: [f64; 2],
        heading: f64,
        speed: f64,
        amplitude: f64,
        wavelength: f64,
    },
    /// start + speed t [cos heading, sin heading].
    Line {
        start: [f64; 2],
        heading: f64,
        speed: f64,
    },
}

/// Radial weave amplitude sin³(2π (t − start)/period) on [start, start + period], C² at both ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weave {
    pub amplitude: f64,
    pub start: f64,
    pub period: f64,
}

/// Which task runs when; every switch is joined by a C² blend of `blend` seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    pub blend: f64,
    pub segments: Vec<ScheduleSegment>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleSegment {
    pub task: usize,
    pub start: f64,
    pub end: f64,
}

impl Plant {
    /// Every physical constant of its kind positive (none of the other kind's given), friction
    /// and disturbance well-formed.
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        let robot = [
            ("mass", self.mass),
            ("inertia", self.inertia),
            ("half_axle", self.half_axle),
            ("wheel_radius", self.wheel_radius),
        ];
        match (self.kind, &self.arm) {
            (PlantKind::Robot, None) => {
                for (name, x) in robot {
                    v.pos(&format!("{f}.{name}"), x);
                }
            }
            (PlantKind::Robot, Some(_)) => v.fail(err(
                &format!("{f}.arm"),
                "{ .. }",
                "only for kind = \"arm\"",
            )),
            (PlantKind::Arm, None) => v.fail(err(
                &format!("{f}.kind"),
                "\"arm\"",
                "needs the [plant.arm] table",
            )),
            (PlantKind::Arm, Some(arm)) => {
                for (name, x) in robot {
                    if x != 0.0 {
                        v.fail(err(
                            &format!("{f}.{name}"),
                            x,
                            "is not a parameter of kind = \"arm\"",
                        ));
                    }
                }
                arm.validate(v, &format!("{f}.arm"));
            }
        }
        self.friction.validate(v, &format!("{f}.friction"));
        self.disturbance.validate(v, &format!("{f}.disturbance"));
    }
}

/// The longest link and the heaviest mass or payload an arm may have (m, kg).
pub const MAX_ARM_LENGTH: f64 = 100.0;
pub const MAX_ARM_MASS: f64 = 1e4;

impl Arm {
    /// Positive lengths and masses (bounded), a finite non-negative g and payload, elbow ±1.
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        for i in 0..2 {
            v.pos_at_most(
                &format!("{f}.lengths[{i}]"),
                self.lengths[i],
                MAX_ARM_LENGTH,
            );
            v.pos_at_most(&format!("{f}.masses[{i}]"), self.masses[i], MAX_ARM_MASS);
        }
        v.nonneg(&format!("{f}.gravity"), self.gravity);
        Arm::validate_payload(v, &format!("{f}.payload"), self.payload);
        if self.elbow != 1.0 && self.elbow != -1.0 {
            v.fail(err(
                &format!("{f}.elbow"),
                self.elbow,
                "must be 1 (elbow up) or -1 (elbow down)",
            ));
        }
    }

    /// A payload: non-negative and at most [`MAX_ARM_MASS`].
    pub(crate) fn validate_payload(v: &mut Validator, f: &str, m: f64) {
        v.nonneg(f, m);
        if m.is_finite() && m > MAX_ARM_MASS {
            v.fail(err(f, m, &format!("must be at most {MAX_ARM_MASS:e}")));
        }
    }
}

impl Friction {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        for i in 0..2 {
            v.nonneg(&format!("{f}.viscous[{i}]"), self.viscous[i]);
            v.nonneg(&format!("{f}.coulomb[{i}]"), self.coulomb[i]);
        }
        v.pos(&format!("{f}.sharpness"), self.sharpness);
    }
}

impl Disturbance {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        for i in 0..2 {
            v.nonneg(&format!("{f}.amplitude[{i}]"), self.amplitude[i]);
            v.nonneg(&format!("{f}.frequency[{i}]"), self.frequency[i]);
            v.finite(&format!("{f}.phase[{i}]"), self.phase[i]);
        }
    }
}

impl Constraints {
    /// Both tubes, and the clamp ratio strictly inside (0, 1).
    pub(crate) fn validate(&self, v: &mut Validator) {
        self.tube1.validate(v, "constraints.tube1");
        self.tube2.validate(v, "constraints.tube2");
        let c = self.clamp_ratio;
        v.finite("constraints.clamp_ratio", c);
        if !(c > 0.0 && c < 1.0) {
            v.fail(err("constraints.clamp_ratio", c, "must be in (0, 1)"));
        }
    }
}

impl Tube {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        v.pos(&format!("{f}.initial"), self.initial);
        v.pos(&format!("{f}.final"), self.r#final);
        v.nonneg(&format!("{f}.rate"), self.rate);
    }
}

impl Task {
    pub(crate) fn validate(&self, v: &mut Validator, f: &str, kind: PlantKind) {
        self.reference.validate(v, &format!("{f}.reference"));
        if let Some(pc) = &self.plant {
            pc.validate_for(v, &format!("{f}.plant"), kind);
        }
    }
}

impl PlantChange {
    /// The changes `kind` has (an arm's payload, a robot's mass and inertia), each valid.
    pub(crate) fn validate_for(&self, v: &mut Validator, f: &str, kind: PlantKind) {
        let (theirs, mine) = match kind {
            PlantKind::Robot => (self.payload.map(|m| ("payload", m)), None),
            PlantKind::Arm => (
                self.mass
                    .map(|m| ("mass", m))
                    .or(self.inertia.map(|m| ("inertia", m))),
                self.payload,
            ),
        };
        if let Some((name, x)) = theirs {
            v.fail(err(
                &format!("{f}.{name}"),
                x,
                &format!("is not a change of plant kind = \"{}\"", kind.name()),
            ));
        }
        if let Some(m) = mine {
            Arm::validate_payload(v, &format!("{f}.payload"), m);
        }
        self.validate(v, f);
    }

    fn validate(&self, v: &mut Validator, f: &str) {
        if let Some(m) = self.mass {
            v.pos(&format!("{f}.mass"), m);
        }
        if let Some(m) = self.inertia {
            v.pos(&format!("{f}.inertia"), m);
        }
        if let Some(fr) = &self.friction {
            fr.validate(v, &format!("{f}.friction"));
        }
        if let Some(d) = &self.disturbance {
            d.validate(v, &format!("{f}.disturbance"));
        }
    }
}

impl Schedule {
    /// Segments name existing tasks, follow each other without gaps and cover the run.
    pub(crate) fn validate(&self, v: &mut Validator, tasks: usize, duration: f64) {
        v.nonneg("schedule.blend", self.blend);
        if self.segments.is_empty() {
            v.fail(err(
                "schedule.segments",
                "[]",
                "at least one segment is needed",
            ));
        }
        let mut prev_end = 0.0;
        for (i, s) in self.segments.iter().enumerate() {
            let f = format!("schedule.segments[{i}]");
            v.finite(&format!("{f}.start"), s.start);
            v.finite(&format!("{f}.end"), s.end);
            if s.task >= tasks {
                v.fail(err(
                    &format!("{f}.task"),
                    s.task,
                    &format!("must name a task 0..{tasks}"),
                ));
            }
            if (s.start - prev_end).abs() > 1e-9 {
                v.fail(err(
                    &format!("{f}.start"),
                    s.start,
                    &format!("must equal the previous segment's end ({prev_end})"),
                ));
            }
            if s.end <= s.start {
                v.fail(err(&format!("{f}.end"), s.end, "must be after its start"));
            }
            prev_end = s.end;
        }
        if prev_end + 1e-9 < duration {
            v.fail(err(
                "duration",
                duration,
                &format!("the schedule ends at {prev_end}; segments must cover the run"),
            ));
        }
    }
}
