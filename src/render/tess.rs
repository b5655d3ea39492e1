//! Scene composition: a [`Scene`] tessellated into a [`Mesh`] in drawing order (grid, tubes,
//! references, trail, constraint, robots, arrows, marks), and the magnifier's inset. The
//! primitives (lines, discs, polygons, their anti-aliasing) are [`super::mesh`]'s.

use glam::Vec2;

use super::arm;
use super::constraint;
use super::layout::{MagnifierLayout, ScaleBar, SceneLayout};
use super::mesh::{
    Mesh, SIMPLIFY_TOLERANCE_PX, is_closed, offset_polyline, polyline_in, simplify, visible_runs,
};
use super::scene::{Arrow, Camera, Colour, Robot, Scene, Style, Tube, robot_body_half_extents};

fn tube(mesh: &mut Mesh, tube: &Tube, style: &Style, (lo, hi): (Vec2, Vec2)) {
    if !(tube.kappa1.is_finite() && tube.kappa1 > 0.0) {
        return;
    }
    let pad = Vec2::splat(tube.kappa1);
    let runs = visible_runs(&tube.centreline, lo - pad, hi + pad);
    if runs.len() == 1 && runs[0] == (0..tube.centreline.len()) {
        band(mesh, &tube.centreline, tube.kappa1, style);
    } else {
        for r in runs {
            band(mesh, &tube.centreline[r], tube.kappa1, style);
        }
    }
}

/// The faint band of half-width `kappa1` about `centreline`.
fn band(mesh: &mut Mesh, centreline: &[Vec2], kappa1: f32, style: &Style) {
    let (left, right) = offset_polyline(centreline, kappa1);
    if left.len() < 2 {
        return;
    }
    // Both sides simplified at the same indices, so the fill quads stay between them.
    let keep = simplify(
        &[&left, &right],
        SIMPLIFY_TOLERANCE_PX * mesh.metres_per_pixel(),
    );
    let left: Vec<Vec2> = keep.iter().map(|&i| left[i]).collect();
    let right: Vec<Vec2> = keep.iter().map(|&i| right[i]).collect();
    let fill = style.tube_fill.to_linear();
    for i in 0..left.len() - 1 {
        mesh.quad(left[i], right[i], right[i + 1], left[i + 1], fill);
    }
    let edge = style.tube_edge.to_linear();
    let closed = is_closed(&left);
    mesh.polyline(&left, style.tube_edge_width_px, edge, closed);
    mesh.polyline(&right, style.tube_edge_width_px, edge, closed);
}

fn grid(mesh: &mut Mesh, scene: &Scene, camera: &Camera, spacing: f32, aspect: f32) {
    if !(spacing.is_finite() && spacing > 0.0) {
        return;
    }
    let mut spacing = spacing;
    let mut steps = 0;
    while spacing / mesh.metres_per_pixel() < 8.0 && steps < 40 {
        spacing *= 2.0;
        steps += 1;
    }
    // Zoomed in (a magnifier, a close view): finer lines, so the grid still gives the scale.
    while spacing / mesh.metres_per_pixel() > 160.0 && steps < 40 {
        spacing *= 0.5;
        steps += 1;
    }
    let style = &scene.style;
    let (lo, hi) = camera.visible(aspect);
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
    let rect =
        |u0: f32, u1: f32, v0: f32, v1: f32| [at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)];
    for side in [-1.0f32, 1.0] {
        let v = side * ha;
        mesh.convex_polygon(&rect(-wr, wr, v - ww, v + ww), wheel);
    }
    // Axle stub between body and wheels.
    let (bl, bw) = robot_body_half_extents(robot);
    mesh.convex_polygon(&rect(-0.05 * ha, 0.05 * ha, -ha, ha), wheel);
    // Body: a translucent fill (the constraint disk, the target and the path read through it)
    // in an opaque outline.
    let body = rect(-bl, bl, -bw, bw);
    let fill = style.robot_body.with_alpha(style.robot_fill_alpha);
    mesh.convex_polygon(&body, fill.to_linear());
    mesh.polyline(
        &body,
        style.robot_outline_width_px,
        style.robot_body.to_linear(),
        true,
    );
    // Heading mark: a nose in front of the body.
    mesh.convex_polygon(
        &[at(bl + 0.65 * ha, 0.0), at(bl, 0.4 * ha), at(bl, -0.4 * ha)],
        style.robot_heading.to_linear(),
    );
}

