//! `uavca-agent --floor-echo`: a bare Zenoh client for the bench's floor. It
//! answers every probe on `truth/<id>` with an echo on `cmd/<id>`, through the
//! same session settings, publisher and inbound channel as a flying agent,
//! and does nothing else: what is left of a lockstep tick's cost is Zenoh's.

use crate::error::AgentError;
use crate::fly::AgentConfig;
use uavca_common::floor_wire::{echo, read_probe};
use uavca_common::keys::Keys;
use uavca_net::{self as net, Inbound};

/// An echo is never longer than the inbound channel takes.
const MAX_ECHO: usize = net::MAX_PAYLOAD;

/// Echoes probes until the bench says `control` or `cfg.idle` passes in silence.
pub fn echo_probes(cfg: &AgentConfig) -> Result<(), AgentError> {
    let run = cfg
        .run
        .clone()
        .ok_or_else(|| AgentError::Join { run: "(none)".into(), reason: "--floor-echo needs --run".into() })?;
    let keys = Keys::new(&run)?;
    let session = net::open_within(net::client_config(&cfg.connect, &cfg.session)?, cfg.wait, &cfg.connect)?;
    let (tx, rx) = net::inflow();
    net::interrupt_into(&tx)?;
    let _subs = [net::forward(&session, &keys.truth(cfg.id), &tx)?, net::forward(&session, &keys.control(), &tx)?];
    let publisher = net::tick_publisher(&session, keys.cmd(cfg.id), true)?;
    let control = keys.control();
    loop {
        match rx.recv_timeout(cfg.idle) {
            None => return Err(AgentError::WorldSilent { run, seconds: cfg.idle.as_secs_f64() }),
            Some(Inbound::Interrupted) => return Err(AgentError::Interrupted),
            Some(Inbound::Data { key, .. }) if key == control => return Ok(()),
            Some(Inbound::Data { payload, .. }) => {
                if let Some((tag, len)) = read_probe(&payload) {
                    net::publish(&publisher, echo(tag, len, MAX_ECHO))?;
                }
            }
            Some(_) => {}
        }
    }
}
