//! A robot you can push: a drag that starts on the robot in the scene shoves its position by
//! the drag (bounded: at most [`MAX_PUSH`], and scaled down so ‖ζ1‖/κ1 stays at most
//! [`PUSH_MARGIN`]); the `k` key gives a random kick (a direction and size drawn from the
//! run's seed and the step, so it is recorded exactly). Every push is a live edit at its step,
//! so an exported scenario replays it bit for bit. The arm is grabbed by its tip: a drag of
//! the tip by d shoves the joint angles by J(q)⁻¹d (the core's `ArmKinematics::joint_step`),
//! through the same push edit (in rad), bounded the same way.

use super::App;
use crate::scenario::{LiveEdit, MAX_PUSH};
use crate::sim::Simulation;
use crate::sim::reference::ArmKinematics;
use egui::{Color32, Pos2, Rect, Stroke};
use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};

/// A push may bring ‖ζ1‖/κ1 up to this (1 is the tube wall): it shows the barrier at work.
pub const PUSH_MARGIN: f64 = 0.9;
/// A drag must start within this many points of the robot to push it.
pub const GRAB_RADIUS: f32 = 24.0;

/// The largest part s·d (s ≤ 1) of a wanted push `d` that is at most [`MAX_PUSH`] long and
/// leaves ‖ζ1‖/κ1 ≤ [`PUSH_MARGIN`] (bisection on s); None if even a tiny push would not.
pub fn bounded_push(sim: &Simulation, d: [f64; 2]) -> Option<[f64; 2]> {
    let len = d[0].hypot(d[1]);
    if !(len.is_finite() && len > 1e-9) {
        return None;
    }
    let cap = (MAX_PUSH / len).min(1.0);
    let at = |s: f64| [d[0] * s, d[1] * s];
    let ok = |s: f64| sim.margin_after_push(at(s)) <= PUSH_MARGIN;
    if ok(cap) {
        return Some(at(cap));
    }
    let (mut lo, mut hi) = (0.0, cap);
    if !ok(lo) {
        return None;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo > 0.0).then(|| at(lo))
}

/// A random kick at this step: a direction and a wanted length up to κ1, drawn from the
/// run's seed and the step (not the run's RNG, so the run's own draws are untouched).
pub fn random_kick(sim: &Simulation) -> Option<[f64; 2]> {
    let seed = sim.scenario.seed ^ (sim.step_index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let size: f64 = rng.random_range(0.3..1.0) * sim.last.kappa1.max(0.05);
    bounded_push(sim, [size * angle.cos(), size * angle.sin()])
}

/// The arm's kinematics when `sim`'s plant is the two-link arm.
pub fn arm_kinematics(sim: &Simulation) -> Option<ArmKinematics> {
    ArmKinematics::of_plant(&sim.scenario.plant)
}

/// Where a drag grabs the plant (world m): the robot's position, the arm's tip.
fn grab_point(sim: &Simulation) -> [f64; 2] {
    let q = sim.plant.x1();
    match arm_kinematics(sim) {
        Some(k) => {
            let tip = k.tip(&Vector2::new(q.x, q.y));
            [tip.x, tip.y]
        }
        None => [q.x, q.y],
    }
}

/// The push of x1 a drag of the grabbed point by `d` (world m) asks for: `d` itself for the
/// robot; for the arm the joint step J(q)⁻¹d that moves the tip by `d` to first order (`None`
/// at the singular arm).
pub fn drag_to_push(sim: &Simulation, d: [f64; 2]) -> Option<[f64; 2]> {
    match arm_kinematics(sim) {
        Some(k) => {
            let q = sim.plant.x1();
            let dq = k.joint_step(&Vector2::new(q.x, q.y), &Vector2::new(d[0], d[1]))?;
            Some([dq.x, dq.y])
        }
        None => Some(d),
    }
}

/// Where the grabbed point is after a push `b` of x1 (world m).
fn pushed_point(sim: &Simulation, b: [f64; 2]) -> [f64; 2] {
    let q = sim.plant.x1();
    match arm_kinematics(sim) {
        Some(k) => {
            let tip = k.tip(&Vector2::new(q.x + b[0], q.y + b[1]));
            [tip.x, tip.y]
        }
        None => [q.x + b[0], q.y + b[1]],
    }
}

impl App {
    /// Push the robot by (at most) `d` now (the arm: its joint angles, rad): bounded, then
    /// recorded as a live edit.
    pub fn push_robot(&mut self, d: [f64; 2]) {
        match bounded_push(self.run.sim(), d) {
            Some(b) => {
                let step = self.run.sim().step_index;
                let (what, unit) = match arm_kinematics(self.run.sim()) {
                    Some(_) => ("the arm's joints by", "rad"),
                    None => ("the robot by", "m"),
                };
                if self.edit(&LiveEdit::push(step, b)).is_ok() {
                    self.view.notice = Some(format!(
                        "pushed {what} ({:+.3}, {:+.3}) {unit} at t = {:.2} s",
                        b[0],
                        b[1],
                        self.run.sim().time()
                    ));
                }
            }
            None => self.view.notice = Some("no push: the robot is already near the wall".into()),
        }
    }

    /// The `k` key: a random kick.
    pub fn kick_robot(&mut self) {
        match random_kick(self.run.sim()) {
            Some(d) => self.push_robot(d),
            None => self.view.notice = Some("no kick: the robot is already near the wall".into()),
        }
    }
}

/// The scene view's pointer input after its camera handling: a drag the scene view reserved
/// for the robot ([`crate::ui::ViewState::robot_drag`], [`App::hit_robot`]) pushes it; an
/// orange arrow previews the (bounded) push. `rect` is the view in points, `px` its size in
/// pixels.
pub fn scene_input(
    app: &mut App,
    ui: &egui::Ui,
    response: &egui::Response,
    rect: Rect,
    px: [u32; 2],
) {
    let ppp = ui.ctx().pixels_per_point();
    let camera = app.camera(px[0] as f32 / px[1].max(1) as f32);
    let grab = grab_point(app.run.sim());
    let to_points = |w: [f64; 2]| -> Pos2 {
        let p = camera.world_to_pixel(glam::vec2(w[0] as f32, w[1] as f32), px[0], px[1]);
        rect.min + egui::vec2(p.x / ppp, p.y / ppp)
    };
    let robot = to_points(grab);
    app.view.push.robot_screen = Some(robot);
    if response.drag_started() && app.view.robot_drag {
        app.view.push.dragging = Some((grab, grab));
    }
    let Some((start, mut target)) = app.view.push.dragging else {
        return;
    };
    if let Some(pointer) = response.interact_pointer_pos() {
        let p = glam::vec2(
            (pointer.x - rect.min.x) * ppp,
            (pointer.y - rect.min.y) * ppp,
        );
        let w = camera.pixel_to_world(p, px[0], px[1]);
        target = [w.x as f64, w.y as f64];
        app.view.push.dragging = Some((start, target));
    }
    let wanted = drag_to_push(app.run.sim(), [target[0] - start[0], target[1] - start[1]]);
    if response.drag_stopped() {
        app.view.push.dragging = None;
        match wanted {
            Some(w) => app.push_robot(w),
            None => app.view.notice = Some("no push: the arm is singular here".into()),
        }
        return;
    }
    if let Some(b) = wanted.and_then(|w| bounded_push(app.run.sim(), w)) {
        let end = to_points(pushed_point(app.run.sim(), b));
        ui.painter_at(rect).arrow(
            robot,
            end - robot,
            Stroke::new(3.0, Color32::from_rgb(230, 120, 20)),
        );
    }
}
