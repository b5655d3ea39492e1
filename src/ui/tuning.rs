//! The Tuning panel: every live tunable as a slider (applied at the next step, recorded as a
//! live edit), in groups; the network sizes (applied at reset).

use super::App;
use crate::scenario::{LIVE_TUNABLES, LiveEdit, Tunable};
use egui::RichText;

/// One tunable's slider; a change is a live edit at the current step.
pub(super) fn tunable_slider(app: &mut App, ui: &mut egui::Ui, t: &Tunable) {
    let Some(mut v) = app.run.live().live_value(t.key) else {
        return;
    };
    let before = v;
    let pinned = app.run.kind().ablated_keys().contains(&t.key);
    let label = if pinned {
        format!("{} (ablated)", t.label)
    } else {
        t.label.to_string()
    };
    let r = ui
        .add(
            egui::Slider::new(&mut v, t.range.0..=t.range.1)
                .logarithmic(t.logarithmic)
                .clamping(egui::SliderClamping::Never)
                .text(label),
        )
        .on_hover_text(format!("{}\nkey: {}", t.paper, t.key));
    if r.changed() && v != before {
        let step = app.run.sim().step_index;
        let _ = app.edit(&LiveEdit::set(step, t.key, v));
    }
}

/// The Tuning panel.
pub fn panel(app: &mut App, ui: &mut egui::Ui) {
    ui.label(RichText::new("Takes effect at the next step; learned weights are kept.").small());
    let groups: [(&str, &[&str]); 6] = [
        ("Barrier and cost", &["step1.", "step2."]),
        ("Critic (Lemma 1)", &["critic."]),
        ("Actor (Lemma 1)", &["actor."]),
        ("Lifelong (eq. 30-31)", &["lifelong."]),
        ("SVD and IRL window", &["svd.", "method."]),
        ("Tubes κ(t) (eq. 3)", &["constraints."]),
    ];
    for (title, prefixes) in groups {
        egui::CollapsingHeader::new(title)
            .default_open(title == "Barrier and cost")
            .show(ui, |ui| {
                for t in LIVE_TUNABLES
                    .iter()
                    .filter(|t| prefixes.iter().any(|p| t.key.starts_with(p)))
                {
                    tunable_slider(app, ui, t);
                }
            });
    }
    egui::CollapsingHeader::new("Network sizes (reset)").show(ui, |ui| {
        ui.label(RichText::new("Structural: applies at reset, which restarts the run.").small());
        let d = app.run.draft_mut();
        ui.add(egui::Slider::new(&mut d.critic.neurons, 1..=64).text("critic neurons"))
            .on_hover_text("Hidden neurons of the critics V̂ = Ŵcᵀσ(V̂cᵀφ) (eq. 12, 23)");
        ui.add(egui::Slider::new(&mut d.actor.neurons, 1..=64).text("actor neurons"))
            .on_hover_text("Hidden neurons of the actors (eq. 13, 24)");
        ui.add(egui::Slider::new(&mut d.identifier.neurons, 1..=64).text("identifier neurons"))
            .on_hover_text("Neurons of the single-layer identifier (eq. 26-28)");
        let (d, s) = (app.run.draft(), app.run.scenario());
        let pending = d.critic.neurons != s.critic.neurons
            || d.actor.neurons != s.actor.neurons
            || d.identifier.neurons != s.identifier.neurons;
        if pending
            && ui
                .button("Apply sizes and reset")
                .on_hover_text("New networks need a new run: restarts at t = 0")
                .clicked()
        {
            app.reset();
        }
    });
}
