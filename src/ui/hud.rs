//! The window's overlay: the frame's [`Hud`] built from the live run and painted over the
//! scene view by the same code as `render`'s frames ([`overlay::paint`]).

use super::App;
use crate::render::overlay::{self, Hud, HudLevel};

/// The overlay of the app's run now, over the scene the view last drew.
pub fn hud(app: &App) -> Option<Hud> {
    let sim = app.run.shown();
    let last = sim.trace.samples.len().checked_sub(1)?;
    Hud::from_trace(
        &sim.scenario,
        sim.kind.name(),
        &sim.trace,
        last,
        app.run.shown_ghost().map(|g| &g.trace),
        app.view.scene_geometry.clone()?,
    )
}

/// Paint the overlay over the scene view's `rect` at the view's level, with room kept for a
/// box of size `extra` the caller draws; where its boxes went (kept in the view's
/// `overlay_boxes` for the tests and the page's status).
pub fn paint(
    app: &mut App,
    ui: &egui::Ui,
    rect: egui::Rect,
    extra: Option<egui::Vec2>,
) -> overlay::Placement {
    let placement = match hud(app) {
        Some(h) => overlay::paint(&ui.painter_at(rect), rect, &h, app.view.hud, extra),
        None => overlay::place(
            rect,
            &overlay::Wants {
                extra,
                ..Default::default()
            },
        ),
    };
    app.view.overlay_boxes = placement.boxes();
    placement
}

/// How much of the overlay the scene view shows: none, minimal (time and gauges) or full.
pub fn controls(app: &mut App, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("overlay").on_hover_text(
            "What the scene view writes over the scene (as `render --hud`): minimal is time and \
             the margin gauges; full adds task, controller, κ, legend, scale and switch \
             labels, and the error-space insets",
        );
        for level in HudLevel::ALL {
            ui.selectable_value(&mut app.view.hud, level, level.name());
        }
    });
}
