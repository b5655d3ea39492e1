//! The mesh and its primitives: coloured triangles in world coordinates, with thick lines,
//! discs, convex polygons and arrows whose widths are given in pixels.
//!
//! Anti-aliasing is geometric, so one sample per pixel is enough: every shape drawn through
//! [`Mesh::polyline`], [`Mesh::disc`], [`Mesh::convex_polygon`] or [`Mesh::arrow`] gets a fringe
//! one pixel wide centred on its true edge, whose alpha falls linearly from the colour's to 0
//! (the coverage of a one-pixel box filter). Thick lines are one continuous strip with mitred
//! joins (no overlaps, so translucent lines stay even); widths are given in pixels and
//! converted with the mesh's scale, so a line looks the same at every zoom. The output is a
//! plain triangle list, drawn in order. What a scene is made of is [`super::tess`]'s.

use bytemuck::{Pod, Zeroable};
use glam::Vec2;

use super::scene::Arrow;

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
pub(super) const MIN_SPACING_PX: f32 = 0.5;

/// Farthest (px) a simplified polyline may stray from the points it replaces: a long chord
/// makes fat triangles, which a CPU rasteriser fills much faster than slivers.
pub(super) const SIMPLIFY_TOLERANCE_PX: f32 = 0.2;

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

    /// Tessellate for a target of `mpp` metres per pixel from now on.
    pub(super) fn set_scale(&mut self, mpp: f32) {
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
pub(super) fn thin(points: &[Vec2], min_dist: f32) -> Vec<Vec2> {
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
pub(super) fn simplify(lines: &[&[Vec2]], tol: f32) -> Vec<usize> {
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
pub(super) fn visible_runs(points: &[Vec2], lo: Vec2, hi: Vec2) -> Vec<std::ops::Range<usize>> {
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
pub(super) fn polyline_in(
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
