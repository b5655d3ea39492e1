//! Lessons: a preset (scenario, controller, ghost, speed, visible panels) with a few lines of
//! text (what to do, what to watch) and a check the simulator evaluates live, whose feedback
//! says when the moment came ("the ghost left the tube at t = 14.13 s"). A lesson is a TOML
//! file beside the scenarios (`assets/lessons/*.toml` are the built-ins), validated like a
//! scenario: an unknown or bad field is one line naming it.
//!
//! Rooms: this file (the format, its validation, the built-ins), [`check`] (evaluating a check
//! against the running simulations), [`learning`] (a preset's training and the LQR at the live
//! γ1, for the lessons where learning changes behaviour).

pub mod check;
pub mod learning;
pub mod numbers;

use crate::scenario::{self, ControllerKind, LIVE_TUNABLES, Scenario, ScenarioError};
use serde::Deserialize;

pub use check::{Check, Fired, Learned, RunChoice};

/// The built-in lessons, in teaching order: file name and TOML text.
pub const BUILTINS: [(&str, &str); 10] = [
    ("1-tube", include_str!("../../assets/lessons/1-tube.toml")),
    (
        "2-no-barrier",
        include_str!("../../assets/lessons/2-no-barrier.toml"),
    ),
    (
        "3-lambda",
        include_str!("../../assets/lessons/3-lambda.toml"),
    ),
    (
        "4-critic",
        include_str!("../../assets/lessons/4-critic.toml"),
    ),
    (
        "5-forgetting",
        include_str!("../../assets/lessons/5-forgetting.toml"),
    ),
    ("6-lit", include_str!("../../assets/lessons/6-lit.toml")),
    (
        "7-hand-tuning",
        include_str!("../../assets/lessons/7-hand-tuning.toml"),
    ),
    (
        "8-forgetting-seen",
        include_str!("../../assets/lessons/8-forgetting-seen.toml"),
    ),
    (
        "9-optimal",
        include_str!("../../assets/lessons/9-optimal.toml"),
    ),
    ("10-arm", include_str!("../../assets/lessons/10-arm.toml")),
];

/// A panel of the window a lesson may open (the others are folded).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Panel {
    /// The Run panel (play, speed, controller, ghost, scenario picker).
    Run,
    /// Margins, violations and the control parts.
    Readouts,
    /// "Safe under learning": learned ω against the nominal feedback.
    Safety,
    /// The live tuning sliders (λ, γ, rates, tubes).
    Tuning,
    /// Task switches, schedule and anchors.
    Tasks,
    /// The critic's value V̂ over the error plane.
    Value,
    /// Each critic's distance to its stored task anchors over time.
    Anchors,
    /// Training (irl-pi, gain-search), the LQR at the live γ1 and the lesson's training.
    Learning,
}

impl Panel {
    /// Every panel, in the order the window stacks them.
    pub const ALL: [Panel; 8] = [
        Panel::Run,
        Panel::Readouts,
        Panel::Safety,
        Panel::Tuning,
        Panel::Tasks,
        Panel::Value,
        Panel::Anchors,
        Panel::Learning,
    ];
}

/// What a lesson starts from.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// A built-in scenario name or a scenario file.
    pub scenario: String,
    /// `--set KEY=VALUE` overrides on it.
    #[serde(default)]
    pub set: Vec<String>,
    /// The main run's controller.
    pub controller: ControllerKind,
    /// A second controller beside it, drawn as the ghost.
    #[serde(default)]
    pub ghost: Option<ControllerKind>,
    /// Simulated seconds per wall second.
    #[serde(default = "one")]
    pub speed: f64,
    /// The panels shown open (the rest folded).
    #[serde(default)]
    pub panels: Vec<Panel>,
    /// What the main run's `irl-pi` runs from t = 0 instead of policy 0 (the nominal law).
    #[serde(default)]
    pub policy: Option<StartPolicy>,
    /// A training the lesson runs (the Lesson panel's Train), whose policy then runs.
    #[serde(default)]
    pub train: Option<TrainPreset>,
}

