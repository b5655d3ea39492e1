//! The lessons where learning changes behaviour (7–9), through the real panels (egui_kittest
//! on the software adapter): "Train" runs the lesson's training and its check fires with the
//! numbers `safe-lirl train` gives (gain-search from the rough law reaches the tuned law's
//! cost; on reverse-turn the prior forgets less than no prior), the trained policies run as
//! the main run and the ghost; lesson 9's LQR follows γ1 when the slider moves, its check
//! fires with the LQR at the new γ1, and "Run the LQR at this γ1" runs it.

use crate::common::kittest::harness;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use safe_lirl::lesson;
use safe_lirl::scenario::{ControllerKind, Scenario};
use safe_lirl::sim::controller::Controller;
use safe_lirl::ui::App;

fn lesson_harness(n: usize) -> Harness<'static, App> {
    let mut app = App::new(Scenario::paper(), ControllerKind::Proposed);
    app.open_builtin_lesson(n);
    assert_eq!(
        app.view.lesson.current.as_ref().map(|(_, k)| *k),
        Some(Some(n)),
        "lesson {n} opened: {:?}",
        app.view.notice
    );
    let (mut h, _rs) = harness(app);
    h.run();
    h
}

/// Frames until the lesson's training (started) ended, its progress never going back.
fn until_trained(h: &mut Harness<'static, App>) {
    let mut progress = Vec::new();
    while let Some(f) = h.state().lesson_training_progress() {
        assert!(
            progress.len() < 200_000,
            "the lesson's training never ended"
        );
        progress.push(f);
        std::thread::sleep(std::time::Duration::from_millis(1));
        h.step();
    }
    h.run();
    assert!(
        progress.windows(2).all(|w| w[0] <= w[1]),
        "progress went back: {progress:?}"
    );
    assert!(
        h.state().view.lesson.trained.is_some(),
        "trained: {:?}",
        h.state().view.notice
    );
}

fn fired(h: &Harness<'static, App>) -> Option<lesson::Fired> {
    h.state().view.lesson.fired.clone()
}

/// The `irl-pi` policy a controller runs.
fn policy(c: &Controller) -> safe_lirl::sim::controller::irl_pi::Policy {
    match c {
        Controller::IrlPi(c) => c.policy.clone(),
        _ => panic!("an irl-pi or gain-search controller"),
    }
}

#[test]
fn lesson_7_gain_search_from_the_rough_law_reaches_the_tuned_laws_cost() {
    let mut h = lesson_harness(7);
    assert_eq!(fired(&h), None, "not before training");
    h.get_by_label_contains("waiting for the training");
    // "Train" trains beside the frame (a thread natively): a progress bar and Cancel meanwhile.
    h.get_by_label("Train").click_accesskit();
    h.step();
    h.step();
    if h.state().lesson_training_progress().is_some() {
        h.get_by_label("Cancel training");
    }
    until_trained(&mut h);
    let f = fired(&h).expect("the check fired when the training ended");
    eprintln!("{}", f.text);
    let app = h.state();
    let (trained, _) = app.view.lesson.trained.as_ref().expect("trained");
    // The rough law (1, 10, 4) costs +42.4 % against the tuned (2, 4, 4) (TRAINING.md); 20
    // generations from it end within 2 % of the tuned law.
    assert!(
        (0.40..0.45).contains(&trained.start_relative),
        "{}",
        trained.start_relative
    );
    assert!(
        trained.relative_cost.abs() < 0.02,
        "learned law {:+.4} against the tuned law",
        trained.relative_cost
    );
    assert!(
        f.text
            .contains(&format!("{:+.1} %", 100.0 * trained.relative_cost))
            && f.text.contains("+42.4 %"),
        "{}",
        f.text
    );
    // The learned law runs as the main run from t = 0, the rough nominal law as the ghost.
    assert_eq!(app.run.sim().step_index, 0);
    assert_eq!(app.run.kind(), ControllerKind::GainSearch);
    assert_eq!(app.run.ghost_kind(), Some(ControllerKind::Nominal));
    assert_eq!(
        policy(&app.run.sim().controller).gains,
        trained.policy.gains
    );
    assert!(trained.policy.gains.is_some());
    h.state_mut().run.step_n(20_000);
    h.run();
    let app = h.state();
    let (m, g) = (
        app.run.sim().metrics.whole.totals.cumulative_cost_feedback,
        app.run
            .ghost()
            .expect("ghost")
            .metrics
            .whole
            .totals
            .cumulative_cost_feedback,
    );
    eprintln!("feedback cost over 20 s: learned law {m:.4}, rough law {g:.4}");
    assert!(m < g, "learned law {m} against the rough law {g} over 20 s");
    assert_eq!(app.run.sim().metrics.whole.totals.violations, 0);
    // A reset returns to the untrained law; the feedback goes and waits for a new training.
    h.state_mut().run.reset().expect("reset");
    h.run();
    assert_eq!(fired(&h), None);
    h.get_by_label("Train");
}

