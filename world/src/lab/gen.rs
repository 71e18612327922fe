//! `uavca-world gen`: writes a generated scenario file.

use crate::cli::{GenCommon, GenKind};
use anyhow::{Context, Result};
use uavca_common::model::params::Params;
use uavca_common::model::scenario::{circle, random_crossings, CircleSpec, RandomSpec};
use uavca_common::Scenario;

fn params(common: &GenCommon) -> Result<Params> {
    // The policy name goes through the scenario validation, so a bad name is refused the same way.
    let text =
        "name = \"x\"\n[sim]\ndt = 0.01\nduration = 1.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [1.0, 1.0]\n";
    let loaded = Scenario::load(text, &[format!("params.policy={}", common.policy)]).context("--policy")?;
    Ok(loaded.scenario.params)
}

pub fn generate(kind: &GenKind) -> Result<()> {
    let (scenario, out) = match kind {
        GenKind::Circle { common, radius, jitter } => (
            circle(&CircleSpec {
                n: common.n,
                radius: *radius,
                dt: common.dt,
                duration: common.duration,
                seed: common.seed,
                jitter: uavca_common::flags::metres("jitter", *jitter)?,
                params: params(common)?,
            })?,
            &common.out,
        ),
        GenKind::Random { common, size } => (
            random_crossings(&RandomSpec {
                n: common.n,
                size: *size,
                dt: common.dt,
                duration: common.duration,
                seed: common.seed,
                params: params(common)?,
            })?,
            &common.out,
        ),
    };
    let text = scenario.to_toml();
    match out {
        Some(path) => std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?,
        None => print!("{text}"),
    }
    Ok(())
}
