//! The ghost run's readouts beside the main run's: its margins ‖ζ1‖/κ1 and ‖ζ2‖/κ2 in the
//! margin colours, its violations and the first one's time, under a heading in the ghost's
//! colour: its controller's colour in the plots, which the scene draws its outline in.

use super::{App, ghost_colour};
use crate::sim::Simulation;
use egui::{Color32, RichText};

/// The margins (‖ζ1‖/κ1, ‖ζ2‖/κ2) of a run's last step (eq. 3); zeros before κ1 is known.
pub fn margins(sim: &Simulation) -> (f64, f64) {
    let last = &sim.last;
    let c = &last.command;
    let z1: f64 = c.step1.z().iter().map(|x| x * x).sum::<f64>().sqrt();
    if last.kappa1 > 0.0 {
        (z1 / last.kappa1, c.z2.norm() / last.kappa2)
    } else {
        (0.0, 0.0)
    }
}

/// The colour a margin ratio reads in (the scene's margin scale).
pub fn ratio_colour(r: f64) -> Color32 {
    let c = crate::render::margin_colour(r as f32).0;
    Color32::from_rgb(c[0], c[1], c[2])
}

/// The violations readout of a run's whole-run metrics: "none", or the violating steps and the
/// first violation's time in red (claim C1: ‖ζ1‖ < κ1 and ‖ζ2‖ < κ2).
pub fn violations_label(ui: &mut egui::Ui, m: &crate::sim::run::metrics::SegmentMetrics) {
    match m.totals.first_violation_time_s {
        Some(t) => ui.label(
            RichText::new(format!(
                "{} steps, first at t = {t:.3} s",
                m.totals.violations
            ))
            .color(Color32::from_rgb(200, 30, 30)),
        ),
        None => ui.label("none"),
    };
}

/// The ghost's readouts, if a ghost runs (nothing otherwise).
pub fn readouts(app: &App, ui: &mut egui::Ui) {
    let (Some(g), Some(kind)) = (app.run.shown_ghost(), app.run.ghost_kind()) else {
        return;
    };
    let c = ghost_colour(kind).0;
    let name = if app.ghost_runs_start_law() {
        format!("ghost: {}, the start law (before training)", kind.name())
    } else {
        format!("ghost: {}", kind.name())
    };
    ui.label(
        RichText::new(name)
            .strong()
            .color(Color32::from_rgb(c[0], c[1], c[2])),
    )
    .on_hover_text(
        "The second controller on the same reference: an outline in the scene, in its \
         controller's colour in the plots",
    );
    let (r1, r2) = margins(g);
    egui::Grid::new("ghost_margins")
        .num_columns(2)
        .show(ui, |ui| {
            ui.label("ghost ‖ζ1‖/κ1");
            ui.label(RichText::new(format!("{r1:.3}")).color(ratio_colour(r1)));
            ui.end_row();
            ui.label("ghost ‖ζ2‖/κ2");
            ui.label(RichText::new(format!("{r2:.3}")).color(ratio_colour(r2)));
            ui.end_row();
            ui.label("ghost violations");
            violations_label(ui, &g.metrics.whole);
            ui.end_row();
        });
}
