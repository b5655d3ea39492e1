//! CPU tessellation of a [`Scene`] into coloured triangles in world coordinates.
//!
//! Anti-aliasing is geometric, so one sample per pixel is enough: every shape drawn through
//! [`Mesh::polyline`], [`Mesh::disc`], [`Mesh::convex_polygon`] or [`Mesh::arrow`] gets a fringe
//! one pixel wide centred on its true edge, whose alpha falls linearly from the colour's to 0
//! (the coverage of a one-pixel box filter). Thick lines are one continuous strip with mitred
//! joins (no overlaps, so translucent lines stay even); widths are given in pixels and
//! converted with the camera's scale, so a line looks the same at every zoom. The output is a
//! plain triangle list, drawn in order.

use bytemuck::{Pod, Zeroable};
use glam::Vec2;

use super::constraint;
use super::layout::{MagnifierLayout, ScaleBar, SceneLayout};
use super::scene::{Arrow, Camera, Colour, Robot, Scene, Style, Tube};

/// One vertex: world position (m) and linear RGBA colour (straight alpha).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// World position (m).
    pub pos: [f32; 2],
    /// Linear RGBA.
    pub colour: [f32; 4],
}

/// A growing triangle list, reused frame after frame (call [`Mesh::clear`]).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Triangle list: every three vertices make one triangle.
    pub vertices: Vec<Vertex>,
    /// Metres per pixel of the target being tessellated for.
    mpp: f32,
}

/// Half the width of the anti-aliasing fringe (px): edges fade from −0.5 px to +0.5 px.
const AA_HALF_PX: f32 = 0.5;

/// Polyline points closer than this (px) to the previous kept point are dropped: dense
/// sub-pixel samples (a robot trail) would only add triangles and noisy join normals.
const MIN_SPACING_PX: f32 = 0.5;

/// Farthest (px) a simplified polyline may stray from the points it replaces: a long chord
/// makes fat triangles, which a CPU rasteriser fills much faster than slivers.
const SIMPLIFY_TOLERANCE_PX: f32 = 0.2;

/// Most input segments one simplified segment may replace (bounds the work per point).
const SIMPLIFY_MAX_RUN: usize = 48;

/// Same colour, alpha 0 (the outer edge of a fringe).
fn clear(colour: [f32; 4]) -> [f32; 4] {
    [colour[0], colour[1], colour[2], 0.0]
}

impl Mesh {
    /// Empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Remove all vertices, keeping the allocation.
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    fn vertex(&mut self, p: Vec2, colour: [f32; 4]) {
        self.vertices.push(Vertex {
            pos: p.to_array(),
            colour,
        });
    }

    /// One triangle (hard edges: no anti-aliasing fringe).
    pub fn triangle(&mut self, a: Vec2, b: Vec2, c: Vec2, colour: [f32; 4]) {
        for p in [a, b, c] {
            self.vertex(p, colour);
        }
    }

    /// A quadrilateral `a b c d` (in order around its boundary; hard edges).
    pub fn quad(&mut self, a: Vec2, b: Vec2, c: Vec2, d: Vec2, colour: [f32; 4]) {
        self.triangle(a, b, c, colour);
        self.triangle(a, c, d, colour);
    }

    /// A quadrilateral with a colour per corner (interpolated).
    fn shaded_quad(&mut self, corners: [(Vec2, [f32; 4]); 4]) {
        for k in [0, 1, 2, 0, 2, 3] {
            self.vertex(corners[k].0, corners[k].1);
        }
    }

