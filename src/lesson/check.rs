//! A lesson's check, evaluated against the running simulations (the main run and its ghost):
//! when its moment comes it fires once with the time and its message, the placeholders filled
//! from the runs' state and, for the lessons where learning changes behaviour, from the
//! lesson's training and the LQR at the live γ1 ([`super::learning`]).

use super::numbers::{LqrNow, Trained};
use crate::scenario::{EditAction, ScenarioError};
use crate::sim::Simulation;
use serde::Deserialize;

/// Which run a check watches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunChoice {
    #[default]
    Main,
    Ghost,
}

/// What a lesson waits for.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Check {
    /// The run left a tube (‖ζ1‖ ≥ κ1 or ‖ζ2‖ ≥ κ2, eq. 3): the first violating step.
    Violation {
        #[serde(default)]
        run: RunChoice,
        message: String,
    },
    /// ‖ζ1‖/κ1 reached `threshold` (1 is the tube wall).
    Margin {
        threshold: f64,
        #[serde(default)]
        run: RunChoice,
        message: String,
    },
    /// The reference switched task (scheduled or by hand).
    TaskSwitch { message: String },
    /// The user changed a live-tunable `key` (a slider).
    Edit { key: String, message: String },
    /// Simulated time reached `at` (s).
    Time { at: f64, message: String },
    /// The preset's training (`[preset.train]`) finished and its policy runs.
    TrainingDone { message: String },
}

/// What learning adds to a check's inputs: the lesson's training once done (and its policy
/// running), and the LQR at the live γ1 when the message shows it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Learned<'a> {
    pub trained: Option<&'a Trained>,
    pub lqr: Option<&'a LqrNow>,
}

/// A check that fired: when, and its message with the placeholders filled.
#[derive(Clone, Debug, PartialEq)]
pub struct Fired {
    pub t: f64,
    pub text: String,
}

/// The placeholders a message may use and what each is.
pub const PLACEHOLDERS: [(&str, &str); 21] = [
    ("t", "the time the check fired (s)"),
    ("value", "the edited value (edit checks)"),
    ("ratio", "‖ζ1‖/κ1 of the watched run now"),
    ("max_ratio", "the largest ‖ζ1‖/κ1 of the main run so far"),
    ("iae", "the main run's IAE (m·s)"),
    ("cost", "the main run's feedback cost"),
    ("violations", "the main run's violating steps"),
    (
        "anchor",
        "the main run's critic distance to the task-1 anchor",
    ),
    ("ghost_iae", "the ghost's IAE (m·s)"),
    ("ghost_cost", "the ghost's feedback cost"),
    ("ghost_violations", "the ghost's violating steps"),
    (
        "ghost_anchor",
        "the ghost's critic distance to the task-1 anchor",
    ),
    (
        "relative_cost",
        "the trained law's evaluation cost over the tuned law's (preset.train)",
    ),
    (
        "start_relative",
        "the start law's evaluation cost over the tuned law's (preset.train)",
    ),
    (
        "iterations",
        "the training's iterations per task (preset.train)",
    ),
    (
        "forgetting_with",
        "task 1's forgetting with the prior (preset.train.ghost_without_prior)",
    ),
    (
        "forgetting_without",
        "task 1's forgetting without it (preset.train.ghost_without_prior)",
    ),
    (
        "lqr_relative",
        "the discounted step-1 LQR's evaluation cost at the live γ1 over the tuned law's",
    ),
    ("lqr_k", "the LQR's gain K at the live γ1"),
    ("tuned_k", "the tuned law's gain K"),
    ("gamma", "the live γ1 (1/s)"),
];

/// Placeholders that need `[preset.train]`.
const TRAINING_PLACEHOLDERS: [&str; 5] = [
    "relative_cost",
    "start_relative",
    "iterations",
    "forgetting_with",
    "forgetting_without",
];

/// Placeholders filled from the LQR at the live γ1 (computed only for a message that has one).
pub const LQR_PLACEHOLDERS: [&str; 4] = ["lqr_relative", "lqr_k", "tuned_k", "gamma"];

