//! A robot you can push: a drag that starts on the robot in the scene shoves its position by
//! the drag (bounded: at most [`MAX_PUSH`], and scaled down so ‖ζ1‖/κ1 stays at most
//! [`PUSH_MARGIN`]); the `k` key gives a random kick (a direction and size drawn from the
//! run's seed and the step, so it is recorded exactly). Every push is a live edit at its step,
//! so an exported scenario replays it bit for bit.

use super::App;
use crate::scenario::{LiveEdit, MAX_PUSH};
use crate::sim::Simulation;
use egui::{Color32, Pos2, Rect, Stroke};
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

impl App {
    /// Push the robot by (at most) `d` now: bounded, then recorded as a live edit.
    pub fn push_robot(&mut self, d: [f64; 2]) {
        match bounded_push(self.run.sim(), d) {
            Some(b) => {
                let step = self.run.sim().step_index;
                if self.edit(&LiveEdit::push(step, b)).is_ok() {
                    self.view.notice = Some(format!(
                        "pushed the robot by ({:+.3}, {:+.3}) m at t = {:.2} s",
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
    let q = app.run.sim().plant.x1();
    let to_points = |w: [f64; 2]| -> Pos2 {
        let p = camera.world_to_pixel(glam::vec2(w[0] as f32, w[1] as f32), px[0], px[1]);
        rect.min + egui::vec2(p.x / ppp, p.y / ppp)
    };
    let robot = to_points([q.x, q.y]);
    app.view.push.robot_screen = Some(robot);
    if response.drag_started() && app.view.robot_drag {
        app.view.push.dragging = Some(([q.x, q.y], [q.x, q.y]));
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
    let wanted = [target[0] - start[0], target[1] - start[1]];
    if response.drag_stopped() {
        app.view.push.dragging = None;
        app.push_robot(wanted);
        return;
    }
    if let Some(b) = bounded_push(app.run.sim(), wanted) {
        let end = to_points([q.x + b[0], q.y + b[1]]);
        ui.painter_at(rect).arrow(
            robot,
            end - robot,
            Stroke::new(3.0, Color32::from_rgb(230, 120, 20)),
        );
    }
}