    /// A filled convex polygon (either winding; a repeated closing point is ignored) with
    /// anti-aliased edges.
    pub fn convex_polygon(&mut self, points: &[Vec2], colour: [f32; 4]) {
        let mut pts = dedup(points);
        if pts.len() > 3 && is_closed(&pts) {
            pts.pop();
        }
        let n = pts.len();
        if n < 3 {
            return;
        }
        let area2: f32 = (0..n).map(|i| pts[i].perp_dot(pts[(i + 1) % n])).sum();
        if area2 == 0.0 || !area2.is_finite() {
            return;
        }
        // Outward unit normal of edge i → i+1.
        let side = area2.signum();
        let edge_normal = |i: usize| -> Vec2 {
            let d = (pts[(i + 1) % n] - pts[i]).normalize_or_zero();
            Vec2::new(d.y, -d.x) * side
        };
        let aa = AA_HALF_PX * self.mpp;
        let offsets: Vec<Vec2> = (0..n)
            .map(|i| mitre(edge_normal((i + n - 1) % n), edge_normal(i)) * aa)
            .collect();
        let inner: Vec<Vec2> = pts.iter().zip(&offsets).map(|(p, o)| *p - *o).collect();
        for i in 1..n - 1 {
            self.triangle(inner[0], inner[i], inner[i + 1], colour);
        }
        let edge = clear(colour);
        for i in 0..n {
            let j = (i + 1) % n;
            self.shaded_quad([
                (inner[i], colour),
                (pts[i] + offsets[i], edge),
                (pts[j] + offsets[j], edge),
                (inner[j], colour),
            ]);
        }
    }

    /// A filled disc of world radius `r` (anti-aliased).
    pub fn disc(&mut self, centre: Vec2, r: f32, colour: [f32; 4]) {
        let r_px = r / self.mpp.max(1e-9);
        let n = (r_px * 1.5).ceil().clamp(6.0, 48.0) as usize;
        let pts: Vec<Vec2> = (0..n)
            .map(|i| {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                centre + Vec2::new(a.cos(), a.sin()) * r
            })
            .collect();
        self.convex_polygon(&pts, colour);
    }

    /// A thick anti-aliased polyline of `width_px` pixels; `closed` joins the last point to
    /// the first. Lines thinner than a pixel are drawn a pixel wide with proportionally less
    /// alpha (the same coverage).
    pub fn polyline(&mut self, points: &[Vec2], width_px: f32, colour: [f32; 4], closed: bool) {
        if !(width_px > 0.0 && width_px.is_finite()) {
            return;
        }
        let mut pts = thin(points, MIN_SPACING_PX * self.mpp);
        let closed = closed && pts.len() > 2;
        if closed && is_closed(&pts) {
            pts.pop();
        }
        let keep = simplify(&[&pts], SIMPLIFY_TOLERANCE_PX * self.mpp);
        let pts: Vec<Vec2> = keep.iter().map(|&i| pts[i]).collect();
        let n = pts.len();
        if n < 2 || (closed && n < 3) {
            return;
        }
        let inner = (0.5 * width_px - AA_HALF_PX).abs() * self.mpp;
        let outer = (0.5 * width_px + AA_HALF_PX) * self.mpp;
        let core = [
            colour[0],
            colour[1],
            colour[2],
            colour[3] * width_px.min(1.0),
        ];
        let edge = clear(colour);
        let normals = mitred_normals(&pts, closed);
        let section = |i: usize| -> [Vec2; 4] {
            let (p, m) = (pts[i], normals[i]);
            [p + m * outer, p + m * inner, p - m * inner, p - m * outer]
        };
        let seg_count = if closed { n } else { n - 1 };
        for i in 0..seg_count {
            let a = section(i);
            let b = section((i + 1) % n);
            for (k, (c0, c1)) in [(edge, core), (core, core), (core, edge)]
                .into_iter()
                .enumerate()
            {
                self.shaded_quad([(a[k], c0), (a[k + 1], c1), (b[k + 1], c1), (b[k], c0)]);
            }
        }
    }

    /// An arrow: shaft of `width_px` and a triangular head, all in `colour` (anti-aliased).
    pub fn arrow(&mut self, arrow: &Arrow, width_px: f32, colour: [f32; 4]) {
        let len = arrow.vector.length();
        if !len.is_finite() || len < self.mpp {
            return;
        }
        let dir = arrow.vector / len;
        let head_len = (4.0 * width_px * self.mpp).min(0.5 * len);
        let head_hw = 0.6 * head_len;
        let tip = arrow.from + arrow.vector;
        let base = tip - dir * head_len;
        self.polyline(
            &[arrow.from, base + dir * 0.5 * self.mpp],
            width_px,
            colour,
            false,
        );
        let side = Vec2::new(-dir.y, dir.x) * head_hw;
        self.convex_polygon(&[tip, base + side, base - side], colour);
    }