/// Tessellate `scene` for a `width`×`height` pixel target into `mesh` (cleared first): the
/// main view, with the scale bar and the frame of the region the magnifier shows. The
/// magnifier's own content is [`tessellate_magnifier`]'s.
///
/// Draw order: grid, other references, the faint κ1 band, reference, task-switch marks, past
/// trails, trail, ghost trail, the arm's allowed region, reference tip, reference-pose and
/// ghost outlines and the arm (for an arm), robot, target outline, ghost outline, constraint region (disk,
/// wedge), arrows, error vector and reference point, scale bar.
pub fn tessellate(mesh: &mut Mesh, scene: &Scene, width: u32, height: u32) {
    mesh.clear();
    let layout = SceneLayout::new(scene, width, height);
    content(mesh, scene, &scene.camera, width, height);
    if let Some(m) = &layout.magnifier {
        // Where the inset looks, framed in the main view.
        let (lo, hi) = m.camera.visible(1.0);
        mesh.polyline(
            &[lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)],
            scene.style.outline_width_px,
            scene.style.magnifier_frame.to_linear(),
            true,
        );
    }
    if scene.scale_bar {
        draw_scale_bar(
            mesh,
            &layout.scale_bar,
            &scene.camera,
            (width, height),
            &scene.style,
        );
    }
}

/// Tessellate the magnifier inset of `scene` into `mesh` (cleared first) in the inset's own
/// world coordinates: the background, the scene through the inset's camera, its scale bar and
/// a frame. `None` (and an empty mesh) when the scene has no magnifier or the target is too
/// small for one; else the inset's layout (its camera and where it goes on the target).
pub fn tessellate_magnifier(
    mesh: &mut Mesh,
    scene: &Scene,
    width: u32,
    height: u32,
) -> Option<MagnifierLayout> {
    mesh.clear();
    let m = SceneLayout::new(scene, width, height).magnifier?;
    let side = m.side_px;
    mesh.set_scale(m.camera.metres_per_pixel(side));
    let (lo, hi) = m.camera.visible(1.0);
    let bg = scene.style.background.to_linear();
    mesh.quad(lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y), bg);
    content(mesh, scene, &m.camera, side, side);
    // The bar in the inset's own pixels (its layout is in the target's).
    let bar = ScaleBar {
        metres: m.scale_bar.metres,
        from_px: m.scale_bar.from_px - m.min_px,
        to_px: m.scale_bar.to_px - m.min_px,
    };
    draw_scale_bar(mesh, &bar, &m.camera, (side, side), &scene.style);
    let w = 1.5 * scene.style.outline_width_px;
    let inset = Vec2::splat(0.5 * w * mesh.metres_per_pixel());
    let (lo, hi) = (lo + inset, hi - inset);
    mesh.polyline(
        &[lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)],
        w,
        scene.style.magnifier_frame.to_linear(),
        true,
    );
    Some(m)
}

/// A scale bar with end ticks on a light halo, from its pixel geometry on a `w`×`h` target
/// seen through `camera`.
fn draw_scale_bar(
    mesh: &mut Mesh,
    bar: &ScaleBar,
    camera: &Camera,
    (w, h): (u32, u32),
    style: &Style,
) {
    let world = |p: Vec2| camera.pixel_to_world(p, w, h);
    let tick = Vec2::new(0.0, 3.0 * style.scale_bar_width_px);
    let lines = [
        [bar.from_px, bar.to_px],
        [bar.from_px - tick, bar.from_px],
        [bar.to_px - tick, bar.to_px],
    ];
    let halo = style.background.with_alpha(220).to_linear();
    for l in &lines {
        mesh.polyline(
            &[world(l[0]), world(l[1])],
            style.scale_bar_width_px + 3.0,
            halo,
            false,
        );
    }
    for l in &lines {
        mesh.polyline(
            &[world(l[0]), world(l[1])],
            style.scale_bar_width_px,
            style.scale_bar.to_linear(),
            false,
        );
    }
}

