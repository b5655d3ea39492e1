//! The step-1 constraint as it is, drawn about the reference point: ‖ζ1‖ < κ1(t) with
//! ζ1 = (e1, e2, e3) (the robot-frame error model, eq. 33) allows the robot's position only
//! inside the disk of radius √(κ1² − e3²) about the reference point, given the heading error
//! e3 it has now, and its heading only inside the wedge ψ_r ± κ1. (With the look-ahead error
//! model ζ1 is the look-ahead point minus the reference, so the disk has radius κ1 and holds
//! that point.) [`Constraint`] is the data (in [`super::scene`]); [`draw_region`],
//! [`draw_marks`] and [`draw_outline`] tessellate it.

use glam::Vec2;

use super::mesh::Mesh;
use super::scene::{
    Arrow, Colour, Constraint, Robot, Style, margin_colour, robot_body_half_extents,
};

/// Colour of the disk's and wedge's fill and edge for margin ratio `rho`.
pub(super) fn colours(style: &Style, rho: f32) -> ([f32; 4], [f32; 4], [f32; 4]) {
    let base = margin_colour(rho);
    let fill = base.with_alpha(style.constraint_fill_alpha).to_linear();
    let edge = base
        .lerp(Colour::rgb(0, 0, 0), style.constraint_edge_darken)
        .with_alpha(255)
        .to_linear();
    // The wedge's edges: darker still, so a measurement of the disk edge by colour sees only
    // the disk.
    let wedge = base
        .lerp(
            Colour::rgb(0, 0, 0),
            0.5 * (1.0 + style.constraint_edge_darken),
        )
        .with_alpha(200)
        .to_linear();
    (fill, edge, wedge)
}

/// A circle of `r` about `c` as a closed polyline fine enough at `mpp` metres per pixel.
fn circle(c: Vec2, r: f32, mpp: f32) -> Vec<Vec2> {
    let n = ((r / mpp.max(1e-9)) * 1.2).ceil().clamp(16.0, 256.0) as usize;
    super::scene::circle_polyline(c, r, n)
}

/// The allowed region: the disk (or a cross when no position is allowed) and the heading
/// wedge, in the margin colour. [`draw_marks`] draws the error vector and the points on top
/// (after the command arrows, so nothing hides them).
pub fn draw_region(mesh: &mut Mesh, c: &Constraint, style: &Style) {
    let mpp = mesh.metres_per_pixel();
    let (fill, edge, wedge_edge) = colours(style, c.rho);
    match c.disk_radius() {
        Some(r) => {
            mesh.disc(c.centre, r, fill);
            mesh.polyline(
                &circle(c.centre, r, mpp),
                style.constraint_edge_width_px,
                edge,
                true,
            );
        }
        None => {
            // |e3| ≥ κ1: no position satisfies the constraint.
            let d = 2.5 * style.reference_point_radius_px * mpp;
            for s in [1.0f32, -1.0] {
                mesh.polyline(
                    &[
                        c.centre + Vec2::new(-d, -d * s),
                        c.centre + Vec2::new(d, d * s),
                    ],
                    style.constraint_edge_width_px * 1.25,
                    edge,
                    false,
                );
            }
        }
    }
    if let Some(e3) = c.heading_error {
        wedge(mesh, c, e3, fill, wedge_edge, style);
    }
}

/// The error vector from the reference point to the constrained point, the constrained point
/// (a small dark dot) and the reference point on top of both.
pub fn draw_marks(mesh: &mut Mesh, c: &Constraint, style: &Style) {
    let mpp = mesh.metres_per_pixel();
    let err = c.error();
    if err.length() > 2.0 * mpp {
        mesh.arrow(
            &Arrow {
                from: c.centre,
                vector: err,
            },
            0.8 * style.arrow_width_px,
            style.error_vector.to_linear(),
        );
    }
    let ring = style.background.to_linear();
    let r = style.reference_point_radius_px;
    // The constrained point (the robot's centre): a small dark dot in a light ring.
    mesh.disc(c.point, 0.75 * r * mpp, ring);
    mesh.disc(c.point, 0.5 * r * mpp, style.robot_wheels.to_linear());
    mesh.disc(c.centre, (r + 1.5) * mpp, ring);
    mesh.disc(c.centre, r * mpp, style.reference_point.to_linear());
}

