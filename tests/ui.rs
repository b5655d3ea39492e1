//! The interactive simulator's real panels, driven headless by egui_kittest (AccessKit queries,
//! clicks and key presses), rendered through egui-wgpu on the software adapter.
//!
//! One wgpu device for the whole test binary. The snapshot compares against
//! `tests/snapshots/*.png` at its thresholds in `tests/golden/thresholds.toml` (module
//! `common`, the one image-comparison policy); on failure kittest writes `<name>.new.png` and
//! `<name>.diff.png` beside it. Regenerate with `UPDATE_SNAPSHOTS=1 cargo test --release
//! --test integration ui::` after looking at the new image.

use crate::common::fixtures::paper;
use crate::common::kittest::{draw_scene, harness};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use safe_lirl::scenario::{ControllerKind, LiveEdit, Scenario};
use safe_lirl::sim::controller::Controller;
use safe_lirl::ui::App;
use safe_lirl::ui::scene_view::SceneView;

/// The slider of a tuning control (its label is also a text node).
fn slider<'h>(h: &'h Harness<'static, App>, label: &'h str) -> egui_kittest::Node<'h> {
    h.get_by_role_and_label(egui::accesskit::Role::Slider, label)
}

fn controller_lambda(app: &App) -> [f64; 2] {
    match &app.run.sim().controller {
        Controller::Proposed(p) => p.lambda(),
        Controller::Lit(_) | Controller::IrlPi(_) => panic!("proposed expected"),
    }
}

#[test]
fn moving_the_lambda1_slider_retunes_the_running_controller() {
    let mut app = App::new(paper(&[]), ControllerKind::Proposed);
    app.run.step_n(500);
    let (mut h, _rs) = harness(app);
    h.run();
    assert_eq!(controller_lambda(h.state())[0], 0.13);
    slider(&h, "λ1 barrier trade-off").set_value_accesskit(0.4);
    h.run();
    let app = h.state();
    assert_eq!(controller_lambda(app), [0.4, 0.13], "λ1 changed, λ2 not");
    assert_eq!(app.run.sim().scenario.step1.lambda, 0.4);
    assert_eq!(app.run.live().step1.lambda, 0.4);
    assert_eq!(
        app.run.sim().edits,
        vec![LiveEdit::set(500, "step1.lambda", 0.4)]
    );
    // It takes effect at the next step: the safety term of step 1 is −(λ1/2)R1⁻¹g1ᵀ∇b1, so the
    // same state gives about 0.4/0.13 times the push of a twin left at 0.13.
    let mut twin = App::new(paper(&[]), ControllerKind::Proposed);
    twin.run.step_n(500);
    h.state_mut().run.step_once();
    twin.run.step_once();
    let push = h.state().run.sim().last.command.alpha_safety.norm();
    let twin_push = twin.run.sim().last.command.alpha_safety.norm();
    assert!(twin_push > 0.0);
    assert!(
        (push / twin_push - 0.4 / 0.13).abs() < 1e-6,
        "{push} vs {twin_push}"
    );
}

#[test]
fn the_no_barrier_ablation_keeps_lambda_zero_under_the_slider() {
    let app = App::new(paper(&[]), ControllerKind::NoBarrier);
    let (mut h, _rs) = harness(app);
    h.run();
    slider(&h, "λ1 barrier trade-off (ablated)").set_value_accesskit(0.5);
    h.run();
    assert_eq!(controller_lambda(h.state()), [0.0, 0.0]);
    assert_eq!(h.state().run.live().step1.lambda, 0.5);
}

