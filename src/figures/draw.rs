//! The drawing layer of the figures: panels (one egui_plot each, for axes, ticks and grid)
//! whose series are painted as styled polylines in screen space, dashes laid out along the
//! arc length of the whole polyline, and a legend of line samples outside the axes.
//!
//! Each series is one [`egui::Shape`] (a `Path`, or a `Shape::Vec` of its dashes), so the SVG
//! backend ([`super::svg`]) writes it as one `<path>`.

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, Vec2};
use egui_plot::{Plot, PlotPoint, PlotTransform};

use super::decimate::{PLOT_TOLERANCE_PX, decimate};
use super::ticks::{
    TOP_TICK_ROOM, corner_clear_label, dense_grid_spacer, nice_grid_spacer, tick_label,
};

/// The dash pattern of a line, in points along its arc length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    /// Long dashes (7 on, 3.5 off).
    Dashed,
    /// Short dashes (2.5 on, 2.5 off), for bounds and limit lines.
    Short,
    /// Dots (1.2 on, 2.4 off), for task-switch marks.
    Dotted,
}

impl Dash {
    /// On/off lengths (points), alternating, starting with "on"; empty for a solid line.
    pub fn pattern(self) -> &'static [f32] {
        match self {
            Dash::Solid => &[],
            Dash::Dashed => &[7.0, 3.5],
            Dash::Short => &[2.5, 2.5],
            Dash::Dotted => &[1.2, 2.4],
        }
    }
}

/// Split the polyline `points` into dashes of `pattern` (on/off lengths along its arc length,
/// carried across vertices, so a dash bends with the curve instead of restarting at every
/// vertex). Each dash is a polyline of at least two points.
pub fn dash_polyline(points: &[Pos2], pattern: &[f32]) -> Vec<Vec<Pos2>> {
    if pattern.is_empty() || pattern.iter().any(|l| l.is_nan() || *l <= 0.0) {
        return if points.len() >= 2 {
            vec![points.to_vec()]
        } else {
            Vec::new()
        };
    }
    let mut dashes = Vec::new();
    let Some(&first) = points.first() else {
        return dashes;
    };
    let mut k = 0;
    let mut left = pattern[0];
    let mut current = vec![first];
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = a.distance(b);
        let mut pos = 0.0;
        while len - pos > left {
            pos += left;
            let p = a + (b - a) * (pos / len);
            if k % 2 == 0 {
                current.push(p);
                dashes.push(std::mem::take(&mut current));
            } else {
                current = vec![p];
            }
            k = (k + 1) % pattern.len();
            left = pattern[k];
        }
        left -= len - pos;
        if k % 2 == 0 {
            current.push(b);
        }
    }
    if k % 2 == 0 && current.len() >= 2 {
        dashes.push(current);
    }
    dashes
}

/// The shape of a styled polyline: one `Path` when solid, a `Shape::Vec` of dashes otherwise.
pub fn styled_line(points: Vec<Pos2>, stroke: Stroke, dash: Dash) -> Shape {
    if dash == Dash::Solid {
        return Shape::line(points, stroke);
    }
    Shape::Vec(
        dash_polyline(&points, dash.pattern())
            .into_iter()
            .map(|d| Shape::line(d, stroke))
            .collect(),
    )
}

/// One line of a panel, in data coordinates.
#[derive(Clone, Debug)]
pub struct Series {
    pub colour: Color32,
    pub dash: Dash,
    pub width: f32,
    pub points: Vec<[f64; 2]>,
}

/// A legend entry: a line sample (or a marker) and its text.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub name: String,
    pub colour: Color32,
    pub dash: Dash,
    /// A marker of this shape (filled with `colour`) instead of a line sample.
    pub marker: Option<MarkerShape>,
}

/// The shape of a [`Marker`]: a plain filled dot (the task switches), or a shape of its own
/// with a dark outline, to tell points apart beyond their colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    Dot,
    Circle,
    Square,
    Diamond,
    Triangle,
    TriangleDown,
}

