//! The live plots' series decimated to the pixels they have: a chord replaces a run of points
//! while every skipped point stays within a tolerance of it (exported figures keep every point).

use egui::Pos2;

/// Farthest (pixels) a live plot's series may stray from its data points: a live plot of a few
/// hundred pixels draws a few dozen to a hundred points per line instead of all 300, each
/// point costing a software rasterizer (lavapipe) a handful of feathered triangles.
pub const PLOT_TOLERANCE_PX: f32 = 0.25;

/// Longest run of points one kept segment may replace (bounds the work per point).
const DECIMATE_MAX_RUN: usize = 64;

/// `points` (screen space) decimated to what the pixels show: greedily, each kept chord runs
/// as far as every skipped point stays within `tol` (points) of it, and at most
/// [`DECIMATE_MAX_RUN`] points. The first and the last point are kept.
pub fn decimate(points: Vec<Pos2>, tol: f32) -> Vec<Pos2> {
    let n = points.len();
    if n < 3 {
        return points;
    }
    let off_chord = |k: usize, a: usize, b: usize| {
        let (p, a, b) = (points[k], points[a], points[b]);
        let d = b - a;
        let len2 = d.length_sq();
        let t = if len2 > 0.0 {
            ((p - a).dot(d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.distance_sq(a + d * t)
    };
    let tol2 = tol * tol;
    let mut out = vec![points[0]];
    let (mut a, mut j) = (0, 2);
    while j < n {
        if j - a <= DECIMATE_MAX_RUN && (a + 1..j).all(|k| off_chord(k, a, j) <= tol2) {
            j += 1;
        } else {
            a = j - 1;
            out.push(points[a]);
            j = a + 2;
        }
    }
    out.push(points[n - 1]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_ends_and_corners_within_the_tolerance() {
        // A straight run then a corner: the straight part goes to its ends, the corner stays.
        let mut pts: Vec<Pos2> = (0..=50).map(|i| Pos2::new(i as f32, 0.0)).collect();
        pts.extend((1..=50).map(|i| Pos2::new(50.0, i as f32)));
        let kept = decimate(pts.clone(), 0.25);
        assert_eq!(
            kept,
            vec![Pos2::ZERO, Pos2::new(50.0, 0.0), Pos2::new(50.0, 50.0)]
        );
        // A sine sampled finely: far fewer points, none of the originals farther than 0.25
        // from the kept polyline.
        let sine: Vec<Pos2> = (0..300)
            .map(|i| Pos2::new(i as f32 * 0.5, 20.0 * (i as f32 * 0.03).sin()))
            .collect();
        let kept = decimate(sine.clone(), 0.25);
        assert!(kept.len() < sine.len() / 3, "{} points kept", kept.len());
        for p in &sine {
            let d = kept
                .windows(2)
                .map(|w| {
                    let (a, b) = (w[0], w[1]);
                    let t = ((*p - a).dot(b - a) / (b - a).length_sq()).clamp(0.0, 1.0);
                    p.distance(a + (b - a) * t)
                })
                .fold(f32::INFINITY, f32::min);
            assert!(d <= 0.25 + 1e-4, "{p:?} is {d} off");
        }
        assert_eq!(decimate(sine[..2].to_vec(), 0.25), sine[..2].to_vec());
    }
}
