//! Command-line interface of `uavca-world`.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "uavca-world",
    version,
    about = "The uavca world: flies scenarios in process (sim) or with one agent process per UAV over Zenoh (run, serve)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The scenario and its overrides, shared by every command that flies one.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML, see scenarios/).
    pub scenario: PathBuf,
    /// Override a scenario key, e.g. `--set params.policy=none --set link.delay=0.05`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Run folder to write (default: a new folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly a scenario with the in-process reference simulator.
    Sim(ScenarioArgs),
    /// Write a generated scenario file.
    Gen {
        #[command(subcommand)]
        kind: GenKind,
    },
}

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
    pub policy: String,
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
}
