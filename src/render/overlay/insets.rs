//! The two error-space insets: the (e1, e2) plane with the κ1 circle and the
//! disk √(κ1² − e3²) the constraint leaves at the current heading error, and the
//! (ζ2,v, ζ2,ω) plane with κ2; each with its recent trail. For the arm: the joint-error plane
//! (rad) with the κ1 disk and the joint-rate errors (rad/s) with κ2.

use super::data::Hud;
use super::ink::{INK, MUTED, PANEL, PANEL_EDGE, egui_colour, font, margin32, rgba};
use crate::render::mesh::{MIN_SPACING_PX, SIMPLIFY_TOLERANCE_PX, simplify, thin};
use egui::{Align2, Color32, Pos2, Rect, Stroke, StrokeKind, pos2, vec2};

/// Draw the two error-space insets at `rects` ((e1, e2), then ζ2).
pub(super) fn insets(painter: &egui::Painter, rects: [Rect; 2], hud: &Hud) {
    let [step1, step2] = rects;
    let disk = hud.z1_is_e.then(|| hud.disk_radius());
    error_plane(
        painter,
        step1,
        &ErrorPlane {
            title: if hud.arm {
                "joint errors q_r − q (rad)"
            } else {
                "(e1, e2) m"
            },
            kappa: hud.kappa1,
            kappa_then: hud.kappa_then[0],
            disk,
            rho: hud.rho1,
            now: [hud.e[0], hud.e[1]],
            trail: &hud.e_trail,
            trail_colour: egui_colour(hud.geometry.style.trail),
        },
    );
    error_plane(
        painter,
        step2,
        &ErrorPlane {
            title: if hud.arm {
                "joint-rate errors ζ2 (rad/s)"
            } else {
                "(ζ2,v, ζ2,ω)"
            },
            kappa: hud.kappa2,
            kappa_then: hud.kappa_then[1],
            disk: Some(hud.kappa2),
            rho: hud.rho2,
            now: hud.z2,
            trail: &hud.z2_trail,
            trail_colour: egui_colour(hud.geometry.style.trail),
        },
    );
}

/// The (e1, e2) plane of the inset drawn at `inset`: its origin (points) and points per metre.
pub fn step1_plane(inset: Rect, hud: &Hud) -> (Pos2, f64) {
    let plot = plane_plot(inset);
    let extent = plane_extent(
        hud.kappa1,
        hud.kappa_then[0],
        &hud.e_trail,
        [hud.e[0], hud.e[1]],
    );
    (plot.center(), plane_scale(plot, extent))
}

/// The plotting area of an inset `r` (below its title, above its range note).
fn plane_plot(r: Rect) -> Rect {
    Rect::from_min_max(r.min + vec2(6.0, 20.0), r.max - vec2(6.0, 16.0))
}

/// Half the range a plane shows: 1.1 × the largest of κ, κ then and the trail's coordinates.
fn plane_extent(kappa: f64, kappa_then: f64, trail: &[[f64; 2]], now: [f64; 2]) -> f64 {
    let extent = trail
        .iter()
        .chain(std::iter::once(&now))
        .filter(|q| q[0].is_finite() && q[1].is_finite())
        .map(|q| q[0].abs().max(q[1].abs()))
        .fold(kappa.max(kappa_then), f64::max);
    if extent.is_finite() && extent > 0.0 {
        1.1 * extent
    } else {
        1.0
    }
}

/// Points per unit of a plane showing ±`half` in `plot`.
fn plane_scale(plot: Rect, half: f64) -> f64 {
    f64::from(plot.width().min(plot.height()) * 0.5) / half
}

/// One error-space inset's content.
struct ErrorPlane<'a> {
    title: &'a str,
    /// The tube radius κ (the dashed circle).
    kappa: f64,
    /// κ at the trail's start (a faint circle, when larger).
    kappa_then: f64,
    /// The allowed region's radius (filled in the margin colour), if known.
    disk: Option<f64>,
    rho: f64,
    now: [f64; 2],
    trail: &'a [[f64; 2]],
    trail_colour: Color32,
}

