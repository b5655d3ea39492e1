//! SVG output of the figures from the very shapes egui paints (the [`egui::epaint::ClippedShape`]s
//! of a pass, before tessellation): paths and line segments as `<path>`, rectangles, circles
//! and ellipses as themselves, text galleys as `<text>` (one per row, editable text, not glyph
//! meshes), clip rectangles as `<clipPath>`. A `Shape::Vec` of strokes (a dashed series) is one
//! `<path>` of sub-paths, so every series is one element to select in an editor.
//!
//! Coordinates are egui points (1/96 in); the page's physical size is given in inches.

use std::fmt::Write as _;

use egui::epaint::{ClippedShape, ColorMode, PathStroke, TextShape};
use egui::{Color32, Pos2, Rect, Shape, Stroke};

/// The font stack of `<text>`: egui's default proportional font first (Ubuntu Light).
const FONT_FAMILY: &str = "Ubuntu, 'DejaVu Sans', Arial, sans-serif";

/// `shapes` (from a pass over a page of `size_pt` points) as an SVG document `width_in` ×
/// `height_in` inches, on white.
pub fn to_svg(
    shapes: &[ClippedShape],
    size_pt: egui::Vec2,
    (width_in, height_in): (f64, f64),
) -> String {
    let page = Rect::from_min_size(Pos2::ZERO, size_pt);
    let mut clips: Vec<Rect> = Vec::new();
    let mut body = String::new();
    let mut open_clip: Option<usize> = None;
    for cs in shapes {
        let clip = if cs.clip_rect.contains_rect(page) {
            None
        } else {
            let i = clips
                .iter()
                .position(|r| *r == cs.clip_rect)
                .unwrap_or_else(|| {
                    clips.push(cs.clip_rect);
                    clips.len() - 1
                });
            Some(i)
        };
        if clip != open_clip {
            if open_clip.is_some() {
                body.push_str("</g>\n");
            }
            if let Some(i) = clip {
                let _ = writeln!(body, "<g clip-path=\"url(#clip{i})\">");
            }
            open_clip = clip;
        }
        shape(&mut body, &cs.shape);
    }
    if open_clip.is_some() {
        body.push_str("</g>\n");
    }
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width_in:.3}in" height="{height_in:.3}in" viewBox="0 0 {} {}" stroke-linecap="butt" stroke-linejoin="round">"#,
        num(size_pt.x),
        num(size_pt.y)
    );
    s.push_str("<defs>\n");
    for (i, r) in clips.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<clipPath id="clip{i}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            num(r.left()),
            num(r.top()),
            num(r.width().max(0.0)),
            num(r.height().max(0.0))
        );
    }
    s.push_str("</defs>\n");
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        num(size_pt.x),
        num(size_pt.y)
    );
    s.push_str(&body);
    s.push_str("</svg>\n");
    s
}

