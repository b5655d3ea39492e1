//! CPU tessellation of a [`Scene`] into coloured triangles in world coordinates.
//!
//! Thick lines become one quad per segment plus a disc at each join that turns noticeably
//! (round-ish joins); widths are given in pixels and converted with the camera's scale, so a
//! line looks the same at every zoom. The output is a plain triangle list, drawn in order.

use bytemuck::{Pod, Zeroable};
use glam::Vec2;

use super::scene::{Arrow, Colour, Robot, Scene, Tube, margin_colour};

/// One vertex: world position (m) and linear RGBA colour (straight alpha).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// World position (m).
    pub pos: [f32; 2],
    /// Linear RGBA.
    pub colour: [f32; 4],
}

/// A growing triangle list, reused frame after frame (call [`Mesh::clear`]).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Triangle list: every three vertices make one triangle.
    pub vertices: Vec<Vertex>,
    /// Metres per pixel of the target being tessellated for.
    mpp: f32,
}

/// Turns smaller than this (rad) get no join disc: the gap is far below a pixel.
const JOIN_MIN_TURN: f32 = 0.12;

impl Mesh {
    /// Empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Remove all vertices, keeping the allocation.
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    /// One triangle.
    pub fn triangle(&mut self, a: Vec2, b: Vec2, c: Vec2, colour: [f32; 4]) {
        for p in [a, b, c] {
            self.vertices.push(Vertex {
                pos: p.to_array(),
                colour,
            });
        }
    }

    /// A quadrilateral `a b c d` (in order around its boundary).
    pub fn quad(&mut self, a: Vec2, b: Vec2, c: Vec2, d: Vec2, colour: [f32; 4]) {
        self.triangle(a, b, c, colour);
        self.triangle(a, c, d, colour);
    }

    /// A filled disc of world radius `r`.
    pub fn disc(&mut self, centre: Vec2, r: f32, colour: [f32; 4]) {
        let r_px = r / self.mpp.max(1e-9);
        let n = (r_px * 1.5).ceil().clamp(6.0, 48.0) as usize;
        let mut prev = centre + Vec2::new(r, 0.0);
        for i in 1..=n {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            let next = if i == n {
                centre + Vec2::new(r, 0.0)
            } else {
                centre + Vec2::new(a.cos(), a.sin()) * r
            };
            self.triangle(centre, prev, next, colour);
            prev = next;
        }
    }

    /// A thick polyline of `width_px` pixels; `closed` joins the last point to the first.
    pub fn polyline(&mut self, points: &[Vec2], width_px: f32, colour: [f32; 4], closed: bool) {
        let pts = dedup(points);
        if pts.len() < 2 || width_px <= 0.0 {
            return;
        }
        let hw = 0.5 * width_px * self.mpp;
        let n = pts.len();
        let seg_count = if closed { n } else { n - 1 };
        for i in 0..seg_count {
            let a = pts[i];
            let b = pts[(i + 1) % n];
            let d = b - a;
            let len = d.length();
            if len <= 1e-9 {
                continue;
            }
            let nrm = Vec2::new(-d.y, d.x) / len * hw;
            self.quad(a + nrm, a - nrm, b - nrm, b + nrm, colour);
        }
        // Joins.
        let (first, last) = if closed { (0, n) } else { (1, n - 1) };
        for i in first..last {
            let prev = pts[(i + n - 1) % n];
            let cur = pts[i];
            let next = pts[(i + 1) % n];
            let d0 = (cur - prev).normalize_or_zero();
            let d1 = (next - cur).normalize_or_zero();
            let turn = d0.angle_to(d1).abs();
            if turn >= JOIN_MIN_TURN {
                self.disc(cur, hw, colour);
            }
        }
    }

    /// An arrow: shaft of `width_px` and a triangular head, all in `colour`.
    pub fn arrow(&mut self, arrow: &Arrow, width_px: f32, colour: [f32; 4]) {
        let len = arrow.vector.length();
        if !len.is_finite() || len < self.mpp {
            return;
        }
        let dir = arrow.vector / len;
        let head_len = (4.0 * width_px * self.mpp).min(0.5 * len);
        let head_hw = 0.6 * head_len;
        let tip = arrow.from + arrow.vector;
        let base = tip - dir * head_len;
        self.polyline(
            &[arrow.from, base + dir * 0.5 * self.mpp],
            width_px,
            colour,
            false,
        );
        let side = Vec2::new(-dir.y, dir.x) * head_hw;
        self.triangle(tip, base + side, base - side, colour);
    }

    fn set_scale(&mut self, mpp: f32) {
        self.mpp = mpp;
    }
}

fn dedup(points: &[Vec2]) -> Vec<Vec2> {
    let mut out: Vec<Vec2> = Vec::with_capacity(points.len());
    for p in points {
        if !p.is_finite() {
            continue;
        }
        if out.last().is_none_or(|q| q.distance_squared(*p) > 1e-14) {
            out.push(*p);
        }
    }
    out
}

