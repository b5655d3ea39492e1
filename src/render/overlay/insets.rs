//! The two error-space insets: the (e1, e2) plane with the κ1 circle and the
//! disk √(κ1² − e3²) the constraint leaves at the current heading error, and the
//! (ζ2,v, ζ2,ω) plane with κ2; each with its recent trail. For the arm: the joint-error plane
//! (rad) with the κ1 disk and the joint-rate errors (rad/s) with κ2.

use super::data::Hud;
use super::ink::{INK, MUTED, PANEL, PANEL_EDGE, egui_colour, font, margin32, rgba};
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
    if let Some(d) = p.disk {
        let rad = (d * k) as f32;
        plane.circle_filled(c, rad, rgba(colour, 90));
        plane.circle_stroke(c, rad, Stroke::new(1.5, colour));
    }
    if p.kappa_then > p.kappa * 1.01 {
        plane.circle_stroke(
            c,
            (p.kappa_then * k) as f32,
            Stroke::new(1.0, Color32::from_rgb(175, 178, 186)),
        );
    }
    let rk = (p.kappa * k) as f32;
    let circle: Vec<Pos2> = (0..=96)
        .map(|i| {
            let a = i as f32 / 96.0 * std::f32::consts::TAU;
            c + vec2(a.cos(), a.sin()) * rk
        })
        .collect();
    plane.extend(egui::Shape::dashed_line(
        &circle,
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
