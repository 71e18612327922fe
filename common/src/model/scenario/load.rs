//! The one loader: TOML text and overrides in, a validated scenario in
//! canonical form out.

use crate::model::scenario::overrides::Override;
use crate::model::scenario::schema::{Scenario, ScenarioError, ScenarioFile};
use crate::model::scenario::validate::{self, Warning};

/// A loaded scenario and the premise warnings it raised (docs/MODEL.md §4).
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub scenario: Scenario,
    pub warnings: Vec<Warning>,
}

impl Scenario {
    /// The one loader: parses TOML text, applies `KEY=VALUE` overrides,
    /// validates, and returns the scenario in canonical form (exactly what
    /// its `to_toml` reads back as, so the world and every agent fly the same).
    pub fn load(text: &str, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
        let (scenario, warnings) = Scenario::parse(text, overrides)?;
        let (canonical, _) = Scenario::parse(&scenario.to_toml(), &[])?;
        Ok(Loaded { scenario: canonical, warnings })
    }

    /// This scenario with more overrides, validated again (sweep cells, suite
    /// variants): the same as loading its `scenario.toml` with them, without the text.
    pub fn with(&self, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
        let (scenario, _) = Scenario::from_table(self.to_table(), overrides)?;
        Ok(Scenario::from_table(scenario.to_table(), &[])?.0)
    }

    /// Parses TOML text, applies `KEY=VALUE` overrides, deserializes and
    /// validates. Returns the scenario and the premise warnings (docs/MODEL.md §4).
    pub fn parse(text: &str, overrides: &[Override]) -> Result<(Scenario, Vec<Warning>), ScenarioError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| ScenarioError::Syntax(one_line(&e.to_string())))?;
        Scenario::from_table(table, overrides)
    }

    /// The scenario as a TOML table with every default written out (what `to_toml` prints).
    fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self.to_file()).expect("a scenario file is a TOML table")
    }

    /// Applies the overrides to a scenario's table, then deserializes and validates it.
    fn from_table(mut table: toml::Table, overrides: &[Override]) -> Result<(Scenario, Vec<Warning>), ScenarioError> {
        for o in overrides {
            o.apply(&mut table)?;
        }
        let mut file: ScenarioFile =
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(schema_error)?;
        let warnings = validate::validate(&mut file)?;
        Ok((validate::resolve(file), warnings))
    }
}

/// toml's syntax errors draw the offending line over several lines; keep them on one.
fn one_line(text: &str) -> String {
    text.split('\n').map(str::trim).filter(|l| !l.is_empty() && *l != "|").collect::<Vec<_>>().join(" ")
}

fn schema_error(e: serde_path_to_error::Error<toml::de::Error>) -> ScenarioError {
    let path = e.path().to_string();
    // toml appends "in `key`" on a second line; the path already names the key.
    let message = e.inner().to_string().lines().next().unwrap_or_default().trim().to_string();
    // serde reports a missing key at its parent: name the key itself.
    if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let key = if path == "." || path.is_empty() { field.to_string() } else { format!("{path}.{field}") };
        return ScenarioError::Schema { key, message: "required key is missing".into() };
    }
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let key = if path == "." || path.is_empty() {
            field.to_string()
        } else if path.ends_with(field) {
            path
        } else {
            format!("{path}.{field}")
        };
        return ScenarioError::Schema { key, message: format!("unknown key ({message})") };
    }
    ScenarioError::Schema { key: path, message }
}
