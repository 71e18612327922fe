//! `uavca-agent --floor-echo`: a bare Zenoh client for the bench's floor. It
//! answers every probe on `truth/<id>` with an echo on `cmd/<id>`, through the
//! same session settings, thread layout and publisher as a flying agent, and
//! does nothing else: what is left of a lockstep tick's cost is Zenoh's.
//! The floor's client hands each probe to its loop through the inbound
//! channel, as a plain Zenoh client does; `--floor-in-callback` echoes inside
//! Zenoh's callback instead, as a flying agent answers its ticks (the tight floor).

use crate::error::AgentError;
use crate::fly::AgentConfig;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use uavca_common::proto::floor::{echo, read_probe};
use uavca_common::proto::keys::Keys;
use uavca_net::{self as net, Inbound};

/// An echo is never longer than the inbound channel takes.
const MAX_ECHO: usize = net::MAX_PAYLOAD;

/// Echoes probes until the bench says `control` or `cfg.idle` passes in silence;
/// in Zenoh's callback if `in_callback`, else from the loop.
pub fn echo_probes(cfg: &AgentConfig, in_callback: bool) -> Result<(), AgentError> {
    let run = cfg.run.clone().ok_or(AgentError::FloorNeedsRun)?;
    let keys = Keys::new(&run)?;
    let session = net::open_within(net::client_config(&cfg.connect, &cfg.session)?, cfg.wait, &cfg.connect)?;
    let (tx, rx) = net::inflow();
    net::interrupt_into(&tx)?;
    let publisher = Arc::new(net::tick_publisher(&session, keys.cmd(cfg.id), true)?);
    // Probes echoed in the callback, so that the loop knows the bench still speaks.
    let echoed = Arc::new(AtomicU64::new(0));
    let probes = if in_callback {
        let (publisher, echoed) = (publisher.clone(), echoed.clone());
        net::answer(&session, &keys.truth(cfg.id), move |_, payload| {
            if let Some((tag, len)) = payload.and_then(read_probe) {
                // A failed echo shows as a missing one: the bench's round times out and says so.
                if let Err(e) = net::publish(&publisher, echo(tag, len, MAX_ECHO)) {
                    tracing::warn!("{e}");
                }
                echoed.fetch_add(1, Ordering::Relaxed);
            }
        })?
    } else {
        net::forward(&session, &keys.truth(cfg.id), &tx)?
    };
    let _subs = [probes, net::forward(&session, &keys.control(), &tx)?];
    let control = keys.control();
    let mut seen = 0;
    loop {
        match rx.recv_timeout(cfg.idle) {
            None if echoed.load(Ordering::Relaxed) != seen => seen = echoed.load(Ordering::Relaxed),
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
