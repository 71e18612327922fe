//! The world's side of Zenoh: the router (embedded or joined), the manifest
//! queryable, presence, the per-vehicle publishers, and the one inbound
//! channel every wait reads with a deadline.

use crate::runtime::presence::{Presence, PresenceChange};
use anyhow::{anyhow, Context, Result};
use std::collections::BTreeMap;
use std::time::Instant;
use uavca_common::engine::tick_loop::FleetAbort;
use uavca_common::proto::drops::{DropCounts, DropReason};
use uavca_common::proto::keys::{Keys, Topic, MANIFEST_VEHICLE};
use uavca_common::proto::to_world::{FromAgent, StateReport};
use uavca_common::proto::wire::{decode_on, encode, from_agent, Admission, Control, Manifest, Message};
use uavca_common::record::events::EventKind;
use uavca_common::Scenario;
use uavca_net::{self as net, Inbound};
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::{Session, Wait};

/// Where the world's Zenoh session attaches.
#[derive(Debug, Clone)]
pub enum Attach {
    /// Embed a router listening here (agents connect to it).
    Listen(String),
    /// Join an existing router (a user's own `zenohd`) as a client.
    Connect(String),
}

impl Attach {
    /// The endpoint agents on this machine should connect to.
    pub fn agent_endpoint(&self) -> String {
        match self {
            Attach::Listen(ep) => ep.replace("0.0.0.0", "127.0.0.1").replace("[::]", "[::1]"),
            Attach::Connect(ep) => ep.clone(),
        }
    }
}

/// A free TCP port on loopback for the embedded router (bound, read, released),
/// as a `tcp/` or `tls/` endpoint.
pub fn free_loopback_endpoint(scheme: &str) -> Result<String> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").context("finding a free loopback port")?;
    Ok(format!("{scheme}/127.0.0.1:{}", l.local_addr().context("reading the bound port")?.port()))
}

pub struct WorldNet {
    pub session: Session,
    pub keys: Keys,
    pub attach: Attach,
    rx: net::Outflow,
    _subs: Vec<Subscriber<()>>,
    _queryable: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
    /// Each cooperative vehicle's `truth/<id>`, the key of its every tick, by id: the roster.
    vehicles: BTreeMap<u32, Publisher<'static>>,
    /// Intruders' `state/<id>` (the world announces them), by id.
    intruders: BTreeMap<u32, Publisher<'static>>,
    pub presence: Presence,
    /// Presence changes not yet written to `events.csv`.
    changes: Vec<PresenceChange>,
    /// The encoded manifest of the whole run: the answer to a query that
    /// names no vehicle of the roster.
    manifest: Vec<u8>,
    /// The run, for the manifests of single vehicles (`?vehicle=<id>`).
    scenario: Scenario,
}

impl WorldNet {
    /// Opens the session and declares everything a run needs, once.
    /// `options` carry TLS and the access control the embedded router enforces.
    pub fn open(scenario: &Scenario, run: &str, attach: Attach, options: &net::SessionOptions) -> Result<Self> {
        let keys = Keys::new(run)?;
        let (config, what) = match &attach {
            Attach::Listen(ep) => (net::router_config(ep, options)?, format!("listen on {ep}")),
            Attach::Connect(ep) => (net::client_config(ep, options)?, ep.clone()),
        };
        let session = net::open_within(config, std::time::Duration::from_secs(30), &what)?;
        let (tx, rx) = net::inflow();
        net::interrupt_into(&tx)?;
        let manifest = encode(&Message::Manifest(Manifest { run: run.to_string(), scenario_toml: scenario.to_toml() }));
        // The callback only hands the query over; `next` replies (callbacks never block).
        let query_tx = tx.clone();
        let queryable = session
            .declare_queryable(keys.manifest())
            .callback(move |query| query_tx.query(query))
            .wait()
            .map_err(|e| anyhow!("declaring the manifest queryable {}: {e}", keys.manifest()))?;
        let subs = vec![
            net::forward(&session, &keys.state_all(), &tx)?,
            net::forward(&session, &keys.cmd_all(), &tx)?,
            net::forward_liveliness(&session, &keys.alive_all(), &tx)?,
        ];
        let token = session
            .liveliness()
            .declare_token(keys.world())
            .wait()
            .map_err(|e| anyhow!("declaring liveliness {}: {e}", keys.world()))?;
        let mut vehicles = BTreeMap::new();
        for id in scenario.vehicle_ids() {
            vehicles.insert(id, net::tick_publisher(&session, keys.truth(id), true)?);
        }
        let mut intruders = BTreeMap::new();
        for t in &scenario.intruders {
            intruders.insert(t.id, net::tick_publisher(&session, keys.state(t.id), false)?);
        }
        Ok(WorldNet {
            presence: Presence::new(scenario.vehicle_ids()),
            session,
            keys,
            attach,
            rx,
            _subs: subs,
            _queryable: queryable,
            _token: token,
            vehicles,
            intruders,
            changes: Vec::new(),
            manifest,
            scenario: scenario.clone(),
        })
    }

