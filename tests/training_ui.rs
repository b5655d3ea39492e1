//! Training in the window (GUI.md, "Learning"), driven headless by egui_kittest: "Train"
//! beside the frame (a thread natively; the browser's bounded per-frame slices, run here
//! natively), the progress bar, the replay of the training episodes, and "Run policy" beside a
//! ghost of the start law.

use crate::common::fixtures::paper;
use crate::common::kittest::harness;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use safe_lirl::scenario::ControllerKind;
use safe_lirl::sim::controller::Controller;
use safe_lirl::ui::App;

/// A frame as the window draws it: the clock advanced by a 60 Hz frame, then the UI.
fn frame(h: &mut Harness<'static, App>) {
    h.state_mut().run.advance(1.0 / 60.0);
    h.step();
}

/// The Learning panel's "Train" trains irl-pi (5 iterations by default) on a thread while the
/// frames keep coming, the progress bar moving; the scene replays the training episodes, the
/// policy changing between iterations; "Run policy" runs the trained P1 from t = 0 beside a
/// ghost running the start law.
#[test]
fn train_runs_beside_the_frame_replays_its_episodes_and_runs_the_policy_beside_a_ghost() {
    let (mut h, _rs) = harness(App::new(paper(&[]), ControllerKind::Proposed));
    h.run();
    h.get_by_label("Learning (irl-pi, gain-search)")
        .click_accesskit();
    h.run();
    h.get_by_label("Train").click_accesskit();
    h.step();
    let (mut progress, mut bar) = (Vec::new(), Vec::new());
    let mut labels = Vec::new();
    while let Some(f) = h.state().training_progress() {
        assert!(progress.len() < 100_000, "training never ended");
        if !progress.is_empty() {
            // What the last frame drew: the bar, its words and Cancel.
            let shown = h.get_by_role(egui::accesskit::Role::ProgressIndicator);
            bar.extend(shown.accesskit_node().numeric_value());
            h.get_by_label("Cancel");
            h.get_by_label_contains("training: iteration ");
        }
        progress.push(f);
        labels.extend(h.state().replaying());
        frame(&mut h);
    }
    assert!(progress.windows(2).all(|w| w[0] <= w[1]), "{progress:?}");
    assert!(
        bar.iter().any(|&f| 0.0 < f && f < 100.0),
        "the bar moved in frames drawn while it trained: {bar:?} ({progress:?})"
    );
    let app = h.state();
    let records = app.training_result().map_or(0, |r| r.records.len());
    assert_eq!(records, 6, "iteration 0 and 5 iterations");
    let summary = app.trained_summary().expect("a summary");
    assert_eq!(summary.kind, ControllerKind::IrlPi);
    assert!(summary.lqr_relative_to_nominal.is_some());
    // The replay: each training episode's start, the policy of its iteration.
    while labels.last().is_none_or(|l| l.iteration < 3) {
        assert!(
            labels.len() < 100_000,
            "the replay never reached iteration 3"
        );
        frame(&mut h);
        labels.extend(h.state().replaying());
    }
    let app = h.state();
    assert_eq!(
        app.run.scenario().duration,
        4.0,
        "an episode of training.episode_length"
    );
    // From policy 0 on; behind a live training it skips to the newest iteration.
    assert!(labels.iter().any(|l| l.iteration == 1 && l.policy == 0));
    assert!(
        labels
            .iter()
            .all(|l| l.policy + 1 == l.iteration && l.index < 3)
    );
    assert!(labels.windows(2).all(|w| w[0].iteration <= w[1].iteration));
    h.get_by_label_contains("replay: training episode");
    h.run();
    h.get_by_label("Run policy").click_accesskit();
    for _ in 0..30 {
        frame(&mut h);
    }
    let app = h.state();
    assert_eq!(app.replaying(), None);
    assert_eq!(
        app.run.scenario().duration,
        paper(&[]).duration,
        "back to the run"
    );
    assert_eq!(app.run.kind(), ControllerKind::IrlPi);
    assert_eq!(app.run.ghost_kind(), Some(ControllerKind::IrlPi));
    assert!(
        app.run.playing() && app.run.sim().step_index > 0,
        "{} {} {:?}",
        app.run.playing(),
        app.run.sim().step_index,
        app.run.sim().status
    );
    let p1 = |c: &Controller| match c {
        Controller::IrlPi(c) => c.policy.p1,
        _ => panic!("irl-pi expected"),
    };
    assert!(p1(&app.run.sim().controller).is_some(), "the trained P1");
    let ghost = app.run.ghost().expect("a ghost");
    assert_eq!(p1(&ghost.controller), None, "the ghost runs policy 0");
    let pose = |s: &safe_lirl::sim::Simulation| s.trace.samples.last().map(|x| (x.x, x.y));
    assert_ne!(pose(app.run.sim()), pose(ghost), "the two laws part");
    assert!(app.ghost_runs_start_law());
    h.get_by_label_contains("the start law (before training)");
}

