//! The window's layout: the status bar, the panel column (Lesson, Run, Readouts, Safe under
//! learning, Value, Anchors, Tuning, Tasks, Learning, Export), the plot panel and the scene in
//! the middle; and the keyboard shortcuts. Each panel is drawn by its own file.

use super::App;
use crate::sim::Status;
use egui::{Color32, RichText};

/// Keyboard: space play/pause, `.` one step, `r` reset, 1-9 switch task, `k` a random kick
/// of the robot (unless a text field has the keyboard).
pub fn shortcuts(app: &mut App, ctx: &egui::Context) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    let (space, dot, r, digit, kick) = ctx.input(|i| {
        let digit = [
            egui::Key::Num1,
            egui::Key::Num2,
            egui::Key::Num3,
            egui::Key::Num4,
            egui::Key::Num5,
            egui::Key::Num6,
            egui::Key::Num7,
            egui::Key::Num8,
            egui::Key::Num9,
        ]
        .iter()
        .position(|k| i.key_pressed(*k));
        (
            i.key_pressed(egui::Key::Space),
            i.key_pressed(egui::Key::Period),
            i.key_pressed(egui::Key::R),
            digit,
            i.key_pressed(egui::Key::K),
        )
    });
    if kick {
        app.kick_robot();
    }
    if space {
        app.run.set_playing(!app.run.playing());
    }
    if dot {
        app.run.set_playing(false);
        app.run.step_once();
    }
    if r {
        app.reset();
    }
    if let Some(k) = digit
        && k < app.run.sim().scenario.tasks.len()
    {
        let _ = app.switch_task(k);
    }
}

/// Lay out every panel.
pub fn show(app: &mut App, ui: &mut egui::Ui) {
    use super::lessons::forced_open;
    use crate::lesson::Panel;
    egui::Panel::top("status").show(ui, |ui| status_bar(app, ui));
    // A lesson just opened: its panels open, the others fold (this frame only).
    let open = |app: &App, p: Panel| forced_open(app, p);
    let (o_run, o_read, o_safe, o_value, o_anchor, o_tune, o_tasks, o_learn) = (
        open(app, Panel::Run),
        open(app, Panel::Readouts),
        open(app, Panel::Safety),
        open(app, Panel::Value),
        open(app, Panel::Anchors),
        open(app, Panel::Tuning),
        open(app, Panel::Tasks),
        open(app, Panel::Learning),
    );
    let fold = app.view.open_panels.as_ref().map(|_| false);
    app.view.open_panels = None;
    // The scene keeps at least half the window's width: the panel column scrolls beyond that.
    let controls_max = (0.5 * ui.available_width() - 30.0).max(200.0);
    egui::Panel::left("controls")
        .resizable(true)
        .default_size(330.0_f32.min(controls_max))
        .max_size(controls_max)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                egui::CollapsingHeader::new("Lesson")
                    .default_open(true)
                    .show(ui, |ui| super::lessons::panel(app, ui));
                egui::CollapsingHeader::new("Run")
                    .default_open(true)
                    .open(o_run)
                    .show(ui, |ui| super::run_panel::panel(app, ui));
                egui::CollapsingHeader::new("Readouts")
                    .default_open(true)
                    .open(o_read)
                    .show(ui, |ui| super::readouts::panel(app, ui));
                egui::CollapsingHeader::new("Safe under learning")
                    .default_open(false)
                    .open(o_safe)
                    .show(ui, |ui| super::safety_view::show(app, ui));
                egui::CollapsingHeader::new("Value V̂ (critics)")
                    .default_open(false)
                    .open(o_value)
                    .show(ui, |ui| super::value_view::panel(app, ui));
                egui::CollapsingHeader::new("Anchors (lifelong learning)")
                    .default_open(false)
                    .open(o_anchor)
                    .show(ui, |ui| super::anchors::panel(app, ui));
                egui::CollapsingHeader::new("Tuning (live)")
                    .default_open(true)
                    .open(o_tune)
                    .show(ui, |ui| super::tuning::panel(app, ui));
                egui::CollapsingHeader::new("Tasks")
                    .default_open(true)
                    .open(o_tasks)
                    .show(ui, |ui| super::tasks::tasks_panel(app, ui));
                egui::CollapsingHeader::new("Learning (irl-pi, gain-search)")
                    .default_open(false)
                    .open(o_learn)
                    .show(ui, |ui| super::learning::panel(app, ui));
                egui::CollapsingHeader::new("Export")
                    .default_open(false)
                    .open(fold)
                    .show(ui, |ui| super::export::panel(app, ui));
            });
        });
    // The scene keeps at least half the window's height: the plots take at most the rest (the
    // 24 points are the scene panel's margins).
    let window_h = ui.ctx().content_rect().height();
    let plots_max = (ui.available_height() - 0.5 * window_h - 24.0).max(120.0);
    egui::Panel::bottom("plots")
        .resizable(true)
        .default_size(300.0_f32.min(plots_max))
        .max_size(plots_max)
        .show(ui, |ui| super::plots::panel(app, ui));
    // The central panel's fill is painted around the scene view only (`scene_panel`): beneath
    // it, the window's scene is already on the surface (`SceneImage::Surface`).
    let frame = egui::Frame::central_panel(ui.style());
    let fill = frame.fill;
    egui::CentralPanel::default()
        .frame(frame.fill(Color32::TRANSPARENT))
        .show(ui, |ui| {
            let outer = ui.max_rect() + frame.inner_margin;
            paint_around(ui, outer, ui.max_rect(), fill);
            scene_panel(app, ui);
        });
}