    fn set_scale(&mut self, mpp: f32) {
        self.mpp = mpp;
    }

    /// Metres per pixel of the target being tessellated for (pixel widths convert with it).
    pub fn metres_per_pixel(&self) -> f32 {
        self.mpp
    }
}

fn dedup(points: &[Vec2]) -> Vec<Vec2> {
    thin(points, 1e-7)
}

/// The finite points of `points` at least `min_dist` apart (consecutively); the last finite
/// point is always kept (it replaces a kept point closer than `min_dist` to it).
fn thin(points: &[Vec2], min_dist: f32) -> Vec<Vec2> {
    let min2 = (min_dist * min_dist).max(1e-14);
    let mut out: Vec<Vec2> = Vec::with_capacity(points.len());
    let mut last = None;
    for p in points.iter().filter(|p| p.is_finite()) {
        last = Some(*p);
        if out.last().is_none_or(|q| q.distance_squared(*p) > min2) {
            out.push(*p);
        }
    }
    if let Some(p) = last
        && out.last() != Some(&p)
    {
        if out.len() > 1 {
            out.pop();
        }
        out.push(p);
    }
    out
}

/// Squared distance from `p` to the segment `a b`.
fn segment_distance2(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance_squared(a + d * t)
}

/// Indices of the points kept when the polylines `lines` (all of one length) are simplified
/// together: greedily, each kept chord runs as far as every skipped point of every line stays
/// within `tol` of it (and at most [`SIMPLIFY_MAX_RUN`] points). First and last are kept.
fn simplify(lines: &[&[Vec2]], tol: f32) -> Vec<usize> {
    let n = lines.iter().map(|l| l.len()).min().unwrap_or(0);
    if n < 3 {
        return (0..n).collect();
    }
    let tol2 = tol * tol;
    let mut keep = vec![0];
    let (mut a, mut j) = (0, 2);
    while j < n {
        let fits = j - a <= SIMPLIFY_MAX_RUN
            && (a + 1..j).all(|k| {
                lines
                    .iter()
                    .all(|l| segment_distance2(l[k], l[a], l[j]) <= tol2)
            });
        if fits {
            j += 1;
        } else {
            a = j - 1;
            keep.push(a);
            j = a + 2;
        }
    }
    keep.push(n - 1);
    keep
}

/// Mitred join direction between unit normals `n_in` and `n_out`: their bisector scaled so
/// that an offset along it keeps distance 1 from both edges (limited to 4 at sharp turns).
fn mitre(n_in: Vec2, n_out: Vec2) -> Vec2 {
    let avg = (n_in + n_out).normalize_or_zero();
    let avg = if avg == Vec2::ZERO { n_out } else { avg };
    avg / avg.dot(n_out).max(0.25)
}

/// Left mitred normals (see [`mitre`]) at every point of a deduplicated polyline; `closed`
/// wraps the last point to the first.
fn mitred_normals(pts: &[Vec2], closed: bool) -> Vec<Vec2> {
    let n = pts.len();
    let seg_normal = |i: usize| -> Vec2 {
        let t = (pts[(i + 1) % n] - pts[i % n]).normalize_or_zero();
        Vec2::new(-t.y, t.x)
    };
    (0..n)
        .map(|i| {
            if closed {
                mitre(seg_normal((i + n - 1) % n), seg_normal(i))
            } else if i == 0 {
                seg_normal(0)
            } else if i == n - 1 {
                seg_normal(n - 2)
            } else {
                mitre(seg_normal(i - 1), seg_normal(i))
            }
        })
        .collect()
}

