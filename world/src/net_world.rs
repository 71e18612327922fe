//! The world's side of Zenoh: the router (embedded or joined), the manifest
//! queryable, presence, the per-vehicle publishers, and the one inbound
//! channel every wait reads with a deadline.

use crate::presence::{Presence, PresenceChange};
use anyhow::{anyhow, Context, Result};
use std::collections::BTreeMap;
use std::time::Instant;
use uavca_agent::net::{self, DropCounts, Inbound};
use uavca_common::keys::Keys;
use uavca_common::messages::{CommandReply, StateReport};
use uavca_common::record::EventRow;
use uavca_common::wire::{decode, encode, Admission, Control, Manifest, Message};
use uavca_common::world_core::FleetAbort;
use uavca_common::Scenario;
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

/// A free TCP port on loopback for the embedded router (bound, read, released).
pub fn free_loopback_endpoint() -> Result<String> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").context("finding a free loopback port")?;
    Ok(format!("tcp/127.0.0.1:{}", l.local_addr().context("reading the bound port")?.port()))
}

/// A message from an agent, checked against the key it came on.
#[derive(Debug)]
pub enum FromAgent {
    State(StateReport),
    Command(CommandReply),
    StepReply(StateReport, CommandReply),
}

impl FromAgent {
    pub fn tick(&self) -> u64 {
        match self {
            FromAgent::State(s) => s.tick,
            FromAgent::Command(c) | FromAgent::StepReply(_, c) => c.tick,
        }
    }
    pub fn id(&self) -> u32 {
        match self {
            FromAgent::State(s) => s.id,
            FromAgent::Command(c) | FromAgent::StepReply(_, c) => c.id,
        }
    }
}

pub struct WorldNet {
    pub session: Session,
    pub keys: Keys,
    pub attach: Attach,
    rx: flume::Receiver<Inbound>,
    _subs: Vec<Subscriber<()>>,
    _queryable: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
    truth: BTreeMap<u32, Publisher<'static>>,
    picture: BTreeMap<u32, Publisher<'static>>,
    state: BTreeMap<u32, Publisher<'static>>,
    pub presence: Presence,
    pub drops: DropCounts,
    /// Presence changes not yet written to `events.csv`.
    changes: Vec<PresenceChange>,
    /// The encoded manifest, the answer to every manifest query.
    manifest: Vec<u8>,
}