/// Fill the frame between `outer` and `inner` (four strips), leaving `inner` unpainted.
fn paint_around(ui: &egui::Ui, outer: egui::Rect, inner: egui::Rect, fill: Color32) {
    use egui::{Rect, pos2};
    let painter = ui.painter().with_clip_rect(outer);
    let strips = [
        Rect::from_min_max(outer.min, pos2(outer.max.x, inner.min.y)),
        Rect::from_min_max(pos2(outer.min.x, inner.max.y), outer.max),
        Rect::from_min_max(
            pos2(outer.min.x, inner.min.y),
            pos2(inner.min.x, inner.max.y),
        ),
        Rect::from_min_max(
            pos2(inner.max.x, inner.min.y),
            pos2(outer.max.x, inner.max.y),
        ),
    ];
    for strip in strips.into_iter().filter(|r| r.is_positive()) {
        painter.rect_filled(strip, 0.0, fill);
    }
}

/// The run's status in a few words.
fn status_text(status: &Status) -> String {
    match status {
        Status::Running => "running".into(),
        Status::Finished => "finished".into(),
        Status::Stopped { t, .. } => format!("stopped: left a tube at t = {t:.3} s"),
        Status::Diverged { step, t, reason } => {
            format!("DIVERGED at step {step} (t = {t:.3} s): {reason}")
        }
    }
}

/// The status line: time, task, playing or paused, status, speed, frame time, notice.
fn status_bar(app: &mut App, ui: &mut egui::Ui) {
    ui.horizontal_wrapped(|ui| {
        let sim = app.run.sim();
        let task = sim.schedule.current_task();
        ui.label(RichText::new(format!("t = {:.2} s", sim.time())).monospace());
        ui.separator();
        ui.label(format!(
            "task {} ({})",
            task + 1,
            sim.scenario.tasks[task].name
        ));
        ui.separator();
        let st = status_text(&sim.status);
        let colour = match sim.status {
            Status::Diverged { .. } | Status::Stopped { .. } => Color32::from_rgb(200, 30, 30),
            _ => ui.visuals().text_color(),
        };
        ui.label(if app.run.playing() {
            "playing"
        } else {
            "paused"
        });
        ui.label(RichText::new(st).color(colour));
        ui.separator();
        match app.run.real_time_factor() {
            Some(r) => ui.label(format!("{r:.1}× real time")),
            None => ui.label("—× real time"),
        };
        if let Some(ms) = app.view.frame_ms {
            ui.separator();
            let shown = app.view.frame_breakdown.is_some();
            let toggle = ui
                .selectable_label(shown, format!("frame {ms:.1} ms"))
                .on_hover_text(
                    "Wall time between frames; click for where a frame's time goes (simulation, \
                     scene, egui layout and tessellation, upload, GPU; the GPU is waited for \
                     while it shows)",
                );
            if toggle.clicked() {
                app.view.frame_breakdown = (!shown).then(crate::profile::FrameTimes::default);
            }
            if let Some(t) = &app.view.frame_breakdown {
                ui.label(RichText::new(format!("{} ms", t.line())).small());
            }
        }
        if let Some(n) = &app.view.notice {
            ui.separator();
            ui.label(RichText::new(n).italics());
        }
    });
}

/// The central panel: the scene, its overlay and the control arrows (their legend placed
/// with the overlay's boxes).
fn scene_panel(app: &mut App, ui: &mut egui::Ui) {
    super::scene_view::show(app, ui);
    if let Some(rect) = app.view.scene_rect {
        let arrows = super::arrows::shown(app).then_some(super::arrows::LEGEND_SIZE);
        let placement = super::hud::paint(app, ui, rect, arrows);
        if let Some(legend) = placement.extra {
            super::arrows::paint(app, ui, rect, legend);
        }
        // A replay says which training episode the scene shows.
        if let Some(label) = app.replaying() {
            ui.painter_at(rect).text(
                rect.center_bottom() - egui::vec2(0.0, 12.0),
                egui::Align2::CENTER_BOTTOM,
                label.text(),
                egui::FontId::proportional(15.0),
                Color32::from_rgb(250, 200, 60),
            );
        }
    }
}

impl App {
    /// Draw the whole UI (panels, scene view, plots) and handle keyboard shortcuts.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        super::fonts::install(ui.ctx());
        shortcuts(self, ui.ctx());
        self.pump_training(ui.ctx());
        self.pump_lesson_training(ui.ctx());
        self.update_lesson();
        self.view.anchors.record(&self.run);
        show(self, ui);
    }
}
