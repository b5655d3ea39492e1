//! Scenes from a recorded run: the adapter from the simulation's trace and scenario to the
//! pure-data [`Scene`] (the renderer never knows which controller ran). For the two-link arm
//! the adapter computes the kinematics (the core's `ArmKinematics`): the links, the reference
//! pose and the end-effector region the joint tube allows.

use super::scene::{
    ArmPose, ArmRegion, Arrow, Camera, Constraint, Grid, Robot, Scene, TaskMark, Tube,
};
use crate::scenario::{ReferenceSpec, Scenario};
use crate::sim::config::ErrorModel;
use crate::sim::reference::{self, ArmKinematics};
use crate::sim::run::trace::{Sample, Trace};
use glam::{Vec2, vec2};
use nalgebra::Vector2;

/// The path of every task over the whole run, sampled every `step` seconds (world metres).
pub fn task_paths(scenario: &Scenario, step: f64) -> Vec<Vec<Vec2>> {
    let n = (scenario.duration / step).ceil() as usize + 1;
    scenario
        .tasks
        .iter()
        .map(|task| {
            (0..n)
                .map(|i| {
                    let p = reference::eval(&task.reference, i as f64 * step).p;
                    vec2(p.x as f32, p.y as f32)
                })
                .collect()
        })
        .collect()
}

/// Sampling step of the drawn paths (s).
const PATH_STEP: f64 = 0.05;

/// The tube of a path that does not repeat is drawn this far around now (s).
const TUBE_SPAN_S: f64 = 20.0;

/// The period of a reference that repeats (s); `None` for one that does not.
fn period(spec: &ReferenceSpec) -> Option<f64> {
    match spec {
        ReferenceSpec::Circle { angular_rate, .. }
        | ReferenceSpec::Lemniscate { angular_rate, .. }
            if *angular_rate != 0.0 =>
        {
            Some(std::f64::consts::TAU / angular_rate.abs())
        }
        _ => None,
    }
}

/// How a frame draws what the trace does not fix: the robot's size and the magnifier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameView {
    /// Drawn size of the robot relative to its real size (1: the plant's axle 2R).
    pub robot_scale: f32,
    /// A magnifier inset around the robot when the tube is thinner than the drawn robot.
    pub magnifier: bool,
}

impl Default for FrameView {
    fn default() -> Self {
        Self {
            robot_scale: 1.0,
            magnifier: true,
        }
    }
}

/// What stays the same in every frame of a run: paths, camera, switch markers, the robot's
/// size and the error model.
pub struct RunScene {
    paths: Vec<Vec<Vec2>>,
    /// Samples per period of each task's path, if it repeats.
    periods: Vec<Option<usize>>,
    camera: Camera,
    switches: Vec<TaskMark>,
    /// Task switches the markers were made from.
    switch_count: usize,
    /// The plant's half axle R (m): the robot's real drawn size.
    half_axle: f32,
    /// The look-ahead distance d (m) when ζ1 is the look-ahead point's error; `None` for the
    /// robot-frame error (e1, e2, e3) (eq. 33).
    look_ahead: Option<f32>,
    /// The arm's kinematics when the plant is the two-link arm (drawn instead of the robot).
    arm: Option<ArmKinematics>,
}

/// Rings of the arm's allowed region's polar grid (the centre included).
const ARM_REGION_RINGS: usize = 8;
/// Points per ring of the arm's allowed region (the closing point included).
const ARM_REGION_POINTS: usize = 145;

/// The camera's fit of the arm leaves room for the widest allowed region every this many path
/// samples (1 s of path), along this many directions of its boundary.
const ARM_FIT_STRIDE: usize = 20;
const ARM_FIT_DIRECTIONS: usize = 24;

/// World point of a core vector.
fn v2(p: &Vector2<f64>) -> Vec2 {
    vec2(p.x as f32, p.y as f32)
}

/// The arm at joint angles `q`, its base at the origin.
pub fn arm_pose(k: &ArmKinematics, q: &Vector2<f64>) -> ArmPose {
    ArmPose {
        base: Vec2::ZERO,
        elbow: v2(&k.elbow(q.x)),
        tip: v2(&k.tip(q)),
    }
}

/// The arm's joint angles at sample `s` and at its reference: q from q1 (`psi`) and the tip
/// (`x`, `y`), q_r from q_r1 (`psi_ref`) and the reference tip.
pub fn arm_joints(k: &ArmKinematics, s: &Sample) -> (Vector2<f64>, Vector2<f64>) {
    (
        k.joints(s.psi, &Vector2::new(s.x, s.y)),
        k.joints(s.psi_ref, &Vector2::new(s.x_ref, s.y_ref)),
    )
}