impl WorldNet {
    /// Opens the session and declares everything a run needs, once.
    pub fn open(scenario: &Scenario, run: &str, attach: Attach) -> Result<Self> {
        let keys = Keys::new(run)?;
        let (config, what) = match &attach {
            Attach::Listen(ep) => (net::router_config(ep)?, format!("listen on {ep}")),
            Attach::Connect(ep) => (net::client_config(ep)?, ep.clone()),
        };
        let session = net::open_within(config, std::time::Duration::from_secs(30), &what)?;
        let (tx, rx) = flume::unbounded();
        net::interrupt_into(tx.clone())?;
        let manifest = encode(&Message::Manifest(Manifest { run: run.to_string(), scenario_toml: scenario.to_toml() }));
        // The callback only hands the query over; `next` replies (callbacks never block).
        let query_tx = tx.clone();
        let queryable = session
            .declare_queryable(keys.manifest())
            .callback(move |query| {
                let _ = query_tx.send(Inbound::Query(query));
            })
            .wait()
            .map_err(|e| anyhow!("declaring the manifest queryable {}: {e}", keys.manifest()))?;
        let subs = vec![
            net::forward(&session, &keys.state_all(), tx.clone())?,
            net::forward(&session, &keys.cmd_all(), tx.clone())?,
            net::forward_liveliness(&session, &keys.alive_all(), tx)?,
        ];
        let token = session
            .liveliness()
            .declare_token(keys.world())
            .wait()
            .map_err(|e| anyhow!("declaring liveliness {}: {e}", keys.world()))?;
        let mut truth = BTreeMap::new();
        let mut picture = BTreeMap::new();
        for id in scenario.vehicle_ids() {
            truth.insert(id, net::tick_publisher(&session, keys.truth(id), true)?);
            picture.insert(id, net::tick_publisher(&session, keys.picture(id), true)?);
        }
        let mut state = BTreeMap::new();
        for i in 0..scenario.intruders.len() {
            let id = scenario.intruder_id(i);
            state.insert(id, net::tick_publisher(&session, keys.state(id), false)?);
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
            truth,
            picture,
            state,
            drops: DropCounts::default(),
            changes: Vec::new(),
            manifest,
        })
    }

    fn publish(map: &BTreeMap<u32, Publisher<'static>>, id: u32, m: &Message) -> Result<(), FleetAbort> {
        let p = map.get(&id).ok_or_else(|| FleetAbort(format!("no publisher for vehicle {id}")))?;
        p.put(encode(m)).wait().map_err(|e| FleetAbort(format!("publishing to vehicle {id}: {e}")))
    }

    pub fn send_truth(&self, id: u32, m: &Message) -> Result<(), FleetAbort> {
        Self::publish(&self.truth, id, m)
    }

    pub fn send_picture(&self, id: u32, m: &Message) -> Result<(), FleetAbort> {
        Self::publish(&self.picture, id, m)
    }

    /// Direct link: the world announces the states of intruders and of
    /// vehicles without an agent itself.
    pub fn send_state_for(&self, s: &StateReport) -> Result<(), FleetAbort> {
        match self.state.get(&s.id) {
            Some(p) => p
                .put(encode(&Message::State(*s)))
                .wait()
                .map_err(|e| FleetAbort(format!("publishing state {}: {e}", s.id))),
            None => net::put(&self.session, &self.keys.state(s.id), encode(&Message::State(*s)))
                .map_err(|e| FleetAbort(format!("{e:#}"))),
        }
    }

    pub fn end_run(&self) -> Result<()> {
        net::put(&self.session, &self.keys.control(), encode(&Message::Control(Control::End)))
    }

    /// The next message from an agent before `deadline` (`None` when it passes).
    /// Presence changes are handled on the way; malformed payloads are counted and dropped.
    pub fn next(&mut self, deadline: Instant) -> Result<Option<FromAgent>, FleetAbort> {
        loop {
            let inbound = match self.rx.recv_deadline(deadline) {
                Ok(i) => i,
                Err(_) => return Ok(None),
            };
            match inbound {
                Inbound::Interrupted => return Err(FleetAbort("interrupted".into())),
                Inbound::Query(query) => {
                    if let Err(e) = query.reply(self.keys.manifest(), self.manifest.clone()).wait() {
                        tracing::warn!("answering a manifest query: {e}");
                    }
                }
                Inbound::Joined { key } => self.on_presence(&key, true),
                Inbound::Left { key } => self.on_presence(&key, false),
                Inbound::Data { key, payload } => {
                    if let Some(m) = self.check(&key, &payload) {
                        return Ok(Some(m));
                    }
                }
            }
        }
    }

    fn check(&mut self, key: &str, payload: &[u8]) -> Option<FromAgent> {
        let Some((key_id, _)) = self.keys.id_of(key) else {
            self.drops.count("bad_key");
            return None;
        };
        let message = match decode(payload) {
            Ok(m) => m,
            Err(e) => {
                tracing::debug!("dropping a payload on {key}: {e}");
                self.drops.count(e.counter());
                return None;
            }
        };
        let m = match message {
            Message::State(s) => FromAgent::State(s),
            Message::Command(c) => FromAgent::Command(c),
            Message::StepReply { state, command } if state.id == command.id && state.tick == command.tick => {
                FromAgent::StepReply(state, command)
            }
            _ => {
                self.drops.count("unexpected_message");
                return None;
            }
        };
        if self.truth.contains_key(&key_id) || self.state.contains_key(&key_id) {
            if m.id() != key_id {
                self.drops.count("id_mismatch");
                return None;
            }
            // The world's own intruder broadcasts (direct link) come back to it: not an agent's.
            if self.state.contains_key(&key_id) {
                return None;
            }
            Some(m)
        } else {
            self.drops.count("unknown_id");
            None
        }
    }

    fn on_presence(&mut self, key: &str, joined: bool) {
        let Some((id, Some(session))) = self.keys.id_of(key) else {
            self.drops.count("bad_key");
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

    /// Presence changes since the last call, as `events.csv` rows.
    pub fn drain_events(&mut self, tick: u64, t: f64) -> Vec<EventRow> {
        self.changes
            .drain(..)
            .filter_map(|c| {
                let (id, kind, detail) = match c {
                    PresenceChange::Admitted { id, session } => (id, "agent_joined", format!("session {session}")),
                    PresenceChange::Refused { id, reason, .. } => (id, "agent_refused", reason),
                    PresenceChange::Left { id, session } => {
                        (id, "agent_left", format!("session {session}; flies on its last command"))
                    }
                    PresenceChange::Nothing => return None,
                };
                Some(EventRow { tick, t, id, kind, other: String::new(), detail })
            })
            .collect()
    }

    /// Waits until every vehicle of the roster has an admitted agent.
    /// `check` is called between waits (e.g. to notice a spawned agent that exited).
    pub fn wait_roster(&mut self, deadline: Instant, mut check: impl FnMut() -> Result<()>) -> Result<()> {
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
            if let Some(m) = self.next(slice).map_err(|e| anyhow!("{e}"))? {
                tracing::debug!("message before the start from vehicle {}: dropped", m.id());
                self.drops.count("before_start");
            }
        }
    }
}
