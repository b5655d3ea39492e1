//! Where the overlay's boxes go in a scene view (issue 24's layout rule): a pure function from
//! the view's rectangle, the boxes' sizes and what the scene drew there itself (the magnifier,
//! the scale bar) to one rectangle per box, no two of them overlapping and all inside the view,
//! at any view size. In order of importance (the info box, the error-space insets, the caller's
//! box, the legend) each box takes the free spot nearest its home corner; a box with no free
//! spot is left out (the info box first tries its short form, the insets a smaller side).

use super::ink::PAD;
use egui::{Pos2, Rect, Vec2, pos2, vec2};

/// Largest side of each error-space inset (points); smaller in a small view.
const INSET: f32 = 168.0;
/// Smallest side an error-space inset is drawn at (points): below it its labels collide.
const INSET_MIN: f32 = 90.0;
/// The most of a view the legend may cover (a small frame shows the scene, not the key).
const LEGEND_MAX_SHARE: f32 = 0.12;

/// The corner of the view a box is drawn nearest to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Home {
    TopLeft,
    TopRight,
    BottomRight,
}

/// What the overlay asks to place in a view.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Wants {
    /// What the scene drew that no box may cover, by name (the magnifier, the scale bar and
    /// its label).
    pub fixed: Vec<(&'static str, Rect)>,
    /// The info box's size in its long and its short form (None: no info box).
    pub info: Option<[Vec2; 2]>,
    /// The two error-space insets are shown.
    pub insets: bool,
    /// A box the caller draws itself (the window's τ-arrows legend), by its size.
    pub extra: Option<Vec2>,
    /// The legend's size.
    pub legend: Option<Vec2>,
}

/// Where each box went (None: left out for want of room).
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The view the boxes are in.
    pub view: Rect,
    /// The scene's own parts, as asked.
    pub fixed: Vec<(&'static str, Rect)>,
    /// The info box, and whether it is in its short form.
    pub info: Option<(Rect, bool)>,
    /// The (e1, e2) inset, then the ζ2 one.
    pub insets: Option<[Rect; 2]>,
    /// The caller's box.
    pub extra: Option<Rect>,
    /// The legend.
    pub legend: Option<Rect>,
}

impl Placement {
    /// Every box placed, by name, the scene's own parts first.
    pub fn boxes(&self) -> Vec<(&'static str, Rect)> {
        let mut out = self.fixed.clone();
        out.extend(self.info.map(|(r, _)| ("info box", r)));
        if let Some([a, b]) = self.insets {
            out.push(("(e1, e2) inset", a));
            out.push(("ζ2 inset", b));
        }
        out.extend(self.extra.map(|r| ("arrows legend", r)));
        out.extend(self.legend.map(|r| ("legend", r)));
        out
    }
}

/// The top-left corners a box of size `s` may take in `view`: the corners of the view's inner
/// margin, and beside, above or below each box in `taken`, flush with that box's edge or the
/// view's.
fn spots(view: Rect, taken: &[Rect], s: Vec2) -> Vec<Pos2> {
    let inner = view.shrink(PAD);
    let (x0, x1) = (inner.min.x, inner.max.x - s.x);
    let (y0, y1) = (inner.min.y, inner.max.y - s.y);
    let mut out = vec![pos2(x0, y0), pos2(x1, y0), pos2(x0, y1), pos2(x1, y1)];
    for b in taken {
        for x in [b.min.x - PAD - s.x, b.max.x + PAD] {
            for y in [b.min.y, b.max.y - s.y, y0, y1] {
                out.push(pos2(x, y));
            }
        }
        for y in [b.min.y - PAD - s.y, b.max.y + PAD] {
            for x in [b.min.x, b.max.x - s.x, x0, x1] {
                out.push(pos2(x, y));
            }
        }
    }
    out
}

/// `r` is inside `view`'s margin and at least half a margin from every box in `taken`.
fn is_free(view: Rect, taken: &[Rect], r: Rect) -> bool {
    view.shrink(PAD).contains_rect(r) && taken.iter().all(|t| !t.expand(PAD * 0.5).intersects(r))
}

