//! The user's camera: fit or follow with a chosen span, then zoom and pan on top. Pure data
//! (no egui): the window and the browser turn scroll and drag into [`ViewControl::zoom_about`]
//! and [`ViewControl::pan_pixels`].

use glam::Vec2;

use super::scene::Camera;

/// Smallest and largest zoom factor relative to the fit or follow view.
pub const ZOOM_RANGE: (f32, f32) = (0.2, 400.0);

/// Default visible height of the follow camera (m).
pub const DEFAULT_FOLLOW_SPAN_M: f32 = 4.0;

/// How the view is chosen: fit or follow, the follow span, zoom and pan, the robot's drawn
/// size and the magnifier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewControl {
    /// Centre on the robot (else fit every task's path and the initial tube).
    pub follow: bool,
    /// Visible height of the follow view (m).
    pub follow_span_m: f32,
    /// Zoom factor on top of fit or follow (1 = none; 2 = half the span).
    pub zoom: f32,
    /// Pan on top of fit or follow (m, added to the view's centre).
    pub offset: Vec2,
    /// Drawn size of the robot relative to its real size (1 = the plant's axle 2R).
    pub robot_scale: f32,
    /// Show the magnifier inset when the tube is thinner than the robot.
    pub magnifier: bool,
}

impl Default for ViewControl {
    fn default() -> Self {
        Self {
            follow: false,
            follow_span_m: DEFAULT_FOLLOW_SPAN_M,
            zoom: 1.0,
            offset: Vec2::ZERO,
            robot_scale: 1.0,
            magnifier: true,
        }
    }
}

impl ViewControl {
    /// The camera: `fit` (or, following, one of the chosen span on `robot`), zoomed and panned.
    pub fn camera(&self, fit: Camera, robot: Option<Vec2>) -> Camera {
        let base = match robot {
            Some(p) if self.follow && p.is_finite() => {
                Camera::following(p, 0.5 * self.follow_span_m.max(1e-3))
            }
            _ => fit,
        };
        Camera::new(
            base.centre + self.offset,
            base.half_height / self.zoom.max(1e-6),
        )
    }

    /// Zoom by `factor` (> 1 zooms in) keeping the world point `cursor` where it is on screen;
    /// `current` is the camera before (what [`Self::camera`] gave).
    pub fn zoom_about(&mut self, current: Camera, cursor: Vec2, factor: f32) {
        if !(factor.is_finite() && factor > 0.0 && cursor.is_finite()) {
            return;
        }
        let zoom = (self.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
        let shrink = self.zoom / zoom;
        let centre = cursor + (current.centre - cursor) * shrink;
        self.offset += centre - current.centre;
        self.zoom = zoom;
    }

    /// Pan by a drag of `delta_px` pixels (x right, y down) on a target `height_px` high seen
    /// through `current`: the world under the pointer moves with it.
    pub fn pan_pixels(&mut self, current: Camera, delta_px: Vec2, height_px: u32) {
        if !delta_px.is_finite() {
            return;
        }
        let mpp = current.metres_per_pixel(height_px);
        self.offset -= Vec2::new(delta_px.x, -delta_px.y) * mpp;
    }

    /// Back to the plain fit or follow view (no zoom, no pan).
    pub fn reset(&mut self) {
        self.zoom = 1.0;
        self.offset = Vec2::ZERO;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoom_keeps_the_cursor_point_in_place_and_pan_moves_the_world() {
        let fit = Camera::new(Vec2::new(1.0, 0.0), 4.0);
        let mut v = ViewControl::default();
        let (w, h) = (400, 300);
        let cursor_px = Vec2::new(300.0, 80.0);
        let before = v.camera(fit, None);
        let cursor = before.pixel_to_world(cursor_px, w, h);
        v.zoom_about(before, cursor, 2.0);
        let after = v.camera(fit, None);
        assert!((after.half_height - 2.0).abs() < 1e-6);
        assert!((after.world_to_pixel(cursor, w, h) - cursor_px).length() < 1e-3);
        v.pan_pixels(after, Vec2::new(10.0, -5.0), h);
        let panned = v.camera(fit, None);
        let moved = panned.world_to_pixel(cursor, w, h);
        assert!((moved - (cursor_px + Vec2::new(10.0, -5.0))).length() < 1e-3);
        v.follow = true;
        v.reset();
        let c = v.camera(fit, Some(Vec2::new(5.0, 5.0)));
        assert_eq!(c.centre, Vec2::new(5.0, 5.0));
        assert!((c.half_height - 0.5 * DEFAULT_FOLLOW_SPAN_M).abs() < 1e-6);
    }
}
