//! The lesson panel: a picker of the built-in lessons (or a lesson file), previous / next,
//! "reset lesson", the lesson's text, its training (Train) and its check's live feedback. A
//! lesson loads its preset into the app ([`App::open_lesson`]); its check is evaluated after
//! every frame's steps.

use super::App;
use super::state::lesson::{LessonJob, LessonState};
use super::training::{Runner, TrainingJob};
use crate::lesson::learning::{self, LqrNow, Trained};
use crate::lesson::{self, Learned, Lesson, Panel, StartPolicy};
use crate::scenario::{LIVE_TUNABLES, ScenarioError};
use egui::{Color32, RichText};

impl App {
    /// Load `lesson` (built-in number `number`, if one): its preset scenario, controller,
    /// ghost and speed in a new run at t = 0, paused, with its panels open.
    pub fn open_lesson(
        &mut self,
        lesson: Lesson,
        number: Option<usize>,
    ) -> Result<(), ScenarioError> {
        let scenario = lesson.scenario()?;
        let p = &lesson.preset;
        let lqr = match p.policy {
            Some(StartPolicy::Lqr) => Some(learning::lqr_now(
                &learning::tuned_base(&lesson)?,
                &scenario,
            )?),
            None => None,
        };
        let mut run = super::RunState::new(scenario, p.controller);
        run.set_ghost(p.ghost);
        run.set_speed(p.speed);
        run.set_max_speed(false);
        if let Some(l) = &lqr {
            let s = run.scenario().clone();
            run.replace_controller(learning::controller(&s, &l.policy(&s)));
        }
        self.replace_run(run);
        self.view.open_panels = Some(p.panels.clone());
        self.view.notice = Some(match number {
            Some(n) => format!("lesson {n}: {}", lesson.title),
            None => format!("lesson: {}", lesson.title),
        });
        self.view.lesson = LessonState {
            current: Some((lesson, number)),
            fired: None,
            generation: self.run.generation(),
            trained: None,
            job: None,
            lqr: None,
            #[cfg(not(target_arch = "wasm32"))]
            file: std::mem::take(&mut self.view.lesson.file),
        };
        Ok(())
    }

    /// Open built-in lesson `n` (1-based); a refusal goes to the notice.
    pub fn open_builtin_lesson(&mut self, n: usize) {
        let result = lesson::builtin(n).and_then(|l| self.open_lesson(l, Some(n)));
        if let Err(e) = result {
            self.view.notice = Some(format!("lesson not opened: {e}"));
        }
    }

    /// Start the lesson's `[preset.train]` (as `safe-lirl train`) beside the frame
    /// ([`Runner::PLATFORM`]); when it ends, [`App::pump_lesson_training`] restarts at t = 0 with
    /// the trained policy as the main run's controller (and the one trained without the prior
    /// as the ghost's, with `ghost_without_prior`).
    pub fn train_lesson(&mut self) -> Result<(), ScenarioError> {
        self.train_lesson_in(Runner::PLATFORM)
    }

    /// [`App::train_lesson`] where `runner` says (the tests step the browser's way natively).
    pub fn train_lesson_in(&mut self, runner: Runner) -> Result<(), ScenarioError> {
        let Some((l, _)) = &self.view.lesson.current else {
            return Err(ScenarioError("no lesson is open".into()));
        };
        let Some(t) = l.preset.train.clone() else {
            return Err(ScenarioError(format!(
                "lesson `{}` trains nothing (no [preset.train])",
                l.title
            )));
        };
        if self.view.lesson.job.is_some() {
            return Err(ScenarioError("the lesson's training already runs".into()));
        }
        let scenario = self.run.scenario().clone();
        let job = TrainingJob::start(&scenario, t.controller, t.iterations, runner)
            .map_err(ScenarioError)?;
        self.view.lesson.job = Some(LessonJob {
            job,
            scenario,
            with_prior: None,
            runner,
        });
        self.view.notice = Some(format!(
            "training {} ({} iterations per task)…",
            t.controller.name(),
            t.iterations
        ));
        Ok(())
    }

    /// The part of the lesson's training done, 0 to 1 (None when none runs).
    pub fn lesson_training_progress(&self) -> Option<f64> {
        let j = self.view.lesson.job.as_ref()?;
        let twice = self
            .view
            .lesson
            .current
            .as_ref()
            .and_then(|(l, _)| l.preset.train.as_ref())
            .is_some_and(|t| t.ghost_without_prior);
        Some(match (twice, j.with_prior.is_some()) {
            (false, _) => j.job.fraction,
            (true, false) => 0.5 * j.job.fraction,
            (true, true) => 0.5 + 0.5 * j.job.fraction,
        })
    }

