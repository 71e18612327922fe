//! The agent loop: one vehicle, its own process. Fetch the manifest, claim
//! the id, then answer the world tick by tick with the shared [`Pilot`].

use crate::net::{self, DropCounts, Inbound};
use anyhow::{anyhow, bail, Context, Result};
use std::time::{Duration, Instant};
use uavca_common::keys::Keys;
use uavca_common::pilot::Pilot;
use uavca_common::scenario::{Clock, LinkMode};
use uavca_common::wire::{decode, encode, Control, Message};
use uavca_common::Scenario;
use zenoh::{Session, Wait};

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
    /// Longest silence from the world during a run before giving up.
    pub idle: Duration,
}

/// Finds the run's manifest: the named run, or the only one there is.
fn fetch_manifest(session: &Session, cfg: &AgentConfig, deadline: Instant) -> Result<(Keys, Scenario)> {
    let selector = match &cfg.run {
        Some(run) => Keys::new(run)?.manifest(),
        None => Keys::manifest_any(),
    };
    let where_ = || format!("run {} at {}", cfg.run.as_deref().unwrap_or("(any)"), cfg.connect);
    loop {
        let remaining = deadline.saturating_duration_since(Instant::now());
        if remaining.is_zero() {
            bail!("no world found for {} within {:.0} s", where_(), cfg.wait.as_secs_f64());
        }
        let replies = session
            .get(selector.as_str())
            .timeout(remaining.min(Duration::from_secs(1)))
            .wait()
            .map_err(|e| anyhow!("querying {selector}: {e}"))?;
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
                let (scenario, _) =
                    Scenario::parse(&m.scenario_toml, &[]).context("the world's manifest is not a valid scenario")?;
                return Ok((keys, scenario));
            }
            _ => bail!(
                "several runs at {}: {}; choose one with --run",
                cfg.connect,
                found.iter().map(|m| m.run.as_str()).collect::<Vec<_>>().join(", ")
            ),
        }
    }
}

