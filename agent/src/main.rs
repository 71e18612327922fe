//! `uavca-agent`: one vehicle. Parses flags, sets up logging, calls [`uavca_agent::fly`].

use clap::Parser;
use std::process::ExitCode;
use uavca_common::flags;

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
    /// Mutual TLS with the certificates in DIR (`uavca-world certs`): ca.pem and agent-<id>.pem/.key.
    /// The endpoint is then `tls/HOST:PORT`.
    #[arg(long, value_name = "DIR")]
    tls: Option<std::path::PathBuf>,
    /// A zenoh config file (json5) as the base; uavca's settings go on top (see the README).
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<std::path::PathBuf>,
    /// Seconds a silent link lives before the world counts as gone (zenoh's lease; default 2, at least 0.2).
    #[arg(long, value_name = "SECONDS")]
    lease: Option<f64>,
    /// Bench only: echo the floor's probes instead of flying (`uavca-world bench`).
    #[arg(long, hide = true)]
    floor_echo: bool,
    /// Bench only, with --floor-echo: echo inside Zenoh's callback (the tight floor).
    #[arg(long, hide = true, requires = "floor_echo")]
    floor_in_callback: bool,
}

fn main() -> ExitCode {
    // First: zenoh reads its thread layout once, and no other thread may exist yet.
    uavca_net::use_agent_runtime();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| uavca_net::DEFAULT_LOG_FILTER.into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let a = Args::parse();
    let (wait, idle) = match (flags::seconds("wait", a.wait), flags::seconds("idle", a.idle)) {
        (Ok(w), Ok(i)) => (w, i),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: uavca-agent {}: {e}", a.id);
            return ExitCode::FAILURE;
        }
    };
    let lease = match a.lease.map(flags::lease).transpose() {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: uavca-agent {}: {e}", a.id);
            return ExitCode::FAILURE;
        }
    };
    let tls = a.tls.as_deref().map(|dir| uavca_net::TlsFiles::in_dir(dir, uavca_net::Who::Agent(a.id)));
    if let Some(Err(e)) = tls.as_ref().map(uavca_net::TlsFiles::check) {
        eprintln!("error: uavca-agent {}: --tls: {e}", a.id);
        return ExitCode::FAILURE;
    }
    let session = uavca_net::SessionOptions { base: a.zenoh_config, tls, access_control: None, lease };
    let cfg = uavca_agent::AgentConfig { id: a.id, connect: a.connect, run: a.run, wait, idle, session };
    let id = cfg.id;
    let flown = if a.floor_echo { uavca_agent::echo_probes(&cfg, a.floor_in_callback) } else { uavca_agent::fly(cfg) };
    match flown {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: uavca-agent {id}: {e:#}");
            ExitCode::FAILURE
        }
    }
}