/// The end-effector positions ‖q − q_r‖ < κ1 allows: the image of the disk of radius `kappa1`
/// about `q_r` under the forward kinematics, as a polar grid in joint space mapped point by
/// point (the last ring is the image of the boundary circle).
pub fn arm_region(k: &ArmKinematics, q_r: &Vector2<f64>, kappa1: f64, rho: f64) -> ArmRegion {
    let rings = (0..ARM_REGION_RINGS)
        .map(|j| {
            let r = kappa1 * j as f64 / (ARM_REGION_RINGS - 1) as f64;
            (0..ARM_REGION_POINTS)
                .map(|i| {
                    let a = if i + 1 == ARM_REGION_POINTS {
                        0.0
                    } else {
                        std::f64::consts::TAU * i as f64 / (ARM_REGION_POINTS - 1) as f64
                    };
                    v2(&k.tip(&(q_r + Vector2::new(a.cos(), a.sin()) * r)))
                })
                .collect()
        })
        .collect();
    ArmRegion {
        rings,
        rho: rho as f32,
    }
}

impl RunScene {
    /// Fit the camera around every path and the robot's trail.
    pub fn new(scenario: &Scenario, trace: &Trace, aspect: f32) -> RunScene {
        let paths = task_paths(scenario, PATH_STEP);
        let periods = scenario
            .tasks
            .iter()
            .map(|t| period(&t.reference).map(|p| (p / PATH_STEP).round() as usize))
            .collect();
        let mut all: Vec<Vec2> = paths.iter().flatten().copied().collect();
        all.extend(trace.samples.iter().map(|s| vec2(s.x as f32, s.y as f32)));
        let arm = ArmKinematics::of_plant(&scenario.plant);
        let tube = &scenario.constraints.tube1;
        let kappa_max = tube.initial.max(tube.r#final);
        if let Some(k) = &arm {
            // The workspace the arm sweeps: the base and its mount, the elbow along every
            // task's path (inverse kinematics) and along the trail, and room for the widest
            // allowed region (κ1 at t = 0) about the reference pose along the paths, so the
            // first frames' region is not clipped.
            let w = 0.05 * (k.l1 + k.l2) as f32;
            all.extend([
                vec2(-2.6 * w, -2.3 * w),
                vec2(2.6 * w, -2.3 * w),
                Vec2::ZERO,
            ]);
            for path in &paths {
                for (i, p) in path.iter().enumerate() {
                    let q = k.inverse(&Vector2::new(f64::from(p.x), f64::from(p.y)));
                    all.push(v2(&k.elbow(q.x)));
                    if i % ARM_FIT_STRIDE == 0 {
                        all.extend((0..ARM_FIT_DIRECTIONS).map(|j| {
                            let a = std::f64::consts::TAU * j as f64 / ARM_FIT_DIRECTIONS as f64;
                            v2(&k.tip(&(q + Vector2::new(a.cos(), a.sin()) * kappa_max)))
                        }));
                    }
                }
            }
            all.extend(trace.samples.iter().map(|s| v2(&k.elbow(s.psi))));
        }
        let switches = trace
            .task_switches
            .iter()
            .filter_map(|&t| {
                let at = sample_at(trace, t)?;
                // The task switched to: that of the first sample after the switch.
                let after = trace.samples.partition_point(|x| x.t <= t);
                let task = trace.samples.get(after).map_or(at.task, |x| x.task);
                Some(TaskMark {
                    at: vec2(at.x_ref as f32, at.y_ref as f32),
                    t: t as f32,
                    task,
                })
            })
            .collect();
        let half_axle = scenario.plant.half_axle as f32;
        // The fit leaves room for the widest tube (κ1 at t = 0, so the first frame's band is not
        // clipped) and for the robot drawn at its real size.
        let kappa_max = kappa_max as f32;
        let margin = match &arm {
            // κ1 is in rad for the arm: the margin is a share of its reach.
            Some(k) => 0.06 * (k.l1 + k.l2) as f32,
            None => kappa_max.max(1.2 * half_axle) + 0.15,
        };
        let look_ahead = match scenario.method.error_model {
            ErrorModel::RobotFrame | ErrorModel::Joint => None,
            ErrorModel::LookAhead => Some(scenario.method.look_ahead_distance as f32),
        };
        RunScene {
            camera: Camera::fit(&all, margin, aspect),
            paths,
            periods,
            switches,
            switch_count: trace.task_switches.len(),
            half_axle,
            look_ahead,
            arm,
        }
    }

    /// Simulated time the paths cover (s).
    pub fn covers(&self) -> f64 {
        self.paths
            .first()
            .map_or(0.0, |p| (p.len() - 1) as f64 * PATH_STEP)
    }

    /// The task switches of `trace` are the ones the markers show.
    pub fn has_switches_of(&self, trace: &Trace) -> bool {
        self.switch_count == trace.task_switches.len()
    }

    /// The tube's centreline at time `t`: one period of a repeating path around now (each
    /// stretch once, so the translucent band never overlaps itself), else ±10 s around now.
    fn tube_centreline(&self, task: usize, t: f64) -> Vec<Vec2> {
        let path = &self.paths[task];
        let n = path.len();
        if n < 2 {
            return path.clone();
        }
        let whole = self.periods[task];
        let span = whole
            .unwrap_or((TUBE_SPAN_S / PATH_STEP) as usize)
            .clamp(1, n - 1);
        let k = ((t / PATH_STEP).round().max(0.0) as usize).min(n - 1);
        let start = k.saturating_sub(span / 2).min(n - 1 - span);
        let mut line = path[start..=start + span].to_vec();
        // A whole period whose ends meet (to within a few cm: the period is rounded to the
        // sampling step) is a closed loop.
        if whole == Some(span)
            && let (Some(first), Some(last)) = (line.first().copied(), line.last_mut())
            && first.distance(*last) < 0.05
        {
            *last = first;
        }
        line
    }

    /// The camera that fits the run.
    pub fn camera(&self) -> Camera {
        self.camera
    }

    /// The plant's half axle R (m), the robot's real size.
    pub fn half_axle(&self) -> f32 {
        self.half_axle
    }

    /// The arm's kinematics, when the plant is the two-link arm.
    pub fn arm(&self) -> Option<&ArmKinematics> {
        self.arm.as_ref()
    }

    /// Put the ghost (a second controller's sample `s`) into `scene`: a robot at `scale`
    /// times its real size, or the arm's outline.
    pub fn set_ghost(&self, scene: &mut Scene, s: &Sample, scale: f32) {
        match &self.arm {
            Some(k) => scene.ghost_arm = Some(arm_pose(k, &arm_joints(k, s).0)),
            None => scene.ghost = Some(self.robot(s, scale)),
        }
    }

    /// The robot of sample `s` drawn at `scale` times its real size.
    pub fn robot(&self, s: &Sample, scale: f32) -> Robot {
        Robot::new(s.x as f32, s.y as f32, s.psi as f32, self.half_axle * scale)
    }

    /// The step-1 constraint at sample `s`: the disk about the reference point and what it
    /// measures (the robot's centre, or its look-ahead point).
    pub fn constraint(&self, s: &Sample) -> Constraint {
        let pos = vec2(s.x as f32, s.y as f32);
        let (point, heading_error) = match self.look_ahead {
            None => (pos, Some(s.e3 as f32)),
            Some(d) => (
                pos + vec2((s.psi as f32).cos(), (s.psi as f32).sin()) * d,
                None,
            ),
        };
        Constraint {
            centre: vec2(s.x_ref as f32, s.y_ref as f32),
            heading: s.psi_ref as f32,
            kappa1: s.kappa1 as f32,
            heading_error,
            point,
            rho: (s.z1_norm / s.kappa1) as f32,
        }
    }

    /// The scene at recorded sample `index` of `trace`, with the trail of the last
    /// `trail_seconds` (`f64::INFINITY`: the whole run so far), the robot at its real size and
    /// the magnifier when the tube is thinner than it.
    pub fn frame(&self, trace: &Trace, index: usize, trail_seconds: f64) -> Scene {
        self.frame_with(trace, index, trail_seconds, &FrameView::default())
    }

    /// [`Self::frame`] with the robot's size and the magnifier as `view` says.
    pub fn frame_with(
        &self,
        trace: &Trace,
        index: usize,
        trail_seconds: f64,
        view: &FrameView,
    ) -> Scene {
        let s = &trace.samples[index];
        let mut scene = Scene::new(self.camera);
        scene.scale_bar = true;
        scene.grid = Some(Grid { spacing: 1.0 });
        let current = self.paths[s.task].clone();
        scene.other_references = self
            .paths
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != s.task)
            .map(|(_, p)| p.clone())
            .collect();
        let reached: Vec<f64> = trace
            .task_switches
            .iter()
            .copied()
            .filter(|&t| t <= s.t)
            .collect();
        let (past, now) = trail_pieces(&trace.samples[..=index], s.t - trail_seconds, &reached);
        scene.trail = now;
        scene.past_trails = past;
        scene.tube = Some(Tube {
            centreline: self.tube_centreline(s.task, s.t),
            kappa1: s.kappa1 as f32,
        });
        scene.reference = current;
        scene.reference_point = Some(vec2(s.x_ref as f32, s.y_ref as f32));
        if let Some(k) = &self.arm {
            // The arm: links and joints instead of the robot, the reference pose's outline and
            // the end-effector region the joint tube allows; no band (κ1 is in rad), no
            // magnifier and no unicycle arrows.
            scene.tube = None;
            let (q, q_r) = arm_joints(k, s);
            scene.arm = Some(arm_pose(k, &q));
            scene.arm_target = Some(arm_pose(k, &q_r));
            scene.arm_region = Some(arm_region(k, &q_r, s.kappa1, s.z1_norm / s.kappa1));
            scene.task_switches = self.reached_switches(s.t);
            return scene;
        }
        let pos = vec2(s.x as f32, s.y as f32);
        let robot = self.robot(s, view.robot_scale);
        let constraint = self.constraint(s);
        scene.target = Some(Robot::new(
            s.x_ref as f32,
            s.y_ref as f32,
            s.psi_ref as f32,
            robot.half_axle,
        ));
        if view.magnifier {
            scene.magnifier = constraint.magnifier_for(&robot);
        }
        scene.constraint = Some(constraint);
        scene.robot = Some(robot);
        scene.nominal_arrow = Some(Arrow::from_command(
            pos,
            s.psi as f32,
            (s.v_nominal + s.v_learned) as f32,
            (s.omega_nominal + s.omega_learned) as f32,
            1.0,
        ));
        scene.safety_arrow = Some(Arrow::from_command(
            pos,
            s.psi as f32,
            s.v_safety as f32,
            s.omega_safety as f32,
            1.0,
        ));
        scene.task_switches = self.reached_switches(s.t);
        scene
    }

