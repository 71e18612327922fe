//! The agent process: one vehicle. Open a session, fetch the manifest, claim
//! the id, then hand every message to the shared [`AgentCore`] and publish
//! what it answers, until the world ends the run.

use crate::error::AgentError;
use crate::flight::Flight;
use std::sync::Arc;
use std::time::{Duration, Instant};
use uavca_common::engine::agent_core::AgentCore;
use uavca_common::model::scenario::{Clock, LinkMode};
use uavca_common::proto::keys::Keys;
use uavca_common::proto::wire::{decode, Message};
use uavca_common::Scenario;
use uavca_net::{self as net, Inbound};
use zenoh::pubsub::Subscriber;
use zenoh::{Session, Wait};

type Result<T> = std::result::Result<T, AgentError>;

/// How one agent is started.
#[derive(Debug, Clone)]
pub struct AgentConfig {
    pub id: u32,
    /// A Zenoh endpoint: the world's embedded router or any router that reaches it.
    pub connect: String,
    /// The run to join; default: the only run the router knows.
    pub run: Option<String>,
    /// How long to look for a world before giving up.
    pub wait: Duration,
    /// Longest silence from the world during a run before checking it is still there.
    pub idle: Duration,
    /// TLS and a base zenoh config for the session.
    pub session: net::SessionOptions,
}

impl AgentConfig {
    fn where_(&self) -> String {
        format!("run {} at {}", self.run.as_deref().unwrap_or("(any)"), self.connect)
    }
}

/// The longest wait for one answer to the manifest query.
const MANIFEST_QUERY_TIMEOUT: Duration = Duration::from_secs(10);

/// Finds the run's manifest: the named run, or the only one there is.
fn fetch_manifest(session: &Session, cfg: &AgentConfig, deadline: Instant) -> Result<(Keys, Scenario)> {
    let selector = match &cfg.run {
        Some(run) => Keys::new(run)?.manifest(),
        None => Keys::manifest_any(),
    };
    let selector = Keys::manifest_for(&selector, cfg.id);
    loop {
        let remaining = deadline.saturating_duration_since(Instant::now());
        if remaining.is_zero() {
            return Err(AgentError::NoWorld { at: cfg.where_(), seconds: cfg.wait.as_secs_f64() });
        }
        let replies = session
            .get(selector.as_str())
            // Long enough for a world busy starting a swarm: with 3 s, a world
            // starting 1000 agents on 2 cores answered some queries after
            // they had timed out (zenoh warned of each late reply) and the
            // agents asked again. With no world there the query ends at once.
            .timeout(remaining.min(MANIFEST_QUERY_TIMEOUT))
            .wait()
            .map_err(|source| AgentError::Query { key: selector.clone(), source })?;
        let mut found = Vec::new();
        while let Ok(reply) = replies.recv() {
            if let Ok(sample) = reply.result() {
                match decode(&sample.payload().to_bytes()) {
                    Ok(Message::Manifest(m)) => found.push(m),
                    other => tracing::warn!("ignoring a bad manifest reply on {}: {other:?}", sample.key_expr()),
                }
            }
        }
        match found.len() {
            0 => std::thread::sleep(Duration::from_millis(100).min(remaining)),
            1 => {
                let m = found.remove(0);
                let keys = Keys::new(&m.run)?;
                let (scenario, _) = Scenario::parse(&m.scenario_toml, &[]).map_err(AgentError::Manifest)?;
                return Ok((keys, scenario));
            }
            _ => {
                let runs = found.into_iter().map(|m| m.run).collect();
                return Err(AgentError::SeveralRuns { at: cfg.connect.clone(), runs });
            }
        }
    }
}

/// Everything the agent declared on its session; dropped together at the end.
struct Wiring {
    rx: net::Outflow,
    _subs: Vec<Subscriber<()>>,
    flight: Arc<Flight>,
}