/// An error plane: axes through 0, the κ circle (dashed) and κ at the trail's start (faint),
/// the allowed disk (margin colour), the trail and the current point; the view spans the
/// circles and the trail.
fn error_plane(painter: &egui::Painter, r: Rect, p: &ErrorPlane<'_>) {
    painter.rect_filled(r, 4.0, PANEL);
    painter.rect_stroke(r, 4.0, Stroke::new(1.0, PANEL_EDGE), StrokeKind::Inside);
    painter.text(
        r.min + vec2(6.0, 4.0),
        Align2::LEFT_TOP,
        p.title,
        font(11.0),
        INK,
    );
    let plot = plane_plot(r);
    let c = plot.center();
    let half = plane_extent(p.kappa, p.kappa_then, p.trail, p.now);
    let k = plane_scale(plot, half);
    let to = |q: [f64; 2]| c + vec2((q[0] * k) as f32, (-q[1] * k) as f32);
    let plane = painter;
    let axis = Stroke::new(1.0, Color32::from_rgb(200, 203, 210));
    plane.line_segment([pos2(plot.min.x, c.y), pos2(plot.max.x, c.y)], axis);
    plane.line_segment([pos2(c.x, plot.min.y), pos2(c.x, plot.max.y)], axis);
    let colour = margin32(p.rho);
    let ppp = painter.pixels_per_point();
    if let Some(d) = p.disk {
        let ring = circle_points(c, (d * k) as f32, ppp);
        plane.add(egui::Shape::convex_polygon(
            ring.clone(),
            rgba(colour, 90),
            Stroke::NONE,
        ));
        plane.add(egui::Shape::closed_line(ring, Stroke::new(1.5, colour)));
    }
    if p.kappa_then > p.kappa * 1.01 {
        plane.add(egui::Shape::closed_line(
            circle_points(c, (p.kappa_then * k) as f32, ppp),
            Stroke::new(1.0, Color32::from_rgb(175, 178, 186)),
        ));
    }
    plane.extend(dashed_circle(
        c,
        (p.kappa * k) as f32,
        Stroke::new(1.0, INK),
        4.0,
        3.0,
    ));
    let trail: Vec<Pos2> = p
        .trail
        .iter()
        .filter(|q| q[0].is_finite() && q[1].is_finite())
        .map(|q| to(*q))
        .collect();
    let trail = drawn_points(&trail, ppp);
    if trail.len() >= 2 {
        plane.line(trail, Stroke::new(1.5, p.trail_colour));
    }
    if p.now[0].is_finite() && p.now[1].is_finite() {
        let at = to(p.now);
        plane.circle_filled(at, 4.0, if p.rho >= 1.0 { colour } else { INK });
        plane.circle_stroke(at, 4.0, Stroke::new(1.0, Color32::WHITE));
    }
    painter.text(
        pos2(r.min.x + 6.0, r.max.y - 3.0),
        Align2::LEFT_BOTTOM,
        format!("±{}  κ = {:.3}", trim_sig(half), p.kappa),
        font(10.0),
        MUTED,
    );
}

/// A circle about `c` of radius `r` (points) as a closed polygon whose sides stray at most
/// [`SIMPLIFY_TOLERANCE_PX`] from it at `ppp` pixels per point: egui's own circles take 128
/// points from a radius of 50 points, and a CPU rasteriser pays for every feathered side.
fn circle_points(c: Pos2, r: f32, ppp: f32) -> Vec<Pos2> {
    let r_px = (r * ppp).max(0.0);
    let sides = if r_px > SIMPLIFY_TOLERANCE_PX {
        (std::f32::consts::PI / (1.0 - SIMPLIFY_TOLERANCE_PX / r_px).acos()).ceil()
    } else {
        0.0
    };
    let n = (sides as usize).clamp(8, 128);
    (0..n)
        .map(|i| {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            c + vec2(a.cos(), a.sin()) * r
        })
        .collect()
}

/// A dashed circle about `c` of radius `r`: dashes `dash` long with `gap` between them
/// (points, along the circle from angle 0), each dash one chord (a 4-point dash on a circle of
/// 60 points strays 0.03 points from it; egui's dashes over a polygon break at its corners).
fn dashed_circle(c: Pos2, r: f32, stroke: Stroke, dash: f32, gap: f32) -> Vec<egui::Shape> {
    let length = std::f32::consts::TAU * r;
    if !(length.is_finite() && length > 0.0 && dash > 0.0 && gap >= 0.0) {
        return Vec::new();
    }
    let at = |s: f32| c + vec2((s / r).cos(), (s / r).sin()) * r;
    let mut shapes = Vec::new();
    let mut start = 0.0;
    while start < length {
        let end = (start + dash).min(length);
        shapes.push(egui::Shape::line_segment([at(start), at(end)], stroke));
        start += dash + gap;
    }
    shapes
}

