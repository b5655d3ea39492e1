//! The Learning panel's figures of the last training run: the learning curve with the costs of
//! the start law, the tuned nominal, the LQR and the grid optimum as lines, and, on
//! "Landscape", the evaluation-cost landscape over k2 × k3 with the run's laws on it (in a
//! window of its own: the panel column is narrow): the figures `safe-lirl train` writes
//! ([`crate::figures::training`]), drawn by the same code.

use crate::figures::training::{TrainingFigures, show_landscape, show_learning_curve};
use crate::scenario::Scenario;
use crate::sim::training::TrainingResult;
use crate::sim::training::landscape::{Landscape, LandscapeGrid};

/// What the figures keep between frames (egui's memory, under the panel's id): the data of the
/// run they were made for, and its landscape once asked for.
#[derive(Clone, Default)]
struct Figures {
    /// The run: its controller, iterations and final cost's bits.
    run: Option<(String, usize, u64)>,
    data: Option<TrainingFigures>,
    /// The landscape and the seconds it took, or why there is none.
    landscape: Option<Result<(Landscape, f64), String>>,
    /// Natively, the landscape being computed on a thread of its own (the frame goes on);
    /// its slot is filled when it is done.
    #[cfg(not(target_arch = "wasm32"))]
    pending: Option<Pending>,
    /// Its window is open.
    open: bool,
}

/// Where a landscape computed on a thread arrives.
#[cfg(not(target_arch = "wasm32"))]
type Pending = std::sync::Arc<std::sync::Mutex<Option<Result<(Landscape, f64), String>>>>;

/// The default landscape of `scenario` and the seconds it took, or why there is none.
fn compute(scenario: &Scenario) -> Result<(Landscape, f64), String> {
    let started = crate::clock::Instant::now();
    crate::train::compute_landscape(scenario, &LandscapeGrid::default())
        .map(|l| (l, started.elapsed().as_secs_f64()))
        .map_err(|e| e.to_string())
}

fn run_key(r: &TrainingResult) -> (String, usize, u64) {
    (
        r.kind.name().to_string(),
        r.records.len(),
        r.records
            .last()
            .map_or(0, |x| x.eval.cost_feedback.to_bits()),
    )
}

/// The learning curve of `result` (trained on `scenario`) and, on "Landscape", its landscape
/// (the default grid, 270 cells: seconds, so only when asked).
pub fn show_learning_figures(ui: &mut egui::Ui, scenario: &Scenario, result: &TrainingResult) {
    let id = egui::Id::unique("learning-figures");
    let mut st: Figures = ui.data(|d| d.get_temp(id)).unwrap_or_default();
    let key = run_key(result);
    if st.run.as_ref() != Some(&key) {
        // A new run: its tuned-law evaluation (one evaluation), no landscape yet.
        st = Figures {
            run: Some(key),
            data: crate::train::training_figures(result, scenario, None),
            ..Figures::default()
        };
    }
    // Taken out while the frame draws it (put back below), so that `st` can change beside it.
    let Some(data) = st.data.take() else {
        ui.label("no learning curve: the run has no reference of its first task");
        ui.data_mut(|d| d.insert_temp(id, st));
        return;
    };
    let landscape = st.landscape.as_ref().and_then(|l| l.as_ref().ok());
    ui.allocate_ui(egui::vec2(ui.available_width(), 280.0), |ui| {
        show_learning_curve(ui, &data, landscape.map(|l| &l.0));
    });
    ui.horizontal(|ui| {
        if ui
            .button("Landscape")
            .on_hover_text(
                "Evaluate the nominal law over a k2 × k3 grid at the best k1 of a coarse scan \
                 (270 cells, as `safe-lirl train --landscape`): a few seconds",
            )
            .clicked()
        {
            start(&mut st, scenario);
            st.open = true;
        }
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(pending) = &st.pending {
            let done = pending.lock().ok().and_then(|mut slot| slot.take());
            match done {
                Some(l) => {
                    st.landscape = Some(l);
                    st.pending = None;
                }
                None => {
                    ui.spinner();
                    ui.label("computing the landscape…");
                    ui.ctx()
                        .request_repaint_after(std::time::Duration::from_millis(100));
                }
            }
        }
        match &st.landscape {
            Some(Ok((l, secs))) => {
                ui.label(
                    egui::RichText::new(crate::train::landscape_line(l, *secs).trim_end()).small(),
                );
            }
            Some(Err(e)) => {
                ui.label(format!("no landscape: {e}"));
            }
            None => {}
        }
    });
    // The landscape needs more room than the panel column: a window of its own.
    if let Some(Ok((l, _))) = &st.landscape {
        egui::Window::new("Landscape")
            .open(&mut st.open)
            .default_size([900.0, 620.0])
            .resizable(true)
            .show(ui.ctx(), |ui| {
                let size = egui::vec2(ui.available_width(), ui.available_height().max(400.0));
                ui.allocate_ui(size, |ui| show_landscape(ui, &data, l));
            });
    }
    st.data = Some(data);
    ui.data_mut(|d| d.insert_temp(id, st));
}

/// Start computing the landscape unless it is there or on its way: natively on a thread of its
/// own (the window keeps drawing), in the browser at once (no threads there).
fn start(st: &mut Figures, scenario: &Scenario) {
    if st.landscape.is_some() {
        return;
    }
    #[cfg(not(target_arch = "wasm32"))]
    if st.pending.is_none() {
        let slot = Pending::default();
        let (out, scenario) = (slot.clone(), scenario.clone());
        std::thread::spawn(move || {
            let l = compute(&scenario);
            if let Ok(mut o) = out.lock() {
                *o = Some(l);
            }
        });
        st.pending = Some(slot);
    }
    #[cfg(target_arch = "wasm32")]
    {
        st.landscape = Some(compute(scenario));
    }
}