/// A policy the main run starts with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartPolicy {
    /// The discounted step-1 LQR at the scenario's γ1 (what `irl-pi` converges to, METHOD.md 1.11).
    Lqr,
}

/// `[preset.train]`: `safe-lirl train --controller C --iterations N` on the preset scenario and
/// seed (TRAINING.md); the trained policy then runs as the main run from t = 0.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainPreset {
    /// `irl-pi` or `gain-search` (the main run's controller).
    pub controller: ControllerKind,
    /// Iterations per trained task (1 to [`MAX_LESSON_ITERATIONS`]).
    pub iterations: usize,
    /// Train again with `training.ewc_lambda = 0` (no Fisher prior) and run that policy as the
    /// ghost (preset.ghost the same controller).
    #[serde(default)]
    pub ghost_without_prior: bool,
}

/// At most this many iterations per task in a lesson's training (a lesson's training is short).
pub const MAX_LESSON_ITERATIONS: usize = 60;

fn one() -> f64 {
    1.0
}

/// A lesson file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lesson {
    /// A short title.
    pub title: String,
    /// One line for `safe-lirl lessons`.
    pub summary: String,
    /// What to do (a few plain lines).
    #[serde(rename = "do")]
    pub todo: String,
    /// What to watch.
    pub watch: String,
    pub preset: Preset,
    /// Evaluated live; its message is the feedback when it fires.
    pub check: Check,
}

fn field(field: &str, value: impl std::fmt::Display, allowed: &str) -> ScenarioError {
    ScenarioError(format!("lesson field `{field}` = {value}: {allowed}"))
}

impl Lesson {
    /// Parse and validate a lesson's TOML text (its preset scenario must load too).
    pub fn from_toml_str(text: &str) -> Result<Lesson, ScenarioError> {
        Lesson::parse(text, None)
    }

