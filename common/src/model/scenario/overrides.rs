//! `--set KEY=VALUE` overrides, applied to the TOML table before validation
//! so that an override is checked exactly like the file.

use crate::model::scenario::schema::ScenarioError;
use toml::{Table, Value};

/// Parses the value as TOML (`5`, `0.05`, `"none"`, `[1, 2]`, `true`);
/// anything that is not TOML is taken as a bare string (`none`).
fn parse_value(text: &str) -> Value {
    match toml::from_str::<Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// Applies one `a.b.c=value` (array elements by index: `vehicles.0.start=[1, 2]`).
pub(super) fn apply(root: &mut Table, assignment: &str) -> Result<(), ScenarioError> {
    let (key, value) = assignment
        .split_once('=')
        .map(|(k, v)| (k.trim(), v.trim()))
        .filter(|(k, _)| !k.is_empty())
        .ok_or_else(|| ScenarioError::OverrideSyntax(assignment.to_string()))?;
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
    table.insert(last.to_string(), parse_value(value));
    Ok(())
}
