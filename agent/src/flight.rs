//! The agent's tick path under the lockstep clock: every tick message (truth,
//! picture, a neighbour's state) is checked, handed to [`AgentCore`] and
//! answered inside Zenoh's own callback, with no hop through the loop's
//! channel. The loop keeps what is rare (the end, the world's liveliness,
//! silence; under the realtime clock also the ticks) and learns from here
//! when the run must end. The admission always comes through here.

use crate::error::AgentError;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};
use uavca_common::engine::agent_core::{AgentAction, AgentCore};
use uavca_common::engine::pilot::RosterChange;
use uavca_common::proto::drops::DropReason;
use uavca_common::proto::keys::Keys;
use uavca_common::proto::wire::{decode_on, encode, fits, Message};
use uavca_net::{self as net, Inbound, Inflow};
use zenoh::pubsub::Publisher;

/// What the callbacks and the loop share for one vehicle.
pub struct Flight {
    core: Mutex<AgentCore>,
    keys: Keys,
    state: Publisher<'static>,
    cmd: Publisher<'static>,
    /// This agent's Zenoh session id: an admission names it.
    zid: String,
    /// Ticks are answered only once the world has admitted this agent
    /// (before that, what arrives is not ours: the world ticks admitted agents
    /// only). The admission comes through here too, so that it is read before
    /// the first tick that follows it on the same link.
    admitted: AtomicBool,
    /// The world's refusal of this claim, for the loop to report.
    refused: Mutex<Option<String>>,
    /// Nanoseconds after `epoch` of the last message handled: the loop's
    /// sign that the world still speaks.
    last_heard: AtomicU64,
    epoch: Instant,
    /// The first error a callback met (a failed publish), for the loop to end on.
    failure: Mutex<Option<AgentError>>,
    /// The core ended the run from a callback (no tick message does today; the loop would follow).
    ended: AtomicBool,
    /// The loop's channel, to wake it when `failure` is set.
    wake: Inflow,
}

impl Flight {
    pub fn new(core: AgentCore, keys: Keys, zid: String, publishers: [Publisher<'static>; 2], wake: Inflow) -> Self {
        let [state, cmd] = publishers;
        Flight {
            core: Mutex::new(core),
            keys,
            zid,
            refused: Mutex::new(None),
            state,
            cmd,
            admitted: AtomicBool::new(false),
            last_heard: AtomicU64::new(0),
            epoch: Instant::now(),
            failure: Mutex::new(None),
            ended: AtomicBool::new(false),
            wake,
        }
    }

    /// The vehicle's core.
    pub fn core(&self) -> MutexGuard<'_, AgentCore> {
        lock(&self.core)
    }

    /// Has the world admitted this agent?
    pub fn admitted(&self) -> bool {
        self.admitted.load(Ordering::Acquire)
    }

    /// Why the world refused this agent's claim, if it did.
    pub fn refused(&self) -> Option<String> {
        lock(&self.refused).clone()
    }

    /// Before admission: the world's answer to this claim, if `message` is one.
    fn on_admission(&self, key: &str, message: Message) {
        let Message::Admission(a) = message else { return };
        if a.session != self.zid || !fits(self.keys.topic(key), &Message::Admission(a.clone())) {
            return;
        }
        match a.refused {
            None => {
                self.heard();
                self.admitted.store(true, Ordering::Release);
            }
            Some(reason) => *lock(&self.refused) = Some(reason),
        }
        self.wake.control(Inbound::Wake);
    }

