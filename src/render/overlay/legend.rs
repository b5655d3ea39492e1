//! The legend (what each colour, arrow and marker of the scene means) and the labels of what
//! the scene drew: its scale bars' lengths and its task-switch marks.

use super::data::Hud;
use super::ink::{INK, PAD, PANEL, PANEL_EDGE, egui_colour, font, margin32, rgba};
use crate::render::layout::ScaleBar;
use crate::render::scene::{Colour, MARGIN_AMBER_AT, MARGIN_SAFE, Style};
use egui::{Color32, Galley, Rect, Stroke, StrokeKind, Vec2, pos2, vec2};
use std::sync::Arc;

/// How a legend entry's sample is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Swatch {
    /// A line sample.
    Line,
    /// A filled dot.
    Dot,
    /// An arrow.
    Arrow,
    /// A filled band (the tube): its colour blends from the first to the second colour.
    Band,
    /// A small robot body.
    Body,
    /// A robot outline (the target, the ghost).
    Outline,
}

/// One line of the legend: a sample and what it means. Push more to [`legend_entries`]'s
/// output to extend it.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub swatch: Swatch,
    pub colour: Color32,
    pub label: String,
}

/// One legend line: its swatch in `colour`, then `label`.
fn entry(swatch: Swatch, colour: Colour, label: &str) -> LegendEntry {
    LegendEntry {
        swatch,
        colour: egui_colour(colour),
        label: label.to_string(),
    }
}

/// What each colour, arrow and marker of the scene means, in `style`'s colours.
pub fn legend_entries(style: &Style, ghost: bool) -> Vec<LegendEntry> {
    let mut out = vec![
        entry(
            Swatch::Body,
            style.robot_body,
            "robot, real size (nose: heading)",
        ),
        entry(
            Swatch::Outline,
            style.target,
            "target: the reference pose now",
        ),
        entry(
            Swatch::Band,
            MARGIN_SAFE,
            "allowed region ‖ζ1‖ < κ1: green, amber, red",
        ),
        entry(
            Swatch::Arrow,
            style.error_vector,
            "error: reference point to robot",
        ),
        entry(Swatch::Line, style.reference, "current task's path"),
        entry(Swatch::Line, style.other_reference, "other tasks' paths"),
        entry(Swatch::Line, style.trail, "trail in this task"),
        entry(Swatch::Line, style.past_trail, "trail in earlier tasks"),
        entry(
            Swatch::Arrow,
            style.nominal_arrow,
            "command: nominal + learned (1 s)",
        ),
        entry(
            Swatch::Arrow,
            style.safety_arrow,
            "barrier's safety push (1 s)",
        ),
        entry(Swatch::Dot, style.task_switch, "task switch (once reached)"),
    ];
    if ghost {
        out.push(entry(
            Swatch::Outline,
            style.ghost,
            "ghost: second controller",
        ));
    }
    out
}

/// What each colour and marker of the arm's scene means, in `style`'s colours.
pub fn arm_legend_entries(style: &Style, ghost: bool) -> Vec<LegendEntry> {
    let mut out = vec![
        entry(
            Swatch::Body,
            style.robot_body,
            "arm, real size (tip: yellow)",
        ),
        entry(Swatch::Outline, style.target, "reference pose q_r now"),
        entry(
            Swatch::Band,
            MARGIN_SAFE,
            "tip positions ‖q − q_r‖ < κ1 allows",
        ),
        entry(Swatch::Dot, style.reference_point, "reference tip"),
        entry(Swatch::Line, style.reference, "current task's tip path"),
        entry(Swatch::Line, style.other_reference, "other tasks' paths"),
        entry(Swatch::Line, style.trail, "tip trail in this task"),
        entry(Swatch::Line, style.past_trail, "tip trail in earlier tasks"),
        entry(Swatch::Dot, style.task_switch, "task switch (once reached)"),
    ];
    if ghost {
        out.push(entry(
            Swatch::Outline,
            style.ghost,
            "ghost: second controller",
        ));
    }
    out
}