/// A coordinate with at most two decimals (a hundredth of a point), no trailing zeros.
fn num(v: f32) -> String {
    let r = (v * 100.0).round() / 100.0;
    if r == 0.0 {
        return "0".into();
    }
    let s = format!("{r:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `#rrggbb` and the opacity (1 when opaque) of a premultiplied colour.
fn colour(c: Color32) -> (String, f32) {
    let [r, g, b, a] = c.to_srgba_unmultiplied();
    (format!("#{r:02x}{g:02x}{b:02x}"), f32::from(a) / 255.0)
}

fn fill_attr(c: Color32) -> String {
    if c.a() == 0 {
        return r#" fill="none""#.into();
    }
    let (hex, a) = colour(c);
    if a < 1.0 {
        format!(r#" fill="{hex}" fill-opacity="{a:.3}""#)
    } else {
        format!(r#" fill="{hex}""#)
    }
}

fn stroke_attr(width: f32, c: Color32) -> String {
    if width <= 0.0 || c.a() == 0 {
        return String::new();
    }
    let (hex, a) = colour(c);
    let mut s = format!(r#" stroke="{hex}" stroke-width="{}""#, num(width));
    if a < 1.0 {
        let _ = write!(s, r#" stroke-opacity="{a:.3}""#);
    }
    s
}

fn path_stroke_colour(stroke: &PathStroke) -> Color32 {
    match &stroke.color {
        ColorMode::Solid(c) => *c,
        ColorMode::UV(f) => f(Rect::ZERO, Pos2::ZERO),
    }
}

fn polyline_d(d: &mut String, points: &[Pos2], closed: bool) {
    for (i, p) in points.iter().enumerate() {
        let _ = write!(
            d,
            "{}{} {}",
            if i == 0 { "M" } else { " L" },
            num(p.x),
            num(p.y)
        );
    }
    if closed {
        d.push_str(" Z");
    }
}

/// The stroke of an open, unfilled line shape, if `s` is one.
fn line_stroke(s: &Shape) -> Option<(f32, Color32)> {
    match s {
        Shape::LineSegment { stroke, .. } => Some((stroke.width, stroke.color)),
        Shape::Path(p) if !p.closed && p.fill.a() == 0 => {
            Some((p.stroke.width, path_stroke_colour(&p.stroke)))
        }
        _ => None,
    }
}

fn shape(out: &mut String, s: &Shape) {
    match s {
        // Nothing to draw, or not drawn by egui_plot or the figures (bands, backend callbacks).
        Shape::Noop | Shape::Callback(_) | Shape::Band(_) => {}
        Shape::Vec(shapes) => {
            let first = shapes.first().and_then(line_stroke);
            if first.is_some() && shapes.iter().all(|s| line_stroke(s) == first) {
                // One series (its dashes): one path of sub-paths.
                let mut d = String::new();
                for s in shapes {
                    if !d.is_empty() {
                        d.push(' ');
                    }
                    match s {
                        Shape::LineSegment { points, .. } => polyline_d(&mut d, points, false),
                        Shape::Path(p) => polyline_d(&mut d, &p.points, false),
                        _ => {}
                    }
                }
                let (w, c) = first.unwrap_or((0.0, Color32::TRANSPARENT));
                let _ = writeln!(out, r#"<path d="{d}" fill="none"{}/>"#, stroke_attr(w, c));
            } else {
                out.push_str("<g>\n");
                for s in shapes {
                    shape(out, s);
                }
                out.push_str("</g>\n");
            }
        }
        Shape::LineSegment { points, stroke } => line_segment(out, points, *stroke),
        Shape::Path(p) => {
            let mut d = String::new();
            polyline_d(&mut d, &p.points, p.closed);
            let _ = writeln!(
                out,
                r#"<path d="{d}"{}{}/>"#,
                fill_attr(p.fill),
                stroke_attr(p.stroke.width, path_stroke_colour(&p.stroke))
            );
        }
        Shape::Rect(r) => {
            let radius = f32::from(r.corner_radius.nw);
            let _ = writeln!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}"{}{}{}/>"#,
                num(r.rect.left()),
                num(r.rect.top()),
                num(r.rect.width().max(0.0)),
                num(r.rect.height().max(0.0)),
                if radius > 0.0 {
                    format!(r#" rx="{}""#, num(radius))
                } else {
                    String::new()
                },
                fill_attr(r.fill),
                stroke_attr(r.stroke.width, r.stroke.color)
            );
        }
        Shape::Circle(c) => {
            let _ = writeln!(
                out,
                r#"<circle cx="{}" cy="{}" r="{}"{}{}/>"#,
                num(c.center.x),
                num(c.center.y),
                num(c.radius),
                fill_attr(c.fill),
                stroke_attr(c.stroke.width, c.stroke.color)
            );
        }
        Shape::Ellipse(e) => {
            let _ = writeln!(
                out,
                r#"<ellipse cx="{}" cy="{}" rx="{}" ry="{}"{}{}/>"#,
                num(e.center.x),
                num(e.center.y),
                num(e.radius.x),
                num(e.radius.y),
                fill_attr(e.fill),
                stroke_attr(e.stroke.width, e.stroke.color)
            );
        }
        Shape::Text(t) => text(out, t),
        Shape::Mesh(m) => {
            // Untextured triangles (egui's fills): one path, the first vertex's colour.
            let mut d = String::new();
            for tri in m.indices.chunks_exact(3) {
                let p: Vec<Pos2> = tri
                    .iter()
                    .filter_map(|&i| m.vertices.get(i as usize).map(|v| v.pos))
                    .collect();
                if !d.is_empty() {
                    d.push(' ');
                }
                polyline_d(&mut d, &p, true);
            }
            if let Some(v) = m.vertices.first()
                && !d.is_empty()
            {
                let _ = writeln!(out, r#"<path d="{d}"{}/>"#, fill_attr(v.color));
            }
        }
        Shape::QuadraticBezier(b) => {
            let [p0, p1, p2] = b.points;
            let d = format!(
                "M{} {} Q{} {} {} {}{}",
                num(p0.x),
                num(p0.y),
                num(p1.x),
                num(p1.y),
                num(p2.x),
                num(p2.y),
                if b.closed { " Z" } else { "" }
            );
            let _ = writeln!(
                out,
                r#"<path d="{d}"{}{}/>"#,
                fill_attr(b.fill),
                stroke_attr(b.stroke.width, path_stroke_colour(&b.stroke))
            );
        }
        Shape::CubicBezier(b) => {
            let [p0, p1, p2, p3] = b.points;
            let d = format!(
                "M{} {} C{} {} {} {} {} {}{}",
                num(p0.x),
                num(p0.y),
                num(p1.x),
                num(p1.y),
                num(p2.x),
                num(p2.y),
                num(p3.x),
                num(p3.y),
                if b.closed { " Z" } else { "" }
            );
            let _ = writeln!(
                out,
                r#"<path d="{d}"{}{}/>"#,
                fill_attr(b.fill),
                stroke_attr(b.stroke.width, path_stroke_colour(&b.stroke))
            );
        }
    }
}

fn line_segment(out: &mut String, points: &[Pos2; 2], stroke: Stroke) {
    let mut d = String::new();
    polyline_d(&mut d, points, false);
    let _ = writeln!(
        out,
        r#"<path d="{d}" fill="none"{}/>"#,
        stroke_attr(stroke.width, stroke.color)
    );
}

fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            c if c.is_control() => {}
            c => s.push(c),
        }
    }
    s
}

/// One `<text>` per row of the galley, at the row's baseline, rotated as the shape is.
fn text(out: &mut String, t: &TextShape) {
    let format = t.galley.job.sections.first().map(|s| &s.format);
    let size = format.map_or(12.0, |f| f.font_id.size);
    let c = t.override_text_color.unwrap_or_else(|| {
        format
            .map(|f| f.color)
            .filter(|c| *c != Color32::PLACEHOLDER)
            .unwrap_or(t.fallback_color)
    });
    let c = c.gamma_multiply(t.opacity_factor);
    let rotate = if t.angle == 0.0 {
        String::new()
    } else {
        format!(
            r#" transform="rotate({} {} {})""#,
            num(t.angle.to_degrees()),
            num(t.pos.x),
            num(t.pos.y)
        )
    };
    for row in &t.galley.rows {
        let Some(first) = row.glyphs.first() else {
            continue;
        };
        let words = escape(&row.text());
        if words.trim().is_empty() {
            continue;
        }
        let x = t.pos.x + row.pos.x + first.pos.x;
        let y = t.pos.y + row.pos.y + first.pos.y;
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-family="{FONT_FAMILY}" font-size="{}" xml:space="preserve"{}{rotate}>{words}</text>"#,
            num(x),
            num(y),
            num(size),
            fill_attr(c)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(10.5), "10.5");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