/// The browser's way, natively: gain-search stepped in the frames, each frame's share bounded
/// (a generation at most past the budget), done over many frames.
#[test]
fn gain_search_trains_in_bounded_frame_slices_as_in_the_browser() {
    use safe_lirl::ui::training::Runner;
    let (mut h, _rs) = harness(App::new(paper(&[]), ControllerKind::Nominal));
    h.run();
    h.state_mut()
        .start_training_in(ControllerKind::GainSearch, 10, Runner::Frames)
        .expect("starts");
    let (mut frames, mut seen, mut spent) = (0, Vec::new(), (0.0, 0.0, 0.0));
    while let Some(job) = h.state().training() {
        assert!(frames < 100_000, "training never ended");
        seen.push(job.iteration.0);
        spent = (job.longest_frame_s, job.busy_s, job.longest_step_s);
        frames += 1;
        frame(&mut h);
    }
    // Each frame did a bounded share: one step at most past the 8 ms budget, never the run.
    let (longest, busy, step) = spent;
    eprintln!(
        "gain-search in frames: {frames} frames, longest share {longest:.4} s of {busy:.4} s, \
         longest step {step:.4} s"
    );
    assert_bounded_share(longest, busy, step);
    let r = h.state().training_result().expect("trained");
    assert_eq!(r.records.len(), 11);
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    let episodes = h.state().view.learning.episodes.len();
    assert!(
        episodes > 0,
        "the start law and each new incumbent on the training starts"
    );
}

/// irl-pi the browser's way, natively: its references, episodes and evaluations go on over
/// several steps (500 simulation steps each), so no frame does more than a small share.
#[test]
fn irl_pi_trains_in_bounded_frame_slices_as_in_the_browser() {
    use safe_lirl::ui::training::Runner;
    let (mut h, _rs) = harness(App::new(paper(&[]), ControllerKind::Nominal));
    h.run();
    h.state_mut()
        .start_training_in(ControllerKind::IrlPi, 2, Runner::Frames)
        .expect("starts");
    let (mut frames, mut spent) = (0, (0.0, 0.0, 0.0));
    while let Some(job) = h.state().training() {
        assert!(frames < 100_000, "training never ended");
        spent = (job.longest_frame_s, job.busy_s, job.longest_step_s);
        frames += 1;
        frame(&mut h);
    }
    let (longest, busy, step) = spent;
    eprintln!(
        "irl-pi in frames: {frames} frames, longest share {longest:.4} s of {busy:.4} s, \
         longest step {step:.4} s"
    );
    assert_eq!(h.state().trained_summary().map(|t| t.iterations), Some(2));
    // A frame steps until its 8 ms are spent, a step at most 500 simulation steps (the
    // references, an episode and an evaluation run each over several): the work spreads over
    // many frames (measured: 16 ms of 207 ms, 22 frames on one machine; 8 frames on one ~3×
    // faster, which is why the bound is on the share, not on a count of frames).
    assert_bounded_share(longest, busy, step);
}

/// A frame's share of the training is the 8 ms budget and at most one step more (twice that,
/// for a preempted thread on a loaded machine) — on any machine, however fast: a run that did
/// all its work in one frame fails as soon as the work is more than twice that bound.
fn assert_bounded_share(longest: f64, busy: f64, step: f64) {
    use safe_lirl::ui::training::TRAIN_BUDGET_S;
    let bound = 2.0 * (TRAIN_BUDGET_S + step);
    assert!(
        longest < bound,
        "longest frame {longest} s of {busy} s, above {bound} s (the 8 ms budget and a step of \
         {step} s, twice)"
    );
    assert!(
        busy > longest,
        "the training ran in one frame: {busy} s (bound {bound} s)"
    );
}

/// The arm trains in the window as `train` trains it (irl-pi and gain-search on the joint
/// error model, the browser's per-frame slices): the job ends with its iterations, its
/// episodes replayed in the scene, and "Run policy" runs the trained law on the arm, beside a
/// ghost of the start law.
#[test]
fn the_arm_trains_in_the_window_and_runs_its_policy() {
    use safe_lirl::ui::training::Runner;
    let arm = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/arm.toml");
    for (kind, iterations) in [(ControllerKind::IrlPi, 1), (ControllerKind::GainSearch, 2)] {
        let s = safe_lirl::scenario::Scenario::from_file(
            std::path::Path::new(arm),
            &["training.search_starts=1".to_string()],
        )
        .expect("the arm scenario");
        let (mut h, _rs) = harness(App::new(s, ControllerKind::Nominal));
        h.run();
        h.state_mut()
            .start_training_in(kind, iterations, Runner::Frames)
            .expect("starts");
        let mut frames = 0;
        while h.state().training().is_some() {
            assert!(frames < 200_000, "{kind:?}: training never ended");
            frames += 1;
            frame(&mut h);
        }
        let summary = h.state().trained_summary().expect("a summary");
        assert_eq!(summary.iterations, iterations, "{kind:?}");
        h.state_mut()
            .run_trained_policy_with_ghost()
            .expect("runs the policy");
        for _ in 0..30 {
            frame(&mut h);
        }
        let app = h.state();
        assert_eq!(app.run.scenario().name, "arm");
        assert!(app.run.sim().step_index > 0 && app.run.ghost().is_some());
        assert_eq!(
            app.run.sim().status,
            safe_lirl::sim::Status::Running,
            "{kind:?}"
        );
    }
}
