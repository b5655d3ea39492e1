//! The Learning panel: what optimal means (the discounted step-1 LQR at the live γ1 against the
//! tuned law), train `irl-pi` or `gain-search` beside the frame ([`super::training`]), replay
//! its episodes, its learning curve and landscape ([`super::learning_figures`]), P1 against the
//! LQR's, run the policy beside a ghost of the start law, loading and saving a policy, and
//! `irl-pi`'s lifelong anchors.

use super::App;
use crate::scenario::ControllerKind;
use crate::sim::controller::irl_pi::IrlPi;
use crate::sim::controller::irl_pi::quadratic::p_to_weights;
use egui::RichText;

/// The anchors `irl-pi` stores per finished task: the normal matrix N_A (its Fisher
/// information) and weights w_A, with ‖w − w_A‖ of the policy now.
pub fn irl_pi_anchors(ui: &mut egui::Ui, c: &IrlPi) {
    let anchors = &c.policy.anchors;
    if anchors.is_empty() {
        ui.label("none (irl-pi stores N and w of a task when `train` moves to the next one)");
        return;
    }
    let now = c
        .policy
        .p1_matrix()
        .map(|p| p_to_weights(&nalgebra::DMatrix::from_column_slice(3, 3, p.as_slice())));
    egui::Grid::new("irl-pi-anchors")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            ui.label(RichText::new("task").small());
            ui.label(RichText::new("trace N_A").small());
            ui.label(RichText::new("|w−w_A| now").small());
            ui.end_row();
            for a in anchors {
                let trace: f64 = (0..a.weights.len()).map(|i| a.normal[i][i]).sum();
                ui.label(format!("{}", a.task + 1));
                ui.label(format!("{trace:.3e}"));
                let d = now.as_ref().map(|w| {
                    w.iter()
                        .zip(&a.weights)
                        .map(|(x, y)| (x - y) * (x - y))
                        .sum::<f64>()
                        .sqrt()
                });
                ui.label(d.map_or("—".into(), |d| format!("{d:.3}")));
                ui.end_row();
            }
        });
}

fn matrix_grid(ui: &mut egui::Ui, id: &str, p: &[[f64; 3]]) {
    egui::Grid::new(id).num_columns(3).show(ui, |ui| {
        for row in p {
            for x in row {
                ui.monospace(format!("{x:8.3}"));
            }
            ui.end_row();
        }
    });
}

/// Run `policy` as the main controller (`irl-pi`), restarting at t = 0.
#[cfg(not(target_arch = "wasm32"))]
fn run_policy(app: &mut App, policy: crate::sim::controller::irl_pi::Policy) {
    app.set_controller(ControllerKind::IrlPi);
    let mut c = IrlPi::new(&app.run.sim().scenario);
    c.set_policy(policy);
    app.run
        .replace_controller(crate::sim::controller::Controller::IrlPi(Box::new(c)));
    app.view.notice =
        Some("irl-pi runs the trained policy from t = 0 (a reset returns to policy 0)".into());
}

fn gain_rows(ui: &mut egui::Ui, name: &str, k: &[[f64; 3]; 2], cost: f64) {
    ui.label(name);
    for (i, row) in k.iter().enumerate() {
        ui.monospace(format!(
            "{}[{:5.2} {:5.2} {:5.2}]",
            if i == 0 { "" } else { " " },
            row[0],
            row[1],
            row[2]
        ));
    }
    ui.monospace(format!("{cost:.4}"));
    ui.end_row();
}

