//! `uavca-world`: parses flags, sets up logging, calls [`uavca_world::run`].

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    uavca_net::init_logging();
    let cli = match uavca_world::cli::Cli::try_parse() {
        Ok(cli) => cli,
        // A bad value (`--set nonsense`, `--policy warp`) is one line, as every other refusal.
        Err(e) if e.kind() == clap::error::ErrorKind::ValueValidation => {
            eprintln!("{}", e.to_string().lines().next().unwrap_or_default());
            return ExitCode::from(2);
        }
        Err(e) => e.exit(),
    };
    match uavca_world::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
