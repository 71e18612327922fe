//! Loading a scenario file with `--set` overrides: refused before anything starts.

use anyhow::{Context, Result};
use std::path::Path;
use uavca_common::model::scenario::Override;
use uavca_common::Scenario;

/// Reads, overrides and validates a scenario; prints the Theorem 1 premise warnings.
/// The scenario is in canonical form: the world and every agent run exactly what `scenario.toml` says.
pub fn load(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    from_text(path, &read(path)?, overrides)
}

/// The text of a scenario file.
pub fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading scenario file {}", path.display()))
}

/// [`load`] for the already read `text` of the file at `path`.
pub fn from_text(path: &Path, text: &str, overrides: &[Override]) -> Result<Scenario> {
    let loaded =
        Scenario::load(text, overrides).with_context(|| format!("scenario file {} is not valid", path.display()))?;
    for w in loaded.warnings {
        tracing::warn!("{}: {w}", path.display());
        eprintln!("warning: {w}");
    }
    Ok(loaded.scenario)
}