/// A length's label in m, cm or mm (e.g. "2 m", "50 cm", "5 mm").
pub fn length_label(metres: f64) -> String {
    if metres >= 1.0 {
        format!("{} m", trim(metres))
    } else if metres >= 0.01 {
        format!("{} cm", trim(metres * 100.0))
    } else {
        format!("{} mm", trim(metres * 1000.0))
    }
}

fn trim(x: f64) -> String {
    let r = (x * 1000.0).round() / 1000.0;
    if r.fract() == 0.0 {
        format!("{r:.0}")
    } else {
        format!("{r}")
    }
}

/// The legend laid out: its entries, their text and its size.
pub(super) struct Legend {
    entries: Vec<LegendEntry>,
    galleys: Vec<Arc<Galley>>,
    /// The box's size (points).
    pub(super) size: Vec2,
}

/// A legend row's height and its sample's width (points).
const ROW: f32 = 17.0;
const SAMPLE_W: f32 = 26.0;

impl Legend {
    /// The legend of `hud`'s scene, its text laid out by `painter`.
    pub(super) fn new(painter: &egui::Painter, hud: &Hud) -> Legend {
        let entries = if hud.arm {
            arm_legend_entries(&hud.geometry.style, hud.ghost.is_some())
        } else {
            legend_entries(&hud.geometry.style, hud.ghost.is_some())
        };
        let galleys: Vec<_> = entries
            .iter()
            .map(|e| painter.layout_no_wrap(e.label.clone(), font(12.0), INK))
            .collect();
        let text_w = galleys.iter().map(|g| g.size().x).fold(0.0, f32::max);
        let size = vec2(
            SAMPLE_W + 6.0 + text_w + 2.0 * PAD,
            entries.len() as f32 * ROW + 2.0 * PAD,
        );
        Legend {
            entries,
            galleys,
            size,
        }
    }

    /// Paint the legend at `panel` (of its size) in `hud`'s colours.
    pub(super) fn paint(&self, painter: &egui::Painter, panel: Rect, hud: &Hud) {
        painter.rect_filled(panel, 4.0, PANEL);
        painter.rect_stroke(panel, 4.0, Stroke::new(1.0, PANEL_EDGE), StrokeKind::Inside);
        for (i, (e, g)) in self.entries.iter().zip(&self.galleys).enumerate() {
            let y = panel.min.y + PAD + i as f32 * ROW + ROW * 0.5;
            let x0 = panel.min.x + PAD;
            let sample = Rect::from_min_max(pos2(x0, y - 5.0), pos2(x0 + SAMPLE_W, y + 5.0));
            swatch(painter, sample, e, hud);
            painter.galley(
                pos2(x0 + SAMPLE_W + 6.0, y - g.size().y * 0.5),
                g.clone(),
                INK,
            );
        }
    }
}

/// One entry's sample drawn in `sample`.
fn swatch(painter: &egui::Painter, sample: Rect, e: &LegendEntry, hud: &Hud) {
    let y = sample.center().y;
    match e.swatch {
        Swatch::Line => {
            painter.line_segment(
                [pos2(sample.min.x, y), pos2(sample.max.x, y)],
                Stroke::new(2.0, e.colour),
            );
        }
        Swatch::Dot => {
            painter.circle_filled(sample.center(), 4.0, e.colour);
        }
        Swatch::Arrow => {
            painter.arrow(
                pos2(sample.min.x, y),
                vec2(sample.width(), 0.0),
                Stroke::new(2.0, e.colour),
            );
        }
        Swatch::Band => {
            let third = sample.width() / 3.0;
            for (k, rho) in [0.0, f64::from(MARGIN_AMBER_AT), 1.0].iter().enumerate() {
                let r = Rect::from_min_size(
                    sample.min + vec2(k as f32 * third, 0.0),
                    vec2(third, sample.height()),
                );
                painter.rect_filled(r, 0.0, rgba(margin32(*rho), 150));
            }
        }
        Swatch::Body => {
            let body = Rect::from_center_size(sample.center(), vec2(14.0, 10.0));
            painter.rect_filled(body, 2.0, e.colour);
            painter.circle_filled(
                pos2(body.max.x, y),
                2.5,
                egui_colour(hud.geometry.style.robot_heading),
            );
        }
        Swatch::Outline => {
            let body = Rect::from_center_size(sample.center(), vec2(14.0, 10.0));
            painter.rect_stroke(body, 2.0, Stroke::new(1.75, e.colour), StrokeKind::Middle);
        }
    }
}