/// `points` (points) as drawn: consecutive points closer than the scene's minimum spacing
/// dropped and the rest simplified to its tolerance, both in pixels at `ppp` (a trail that
/// rests on one spot is a few hundred copies of it).
fn drawn_points(points: &[Pos2], ppp: f32) -> Vec<Pos2> {
    let v: Vec<glam::Vec2> = points.iter().map(|p| glam::vec2(p.x, p.y)).collect();
    let per_px = 1.0 / ppp.max(f32::EPSILON);
    let v = thin(&v, MIN_SPACING_PX * per_px);
    simplify(&[&v], SIMPLIFY_TOLERANCE_PX * per_px)
        .into_iter()
        .map(|i| pos2(v[i].x, v[i].y))
        .collect()
}

/// Three significant digits.
fn trim_sig(x: f64) -> String {
    if x >= 1.0 {
        format!("{x:.2}")
    } else if x >= 0.1 {
        format!("{x:.3}")
    } else {
        format!("{x:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_polygons_stay_within_the_tolerance_with_fewer_sides_than_egui() {
        for (r, ppp) in [
            (60.0_f32, 1.0_f32),
            (48.9, 1.0),
            (4.0, 1.0),
            (60.0, 1.5),
            (30.0, 0.5),
        ] {
            let c = pos2(100.0, 50.0);
            let ring = circle_points(c, r, ppp);
            for (i, a) in ring.iter().enumerate() {
                let b = ring[(i + 1) % ring.len()];
                assert!(
                    ((*a - c).length() - r).abs() < 1e-3,
                    "vertex off the circle"
                );
                // The sagitta: how far the side's middle is inside the circle, in pixels.
                let inside_px = (r - (a.lerp(b, 0.5) - c).length()) * ppp;
                assert!(
                    inside_px <= SIMPLIFY_TOLERANCE_PX + 1e-4,
                    "r {r} ppp {ppp}: {inside_px}"
                );
            }
            if r * ppp >= 50.0 {
                assert!(ring.len() < 64, "r {r} ppp {ppp}: {} sides", ring.len());
            }
        }
        assert_eq!(circle_points(pos2(0.0, 0.0), f32::NAN, 1.0).len(), 8);
    }

    #[test]
    fn dashes_are_chords_on_the_circle_at_the_pattern_s_period() {
        let (c, r) = (pos2(10.0, 20.0), 60.0_f32);
        let shapes = dashed_circle(c, r, Stroke::new(1.0, INK), 4.0, 3.0);
        let period = 7.0;
        let expected = (std::f32::consts::TAU * r / period).ceil() as usize;
        assert_eq!(shapes.len(), expected);
        for s in &shapes {
            let egui::Shape::LineSegment { points, .. } = s else {
                panic!("a dash is one segment: {s:?}");
            };
            for p in points {
                assert!(((*p - c).length() - r).abs() < 1e-3);
            }
            assert!((points[1] - points[0]).length() <= 4.0 + 1e-3);
        }
        assert!(dashed_circle(c, f32::NAN, Stroke::new(1.0, INK), 4.0, 3.0).is_empty());
        assert!(dashed_circle(c, 0.0, Stroke::new(1.0, INK), 4.0, 3.0).is_empty());
    }

    #[test]
    fn a_trail_resting_on_one_spot_is_drawn_as_one_short_line() {
        let trail = vec![pos2(886.0, 629.7); 300];
        assert!(drawn_points(&trail, 1.0).len() <= 2);
        // A moving trail keeps its ends and its shape.
        let arc: Vec<Pos2> = (0..300)
            .map(|i| {
                let a = i as f32 * 0.01;
                pos2(700.0 + 40.0 * a.cos(), 600.0 + 40.0 * a.sin())
            })
            .collect();
        let drawn = drawn_points(&arc, 1.0);
        assert_eq!(drawn.first(), arc.first());
        assert_eq!(drawn.last(), arc.last());
        assert!(
            drawn.len() > 5 && drawn.len() < 100,
            "{} points",
            drawn.len()
        );
    }
}