/// A point drawn as a marker, in data coordinates; `size` its half-width (points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    pub at: [f64; 2],
    pub shape: MarkerShape,
    pub fill: Color32,
    pub size: f32,
}

/// A filled rectangle in data coordinates (a heat map's cell).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellRect {
    pub min: [f64; 2],
    pub max: [f64; 2],
    pub fill: Color32,
}

/// Outline of the markers.
const MARKER_OUTLINE: Color32 = Color32::from_rgb(20, 20, 20);

/// The shape of `shape` at `c`, half-width `r` (points), filled with `fill`.
pub fn marker_shape(shape: MarkerShape, c: Pos2, r: f32, fill: Color32) -> Shape {
    let stroke = Stroke::new(1.0, MARKER_OUTLINE);
    let poly = |pts: &[(f32, f32)]| {
        Shape::convex_polygon(
            pts.iter().map(|(x, y)| c + Vec2::new(*x, *y) * r).collect(),
            fill,
            stroke,
        )
    };
    match shape {
        MarkerShape::Dot => Shape::circle_filled(c, r, fill),
        MarkerShape::Circle => Shape::Circle(egui::epaint::CircleShape {
            center: c,
            radius: r,
            fill,
            stroke,
        }),
        MarkerShape::Square => poly(&[(-0.85, -0.85), (0.85, -0.85), (0.85, 0.85), (-0.85, 0.85)]),
        MarkerShape::Diamond => poly(&[(0.0, -1.2), (1.0, 0.0), (0.0, 1.2), (-1.0, 0.0)]),
        MarkerShape::Triangle => poly(&[(0.0, -1.2), (1.1, 0.8), (-1.1, 0.8)]),
        MarkerShape::TriangleDown => poly(&[(-1.1, -0.8), (1.1, -0.8), (0.0, 1.2)]),
    }
}

/// One set of axes.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Horizontal reference lines (value, colour, dash), e.g. the limit 1 of a tube ratio.
    pub hlines: Vec<(f64, Color32, Dash)>,
    /// Values the y range includes (e.g. 0 for a ratio).
    pub y_include: Vec<f64>,
    /// Vertical marks (task switches).
    pub vlines: Vec<f64>,
    /// Filled dots (task switches on the path).
    pub dots: Vec<([f64; 2], Color32)>,
    /// Filled cells under everything else (a heat map).
    pub cells: Vec<CellRect>,
    /// Markers over everything else, in order.
    pub markers: Vec<Marker>,
    /// No x axis (ticks or label): a colour bar.
    pub no_x_axis: bool,
    /// Fixed x range (default: the data's).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (default: the data's and the reference lines').
    pub y_range: Option<(f64, f64)>,
    /// A note written in the top-left corner inside the axes.
    pub note: Option<String>,
    /// Equal scales on both axes (the path in the plane).
    pub equal_aspect: bool,
}

/// Panels in rows; each panel has a width weight within its row.
#[derive(Clone, Debug, Default)]
pub struct Layout {
    pub rows: Vec<Vec<(f32, Panel)>>,
    pub legend: Vec<LegendEntry>,
}

/// Colour of the task-switch marks.
pub const SWITCH_COLOUR: Color32 = Color32::from_rgb(120, 120, 120);