/// Whether a polyline is closed (its last point equals its first, within 1 µm).
pub fn is_closed(points: &[Vec2]) -> bool {
    points.len() > 2
        && points
            .first()
            .zip(points.last())
            .is_some_and(|(a, b)| a.distance(*b) < 1e-6)
}

/// Offsets of a polyline by ±`d` along its (mitred) normals: `(left, right)`.
/// A closed polyline (see [`is_closed`]) gets wrapped normals and closed offsets.
pub fn offset_polyline(points: &[Vec2], d: f32) -> (Vec<Vec2>, Vec<Vec2>) {
    let closed = is_closed(points);
    let mut pts = dedup(points);
    if closed && pts.len() > 1 {
        pts.pop();
    }
    if pts.len() < 2 {
        return (Vec::new(), Vec::new());
    }
    let normals = mitred_normals(&pts, closed);
    let mut left: Vec<Vec2> = pts.iter().zip(&normals).map(|(p, m)| *p + *m * d).collect();
    let mut right: Vec<Vec2> = pts.iter().zip(&normals).map(|(p, m)| *p - *m * d).collect();
    if closed {
        left.push(left[0]);
        right.push(right[0]);
    }
    (left, right)
}

/// The index ranges of the runs of `points` whose segments touch the box `lo..hi` (each run's
/// points, its segments' ends included): what a view of that box can show of the polyline.
fn visible_runs(points: &[Vec2], lo: Vec2, hi: Vec2) -> Vec<std::ops::Range<usize>> {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for (i, w) in points.windows(2).enumerate() {
        let (a, b) = (w[0].min(w[1]), w[0].max(w[1]));
        if a.cmple(hi).all() && b.cmpge(lo).all() {
            match runs.last_mut() {
                Some(r) if r.end == i + 1 => r.end = i + 2,
                _ => runs.push(i..i + 2),
            }
        }
    }
    runs
}

/// [`Mesh::polyline`] of only the parts of `points` that touch the box `lo..hi` (a closed
/// polyline stays closed when all of it does).
fn polyline_in(
    mesh: &mut Mesh,
    points: &[Vec2],
    (lo, hi): (Vec2, Vec2),
    width_px: f32,
    colour: [f32; 4],
    closed: bool,
) {
    let runs = visible_runs(points, lo, hi);
    if runs.len() == 1 && runs[0] == (0..points.len()) {
        mesh.polyline(points, width_px, colour, closed);
        return;
    }
    for r in runs {
        mesh.polyline(&points[r], width_px, colour, false);
    }
}

fn tube(mesh: &mut Mesh, tube: &Tube, style: &Style, (lo, hi): (Vec2, Vec2)) {
    if !(tube.kappa1.is_finite() && tube.kappa1 > 0.0) {
        return;
    }
    let pad = Vec2::splat(tube.kappa1);
    let runs = visible_runs(&tube.centreline, lo - pad, hi + pad);
    if runs.len() == 1 && runs[0] == (0..tube.centreline.len()) {
        band(mesh, &tube.centreline, tube.kappa1, style);
    } else {
        for r in runs {
            band(mesh, &tube.centreline[r], tube.kappa1, style);
        }
    }
}

/// The faint band of half-width `kappa1` about `centreline`.
fn band(mesh: &mut Mesh, centreline: &[Vec2], kappa1: f32, style: &Style) {
    let (left, right) = offset_polyline(centreline, kappa1);
    if left.len() < 2 {
        return;
    }
    // Both sides simplified at the same indices, so the fill quads stay between them.
    let keep = simplify(&[&left, &right], SIMPLIFY_TOLERANCE_PX * mesh.mpp);
    let left: Vec<Vec2> = keep.iter().map(|&i| left[i]).collect();
    let right: Vec<Vec2> = keep.iter().map(|&i| right[i]).collect();
    let fill = style.tube_fill.to_linear();
    for i in 0..left.len() - 1 {
        mesh.quad(left[i], right[i], right[i + 1], left[i + 1], fill);
    }
    let edge = style.tube_edge.to_linear();
    let closed = is_closed(&left);
    mesh.polyline(&left, style.tube_edge_width_px, edge, closed);
    mesh.polyline(&right, style.tube_edge_width_px, edge, closed);
}