/// Declares the agent's publishers and subscribers around `core`. Under the
/// lockstep clock tick messages are answered in Zenoh's callbacks (`Flight`):
/// the world sends one message and waits for its answer, so an answer never
/// finds its queue full on a working link. Under the realtime clock messages
/// keep coming whatever the agent does, and after a cut link the answers may
/// wait for the network: there the loop answers, so that Zenoh goes on
/// reading (and hearing the lease's keep-alives) meanwhile.
fn wire_up(session: &Session, keys: &Keys, scenario: &Scenario, core: AgentCore) -> Result<Wiring> {
    let id = core.id();
    let realtime = scenario.sim.clock == Clock::Realtime;
    let direct = scenario.link.mode == LinkMode::Direct;
    let (tx, rx) = net::inflow();
    net::interrupt_into(&tx)?;
    let publishers = [
        // Realtime broadcasts agent to agent may drop; everything else is lossless.
        net::tick_publisher(session, keys.state(id), !(realtime && direct))?,
        net::tick_publisher(session, keys.cmd(id), true)?,
    ];
    let flight = Arc::new(Flight::new(core, keys.clone(), session.zid().to_string(), publishers, tx.clone()));
    let in_callback = |key: &str| {
        let flight = flight.clone();
        net::answer(session, key, move |key, payload| flight.on_sample(key, payload))
    };
    let tick = |key: &str| if realtime { net::forward(session, key, &tx) } else { in_callback(key) };
    let mut subs = vec![
        tick(&keys.truth(id))?,
        // Always in the callback: it must be read before the first tick behind it.
        in_callback(&keys.admission(id))?,
        net::forward(session, &keys.control(), &tx)?,
        net::forward_liveliness(session, &keys.world(), &tx)?,
    ];
    if direct {
        subs.push(tick(&keys.state_all())?);
    }
    Ok(Wiring { rx, _subs: subs, flight })
}

/// Claims the id with a liveliness token and waits for the world's answer.
/// Returns the token: dropping it gives the id up.
fn claim(
    session: &Session,
    keys: &Keys,
    cfg: &AgentConfig,
    wiring: &Wiring,
) -> Result<zenoh::liveliness::LivelinessToken> {
    let zid = session.zid().to_string();
    let key = keys.alive(cfg.id, &zid);
    let token =
        session.liveliness().declare_token(key.clone()).wait().map_err(|source| AgentError::Declare { key, source })?;
    let waited = cfg.wait.max(Duration::from_secs(5));
    let deadline = Instant::now() + waited;
    let run = keys.run().to_string();
    loop {
        let inbound = wiring.rx.recv_deadline(deadline);
        count_refused(wiring);
        match inbound {
            // The wait it really had, not the flag's when that was shorter.
            None => return Err(AgentError::NotAdmitted { run, id: cfg.id, seconds: waited.as_secs_f64() }),
            Some(Inbound::Interrupted) => return Err(AgentError::Interrupted),
            // The admission's callback wakes us after it: what came before it
            // in the channel (a neighbour's state) is behind us, and not ours.
            Some(Inbound::Wake) if wiring.flight.admitted() => return Ok(token),
            Some(Inbound::Wake) => {
                if let Some(reason) = wiring.flight.refused() {
                    return Err(AgentError::Refused { run, id: cfg.id, reason });
                }
            }
            // The world sends ticks only to admitted agents: anything else is not ours.
            Some(_) => {}
        }
    }
}

