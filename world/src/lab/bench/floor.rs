//! The bench's raw-Zenoh floor: a world that does nothing but publish one
//! probe per client per round and gather one echo from each, against N bare
//! `uavca-agent --floor-echo` processes on the same transport settings. A
//! lockstep run's ticks/s over this one's is the share of Zenoh's own cost
//! the world and agents add to it.

use crate::runtime::net_world::free_loopback_endpoint;
use crate::runtime::private::PrivateSocket;
use crate::runtime::procs::Agents;
use crate::runtime::security::Security;
use anyhow::{bail, Context, Result};
use std::collections::BTreeSet;
use std::path::Path;
use std::time::{Duration, Instant};
use uavca_common::proto::floor::{probe, read_echo};
use uavca_common::proto::keys::Keys;
use uavca_net::AgentArgs;
use uavca_net::{self as net, Inbound, Who};
use zenoh::pubsub::Publisher;

/// One round trip of a tick: a probe of `out_bytes` to every client, an echo of `back_bytes` from each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Round {
    pub out_bytes: usize,
    pub back_bytes: u32,
}

/// The link world and clients meet on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloorLink {
    /// Loopback TCP on a free port.
    Tcp,
    /// Zenoh's unix socket in a private folder, as a default local `run`.
    UnixSocket,
}

/// What to measure.
pub struct FloorSpec<'a> {
    pub link: FloorLink,
    pub agent_bin: &'a Path,
    pub clients: u32,
    /// The round trip of each tick.
    pub round: Round,
    pub warmup_ticks: u64,
    pub ticks: u64,
    pub security: &'a Security,
    /// The clients echo inside Zenoh's callback (the tight floor), not from their loop.
    pub in_callback: bool,
}

/// The longest wait for one round's echoes, as a lockstep phase's `--tick-timeout`.
const ROUND_TIMEOUT: Duration = Duration::from_secs(2);
/// The longest wait for every client to answer its first probe.
const READY_TIMEOUT: Duration = Duration::from_secs(120);
/// A probe's tag before the measured ticks: "are you there".
const PING: u64 = u64::MAX;

/// Ticks per second of the floor (after `warmup_ticks` unmeasured ones).
pub fn floor_rate(spec: &FloorSpec<'_>) -> Result<f64> {
    // Kept until the clients are gone: dropping it removes the socket's folder.
    let socket = (spec.link == FloorLink::UnixSocket).then(PrivateSocket::new).transpose()?;
    let endpoint = match &socket {
        Some(socket) => socket.endpoint(),
        None => free_loopback_endpoint("tcp")?,
    };
    let options = spec.security.options(Who::World, None)?;
    let keys = Keys::new(&format!("floor{}", std::process::id()))?;
    let session = net::open_within(net::router_config(&endpoint, &options)?, Duration::from_secs(30), &endpoint)?;
    let (tx, rx) = net::inflow();
    net::interrupt_into(&tx)?;
    let _echoes = net::forward(&session, &keys.cmd_all(), &tx)?;
    let ids: Vec<u32> = (0..spec.clients).collect();
    let publishers =
        ids.iter().map(|&i| net::tick_publisher(&session, keys.truth(i), true)).collect::<Result<Vec<_>, _>>()?;
    let echo = AgentArgs {
        floor_echo: true,
        floor_in_callback: spec.in_callback,
        ..spec.security.agent_args(&endpoint, keys.run())
    };
    let mut clients = Agents::spawn(spec.agent_bin, &ids, &echo)?;
    await_ready(&ids, &mut clients, &publishers, &rx, &keys)?;
    let seconds = measured_seconds(spec, &publishers, &rx)?;
    net::put(&session, &keys.control(), vec![0]).context("ending the floor's clients")?;
    let failed = clients.finish(Duration::from_secs(10));
    if !failed.is_empty() {
        tracing::warn!("floor clients {failed:?} did not exit cleanly");
    }
    Ok(spec.ticks as f64 / seconds)
}

/// Pings every client until each has echoed once: its subscription has reached the router.
fn await_ready(
    ids: &[u32],
    clients: &mut Agents,
    publishers: &[Publisher<'static>],
    rx: &net::Outflow,
    keys: &Keys,
) -> Result<()> {
    let ready_by = Instant::now() + READY_TIMEOUT;
    let mut ready = BTreeSet::new();
    while ready.len() < ids.len() {
        if Instant::now() > ready_by {
            bail!("floor: clients {:?} did not answer within {} s", missing(ids, &ready), READY_TIMEOUT.as_secs());
        }
        clients.check()?;
        for &i in ids {
            if !ready.contains(&i) {
                net::publish(&publishers[i as usize], probe(PING, 0, 0))?;
            }
        }
        let wait = Instant::now() + Duration::from_millis(100);
        while let Some(inbound) = rx.recv_deadline(wait) {
            match inbound {
                Inbound::Interrupted => bail!("interrupted"),
                Inbound::Data { key, payload } if read_echo(&payload) == Some(PING) => {
                    if let Some((id, _)) = keys.id_of(&key) {
                        ready.insert(id);
                    }
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// The seconds of the measured ticks (after `warmup_ticks` unmeasured ones):
/// each tick probes every client and gathers its echoes.
fn measured_seconds(spec: &FloorSpec<'_>, publishers: &[Publisher<'static>], rx: &net::Outflow) -> Result<f64> {
    let mut started = Instant::now();
    for tick in 0..spec.warmup_ticks + spec.ticks {
        if tick == spec.warmup_ticks {
            started = Instant::now();
        }
        let payload = probe(tick, spec.round.back_bytes, spec.round.out_bytes);
        for p in publishers {
            net::publish(p, payload.clone())?;
        }
        gather(rx, tick, publishers.len())?;
    }
    Ok(started.elapsed().as_secs_f64())
}

/// Waits for `n` echoes tagged `tag` (others, late ones from a round before, are ignored).
fn gather(rx: &net::Outflow, tag: u64, n: usize) -> Result<()> {
    let deadline = Instant::now() + ROUND_TIMEOUT;
    let mut got = 0;
    while got < n {
        match rx.recv_deadline(deadline) {
            None => bail!("floor: {got} of {n} echoes of round {tag} within {} s", ROUND_TIMEOUT.as_secs()),
            Some(Inbound::Interrupted) => bail!("interrupted"),
            Some(Inbound::Data { payload, .. }) if read_echo(&payload) == Some(tag) => got += 1,
            Some(_) => {}
        }
    }
    Ok(())
}

fn missing(ids: &[u32], ready: &BTreeSet<u32>) -> Vec<u32> {
    ids.iter().copied().filter(|i| !ready.contains(i)).collect()
}
