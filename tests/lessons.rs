//! Teaching mode through the real panels (egui_kittest on the software adapter): each built-in
//! lesson loads its preset, driving the simulation to a lesson's moment makes its check fire
//! (lesson 2 with the violation time `run` reports), a bad lesson file is refused in one line,
//! a drag on the robot pushes it and the exported scenario replays the push bit for bit, the
//! value panel's heat map is the core's V̂, at 800 px wide no plot title wraps, and every
//! first screen shows the robot and its constraint before Play.

use crate::common::fixtures::{fresh_path, paper};
use crate::common::kittest::{draw_scene, harness, harness_sized};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use safe_lirl::lesson;
use safe_lirl::scenario::{ControllerKind, EditAction, Scenario};
use safe_lirl::sim::learning::value::{self, ValueContext, ValueStep};
use safe_lirl::ui::App;
use safe_lirl::ui::scene_view::SceneView;
use safe_lirl::ui::state::value::GRID_N;
use std::path::Path;
use std::process::Command;

fn lesson_app(n: usize) -> App {
    let mut app = App::new(Scenario::paper(), ControllerKind::Proposed);
    app.open_builtin_lesson(n);
    app
}

fn fired(h: &Harness<'static, App>) -> Option<lesson::Fired> {
    h.state().view.lesson.fired.clone()
}

/// `safe-lirl run` on a scenario with `--set`s; its summary.
fn run_summary(args: &[&str], out: &Path) -> serde_json::Value {
    let status = Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
        .args(["run", "--quiet", "--out"])
        .arg(out)
        .args(args)
        .status()
        .expect("run the binary");
    assert!(status.success());
    serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
        .expect("json")
}

#[test]
fn each_builtin_lesson_loads_its_preset_and_next_goes_on() {
    for n in 1..=lesson::BUILTINS.len() {
        let l = lesson::builtin(n).expect("a built-in lesson");
        let app = lesson_app(n);
        let p = &l.preset;
        assert_eq!(app.run.kind(), p.controller, "lesson {n}");
        assert_eq!(app.run.ghost_kind(), p.ghost, "lesson {n}");
        assert_eq!(app.run.speed(), p.speed, "lesson {n}");
        assert_eq!(
            app.run.scenario(),
            &l.scenario().expect("preset"),
            "lesson {n}"
        );
        assert_eq!(app.run.sim().step_index, 0);
        let (mut h, _rs) = harness(app);
        h.run();
        h.get_by_label(&l.title);
        assert!(h.get_all_by_label_contains("waiting for").count() >= 1);
        if n < lesson::BUILTINS.len() {
            h.get_by_label("Next >").click_accesskit();
            h.run();
            let next = lesson::builtin(n + 1).expect("next");
            let app = h.state();
            assert_eq!(
                app.view.lesson.current.as_ref().map(|(_, k)| *k),
                Some(Some(n + 1))
            );
            assert_eq!(app.run.ghost_kind(), next.preset.ghost);
        }
    }
}