/// Whether a polyline is closed (its last point equals its first, within 1 µm).
pub fn is_closed(points: &[Vec2]) -> bool {
    points.len() > 2
        && points
            .first()
            .zip(points.last())
            .is_some_and(|(a, b)| a.distance(*b) < 1e-6)
}

/// Offsets of a polyline by ±`d` along its (mitred) normals: `(left, right)`.
/// A closed polyline (see [`is_closed`]) gets wrapped normals and closed offsets.
pub fn offset_polyline(points: &[Vec2], d: f32) -> (Vec<Vec2>, Vec<Vec2>) {
    let closed = is_closed(points);
    let mut pts = dedup(points);
    if closed && pts.len() > 1 {
        pts.pop();
    }
    let n = pts.len();
    if n < 2 {
        return (Vec::new(), Vec::new());
    }
    let seg_normal = |i: usize| -> Vec2 {
        let a = pts[i % n];
        let b = pts[(i + 1) % n];
        let t = (b - a).normalize_or_zero();
        Vec2::new(-t.y, t.x)
    };
    let mut left = Vec::with_capacity(n + 1);
    let mut right = Vec::with_capacity(n + 1);
    for (i, p) in pts.iter().enumerate() {
        let (n_in, n_out) = if closed {
            (seg_normal((i + n - 1) % n), seg_normal(i))
        } else if i == 0 {
            (seg_normal(0), seg_normal(0))
        } else if i == n - 1 {
            (seg_normal(n - 2), seg_normal(n - 2))
        } else {
            (seg_normal(i - 1), seg_normal(i))
        };
        let avg = (n_in + n_out).normalize_or_zero();
        let avg = if avg == Vec2::ZERO { n_out } else { avg };
        let cos = avg.dot(n_out).max(0.25);
        let off = avg * (d / cos);
        left.push(*p + off);
        right.push(*p - off);
    }
    if closed {
        left.push(left[0]);
        right.push(right[0]);
    }
    (left, right)
}

fn tube(mesh: &mut Mesh, tube: &Tube, fill_alpha: u8, edge_darken: f32, edge_width_px: f32) {
    if !(tube.kappa1.is_finite() && tube.kappa1 > 0.0) {
        return;
    }
    let (left, right) = offset_polyline(&tube.centreline, tube.kappa1);
    if left.len() < 2 {
        return;
    }
    let base = margin_colour(tube.rho);
    let fill = base.with_alpha(fill_alpha).to_linear();
    for i in 0..left.len() - 1 {
        mesh.quad(left[i], right[i], right[i + 1], left[i + 1], fill);
    }
    let edge = base
        .lerp(Colour::rgb(0, 0, 0), edge_darken)
        .with_alpha(255)
        .to_linear();
    let closed = is_closed(&left);
    mesh.polyline(&left, edge_width_px, edge, closed);
    mesh.polyline(&right, edge_width_px, edge, closed);
}

fn grid(mesh: &mut Mesh, scene: &Scene, spacing: f32, aspect: f32) {
    if !(spacing.is_finite() && spacing > 0.0) {
        return;
    }
    let mut spacing = spacing;
    let mut steps = 0;
    while spacing / mesh.mpp < 8.0 && steps < 40 {
        spacing *= 2.0;
        steps += 1;
    }
    let style = &scene.style;
    let (lo, hi) = scene.camera.visible(aspect);
    let pad = Vec2::splat(spacing);
    let (lo, hi) = (lo - pad, hi + pad);
    let minor = style.grid.to_linear();
    let axes = style.grid_axes.to_linear();
    let w = style.grid_width_px;
    let i0 = (lo.x / spacing).floor() as i64;
    let i1 = (hi.x / spacing).ceil() as i64;
    for i in i0..=i1 {
        let x = i as f32 * spacing;
        let c = if i == 0 { axes } else { minor };
        mesh.polyline(&[Vec2::new(x, lo.y), Vec2::new(x, hi.y)], w, c, false);
    }
    let j0 = (lo.y / spacing).floor() as i64;
    let j1 = (hi.y / spacing).ceil() as i64;
    for j in j0..=j1 {
        let y = j as f32 * spacing;
        let c = if j == 0 { axes } else { minor };
        mesh.polyline(&[Vec2::new(lo.x, y), Vec2::new(hi.x, y)], w, c, false);
    }
}

/// Body geometry of the robot drawing, relative to its pose: `(body_half_length,
/// body_half_width)` in metres. The body is a rectangle centred on the pose.
pub fn robot_body_half_extents(robot: &Robot) -> (f32, f32) {
    (0.9 * robot.half_axle, 0.78 * robot.half_axle)
}

