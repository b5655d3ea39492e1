//! The info box (time, task, controller, κ) and the margin gauges ‖ζ1‖/κ1, ‖ζ2‖/κ2 in the
//! scene's margin colours.

use super::data::Hud;
use super::ink::{INK, MUTED, PAD, PANEL, PANEL_EDGE, font, margin32};
use crate::render::scene::MARGIN_AMBER_AT;
use egui::{Align2, Color32, Pos2, Rect, Stroke, StrokeKind, Vec2, pos2, vec2};

/// The info box's content: its lines (text, colour, size) and its gauges (label, ρ).
pub(super) struct InfoBox {
    lines: Vec<(String, Color32, f32)>,
    gauges: Vec<(&'static str, f64)>,
}

/// The info box's width (points).
const WIDTH: f32 = 250.0;
/// A gauge's row height (points).
const GAUGE_H: f32 = 20.0;

/// A text line's height at font `size` (points).
fn line_h(size: f32) -> f32 {
    size + 4.0
}

impl InfoBox {
    /// Time and the gauges; with `long`, also task, controller and κ.
    pub(super) fn new(hud: &Hud, long: bool) -> InfoBox {
        let mut lines: Vec<(String, Color32, f32)> =
            vec![(format!("t = {:.2} s", hud.t), INK, 17.0)];
        if long {
            lines.push((
                format!(
                    "task {}/{}: {}",
                    hud.task + 1,
                    hud.task_names.len(),
                    hud.task_name()
                ),
                INK,
                13.0,
            ));
            let ghost = hud
                .ghost
                .as_ref()
                .map_or(String::new(), |g| format!("   ghost: {}", g.name));
            lines.push((format!("controller: {}{ghost}", hud.controller), INK, 13.0));
            lines.push((
                if hud.arm {
                    format!("κ1 = {:.3} rad   κ2 = {:.3} rad/s", hud.kappa1, hud.kappa2)
                } else {
                    format!("κ1 = {:.3} m   κ2 = {:.3}", hud.kappa1, hud.kappa2)
                },
                MUTED,
                13.0,
            ));
        }
        let mut gauges = vec![("‖ζ1‖/κ1", hud.rho1), ("‖ζ2‖/κ2", hud.rho2)];
        if let Some(g) = &hud.ghost {
            gauges.push(("ghost ‖ζ1‖/κ1", g.rho1));
            gauges.push(("ghost ‖ζ2‖/κ2", g.rho2));
        }
        InfoBox { lines, gauges }
    }

    /// The box's size (points).
    pub(super) fn size(&self) -> Vec2 {
        let text: f32 = self.lines.iter().map(|l| line_h(l.2)).sum();
        vec2(WIDTH, text + self.gauges.len() as f32 * GAUGE_H + 2.0 * PAD)
    }

    /// Paint the box at `panel` (of [`InfoBox::size`]).
    pub(super) fn paint(&self, painter: &egui::Painter, panel: Rect) {
        painter.rect_filled(panel, 4.0, PANEL);
        painter.rect_stroke(panel, 4.0, Stroke::new(1.0, PANEL_EDGE), StrokeKind::Inside);
        let mut y = panel.min.y + PAD;
        let x = panel.min.x + PAD;
        for (text, colour, size) in &self.lines {
            painter.text(pos2(x, y), Align2::LEFT_TOP, text, font(*size), *colour);
            y += line_h(*size);
        }
        for (label, rho) in &self.gauges {
            gauge(painter, pos2(x, y), WIDTH - 2.0 * PAD, label, *rho);
            y += GAUGE_H;
        }
    }
}

/// Full scale of the gauges (ρ).
const GAUGE_MAX: f64 = 1.25;

/// One margin gauge: label, bar to [`GAUGE_MAX`] with ticks at amber and at the limit 1, value.
fn gauge(painter: &egui::Painter, at: Pos2, width: f32, label: &str, rho: f64) {
    let label_w = 92.0;
    let value_w = 44.0;
    painter.text(
        at + vec2(0.0, 7.0),
        Align2::LEFT_CENTER,
        label,
        font(12.0),
        INK,
    );
    let bar = Rect::from_min_size(
        at + vec2(label_w, 2.0),
        vec2(width - label_w - value_w, 11.0),
    );
    painter.rect_filled(bar, 2.0, Color32::from_rgb(228, 230, 234));
    let frac = if rho.is_finite() {
        (rho / GAUGE_MAX).clamp(0.0, 1.0) as f32
    } else {
        1.0
    };
    let fill = Rect::from_min_max(bar.min, pos2(bar.min.x + frac * bar.width(), bar.max.y));
    painter.rect_filled(fill, 2.0, margin32(rho));
    for (mark, w) in [(f64::from(MARGIN_AMBER_AT), 1.0), (1.0, 2.0)] {
        let x = bar.min.x + (mark / GAUGE_MAX) as f32 * bar.width();
        painter.line_segment(
            [pos2(x, bar.min.y - 2.0), pos2(x, bar.max.y + 2.0)],
            Stroke::new(w, INK),
        );
    }
    painter.rect_stroke(bar, 2.0, Stroke::new(1.0, MUTED), StrokeKind::Inside);
    let text = if rho.is_finite() {
        format!("{rho:.3}")
    } else {
        "—".into()
    };
    painter.text(
        pos2(bar.max.x + 6.0, at.y + 7.0),
        Align2::LEFT_CENTER,
        text,
        font(12.0),
        if rho >= 1.0 { margin32(rho) } else { INK },
    );
}