#[test]
fn lesson_2_reports_the_violation_time_that_run_reports() {
    let dir = fresh_path("lessons", "l2");
    let summary = run_summary(
        &[
            "--controller",
            "no-barrier",
            "--set",
            "bounds.enabled=false",
            "--set",
            "duration=16",
        ],
        &dir,
    );
    let t_run = summary["first_violation_time_s"]
        .as_f64()
        .expect("no-barrier leaves the tube");
    let (mut h, _rs) = harness(lesson_app(2));
    h.run();
    h.state_mut().run.step_n(14_000);
    h.run();
    assert_eq!(fired(&h), None, "not yet at t = 14 s");
    h.state_mut().run.step_n(300);
    h.run();
    let f = fired(&h).expect("the check fired");
    assert_eq!(f.t, t_run);
    assert!(f.text.contains(&format!("t = {t_run:.2} s")), "{}", f.text);
    h.get_by_label_contains("The ghost left the tube at t = ");
    assert_eq!(
        h.state().run.sim().metrics.whole.totals.violations,
        0,
        "proposed stays inside"
    );
    // "Reset lesson" clears the feedback and starts again at t = 0.
    h.get_by_label("Reset lesson").click_accesskit();
    h.run();
    assert_eq!(fired(&h), None);
    assert_eq!(h.state().run.sim().step_index, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_other_lessons_checks_fire_at_their_moment() {
    // 1: the margin reaches 0.5 as the tube shrinks (the run's maximum is 0.599).
    let (mut h, _rs) = harness(lesson_app(1));
    h.run();
    h.state_mut().run.step_n(usize::MAX);
    h.run();
    let f = fired(&h).expect("lesson 1 fired");
    let first = h
        .state()
        .run
        .sim()
        .trace
        .samples
        .iter()
        .find(|s| s.z1_norm / s.kappa1 >= 0.5)
        .map(|s| s.t)
        .expect("a sample at 0.5");
    assert_eq!(f.t, first);
    // 3: moving the λ1 slider.
    let (mut h, _rs) = harness(lesson_app(3));
    h.run();
    h.state_mut().run.step_n(2000);
    h.run();
    assert_eq!(fired(&h), None);
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "λ1 barrier trade-off")
        .set_value_accesskit(0.5);
    h.run();
    let f = fired(&h).expect("lesson 3 fired");
    assert!(
        (f.t - 2.0).abs() < 1e-9 && f.text.contains("λ1 changed to 0.500"),
        "{f:?}"
    );
    // 4: ten seconds of learning.
    let (mut h, _rs) = harness(lesson_app(4));
    h.run();
    h.state_mut().run.step_n(9_990);
    h.run();
    assert_eq!(fired(&h), None);
    h.state_mut().run.step_n(10);
    h.run();
    assert!((fired(&h).expect("lesson 4 fired").t - 10.0).abs() < 1e-9);
    // 5: the scheduled switch at t = 20 s, with the anchor distances of both runs.
    let (mut h, _rs) = harness(lesson_app(5));
    h.run();
    h.state_mut().run.step_n(20_500);
    h.run();
    let f = fired(&h).expect("lesson 5 fired");
    assert!((f.t - 20.0).abs() < 1e-9, "{f:?}");
    assert!(!f.text.contains("no anchor"), "{}", f.text);
    h.get_by_label("Anchors (lifelong learning)")
        .click_accesskit();
    h.run();
    let lines = &h.state().view.anchors.lines;
    assert!(
        lines.keys().any(|k| k.starts_with("critic 1")),
        "{:?}",
        lines.keys()
    );
    assert!(
        lines.keys().any(|k| k.starts_with("ghost (no-ll)")),
        "{:?}",
        lines.keys()
    );
    // 6: the end of the run, with both controllers' numbers as the metrics say.
    let (mut h, _rs) = harness(lesson_app(6));
    h.run();
    h.state_mut().run.step_n(usize::MAX);
    h.run();
    let f = fired(&h).expect("lesson 6 fired");
    let app = h.state();
    let (m, g) = (
        &app.run.sim().metrics.whole,
        &app.run.ghost().expect("lit ghost").metrics.whole,
    );
    assert!((f.t - 50.0).abs() < 1e-9, "{f:?}");
    for v in [
        m.totals.iae,
        g.totals.iae,
        m.totals.cumulative_cost_feedback,
        g.totals.cumulative_cost_feedback,
    ] {
        assert!(f.text.contains(&format!("{v:.3}")), "{v} in {}", f.text);
    }
}

#[test]
fn a_lesson_file_with_a_bad_field_is_refused_in_one_line() {
    let dir = fresh_path("lessons", "bad");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let good = lesson::BUILTINS[0].1;
    for (from, to, needle) in [
        ("threshold = 0.5", "threshold = 5.0", "check.threshold"),
        ("speed = 2.0", "speed = 2000.0", "preset.speed"),
        ("panels = [", "panels = [\"plots\", ", "preset.panels"),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(&file, good.replacen(from, to, 1)).expect("write");
        let out = Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
            .args(["gui", "--lesson"])
            .arg(&file)
            .output()
            .expect("run the binary");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains(needle) && err.trim().lines().count() == 1,
            "{needle}: {err}"
        );
    }
    let out = Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
        .arg("lessons")
        .output()
        .expect("run the binary");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), lesson::BUILTINS.len(), "{text}");
    assert!(
        text.lines()
            .next()
            .is_some_and(|l| l.starts_with("1. The tube and the barrier"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_drag_on_the_robot_pushes_it_and_the_export_replays_the_push() {
    let dir = fresh_path("lessons", "push");
    let mut app = App::new(paper(&["duration=3", "seed=7"]), ControllerKind::Proposed);
    app.view.export_dir = dir.display().to_string();
    app.run.step_n(600);
    let mut twin = App::new(paper(&["duration=3", "seed=7"]), ControllerKind::Proposed);
    twin.run.step_n(600);
    let (mut h, rs) = harness(app);
    let mut view = SceneView::new(&rs.adapter, &rs.device);
    h.run();
    draw_scene(&mut h, &rs, &mut view);
    h.run();
    let robot = h
        .state()
        .view
        .push
        .robot_screen
        .expect("the robot is drawn");
    let q0 = h.state().run.sim().plant.x1();
    h.hover_at(robot);
    h.run();
    h.drag_at(robot);
    h.run();
    for dx in [10.0, 20.0, 30.0] {
        h.hover_at(robot + egui::vec2(dx, -dx / 3.0));
        h.run();
    }
    h.drop_at(robot + egui::vec2(30.0, -10.0));
    h.run();
    let app = h.state();
    let edits = &app.run.sim().edits;
    assert_eq!(edits.len(), 1, "one push: {edits:?}");
    assert_eq!(edits[0].step, 600);
    let Ok(EditAction::Push(d)) = edits[0].action() else {
        panic!("a push edit: {edits:?}");
    };
    assert!(
        d[0] > 0.0 && d[1] > 0.0,
        "rightwards and up on screen: {d:?}"
    );
    let q = app.run.sim().plant.x1();
    assert_eq!([q.x, q.y, q.z], [q0.x + d[0], q0.y + d[1], q0.z]);
    assert!(app.run.sim().margin_after_push([0.0, 0.0]) <= safe_lirl::ui::push::PUSH_MARGIN + 1e-9);
    // The next step differs from the unpushed twin's.
    h.state_mut().run.step_once();
    twin.run.step_once();
    assert_ne!(h.state().run.sim().plant.x1(), twin.run.sim().plant.x1());
    assert_ne!(
        h.state().run.sim().last.command.alpha,
        twin.run.sim().last.command.alpha
    );
    // A random kick (`k`) is recorded the same way.
    h.state_mut().run.step_n(400);
    h.key_press(egui::Key::K);
    h.run();
    assert_eq!(
        h.state().run.sim().edits.len(),
        2,
        "{:?}",
        h.state().view.notice
    );
    h.state_mut().run.step_n(usize::MAX);
    h.get_by_label("Export").click_accesskit();
    h.run();
    h.get_by_label("Scenario TOML").click_accesskit();
    h.run();
    let file = dir.join("scenario.toml");
    let exported = Scenario::from_file(&file, &[]).expect("the export is valid");
    assert_eq!(exported.edits.len(), 2);
    let summary = run_summary(
        &["--scenario", &file.display().to_string()],
        &dir.join("run"),
    );
    assert_eq!(
        summary["trace_digest"].as_str(),
        Some(h.state().run.sim().trace_digest().as_str())
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_value_heat_map_is_the_cores_value_at_its_grid_points() {
    let mut app = App::new(Scenario::paper(), ControllerKind::Proposed);
    app.run.step_n(3000);
    let (mut h, _rs) = harness(app);
    h.run();
    h.get_by_label("Value V̂ (critics)").click_accesskit();
    h.run();
    let app = h.state();
    let sim = app.run.sim();
    let p = value::proposed(&sim.controller).expect("proposed");
    let [Some(g1), Some(g2)] = app.view.value.grids.clone() else {
        panic!("both grids computed");
    };
    let last = &sim.last;
    let c = &last.command;
    let e3 = c.step1.e.z;
    let at = |k: usize, half: f64| -half + 2.0 * half * k as f64 / (GRID_N - 1) as f64;
    let ctx1 = ValueContext::step1(p, &last.reference, last.kappa1);
    let ctx2 = ValueContext::step2(c.alpha, last.kappa2);
    let (h1, h2) = (1.3 * last.kappa1, 1.3 * last.kappa2);
    for (i, j) in [(0, 0), (12, 7), (24, 24), (3, 20), (12, 12)] {
        let (x, y) = (at(i, h1), at(j, h1));
        let v1 = value::value_at(p, ValueStep::One, &[-x, -y, -e3], &ctx1);
        assert_eq!(g1.values[j * GRID_N + i], v1, "V̂1 at ({i}, {j})");
        let (x, y) = (at(i, h2), at(j, h2));
        let v2 = value::value_at(p, ValueStep::Two, &[x, y], &ctx2);
        assert_eq!(g2.values[j * GRID_N + i], v2, "V̂2 at ({i}, {j})");
    }
    let spread = |v: &[f64]| {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    assert!(spread(&g1.values) > 0.0 && spread(&g2.values) > 0.0);
    assert_eq!(g1.point, [c.step1.e.x, c.step1.e.y]);
    let r = (last.kappa1.powi(2) - e3 * e3).sqrt();
    assert_eq!(g1.radius, r, "the tube's section at this heading error");
}

#[test]
fn at_800_px_wide_no_plot_title_is_wider_than_its_cell() {
    for width in [800.0, 1280.0] {
        let mut app = App::new(Scenario::paper(), ControllerKind::Proposed);
        app.run.step_n(1000);
        let (mut h, _rs) = harness_sized(app, egui::vec2(width, 900.0));
        h.run();
        let layout = &h.state().view.plot_layout;
        assert!(!layout.is_empty(), "{width}: plots laid out");
        for (cell, title) in layout {
            assert!(
                title <= cell,
                "{width} px: a title of {title} in a cell of {cell}"
            );
        }
    }
}

/// The first screen, before Play — the window on the paper scenario and every built-in lesson:
/// the scene holds the robot (lesson 10: the arm and its allowed region) at the initial pose, the reference point and the constraint disk
/// of radius κ1(0) about it (drawn: robot-blue pixels in the scene view, as the browser test
/// counts them), the readouts hold the start's margin and κ1, no text is drawn over other
/// text, and nothing has run.
#[test]
fn every_first_screen_shows_the_robot_and_the_constraint_before_play() {
    let apps = std::iter::once((
        "window".to_string(),
        App::new(paper(&[]), ControllerKind::Proposed),
    ))
    .chain((1..=lesson::BUILTINS.len()).map(|n| (format!("lesson {n}"), lesson_app(n))));
    for (what, app) in apps {
        let scenario = app.run.scenario().clone();
        let (mut h, rs) = harness(app);
        let mut view = SceneView::new(&rs.adapter, &rs.device);
        h.run();
        draw_scene(&mut h, &rs, &mut view);
        h.run();
        assert_eq!(h.state().run.sim().step_index, 0, "{what}: nothing ran");
        assert!(!h.state().run.playing(), "{what}: paused");
        crate::common::kittest::assert_texts_apart(h.output(), &what);
        let [w, hh] = h.state().view.scene_size_px;
        let scene = h.state_mut().scene(w as f32 / hh as f32);
        if let Some(arm) = &scene.arm {
            // The arm's lesson (10): the arm at the initial joint angles, its reference tip and
            // the region its joint tube allows at κ1(0).
            let k = safe_lirl::sim::reference::ArmKinematics::of(
                scenario.plant.arm.as_ref().expect("an arm"),
            );
            let [q1, q2, _] = scenario.initial_pose;
            let tip = k.tip(&nalgebra::Vector2::new(q1, q2));
            assert!(
                (arm.tip - glam::vec2(tip.x as f32, tip.y as f32)).length() < 1e-4,
                "{what}: the arm at the initial pose"
            );
            let region = scene.arm_region.as_ref().expect("the allowed region");
            assert!(
                region.rho > 0.0 && region.rho < 1.0,
                "{what}: ρ = {}",
                region.rho
            );
            assert!(
                scene.reference_point.is_some() && scene.robot.is_none(),
                "{what}"
            );
            continue;
        }
        let robot = scene
            .robot
            .as_ref()
            .unwrap_or_else(|| panic!("{what}: no robot"));
        let [x0, y0, _] = scenario.initial_pose;
        assert!(
            (robot.x - x0 as f32).abs() < 1e-4 && (robot.y - y0 as f32).abs() < 1e-4,
            "{what}: the robot at the initial pose"
        );
        let disk = scene
            .constraint
            .as_ref()
            .unwrap_or_else(|| panic!("{what}: no constraint disk"));
        let kappa1 = scenario.constraints.tube1.initial;
        assert!(
            (disk.kappa1 - kappa1 as f32).abs() < 1e-6,
            "{what}: the disk's radius is κ1(0) = {kappa1}: {}",
            disk.kappa1
        );
        assert_eq!(scene.reference_point, Some(disk.centre), "{what}");
        assert!(disk.rho > 0.0 && disk.rho < 1.0, "{what}: ρ = {}", disk.rho);
        // The readouts, where the lesson leaves their section open (the window's is).
        let readout = format!("{:.3}  (κ1 = {kappa1:.3} m)", disk.rho);
        if what == "window" || h.query_by_label("IAE, cost").is_some() {
            assert!(
                h.query_by_label_contains(&readout).is_some(),
                "{what}: the readout `{readout}`"
            );
        }
        let image = h.render().expect("the UI renders");
        let rect = h
            .state()
            .view
            .scene_rect
            .expect("the scene view was laid out");
        let blue = image
            .enumerate_pixels()
            .filter(|(x, y, _)| rect.contains(egui::pos2(*x as f32, *y as f32)))
            .filter(|(_, _, p)| {
                // The robot's body, rgb(40, 90, 200), bare or under the constraint disk's and
                // the ghost's tints: blue above red and green, green not below red, some red
                // (the arrows' cyan, the ghost's purple and the neutral tube band are not).
                let [r, g, b, _] = p.0.map(i32::from);
                r >= 30 && b > r + 30 && b > g + 30 && g + 8 >= r && b >= 140
            })
            .count();
        // (A ghost starts on the robot and covers most of it: lesson 2 shows 82 such pixels, a
        // lesson without a ghost 310, an empty scene none.)
        assert!(
            blue > 10,
            "{what}: {blue} robot-blue pixels in the scene view"
        );
    }
}

/// At 1280×720 (a lab PC, a projector), 800×900 and 1920×1080, in the window and as the page's
/// canvas (less the page's header), at several instants, with every plot ticked: each plot
/// panel shown has a data area at least 160 px high (fewer plots at a time, not smaller ones),
/// no two panels overlap, the scene keeps at least half the window's width and height, no
/// overlay box over the scene (read back as drawn) covers another or leaves the scene, and no
/// two pieces of text drawn (tick labels, titles, the overlay's and the arrows' words) overlap.
#[test]
fn every_plot_shown_is_at_least_160_px_high_and_the_scene_keeps_half_the_window() {
    // The window's sizes, and the page's canvas at its test's sizes (the page less its header).
    let sizes = [
        (1280.0, 720.0),
        (800.0, 900.0),
        (1920.0, 1080.0),
        (1280.0, 607.0),
        (800.0, 768.0),
        (1920.0, 967.0),
    ];
    // A few instants, since where the ticks fall and the robot is move with the run (at 1850
    // steps, 1920×1080, a panel's last x label met its neighbour's lowest y label, as the page
    // showed; at 650, 800×768, an arrow's label lay over an inset's words).
    for (steps, (w, hgt)) in [250, 650, 1000, 1500, 1850, 2000, 2500, 3000]
        .into_iter()
        .flat_map(|n| sizes.map(|s| (n, s)))
    {
        let mut app = App::new(Scenario::paper(), ControllerKind::Proposed);
        app.run.step_n(steps);
        let (mut h, rs) = harness_sized(app, egui::vec2(w, hgt));
        let mut view = SceneView::new(&rs.adapter, &rs.device);
        h.run();
        draw_scene(&mut h, &rs, &mut view);
        h.run();
        let frames = h.state().view.plot_frames.clone();
        assert!(!frames.is_empty(), "{w}×{hgt}: plots shown");
        for f in &frames {
            assert!(
                f.height() >= safe_lirl::ui::plots::PLOT_MIN_DATA_H,
                "{w}×{hgt}: a plot {} px high ({frames:?})",
                f.height()
            );
        }
        for (i, a) in frames.iter().enumerate() {
            for b in &frames[i + 1..] {
                assert!(!a.intersects(*b), "{w}×{hgt}: {a:?} overlaps {b:?}");
            }
        }
        let scene = h
            .state()
            .view
            .scene_rect
            .expect("the scene view was laid out");
        assert!(
            scene.width() >= 0.5 * w && scene.height() >= 0.5 * hgt,
            "{w}×{hgt}: the scene gets {}×{}",
            scene.width(),
            scene.height()
        );
        let what = format!("{w}×{hgt} after {steps} steps");
        crate::common::kittest::assert_overlay_apart(&h.state().view.overlay_boxes, scene, &what);
        crate::common::kittest::assert_texts_apart(h.output(), &what);
    }
}

/// Lesson 10, the arm: its check fires at the payload's task switch (t = 20 s) with the run's
/// own numbers (no violation, the worst margin the start's) beside the nominal ghost's.
#[test]
fn lesson_10_on_the_arm_fires_at_the_payload_with_both_runs_numbers() {
    let (mut h, _rs) = harness(lesson_app(10));
    h.run();
    assert_eq!(h.state().run.scenario().name, "arm");
    h.state_mut().run.step_n(19_990);
    h.run();
    assert_eq!(fired(&h), None, "not before the switch");
    h.state_mut().run.step_n(20);
    h.run();
    let f = fired(&h).expect("lesson 10 fired");
    assert!((f.t - 20.0).abs() < 1e-6, "{f:?}");
    let main = &h.state().run.sim().metrics.whole.totals;
    let ghost = &h
        .state()
        .run
        .ghost()
        .expect("the nominal ghost")
        .metrics
        .whole
        .totals;
    assert_eq!(main.violations, 0);
    for part in [
        format!("worst ‖ζ1‖/κ1 so far is {:.2}", main.max_tube_ratio_1),
        format!(
            "IAE so far {:.3} rad·s with learning, {:.3}",
            main.iae, ghost.iae
        ),
    ] {
        assert!(f.text.contains(&part), "`{part}` not in: {}", f.text);
    }
}