/// What optimal means: γ1 live, the discounted step-1 LQR's gain at it (eq. 5 without λ·ḃ,
/// what `irl-pi` converges to) and its evaluation cost against the tuned law's, and a button
/// that runs it.
fn optimal_section(app: &mut App, ui: &mut egui::Ui) {
    ui.label(
        RichText::new(
            "The LQR minimises ∫e^(−γ1 t)h1 dt on step 1 (ideal inner loop); the cost below is the \
             undiscounted feedback cost of both steps from the evaluation starts.",
        )
        .small(),
    );
    if let Some(t) = crate::scenario::LIVE_TUNABLES
        .iter()
        .find(|t| t.key == "step1.gamma")
    {
        super::tuning::tunable_slider(app, ui, t);
    }
    match app.lqr_now().cloned() {
        Ok(l) => {
            egui::Grid::new("lqr-now")
                .num_columns(4)
                .striped(true)
                .show(ui, |ui| {
                    for h in ["law", "K (speed)", "K (turn rate)", "cost"] {
                        ui.label(RichText::new(h).small());
                    }
                    ui.end_row();
                    gain_rows(ui, &format!("LQR γ1={:.3}", l.gamma), &l.k, l.cost);
                    gain_rows(ui, "tuned law", &l.tuned_k, l.tuned_cost);
                });
            ui.label(format!(
                "LQR {:+.1} % against the tuned law",
                100.0 * l.relative()
            ));
            if ui
                .button("Run the LQR at this γ1")
                .on_hover_text("irl-pi runs this LQR's P1 from t = 0")
                .clicked()
                && let Err(e) = app.run_lqr()
            {
                app.view.notice = Some(format!("LQR not run: {e}"));
            }
        }
        Err(e) => {
            ui.label(format!("no LQR: {e}"));
        }
    }
}

/// "Train" for `irl-pi` or `gain-search` with its iterations (generations), the progress bar
/// and Cancel while it runs, the replay, and "Run policy" beside a ghost of the start law.
fn train_controls(app: &mut App, ui: &mut egui::Ui) {
    let st = &mut app.view.learning;
    ui.horizontal(|ui| {
        ui.label("learner");
        for kind in [ControllerKind::IrlPi, ControllerKind::GainSearch] {
            ui.selectable_value(&mut st.learner, kind, kind.name());
        }
    });
    let gain_search = st.learner == ControllerKind::GainSearch;
    ui.label(
        RichText::new(if gain_search {
            "Gain search: each generation is one Nelder–Mead step over the nominal law's \
             gains K and k_velocity, every candidate scored on `training.search_starts` \
             training starts and rejected if it leaves a tube."
        } else {
            "IRL policy iteration: each iteration plays `training.episodes` short episodes from \
             small random starts, fits the quadratic critic V1(ζ1) by least squares and \
             evaluates the new policy frozen from the evaluation starts."
        })
        .small(),
    );
    ui.horizontal(|ui| {
        if gain_search {
            ui.add(egui::DragValue::new(&mut st.generations).range(1..=1000))
                .on_hover_text("Nelder–Mead generations per trained task");
            ui.label("generations");
        } else {
            ui.add(egui::DragValue::new(&mut st.iterations).range(1..=50))
                .on_hover_text("Policy-iteration steps per trained task");
            ui.label("iterations");
        }
    });
    ui.checkbox(
        &mut st.replay_while_training,
        "replay episodes while training",
    )
    .on_hover_text(
        "The scene plays the training episodes again as they come: the robot restarts from \
             each training start with the policy of its iteration",
    );
    let (kind, n) = if gain_search {
        (ControllerKind::GainSearch, st.generations)
    } else {
        (ControllerKind::IrlPi, st.iterations)
    };
    if let Some(job) = &st.job {
        let (k, of) = job.iteration;
        let unit = if job.kind == ControllerKind::GainSearch {
            "generation"
        } else {
            "iteration"
        };
        ui.add(egui::ProgressBar::new(job.fraction as f32).show_percentage());
        ui.label(format!(
            "training: {unit} {k} of {of}, {} episodes played",
            job.episodes_played
        ));
        if ui.button("Cancel").clicked() {
            app.cancel_training();
        }
    } else if ui
        .button("Train")
        .on_hover_text("Train on this scenario and seed (as `safe-lirl train`), beside the frame")
        .clicked()
    {
        let _ = app.start_training(kind, n);
    }
    ui.horizontal(|ui| {
        let st = &app.view.learning;
        let (replaying, can_replay) = (
            st.replay.is_some(),
            !st.episodes.is_empty() && st.job.is_none(),
        );
        let trained = st.result.is_some();
        if replaying {
            if ui.button("Stop replay").clicked() {
                app.stop_replay();
            }
        } else if can_replay
            && ui
                .button("Replay")
                .on_hover_text("Play the training episodes again in the scene")
                .clicked()
        {
            let _ = app.start_replay();
        }
        if trained
            && ui
                .button("Run policy")
                .on_hover_text(
                    "Run the trained policy as the main controller from t = 0, a ghost beside it \
                     running the law training started from",
                )
                .clicked()
        {
            let _ = app.run_trained_policy_with_ghost();
        }
    });
    if let Some(label) = app.replaying() {
        ui.label(RichText::new(label.text()).small());
    }
}

