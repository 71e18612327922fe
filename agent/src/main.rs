//! `uavca-agent`: one vehicle. Parses flags, sets up logging, calls [`uavca_agent::fly`].

use clap::Parser;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, Parser)]
#[command(name = "uavca-agent", version, about = "One UAV of a uavca run, as its own process.")]
struct Args {
    /// The vehicle id to fly (from the scenario's [[vehicles]]).
    #[arg(long)]
    id: u32,
    /// Zenoh endpoint of the world's router (or any router that reaches it), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    connect: String,
    /// Run name; default: the only run the router knows.
    #[arg(long)]
    run: Option<String>,
    /// Give up if no world is found within this many seconds.
    #[arg(long, default_value_t = 30.0)]
    wait: f64,
    /// After this many seconds without a message, check that the world is still there (and give up if not).
    #[arg(long, default_value_t = 60.0)]
    idle: f64,
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()))
        .with_writer(std::io::stderr)
        .init();
    let a = Args::parse();
    let secs = |s: f64| Duration::from_secs_f64(if s.is_finite() && s > 0.0 { s } else { 0.0 });
    let cfg =
        uavca_agent::AgentConfig { id: a.id, connect: a.connect, run: a.run, wait: secs(a.wait), idle: secs(a.idle) };
    let id = cfg.id;
    match uavca_agent::fly(cfg) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: uavca-agent {id}: {e:#}");
            ExitCode::FAILURE
        }
    }
}
