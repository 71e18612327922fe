//! `--set KEY=VALUE` overrides: parsed once into a key path and a TOML value,
//! applied to the scenario's TOML table before validation, so that an
//! override is checked exactly like the file.

use crate::model::scenario::schema::ScenarioError;
use std::fmt;
use std::str::FromStr;
use toml::{Table, Value};

/// One `a.b.c=value` (array elements by index: `vehicles.0.start=[1, 2]`),
/// parsed: its key, its value as TOML, and the text it was written as.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    key: String,
    value: Value,
    text: String,
}

impl Override {
    /// Parses `KEY=VALUE`. The value is TOML (`5`, `0.05`, `"none"`, `[1, 2]`,
    /// `true`); anything that is not TOML is taken as a bare string (`none`).
    pub fn parse(assignment: &str) -> Result<Override, ScenarioError> {
        let (key, value) = assignment
            .split_once('=')
            .map(|(k, v)| (k.trim(), v.trim()))
            .filter(|(k, _)| !k.is_empty())
            .ok_or_else(|| ScenarioError::OverrideSyntax(assignment.to_string()))?;
        Ok(Override { key: key.to_string(), value: parse_value(value), text: assignment.to_string() })
    }

    /// `key=value` from a typed value (`Override::set("link.delay", 0.02)`).
    pub fn set(key: &str, value: impl Into<Value>) -> Override {
        let value = value.into();
        Override { text: format!("{key}={value}"), key: key.to_string(), value }
    }

    /// Parses each of `assignments`.
    pub fn all<S: AsRef<str>>(assignments: &[S]) -> Result<Vec<Override>, ScenarioError> {
        assignments.iter().map(|a| Override::parse(a.as_ref())).collect()
    }

    /// The dotted key, e.g. `params.policy`.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Applies the override to a scenario's table.
    pub(super) fn apply(&self, root: &mut Table) -> Result<(), ScenarioError> {
        let key = self.key.as_str();
        let parts: Vec<&str> = key.split('.').collect();
        let bad = |message: &str| ScenarioError::Schema { key: key.to_string(), message: message.to_string() };
        let (last, parents) = parts.split_last().expect("split yields at least one part");
        let mut table = root;
        let mut i = 0;
        while i < parents.len() {
            let part = parents[i];
            let entry = table.entry(part.to_string()).or_insert_with(|| Value::Table(Table::new()));
            match entry {
                Value::Table(t) => table = t,
                Value::Array(items) => {
                    let index: usize = parents
                        .get(i + 1)
                        .or(Some(last))
                        .and_then(|s| s.parse().ok())
                        .ok_or_else(|| bad("an array: the next part of the key must be an index"))?;
                    if i + 1 == parents.len() {
                        // `vehicles.0=...` would replace a whole entry: refuse, it is never what is meant.
                        return Err(bad("replace a key inside the entry, e.g. vehicles.0.start"));
                    }
                    let len = items.len();
                    match items.get_mut(index) {
                        Some(Value::Table(t)) => table = t,
                        Some(_) => return Err(bad("not a table entry")),
                        None => return Err(bad(&format!("index {index} is out of range (there are {len} entries)"))),
                    }
                    i += 1;
                }
                _ => return Err(bad(&format!("`{part}` is a value, not a table"))),
            }
            i += 1;
        }
        table.insert(last.to_string(), self.value.clone());
        Ok(())
    }
}

impl FromStr for Override {
    type Err = ScenarioError;
    fn from_str(text: &str) -> Result<Override, ScenarioError> {
        Override::parse(text)
    }
}

/// As written: `params.policy=none`.
impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// The value as TOML, or else as a bare string.
fn parse_value(text: &str) -> Value {
    match toml::from_str::<Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}