impl Check {
    /// The feedback text (with placeholders).
    pub fn message(&self) -> &str {
        match self {
            Check::Violation { message, .. }
            | Check::Margin { message, .. }
            | Check::TaskSwitch { message }
            | Check::Edit { message, .. }
            | Check::Time { message, .. }
            | Check::TrainingDone { message } => message,
        }
    }

    /// A short description of what it waits for (shown before it fires).
    pub fn describe(&self) -> String {
        let who = |r: &RunChoice| match r {
            RunChoice::Main => "the robot",
            RunChoice::Ghost => "the ghost",
        };
        match self {
            Check::Violation { run, .. } => format!("waiting for {} to leave a tube", who(run)),
            Check::Margin { threshold, run, .. } => {
                format!("waiting for ‖ζ1‖/κ1 of {} to reach {threshold}", who(run))
            }
            Check::TaskSwitch { .. } => "waiting for a task switch".into(),
            Check::Edit { key, .. } => format!("waiting for you to change {key}"),
            Check::Time { at, .. } => format!("waiting for t = {at} s"),
            Check::TrainingDone { .. } => "waiting for the training (press Train)".into(),
        }
    }

    /// Whether the moment has come, and the feedback if so.
    pub fn evaluate(
        &self,
        main: &Simulation,
        ghost: Option<&Simulation>,
        learned: Learned,
    ) -> Option<Fired> {
        let pick = |r: &RunChoice| match r {
            RunChoice::Main => Some(main),
            RunChoice::Ghost => ghost,
        };
        let (t, value, watched) = match self {
            Check::Violation { run, .. } => {
                let sim = pick(run)?;
                (sim.metrics.whole.totals.first_violation_time_s?, None, sim)
            }
            Check::Margin { threshold, run, .. } => {
                let sim = pick(run)?;
                if sim.metrics.whole.totals.max_tube_ratio_1 < *threshold {
                    return None;
                }
                // The first recorded sample at the threshold, else now.
                let t = sim
                    .trace
                    .samples
                    .iter()
                    .find(|s| s.kappa1 > 0.0 && s.z1_norm / s.kappa1 >= *threshold)
                    .map_or(sim.last.t, |s| s.t);
                (t, None, sim)
            }
            Check::TaskSwitch { .. } => (*main.trace.task_switches.first()?, None, main),
            Check::Edit { key, .. } => {
                let (step, v) = main.edits.iter().find_map(|e| match e.action() {
                    Ok(EditAction::Set(k, v)) if k == key => Some((e.step, v)),
                    _ => None,
                })?;
                (step as f64 * main.scenario.dt, Some(v), main)
            }
            Check::Time { at, .. } => {
                let t = main.time();
                if t + 0.5 * main.scenario.dt < *at {
                    return None;
                }
                (t, None, main)
            }
            Check::TrainingDone { .. } => {
                learned.trained?;
                (main.time(), None, main)
            }
        };
        Some(Fired {
            t,
            text: fill(self.message(), t, value, watched, main, ghost, learned),
        })
    }
}

/// ‖ζ1‖/κ1 of a run's last step.
fn ratio(sim: &Simulation) -> f64 {
    let z: f64 = sim.last.command.step1.z().iter().map(|x| x * x).sum();
    if sim.last.kappa1 > 0.0 {
        z.sqrt() / sim.last.kappa1
    } else {
        0.0
    }
}