/// The free spot for a box of size `s` nearest its `home` corner of `view`, if any. Nearest
/// counts the vertical distance double, so a box slides along its edge before it leaves it.
fn nearest_free(view: Rect, taken: &[Rect], s: Vec2, home: Home) -> Option<Rect> {
    let inner = view.shrink(PAD);
    let distance = |r: &Rect| {
        let (dx, dy) = match home {
            Home::TopLeft => (r.min.x - inner.min.x, r.min.y - inner.min.y),
            Home::TopRight => (inner.max.x - r.max.x, r.min.y - inner.min.y),
            Home::BottomRight => (inner.max.x - r.max.x, inner.max.y - r.max.y),
        };
        dx.abs() + 2.0 * dy.abs()
    };
    spots(view, taken, s)
        .into_iter()
        .map(|min| Rect::from_min_size(min, s))
        .filter(|r| is_free(view, taken, *r))
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
}

/// The info box (and whether short) and, when the caller's box of size `extra` fits below it
/// in the left column, that box: the long info box if it leaves room, else the short one.
fn info_and_extra(
    view: Rect,
    taken: &[Rect],
    info: Option<[Vec2; 2]>,
    extra: Option<Vec2>,
) -> (Option<(Rect, bool)>, Option<Rect>) {
    let forms = info.map_or(Vec::new(), |[long, short]| {
        vec![(long, false), (short, true)]
    });
    let mut first = None;
    for (size, short) in forms {
        let Some(r) = nearest_free(view, taken, size, Home::TopLeft) else {
            continue;
        };
        let Some(s) = extra else {
            return (Some((r, short)), None);
        };
        let below = Rect::from_min_size(r.left_bottom() + vec2(0.0, PAD), s);
        if is_free(view, &[taken, &[r]].concat(), below) {
            return (Some((r, short)), Some(below));
        }
        first = first.or(Some((r, short)));
    }
    (first, None)
}

