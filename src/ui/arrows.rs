//! The control made visible: the nominal, learned and safety parts of α̂ (eq. 13: α̂ =
//! α_nominal + actor − (λ1/2)R1⁻¹g1ᵀ∇b1) as three labelled arrows at the robot, and of τ
//! (eq. 24, 18) as three arrows in an inset, drawn over the scene view. Each part has its own
//! scale, a 1-2-5 factor that keeps its arrow between 20 and 50 points long, and the legend
//! says it: a safety part of 0.001 m/s is as visible as a nominal part of 0.5 m/s, and the
//! legend tells them apart.
//!
//! A 2-vector part is drawn in the robot frame: α̂ = (v, ω) as v forward and ω to the left
//! (1 rad/s drawn like 1 m/s); τ = (τr, τl) as the common torque (τr + τl)/2 forward and the
//! differential (τr − τl)/2 to the left (it turns the robot left).
//!
//! The arm: α̂'s parts are joint rates, drawn per joint as straight arrows from the joint
//! (base, elbow) perpendicular to the link it turns, counter-clockwise positive, one factor
//! per part for both joints (so the joints compare); τ = (τ1, τ2) in the inset as τ1 up and
//! τ2 left.

use super::App;
use egui::{Color32, Pos2, Rect, Stroke, pos2, vec2};
use nalgebra::Vector2;

/// Points per unit at factor 1.
pub const BASE_PX_PER_UNIT: f32 = 100.0;
/// An arrow is drawn at most this long (points); its factor is the 1-2-5 number that brings
/// it closest below.
pub const TARGET_PX: f32 = 50.0;

/// The colours of the three parts (nominal, learned, safety).
pub const COLOURS: [Color32; 3] = [
    Color32::from_rgb(20, 150, 150),
    Color32::from_rgb(150, 70, 200),
    Color32::from_rgb(220, 40, 40),
];
/// Their names.
pub const NAMES: [&str; 3] = ["nominal", "learned", "safety"];

/// The 1-2-5 factor f such that |u|·BASE·f is at most [`TARGET_PX`] and more than 0.4 of it;
/// None for a zero (or non-finite) part.
pub fn factor(magnitude: f64) -> Option<f64> {
    if !(magnitude.is_finite() && magnitude > 1e-12) {
        return None;
    }
    let want = f64::from(TARGET_PX) / (magnitude * f64::from(BASE_PX_PER_UNIT));
    let decade = 10f64.powf(want.log10().floor());
    let f = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|f| *f <= want * (1.0 + 1e-12))
        .unwrap_or(decade);
    Some(f)
}

/// A factor as text: ×0.5, ×20, ×2000, ×1e-4.
pub fn factor_text(f: f64) -> String {
    if (0.01..1e5).contains(&f) {
        format!("×{}", (f * 1000.0).round() / 1000.0)
    } else {
        format!("×{f:.0e}")
    }
}

/// The three parts of α̂ and of τ at the last step, as robot-frame vectors (forward, left);
/// for the arm as they are, per joint (α̂ in rad/s, τ = [τ1, τ2] in N·m).
pub fn parts(app: &App) -> ([Vector2<f64>; 3], [Vector2<f64>; 3]) {
    let c = &app.run.shown().last.command;
    let arm = super::push::arm_kinematics(app.run.sim()).is_some();
    let tau = |t: Vector2<f64>| {
        if arm {
            t
        } else {
            Vector2::new(0.5 * (t.x + t.y), 0.5 * (t.x - t.y))
        }
    };
    (
        [c.alpha_nominal, c.alpha_learned, c.alpha_safety],
        [tau(c.tau_nominal), tau(c.tau_learned), tau(c.tau_safety)],
    )
}

/// Draw three parts from `origin` with forward along `fwd` (a unit screen vector), each named
/// past its tip when `labelled` (away from its rectangles where it can: the overlay's boxes);
/// their factors, for the legend.
fn draw_parts(
    painter: &egui::Painter,
    origin: Pos2,
    fwd: egui::Vec2,
    parts: &[Vector2<f64>; 3],
    labelled: Option<&[Rect]>,
) -> [Option<f64>; 3] {
    let left = vec2(fwd.y, -fwd.x);
    let mut factors = [None; 3];
    let mut labels = labelled.map(<[Rect]>::to_vec).unwrap_or_default();
    for (k, p) in parts.iter().enumerate() {
        let Some(f) = factor(p.norm()) else {
            continue;
        };
        factors[k] = Some(f);
        let s = (f * f64::from(BASE_PX_PER_UNIT)) as f32;
        let d = fwd * (p.x as f32 * s) + left * (p.y as f32 * s);
        painter.arrow(origin, d, Stroke::new(2.5, COLOURS[k]));
        if labelled.is_some() {
            label(
                painter,
                &mut labels,
                origin + d,
                d,
                NAMES[k].to_string(),
                COLOURS[k],
            );
        }
    }
    factors
}

