//! The Readouts panel: the margins, violations, IAE and cost, the ghost's, and the control
//! parts (nominal, learned, safety) of α̂ and τ with the Bellman errors.

use super::App;
use super::ghost::{ratio_colour, violations_label};
use egui::RichText;

/// The Readouts panel.
pub fn panel(app: &mut App, ui: &mut egui::Ui) {
    let sim = app.run.shown();
    let last = &sim.last;
    let c = &last.command;
    // The arm's errors are joint angles (rad) and its inputs the joints' rates and torques.
    let arm = app.run.scenario().plant.kind == crate::scenario::PlantKind::Arm;
    let length = if arm { "rad" } else { "m" };
    let z1: f64 = c.step1.z().iter().map(|x| x * x).sum::<f64>().sqrt();
    let (r1, r2) = if last.kappa1 > 0.0 {
        (z1 / last.kappa1, c.z2.norm() / last.kappa2)
    } else {
        (0.0, 0.0)
    };
    egui::Grid::new("margins").num_columns(2).show(ui, |ui| {
        ui.label("‖ζ1‖/κ1")
            .on_hover_text("Position-error margin: 1 is the tube wall (eq. 3)");
        ui.label(
            RichText::new(format!("{r1:.3}  (κ1 = {:.3} {length})", last.kappa1))
                .color(ratio_colour(r1)),
        );
        ui.end_row();
        ui.label("‖ζ2‖/κ2")
            .on_hover_text("Velocity-error margin: 1 is the tube wall (eq. 3)");
        ui.label(
            RichText::new(format!("{r2:.3}  (κ2 = {:.3})", last.kappa2)).color(ratio_colour(r2)),
        );
        ui.end_row();
        // What has accumulated: the run's own (zero before the first step), not the preview's.
        let m = &app.run.sim().metrics.whole;
        ui.label("violations");
        violations_label(ui, m);
        ui.end_row();
        ui.label("IAE, cost");
        ui.label(format!(
            "{:.3} {length}·s, {:.2} (feedback {:.2})",
            m.totals.iae, m.totals.cumulative_cost, m.totals.cumulative_cost_feedback
        ));
        ui.end_row();
    });
    super::ghost::readouts(app, ui);
    ui.label(RichText::new("Control parts: nominal + learned + safety").strong())
        .on_hover_text(
            "α̂ = α_nominal + actor (eq. 13) − (λ1/2)R1⁻¹g1ᵀ∇b1 (eq. 7); τ likewise (eq. 24, 18)",
        );
    ui.checkbox(&mut app.view.control_arrows, "arrows in the scene")
        .on_hover_text("The three parts of α̂ at the robot and of τ in an inset, each scaled to be visible (the legend gives the factors)");
    egui::Grid::new("parts")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.label("nominal");
            ui.label("learned");
            ui.label("safety");
            ui.end_row();
            let row = |ui: &mut egui::Ui, name: &str, i: usize| {
                ui.label(name);
                ui.label(format!("{:+.3}", c.alpha_nominal[i]));
                ui.label(format!("{:+.3}", c.alpha_learned[i]));
                ui.label(format!("{:+.3}", c.alpha_safety[i]));
                ui.end_row();
            };
            let (inputs, torques) = if arm {
                (["q1' (rad/s)", "q2' (rad/s)"], ["τ1 (N·m)", "τ2 (N·m)"])
            } else {
                (["v (m/s)", "ω (rad/s)"], ["τr (N·m)", "τl (N·m)"])
            };
            row(ui, inputs[0], 0);
            row(ui, inputs[1], 1);
            for (i, name) in torques.into_iter().enumerate() {
                ui.label(name);
                ui.label(format!("{:+.3}", c.tau_nominal[i]));
                ui.label(format!("{:+.3}", c.tau_learned[i]));
                ui.label(format!("{:+.3}", c.tau_safety[i]));
                ui.end_row();
            }
        });
    ui.label(format!(
        "Bellman errors ε̂_B: {:+.3e}, {:+.3e}",
        c.bellman[0], c.bellman[1]
    ))
    .on_hover_text("Integral Bellman errors of steps 1 and 2 (eq. 14, 25)");
}