fn grid(mesh: &mut Mesh, scene: &Scene, camera: &Camera, spacing: f32, aspect: f32) {
    if !(spacing.is_finite() && spacing > 0.0) {
        return;
    }
    let mut spacing = spacing;
    let mut steps = 0;
    while spacing / mesh.mpp < 8.0 && steps < 40 {
        spacing *= 2.0;
        steps += 1;
    }
    // Zoomed in (a magnifier, a close view): finer lines, so the grid still gives the scale.
    while spacing / mesh.mpp > 160.0 && steps < 40 {
        spacing *= 0.5;
        steps += 1;
    }
    let style = &scene.style;
    let (lo, hi) = camera.visible(aspect);
    let pad = Vec2::splat(spacing);
    let (lo, hi) = (lo - pad, hi + pad);
    let minor = style.grid.to_linear();
    let axes = style.grid_axes.to_linear();
    let w = style.grid_width_px;
    let i0 = (lo.x / spacing).floor() as i64;
    let i1 = (hi.x / spacing).ceil() as i64;
    for i in i0..=i1 {
        let x = i as f32 * spacing;
        let c = if i == 0 { axes } else { minor };
        mesh.polyline(&[Vec2::new(x, lo.y), Vec2::new(x, hi.y)], w, c, false);
    }
    let j0 = (lo.y / spacing).floor() as i64;
    let j1 = (hi.y / spacing).ceil() as i64;
    for j in j0..=j1 {
        let y = j as f32 * spacing;
        let c = if j == 0 { axes } else { minor };
        mesh.polyline(&[Vec2::new(lo.x, y), Vec2::new(hi.x, y)], w, c, false);
    }
}

/// Body geometry of the robot drawing, relative to its pose: `(body_half_length,
/// body_half_width)` in metres. The body is a rectangle centred on the pose.
pub fn robot_body_half_extents(robot: &Robot) -> (f32, f32) {
    (0.9 * robot.half_axle, 0.78 * robot.half_axle)
}

fn robot(mesh: &mut Mesh, robot: &Robot, scene: &Scene) {
    let style = &scene.style;
    let c = robot.position();
    let f = Vec2::new(robot.psi.cos(), robot.psi.sin());
    let l = Vec2::new(-f.y, f.x);
    let at = |u: f32, v: f32| c + f * u + l * v;
    let ha = robot.half_axle;
    let wr = robot.wheel_radius;
    let ww = 0.16 * ha;
    // Wheels (outside the body, so the body's pixels stay symmetric about the pose).
    let wheel = style.robot_wheels.to_linear();
    let rect =
        |u0: f32, u1: f32, v0: f32, v1: f32| [at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)];
    for side in [-1.0f32, 1.0] {
        let v = side * ha;
        mesh.convex_polygon(&rect(-wr, wr, v - ww, v + ww), wheel);
    }
    // Axle stub between body and wheels.
    let (bl, bw) = robot_body_half_extents(robot);
    mesh.convex_polygon(&rect(-0.05 * ha, 0.05 * ha, -ha, ha), wheel);
    // Body: a translucent fill (the constraint disk, the target and the path read through it)
    // in an opaque outline.
    let body = rect(-bl, bl, -bw, bw);
    let fill = style.robot_body.with_alpha(style.robot_fill_alpha);
    mesh.convex_polygon(&body, fill.to_linear());
    mesh.polyline(
        &body,
        style.robot_outline_width_px,
        style.robot_body.to_linear(),
        true,
    );
    // Heading mark: a nose in front of the body.
    mesh.convex_polygon(
        &[at(bl + 0.65 * ha, 0.0), at(bl, 0.4 * ha), at(bl, -0.4 * ha)],
        style.robot_heading.to_linear(),
    );
}