#[test]
fn switch_to_task_2_changes_the_reference_from_the_next_step() {
    // Task 2 made a figure eight so the two references differ everywhere after the switch. It
    // passes near the circle's point at t = 1 s: a figure eight 2.75 m away, blended in over
    // 1 s, drives ‖ζ2‖/κ2 past the divergence bound (10) at t = 2.09 s, and a diverged run
    // takes no more edits.
    let sets = [
        r#"tasks.1.reference={kind="lemniscate",center=[-0.14,1.495],amplitude=2.5,angular_rate=0.2,phase=0.59}"#,
    ];
    let mut app = App::new(paper(&sets), ControllerKind::Proposed);
    app.run.step_n(1000);
    let mut twin = App::new(paper(&sets), ControllerKind::Proposed);
    twin.run.step_n(1000);
    let (mut h, _rs) = harness(app);
    h.run();
    h.get_by_label("Switch to task 2 (weave)").click_accesskit();
    h.run();
    assert_eq!(
        h.state().run.sim().schedule.current_task(),
        1,
        "task 2 is active"
    );
    assert_eq!(
        h.state().run.sim().edits,
        vec![LiveEdit::switch_task(1000, 1)]
    );
    // The blend starts at the next step (C²: the first sample still equals the old reference,
    // the second already departs), and after the 1 s blend it is task 2's reference exactly.
    let mut departed = false;
    for _ in 0..3 {
        h.state_mut().run.step_once();
        twin.run.step_once();
        departed |= h.state().run.sim().last.reference.jet.p != twin.run.sim().last.reference.jet.p;
    }
    assert!(departed, "the reference departs within the first steps");
    h.state_mut().run.step_n(1100);
    let app = h.state();
    let t = app.run.sim().last.t;
    let task2 = safe_lirl::sim::reference::eval(&app.run.sim().scenario.tasks[1].reference, t).p;
    assert!((app.run.sim().last.reference.jet.p - task2).norm() < 1e-12);
    // The key `1` switches back.
    h.key_press(egui::Key::Num1);
    h.run();
    assert_eq!(h.state().run.sim().schedule.current_task(), 0);
}

#[test]
fn pause_stops_time_and_space_toggles_it() {
    let mut app = App::new(paper(&[]), ControllerKind::Proposed);
    app.run.set_playing(true);
    let (mut h, _rs) = harness(app);
    h.run();
    assert!(h.state_mut().run.advance(0.1) > 0, "playing advances");
    let t = h.state().run.sim().time();
    h.get_by_label("Pause").click();
    h.run();
    assert!(!h.state().run.playing());
    for _ in 0..5 {
        assert_eq!(h.state_mut().run.advance(0.1), 0);
        h.run();
    }
    assert_eq!(
        h.state().run.sim().time(),
        t,
        "paused: no simulated time passes"
    );
    h.key_press(egui::Key::Space);
    h.run();
    assert!(h.state().run.playing(), "space plays");
    let steps = h.state_mut().run.advance(0.05);
    assert_eq!(
        steps, 50,
        "1× speed: 0.05 s of wall time is 50 steps of 1 ms"
    );
    h.key_press(egui::Key::Period);
    h.run();
    assert!(!h.state().run.playing(), "`.` pauses and steps once");
}

/// Run `safe-lirl run` on an exported scenario; its trace digest.
fn run_digest(scenario: &std::path::Path, out: &std::path::Path) -> String {
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
        .args(["run", "--quiet", "--scenario"])
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .status()
        .expect("run the binary");
    assert!(status.success());
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("json");
    summary["trace_digest"]
        .as_str()
        .expect("digest")
        .to_string()
}