fn data_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Draw `layout` (legend row, then the panels) into the rest of `ui`.
pub fn show_layout(
    ui: &mut egui::Ui,
    id: &str,
    layout: &Layout,
    compact: bool,
    one_row: bool,
) -> Vec<Rect> {
    if !layout.legend.is_empty() && !compact {
        show_legend(ui, &layout.legend);
    }
    ui.add_space(TOP_TICK_ROOM);
    let area = ui.available_rect_before_wrap();
    ui.allocate_rect(area, Sense::hover());
    // `one_row`: every panel side by side, each keeping its share of its own row.
    let flat: Vec<Vec<(f32, &Panel)>> = if one_row {
        vec![
            layout
                .rows
                .iter()
                .flat_map(|row| {
                    let total: f32 = row.iter().map(|(w, _)| *w).sum::<f32>().max(1e-6);
                    row.iter().map(move |(w, p)| (w / total, p))
                })
                .collect(),
        ]
    } else {
        layout
            .rows
            .iter()
            .map(|row| row.iter().map(|(w, p)| (*w, p)).collect())
            .collect()
    };
    let n_rows = flat.len().max(1) as f32;
    let gap = if compact { COMPACT_GAP } else { 6.0 };
    let row_h = (area.height() - gap * (n_rows - 1.0)) / n_rows;
    let mut frames = Vec::new();
    for (r, row) in flat.iter().enumerate() {
        let total: f32 = row.iter().map(|(w, _)| *w).sum::<f32>().max(1e-6);
        let width = area.width() - gap * (row.len().saturating_sub(1)) as f32;
        let mut x = area.left();
        let y = area.top() + r as f32 * (row_h + gap);
        for (c, (weight, panel)) in row.iter().enumerate() {
            let w = width * weight / total;
            let rect = Rect::from_min_size(Pos2::new(x, y), Vec2::new(w, row_h));
            let mut child = ui.new_child(egui::UiBuilder::new().max_rect(rect));
            frames.push(show_panel(
                &mut child,
                &format!("{id}/{r}/{c}"),
                panel,
                compact,
            ));
            x += w + gap;
        }
    }
    frames
}

/// The gap between the panels of a compact figure (points).
pub const COMPACT_GAP: f32 = 2.0;

/// The legend: a wrapped row of line samples and names.
pub fn show_legend(ui: &mut egui::Ui, entries: &[LegendEntry]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        let full = ui.available_width();
        for e in entries {
            // One unit per entry, so a wrap never parts a sample from its name; the wrapping
            // layout cannot measure a unit before placing it, so a unit that would not fit
            // starts the next row itself.
            let text = egui::RichText::new(&e.name).small();
            let width = 26.0
                + ui.spacing().item_spacing.x
                + egui::WidgetText::from(text.clone())
                    .into_galley(
                        ui,
                        Some(egui::TextWrapMode::Extend),
                        f32::INFINITY,
                        egui::TextStyle::Small,
                    )
                    .size()
                    .x;
            let left = ui.available_size_before_wrap().x;
            if width > left && left < full {
                ui.end_row();
            }
            ui.horizontal(|ui| {
                let (rect, _) = ui.allocate_exact_size(Vec2::new(26.0, 10.0), Sense::hover());
                let y = rect.center().y;
                let colour = visible(e.colour, ui.visuals().dark_mode);
                if let Some(shape) = e.marker {
                    let r = if shape == MarkerShape::Dot { 3.5 } else { 4.5 };
                    ui.painter()
                        .add(marker_shape(shape, rect.center(), r, colour));
                } else {
                    ui.painter().add(styled_line(
                        vec![Pos2::new(rect.left(), y), Pos2::new(rect.right(), y)],
                        Stroke::new(2.0, colour),
                        e.dash,
                    ));
                }
                ui.add(egui::Label::new(text).wrap_mode(egui::TextWrapMode::Extend));
            });
            ui.add_space(10.0);
        }
    });
}

/// `c`, or light grey for black on a dark background (the live UI's dark theme).
fn visible(c: Color32, dark: bool) -> Color32 {
    if dark && c == Color32::BLACK {
        Color32::from_gray(230)
    } else {
        c
    }
}