    /// Sends vehicle `id`'s agent a tick message on `truth/<id>`: a step (a
    /// lockstep or a realtime relay tick) or a truth (a realtime direct tick).
    pub fn send_to(&self, id: u32, m: &Message) -> Result<(), FleetAbort> {
        let truth =
            self.vehicles.get(&id).ok_or(FleetAbort::Unsupported("a message for a vehicle outside the roster"))?;
        net::publish(truth, encode(m)).map_err(abort)
    }

    /// Direct link: the world announces the states of intruders and of
    /// vehicles without an agent itself.
    pub fn announce(&self, s: &StateReport) -> Result<(), FleetAbort> {
        let payload = encode(&Message::State(*s));
        match self.intruders.get(&s.id) {
            Some(p) => net::publish(p, payload),
            None => net::put(&self.session, &self.keys.state(s.id), payload),
        }
        .map_err(abort)
    }

    pub fn end_run(&self) -> Result<()> {
        Ok(net::put(&self.session, &self.keys.control(), encode(&Message::Control(Control::End)))?)
    }

    /// The next message from an agent before `deadline`; `None` when it passes,
    /// or early after a presence change (handled here) so the caller can look
    /// again at whom it waits for. Malformed payloads are counted in `drops`.
    pub fn next(&mut self, deadline: Instant, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        loop {
            // A steady stream of payloads must not hold a phase open: the deadline wins.
            if Instant::now() >= deadline {
                return Ok(None);
            }
            let inbound = self.rx.recv_deadline(deadline);
            count_refused(&self.rx, drops);
            let Some(inbound) = inbound else { return Ok(None) };
            match inbound {
                Inbound::Interrupted => return Err(FleetAbort::Interrupted),
                // The world answers nothing in Zenoh's callbacks: no one wakes it.
                Inbound::Wake => {}
                Inbound::Query(query) => self.answer_manifest(&query),
                // A presence change wakes the caller: whoever it waits for may have gone.
                Inbound::Joined { key } => {
                    self.on_presence(&key, true, drops);
                    return Ok(None);
                }
                Inbound::Left { key } => {
                    self.on_presence(&key, false, drops);
                    return Ok(None);
                }
                Inbound::Data { key, payload } => match self.check(&key, &payload) {
                    Ok(Some(m)) => return Ok(Some(m)),
                    Ok(None) => {}
                    Err(reason) => drops.count(reason),
                },
            }
        }
    }

    /// Answers a manifest query: the run as the named vehicle needs it, or
    /// the whole run when the query names no vehicle of the roster (so an
    /// agent with a wrong id still learns which ids there are).
    fn answer_manifest(&self, query: &zenoh::query::Query) {
        let own = query.parameters().get(MANIFEST_VEHICLE).and_then(|id| id.parse().ok());
        let payload = match own.and_then(|id| self.scenario.for_vehicle(id)) {
            Some(s) => {
                encode(&Message::Manifest(Manifest { run: self.keys.run().to_string(), scenario_toml: s.to_toml() }))
            }
            None => self.manifest.clone(),
        };
        if let Err(e) = query.reply(self.keys.manifest(), payload).wait() {
            tracing::warn!("answering a manifest query: {e}");
        }
    }

