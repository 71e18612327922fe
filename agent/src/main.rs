//! `uavca-agent`: one vehicle. Parses flags, sets up logging, calls [`uavca_agent::fly`].

use clap::Parser;
use std::process::ExitCode;
use uavca_common::flags;

fn main() -> ExitCode {
    // First: zenoh reads its thread layout once, and no other thread may exist yet.
    uavca_net::use_agent_runtime();
    uavca_net::init_logging();
    // Interrupted (or its world died: the parent-death signal), an agent is gone
    // within this, even if a publish waits on a link that will never answer.
    uavca_net::exit_after_interrupt(std::time::Duration::from_millis(300));
    let a = uavca_net::AgentArgs::parse();
    if let Err(e) = a.die_with.map(uavca_net::die_with).transpose() {
        eprintln!("error: uavca-agent {}: {e}", a.id);
        return ExitCode::FAILURE;
    }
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
