//! Outputs of `safe-lirl train`: `learning.csv` (a row per iteration), `policy.json`,
//! `summary.json`, and the training figures (the learning curve and the evaluation-cost
//! landscape, [`crate::figures::training`], which the window's Learning panel draws too).

use crate::batch::RunOutcome;
use crate::exit::{self, Failure};
use crate::figures::training::TrainingFigures;
use crate::scenario::{ControllerKind, Scenario, ScenarioError};
use crate::sim::Simulation;
use crate::sim::controller::Controller;
use crate::sim::controller::irl_pi::linear::LinearGains;
use crate::sim::controller::irl_pi::{IrlPi, Policy};
use crate::sim::training::landscape::{self, Landscape, LandscapeGrid};
use crate::sim::training::{TrainingResult, TrainingSummary};
use std::path::Path;

fn bad(message: String) -> Failure {
    Failure::BadInput(message)
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v}"))
}

/// `learning.csv`: iteration, task, eval_cost_feedback, nominal_cost_feedback,
/// relative_to_nominal, eval_iae, violations, accepted, p_distance_to_lqr, training_violations,
/// lqr_relative_to_nominal, rejection, eval_cost_step1, nominal_cost_step1,
/// relative_step1_to_nominal (step 1's part of the feedback cost), eval_cost_discounted,
/// nominal_cost_discounted, relative_discounted_to_nominal, eval_cost_discounted_step1 (the
/// discounted objective with the scenario's γ), then relative_to_nominal_task{K} for each
/// trained task when more than one is, step2_accepted when step 2 learns,
/// relative_to_optimum and k_distance_to_optimum with `--optimum`, and for `gain-search`
/// k11 … k23 and k_velocity (the incumbent), train_cost, candidates, not_hurwitz, touched_tube.
pub fn learning_csv(result: &TrainingResult) -> anyhow::Result<Vec<u8>> {
    let tasks: Vec<usize> = result.references.iter().map(|r| r.task).collect();
    let step2 = result.records.iter().any(|r| r.step2_accepted.is_some());
    let optimum = result.references.iter().any(|r| r.optimum.is_some());
    let search = result.records.iter().any(|r| r.search.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "iteration",
        "task",
        "eval_cost_feedback",
        "nominal_cost_feedback",
        "relative_to_nominal",
        "eval_iae",
        "violations",
        "accepted",
        "p_distance_to_lqr",
        "training_violations",
        "lqr_relative_to_nominal",
        "rejection",
        "eval_cost_step1",
        "nominal_cost_step1",
        "relative_step1_to_nominal",
        "eval_cost_discounted",
        "nominal_cost_discounted",
        "relative_discounted_to_nominal",
        "eval_cost_discounted_step1",
    ]
    .map(String::from)
    .to_vec();
    if tasks.len() > 1 {
        header.extend(tasks.iter().map(|k| format!("relative_to_nominal_task{k}")));
    }
    if step2 {
        header.push("step2_accepted".into());
    }
    if optimum {
        header.extend(["relative_to_optimum", "k_distance_to_optimum"].map(String::from));
    }
    if search {
        header.extend(
            [
                "k11",
                "k12",
                "k13",
                "k21",
                "k22",
                "k23",
                "k_velocity",
                "train_cost",
                "candidates",
                "not_hurwitz",
                "touched_tube",
            ]
            .map(String::from),
        );
    }
    w.write_record(&header)?;
    for r in &result.records {
        let lqr = result.reference(r.task).map(|x| x.lqr_relative());
        let mut row = vec![
            r.iteration.to_string(),
            r.task.to_string(),
            format!("{}", r.eval.cost_feedback),
            format!("{}", r.nominal_cost_feedback),
            format!("{}", r.relative_to_nominal),
            format!("{}", r.eval.iae),
            r.eval.violations.to_string(),
            r.accepted.map_or_else(String::new, |a| a.to_string()),
            opt(r.p_distance_to_lqr),
            r.training_violations.to_string(),
            opt(lqr),
            r.rejection.clone().unwrap_or_default(),
            format!("{}", r.eval.cost_feedback_step1),
            format!("{}", r.nominal_cost_step1),
            format!("{}", r.relative_step1_to_nominal),
            format!("{}", r.eval.cost_discounted),
            opt(result.reference(r.task).map(|x| x.nominal.cost_discounted)),
            opt(result
                .reference(r.task)
                .map(|x| r.eval.cost_discounted / x.nominal.cost_discounted - 1.0)),
            format!("{}", r.eval.cost_discounted_step1),
        ];
        if tasks.len() > 1 {
            for k in &tasks {
                let v = r.relative_by_task.iter().find(|(t, _)| t == k).map(|x| x.1);
                row.push(opt(v));
            }
        }
        if step2 {
            row.push(r.step2_accepted.map_or_else(String::new, |a| a.to_string()));
        }
        if optimum {
            row.push(opt(r.relative_to_optimum));
            row.push(opt(r.k_distance_to_optimum));
        }
        if search {
            match &r.search {
                Some(g) => {
                    row.extend(g.gains.to_vec().iter().map(|x| format!("{x}")));
                    row.push(format!("{}", g.train_cost));
                    row.extend(
                        [g.candidates, g.not_hurwitz, g.touched_tube].map(|n| n.to_string()),
                    );
                }
                None => row.extend(std::iter::repeat_n(String::new(), 11)),
            }
        }
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}

/// Write learning.csv, summary.json and (for `irl-pi`) policy.json into `dir`, each whole or
/// not at all ([`crate::output::write_atomic`]); an error names the file.
pub fn write_outputs(
    result: &TrainingResult,
    summary: &TrainingSummary,
    dir: &Path,
) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        crate::output::write_atomic(&path, bytes)
            .with_context(|| format!("writing {}", path.display()))
    };
    write("learning.csv", &learning_csv(result)?)?;
    write(
        "summary.json",
        (serde_json::to_string_pretty(summary)? + "\n").as_bytes(),
    )?;
    if let Some(p) = result.policy() {
        write(
            "policy.json",
            (serde_json::to_string_pretty(p)? + "\n").as_bytes(),
        )?;
    }
    Ok(())
}