/// The heading wedge ψ_r ± κ1 about the reference point and the robot's heading ψ = ψ_r − e3
/// as a line from the same point (inside the wedge while |e3| < κ1).
fn wedge(mesh: &mut Mesh, c: &Constraint, e3: f32, fill: [f32; 4], edge: [f32; 4], s: &Style) {
    let mpp = mesh.metres_per_pixel();
    let r = s.wedge_radius_px * mpp;
    let half = c.kappa1.clamp(0.0, std::f32::consts::PI);
    let dir = |a: f32| Vec2::new(a.cos(), a.sin());
    if half > 1e-4 {
        // A fan of triangles (a wedge wider than π is not convex).
        let n = ((half * r / mpp) / 3.0).ceil().clamp(2.0, 64.0) as usize;
        let pts: Vec<Vec2> = (0..=n)
            .map(|i| c.centre + dir(c.heading - half + 2.0 * half * i as f32 / n as f32) * r)
            .collect();
        let light = [fill[0], fill[1], fill[2], fill[3] * 0.6];
        for w in pts.windows(2) {
            mesh.triangle(c.centre, w[0], w[1], light);
        }
        let w = 0.6 * s.constraint_edge_width_px;
        mesh.polyline(&[c.centre, pts[0]], w, edge, false);
        mesh.polyline(&[c.centre, pts[n]], w, edge, false);
        mesh.polyline(&pts, w, edge, false);
    }
    let psi = c.heading - e3;
    mesh.polyline(
        &[c.centre, c.centre + dir(psi) * (1.15 * r)],
        s.constraint_edge_width_px,
        s.robot_heading
            .lerp(Colour::rgb(0, 0, 0), 0.35)
            .with_alpha(255)
            .to_linear(),
        false,
    );
}

/// The disk as an outline only (the ghost's constraint): no fill, so it hides nothing.
pub fn draw_outline(mesh: &mut Mesh, c: &Constraint, colour: Colour, width_px: f32) {
    let mpp = mesh.metres_per_pixel();
    if let Some(r) = c.disk_radius() {
        mesh.polyline(
            &circle(c.centre, r, mpp),
            width_px,
            colour.to_linear(),
            true,
        );
    }
}

/// Outline of a robot (body rectangle and heading nose) as two closed polylines, at its pose.
pub fn robot_outline(mesh: &mut Mesh, robot: &Robot, colour: Colour, width_px: f32) {
    let c = robot.position();
    let f = Vec2::new(robot.psi.cos(), robot.psi.sin());
    let l = Vec2::new(-f.y, f.x);
    let at = |u: f32, v: f32| c + f * u + l * v;
    let (bl, bw) = robot_body_half_extents(robot);
    let ha = robot.half_axle;
    let colour = colour.to_linear();
    mesh.polyline(
        &[at(-bl, -bw), at(bl, -bw), at(bl, bw), at(-bl, bw)],
        width_px,
        colour,
        true,
    );
    // Wheels as short bars at ±R: where the real robot's contact points are.
    for side in [-1.0f32, 1.0] {
        let v = side * ha;
        mesh.polyline(
            &[at(-robot.wheel_radius, v), at(robot.wheel_radius, v)],
            width_px * 1.6,
            colour,
            false,
        );
    }
    mesh.polyline(
        &[at(bl, 0.4 * ha), at(bl + 0.65 * ha, 0.0), at(bl, -0.4 * ha)],
        width_px,
        colour,
        false,
    );
}
