//! The heads-up overlay of a frame, drawn with egui over the wgpu scene: the same code paints
//! it in the window (over the scene view) and off-screen in `render`'s frames
//! ([`super::hud_frames`]).
//!
//! What it shows ([`HudLevel::Full`]): time, task, controller (and ghost), κ1 and κ2, the
//! margins ‖ζ1‖/κ1 and ‖ζ2‖/κ2 as gauges in the scene's margin colours, a legend of what each
//! colour and arrow means, the length of the scene's scale bar (and of the magnifier's, with
//! its zoom), labels at the task-switch marks the scene shows (once reached), and two
//! error-space insets: the (e1, e2) plane
//! with the κ1 circle and the disk √(κ1² − e3²) the constraint ‖ζ1‖ < κ1 leaves for the
//! position errors at the current heading error (the picture of the time-varying barrier
//! Lyapunov function), and the (ζ2,v, ζ2,ω) plane with κ2. [`HudLevel::Minimal`] keeps time
//! and gauges; [`HudLevel::None`] draws nothing.
//!
//! Rooms: [`data`] ([`Hud`], [`FrameGeometry`], [`HudLevel`]), [`gauges`] (the info box),
//! [`legend`] (legend, scale-bar and switch labels), [`insets`] (the error planes), [`place`]
//! (where the boxes go, none over another), [`ink`] (colours and font).
//!
//! [`Hud`] is plain data built from a recorded trace up to one sample ([`Hud::from_trace`]),
//! so a frame depends only on the run up to its instant. Where the scene's parts landed comes
//! from the scene itself ([`FrameGeometry`], its [`SceneLayout`]), so labels and bars agree to
//! the pixel.

pub mod data;
pub mod gauges;
pub mod ink;
pub mod insets;
pub mod legend;
pub mod place;

pub use data::{FrameGeometry, GhostHud, Hud, HudLevel, INSET_TRAIL_S};
pub use ink::egui_colour;
pub use insets::step1_plane;
pub use legend::{LegendEntry, Swatch, arm_legend_entries, legend_entries, length_label};
pub use place::{Placement, Wants, place};

use egui::{Rect, Vec2};

/// Paint the overlay for `hud` at `level` over the scene that fills `rect` (points), its boxes
/// placed by [`place`] around what the scene drew; `extra` is the size of a box the caller
/// draws itself, placed with them. Returns where every box went.
pub fn paint(
    painter: &egui::Painter,
    rect: Rect,
    hud: &Hud,
    level: HudLevel,
    extra: Option<Vec2>,
) -> Placement {
    let painter = painter.with_clip_rect(rect);
    let full = level == HudLevel::Full;
    let mut fixed = Vec::new();
    fixed.extend(hud.magnifier_rect(rect).map(|m| ("magnifier", m)));
    let scale = if full {
        legend::scale_bar_labels(&painter, rect, hud)
    } else {
        legend::scale_bar_rect(rect, hud)
    };
    fixed.extend(scale.map(|r| ("scale bar", r)));
    let long = gauges::InfoBox::new(hud, full);
    let short = gauges::InfoBox::new(hud, false);
    let key = full.then(|| legend::Legend::new(&painter, hud));
    let wants = Wants {
        fixed,
        info: (level != HudLevel::None).then(|| [long.size(), short.size()]),
        insets: full,
        extra,
        legend: key.as_ref().map(|k| k.size),
    };
    let placement = place(rect, &wants);
    if let Some((r, is_short)) = placement.info {
        if is_short { &short } else { &long }.paint(&painter, r);
    }
    if let Some(rects) = placement.insets {
        insets::insets(&painter, rects, hud);
    }
    if let (Some(k), Some(r)) = (&key, placement.legend) {
        k.paint(&painter, r, hud);
    }
    if full {
        // Last, so no box hides which switch a mark is.
        legend::switch_labels(&painter, rect, hud);
    }
    placement
}