/// The arm's α̂ parts at its joints: part k's component j (rad/s) as a straight arrow from joint
/// j perpendicular to link j, counter-clockwise positive (where that joint's rate moves the
/// link), each part with one factor for both joints (from its norm); the factors, for the
/// legend. `joints` are the base and the elbow on screen, `links` the screen directions of
/// links 1 and 2; the labels keep off the `avoid` rectangles (the overlay's boxes) where they can.
fn draw_joint_parts(
    painter: &egui::Painter,
    joints: [Pos2; 2],
    links: [egui::Vec2; 2],
    parts: &[Vector2<f64>; 3],
    avoid: &[Rect],
) -> [Option<f64>; 3] {
    let mut factors = [None; 3];
    let mut labels = avoid.to_vec();
    for (k, p) in parts.iter().enumerate() {
        let Some(f) = factor(p.norm()) else {
            continue;
        };
        factors[k] = Some(f);
        let s = (f * f64::from(BASE_PX_PER_UNIT)) as f32;
        for j in 0..2 {
            // Counter-clockwise in the world is the link's left; screen y points down.
            let left = vec2(links[j].y, -links[j].x);
            let d = left * (p[j] as f32 * s);
            if d.length() < 1.0 {
                continue;
            }
            painter.arrow(joints[j], d, Stroke::new(2.5, COLOURS[k]));
            let text = format!("{} q{}'", NAMES[k], j + 1);
            label(painter, &mut labels, joints[j] + d, d, text, COLOURS[k]);
        }
    }
    factors
}

/// How far past an arrow's tip its label is centred (points), at the nearest.
const LABEL_OFFSET: f32 = 12.0;
/// How much farther out along its arrow a label moves while it would cover an earlier one or
/// an overlay box (points), and how many times at most; then it tries beside those places.
const LABEL_STEP: f32 = 10.0;
const LABEL_TRIES: usize = 6;

/// Write an arrow's label `text` past its `tip` along its direction `d`: at the nearest of the
/// places out along the arrow (then beside it) that is inside the painter's clip and covers none
/// of the `placed` rectangles (earlier labels, the overlay's boxes), adding it to them. Where
/// there is none the label is left out: the part's colour still names it (the τ legend's lines).
fn label(
    painter: &egui::Painter,
    placed: &mut Vec<Rect>,
    tip: Pos2,
    d: egui::Vec2,
    text: String,
    colour: Color32,
) {
    let galley = painter.layout_no_wrap(text, egui::FontId::proportional(11.0), colour);
    let size = galley.size();
    let along = d.normalized();
    let side = along.rot90() * (size.y + 2.0);
    let free = [0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0]
        .into_iter()
        .flat_map(|beside| {
            (0..LABEL_TRIES).map(move |i| {
                Rect::from_center_size(
                    tip + along * (LABEL_OFFSET + LABEL_STEP * i as f32) + side * beside,
                    size,
                )
            })
        })
        // A point's margin: the glyphs' ink may reach a little past the row's box.
        .find(|r| {
            painter.clip_rect().contains_rect(*r)
                && placed.iter().all(|p| !p.intersects(r.expand(1.0)))
        });
    if let Some(rect) = free {
        placed.push(rect);
        painter.galley(rect.min, galley, colour);
    }
}
/// How far the τ inset's arrows reach from their origin (points): the longest arrow and its
/// stroke. The inset's arrows carry no labels: its lines below them name each part in its
/// colour.
const INSET_REACH: f32 = TARGET_PX + 2.0;
/// The τ inset's line spacing and margin (points).
const INSET_LINE_H: f32 = 11.0;
const INSET_PAD: f32 = 6.0;
/// The τ inset's lines of text: two saying what the arrows are (above them), one per part and
/// the scale (below them).
const INSET_LINES: f32 = 6.0;

/// The size of the arrows' legend, the τ inset (points): its lines of text and, between them,
/// room for the arrows at any angle, so no arrow or label lands on the text.
pub const LEGEND_SIZE: egui::Vec2 = vec2(
    190.0,
    2.0 * INSET_PAD + INSET_LINES * INSET_LINE_H + 2.0 * INSET_REACH,
);