/// The console table of a training run on `s` (the robot's task lines name the (v_r, ω_r) its
/// step-1 LQR is linearised at; the arm's joint model has none).
pub fn table(result: &TrainingResult, s: &Scenario) -> String {
    let mut out = String::from(
        "iter task  eval cost  vs nominal   IAE     viol  accepted  ‖P−P_LQR‖/‖P_LQR‖\n",
    );
    for r in &result.records {
        out += &format!(
            "{:>4} {:>4} {:>10.4} {:>+10.1}% {:>7.4} {:>6} {:>9} {:>10}\n",
            r.iteration,
            r.task,
            r.eval.cost_feedback,
            100.0 * r.relative_to_nominal,
            r.eval.iae,
            r.eval.violations + r.training_violations,
            r.accepted.map_or("-".into(), |a| {
                if a {
                    "yes".to_string()
                } else {
                    "no".to_string()
                }
            }),
            r.p_distance_to_lqr
                .map_or("-".into(), |d| format!("{d:.3}")),
        );
    }
    let robot = s.method.error_model != crate::sim::config::ErrorModel::Joint;
    for t in &result.references {
        out += &format!(
            "task {}: nominal {:.4} (IAE {:.4}), LQR {:.4} ({:+.1} %, IAE {:.4}){}\n",
            t.task,
            t.nominal.cost_feedback,
            t.nominal.iae,
            t.lqr.cost_feedback,
            100.0 * t.lqr_relative(),
            t.lqr.iae,
            if robot {
                format!(" at v_r = {:.3}, ω_r = {:.3}", t.v_r, t.omega_r)
            } else {
                " (joint errors: ζ1' = u, the same on every reference)".to_string()
            },
        );
    }
    out
}

/// The evaluation-cost landscape of `s`'s first trained task on `grid`
/// ([`landscape::landscape_with`]), its cells on rayon's pool (one after another in the
/// browser): each cell depends on its gains alone, so it is the same on any thread count.
pub fn compute_landscape(s: &Scenario, grid: &LandscapeGrid) -> Result<Landscape, ScenarioError> {
    let task = s.training.tasks.first().copied().unwrap_or(0);
    landscape::landscape_with(s, task, grid, &|gains| {
        #[cfg(not(target_arch = "wasm32"))]
        {
            use rayon::prelude::*;
            gains
                .par_iter()
                .map(|g| landscape::evaluate_gains(s, task, *g))
                .collect()
        }
        #[cfg(target_arch = "wasm32")]
        {
            gains
                .iter()
                .map(|g| landscape::evaluate_gains(s, task, *g))
                .collect()
        }
    })
}

/// The figures' data of `result`: the tuned law evaluated on the first trained task (one
/// evaluation), `optimum` the law of `--optimum`. None for an error model other than
/// `robot_frame` (the arm's `joint`): the figures draw the robot's nominal family (k1, k2, k3)
/// and its tuned law; `learning.csv` holds the arm's learning curve.
pub fn training_figures(
    result: &TrainingResult,
    s: &Scenario,
    optimum: Option<&LinearGains>,
) -> Option<TrainingFigures> {
    if s.method.error_model != crate::sim::config::ErrorModel::RobotFrame {
        return None;
    }
    let task = s.training.tasks.first().copied().unwrap_or(0);
    let tuned = landscape::evaluate_gains(s, task, landscape::tuned_gains());
    TrainingFigures::of(result, s, &tuned, optimum)
}

