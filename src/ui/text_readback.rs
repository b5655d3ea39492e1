//! The text a frame drew, read back from egui's shapes: where every piece of text shows, and
//! which pieces overlap (tick labels, titles, the overlay's and the arrows' words). The UI tests
//! assert there are none; the browser page reports them in its status for its test (borrowing
//! the shapes' strings: the page does this every frame).

use egui::epaint::ClippedShape;
use egui::{Rect, Shape};

/// Every piece of text in `shapes` as it shows: its string and its bounding rectangle (rotated
/// text included), moved as its layer is shown and cut to its clip rectangle; blank text and
/// text clipped away are left out.
pub fn visible_texts(shapes: &[ClippedShape]) -> Vec<(&str, Rect)> {
    fn walk<'a>(shape: &'a Shape, c: &ClippedShape, out: &mut Vec<(&'a str, Rect)>) {
        match shape {
            Shape::Vec(shapes) => shapes.iter().for_each(|s| walk(s, c, out)),
            Shape::Text(t) => {
                let shown = c.transform_after_tessellation * t.visual_bounding_rect();
                let r = shown.intersect(c.clip_rect);
                if r.is_positive() && !t.galley.text().trim().is_empty() {
                    out.push((t.galley.text(), r));
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    for c in shapes {
        walk(&c.shape, c, &mut out);
    }
    out
}

/// Each pair of `texts` whose rectangles overlap (share a positive area), described as
/// `"a" [rect] × "b" [rect] (area)`.
pub fn overlapping_texts(texts: &[(&str, Rect)]) -> Vec<String> {
    let mut out = Vec::new();
    for (i, (a, ra)) in texts.iter().enumerate() {
        for (b, rb) in &texts[i + 1..] {
            let x = ra.intersect(*rb);
            if x.is_positive() {
                out.push(format!("{a:?} {ra:?} × {b:?} {rb:?} ({:.1} px²)", x.area()));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{Color32, FontId, Pos2, pos2, vec2};

    fn text_at(ctx: &egui::Context, at: Pos2, s: &str) -> Shape {
        ctx.fonts_mut(|f| {
            Shape::text(
                f,
                at,
                egui::Align2::LEFT_TOP,
                s,
                FontId::proportional(12.0),
                Color32::WHITE,
            )
        })
    }

    #[test]
    fn overlapping_text_is_found_and_clipped_or_blank_text_is_not() {
        let ctx = egui::Context::default();
        let _ = ctx.run_ui(egui::RawInput::default(), |_| {});
        let clip = Rect::from_min_size(Pos2::ZERO, vec2(200.0, 100.0));
        let shapes: Vec<ClippedShape> = [
            text_at(&ctx, pos2(10.0, 10.0), "0.5"),
            text_at(&ctx, pos2(14.0, 12.0), "0.0"),
            text_at(&ctx, pos2(100.0, 10.0), "apart"),
            text_at(&ctx, pos2(300.0, 10.0), "clipped away"),
            text_at(&ctx, pos2(100.0, 10.0), "   "),
        ]
        .into_iter()
        .map(|shape| ClippedShape::new(clip, shape))
        .collect();
        let texts = visible_texts(&shapes);
        let names: Vec<&str> = texts.iter().map(|(s, _)| *s).collect();
        assert_eq!(names, ["0.5", "0.0", "apart"]);
        let over = overlapping_texts(&texts);
        assert_eq!(over.len(), 1, "{over:?}");
        assert!(over[0].starts_with("\"0.5\""), "{over:?}");
    }
}
