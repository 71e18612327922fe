//! The one tick loop (docs/MODEL.md §7): it drives a [`WorldCore`] against
//! any [`Transport`] (the in-process fleet on a virtual clock, or Zenoh on the
//! wall clock), under either clock. What differs between the clocks is a
//! parameter: when a tick's gathering ends ([`Pace`]) and how the link keys
//! its deliveries ([`LinkClock`]). Accepting and checking states, relaying
//! them, holding missing commands and recording events exist once, in
//! [`WorldCore`], and are called from here only.

use crate::proto::drops::{DropCounts, DropReason};

use crate::engine::link::LinkClock;
use crate::engine::world_core::{Answer, WorldCore};
use crate::model::by_id::position_by_id;
use crate::model::scenario::{Clock, LinkMode, Scenario};
use crate::proto::to_agent::Truth;
use crate::proto::to_world::{CommandReply, FromAgent, StateReport};
use crate::proto::wire::Message;
use crate::record::events::EventKind;
use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet};

/// What made a transport or a sink give up, kept whole: the error and its causes.
pub type Cause = std::sync::Arc<dyn std::error::Error + Send + Sync>;

/// The transport gave up (interrupted, or it could not send): the run stops.
#[derive(Debug, Clone, thiserror::Error)]
pub enum FleetAbort {
    #[error("interrupted")]
    Interrupted,
    /// The transport could not send a tick's messages.
    #[error("{}", Chain(&**.0))]
    Transport(Cause),
    #[error("{0}")]
    Unsupported(&'static str),
    /// The records of a tick could not be kept (e.g. the disk is full).
    #[error("{}", Chain(&**.0))]
    Record(Cause),
}

/// An error and each of its causes, joined by `: ` (as `anyhow` prints `{:#}`).
struct Chain<'a>(&'a (dyn std::error::Error + 'static));

impl std::fmt::Display for Chain<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)?;
        let mut cause = self.0.source();
        while let Some(c) = cause {
            write!(f, ": {c}")?;
            cause = c.source();
        }
        Ok(())
    }
}

/// Sees the world after each tick closes: the run folder takes the tick's
/// records there and writes them as the run flies.
pub trait TickSink {
    fn tick_closed(&mut self, core: &mut WorldCore) -> Result<(), FleetAbort>;
}

/// Keeps every record in the world (tests and in-memory callers read `rows()`).
pub struct KeepInWorld;

impl TickSink for KeepInWorld {
    fn tick_closed(&mut self, _: &mut WorldCore) -> Result<(), FleetAbort> {
        Ok(())
    }
}

/// When a tick's gathering ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pace {
    /// Each phase ends when every live agent has answered, or after
    /// `timeout` nanoseconds on the transport's clock.
    Lockstep { timeout: u64 },
    /// Tick k is the window `[k dt, (k + 1) dt)` of the transport's clock.
    Realtime,
}

impl Pace {
    /// The pace of a scenario's clock; `timeout` is lockstep's phase timeout [ns].
    pub fn of(scenario: &Scenario, timeout: u64) -> Pace {
        match scenario.sim.clock {
            Clock::Lockstep => Pace::Lockstep { timeout },
            Clock::Realtime => Pace::Realtime,
        }
    }

    /// How the link keys its deliveries under this pace.
    pub fn link_clock(self) -> LinkClock {
        match self {
            Pace::Lockstep { .. } => LinkClock::Ticks,
            Pace::Realtime => LinkClock::Nanos,
        }
    }
}