/// `landscape.csv`: one row per evaluated law, `part` = tuned (the tuned nominal), scan (the
/// coarse k1 × k2 × k3 scan) or slice (the k2 × k3 grid at the slice's k1), its gains, cost,
/// cost relative to the tuned law's, violations, divergence, largest ‖ζ1‖/κ1 and whether it is
/// safe (no violation, no divergence).
pub fn landscape_csv(l: &Landscape) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "part",
        "k1",
        "k2",
        "k3",
        "k_velocity",
        "eval_cost_feedback",
        "relative_to_tuned",
        "violations",
        "diverged",
        "max_tube_ratio_1",
        "safe",
    ])?;
    let parts = std::iter::once(("tuned", &l.tuned))
        .chain(l.scan.iter().map(|c| ("scan", c)))
        .chain(l.cells.iter().map(|c| ("slice", c)));
    for (part, c) in parts {
        let e = &c.eval;
        w.write_record([
            part.to_string(),
            format!("{}", c.gains[0]),
            format!("{}", c.gains[1]),
            format!("{}", c.gains[2]),
            format!("{}", l.k_velocity),
            format!("{}", e.cost_feedback),
            format!("{}", l.relative(e.cost_feedback)),
            e.violations.to_string(),
            e.diverged.to_string(),
            format!("{}", e.max_tube_ratio_1),
            c.safe().to_string(),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// The console's summary of a landscape computed in `secs` seconds: the grid optimum against
/// the tuned law, and the cells that touched a tube or diverged.
pub fn landscape_line(l: &Landscape, secs: f64) -> String {
    let unsafe_cells = l.cells.iter().chain(&l.scan).filter(|c| !c.safe()).count();
    let t = &l.tuned;
    let best = l.optimum.map_or_else(
        || "no safe cell".to_string(),
        |o| {
            format!(
                "grid optimum (k1, k2, k3) = ({}, {}, {}) costs {:.4}, {:+.2} %",
                o.gains[0],
                o.gains[1],
                o.gains[2],
                o.eval.cost_feedback,
                100.0 * l.relative(o.eval.cost_feedback)
            )
        },
    );
    format!(
        "landscape of task {} at k1 = {} (the best of the k1 scan): {best} vs the tuned nominal ({}, {}, {}) at {:.4}; {} of {} cells touched a tube or diverged; {:.1} s\n",
        l.task,
        l.k1,
        t.gains[0],
        t.gains[1],
        t.gains[2],
        t.eval.cost_feedback,
        unsafe_cells,
        l.cells.len() + l.scan.len(),
        secs
    )
}

/// Write `learning-curve.png` and `.svg` and, with a landscape, `landscape.png`, `.svg` and
/// `.csv` into `dir` (960 × 640 px at 96 dpi); their names. Without a graphics adapter the
/// SVGs are still written and the PNGs' error is the warning returned beside them.
#[cfg(not(target_arch = "wasm32"))]
pub fn write_training_figures(
    f: &TrainingFigures,
    l: Option<&Landscape>,
    dir: &Path,
) -> anyhow::Result<(Vec<String>, Option<String>)> {
    use crate::figures::export::{FigureOptions, FigureWriter, ui_svg};
    use crate::figures::training::{show_landscape, show_learning_curve};
    use anyhow::Context;
    let opts = FigureOptions::default();
    let gpu = crate::render::GpuContext::new_headless();
    let mut warning = None;
    let mut writer = FigureWriter::new(gpu.as_ref().ok(), opts);
    let mut written = Vec::new();
    let mut write = |name: &str, bytes: &[u8]| -> anyhow::Result<()> {
        let path = dir.join(name);
        crate::output::write_atomic(&path, bytes)
            .with_context(|| format!("writing {}", path.display()))?;
        written.push(name.to_string());
        Ok(())
    };
    let curve = |ui: &mut egui::Ui| show_learning_curve(ui, f, l);
    let map = |ui: &mut egui::Ui| {
        if let Some(l) = l {
            show_landscape(ui, f, l);
        }
    };
    /// A figure's file stem and its drawing.
    type Drawn<'a> = (&'a str, &'a dyn Fn(&mut egui::Ui));
    let mut figures: Vec<Drawn> = vec![("learning-curve", &curve)];
    if let Some(l) = l {
        write("landscape.csv", &landscape_csv(l)?)?;
        figures.push(("landscape", &map));
    }
    for (stem, draw) in figures {
        write(&format!("{stem}.svg"), ui_svg(draw, &opts).as_bytes())?;
        match &gpu {
            Ok(_) => write(&format!("{stem}.png"), &writer.png(draw)?)?,
            Err(e) => warning = Some(format!("no PNG figures (SVG written): {e}")),
        }
    }
    Ok((written, warning))
}

/// A `policy.json`'s text as a policy usable on `scenario` (no unknown keys, P1 and P2
/// symmetric positive definite, anchors naming the scenario's tasks): what `run --policy` and
/// the window's Learning panel both load.
pub fn parse_policy(text: &str, scenario: &Scenario) -> Result<Policy, String> {
    let policy: Policy = serde_json::from_str(text).map_err(|e| e.to_string())?;
    policy.check_for(scenario)?;
    Ok(policy)
}

/// A `policy.json` read and checked against the scenario it is to run on.
pub struct LoadedPolicy {
    pub controller: Controller,
    /// `gain-search` for a policy with `gains`, else `irl-pi`.
    pub kind: ControllerKind,
    /// What `summary.json` records of it.
    pub used: crate::output::PolicyUsed,
    /// A one-line warning when the policy was trained on another scenario, or says not which.
    pub warning: Option<String>,
}

/// Read a `policy.json` written by `train` (at most 1 MiB, no unknown keys, P1 and P2
/// symmetric positive definite, anchors naming the scenario's tasks), as the controller it
/// drives. A policy trained on another scenario is run, with a warning.
pub fn load_policy(path: &Path, scenario: &Scenario) -> Result<LoadedPolicy, Failure> {
    let named = |e: String| bad(format!("--policy `{}`: {e}", path.display()));
    let text = crate::scenario::read_bounded(path, "a policy file").map_err(|e| {
        // read_bounded names the path already.
        bad(format!("--policy: {e}"))
    })?;
    let policy = parse_policy(&text, scenario).map_err(named)?;
    if !IrlPi::supports(scenario) {
        return Err(bad(
            "--policy: irl-pi needs method.error_model = robot_frame or joint".into(),
        ));
    }
    let here = crate::sim::controller::irl_pi::PolicyScenario::of(scenario);
    let same = policy.scenario.as_ref().map(|t| *t == here);
    let warning = match (&policy.scenario, same) {
        (Some(t), Some(false)) => Some(format!(
            "warning: --policy `{}` was trained on scenario `{}` (digest {}), not on this one (`{}`, digest {}); running it anyway",
            path.display(),
            t.name,
            &t.digest[..t.digest.len().min(12)],
            here.name,
            &here.digest[..12]
        )),
        (None, _) => Some(format!(
            "warning: --policy `{}` records no scenario (written before policies recorded theirs); running it on `{}` unchecked",
            path.display(),
            here.name
        )),
        _ => None,
    };
    let used = crate::output::PolicyUsed {
        file: path.display().to_string(),
        trained_on: policy.scenario.clone(),
        same_scenario: same,
    };
    let kind = if policy.gains.is_some() {
        ControllerKind::GainSearch
    } else {
        ControllerKind::IrlPi
    };
    let mut c = IrlPi::new(scenario);
    c.set_policy(policy);
    Ok(LoadedPolicy {
        controller: Controller::IrlPi(Box::new(c)),
        kind,
        used,
        warning,
    })
}

/// The checks of `run --policy FILE` before anything is written: the controller is `irl-pi`
/// (`gain-search` for a policy with `gains`) and the file a usable policy for `scenario`.
pub fn prepare_policy(
    scenario: &Scenario,
    kind: Option<ControllerKind>,
    path: &Path,
) -> Result<LoadedPolicy, Failure> {
    let loaded = load_policy(path, scenario)?;
    if let Some(kind) = kind
        && kind != loaded.kind
    {
        return Err(bad(format!(
            "--policy with --controller {kind}: the policy in `{}` runs {}",
            path.display(),
            loaded.kind
        )));
    }
    Ok(loaded)
}

/// `run --policy FILE`: the trained `irl-pi` or `gain-search` policy over the scenario, outputs as `run`'s,
/// with the policy recorded in `summary.json`.
pub fn run_policy(
    scenario: &Scenario,
    policy: LoadedPolicy,
    out: &Path,
) -> Result<RunOutcome, Failure> {
    let mut sim = Simulation::new(scenario, policy.kind);
    sim.replace_controller(policy.controller);
    let (sim, summary) = crate::batch::run_streaming_with(sim, out, Some(policy.used))?;
    let code = exit::runs_code([&sim]);
    Ok(RunOutcome { summary, code })
}