#[test]
fn exported_scenario_replays_the_interactive_run_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("safe-lirl-ui-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (case, edits) in [("plain", false), ("edited", true)] {
        let mut app = App::new(paper(&["duration=3", "seed=7"]), ControllerKind::Proposed);
        app.view.export_dir = dir.join(case).display().to_string();
        let (mut h, _rs) = harness(app);
        h.run();
        if edits {
            h.state_mut().run.step_n(700);
            slider(&h, "λ1 barrier trade-off").set_value_accesskit(0.25);
            h.run();
            h.state_mut().run.step_n(800);
            h.get_by_label("Switch to task 2 (weave)").click_accesskit();
            h.run();
        }
        h.state_mut().run.step_n(usize::MAX);
        assert_eq!(h.state().run.sim().status, safe_lirl::sim::Status::Finished);
        h.get_by_label("Export").click_accesskit();
        h.run();
        h.get_by_label("Scenario TOML").click_accesskit();
        h.run();
        let file = dir.join(case).join("scenario.toml");
        assert!(
            file.exists(),
            "{}",
            h.state().view.notice.clone().unwrap_or_default()
        );
        let exported = Scenario::from_file(&file, &[]).expect("the export is a valid scenario");
        assert_eq!(exported.edits.len(), if edits { 2 } else { 0 });
        let digest = run_digest(&file, &dir.join(case).join("run"));
        assert_eq!(digest, h.state().run.sim().trace_digest(), "{case}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn whole_ui_snapshot_at_t12_seed1() {
    let mut app = App::new(paper(&[]), ControllerKind::Proposed);
    app.run.set_ghost(Some(ControllerKind::Lit));
    app.run.step_n(12_000);
    let (mut h, rs) = harness(app);
    let mut view = SceneView::new(&rs.adapter, &rs.device);
    h.run();
    draw_scene(&mut h, &rs, &mut view);
    h.run();
    let image = h.render().expect("the UI renders on the software adapter");
    let (w, ht) = image.dimensions();
    crate::common::golden::check_golden("ui-paper-t12-seed1", w, ht, image.as_raw());
    // The overlay's boxes as drawn, read back: the info box, the insets, the magnifier, the
    // scale bar and the arrows' legend all shown, inside the scene view, none over another.
    let view = &h.state().view;
    let scene = view.scene_rect.expect("the scene view was laid out");
    crate::common::kittest::assert_overlay_apart(&view.overlay_boxes, scene, "1280×720");
    let names: Vec<&str> = view.overlay_boxes.iter().map(|(n, _)| *n).collect();
    for want in [
        "magnifier",
        "scale bar",
        "info box",
        "(e1, e2) inset",
        "ζ2 inset",
        "arrows legend",
    ] {
        assert!(names.contains(&want), "{want} not shown: {names:?}");
    }
    crate::common::kittest::assert_texts_apart(h.output(), "1280×720, t = 12 s");
}

#[test]
fn a_network_size_change_applies_at_reset_with_a_notice() {
    let mut app = App::new(paper(&[]), ControllerKind::Proposed);
    app.run.step_n(300);
    let (mut h, _rs) = harness(app);
    h.run();
    h.get_by_label("Network sizes (reset)").click_accesskit();
    h.run();
    slider(&h, "critic neurons").set_value_accesskit(10.0);
    h.run();
    // Still the old run: a structural change waits for the reset.
    assert_eq!(h.state().run.sim().step_index, 300);
    h.get_by_label("Apply sizes and reset").click_accesskit();
    h.run();
    let app = h.state();
    assert_eq!(app.run.sim().step_index, 0, "restarted at t = 0");
    match &app.run.sim().controller {
        Controller::Proposed(p) => assert_eq!(p.critic1.net().n_hidden(), 10),
        Controller::Lit(_) | Controller::IrlPi(_) => panic!("proposed expected"),
    }
    let notice = app.view.notice.clone().unwrap_or_default();
    assert!(notice.contains("reset"), "{notice}");
}

/// The "Safe under learning" panel reads out the mechanism: from the failing start with both
/// fixes off, the learned ω cancels the nominal's ω feedback; with the defaults it does not.
#[test]
fn the_safety_panel_shows_the_learned_omega_cancelling_the_nominal_feedback() {
    use safe_lirl::ui::safety_view::cancelled_share;
    let start = ["initial_pose=[0.6973,2.6166,0.7673]", "seed=102"];
    let mut off = start.to_vec();
    off.extend(["method.barrier=\"paper\"", "bounds.enabled=false"]);
    for (sets, cancels) in [(off, true), (start.to_vec(), false)] {
        let mut app = App::new(paper(&sets), ControllerKind::Proposed);
        app.run.step_n(10_000);
        let c = app.run.sim().last.command;
        let share = cancelled_share(c.alpha_learned.y, c.step1.alpha_fb.y);
        assert_eq!(
            share.is_some_and(|x| x > 0.9),
            cancels,
            "{sets:?}: {share:?}"
        );
        let (mut h, _rs) = harness(app);
        h.run();
        // Fold the panels above it so its contents fit in the 720-point-high side panel.
        for open in ["Lesson", "Run", "Readouts"] {
            // The first node of that name is the panel's header (a combo box may share it).
            h.get_all_by_label(open)
                .next()
                .expect("panel header")
                .click();
            h.run();
        }
        h.get_by_label("Safe under learning").click();
        h.run();
        let barrier = if cancels {
            "barrier paper"
        } else {
            "barrier heading_folded"
        };
        h.get_by_label_contains(barrier);
        h.get_by_label_contains("ω learned");
    }
}

/// The scene view's rectangle (points) and the pixel of world point `p` in it.
fn scene_pos(h: &mut Harness<'static, App>, p: glam::Vec2) -> egui::Pos2 {
    let rect = h
        .state()
        .view
        .scene_rect
        .expect("the scene view was laid out");
    let [w, hh] = h.state().view.scene_size_px;
    let cam = h.state_mut().camera(w as f32 / hh as f32);
    let px = cam.world_to_pixel(p, w, hh);
    rect.min + egui::vec2(px.x, px.y)
}

fn scene_camera(h: &mut Harness<'static, App>) -> safe_lirl::render::Camera {
    let [w, hh] = h.state().view.scene_size_px;
    h.state_mut().camera(w as f32 / hh as f32)
}

#[test]
fn scroll_zooms_about_the_cursor_and_drag_pans_but_not_from_the_robot() {
    let mut app = App::new(paper(&[]), ControllerKind::Proposed);
    app.run.step_n(2000);
    let (mut h, _rs) = harness(app);
    h.run();
    let rect = h.state().view.scene_rect.expect("scene laid out");
    // A point of empty space a quarter of the way in from the view's top-left corner.
    let at = rect.min + rect.size() * 0.25;
    let [w, hh] = h.state().view.scene_size_px;
    let to_px = |p: egui::Pos2| glam::vec2(p.x - rect.min.x, p.y - rect.min.y);
    assert!(!h.state_mut().hit_robot(to_px(at), [w, hh]));
    let before = scene_camera(&mut h);
    let world = before.pixel_to_world(to_px(at), w, hh);
    h.hover_at(at);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    // egui smooths the scroll over a few frames.
    h.run_steps(30);
    let zoomed = scene_camera(&mut h);
    assert!(
        zoomed.half_height < 0.9 * before.half_height,
        "scrolling up zooms in: half-height {} → {}",
        before.half_height,
        zoomed.half_height
    );
    let still = zoomed.world_to_pixel(world, w, hh);
    assert!(
        (still - to_px(at)).length() < 0.5,
        "the point under the cursor stays there: {still:?} vs {:?}",
        to_px(at)
    );
    // Drag on empty space: the world moves with the pointer.
    h.drag_at(at);
    h.run();
    h.hover_at(at + egui::vec2(40.0, 0.0));
    h.run();
    h.drop_at(at + egui::vec2(40.0, 0.0));
    h.run();
    let panned = scene_camera(&mut h);
    let moved = panned.world_to_pixel(world, w, hh) - to_px(at);
    assert!(
        (moved - glam::vec2(40.0, 0.0)).length() < 0.5,
        "a 40 px drag moves the world 40 px: {moved:?}"
    );
    // A drag that starts on the robot does not pan (reserved for pushing the robot).
    let robot = {
        let s = h.state().run.sim().trace.samples.last().expect("samples");
        glam::vec2(s.x as f32, s.y as f32)
    };
    let on_robot = scene_pos(&mut h, robot);
    assert!(h.state_mut().hit_robot(to_px(on_robot), [w, hh]));
    h.drag_at(on_robot);
    h.run();
    h.hover_at(on_robot + egui::vec2(30.0, 10.0));
    h.run();
    assert!(h.state().view.robot_drag, "the drag is the robot's");
    h.drop_at(on_robot + egui::vec2(30.0, 10.0));
    h.run();
    assert_eq!(
        scene_camera(&mut h),
        panned,
        "no pan from a drag on the robot"
    );
    assert!(!h.state().view.robot_drag);
    // Fit view undoes zoom and pan.
    h.get_by_label("Fit view").click();
    h.run();
    assert_eq!(scene_camera(&mut h), before);
}

#[test]
fn the_ghost_readouts_appear_when_a_ghost_is_chosen() {
    // The paper-literal scenario, where no-barrier leaves its tube at t = 3.72 s and proposed
    // does not.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios/paper-literal.toml");
    let scenario = Scenario::from_file(&path, &[]).expect("a shipped scenario");
    let mut app = App::new(scenario, ControllerKind::Proposed);
    app.run.step_n(100);
    let (mut h, _rs) = harness(app);
    h.run();
    assert!(h.query_by_label("ghost ‖ζ1‖/κ1").is_none(), "no ghost yet");
    h.state_mut().run.set_ghost(Some(ControllerKind::NoBarrier));
    h.state_mut().run.step_n(5_000);
    h.run();
    h.get_by_label("ghost: no-barrier");
    h.get_by_label("ghost ‖ζ1‖/κ1");
    h.get_by_label("ghost ‖ζ2‖/κ2");
    h.get_by_label("ghost violations");
    // The values are the ghost's own: no-barrier (the ghost) leaves its tube, proposed does
    // not.
    let g = h.state().run.ghost().expect("ghost");
    let (r1, _) = safe_lirl::ui::ghost::margins(g);
    assert!(r1 > 1.0, "the ghost is outside: {r1}");
    h.get_by_label(&format!("{r1:.3}"));
    let m = &g.metrics.whole;
    let first = m.totals.first_violation_time_s.expect("the ghost violated");
    h.get_by_label(&format!(
        "{} steps, first at t = {first:.3} s",
        m.totals.violations
    ));
    assert_eq!(h.state().run.sim().metrics.whole.totals.violations, 0);
}

/// Every glyph of the readouts' tooltip with R1⁻¹g1ᵀ∇b1 renders: the harness panics on a
/// missing glyph (kittest's default policy), and the math font supplies these.
#[test]
fn math_glyphs_in_tooltips_render() {
    let (mut h, _rs) = harness(App::new(paper(&[]), ControllerKind::Proposed));
    h.run();
    let label = h.get_by_label("Control parts: nominal + learned + safety");
    label.hover();
    h.run_steps(90);
    h.get_by_label_contains("R1⁻¹g1ᵀ∇b1");
}

/// Every non-ASCII character in a string literal of the program's sources (labels, tooltips,
/// notices: roughly, the text between double quotes on a line) renders with the UI's fonts:
/// the harness panics on a missing glyph.
#[test]
fn every_glyph_the_labels_use_renders() {
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("read src").flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    let mut chars = std::collections::BTreeSet::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("source");
        for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for (k, part) in line.split('"').enumerate() {
                if k % 2 == 1 {
                    chars.extend(part.chars().filter(|c| !c.is_ascii() && !c.is_control()));
                }
            }
        }
    }
    assert!(chars.contains(&'∇') && chars.contains(&'‖'), "{chars:?}");
    let text: String = chars.iter().collect();
    let show = |with_font: bool| {
        let text = text.clone();
        let mut h = Harness::builder()
            .with_size(egui::vec2(1600.0, 200.0))
            .build_ui(move |ui| {
                if with_font {
                    safe_lirl::ui::fonts::install(ui.ctx());
                }
                ui.label(text.as_str());
                ui.monospace(text.as_str());
            });
        h.run();
    };
    show(true);
    // The check is live: egui's default fonts alone miss some of these glyphs, and panic.
    let without = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| show(false)));
    assert!(without.is_err(), "the default fonts render every glyph too");
}