/// Answers the world until it ends the run (under the lockstep clock the
/// callbacks answer the ticks, and the loop waits for the end).
fn answer_ticks(session: &Session, keys: &Keys, cfg: &AgentConfig, wiring: &Wiring) -> Result<()> {
    let run = keys.run().to_string();
    let flight = &wiring.flight;
    loop {
        // Silence counts from the last message any callback handled.
        let inbound = wiring.rx.recv_timeout(cfg.idle.saturating_sub(flight.silent_for()));
        count_refused(wiring);
        if let Some(e) = flight.take_failure() {
            return Err(e);
        }
        if flight.ended() {
            return ended(cfg.id, &flight.core());
        }
        let inbound = match inbound {
            Some(i) => i,
            // A callback handled a tick meanwhile: the world speaks.
            None if flight.silent_for() < cfg.idle => continue,
            // Silence is normal once our vehicle has arrived (the world sends it
            // nothing until the end): keep waiting while the world is alive.
            None if world_alive(session, keys, cfg.idle) => {
                flight.heard();
                continue;
            }
            // The world may have ended the run and gone while we asked: its
            // End is then waiting here, and the run ended well.
            None => match wiring.rx.recv_timeout(Duration::ZERO) {
                Some(i) => i,
                None => return Err(AgentError::WorldSilent { run, seconds: cfg.idle.as_secs_f64() }),
            },
        };
        let (key, payload) = match inbound {
            Inbound::Interrupted => return Err(AgentError::Interrupted),
            Inbound::Left { .. } => {
                tracing::info!(id = cfg.id, "the world's liveliness token went");
                return Err(AgentError::WorldLeft { run });
            }
            Inbound::Joined { .. } | Inbound::Query(_) | Inbound::Wake => continue,
            Inbound::Data { key, payload } => (key, payload),
        };
        if flight.handle(&key, &payload)? {
            return ended(cfg.id, &flight.core());
        }
    }
}

/// The run is over: say what was dropped.
fn ended(id: u32, core: &AgentCore) -> Result<()> {
    let drops: Vec<String> = core.drops().0.iter().map(|(r, n)| format!("{r}={n}")).collect();
    tracing::info!(id, "run over; dropped: {}", if drops.is_empty() { "none".into() } else { drops.join(", ") });
    Ok(())
}

/// Flies one vehicle until the world ends the run.
pub fn fly(cfg: AgentConfig) -> Result<()> {
    let deadline = Instant::now() + cfg.wait;
    let session = net::open_within(net::client_config(&cfg.connect, &cfg.session)?, cfg.wait, &cfg.where_())?;
    let (keys, scenario) = fetch_manifest(&session, &cfg, deadline)?;
    let core =
        AgentCore::new(&scenario, cfg.id).map_err(|source| AgentError::Join { run: keys.run().to_string(), source })?;
    let wiring = wire_up(&session, &keys, &scenario, core)?;
    let token = claim(&session, &keys, &cfg, &wiring)?;
    tracing::info!(id = cfg.id, run = keys.run(), "admitted");
    let flown = answer_ticks(&session, &keys, &cfg, &wiring);
    if flown.is_err() {
        // The world is gone or unreachable: undeclaring and closing may wait
        // on a link that will never answer. Let that happen off the exit path.
        close_in_background((token, wiring, session));
    }
    flown
}

/// Drops `parts` (a session and what it declared) on a thread of its own,
/// which the process does not wait for when it exits.
fn close_in_background<T: Send + 'static>(parts: T) {
    if let Err(e) = std::thread::Builder::new().name("zenoh-close".into()).spawn(move || drop(parts)) {
        tracing::debug!("closing the session in place: {e}");
    }
}

/// Is the world's liveliness token still there? Asked with a timeout.
fn world_alive(session: &Session, keys: &Keys, timeout: Duration) -> bool {
    // The world may be slow to answer on a loaded machine: give the query at
    // least 2 s whatever `--idle` is, at most 5 s.
    let timeout = timeout.clamp(Duration::from_secs(2), Duration::from_secs(5));
    match session.liveliness().get(keys.world()).timeout(timeout).wait() {
        Ok(replies) => {
            let mut alive = false;
            while let Ok(r) = replies.recv() {
                alive |= r.result().is_ok();
            }
            alive
        }
        Err(_) => false,
    }
}

/// Counts what the bounded channel refused as the agent's drops.
fn count_refused(wiring: &Wiring) {
    let refused = wiring.rx.take_refused();
    if refused != net::Refused::default() {
        refused.count_into(wiring.flight.core().drops_mut());
    }
}