/// Draw one panel; its data area (the plot's frame) on screen.
fn show_panel(ui: &mut egui::Ui, id: &str, panel: &Panel, compact: bool) -> Rect {
    // A small live panel has no room for its axis labels: its quantities go in the corners (y
    // top left, x bottom right), which keeps every panel's x axis as short as its ticks.
    let (x_label, y_label, note) = if compact {
        (String::new(), String::new(), Some(&panel.y_label))
    } else {
        (
            panel.x_label.clone(),
            panel.y_label.clone(),
            panel.note.as_ref(),
        )
    };
    let dark = ui.visuals().dark_mode;
    // A compact panel's x label at either end of its axis would run into a y axis's lowest
    // label at the corner (its own on the left, its neighbour's on the right): one whose half
    // width reaches past the edge's margin is left out (its grid line stays).
    let y_axis_w = if compact { 30.0 } else { 44.0 };
    // The data area's width, about (the panel less its y axis).
    let width_pt =
        (compact && !panel.no_x_axis).then(|| (ui.available_width() - y_axis_w).max(1.0));
    let x_tick = move |m, range: &std::ops::RangeInclusive<f64>| match width_pt {
        Some(w) => corner_clear_label(m, range, w),
        None => tick_label(m),
    };
    let mut plot = Plot::new(id)
        .x_axis_label(x_label)
        .y_axis_label(y_label)
        .y_axis_min_width(y_axis_w)
        .x_grid_spacer(nice_grid_spacer)
        .y_grid_spacer(dense_grid_spacer)
        .x_axis_formatter(x_tick)
        .y_axis_formatter(|m, _| tick_label(m))
        .show_x(false)
        .show_y(false)
        .width(ui.available_width())
        .height(ui.available_height());
    let corners = || {
        panel
            .cells
            .iter()
            .flat_map(|c| [c.min, c.max])
            .chain(panel.markers.iter().map(|m| m.at))
    };
    let xs = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p[0]))
        .chain(panel.dots.iter().map(|d| d.0[0]))
        .chain(corners().map(|p| p[0]));
    let x = panel.x_range.or_else(|| data_range(xs));
    let y = panel.y_range.or_else(|| {
        data_range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p[1]))
                .chain(panel.dots.iter().map(|d| d.0[1]))
                .chain(corners().map(|p| p[1]))
                .chain(panel.hlines.iter().map(|h| h.0))
                .chain(panel.y_include.iter().copied()),
        )
    });
    if let Some((lo, hi)) = x {
        plot = plot.include_x(lo).include_x(hi);
    }
    if let Some((lo, hi)) = y {
        plot = plot.include_y(lo).include_y(hi);
    }
    if panel.x_range.is_some() || panel.y_range.is_some() {
        // A fixed range is a margin-free choice (the transient panel, a robust y-range).
        plot = plot.set_margin_fraction(Vec2::new(
            if panel.x_range.is_some() { 0.0 } else { 0.05 },
            if panel.y_range.is_some() { 0.0 } else { 0.05 },
        ));
    }
    if panel.equal_aspect {
        plot = plot.data_aspect(1.0);
    }
    if panel.no_x_axis {
        plot = plot.show_axes([false, true]).show_grid([false, false]);
    }
    let resp = plot.show(ui, |_| {});
    let t = resp.transform;
    let frame = *t.frame();
    let painter = ui.painter().with_clip_rect(frame);
    let bounds = t.bounds();
    let screen = |p: [f64; 2]| t.position_from_point(&PlotPoint::new(p[0], p[1]));
    for c in &panel.cells {
        // A hair larger, so that neighbours' anti-aliased edges leave no seam.
        let r = Rect::from_two_pos(screen(c.min), screen(c.max)).expand(0.3);
        painter.rect_filled(r, 0.0, c.fill);
    }
    for &v in &panel.vlines {
        let sx = t.position_from_point_x(v);
        painter.add(styled_line(
            vec![Pos2::new(sx, frame.top()), Pos2::new(sx, frame.bottom())],
            Stroke::new(1.0, SWITCH_COLOUR),
            Dash::Dotted,
        ));
    }
    for &(v, colour, dash) in &panel.hlines {
        let sy = t.position_from_point_y(v);
        painter.add(styled_line(
            vec![Pos2::new(frame.left(), sy), Pos2::new(frame.right(), sy)],
            Stroke::new(1.2, visible(colour, dark)),
            dash,
        ));
    }
    let tol = PLOT_TOLERANCE_PX / ui.ctx().pixels_per_point();
    for s in &panel.series {
        let pts = screen_points(&t, &s.points, bounds.min()[0], bounds.max()[0]);
        // The live plots are decimated to their pixels; exported figures keep every point.
        let pts = if compact { decimate(pts, tol) } else { pts };
        if pts.len() >= 2 {
            let colour = visible(s.colour, dark);
            painter.add(styled_line(pts, Stroke::new(s.width, colour), s.dash));
        }
    }
    for &(p, colour) in &panel.dots {
        painter.circle_filled(
            t.position_from_point(&PlotPoint::new(p[0], p[1])),
            3.5,
            colour,
        );
    }
    for m in &panel.markers {
        painter.add(marker_shape(m.shape, screen(m.at), m.size, m.fill));
    }
    if let Some(note) = note {
        corner_note(ui, &painter, frame, note, egui::Align2::LEFT_TOP);
    }
    if compact {
        corner_note(
            ui,
            &painter,
            frame,
            &panel.x_label,
            egui::Align2::RIGHT_BOTTOM,
        );
    }
    frame
}