/// Tessellate `scene` for a `width`×`height` pixel target into `mesh` (cleared first): the
/// main view, with the scale bar and the frame of the region the magnifier shows. The
/// magnifier's own content is [`tessellate_magnifier`]'s.
///
/// Draw order: grid, other references, the faint κ1 band, reference, task-switch marks, past
/// trails, trail, ghost trail, robot, target outline, ghost outline, constraint region (disk,
/// wedge), arrows, error vector and reference point, scale bar.
pub fn tessellate(mesh: &mut Mesh, scene: &Scene, width: u32, height: u32) {
    mesh.clear();
    let layout = SceneLayout::new(scene, width, height);
    content(mesh, scene, &scene.camera, width, height);
    if let Some(m) = &layout.magnifier {
        // Where the inset looks, framed in the main view.
        let (lo, hi) = m.camera.visible(1.0);
        mesh.polyline(
            &[lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)],
            scene.style.outline_width_px,
            scene.style.magnifier_frame.to_linear(),
            true,
        );
    }
    if scene.scale_bar {
        draw_scale_bar(
            mesh,
            &layout.scale_bar,
            &scene.camera,
            (width, height),
            &scene.style,
        );
    }
}

/// Tessellate the magnifier inset of `scene` into `mesh` (cleared first) in the inset's own
/// world coordinates: the background, the scene through the inset's camera, its scale bar and
/// a frame. `None` (and an empty mesh) when the scene has no magnifier or the target is too
/// small for one; else the inset's layout (its camera and where it goes on the target).
pub fn tessellate_magnifier(
    mesh: &mut Mesh,
    scene: &Scene,
    width: u32,
    height: u32,
) -> Option<MagnifierLayout> {
    mesh.clear();
    let m = SceneLayout::new(scene, width, height).magnifier?;
    let side = m.side_px;
    mesh.set_scale(m.camera.metres_per_pixel(side));
    let (lo, hi) = m.camera.visible(1.0);
    let bg = scene.style.background.to_linear();
    mesh.quad(lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y), bg);
    content(mesh, scene, &m.camera, side, side);
    // The bar in the inset's own pixels (its layout is in the target's).
    let bar = ScaleBar {
        metres: m.scale_bar.metres,
        from_px: m.scale_bar.from_px - m.min_px,
        to_px: m.scale_bar.to_px - m.min_px,
    };
    draw_scale_bar(mesh, &bar, &m.camera, (side, side), &scene.style);
    let w = 1.5 * scene.style.outline_width_px;
    let inset = Vec2::splat(0.5 * w * mesh.mpp);
    let (lo, hi) = (lo + inset, hi - inset);
    mesh.polyline(
        &[lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)],
        w,
        scene.style.magnifier_frame.to_linear(),
        true,
    );
    Some(m)
}

/// A scale bar with end ticks on a light halo, from its pixel geometry on a `w`×`h` target
/// seen through `camera`.
fn draw_scale_bar(
    mesh: &mut Mesh,
    bar: &ScaleBar,
    camera: &Camera,
    (w, h): (u32, u32),
    style: &Style,
) {
    let world = |p: Vec2| camera.pixel_to_world(p, w, h);
    let tick = Vec2::new(0.0, 3.0 * style.scale_bar_width_px);
    let lines = [
        [bar.from_px, bar.to_px],
        [bar.from_px - tick, bar.from_px],
        [bar.to_px - tick, bar.to_px],
    ];
    let halo = style.background.with_alpha(220).to_linear();
    for l in &lines {
        mesh.polyline(
            &[world(l[0]), world(l[1])],
            style.scale_bar_width_px + 3.0,
            halo,
            false,
        );
    }
    for l in &lines {
        mesh.polyline(
            &[world(l[0]), world(l[1])],
            style.scale_bar_width_px,
            style.scale_bar.to_linear(),
            false,
        );
    }
}