/// The main view's scale bar in a view `rect` with a margin around it (points), if the scene
/// drew it.
pub(super) fn scale_bar_rect(rect: Rect, hud: &Hud) -> Option<Rect> {
    let bar = &hud.geometry.layout.scale_bar;
    hud.geometry.scale_bar.then(|| {
        Rect::from_two_pos(
            hud.to_points(rect, bar.from_px),
            hud.to_points(rect, bar.to_px),
        )
        .expand(6.0)
    })
}

/// The lengths of the scene's scale bars, written above them: the main view's centred on its
/// bar (returns the box of bar and label), the magnifier's from its bar's left end with the
/// zoom.
pub(super) fn scale_bar_labels(painter: &egui::Painter, rect: Rect, hud: &Hud) -> Option<Rect> {
    let layout = &hud.geometry.layout;
    let label = |bar: &ScaleBar, extra: &str, centred: bool| {
        let from = hud.to_points(rect, bar.from_px);
        let to = hud.to_points(rect, bar.to_px);
        let text = format!("{}{extra}", length_label(f64::from(bar.metres)));
        let g = painter.layout_no_wrap(text, font(12.0), INK);
        let x = if centred {
            0.5 * (from.x + to.x) - 0.5 * g.size().x
        } else {
            from.x
        };
        let at = pos2(x, from.y - 8.0 - g.size().y);
        let back = Rect::from_min_size(at, g.size()).expand(2.0);
        painter.rect_filled(back, 3.0, PANEL);
        painter.galley(at, g, INK);
        back.union(Rect::from_two_pos(from, to).expand(6.0))
    };
    let main = hud
        .geometry
        .scale_bar
        .then(|| label(&layout.scale_bar, "", true));
    if let Some(m) = &layout.magnifier {
        let zoom = m.camera.pixels_per_metre(m.side_px) / layout.pixels_per_metre.max(1e-9);
        label(&m.scale_bar, &format!("  (magnifier ×{zoom:.0})"), false);
    }
    main
}

/// The labels of the task-switch marks the scene drew ("20 s: weave"), beside each mark.
pub(super) fn switch_labels(painter: &egui::Painter, rect: Rect, hud: &Hud) {
    let colour = egui_colour(hud.geometry.style.task_switch);
    for (px, mark) in &hud.geometry.layout.task_marks {
        let p = hud.to_points(rect, *px);
        if !rect.contains(p) {
            continue;
        }
        let name = hud.task_names.get(mark.task).map_or("?", String::as_str);
        let text = format!("{:.0} s → {name}", mark.t);
        let g = painter.layout_no_wrap(text, font(12.0), colour);
        let at = p + vec2(7.0, -7.0 - g.size().y);
        let back = Rect::from_min_size(at, g.size()).expand(2.0);
        painter.rect_filled(back, 3.0, PANEL);
        painter.line_segment([p, back.left_bottom()], Stroke::new(1.0, colour));
        painter.galley(at, g, colour);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_read_in_m_cm_mm() {
        assert_eq!(length_label(2.0), "2 m");
        assert_eq!(length_label(0.5), "50 cm");
        assert_eq!(length_label(0.05), "5 cm");
        assert_eq!(length_label(0.002), "2 mm");
        assert_eq!(length_label(0.0005), "0.5 mm");
    }
}