    /// The world was heard from now (a message, or its liveliness answered).
    pub fn heard(&self) {
        let ns = u64::try_from(self.epoch.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.last_heard.store(ns, Ordering::Release);
    }

    /// How long since the last message handled (or the admission).
    pub fn silent_for(&self) -> Duration {
        let heard = Duration::from_nanos(self.last_heard.load(Ordering::Acquire));
        self.epoch.elapsed().saturating_sub(heard)
    }

    /// The error a callback met, once.
    pub fn take_failure(&self) -> Option<AgentError> {
        lock(&self.failure).take()
    }

    /// Did a callback's message end the run?
    pub fn ended(&self) -> bool {
        self.ended.load(Ordering::Acquire)
    }

    /// A tick message (or, before admission, the admission) from Zenoh's
    /// callback: checked against its key, handled, answered. Never panics,
    /// never waits on the loop.
    pub fn on_sample(&self, key: &str, payload: Option<&[u8]>) {
        let Some(payload) = payload else {
            self.core().dropped(DropReason::Oversize);
            return;
        };
        if !self.admitted() {
            // The core's lock ends with this statement: none is held after it.
            let message = checked(&self.keys, &mut self.core(), key, payload);
            if let Some(m) = message {
                self.on_admission(key, m);
            }
            return;
        }
        match self.handle(key, payload) {
            Ok(false) => return,
            Ok(true) => self.ended.store(true, Ordering::Release),
            Err(e) => {
                lock(&self.failure).get_or_insert(e);
            }
        }
        self.wake.control(Inbound::Wake);
    }

    /// One tick message, by a callback or by the loop: checked against its
    /// key, handed to the core, its answer published. `Ok(true)` when the run
    /// ended; a message that does not pass the check is counted and ignored.
    pub fn handle(&self, key: &str, payload: &[u8]) -> Result<bool, AgentError> {
        let mut core = self.core();
        let Some(message) = checked(&self.keys, &mut core, key, payload) else { return Ok(false) };
        self.heard();
        let action = core.handle(message);
        log_roster(&mut core);
        // Published without the core held: a publish may wait for the link,
        // and nothing else (a callback, the loop's idle check, Ctrl-C) may
        // wait on the core meanwhile. Under lockstep the world sends the next
        // tick only after this answer, so answers cannot overtake.
        drop(core);
        self.act(action)
    }

    /// Publishes what the core answered; `Ok(true)` when the run ended.
    fn act(&self, action: AgentAction) -> Result<bool, AgentError> {
        match action {
            AgentAction::End => Ok(true),
            AgentAction::Send(out) => {
                for m in &out {
                    let publisher = if matches!(m, Message::State(_)) { &self.state } else { &self.cmd };
                    net::publish(publisher, encode(m))?;
                }
                Ok(false)
            }
        }
    }
}

/// `m` locked. A callback that panicked holding it (a bug) must not take the
/// loop down with it: what it guards is used as it was left.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// `payload` decoded, if it is a valid message that belongs on `key`;
/// otherwise counted in the core's drops.
fn checked(keys: &Keys, core: &mut AgentCore, key: &str, payload: &[u8]) -> Option<Message> {
    // A valid message on a key it does not belong on is a forgery (a neighbour's
    // `state/j` carrying a truth or an End): dropped, whoever may publish there.
    decode_on(keys.topic(key), payload)
        .map_err(|e| {
            // Debug, not warn: a flood of junk must not become a flood of log lines.
            tracing::debug!("dropping a payload on {key}: {e}");
            core.dropped(e.counter());
        })
        .ok()
}

/// Logs the neighbours this agent forgot or heard again since the last
/// call: where a partition or a lost neighbour shows (`RUST_LOG=uavca_agent=info`).
fn log_roster(core: &mut AgentCore) {
    let own = core.id();
    for change in core.take_roster_changes() {
        match change {
            RosterChange::Heard { id } => tracing::debug!(id = own, "neighbour {id} heard"),
            RosterChange::Forgotten { id, silent, at } => {
                tracing::info!(id = own, "neighbour {id} forgotten at t={at:.2} s: not heard for {silent:.2} s")
            }
            RosterChange::HeardAgain { id, at } => {
                tracing::info!(id = own, "neighbour {id} heard again at t={at:.2} s")
            }
        }
    }
}