#[test]
fn lesson_8_task_1_forgets_less_with_the_prior_and_both_policies_run() {
    let mut h = lesson_harness(8);
    assert_eq!(h.state().run.scenario().name, "reverse-turn");
    // The browser's way: both trainings (with the prior, then without) stepped in the frames.
    h.state_mut()
        .train_lesson_in(safe_lirl::ui::training::Runner::Frames)
        .expect("the training starts");
    until_trained(&mut h);
    let f = fired(&h).expect("the check fired when the training ended");
    eprintln!("{}", f.text);
    let app = h.state();
    let (trained, _) = app.view.lesson.trained.as_ref().expect("trained");
    let (with, without) = (
        trained.forgetting_with.expect("with the prior"),
        trained.forgetting_without.expect("without it"),
    );
    // Seed 1 (TRAINING.md's 10 seeds: +17.7 … +30.1 % without, +0.7 … +15.7 % with).
    assert!(
        without > with && with > 0.0 && without > 0.15,
        "with {with:+.4}, without {without:+.4}"
    );
    for x in [with, without] {
        assert!(
            f.text.contains(&format!("{:+.1} %", 100.0 * x)),
            "{}",
            f.text
        );
    }
    // The main run has the policy trained with the prior, the ghost the one without.
    let main = policy(&app.run.sim().controller);
    let ghost = policy(&app.run.ghost().expect("ghost").controller);
    assert_eq!(main.p1, trained.policy.p1);
    assert_eq!(
        Some(ghost.p1),
        trained.policy_without_prior.as_ref().map(|p| p.p1)
    );
    assert_ne!(main.p1, ghost.p1);
    assert!(
        main.anchors.iter().any(|a| a.task == 0),
        "task 1's anchor is stored"
    );
    h.state_mut().run.step_n(usize::MAX);
    h.run();
    let app = h.state();
    let (m, g) = (&app.run.sim(), app.run.ghost().expect("ghost"));
    assert!((m.time() - 20.0).abs() < 1e-9, "task 1 only: {}", m.time());
    let (cm, cg) = (
        m.metrics.whole.totals.cumulative_cost_feedback,
        g.metrics.whole.totals.cumulative_cost_feedback,
    );
    eprintln!("task 1, 20 s: feedback cost {cm:.4} with the prior, {cg:.4} without");
    assert_ne!(cm, cg);
    assert_eq!(m.metrics.whole.totals.violations, 0);
}