/// The Learning panel: what optimal means (the LQR at γ1), train `irl-pi` or `gain-search` in
/// episodes (beside the frame, the episodes replayed in the scene), see the learning curve with
/// the LQR limit, P1 against the LQR's, and load, save or run the policy.
pub fn panel(app: &mut App, ui: &mut egui::Ui) {
    egui::CollapsingHeader::new("What optimal means: the LQR at γ1")
        .default_open(true)
        .show(ui, |ui| optimal_section(app, ui));
    train_controls(app, ui);
    #[cfg(not(target_arch = "wasm32"))]
    policy_file(app, ui);
    let Some(r) = &app.view.learning.result else {
        return;
    };
    if let Some(reference) = r.references.first() {
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| match (r.policy().and_then(|p| p.p1), r.gains()) {
                (Some(p), _) => {
                    ui.label(RichText::new("P1 (trained)").small());
                    matrix_grid(ui, "p1-trained", &p);
                }
                (None, Some(g)) => {
                    ui.label(RichText::new("K (found)").small());
                    matrix_grid(ui, "k-found", &g.k);
                }
                (None, None) => {
                    ui.label(RichText::new("P1 (trained)").small());
                    ui.label("— (nominal)");
                }
            });
            ui.vertical(|ui| {
                ui.label(RichText::new("P_LQR").small());
                matrix_grid(ui, "p1-lqr", &reference.lqr_p);
            });
        });
        ui.label(format!(
            "LQR {:+.1} % vs nominal at v_r = {:.2}, ω_r = {:.2}",
            100.0 * reference.lqr_relative(),
            reference.v_r,
            reference.omega_r
        ));
    }
    super::learning_figures::show_learning_figures(ui, app.run.scenario(), r);
}

/// Load a policy file and run it, or save the trained policy (native).
#[cfg(not(target_arch = "wasm32"))]
fn policy_file(app: &mut App, ui: &mut egui::Ui) {
    let mut run: Option<crate::sim::controller::irl_pi::Policy> = None;
    let st = &mut app.view.learning;
    ui.horizontal(|ui| {
        let l = ui.label("policy file");
        ui.text_edit_singleline(&mut st.policy_path)
            .labelled_by(l.id)
            .on_hover_text("A policy.json written by `safe-lirl train`");
        if ui.button("Load").clicked() {
            let scenario = app.run.scenario().clone();
            let loaded = crate::scenario::read_bounded(
                std::path::Path::new(&st.policy_path),
                "a policy file",
            )
            .and_then(|t| crate::train::parse_policy(&t, &scenario));
            match loaded {
                Ok(p) => run = Some(p),
                Err(e) => app.view.notice = Some(format!("policy {}: {e}", st.policy_path)),
            }
        }
        if let Some(p) = st.result.as_ref().and_then(|r| r.policy())
            && ui.button("Save").clicked()
        {
            let text = serde_json::to_string_pretty(p).unwrap_or_default();
            app.view.notice = Some(match std::fs::write(&st.policy_path, text + "\n") {
                Ok(()) => format!("wrote {}", st.policy_path),
                Err(e) => format!("policy {}: {e}", st.policy_path),
            });
        }
    });
    if let Some(p) = run {
        run_policy(app, p);
    }
}