/// Everything but the scale bar and the magnifier, seen through `camera` on a
/// `width`×`height` target (sets the mesh's scale).
fn content(mesh: &mut Mesh, scene: &Scene, camera: &Camera, width: u32, height: u32) {
    let aspect = width.max(1) as f32 / height.max(1) as f32;
    mesh.set_scale(camera.metres_per_pixel(height));
    let mpp = mesh.metres_per_pixel();
    let style = &scene.style;
    if let Some(g) = scene.grid {
        grid(mesh, scene, camera, g.spacing, aspect);
    }
    // Only what this view can show is tessellated (a magnifier sees a few centimetres).
    let (lo, hi) = camera.visible(aspect);
    let pad = Vec2::splat(16.0 * mpp);
    let view = (lo - pad, hi + pad);
    let faint = style.other_reference.to_linear();
    for path in &scene.other_references {
        let w = style.other_reference_width_px;
        polyline_in(mesh, path, view, w, faint, is_closed(path));
    }
    if let Some(t) = &scene.tube {
        tube(mesh, t, style, view);
    }
    polyline_in(
        mesh,
        &scene.reference,
        view,
        style.reference_width_px,
        style.reference.to_linear(),
        is_closed(&scene.reference),
    );
    let sw = style.task_switch.to_linear();
    let ring = style.background.to_linear();
    for m in &scene.task_switches {
        mesh.disc(m.at, (style.task_switch_radius_px + 1.0) * mpp, ring);
        mesh.disc(m.at, style.task_switch_radius_px * mpp, sw);
    }
    let past = style.past_trail.to_linear();
    for piece in &scene.past_trails {
        polyline_in(mesh, piece, view, style.trail_width_px, past, false);
    }
    let trail = style.trail.to_linear();
    polyline_in(mesh, &scene.trail, view, style.trail_width_px, trail, false);
    let ghost = style.ghost.to_linear();
    let w = 0.75 * style.trail_width_px;
    polyline_in(mesh, &scene.ghost_trail, view, w, ghost, false);
    if let Some(region) = &scene.arm_region {
        arm::draw_region(mesh, region, style);
    }
    if scene.arm.is_some() {
        // The arm's reference tip under the arm, so the tip (drawn last) is always whole.
        reference_point(mesh, scene);
    }
    if let Some(t) = &scene.arm_target {
        arm::draw_outline(mesh, t, style.target, style.outline_width_px);
    }
    if let Some(g) = &scene.ghost_arm {
        arm::draw_outline(mesh, g, style.ghost, style.outline_width_px);
    }
    if let Some(a) = &scene.arm {
        arm::draw_arm(mesh, a, style);
    }
    if let Some(r) = &scene.robot {
        robot(mesh, r, scene);
    }
    if let Some(t) = &scene.target {
        constraint::robot_outline(mesh, t, style.target, style.outline_width_px);
    }
    if let Some(g) = &scene.ghost {
        constraint::robot_outline(mesh, g, style.ghost, style.outline_width_px);
    }
    if let Some(c) = &scene.ghost_constraint {
        constraint::draw_outline(mesh, c, style.ghost, style.outline_width_px);
    }
    if let Some(c) = &scene.constraint {
        constraint::draw_region(mesh, c, style);
    }
    draw_arrow(
        mesh,
        scene.nominal_arrow.as_ref(),
        style.arrow_width_px,
        style.nominal_arrow,
    );
    draw_arrow(
        mesh,
        scene.safety_arrow.as_ref(),
        style.arrow_width_px,
        style.safety_arrow,
    );
    if let Some(c) = &scene.constraint {
        constraint::draw_marks(mesh, c, style);
    } else if scene.arm.is_none() {
        reference_point(mesh, scene);
    }
}

/// The reference point's dot in a light ring, if the scene has one.
fn reference_point(mesh: &mut Mesh, scene: &Scene) {
    let Some(p) = scene.reference_point else {
        return;
    };
    let (style, mpp) = (&scene.style, mesh.metres_per_pixel());
    let ring = style.background.to_linear();
    mesh.disc(p, (style.reference_point_radius_px + 1.5) * mpp, ring);
    mesh.disc(
        p,
        style.reference_point_radius_px * mpp,
        style.reference_point.to_linear(),
    );
}

fn draw_arrow(mesh: &mut Mesh, arrow: Option<&Arrow>, width_px: f32, colour: Colour) {
    if let Some(a) = arrow {
        mesh.arrow(a, width_px, colour.to_linear());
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