fn fill(
    message: &str,
    t: f64,
    value: Option<f64>,
    watched: &Simulation,
    main: &Simulation,
    ghost: Option<&Simulation>,
    learned: Learned,
) -> String {
    let anchor = |s: &Simulation| {
        s.controller
            .anchor_distance(0)
            .map_or("— (no anchor yet)".to_string(), |d| format!("{d:.3}"))
    };
    let mut out = message.to_string();
    let mut put = |name: &str, v: String| {
        out = out.replace(&format!("{{{name}}}"), &v);
    };
    put("t", format!("{t:.2}"));
    put("value", value.map_or("—".into(), |v| format!("{v:.3}")));
    put("ratio", format!("{:.2}", ratio(watched)));
    let m = &main.metrics.whole;
    put("max_ratio", format!("{:.2}", m.totals.max_tube_ratio_1));
    put("iae", format!("{:.3}", m.totals.iae));
    put("cost", format!("{:.3}", m.totals.cumulative_cost_feedback));
    put("violations", m.totals.violations.to_string());
    put("anchor", anchor(main));
    if let Some(g) = ghost {
        let gm = &g.metrics.whole;
        put("ghost_iae", format!("{:.3}", gm.totals.iae));
        put(
            "ghost_cost",
            format!("{:.3}", gm.totals.cumulative_cost_feedback),
        );
        put("ghost_violations", gm.totals.violations.to_string());
        put("ghost_anchor", anchor(g));
    }
    let percent = |x: Option<f64>| x.map_or("—".into(), |x| format!("{:+.1} %", 100.0 * x));
    let gains = |k: &[[f64; 3]; 2]| {
        let row = |r: &[f64; 3]| format!("[{:.2}, {:.2}, {:.2}]", r[0], r[1], r[2]);
        format!("[{}, {}]", row(&k[0]), row(&k[1]))
    };
    if let Some(tr) = learned.trained {
        put("relative_cost", percent(Some(tr.relative_cost)));
        put("start_relative", percent(Some(tr.start_relative)));
        put("iterations", tr.iterations.to_string());
        put("forgetting_with", percent(tr.forgetting_with));
        put("forgetting_without", percent(tr.forgetting_without));
    }
    if let Some(l) = learned.lqr {
        put("lqr_relative", percent(Some(l.relative())));
        put("lqr_k", gains(&l.k));
        put("tuned_k", gains(&l.tuned_k));
        put("gamma", format!("{:.3}", l.gamma));
    }
    out
}

/// Whether `message` shows the LQR at the live γ1 (so it must be computed before filling).
pub fn shows_lqr(message: &str) -> bool {
    LQR_PLACEHOLDERS
        .iter()
        .any(|p| message.contains(&format!("{{{p}}}")))
}

/// Every `{name}` in `message` is a known placeholder (the ghost's only with a ghost, the
/// training's only with `[preset.train]`, the forgetting ones only with its
/// `ghost_without_prior`): `has_training` says the lesson has `[preset.train]`,
/// `without_prior` that it also trains without the prior for the ghost.
pub fn validate_message(
    message: &str,
    has_ghost: bool,
    has_training: bool,
    without_prior: bool,
) -> Result<(), ScenarioError> {
    if message.trim().is_empty() {
        return Err(ScenarioError(
            "lesson field `check.message` = \"\": must not be empty".into(),
        ));
    }
    let mut rest = message;
    while let Some(open) = rest.find('{') {
        let after = &rest[open + 1..];
        let Some(close) = after.find('}') else {
            return Err(ScenarioError(
                "lesson field `check.message`: a `{` without its `}`".into(),
            ));
        };
        let name = &after[..close];
        let known = PLACEHOLDERS.iter().any(|(p, _)| *p == name);
        if !known || (name.starts_with("ghost_") && !has_ghost) {
            let names: Vec<String> = PLACEHOLDERS
                .iter()
                .map(|(p, _)| format!("{{{p}}}"))
                .collect();
            return Err(ScenarioError(format!(
                "lesson field `check.message`: placeholder `{{{name}}}` is not one of {}{}",
                names.join(", "),
                if known {
                    " (the ghost's need preset.ghost)"
                } else {
                    ""
                }
            )));
        }
        let needs = if TRAINING_PLACEHOLDERS.contains(&name) && !has_training {
            Some("preset.train")
        } else if name.starts_with("forgetting_") && !without_prior {
            Some("preset.train.ghost_without_prior = true")
        } else {
            None
        };
        if let Some(needs) = needs {
            return Err(ScenarioError(format!(
                "lesson field `check.message`: placeholder `{{{name}}}` needs {needs}"
            )));
        }
        rest = &after[close + 1..];
    }
    Ok(())
}
