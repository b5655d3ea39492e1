//! Reading and writing scenario TOML: parse, apply overrides, deserialize with the failing
//! field's path, validate.

use super::{PAPER_TOML, Scenario, ScenarioError, apply_set};
use std::io::Read;

/// A scenario file is at most this many bytes (1 MiB; the built-ins are about 10 KB).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Read a text file the user names (a scenario, lesson, policy or `sweep.json`; `what` says
/// which in the message): at most [`MAX_SCENARIO_BYTES`], refused past that before it is read
/// whole — at most that many bytes and one more are read, so a device such as `/dev/zero`,
/// whose metadata has no length, is refused too. The error is one line naming the path.
pub fn read_bounded(path: &std::path::Path, what: &str) -> Result<String, String> {
    let cannot = |e: std::io::Error| format!("cannot read `{}`: {e}", path.display());
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(format!(
            "`{}`: more than {MAX_SCENARIO_BYTES} bytes; {what} is at most 1 MiB",
            path.display()
        ));
    }
    String::from_utf8(bytes).map_err(|e| format!("`{}`: not UTF-8 text ({e})", path.display()))
}

/// A TOML parse error in one line: where (line and column, 1-based) and why.
pub fn toml_reason(text: &str, e: &toml::de::Error) -> String {
    let reason = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or(text);
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("line {line}, column {column}: {reason}")
        }
        None => reason,
    }
}

impl Scenario {
    /// The built-in default scenario.
    pub fn paper() -> Scenario {
        Scenario::from_toml_str(PAPER_TOML, &[]).expect("built-in paper.toml is valid")
    }

    /// Whether this scenario can be run: every field valid ([`Scenario::validate`]), an arm's
    /// task paths inside its reach ([`crate::reference::check_reach`]) and the start strictly
    /// inside both tubes (Assumption 3, [`crate::safety::initial_state::check`]).
    pub fn check(&self) -> Result<(), ScenarioError> {
        self.validate()?;
        crate::reference::check_reach(self)?;
        crate::safety::initial_state::check(self)
    }

    /// Parse TOML text, apply dotted `KEY=VALUE` overrides, deserialize and [`Scenario::check`].
    pub fn from_toml_str(text: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let mut doc: toml::Table = text
            .parse::<toml::Table>()
            .map_err(|e| ScenarioError(format!("malformed TOML: {}", toml_reason(text, &e))))?;
        for set in sets {
            apply_set(&mut doc, set)?;
        }
        let scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(doc))
            .map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner().to_string();
                let inner = inner.lines().next().unwrap_or("").trim().to_string();
                if path == "." || path.is_empty() {
                    ScenarioError(inner)
                } else {
                    ScenarioError(format!("field `{path}`: {inner}"))
                }
            })?;
        scenario.check()?;
        Ok(scenario)
    }

    /// Read a scenario file: at most [`MAX_SCENARIO_BYTES`], refused past that before it is
    /// read whole (a device such as `/dev/zero` included).
    pub fn from_file(path: &std::path::Path, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let text = read_bounded(path, "a scenario file").map_err(ScenarioError)?;
        Scenario::from_toml_str(&text, sets)
    }

    /// The scenario as TOML that `from_toml_str` reads back to the same value.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serializes")
    }
}