fn robot(mesh: &mut Mesh, robot: &Robot, scene: &Scene) {
    let style = &scene.style;
    let c = robot.position();
    let f = Vec2::new(robot.psi.cos(), robot.psi.sin());
    let l = Vec2::new(-f.y, f.x);
    let at = |u: f32, v: f32| c + f * u + l * v;
    let ha = robot.half_axle;
    let wr = robot.wheel_radius;
    let ww = 0.16 * ha;
    // Wheels (outside the body, so the body's pixels stay symmetric about the pose).
    let wheel = style.robot_wheels.to_linear();
    for side in [-1.0f32, 1.0] {
        let v = side * ha;
        mesh.quad(
            at(-wr, v - ww),
            at(wr, v - ww),
            at(wr, v + ww),
            at(-wr, v + ww),
            wheel,
        );
    }
    // Axle stub between body and wheels.
    let (bl, bw) = robot_body_half_extents(robot);
    mesh.quad(
        at(-0.05 * ha, -ha),
        at(0.05 * ha, -ha),
        at(0.05 * ha, ha),
        at(-0.05 * ha, ha),
        wheel,
    );
    // Body.
    mesh.quad(
        at(-bl, -bw),
        at(bl, -bw),
        at(bl, bw),
        at(-bl, bw),
        style.robot_body.to_linear(),
    );
    // Heading mark: a nose in front of the body.
    let nose = style.robot_heading.to_linear();
    mesh.triangle(
        at(bl + 0.65 * ha, 0.0),
        at(bl, 0.4 * ha),
        at(bl, -0.4 * ha),
        nose,
    );
}

/// The ghost robot: body and nose in one colour, under the main robot.
fn ghost_robot(mesh: &mut Mesh, robot: &Robot, colour: [f32; 4]) {
    let c = robot.position();
    let f = Vec2::new(robot.psi.cos(), robot.psi.sin());
    let l = Vec2::new(-f.y, f.x);
    let at = |u: f32, v: f32| c + f * u + l * v;
    let (bl, _) = robot_body_half_extents(robot);
    let ha = robot.half_axle;
    mesh.quad(at(-bl, -ha), at(bl, -ha), at(bl, ha), at(-bl, ha), colour);
    mesh.triangle(
        at(bl + 0.65 * ha, 0.0),
        at(bl, 0.4 * ha),
        at(bl, -0.4 * ha),
        colour,
    );
}

/// Tessellate `scene` for a `width`×`height` pixel target into `mesh` (cleared first).
///
/// Draw order: grid, other references, tube fill and edges, reference, task-switch markers,
/// ghost trail and robot, trail, reference point, arrows, robot.
pub fn tessellate(mesh: &mut Mesh, scene: &Scene, width: u32, height: u32) {
    mesh.clear();
    let aspect = width.max(1) as f32 / height.max(1) as f32;
    mesh.set_scale(scene.camera.metres_per_pixel(height));
    let mpp = mesh.mpp;
    let style = &scene.style;
    if let Some(g) = scene.grid {
        grid(mesh, scene, g.spacing, aspect);
    }
    let faint = style.other_reference.to_linear();
    for path in &scene.other_references {
        mesh.polyline(path, style.other_reference_width_px, faint, is_closed(path));
    }
    if let Some(t) = &scene.tube {
        tube(
            mesh,
            t,
            style.tube_fill_alpha,
            style.tube_edge_darken,
            style.tube_edge_width_px,
        );
    }
    mesh.polyline(
        &scene.reference,
        style.reference_width_px,
        style.reference.to_linear(),
        is_closed(&scene.reference),
    );
    let sw = style.task_switch.to_linear();
    let ring = style.background.to_linear();
    for p in &scene.task_switches {
        mesh.disc(*p, (style.task_switch_radius_px + 1.0) * mpp, ring);
        mesh.disc(*p, style.task_switch_radius_px * mpp, sw);
    }
    let ghost = style.ghost.to_linear();
    mesh.polyline(&scene.ghost_trail, style.trail_width_px, ghost, false);
    if let Some(g) = &scene.ghost {
        ghost_robot(mesh, g, ghost);
    }
    mesh.polyline(
        &scene.trail,
        style.trail_width_px,
        style.trail.to_linear(),
        false,
    );
    if let Some(p) = scene.reference_point {
        mesh.disc(p, (style.reference_point_radius_px + 1.5) * mpp, ring);
        mesh.disc(
            p,
            style.reference_point_radius_px * mpp,
            style.reference_point.to_linear(),
        );
    }
    if let Some(a) = &scene.nominal_arrow {
        mesh.arrow(a, style.arrow_width_px, style.nominal_arrow.to_linear());
    }
    if let Some(a) = &scene.safety_arrow {
        mesh.arrow(a, style.arrow_width_px, style.safety_arrow.to_linear());
    }
    if let Some(r) = &scene.robot {
        robot(mesh, r, scene);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::circle_polyline;

    #[test]
    fn offsets_of_a_circle_have_the_right_radius() {
        let c = circle_polyline(Vec2::ZERO, 2.5, 256);
        let (l, r) = offset_polyline(&c, 0.5);
        assert!(is_closed(&l) && is_closed(&r));
        // Counter-clockwise circle: left of travel is inside.
        for p in &l {
            assert!((p.length() - 2.0).abs() < 1e-3, "{}", p.length());
        }
        for p in &r {
            assert!((p.length() - 3.0).abs() < 1e-3);
        }
    }

    #[test]
    fn empty_scene_draws_only_grid() {
        let mut m = Mesh::new();
        let s = Scene {
            grid: None,
            ..Default::default()
        };
        tessellate(&mut m, &s, 100, 100);
        assert!(m.vertices.is_empty());
    }
}