    /// Parse; a relative preset scenario file is taken relative to `dir` (the lesson file's
    /// folder) when that file exists there.
    fn parse(text: &str, dir: Option<&std::path::Path>) -> Result<Lesson, ScenarioError> {
        let doc: toml::Table = text.parse::<toml::Table>().map_err(|e| {
            ScenarioError(format!(
                "malformed lesson TOML: {}",
                scenario::toml_reason(text, &e)
            ))
        })?;
        let mut lesson: Lesson = serde_path_to_error::deserialize(toml::Value::Table(doc))
            .map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner().to_string();
                let inner = inner.lines().next().unwrap_or("").trim().to_string();
                if path == "." || path.is_empty() {
                    ScenarioError(format!("lesson: {inner}"))
                } else {
                    ScenarioError(format!("lesson field `{path}`: {inner}"))
                }
            })?;
        let named = std::path::Path::new(&lesson.preset.scenario);
        let beside = dir
            .filter(|_| scenario::builtin(&lesson.preset.scenario).is_none() && named.is_relative())
            .map(|d| d.join(named))
            .filter(|p| p.is_file());
        if let Some(p) = beside {
            lesson.preset.scenario = p.display().to_string();
        }
        lesson.validate()?;
        Ok(lesson)
    }

    /// Read a lesson file (at most 1 MiB, like a scenario file).
    pub fn from_file(path: &std::path::Path) -> Result<Lesson, ScenarioError> {
        let text = scenario::read_bounded(path, "a lesson file")
            .map_err(|e| ScenarioError(format!("lesson: {e}")))?;
        Lesson::parse(&text, path.parent())
    }

    /// The preset's scenario, validated (an error names the lesson's field).
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        scenario::load(&self.preset.scenario, &self.preset.set)
            .map_err(|e| ScenarioError(format!("lesson field `preset`: {e}")))
    }

    /// Every field beyond its type, first problem first.
    fn validate(&self) -> Result<(), ScenarioError> {
        for (name, text) in [
            ("title", &self.title),
            ("summary", &self.summary),
            ("do", &self.todo),
            ("watch", &self.watch),
        ] {
            if text.trim().is_empty() {
                return Err(field(name, "\"\"", "must not be empty"));
            }
        }
        if self.summary.lines().count() > 1 {
            return Err(field("summary", "(several lines)", "must be one line"));
        }
        let (lo, hi) = crate::clock::SPEED_RANGE;
        if !(lo..=hi).contains(&self.preset.speed) {
            return Err(field(
                "preset.speed",
                self.preset.speed,
                &format!("must be {lo} to {hi}"),
            ));
        }
        let s = self.scenario()?;
        self.validate_learning(&s)?;
        let has_ghost = self.preset.ghost.is_some();
        match &self.check {
            Check::Violation { run, .. } | Check::Margin { run, .. }
                if *run == RunChoice::Ghost && !has_ghost =>
            {
                return Err(field(
                    "check.run",
                    "\"ghost\"",
                    "the preset has no ghost (set preset.ghost)",
                ));
            }
            Check::Margin { threshold, .. } if !(*threshold > 0.0 && *threshold <= 2.0) => {
                return Err(field("check.threshold", threshold, "must be in (0, 2]"));
            }
            Check::Edit { key, .. } if !LIVE_TUNABLES.iter().any(|t| t.key == key) => {
                return Err(field(
                    "check.key",
                    format!("\"{key}\""),
                    "must be a live-tunable key (the tuning panel's)",
                ));
            }
            Check::Time { at, .. } if !(*at > 0.0 && *at <= s.duration) => {
                return Err(field(
                    "check.at",
                    at,
                    &format!("must be in (0, {}] (the preset's duration)", s.duration),
                ));
            }
            Check::TrainingDone { .. } if self.preset.train.is_none() => {
                return Err(field(
                    "check.kind",
                    "\"training_done\"",
                    "the preset trains nothing (add [preset.train])",
                ));
            }
            _ => {}
        }
        check::validate_message(
            self.check.message(),
            has_ghost,
            self.preset.train.is_some(),
            self.preset
                .train
                .as_ref()
                .is_some_and(|t| t.ghost_without_prior),
        )
    }

    /// `preset.policy` and `[preset.train]` beyond their types.
    fn validate_learning(&self, s: &Scenario) -> Result<(), ScenarioError> {
        let p = &self.preset;
        if p.policy == Some(StartPolicy::Lqr) && p.controller != ControllerKind::IrlPi {
            return Err(field(
                "preset.policy",
                "\"lqr\"",
                &format!(
                    "runs on irl-pi (preset.controller is {})",
                    p.controller.name()
                ),
            ));
        }
        let Some(t) = &p.train else {
            return Ok(());
        };
        if !matches!(
            t.controller,
            ControllerKind::IrlPi | ControllerKind::GainSearch
        ) {
            return Err(field(
                "preset.train.controller",
                format!("\"{}\"", t.controller.name()),
                "must be irl-pi or gain-search",
            ));
        }
        if !(1..=MAX_LESSON_ITERATIONS).contains(&t.iterations) {
            return Err(field(
                "preset.train.iterations",
                t.iterations,
                &format!("must be 1 to {MAX_LESSON_ITERATIONS}"),
            ));
        }
        if p.controller != t.controller {
            return Err(field(
                "preset.controller",
                format!("\"{}\"", p.controller.name()),
                &format!(
                    "must be the trained controller, preset.train.controller = \"{}\"",
                    t.controller.name()
                ),
            ));
        }
        if p.policy.is_some() {
            return Err(field(
                "preset.policy",
                "\"lqr\"",
                "a trained preset runs its trained policy (drop preset.policy)",
            ));
        }
        if t.ghost_without_prior && p.ghost != Some(t.controller) {
            return Err(field(
                "preset.train.ghost_without_prior",
                "true",
                &format!(
                    "the ghost runs the policy trained without the prior: set preset.ghost = \"{}\"",
                    t.controller.name()
                ),
            ));
        }
        crate::sim::config::check_controller(s, t.controller)
            .map_err(|e| ScenarioError(format!("lesson field `preset.train`: {e}")))?;
        let budget = match t.controller {
            ControllerKind::GainSearch => crate::sim::training::gain_search::check_budget,
            _ => crate::sim::training::check_budget,
        };
        let starts = match t.controller {
            ControllerKind::GainSearch => crate::sim::training::check_eval_starts,
            _ => crate::sim::training::check_starts,
        };
        budget(s, t.iterations)
            .and_then(|()| starts(s))
            .map_err(|e| ScenarioError(format!("lesson field `preset.train`: {e}")))
    }
}

