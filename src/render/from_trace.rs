//! Scenes from a recorded run: the adapter from the simulation's trace and scenario to the
//! pure-data [`Scene`] (the renderer never knows which controller ran).

use super::scene::{Arrow, Camera, Grid, Robot, Scene, Tube};
use crate::scenario::{ReferenceSpec, Scenario};
use crate::sim::reference;
use crate::sim::trace::{Sample, Trace};
use glam::{Vec2, vec2};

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

/// What stays the same in every frame of a run: paths, camera, switch markers.
pub struct RunScene {
    paths: Vec<Vec<Vec2>>,
    /// Samples per period of each task's path, if it repeats.
    periods: Vec<Option<usize>>,
    camera: Camera,
    switches: Vec<Vec2>,
    /// Task switches the markers were made from.
    switch_count: usize,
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
        let switches = trace
            .task_switches
            .iter()
            .filter_map(|t| sample_at(trace, *t))
            .map(|s| vec2(s.x_ref as f32, s.y_ref as f32))
            .collect();
        RunScene {
            camera: Camera::fit(&all, 0.6, aspect),
            paths,
            periods,
            switches,
            switch_count: trace.task_switches.len(),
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

    /// The scene at recorded sample `index` of `trace`, with the trail of the last
    /// `trail_seconds` (`f64::INFINITY`: the whole run so far).
    pub fn frame(&self, trace: &Trace, index: usize, trail_seconds: f64) -> Scene {
        let s = &trace.samples[index];
        let mut scene = Scene::new(self.camera);
        scene.grid = Some(Grid { spacing: 1.0 });
        let current = self.paths[s.task].clone();
        scene.other_references = self
            .paths
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != s.task)
            .map(|(_, p)| p.clone())
            .collect();
        scene.trail = trail(&trace.samples[..=index], s.t - trail_seconds);
        scene.tube = Some(Tube {
            centreline: self.tube_centreline(s.task, s.t),
            kappa1: s.kappa1 as f32,
            rho: (s.z1_norm / s.kappa1) as f32,
        });
        scene.reference = current;
        scene.reference_point = Some(vec2(s.x_ref as f32, s.y_ref as f32));
        let pos = vec2(s.x as f32, s.y as f32);
        scene.robot = Some(Robot::new(pos.x, pos.y, s.psi as f32, 0.3));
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
        scene.task_switches = self.switches.clone();
        scene
    }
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