/// Place the overlay's boxes of `wants` in the scene `view` (points). The caller's box goes
/// below the info box when it fits there, the info box taking its short form to make room
/// (the window, which draws that box, shows task, controller and κ in its panels too); else
/// it takes the free spot nearest the top-left corner once the insets are placed.
pub fn place(view: Rect, wants: &Wants) -> Placement {
    let mut taken: Vec<Rect> = wants.fixed.iter().map(|(_, r)| *r).collect();
    let (info, below_info) = info_and_extra(view, &taken, wants.info, wants.extra);
    taken.extend(info.map(|(r, _)| r));
    taken.extend(below_info);
    let mut put = |s: Vec2, home: Home| {
        let r = nearest_free(view, &taken, s, home)?;
        taken.push(r);
        Some(r)
    };
    let insets = if wants.insets {
        let side = INSET
            .min(view.height() * 0.3)
            .min((view.width() - 3.0 * PAD) * 0.25)
            .max(INSET_MIN);
        [side, INSET_MIN].into_iter().find_map(|side| {
            let pair = put(vec2(2.0 * side + PAD, side), Home::BottomRight)?;
            let step1 = Rect::from_min_size(pair.min, Vec2::splat(side));
            Some([step1, step1.translate(vec2(side + PAD, 0.0))])
        })
    } else {
        None
    };
    let extra = below_info.or_else(|| wants.extra.and_then(|s| put(s, Home::TopLeft)));
    let legend = wants
        .legend
        .filter(|s| s.x * s.y <= LEGEND_MAX_SHARE * view.area())
        .and_then(|s| put(s, Home::TopRight));
    Placement {
        view,
        fixed: wants.fixed.clone(),
        info,
        insets,
        extra,
        legend,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The window's and `render`'s boxes: the info box with a ghost (long and short), the
    /// legend with a ghost, the τ-arrows legend; the magnifier and scale bar as the scene puts
    /// them (0.4 of the shorter side, 14 points from the bottom-right corner; bottom left).
    fn wants(view: Rect, magnifier: bool) -> Wants {
        let mut fixed = vec![(
            "scale bar",
            Rect::from_min_size(
                view.left_bottom() + vec2(8.0, -44.0),
                vec2(0.2 * view.width() + 12.0, 36.0),
            ),
        )];
        let side = 0.4 * view.width().min(view.height());
        if magnifier && side >= 48.0 {
            let m = Rect::from_min_size(view.max - Vec2::splat(14.0 + side), Vec2::splat(side));
            fixed.push(("magnifier", m));
        }
        Wants {
            fixed,
            info: Some([vec2(250.0, 168.0), vec2(250.0, 117.0)]),
            insets: true,
            extra: Some(vec2(190.0, 170.0)),
            legend: Some(vec2(280.0, 220.0)),
        }
    }

    /// Every pair of boxes apart and every box inside the view, at window and frame sizes
    /// from 1920×1080 down to a thumbnail, with and without the magnifier.
    #[test]
    fn no_two_boxes_overlap_and_all_stay_in_the_view_at_any_size() {
        let mut sizes = vec![
            (1280.0, 720.0),
            (960.0, 540.0),
            (800.0, 900.0),
            (1920.0, 1080.0),
            (800.0, 365.0),
            (640.0, 360.0),
            (480.0, 360.0),
            (320.0, 240.0),
            (200.0, 150.0),
            (60.0, 40.0),
        ];
        for w in (100..=2000).step_by(95) {
            for h in (80..=1200).step_by(70) {
                sizes.push((w as f32, h as f32));
            }
        }
        for (w, h) in sizes {
            for magnifier in [false, true] {
                let view = Rect::from_min_size(pos2(465.0, 40.0), vec2(w, h));
                let p = place(view, &wants(view, magnifier));
                let boxes = p.boxes();
                for (name, r) in &boxes[p.fixed.len()..] {
                    assert!(
                        view.contains_rect(*r),
                        "{w}×{h}: {name} {r:?} outside {view:?}"
                    );
                }
                // (The scene's own parts are the scene's layout: each placed box against all.)
                for (i, (a, ra)) in boxes.iter().enumerate().skip(p.fixed.len()) {
                    for (b, rb) in boxes.iter().take(i) {
                        assert!(!ra.intersects(*rb), "{w}×{h}: {a} {ra:?} covers {b} {rb:?}");
                    }
                }
            }
        }
    }

    /// At 1280×720 with nothing of the scene's in the way every box is at its home corner: the
    /// info box top left, the insets bottom right, the legend top right, the τ legend below
    /// the info box; where the magnifier is, the insets move left of it.
    #[test]
    fn a_roomy_view_puts_each_box_at_its_corner() {
        let view = Rect::from_min_size(Pos2::ZERO, vec2(1280.0, 720.0));
        let mut w = wants(view, false);
        let p = place(view, &w);
        assert_eq!(
            p.info,
            Some((
                Rect::from_min_size(pos2(8.0, 8.0), w.info.unwrap()[0]),
                false
            ))
        );
        let [a, b] = p.insets.expect("insets");
        assert_eq!(b.max, pos2(1272.0, 712.0));
        assert_eq!((a.width(), b.min.x - a.max.x), (168.0, PAD));
        assert_eq!(p.legend.map(|r| r.right_top()), Some(pos2(1272.0, 8.0)));
        assert_eq!(p.extra.map(|r| r.min), Some(pos2(8.0, 8.0 + 168.0 + PAD)));
        w = wants(view, true);
        let m = w.fixed[1].1;
        let [_, b] = place(view, &w).insets.expect("insets");
        assert_eq!(b.max, pos2(m.min.x - PAD, 712.0));
    }

    /// A view too small for the long info box gets the short one; one too small for anything
    /// gets nothing rather than boxes outside it. The window's scene at 1280×720 (800×365)
    /// keeps the τ legend below the info box by shortening it.
    #[test]
    fn small_views_shorten_then_leave_out() {
        let view = Rect::from_min_size(Pos2::ZERO, vec2(800.0, 365.0));
        let p = place(view, &wants(view, true));
        let (info, short) = p.info.expect("info box");
        assert!(short, "{p:?}");
        assert_eq!(
            p.extra.map(|r| r.min),
            Some(info.left_bottom() + vec2(0.0, PAD))
        );
        let view = Rect::from_min_size(Pos2::ZERO, vec2(300.0, 180.0));
        let p = place(view, &wants(view, false));
        assert!(p.info.is_some_and(|(_, short)| short), "{p:?}");
        let tiny = Rect::from_min_size(Pos2::ZERO, vec2(60.0, 40.0));
        let p = place(tiny, &wants(tiny, false));
        assert_eq!(
            (p.info, p.insets, p.extra, p.legend),
            (None, None, None, None)
        );
    }
}