    /// An agent's message, checked against the key it came on and the roster.
    fn check(&self, key: &str, payload: &[u8]) -> Result<Option<FromAgent>, DropReason> {
        let (key_id, _) = self.keys.id_of(key).ok_or(DropReason::BadKey)?;
        let topic = self.keys.topic(key);
        let message = decode_on(topic, payload).map_err(|e| {
            tracing::debug!("dropping a payload on {key}: {e}");
            e.counter()
        })?;
        if !matches!(topic, Topic::State(_) | Topic::Cmd(_)) {
            return Err(DropReason::UnexpectedMessage);
        }
        if !self.vehicles.contains_key(&key_id) {
            return Err(DropReason::UnknownId);
        }
        if !self.presence.is_live(key_id) {
            return Err(DropReason::NotAdmitted);
        }
        Ok(from_agent(message))
    }

    fn on_presence(&mut self, key: &str, joined: bool, drops: &mut DropCounts) {
        let Some((id, Some(session))) = self.keys.id_of(key) else {
            drops.count(DropReason::BadKey);
            return;
        };
        let change = if joined { self.presence.joined(id, &session) } else { self.presence.left(id, &session) };
        let answer = match &change {
            PresenceChange::Admitted { id, session } => {
                tracing::info!("admitted vehicle {id} (session {session})");
                Some(Admission { id: *id, session: session.clone(), refused: None })
            }
            PresenceChange::Refused { id, session, reason } => {
                tracing::warn!("refusing a claim: {reason}");
                Some(Admission { id: *id, session: session.clone(), refused: Some(reason.clone()) })
            }
            PresenceChange::Left { id, .. } => {
                tracing::warn!("agent of vehicle {id} left; its vehicle flies on its last command");
                None
            }
            PresenceChange::Nothing => None,
        };
        if let Some(a) = answer {
            if let Err(e) = net::put(&self.session, &self.keys.admission(a.id), encode(&Message::Admission(a))) {
                tracing::warn!("{e:#}");
            }
        }
        if change != PresenceChange::Nothing {
            self.changes.push(change);
        }
    }

    /// Presence changes since the last call, as `(id, kind, detail)` of `events.csv`.
    pub fn drain_presence(&mut self) -> Vec<(u32, EventKind, String)> {
        self.changes
            .drain(..)
            .filter_map(|c| match c {
                PresenceChange::Admitted { id, session } => {
                    Some((id, EventKind::AgentJoined, format!("session {session}")))
                }
                PresenceChange::Refused { id, reason, .. } => Some((id, EventKind::AgentRefused, reason)),
                PresenceChange::Left { id, session } => {
                    Some((id, EventKind::AgentLeft, format!("session {session}; flies on its last command")))
                }
                PresenceChange::Nothing => None,
            })
            .collect()
    }

    /// Waits until every vehicle of the roster has an admitted agent.
    /// `check` is called between waits (e.g. to notice a spawned agent that exited).
    pub fn wait_roster(
        &mut self,
        deadline: Instant,
        drops: &mut DropCounts,
        mut check: impl FnMut() -> Result<()>,
    ) -> Result<()> {
        loop {
            if self.presence.missing().is_empty() {
                return Ok(());
            }
            check()?;
            if Instant::now() >= deadline {
                anyhow::bail!(
                    "run {}: no agent joined for vehicle(s) {:?} in time (start them with `uavca-agent --id N --connect {}`)",
                    self.keys.run(),
                    self.presence.missing(),
                    self.attach.agent_endpoint()
                );
            }
            let slice = (Instant::now() + std::time::Duration::from_millis(100)).min(deadline);
            if let Some(m) = self.next(slice, drops).map_err(|e| anyhow!("{e}"))? {
                tracing::debug!("message before the start from vehicle {}: dropped", m.id());
                drops.count(DropReason::BeforeStart);
            }
        }
    }
}

fn abort(e: net::NetError) -> FleetAbort {
    FleetAbort::Transport(std::sync::Arc::new(e))
}

/// Counts what the bounded channel refused as the world's drops.
fn count_refused(rx: &net::Outflow, drops: &mut DropCounts) {
    rx.take_refused().count_into(drops);
}