/// A lesson by number (1-based, built-in) or a lesson file's path.
pub fn load(number_or_path: &str) -> Result<Lesson, ScenarioError> {
    if let Ok(n) = number_or_path.parse::<usize>() {
        return builtin(n);
    }
    if let Some((_, text)) = BUILTINS.iter().find(|(name, _)| *name == number_or_path) {
        return Lesson::from_toml_str(text);
    }
    Lesson::from_file(std::path::Path::new(number_or_path))
}

/// A browser link's lesson: `#lesson=N` or `#lesson=NAME` (a built-in's file name, e.g.
/// `2-no-barrier`), with its number; None when the fragment names no lesson.
pub fn from_fragment(fragment: &str) -> Option<Result<(Lesson, Option<usize>), ScenarioError>> {
    let fragment = fragment.strip_prefix('#').unwrap_or(fragment);
    let parts: Vec<&str> = fragment.split('&').filter(|p| !p.is_empty()).collect();
    let value = parts.iter().find_map(|p| p.strip_prefix("lesson="))?;
    let value = percent_encoding::percent_decode_str(value)
        .decode_utf8_lossy()
        .into_owned();
    if parts.len() > 1 {
        return Some(Err(ScenarioError(format!(
            "link: `lesson={value}` takes nothing else (the lesson sets the scenario)"
        ))));
    }
    let number = value.parse::<usize>().ok().or_else(|| {
        BUILTINS
            .iter()
            .position(|(name, _)| *name == value)
            .map(|i| i + 1)
    });
    Some(match number.filter(|n| (1..=BUILTINS.len()).contains(n)) {
        Some(n) => builtin(n).map(|l| (l, Some(n))),
        None => Err(ScenarioError(format!(
            "link: lesson `{value}`: must be 1 to {} or one of {}",
            BUILTINS.len(),
            BUILTINS.map(|(n, _)| n).join(", ")
        ))),
    })
}

/// Built-in lesson `n` (1-based).
pub fn builtin(n: usize) -> Result<Lesson, ScenarioError> {
    match n.checked_sub(1).and_then(|i| BUILTINS.get(i)) {
        Some((_, text)) => Lesson::from_toml_str(text),
        None => Err(ScenarioError(format!(
            "lesson `{n}`: must be 1 to {} or a lesson file",
            BUILTINS.len()
        ))),
    }
}

/// Every built-in lesson, parsed (they are tested to parse).
pub fn builtins() -> Vec<Lesson> {
    BUILTINS
        .iter()
        .filter_map(|(_, text)| Lesson::from_toml_str(text).ok())
        .collect()
}