    /// The frame's share of the lesson's training ([`App::ui`] calls it): when the training
    /// with the prior ends and the lesson asks for one without, that one starts; when the last
    /// ends, its policies run from t = 0.
    pub fn pump_lesson_training(&mut self, ctx: &egui::Context) {
        let Some(j) = &mut self.view.lesson.job else {
            return;
        };
        ctx.request_repaint();
        let Some(outcome) = j.job.pump().outcome else {
            return;
        };
        let result = match outcome {
            Ok(r) => r,
            Err(e) => {
                self.view.lesson.job = None;
                self.view.notice = Some(format!("not trained: {e}"));
                return;
            }
        };
        let Some((l, _)) = self.view.lesson.current.clone() else {
            self.view.lesson.job = None;
            return;
        };
        let twice = l
            .preset
            .train
            .as_ref()
            .is_some_and(|t| t.ghost_without_prior);
        if twice && j.with_prior.is_none() {
            let s0 = learning::without_prior(&j.scenario);
            match TrainingJob::start(&s0, j.job.kind, j.job.iterations, j.runner) {
                Ok(next) => {
                    j.job = next;
                    j.with_prior = Some(result);
                }
                Err(e) => {
                    self.view.lesson.job = None;
                    self.view.notice = Some(format!("not trained: {e}"));
                }
            }
            return;
        }
        let Some(j) = self.view.lesson.job.take() else {
            return;
        };
        let (with, without) = match j.with_prior {
            Some(w) => (w, Some(result)),
            None => (result, None),
        };
        if let Err(e) = learning::trained(&l, &j.scenario, &with, without.as_ref())
            .and_then(|t| self.run_trained(t))
        {
            self.view.notice = Some(format!("not trained: {e}"));
        }
    }

    /// Restart at t = 0 with the lesson's trained policies (main run, and the ghost's when
    /// trained without the prior).
    fn run_trained(&mut self, trained: Trained) -> Result<(), ScenarioError> {
        self.run.reset()?;
        let s = self.run.scenario().clone();
        self.run
            .replace_controller(learning::controller(&s, &trained.policy));
        if let Some(p) = &trained.policy_without_prior {
            self.run
                .replace_ghost_controller(learning::controller(&s, p));
        }
        self.view.notice = Some(format!(
            "trained {} ({} iterations): the trained policy runs from t = 0 (a reset returns to the untrained law)",
            trained.kind.name(),
            trained.iterations
        ));
        self.view.lesson.trained = Some((trained, self.run.generation()));
        Ok(())
    }

    /// The discounted step-1 LQR at the live γ1 against the tuned law (the lesson's, else the
    /// run's scenario's nominal law), recomputed when a live value changed or the run restarted.
    pub fn lqr_now(&mut self) -> Result<&LqrNow, ScenarioError> {
        let live = self.run.live();
        let key: Vec<f64> = LIVE_TUNABLES
            .iter()
            .filter_map(|t| live.live_value(t.key))
            .chain([live.seed as f64, self.run.generation() as f64])
            .collect();
        let state = &mut self.view.lesson;
        if state.lqr.as_ref().is_none_or(|(k, _)| *k != key) {
            let base = match &state.current {
                Some((l, _)) => learning::tuned_base(l)?,
                None => self.run.scenario().clone(),
            };
            state.lqr = Some((key, learning::lqr_now(&base, live)?));
        }
        state
            .lqr
            .as_ref()
            .map(|(_, l)| l)
            .ok_or_else(|| ScenarioError("the LQR was not computed".into()))
    }

    /// Restart at t = 0 with `irl-pi` running the LQR at the live γ1 as the main run.
    pub fn run_lqr(&mut self) -> Result<(), ScenarioError> {
        let lqr = self.lqr_now()?.clone();
        self.run
            .set_controller(crate::scenario::ControllerKind::IrlPi)?;
        self.run.reset()?;
        let s = self.run.scenario().clone();
        self.run
            .replace_controller(learning::controller(&s, &lqr.policy(&s)));
        self.view.notice = Some(format!(
            "irl-pi runs the LQR at γ1 = {:.3} from t = 0 (a reset returns to policy 0)",
            lqr.gamma
        ));
        Ok(())
    }

    /// Evaluate the lesson's check against the runs (after the frame's steps): it fires once
    /// per run; a restart clears it.
    pub fn update_lesson(&mut self) {
        let generation = self.run.generation();
        let state = &mut self.view.lesson;
        if state.generation != generation {
            state.generation = generation;
            state.fired = None;
        }
        if state.fired.is_some() {
            return;
        }
        let Some((l, _)) = &state.current else {
            return;
        };
        let check = l.check.clone();
        let trained = state
            .trained
            .as_ref()
            .filter(|(_, g)| *g == generation)
            .map(|(t, _)| t.clone());
        let learned = Learned {
            trained: trained.as_ref(),
            lqr: None,
        };
        let Some(mut fired) = check.evaluate(self.run.sim(), self.run.ghost(), learned) else {
            return;
        };
        // The LQR at the live γ1 only for a message that shows it, when it fires.
        if lesson::check::shows_lqr(check.message()) {
            let lqr = self.lqr_now().ok().cloned();
            let learned = Learned {
                trained: trained.as_ref(),
                lqr: lqr.as_ref(),
            };
            if let Some(f) = check.evaluate(self.run.sim(), self.run.ghost(), learned) {
                fired = f;
            }
        }
        self.view.lesson.fired = Some(fired);
    }
}