/// The arrows are drawn: asked for, and the run has made a step.
pub fn shown(app: &App) -> bool {
    app.view.control_arrows && app.run.sim().step_index > 0
}

/// Paint the arrows over the scene view `rect`, and their legend (the τ inset) at `legend`.
pub fn paint(app: &mut App, ui: &egui::Ui, rect: Rect, legend: Rect) {
    if !shown(app) {
        return;
    }
    let px = app.view.scene_size_px;
    let ppp = ui.ctx().pixels_per_point();
    let camera = app.camera(px[0] as f32 / px[1].max(1) as f32);
    let q = app.run.sim().plant.x1();
    let to_screen = |x: f64, y: f64| {
        let p = camera.world_to_pixel(glam::vec2(x as f32, y as f32), px[0], px[1]);
        rect.min + vec2(p.x / ppp, p.y / ppp)
    };
    // Screen y points down: an angle a (counter-clockwise from +x) is (cos a, −sin a).
    let screen_dir = |a: f64| vec2(a.cos() as f32, -(a.sin() as f32));
    let (alpha, tau) = parts(app);
    let painter = ui.painter_at(rect);
    let arm = super::push::arm_kinematics(app.run.sim());
    // The labels keep off the overlay's boxes, placed before the arrows are drawn.
    let boxes: Vec<Rect> = app.view.overlay_boxes.iter().map(|(_, r)| *r).collect();
    let fa = match &arm {
        Some(k) => {
            let elbow = k.elbow(q.x);
            draw_joint_parts(
                &painter,
                [to_screen(0.0, 0.0), to_screen(elbow.x, elbow.y)],
                [screen_dir(q.x), screen_dir(q.x + q.y)],
                &alpha,
                &boxes,
            )
        }
        None => draw_parts(
            &painter,
            to_screen(q.x, q.y),
            screen_dir(q.z),
            &alpha,
            Some(&boxes),
        ),
    };
    // The τ inset: forward up.
    let inset = legend;
    painter.rect_filled(inset, 4.0, Color32::from_black_alpha(170));
    let above = 2.0 * INSET_LINE_H;
    let centre = pos2(
        inset.center().x,
        inset.min.y + INSET_PAD + above + INSET_REACH,
    );
    let ft = draw_parts(&painter, centre, vec2(0.0, -1.0), &tau, None);
    let mut lines = if arm.is_some() {
        vec![
            "α̂ parts at each joint: across its link, CCW +".to_string(),
            "τ parts here: τ1 up, τ2 left".to_string(),
        ]
    } else {
        vec![
            "α̂ parts at the robot: v forward, ω left".to_string(),
            "τ parts here: (τr+τl)/2 up, (τr−τl)/2 left".to_string(),
        ]
    };
    for k in 0..3 {
        let f = |x: Option<f64>| x.map_or("≈ 0".to_string(), factor_text);
        lines.push(format!("{}: α̂ {}, τ {}", NAMES[k], f(fa[k]), f(ft[k])));
    }
    lines.push(format!(
        "{BASE_PX_PER_UNIT:.0} pt per m/s, rad/s, N·m × the factor"
    ));
    for (i, line) in lines.iter().enumerate() {
        let colour = if (2..5).contains(&i) {
            COLOURS[i - 2]
        } else {
            Color32::WHITE
        };
        // The first two lines above the arrows, the rest below them.
        let y = if i < 2 {
            INSET_PAD + INSET_LINE_H * i as f32
        } else {
            INSET_PAD + above + 2.0 * INSET_REACH + INSET_LINE_H * (i - 2) as f32
        };
        painter.text(
            pos2(inset.min.x + INSET_PAD, inset.min.y + y),
            egui::Align2::LEFT_TOP,
            line,
            egui::FontId::proportional(10.0),
            colour,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_part_is_drawn_between_20_and_50_points_with_a_1_2_5_factor() {
        for k in -60..=40 {
            let m = 10f64.powf(k as f64 / 10.0);
            let f = factor(m).expect("a factor");
            let len = m * f * f64::from(BASE_PX_PER_UNIT);
            assert!((20.0 - 1e-9..=50.0 + 1e-9).contains(&len), "{m}: {len}");
            let mantissa = f / 10f64.powf(f.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|x| (mantissa - x).abs() < 1e-9),
                "{f}"
            );
        }
        assert_eq!(factor(0.0), None);
        assert_eq!(factor_text(20.0), "×20");
        assert_eq!(factor_text(0.5), "×0.5");
    }
}