/// The `safe-lirl lessons` listing: number, title and one line each.
pub fn listing() -> String {
    let mut out = String::new();
    for (i, l) in builtins().iter().enumerate() {
        out.push_str(&format!("{}. {} — {}\n", i + 1, l.title, l.summary));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_lesson_parses_and_loads_its_preset() {
        for (name, text) in BUILTINS {
            let l = Lesson::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            l.scenario().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert_eq!(builtins().len(), 10);
        assert_eq!(listing().lines().count(), 10);
        assert!(listing().starts_with("1. "));
    }

    #[test]
    fn a_bad_field_is_one_line_naming_it() {
        let good = BUILTINS[1].1;
        for (from, to, needle) in [
            ("speed = ", "sped = ", "sped"),
            (
                "ghost = \"no-barrier\"",
                "ghost = \"magic\"",
                "preset.ghost",
            ),
            ("kind = \"violation\"", "kind = \"explode\"", "check"),
            ("run = \"ghost\"", "run = \"both\"", "check"),
            ("scenario = \"paper\"", "scenario = \"nope.toml\"", "preset"),
            ("bounds.enabled=false", "step1.lambda=-1", "step1.lambda"),
            ("{t}", "{when}", "{when}"),
            ("title = ", "titel = ", "titel"),
        ] {
            assert!(good.contains(from), "{from}");
            let bad = good.replacen(from, to, 1);
            let e = Lesson::from_toml_str(&bad).unwrap_err().to_string();
            assert!(
                e.contains(needle) && e.lines().count() == 1,
                "{from} → {to}: {e}"
            );
        }
        let no_ghost = good.replacen("ghost = \"no-barrier\"\n", "", 1);
        let e = Lesson::from_toml_str(&no_ghost).unwrap_err().to_string();
        assert!(e.contains("check.run"), "{e}");
        assert!(load("11").unwrap_err().to_string().contains("1 to 10"));
        // A lesson file's relative preset scenario is found beside it.
        let dir = std::env::temp_dir().join(format!("safe-lirl-lesson-dir-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("mine.toml"), crate::scenario::FORGETTING_TOML).unwrap();
        let text = good.replacen("scenario = \"paper\"", "scenario = \"mine.toml\"", 1);
        std::fs::write(dir.join("lesson.toml"), text).unwrap();
        let l = Lesson::from_file(&dir.join("lesson.toml")).unwrap();
        assert_eq!(l.scenario().unwrap().name, "forgetting");
        let _ = std::fs::remove_dir_all(&dir);
        let (l, n) = from_fragment("#lesson=2").unwrap().unwrap();
        assert_eq!((l.title.as_str(), n), ("Without the barrier", Some(2)));
        assert_eq!(
            from_fragment("lesson=5-forgetting").unwrap().unwrap().1,
            Some(5)
        );
        assert!(from_fragment("#scenario=paper&seed=3").is_none());
        for bad in [
            "#lesson=0",
            "#lesson=11",
            "#lesson=nope",
            "#lesson=2&seed=3",
        ] {
            let e = from_fragment(bad).unwrap().unwrap_err().0;
            assert!(
                e.starts_with("link: ") && e.lines().count() == 1,
                "{bad}: {e}"
            );
        }
        assert_eq!(load("2").unwrap(), load("2-no-barrier").unwrap());
    }

    /// One line naming each needle.
    fn one_line_with(e: &str, needles: &[&str]) {
        assert!(!e.contains('\n'), "not one line: {e}");
        for n in needles {
            assert!(e.contains(n), "`{n}` not in: {e}");
        }
    }

    #[test]
    fn a_lesson_file_is_bounded_like_a_scenario_file_and_keeps_its_toml_reason() {
        let dir = std::env::temp_dir().join(format!("safe-lirl-lesson-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        // 2 MiB of comments before a valid lesson: refused by size, not read whole.
        let path = dir.join("big.toml");
        let text = "# padding\n".repeat(210_000) + BUILTINS[0].1;
        std::fs::write(&path, &text).expect("write");
        let e = load(path.to_str().expect("utf-8")).unwrap_err().to_string();
        one_line_with(&e, &["big.toml", "1 MiB", "lesson"]);
        if std::path::Path::new("/dev/zero").exists() {
            let e = load("/dev/zero").unwrap_err().to_string();
            one_line_with(&e, &["/dev/zero", "1 MiB"]);
        }
        let _ = std::fs::remove_dir_all(&dir);
        // A duplicate key says so, with where.
        let dup = format!("title = \"x\"\n{}", BUILTINS[0].1);
        let e = Lesson::from_toml_str(&dup).unwrap_err().to_string();
        one_line_with(&e, &["malformed lesson TOML", "line", "duplicate key"]);
    }
}
