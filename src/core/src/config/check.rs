//! A whole scenario's validation: every field and section, the resource bounds and the
//! recorded live edits (data only; the admissible start is `safety::initial_state`).

use super::validate::Validator;
use super::{ControllerKind, EditAction, MAX_PUSH, Scenario, ScenarioError, bounds, err};

/// What a valid scenario must also satisfy for the controller `kind` that runs it: the paper's
/// online critic (`proposed` and its ablations) learns a discounted value (eq. 7, 10), which
/// over a never-ending run is unbounded without a discount, so γ1 = 0 or γ2 = 0 is refused for
/// it; `irl-pi`, `gain-search`, `nominal` and `lit` take γ = 0 (undiscounted, as Vrabie et al.).
pub fn check_controller(s: &Scenario, kind: ControllerKind) -> Result<(), ScenarioError> {
    if kind.is_proposed_family() {
        for (f, g) in [
            ("step1.gamma", s.step1.gamma),
            ("step2.gamma", s.step2.gamma),
        ] {
            if g == 0.0 {
                return Err(err(
                    f,
                    g,
                    &format!(
                        "must be greater than 0 for {kind} (its online critic learns a discounted value, eq. 7); 0 is for irl-pi and gain-search"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// [`check_controller`] for each of `kinds` (a run and its ghost, every controller of a
/// comparison or a render), the first refusal returned.
pub fn check_controllers(
    s: &Scenario,
    kinds: impl IntoIterator<Item = ControllerKind>,
) -> Result<(), ScenarioError> {
    kinds.into_iter().try_for_each(|k| check_controller(s, k))
}

impl Scenario {
    /// Check every field and section (data only: whether the start is admissible for the
    /// controller is `safety::initial_state::check`, which `Scenario::check` adds); the first
    /// problem is returned as a one-line error.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.validate_fields()?;
        self.training.validate(self.tasks.len(), self.dt)?;
        bounds::check(self)?;
        self.check_edits()
    }

    /// The recorded live edits: each one well-formed, in step order, inside the run.
    fn check_edits(&self) -> Result<(), ScenarioError> {
        let mut prev = 0;
        let mut replay = self.clone();
        replay.edits.clear();
        for (i, e) in self.edits.iter().enumerate() {
            let f = format!("edits[{i}]");
            if e.step < prev {
                return Err(err(
                    &format!("{f}.step"),
                    e.step,
                    &format!("edits must be in step order (the previous is at {prev})"),
                ));
            }
            if e.step >= self.steps() {
                return Err(err(
                    &format!("{f}.step"),
                    e.step,
                    &format!("must be inside the run (0..{})", self.steps()),
                ));
            }
            prev = e.step;
            match e.action() {
                Ok(EditAction::Set(key, value)) => replay
                    .set_live(key, value)
                    .map_err(|x| ScenarioError(format!("{f}: {}", x.0)))?,
                Ok(EditAction::SwitchTask(task)) if task < self.tasks.len() => {}
                Ok(EditAction::SwitchTask(task)) => {
                    return Err(err(
                        &format!("{f}.switch_task"),
                        task,
                        &format!("must name a task 0..{}", self.tasks.len()),
                    ));
                }
                Ok(EditAction::Push(d)) => {
                    for (j, x) in d.iter().enumerate() {
                        if !x.is_finite() {
                            return Err(err(&format!("{f}.push[{j}]"), x, "must be finite"));
                        }
                    }
                    let len = d[0].hypot(d[1]);
                    if len > MAX_PUSH {
                        return Err(err(
                            &format!("{f}.push"),
                            format!("[{}, {}]", d[0], d[1]),
                            &format!(
                                "a push is at most {MAX_PUSH} m long (this one is {len:.3} m)"
                            ),
                        ));
                    }
                }
                Err(_) => {
                    return Err(ScenarioError(format!(
                        "field `{f}`: give either `set` and `value`, `switch_task`, or `push`"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Every field on its own (no initial-state or edit checks), in the file's order.
    pub(super) fn validate_fields(&self) -> Result<(), ScenarioError> {
        let mut v = Validator::default();
        v.pos("dt", self.dt);
        v.pos("duration", self.duration);
        v.count("record_every", self.record_every);
        for (i, x) in self.initial_pose.iter().enumerate() {
            v.finite(&format!("initial_pose[{i}]"), *x);
        }
        if let Some(nu) = self.initial_velocity {
            for (i, x) in nu.iter().enumerate() {
                v.finite(&format!("initial_velocity[{i}]"), *x);
            }
        }
        self.plant.validate(&mut v, "plant");
        self.constraints.validate(&mut v);
        if self.tasks.is_empty() {
            v.fail(err("tasks", "[]", "at least one task is needed"));
        }
        for (i, task) in self.tasks.iter().enumerate() {
            task.validate(&mut v, &format!("tasks[{i}]"), self.plant.kind);
        }
        self.schedule
            .validate(&mut v, self.tasks.len(), self.duration);
        self.method.validate(&mut v, self.dt);
        if !self.plant.kind.takes(self.method.error_model) {
            let allowed = match self.plant.kind {
                super::PlantKind::Arm => "must be \"joint\" for plant kind = \"arm\"",
                super::PlantKind::Robot => {
                    "is the arm's; the robot takes \"robot_frame\" or \"look_ahead\""
                }
            };
            let value = format!("\"{}\"", self.method.error_model.name());
            v.fail(err("method.error_model", value, allowed));
        }
        self.step1.validate(&mut v, "step1");
        self.step2.validate(&mut v, "step2");
        self.critic.validate(&mut v, "critic");
        self.actor.validate(&mut v, "actor");
        self.svd.validate(&mut v);
        self.lifelong.validate(&mut v);
        self.bounds.validate(&mut v);
        self.identifier.validate(&mut v);
        self.nominal.validate(&mut v);
        self.lit.validate(&mut v);
        v.finish()
    }
}