/// Which panel a window section is, for a lesson's `panels`.
pub fn forced_open(app: &App, panel: Panel) -> Option<bool> {
    app.view.open_panels.as_ref().map(|ps| ps.contains(&panel))
}

/// The lesson panel.
pub fn panel(app: &mut App, ui: &mut egui::Ui) {
    let count = lesson::BUILTINS.len();
    let number = app.view.lesson.current.as_ref().and_then(|(_, n)| *n);
    let mut pick = number;
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("Lesson")
            .selected_text(match &app.view.lesson.current {
                Some((l, Some(n))) => format!("{n}. {}", l.title),
                Some((l, None)) => l.title.clone(),
                None => "choose a lesson".into(),
            })
            .show_ui(ui, |ui| {
                for (i, l) in lesson::builtins().iter().enumerate() {
                    ui.selectable_value(&mut pick, Some(i + 1), format!("{}. {}", i + 1, l.title))
                        .on_hover_text(&l.summary);
                }
            });
    });
    ui.horizontal(|ui| {
        let n = number.unwrap_or(0);
        if ui
            .add_enabled(n > 1, egui::Button::new("< Previous"))
            .clicked()
        {
            pick = Some(n - 1);
        }
        if ui
            .add_enabled(n < count, egui::Button::new("Next >"))
            .clicked()
        {
            pick = Some(n + 1);
        }
        if ui
            .add_enabled(
                app.view.lesson.current.is_some(),
                egui::Button::new("Reset lesson"),
            )
            .on_hover_text("Back to the lesson's preset at t = 0")
            .clicked()
            && let Some((l, n)) = app.view.lesson.current.clone()
            && let Err(e) = app.open_lesson(l, n)
        {
            app.view.notice = Some(format!("lesson not reset: {e}"));
        }
    });
    if pick != number
        && let Some(n) = pick
    {
        app.open_builtin_lesson(n);
    }
    #[cfg(not(target_arch = "wasm32"))]
    ui.horizontal(|ui| {
        let l = ui.label("file");
        ui.text_edit_singleline(&mut app.view.lesson.file)
            .labelled_by(l.id)
            .on_hover_text("A lesson TOML file (the format of assets/lessons/*.toml)");
        if ui.button("Open lesson").clicked() {
            let path = app.view.lesson.file.clone();
            let result = Lesson::from_file(std::path::Path::new(&path))
                .and_then(|l| app.open_lesson(l, None));
            if let Err(e) = result {
                app.view.notice = Some(format!("lesson not opened: {e}"));
            }
        }
    });
    let Some((l, _)) = &app.view.lesson.current else {
        ui.label(
            RichText::new(format!(
                "{} short lessons, from the tube and the barrier to a robot arm.",
                crate::lesson::BUILTINS.len()
            ))
            .small(),
        );
        return;
    };
    ui.label(RichText::new(&l.title).strong().size(15.0));
    ui.label(RichText::new("Do").underline());
    ui.label(&l.todo);
    ui.label(RichText::new("Watch").underline());
    ui.label(&l.watch);
    if let Some(t) = &l.preset.train {
        let (kind, iterations, twice) = (t.controller.name(), t.iterations, t.ghost_without_prior);
        if let Some(f) = app.lesson_training_progress() {
            ui.horizontal(|ui| {
                ui.add(
                    egui::ProgressBar::new(f as f32)
                        .show_percentage()
                        .desired_width(160.0),
                );
                if ui.button("Cancel training").clicked()
                    && let Some(j) = app.view.lesson.job.take()
                {
                    j.job.cancel();
                    app.view.notice = Some("lesson training cancelled".into());
                }
            });
        } else {
            let done = app
                .view
                .lesson
                .trained
                .as_ref()
                .is_some_and(|(_, g)| *g == app.run.generation());
            let label = if done { "Train again" } else { "Train" };
            if ui
                .button(label)
                .on_hover_text(format!(
                    "safe-lirl train --controller {kind} --iterations {iterations} on this scenario and seed{}, beside the frame; then its policy runs from t = 0",
                    if twice {
                        ", and again without the prior (training.ewc_lambda = 0) for the ghost"
                    } else {
                        ""
                    }
                ))
                .clicked()
                && let Err(e) = app.train_lesson()
            {
                app.view.notice = Some(format!("not trained: {e}"));
            }
        }
    }
    let Some((l, _)) = &app.view.lesson.current else {
        return;
    };
    match &app.view.lesson.fired {
        Some(f) => {
            ui.label(
                RichText::new(&f.text)
                    .strong()
                    .color(Color32::from_rgb(20, 140, 60)),
            );
        }
        None => {
            ui.label(RichText::new(format!("… {}", l.check.describe())).italics());
        }
    }
}