/// Flies one vehicle until the world ends the run.
pub fn fly(cfg: AgentConfig) -> Result<()> {
    let deadline = Instant::now() + cfg.wait;
    let what = format!("{} (run {})", cfg.connect, cfg.run.as_deref().unwrap_or("(any)"));
    let session = net::open_within(net::client_config(&cfg.connect)?, cfg.wait, &what)?;
    let (keys, scenario) = fetch_manifest(&session, &cfg, deadline)?;
    let run = keys.run().to_string();
    let mut pilot = Pilot::new(&scenario, cfg.id).with_context(|| format!("joining run {run}"))?;
    let realtime = scenario.sim.clock == Clock::Realtime;
    let direct = scenario.link.mode == LinkMode::Direct;

    let (tx, rx) = flume::unbounded();
    net::interrupt_into(tx.clone())?;
    let _subs = [
        net::forward(&session, &keys.truth(cfg.id), tx.clone())?,
        net::forward(&session, &keys.picture(cfg.id), tx.clone())?,
        net::forward(&session, &keys.admission(cfg.id), tx.clone())?,
        net::forward(&session, &keys.control(), tx.clone())?,
    ];
    let _direct = if direct { Some(net::forward(&session, &keys.state_all(), tx.clone())?) } else { None };
    let _world = net::forward_liveliness(&session, &keys.world(), tx.clone())?;
    let state_pub = net::tick_publisher(&session, keys.state(cfg.id), !(realtime && direct))?;
    let cmd_pub = net::tick_publisher(&session, keys.cmd(cfg.id), true)?;

    // Claim the id; the world admits the first live claim and refuses others.
    let zid = session.zid().to_string();
    let _token = session
        .liveliness()
        .declare_token(keys.alive(cfg.id, &zid))
        .wait()
        .map_err(|e| anyhow!("declaring liveliness {}: {e}", keys.alive(cfg.id, &zid)))?;
    let mut drops = DropCounts::default();
    let admission_deadline = Instant::now() + cfg.wait.max(Duration::from_secs(5));
    loop {
        match rx.recv_deadline(admission_deadline) {
            Err(_) => {
                bail!("the world of run {run} did not admit vehicle {} within {:.0} s", cfg.id, cfg.wait.as_secs_f64())
            }
            Ok(Inbound::Interrupted) => bail!("interrupted"),
            Ok(Inbound::Data { payload, .. }) => match decode(&payload) {
                Ok(Message::Admission(a)) if a.id == cfg.id && a.session == zid => match a.refused {
                    None => break,
                    Some(reason) => bail!("vehicle {} refused by run {run}: {reason}", cfg.id),
                },
                // The world sends ticks only to admitted agents: anything else is not ours.
                Ok(_) => {}
                Err(e) => drops.count(e.counter()),
            },
            Ok(_) => {}
        }
    }
    tracing::info!(id = cfg.id, run, "admitted");

    let mut pending = Vec::new();
    let send = |publisher: &zenoh::pubsub::Publisher<'static>, m: &Message| {
        publisher.put(encode(m)).wait().map_err(|e| anyhow!("publishing for vehicle {}: {e}", cfg.id))
    };
    loop {
        let inbound = match rx.recv_timeout(cfg.idle) {
            Ok(i) => i,
            // Silence is normal once our vehicle has arrived (the world sends it
            // nothing until the end): keep waiting while the world is alive.
            Err(_) if world_alive(&session, &keys, cfg.idle) => continue,
            Err(_) => {
                bail!("no word from the world of run {run} for {:.0} s, and it does not answer", cfg.idle.as_secs_f64())
            }
        };
        let payload = match inbound {
            Inbound::Interrupted => bail!("interrupted"),
            Inbound::Left { .. } => bail!("the world of run {run} left before the end of the run"),
            Inbound::Joined { .. } | Inbound::Query(_) => continue,
            Inbound::Data { payload, .. } => payload,
        };
        let message = match decode(&payload) {
            Ok(m) => m,
            Err(e) => {
                tracing::warn!("dropping a payload: {e}");
                drops.count(e.counter());
                continue;
            }
        };
        match message {
            Message::Truth(truth) if truth.id == cfg.id => {
                let state = pilot.on_truth(&truth);
                send(&state_pub, &Message::State(state))?;
                if realtime {
                    // Realtime: act at once on the newest information there is.
                    if let Some(reply) = pilot.on_picture(&std::mem::take(&mut pending)) {
                        send(&cmd_pub, &Message::Command(reply))?;
                    }
                }
            }
            Message::Picture { states, .. } if realtime => pending.extend(states),
            Message::Picture { states, .. } => {
                // A picture before any truth (joined mid-tick) has no tick to answer.
                if let Some(reply) = pilot.on_picture(&states) {
                    send(&cmd_pub, &Message::Command(reply))?;
                }
            }
            Message::State(s) if direct && s.id != cfg.id => pending.push(s),
            Message::State(_) => {}
            Message::Step { truth, picture } if truth.id == cfg.id => {
                let state = pilot.on_truth(&truth);
                if let Some(command) = pilot.on_picture(&picture) {
                    send(&cmd_pub, &Message::StepReply { state, command })?;
                }
            }
            Message::Control(Control::End) => {
                tracing::info!(id = cfg.id, ?drops, nonsense_ticks = pilot.dropped(), "run over");
                return Ok(());
            }
            Message::Admission(_) => {}
            other => {
                tracing::warn!("dropping an unexpected message: {other:?}");
                drops.count("unexpected");
            }
        }
    }
}

/// Is the world's liveliness token still there? Asked with a timeout.
fn world_alive(session: &Session, keys: &Keys, timeout: Duration) -> bool {
    match session.liveliness().get(keys.world()).timeout(timeout.min(Duration::from_secs(5))).wait() {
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
