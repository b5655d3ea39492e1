//! Where a [`Scene`]'s parts land in pixels on a `width`×`height` target: the world → pixel
//! transform, the scale bar, the magnifier inset and the task-switch marks. The renderer draws
//! from it and an overlay (labels, HUD) reads it, so both agree to the pixel.

use glam::Vec2;

use super::scene::{Camera, Scene, TaskMark};

/// A scale bar: its length in metres and its ends in pixels (x right, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleBar {
    /// Length (m): 1, 2 or 5 times a power of ten.
    pub metres: f32,
    /// Left end (px).
    pub from_px: Vec2,
    /// Right end (px).
    pub to_px: Vec2,
}

/// The magnifier inset's square on the target and its own view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagnifierLayout {
    /// Top-left corner (px).
    pub min_px: Vec2,
    /// Side (px).
    pub side_px: u32,
    /// The inset's camera (aspect 1).
    pub camera: Camera,
    /// The inset's scale bar, in the target's pixels.
    pub scale_bar: ScaleBar,
}

impl MagnifierLayout {
    /// Where a world point lands in the inset, in the target's pixels.
    pub fn world_to_pixel(&self, p: Vec2) -> Vec2 {
        self.min_px + self.camera.world_to_pixel(p, self.side_px, self.side_px)
    }
}

/// The pixel geometry of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneLayout {
    /// Target size (px).
    pub size: (u32, u32),
    /// The main view's camera.
    pub camera: Camera,
    /// Pixels per metre of the main view.
    pub pixels_per_metre: f32,
    /// The main view's scale bar (drawn when the scene asks for one).
    pub scale_bar: ScaleBar,
    /// The magnifier inset, if the scene has one, the target is big enough for it and the main
    /// view is not already zoomed in as far.
    pub magnifier: Option<MagnifierLayout>,
    /// Task-switch marks and their pixels in the main view (for their labels).
    pub task_marks: Vec<(Vec2, TaskMark)>,
}

/// Margin between the target's edge and the scale bar or the magnifier (px, before scaling).
const EDGE_PX: f32 = 14.0;

/// The largest 1-2-5 length not above `metres` (positive and finite; else 1).
pub fn nice_length(metres: f32) -> f32 {
    if !(metres.is_finite() && metres > 0.0) {
        return 1.0;
    }
    let p = 10f32.powf(metres.log10().floor());
    let m = metres / p;
    let k = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    k * p
}

/// A scale bar about a fifth of `width_px` long, at `left_bottom` (px), for `ppm` pixels per
/// metre.
fn scale_bar(ppm: f32, width_px: f32, left_bottom: Vec2) -> ScaleBar {
    let metres = nice_length(0.2 * width_px / ppm.max(1e-9));
    ScaleBar {
        metres,
        from_px: left_bottom,
        to_px: left_bottom + Vec2::new(metres * ppm, 0.0),
    }
}

impl SceneLayout {
    /// The layout of `scene` on a `width`×`height` target. The margins from the target's edges
    /// scale with the style's widths (as [`super::Style::scaled`] scales them: its scale bar
    /// width over the default 3 px).
    pub fn new(scene: &Scene, width: u32, height: u32) -> SceneLayout {
        let (w, h) = (width.max(1), height.max(1));
        let k = scene.style.scale_bar_width_px / 3.0;
        let edge = EDGE_PX * k.max(0.25);
        let camera = scene.camera;
        let ppm = camera.pixels_per_metre(h);
        let bar = scale_bar(ppm, w as f32, Vec2::new(edge, h as f32 - edge));
        let magnifier = scene.magnifier.and_then(|m| {
            let side = (scene.style.magnifier_fraction * w.min(h) as f32).round();
            if side < 48.0 {
                return None;
            }
            let side_px = side as u32;
            let min_px = Vec2::new(
                (w as f32 - edge - side).round().max(0.0),
                (h as f32 - edge - side).round().max(0.0),
            );
            let camera = Camera::new(m.centre, m.half_height);
            let ippm = camera.pixels_per_metre(side_px);
            // Zoomed in as far as the inset already: it would show nothing new.
            if ppm >= 0.8 * ippm {
                return None;
            }
            let bar = scale_bar(
                ippm,
                side,
                min_px + Vec2::new(0.5 * edge, side - 0.5 * edge),
            );
            Some(MagnifierLayout {
                min_px,
                side_px,
                camera,
                scale_bar: bar,
            })
        });
        let task_marks = scene
            .task_switches
            .iter()
            .map(|m| (camera.world_to_pixel(m.at, w, h), *m))
            .collect();
        SceneLayout {
            size: (w, h),
            camera,
            pixels_per_metre: ppm,
            scale_bar: bar,
            magnifier,
            task_marks,
        }
    }

    /// Where a world point lands in the main view (px).
    pub fn world_to_pixel(&self, p: Vec2) -> Vec2 {
        self.camera.world_to_pixel(p, self.size.0, self.size.1)
    }

    /// The world point under pixel `p` of the main view.
    pub fn pixel_to_world(&self, p: Vec2) -> Vec2 {
        self.camera.pixel_to_world(p, self.size.0, self.size.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Magnifier;

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(0.7), 0.5);
        assert_eq!(nice_length(1.0), 1.0);
        assert_eq!(nice_length(3.9), 2.0);
        assert!((nice_length(0.06) - 0.05).abs() < 1e-7);
        assert_eq!(nice_length(-1.0), 1.0);
    }

    #[test]
    fn layout_transform_round_trips_and_the_bar_has_its_length() {
        let mut s = Scene::new(Camera::new(Vec2::new(1.0, 2.0), 3.0));
        s.magnifier = Some(Magnifier {
            centre: Vec2::new(1.5, 2.0),
            half_height: 0.2,
        });
        let l = SceneLayout::new(&s, 640, 480);
        let p = Vec2::new(0.3, 2.7);
        assert!((l.pixel_to_world(l.world_to_pixel(p)) - p).length() < 1e-5);
        let bar = l.scale_bar;
        assert!(((bar.to_px.x - bar.from_px.x) - bar.metres * l.pixels_per_metre).abs() < 1e-3);
        let m = l.magnifier.expect("magnifier");
        assert_eq!(m.side_px, 192);
        let centre = m.world_to_pixel(Vec2::new(1.5, 2.0));
        assert!((centre - (m.min_px + Vec2::splat(96.0))).length() < 1e-3);
        // Zoomed in as far as the inset: no inset.
        s.camera = Camera::new(Vec2::new(1.5, 2.0), 0.3);
        assert_eq!(SceneLayout::new(&s, 640, 480).magnifier, None);
    }
}
