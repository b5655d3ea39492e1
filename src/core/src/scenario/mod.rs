//! Scenario files and users: the built-in scenarios, TOML loading (unknown keys are errors),
//! dotted `--set KEY=VALUE` overrides. The configuration types themselves, and their
//! validation, live in the simulation core ([`crate::config`]); they are re-exported here
//! so callers name one module.

#[cfg(test)]
mod limits;
mod load;
mod set;
#[cfg(test)]
mod tests;

pub use crate::config::*;
pub use load::{MAX_SCENARIO_BYTES, read_bounded, toml_reason};
pub use set::apply_set;

/// The built-in default scenario (`assets/scenarios/paper.toml`).
pub const PAPER_TOML: &str = include_str!("../../../../assets/scenarios/paper.toml");
/// Every choice exactly as the paper prints it (`assets/scenarios/paper-literal.toml`).
pub const PAPER_LITERAL_TOML: &str =
    include_str!("../../../../assets/scenarios/paper-literal.toml");
/// Tasks that differ in what must be learned (`assets/scenarios/forgetting.toml`).
pub const FORGETTING_TOML: &str = include_str!("../../../../assets/scenarios/forgetting.toml");

/// Two tasks whose step-1 optimum differs (`assets/scenarios/reverse-turn.toml`, TRAINING.md).
pub const REVERSE_TURN_TOML: &str = include_str!("../../../../assets/scenarios/reverse-turn.toml");

/// The two-link planar arm through the same method (`assets/scenarios/arm.toml`, issue 23).
pub const ARM_TOML: &str = include_str!("../../../../assets/scenarios/arm.toml");

/// Every built-in scenario: its name and its TOML text (the one list).
pub const BUILTINS: [(&str, &str); 5] = [
    ("paper", PAPER_TOML),
    ("paper-literal", PAPER_LITERAL_TOML),
    ("forgetting", FORGETTING_TOML),
    ("reverse-turn", REVERSE_TURN_TOML),
    ("arm", ARM_TOML),
];

/// The names of the built-in scenarios, from [`BUILTINS`].
pub const BUILTIN_NAMES: [&str; BUILTINS.len()] = {
    let mut names = [""; BUILTINS.len()];
    let mut i = 0;
    while i < BUILTINS.len() {
        names[i] = BUILTINS[i].0;
        i += 1;
    }
    names
};

/// The TOML text of a built-in scenario by name.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTINS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// A built-in scenario by name, or else a scenario file by path, with `--set` overrides.
pub fn load(name_or_path: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
    match builtin(name_or_path) {
        Some(text) => Scenario::from_toml_str(text, sets),
        None => Scenario::from_file(std::path::Path::new(name_or_path), sets),
    }
}