/// What the loop needs from the agents' side: send, receive with a
/// deadline, presence, and a clock. Times are nanoseconds since the run
/// started, on the transport's own clock (virtual in process, wall over Zenoh).
pub trait Transport {
    fn now(&self) -> u64;
    /// Sends a message to vehicle `id`'s agent.
    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort>;
    /// Sends a message the caller has no further use for (a transport in
    /// process hands it over instead of copying it).
    fn send_owned(&mut self, id: u32, message: Message) -> Result<(), FleetAbort> {
        self.send(id, &message)
    }
    /// Direct link: announces a state where the agents hear each other.
    fn announce(&mut self, state: &StateReport) -> Result<(), FleetAbort>;
    /// The next message from an agent, or `None` once the clock reaches
    /// `deadline` (or earlier, when presence changed: the loop looks again).
    /// Payloads that are not messages are counted in `drops`.
    fn next(&mut self, deadline: u64, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort>;
    /// Does a live agent fly vehicle `id` now?
    fn is_live(&self, id: u32) -> bool;
    /// Can an agent stop being live during a run? If not, the loop need not
    /// look again at who is live when `next` returns early.
    fn agents_can_leave(&self) -> bool {
        true
    }
    /// Presence changes since the last call: `(id, kind, detail)`.
    fn presence_events(&mut self) -> Vec<(u32, EventKind, String)> {
        Vec::new()
    }
}

/// Runs the whole flight: ticks until the duration is flown or every vehicle arrived.
pub fn run_ticks(core: &mut WorldCore, transport: &mut dyn Transport, pace: Pace) -> Result<(), FleetAbort> {
    run_ticks_into(core, transport, pace, &mut KeepInWorld)
}

/// [`run_ticks`], handing the world to `sink` after every tick.
pub fn run_ticks_into(
    core: &mut WorldCore,
    transport: &mut dyn Transport,
    pace: Pace,
    sink: &mut dyn TickSink,
) -> Result<(), FleetAbort> {
    debug_assert_eq!(core.link().clock(), pace.link_clock(), "the world's link must be keyed for its pace");
    record_presence(core, transport);
    while let Some(truths) = core.begin_tick() {
        match pace {
            Pace::Lockstep { timeout } => lockstep_tick(core, transport, &truths, timeout)?,
            Pace::Realtime => realtime_tick(core, transport, &truths)?,
        }
        record_presence(core, transport);
        sink.tick_closed(core)?;
    }
    core.finish();
    Ok(())
}

fn record_presence(core: &mut WorldCore, transport: &mut dyn Transport) {
    for (id, kind, detail) in transport.presence_events() {
        core.record(id, kind, detail);
    }
}

/// Sends each live vehicle its message for this tick; returns who was sent one.
fn send_each(
    transport: &mut dyn Transport,
    truths: &[Truth],
    mut make: impl FnMut(&Truth) -> Message,
) -> Result<BTreeSet<u32>, FleetAbort> {
    let mut sent = Vec::with_capacity(truths.len());
    for t in truths {
        if transport.is_live(t.id) {
            transport.send_owned(t.id, make(t))?;
            sent.push(t.id);
        }
    }
    // Built at once (the truths come by id): far cheaper than an insert per vehicle.
    Ok(sent.into_iter().collect())
}

/// Lockstep: gathers one `StepReply` of this tick from each of `waiting`,
/// until all are in, their agents are gone, or `deadline` passes.
fn gather(
    core: &mut WorldCore,
    transport: &mut dyn Transport,
    waiting: &BTreeSet<u32>,
    deadline: u64,
) -> Result<ById<FromAgent>, FleetAbort> {
    let tick = core.tick();
    // By id, with whether each is still awaited: a lookup per answer, no tree to
    // rebalance; each answer goes straight to its agent's slot of `got`.
    let mut awaited: Vec<(u32, bool)> = waiting.iter().map(|&id| (id, true)).collect();
    let mut left = awaited.len();
    let mut got: ById<FromAgent> = ById(waiting.iter().map(|&id| (id, None)).collect());
    // Each was live when sent to: where agents never leave, they still are.
    let mut look = transport.agents_can_leave();
    loop {
        // An agent that died is not waited for: its vehicle flies on its last command.
        if look {
            for (id, open) in awaited.iter_mut().filter(|(_, open)| *open) {
                if !transport.is_live(*id) {
                    *open = false;
                    left -= 1;
                }
            }
            look = false;
        }
        if left == 0 || transport.now() >= deadline {
            return Ok(got);
        }
        // `next` returns early when presence changed: only then look again
        // (not after every answer, a cost of N per answer).
        let Some(m) = transport.next(deadline, core.drops_mut())? else {
            look = transport.agents_can_leave();
            continue;
        };
        let slot = position_by_id(&awaited, m.id(), |(id, _)| *id).filter(|&k| awaited[k].1);
        if m.tick() != tick {
            core.dropped(DropReason::StaleTick);
        } else if !matches!(m, FromAgent::StepReply(..)) {
            // A lone state or command (a realtime agent's answer): not this tick's.
            core.dropped(DropReason::LateForItsPhase);
        } else if let Some(k) = slot {
            awaited[k].1 = false;
            left -= 1;
            got.0[k].1 = Some(m);
        } else {
            core.dropped(DropReason::DuplicateOrUnasked);
        }
    }
}

/// An agent's answer, or why there is none: its agent is live (missing) or gone (absent).
fn answer<T>(transport: &dyn Transport, id: u32, got: Option<T>) -> Answer<T> {
    match got {
        Some(x) => Answer::Got(x),
        None if transport.is_live(id) => Answer::Missing,
        None => Answer::Absent,
    }
}

/// Lockstep: checks the answers of every flying vehicle (intruders and
/// vehicles without an agent stand in with their truth) and, unless this
/// tick's states went into the link before the agents were asked, relays them.
fn accept_states(core: &mut WorldCore, transport: &dyn Transport, mut states: ById<StateReport>, relay: bool) {
    let checked: Vec<StateReport> = core
        .flying()
        .into_iter()
        .filter_map(|(id, cooperative)| {
            let a = if cooperative { answer(transport, id, states.take(id)) } else { Answer::Absent };
            core.check_state(id, a)
        })
        .collect();
    if relay {
        let tick = core.tick();
        core.relay(&checked, tick);
    }
}

fn command_answers(
    transport: &dyn Transport,
    truths: &[Truth],
    mut take: impl FnMut(u32) -> Option<CommandReply>,
) -> Vec<Answer<CommandReply>> {
    truths.iter().map(|t| answer(transport, t.id, take(t.id))).collect()
}

/// One phase's answers by agent id (each id once), sorted: a binary search
/// per lookup, where a map would build a tree of a thousand nodes twice a tick.
struct ById<T>(Vec<(u32, Option<T>)>);

impl<T> ById<T> {
    /// The answer of `id`, taken out (`None` when there is none, or it was taken).
    fn take(&mut self, id: u32) -> Option<T> {
        let k = position_by_id(&self.0, id, |(k, _)| *k)?;
        self.0[k].1.take()
    }
}

/// Lockstep tick k, one round trip (docs/MODEL.md §7): truth(k) and
/// picture(k) go out together (`Step`), state and command come back together
/// (`StepReply`). With a delay of at least one tick picture(k) holds only
/// states of earlier ticks; at zero delay it holds this tick's too, which the
/// world relays before it asks ([`WorldCore::relay_ahead`]), and the states
/// that come back are checked against them.
fn lockstep_tick(
    core: &mut WorldCore,
    transport: &mut dyn Transport,
    truths: &[Truth],
    timeout: u64,
) -> Result<(), FleetAbort> {
    let tick = core.tick();
    let ahead = core.delivers_within_tick();
    if ahead {
        core.relay_ahead();
    }
    let pictures = core.deliver(tick);
    let sent = send_each(transport, truths, |t| Message::Step { truth: *t, picture: pictures.picture_of(t.id) })?;
    let deadline = transport.now().saturating_add(timeout);
    let got = gather(core, transport, &sent, deadline)?;
    let (mut states, mut commands) = (Vec::with_capacity(got.0.len()), Vec::with_capacity(got.0.len()));
    for (id, m) in got.0 {
        if let Some(FromAgent::StepReply(s, c)) = m {
            states.push((id, Some(s)));
            commands.push((id, Some(c)));
        }
    }
    accept_states(core, transport, ById(states), !ahead);
    let mut commands = ById(commands);
    core.apply_commands(truths, command_answers(transport, truths, |id| commands.take(id)));
    Ok(())
}

/// Realtime: puts a checked state into the link now, or, direct link,
/// announces it when `announce` says the world speaks for the vehicle
/// (agents announce their own states there).
fn pass_on(
    core: &mut WorldCore,
    transport: &mut dyn Transport,
    state: StateReport,
    announce: bool,
) -> Result<(), FleetAbort> {
    if core.scenario().link.mode == LinkMode::Direct {
        return if announce { transport.announce(&state) } else { Ok(()) };
    }
    let now = transport.now();
    core.relay(&[state], now);
    Ok(())
}

/// Realtime: tick k is the window `[k dt, (k + 1) dt)` on the transport's
/// clock, on an absolute schedule (a slow tick does not shift the next ones).
/// Each truth goes out with what the relay delivered to its vehicle since the
/// last one (`Step`): a realtime agent uses what it holds only when its next
/// truth comes, so a delivery handed out as it fell due would change no
/// decision and cost the agent a message and a wake-up. States are checked as
/// they arrive (alone, or with their command in a `StepReply`); what is still
/// missing at the window's end is stood in for with the truth; a command for
/// an earlier tick is late.
fn realtime_tick(core: &mut WorldCore, transport: &mut dyn Transport, truths: &[Truth]) -> Result<(), FleetAbort> {
    let tick = core.tick();
    let end = tick.saturating_add(1).saturating_mul(core.dt_nanos());
    let sent = if core.scenario().link.mode == LinkMode::Direct {
        // The agents hear each other: the world relays nothing.
        send_each(transport, truths, |t| Message::Truth(*t))?
    } else {
        let pictures = core.deliver(transport.now());
        send_each(transport, truths, |t| Message::Step { truth: *t, picture: pictures.picture_of(t.id) })?
    };
    for (id, cooperative) in core.flying() {
        if !cooperative || !sent.contains(&id) {
            // Intruders, and vehicles whose agent is gone: the others keep
            // seeing them, as they would a non-cooperative aircraft.
            let stand_in = core.check_state(id, Answer::Absent).expect("flying");
            pass_on(core, transport, stand_in, true)?;
        }
    }
    let mut window = Window { tick, sent: &sent, states: BTreeSet::new(), commands: BTreeMap::new() };
    while transport.now() < end {
        let Some(m) = transport.next(end, core.drops_mut())? else { continue };
        match m {
            FromAgent::State(s) => window.take_state(core, transport, s)?,
            FromAgent::Command(c) => window.take_command(core, c),
            FromAgent::StepReply(s, c) => {
                window.take_state(core, transport, s)?;
                window.take_command(core, c);
            }
        }
    }
    // Whoever was asked and said nothing: the truth stands in (counted when
    // the agent is live). Direct link: neighbours may have heard the agent
    // itself, so the world does not speak for it.
    for &id in sent.difference(&window.states) {
        let stand_in = core.check_state(id, answer(transport, id, None)).expect("flying");
        pass_on(core, transport, stand_in, false)?;
    }
    let mut commands = window.commands;
    core.apply_commands(truths, command_answers(transport, truths, |id| commands.remove(&id)));
    Ok(())
}

/// What a realtime tick has heard so far from the agents it asked.
struct Window<'a> {
    tick: u64,
    sent: &'a BTreeSet<u32>,
    states: BTreeSet<u32>,
    commands: BTreeMap<u32, CommandReply>,
}