    /// The task-switch marks reached by time `t`.
    fn reached_switches(&self, t: f64) -> Vec<TaskMark> {
        self.switches
            .iter()
            .filter(|m| f64::from(m.t) <= t)
            .copied()
            .collect()
    }
}

/// The trail since `since`, split at the task switches `reached` (sorted): the pieces under
/// earlier tasks and the piece since the last switch. Neighbouring pieces share their boundary
/// sample, so the trail stays continuous.
pub fn trail_pieces(
    samples: &[Sample],
    since: f64,
    reached: &[f64],
) -> (Vec<Vec<Vec2>>, Vec<Vec2>) {
    let from = samples.partition_point(|s| s.t < since);
    let samples = &samples[from..];
    let mut past = Vec::new();
    let mut start = 0;
    for &t in reached {
        let end = samples.partition_point(|s| s.t < t);
        if end > start {
            let stop = (end + 1).min(samples.len());
            past.push(
                samples[start..stop]
                    .iter()
                    .map(|s| vec2(s.x as f32, s.y as f32))
                    .collect(),
            );
            start = end;
        }
    }
    let now = samples[start..]
        .iter()
        .map(|s| vec2(s.x as f32, s.y as f32))
        .collect();
    (past, now)
}

/// The positions of the samples recorded at or after time `since` (m).
pub fn trail(samples: &[Sample], since: f64) -> Vec<Vec2> {
    let from = samples.partition_point(|s| s.t < since);
    samples[from..]
        .iter()
        .map(|s| vec2(s.x as f32, s.y as f32))
        .collect()
}

/// The recorded sample nearest to time `t`.
pub fn sample_at(trace: &Trace, t: f64) -> Option<&Sample> {
    nearest_index(trace, t).map(|i| &trace.samples[i])
}

/// Index of the recorded sample nearest to time `t`.
pub fn nearest_index(trace: &Trace, t: f64) -> Option<usize> {
    let s = &trace.samples;
    if s.is_empty() {
        return None;
    }
    let i = s.partition_point(|x| x.t < t).min(s.len() - 1);
    if i > 0 && (s[i - 1].t - t).abs() <= (s[i].t - t).abs() {
        Some(i - 1)
    } else {
        Some(i)
    }
}
