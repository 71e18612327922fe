//! Loading a scenario file with `--set` overrides: refused before anything starts.

use anyhow::{Context, Result};
use std::path::Path;
use uavca_common::Scenario;

/// Reads, overrides and validates a scenario; prints the Theorem 1 premise warnings.
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading scenario file {}", path.display()))?;
    let (scenario, warnings) =
        Scenario::parse(&text, overrides).with_context(|| format!("scenario file {} is not valid", path.display()))?;
    for w in warnings {
        tracing::warn!("{}: {w}", path.display());
        eprintln!("warning: {w}");
    }
    // Canonical form: the world and every agent run exactly what `scenario.toml` says.
    let (canonical, _) = Scenario::parse(&scenario.to_toml(), &[]).context("re-reading the scenario as written")?;
    Ok(canonical)
}