impl Window<'_> {
    /// An agent's state: the first of this tick from each agent asked is
    /// checked and passed on at once.
    fn take_state(
        &mut self,
        core: &mut WorldCore,
        transport: &mut dyn Transport,
        s: StateReport,
    ) -> Result<(), FleetAbort> {
        match s.tick.cmp(&self.tick) {
            Ordering::Less => core.dropped(DropReason::StaleTick),
            Ordering::Greater => core.dropped(DropReason::FutureTick),
            Ordering::Equal if self.sent.contains(&s.id) && self.states.insert(s.id) => {
                let checked = core.check_state(s.id, Answer::Got(s)).expect("flying");
                pass_on(core, transport, checked, false)?;
            }
            Ordering::Equal => core.dropped(DropReason::DuplicateOrUnasked),
        }
        Ok(())
    }

    /// An agent's command: this tick's first from each agent asked is kept;
    /// last tick's missing one is counted late.
    fn take_command(&mut self, core: &mut WorldCore, c: CommandReply) {
        match c.tick.cmp(&self.tick) {
            Ordering::Less => {
                if !core.command_late(&c) {
                    core.dropped(DropReason::StaleTick);
                }
            }
            Ordering::Greater => core.dropped(DropReason::FutureTick),
            Ordering::Equal if self.sent.contains(&c.id) && !self.commands.contains_key(&c.id) => {
                self.commands.insert(c.id, c);
            }
            Ordering::Equal => core.dropped(DropReason::DuplicateOrUnasked),
        }
    }
}
