//! The uavca world: loads scenarios, flies them in process or against agent
//! processes over Zenoh, and writes the run folder.

pub mod cli;
pub mod gen;
pub mod output;
pub mod scenario_file;
pub mod sim;
pub mod table;

use anyhow::Result;
use cli::{Cli, Command};

/// Runs one command of the CLI.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sim(args) => {
            let scenario = scenario_file::load(&args.scenario, &args.overrides)?;
            let dir = output::run_dir(args.out.as_deref(), &scenario.name, "sim")?;
            let out = sim::simulate(&scenario, &dir)?;
            print!("{}", table::render(&out.summary));
            println!("run folder: {}", out.dir.display());
            Ok(())
        }
        Command::Gen { kind } => gen::generate(&kind),
    }
}
