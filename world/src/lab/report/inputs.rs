//! What every section of the report reads: the repository's scenarios, flown
//! quietly, and numbers printed the one way RESULTS.md prints them.

use crate::fly::sim::simulate_quiet;
use anyhow::{Context, Result};
use std::path::Path;
use uavca_common::model::scenario::Override;
use uavca_common::score::summary::Summary;
use uavca_common::Scenario;

pub(crate) fn scenario(repo: &Path, name: &str, overrides: &[String]) -> Result<Scenario> {
    let path = repo.join("scenarios").join(format!("{name}.toml"));
    let overrides = Override::all(overrides)?;
    crate::fly::scenario_file::load(&path, &overrides).with_context(|| format!("{} with {overrides:?}", path.display()))
}

pub(crate) fn quiet(repo: &Path, name: &str, overrides: &[String], scratch: &Path) -> Result<Summary> {
    simulate_quiet(&scenario(repo, name, overrides)?, scratch)
}

pub(crate) fn f3(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "inf".into()
    }
}
