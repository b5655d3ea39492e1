//! The two-link arm drawn as it is (issue 23): links at real size from the base mount at the
//! origin, the joints and the tip, the reference pose q_r as an outline, and the step-1
//! constraint as it is, the end-effector positions ‖q − q_r‖ < κ1 allows ([`ArmRegion`]: the
//! disk's image under the forward kinematics, which the adapter computed) filled in the
//! margin colour the robot's constraint disk uses. [`ArmPose`] and [`ArmRegion`] are the data
//! (in [`super::scene`]); the functions here only tessellate points.

use glam::Vec2;

use super::constraint;
use super::mesh::Mesh;
use super::scene::{ArmPose, ArmRegion, Colour, Style};

/// The allowed region: its polar grid filled (hard-edged quads, so no seam doubles the alpha)
/// and its boundary outlined, in the margin colour of ρ.
pub fn draw_region(mesh: &mut Mesh, region: &ArmRegion, style: &Style) {
    let (fill, edge, _) = constraint::colours(style, region.rho);
    for pair in region.rings.windows(2) {
        let (inner, outer) = (&pair[0], &pair[1]);
        for i in 0..inner.len().min(outer.len()).saturating_sub(1) {
            mesh.quad(inner[i], outer[i], outer[i + 1], inner[i + 1], fill);
        }
    }
    if let Some(boundary) = region.rings.last() {
        mesh.polyline(boundary, style.constraint_edge_width_px, edge, true);
    }
}

/// The fixed mount under the base: a trapezoid and a ground line with hatches.
fn mount(mesh: &mut Mesh, base: Vec2, w: f32, style: &Style) {
    let dark = style.robot_wheels.to_linear();
    let (top, bottom, h) = (0.9 * w, 1.8 * w, 1.6 * w);
    mesh.convex_polygon(
        &[
            base + Vec2::new(-top, 0.0),
            base + Vec2::new(top, 0.0),
            base + Vec2::new(bottom, -h),
            base + Vec2::new(-bottom, -h),
        ],
        dark,
    );
    let ground = base.y - h;
    let width = style.outline_width_px;
    let (l, r) = (base.x - 2.6 * w, base.x + 2.6 * w);
    mesh.polyline(
        &[Vec2::new(l, ground), Vec2::new(r, ground)],
        width,
        dark,
        false,
    );
    let n = 6;
    for k in 0..=n {
        let x = l + (r - l) * k as f32 / n as f32;
        mesh.polyline(
            &[
                Vec2::new(x, ground),
                Vec2::new(x - 0.6 * w, ground - 0.6 * w),
            ],
            0.75 * width,
            dark,
            false,
        );
    }
}

/// A link from `a` to `b` of width `w` (m): a translucent bar in an opaque outline.
fn link(mesh: &mut Mesh, a: Vec2, b: Vec2, w: f32, style: &Style) {
    let d = (b - a).normalize_or_zero();
    let n = Vec2::new(-d.y, d.x) * (0.5 * w);
    let bar = [a - n, b - n, b + n, a + n];
    let fill = style.robot_body.with_alpha(style.robot_fill_alpha);
    mesh.convex_polygon(&bar, fill.to_linear());
    mesh.polyline(
        &bar,
        0.6 * style.robot_outline_width_px,
        style.robot_body.to_linear(),
        true,
    );
}

/// The arm: the mount, both links, the joints (dark discs) and the tip (a disc in the nose
/// colour of the robot, on top, with a small dark dot at the tip point).
pub fn draw_arm(mesh: &mut Mesh, arm: &ArmPose, style: &Style) {
    let w = arm.link_width();
    if !(w.is_finite() && w > 0.0) {
        return;
    }
    mount(mesh, arm.base, w, style);
    link(mesh, arm.base, arm.elbow, w, style);
    link(mesh, arm.elbow, arm.tip, w, style);
    let dark = style.robot_wheels.to_linear();
    let ring = style.background.to_linear();
    for j in [arm.base, arm.elbow] {
        mesh.disc(j, 0.42 * w, dark);
        mesh.disc(j, 0.18 * w, ring);
    }
    mesh.disc(arm.tip, 0.5 * w, style.robot_heading.to_linear());
    mesh.disc(arm.tip, 0.12 * w, dark);
}

/// An arm as an outline only (the reference pose, the ghost): the two links as a line with a
/// ring at the elbow and at the tip, in `colour`.
pub fn draw_outline(mesh: &mut Mesh, arm: &ArmPose, colour: Colour, width_px: f32) {
    let c = colour.to_linear();
    mesh.polyline(&[arm.base, arm.elbow, arm.tip], width_px, c, false);
    let r = 0.3 * arm.link_width();
    for p in [arm.elbow, arm.tip] {
        mesh.polyline(&super::scene::circle_polyline(p, r, 24), width_px, c, true);
    }
}