/// A small note in the `corner` of a panel's data area `frame` (a compact panel's quantities,
/// a full figure's note), on a light box so the data under it does not garble it; nothing for
/// an empty note.
fn corner_note(
    ui: &egui::Ui,
    painter: &egui::Painter,
    frame: Rect,
    note: &str,
    corner: egui::Align2,
) {
    if note.is_empty() {
        return;
    }
    let ink = ui.visuals().text_color();
    let galley = painter.layout_no_wrap(
        note.to_owned(),
        egui::TextStyle::Small.resolve(ui.style()),
        ink,
    );
    let inner = frame.shrink2(Vec2::new(6.0, 4.0));
    let at = corner.align_size_within_rect(galley.size(), inner).min;
    painter.rect_filled(
        Rect::from_min_size(at, galley.size()).expand(2.0),
        2.0,
        ui.visuals().extreme_bg_color.gamma_multiply(0.85),
    );
    painter.galley(at, galley, ink);
}

/// The data points in screen space, keeping only those within (one point beyond) the visible
/// x range, so an unseen stretch costs nothing.
fn screen_points(t: &PlotTransform, points: &[[f64; 2]], x_lo: f64, x_hi: f64) -> Vec<Pos2> {
    let inside = |p: &[f64; 2]| p[0] >= x_lo && p[0] <= x_hi;
    let mut out = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let keep = inside(p)
            || points.get(i + 1).is_some_and(inside)
            || (i > 0 && points.get(i - 1).is_some_and(inside));
        if keep && p[0].is_finite() && p[1].is_finite() {
            out.push(t.position_from_point(&PlotPoint::new(p[0], p[1])));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn length(d: &[Pos2]) -> f32 {
        d.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    #[test]
    fn dashes_follow_the_arc_length_across_vertices() {
        // A polyline of many 1-point segments: each 7-point dash spans several vertices and
        // keeps its full length (a per-segment dasher would give 1-point dashes).
        let pts: Vec<Pos2> = (0..=100).map(|i| Pos2::new(i as f32, 0.0)).collect();
        let dashes = dash_polyline(&pts, Dash::Dashed.pattern());
        assert_eq!(dashes.len(), 10, "100 points of 10.5-point periods");
        for d in &dashes[..9] {
            assert!((length(d) - 7.0).abs() < 1e-4, "dash of {}", length(d));
            assert!(d.len() >= 8, "a dash keeps the vertices it spans");
        }
        let starts: Vec<f32> = dashes.iter().map(|d| d[0].x).collect();
        assert!((starts[1] - 10.5).abs() < 1e-4 && (starts[2] - 21.0).abs() < 1e-4);
    }

    #[test]
    fn solid_is_one_polyline_and_bad_input_is_empty() {
        let pts = vec![Pos2::ZERO, Pos2::new(3.0, 4.0)];
        assert_eq!(dash_polyline(&pts, &[]), vec![pts.clone()]);
        assert!(dash_polyline(&pts[..1], &[]).is_empty());
        assert!(dash_polyline(&[], Dash::Dashed.pattern()).is_empty());
    }
}