/// Everything but the scale bar and the magnifier, seen through `camera` on a
/// `width`×`height` target (sets the mesh's scale).
fn content(mesh: &mut Mesh, scene: &Scene, camera: &Camera, width: u32, height: u32) {
    let aspect = width.max(1) as f32 / height.max(1) as f32;
    mesh.set_scale(camera.metres_per_pixel(height));
    let mpp = mesh.mpp;
    let style = &scene.style;
    if let Some(g) = scene.grid {
        grid(mesh, scene, camera, g.spacing, aspect);
    }
    // Only what this view can show is tessellated (a magnifier sees a few centimetres).
    let (lo, hi) = camera.visible(aspect);
    let pad = Vec2::splat(16.0 * mpp);
    let view = (lo - pad, hi + pad);
    let faint = style.other_reference.to_linear();
    for path in &scene.other_references {
        let w = style.other_reference_width_px;
        polyline_in(mesh, path, view, w, faint, is_closed(path));
    }
    if let Some(t) = &scene.tube {
        tube(mesh, t, style, view);
    }
    polyline_in(
        mesh,
        &scene.reference,
        view,
        style.reference_width_px,
        style.reference.to_linear(),
        is_closed(&scene.reference),
    );
    let sw = style.task_switch.to_linear();
    let ring = style.background.to_linear();
    for m in &scene.task_switches {
        mesh.disc(m.at, (style.task_switch_radius_px + 1.0) * mpp, ring);
        mesh.disc(m.at, style.task_switch_radius_px * mpp, sw);
    }
    let past = style.past_trail.to_linear();
    for piece in &scene.past_trails {
        polyline_in(mesh, piece, view, style.trail_width_px, past, false);
    }
    let trail = style.trail.to_linear();
    polyline_in(mesh, &scene.trail, view, style.trail_width_px, trail, false);
    let ghost = style.ghost.to_linear();
    let w = 0.75 * style.trail_width_px;
    polyline_in(mesh, &scene.ghost_trail, view, w, ghost, false);
    if let Some(r) = &scene.robot {
        robot(mesh, r, scene);
    }
    if let Some(t) = &scene.target {
        constraint::robot_outline(mesh, t, style.target, style.outline_width_px);
    }
    if let Some(g) = &scene.ghost {
        constraint::robot_outline(mesh, g, style.ghost, style.outline_width_px);
    }
    if let Some(c) = &scene.ghost_constraint {
        constraint::draw_outline(mesh, c, style.ghost, style.outline_width_px);
    }
    if let Some(c) = &scene.constraint {
        constraint::draw_region(mesh, c, style);
    }
    draw_arrow(
        mesh,
        scene.nominal_arrow.as_ref(),
        style.arrow_width_px,
        style.nominal_arrow,
    );
    draw_arrow(
        mesh,
        scene.safety_arrow.as_ref(),
        style.arrow_width_px,
        style.safety_arrow,
    );
    if let Some(c) = &scene.constraint {
        constraint::draw_marks(mesh, c, style);
    } else if let Some(p) = scene.reference_point {
        mesh.disc(p, (style.reference_point_radius_px + 1.5) * mpp, ring);
        mesh.disc(
            p,
            style.reference_point_radius_px * mpp,
            style.reference_point.to_linear(),
        );
    }
}

fn draw_arrow(mesh: &mut Mesh, arrow: Option<&Arrow>, width_px: f32, colour: Colour) {
    if let Some(a) = arrow {
        mesh.arrow(a, width_px, colour.to_linear());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::circle_polyline;

    #[test]
    fn offsets_of_a_circle_have_the_right_radius() {
        let c = circle_polyline(Vec2::ZERO, 2.5, 256);
        let (l, r) = offset_polyline(&c, 0.5);
        assert!(is_closed(&l) && is_closed(&r));
        // Counter-clockwise circle: left of travel is inside.
        for p in &l {
            assert!((p.length() - 2.0).abs() < 1e-3, "{}", p.length());
        }
        for p in &r {
            assert!((p.length() - 3.0).abs() < 1e-3);
        }
    }

    #[test]
    fn empty_scene_draws_only_grid() {
        let mut m = Mesh::new();
        let s = Scene {
            grid: None,
            ..Default::default()
        };
        tessellate(&mut m, &s, 100, 100);
        assert!(m.vertices.is_empty());
    }
}
