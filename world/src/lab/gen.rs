//! `uavca-world gen`: writes a generated scenario file.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::ops::Range;
use std::path::PathBuf;
use uavca_common::model::params::{Params, PolicyName};
use uavca_common::model::scenario::{
    circle, eval_case, random_crossings, train_case, CircleSpec, Override, RandomSpec, ScenarioError, EVAL_SEEDS,
    TRAIN_SEEDS,
};
use uavca_common::Scenario;

#[derive(Debug, Clone, Args)]
pub struct GenCommon {
    /// Number of vehicles.
    #[arg(long, short)]
    pub n: u32,
    /// Seed (also the scenario's sim.seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value_t = 0.01)]
    pub dt: f64,
    /// Sim duration [s] (default: enough to cross the area twice).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Policy to write into the scenario.
    #[arg(long, default_value = "paper")]
    pub policy: PolicyName,
    /// Output file (default: stdout).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
}

/// One case of a drawn set.
#[derive(Debug, Clone, Args)]
pub struct DrawnCase {
    /// The case's index (its name is `<set>-<family>-<K>`).
    #[arg(long)]
    pub case: u64,
    /// Output file (default: stdout).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum GenKind {
    /// N vehicles on a circle, each to its antipode.
    Circle {
        #[command(flatten)]
        common: GenCommon,
        /// Circle radius [m].
        #[arg(long, default_value_t = 10.0)]
        radius: f64,
        /// Move each start along the circle by up to this much [m], seeded.
        #[arg(long, default_value_t = 0.0)]
        jitter: f64,
    },
    /// N random crossings in a square box, seeded.
    Random {
        #[command(flatten)]
        common: GenCommon,
        /// Side of the box [m].
        #[arg(long, default_value_t = 20.0)]
        size: f64,
    },
    /// Case K of the evaluation set (`bench-policies --cases eval`), to fly or look at alone.
    Eval {
        #[command(flatten)]
        drawn: DrawnCase,
    },
    /// Case K of the training draws (`bench-policies --cases train`).
    Train {
        #[command(flatten)]
        drawn: DrawnCase,
    },
}

fn params(common: &GenCommon) -> Result<Params> {
    // The policy name goes through the scenario validation, so a bad name is refused the same way.
    let text =
        "name = \"x\"\n[sim]\ndt = 0.01\nduration = 1.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [1.0, 1.0]\n";
    let loaded = Scenario::load(text, &[Override::set("params.policy", common.policy.as_str())]).context("--policy")?;
    Ok(loaded.scenario.params)
}

/// Case `k` that `make` draws from `seeds`, refused with the range when out of it.
fn drawn_scenario(
    make: fn(u64) -> Result<(&'static str, Scenario), ScenarioError>,
    seeds: Range<u64>,
    k: u64,
) -> Result<Scenario> {
    let n = seeds.end - seeds.start;
    anyhow::ensure!(k < n, "--case: {k} is not a case of the set: expected 0 to {}", n - 1);
    Ok(make(k).with_context(|| format!("making case {k}"))?.1)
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
        GenKind::Eval { drawn } => (drawn_scenario(eval_case, EVAL_SEEDS, drawn.case)?, &drawn.out),
        GenKind::Train { drawn } => (drawn_scenario(train_case, TRAIN_SEEDS, drawn.case)?, &drawn.out),
    };
    let text = scenario.to_toml();
    match out {
        Some(path) => std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?,
        None => print!("{text}"),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_drawn_case_is_the_sets_own_and_one_past_the_end_is_refused() {
        assert_eq!(drawn_scenario(eval_case, EVAL_SEEDS, 5).unwrap(), eval_case(5).unwrap().1);
        let train = drawn_scenario(train_case, TRAIN_SEEDS, 3).unwrap();
        assert_eq!((train.name.as_str(), train.sim.seed), ("train-head-on-3", TRAIN_SEEDS.start + 3));
        let past = TRAIN_SEEDS.end - TRAIN_SEEDS.start;
        let e = drawn_scenario(train_case, TRAIN_SEEDS, past).unwrap_err().to_string();
        assert!(e.contains(&format!("--case: {past}")) && e.contains("expected 0 to 159"), "{e}");
    }
}