#[test]
fn lesson_9_the_lqr_follows_gamma_and_its_check_fires_with_it() {
    let mut h = lesson_harness(9);
    let app = h.state();
    // The main run starts on the LQR at the scenario's γ1 = 0.95, the ghost on the tuned law.
    let p1 = policy(&app.run.sim().controller).p1.expect("the LQR's P1");
    assert_eq!(app.run.ghost_kind(), Some(ControllerKind::Nominal));
    let at_default = h.state_mut().lqr_now().expect("the LQR").clone();
    assert_eq!(at_default.gamma, 0.95);
    assert_eq!(p1, at_default.p);
    // Optimal for its objective is not cheapest on ours: +14.8 % (TRAINING.md).
    assert!(
        (0.10..0.20).contains(&at_default.relative()),
        "{}",
        at_default.relative()
    );
    h.state_mut().run.step_n(1000);
    h.run();
    assert_eq!(fired(&h), None);
    h.get_by_label_contains("LQR +");
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "γ1 discount (1/s)")
        .set_value_accesskit(0.2);
    h.run();
    h.run();
    let f = fired(&h).expect("the γ1 edit fired the check");
    eprintln!("{}", f.text);
    let lqr = h.state_mut().lqr_now().expect("the LQR").clone();
    assert_eq!(lqr.gamma, 0.2);
    assert_ne!(lqr.k, at_default.k, "the LQR's gain follows γ1");
    assert_eq!(lqr.tuned_k, at_default.tuned_k);
    assert!(
        f.text.contains("γ1 changed to 0.200") && f.text.contains("γ1 = 0.200"),
        "{}",
        f.text
    );
    assert!(
        f.text
            .contains(&format!("{:+.1} %", 100.0 * lqr.relative())),
        "{}",
        f.text
    );
    // "Run the LQR at this γ1" restarts with it.
    h.get_by_label("Run the LQR at this γ1").click_accesskit();
    h.run();
    let app = h.state();
    assert_eq!(app.run.sim().step_index, 0);
    assert_eq!(
        policy(&app.run.sim().controller).p1,
        Some(lqr.p),
        "irl-pi runs the LQR at γ1 = 0.2"
    );
}

#[test]
fn a_bad_training_preset_is_one_line_naming_its_field() {
    let good = lesson::BUILTINS[6].1;
    for (from, to, needle) in [
        (
            "iterations = 20",
            "iterations = 0",
            "preset.train.iterations",
        ),
        (
            "iterations = 20",
            "iterations = 500",
            "preset.train.iterations",
        ),
        (
            "controller = \"gain-search\"\niterations",
            "controller = \"proposed\"\niterations",
            "preset.train.controller",
        ),
        (
            "[preset.train]",
            "[preset.train]\nghost_without_prior = true",
            "ghost_without_prior",
        ),
        (
            "{start_relative}",
            "{forgetting_with}",
            "ghost_without_prior",
        ),
        ("[preset.train]", "[preset.training]", "training"),
        (
            "speed = 2.0",
            "speed = 2.0\npolicy = \"lqr\"",
            "preset.policy",
        ),
    ] {
        assert!(good.contains(from), "{from}");
        let e = lesson::Lesson::from_toml_str(&good.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle) && e.lines().count() == 1, "{to}: {e}");
    }
    // No training, no training check or placeholders.
    let untrained = good.replacen(
        "[preset.train]\ncontroller = \"gain-search\"\niterations = 20\n",
        "",
        1,
    );
    let e = lesson::Lesson::from_toml_str(&untrained)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("check.kind") && e.contains("[preset.train]"),
        "{e}"
    );
    let e = lesson::Lesson::from_toml_str(&lesson::BUILTINS[2].1.replacen(
        "{ratio}",
        "{relative_cost}",
        1,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("{relative_cost}") && e.contains("preset.train"),
        "{e}"
    );
}

#[test]
fn lesson_5_says_what_the_online_prior_changes_and_what_it_does_not() {
    let mut h = lesson_harness(5);
    h.state_mut().run.step_n(usize::MAX);
    h.run();
    let f = fired(&h).expect("lesson 5 fired");
    eprintln!("{}", f.text);
    let app = h.state();
    let (m, g) = (app.run.sim(), app.run.ghost().expect("the no-ll ghost"));
    let anchor = |s: &safe_lirl::sim::Simulation| s.controller.anchor_distance(0).expect("anchor");
    let (am, ag) = (anchor(m), anchor(g));
    let (im, ig) = (m.metrics.whole.totals.iae, g.metrics.whole.totals.iae);
    let (cm, cg) = (
        m.metrics.whole.totals.cumulative_cost_feedback,
        g.metrics.whole.totals.cumulative_cost_feedback,
    );
    eprintln!("t = 50 s: anchor {am:.4} / {ag:.4}, IAE {im:.5} / {ig:.5}, cost {cm:.5} / {cg:.5}");
    // What the lesson says: the penalty holds the critic closer to its task-1 anchor...
    assert!(am < ag, "with the penalty {am}, without {ag}");
    // ...and the tracking is the same to three decimals.
    assert!((im - ig).abs() < 1e-3 * ig && (cm - cg).abs() < 1e-3 * cg);
}
