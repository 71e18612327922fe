//! The realtime clock (SPEC 7): the world ticks on the wall clock at `dt`;
//! the relay forwards each state after its sampled delay in wall time; a
//! command that misses its tick is counted and the previous one holds.

use crate::net_world::{FromAgent, WorldNet};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};
use std::time::{Duration, Instant};
use uavca_common::link::LinkModel;
use uavca_common::messages::{CommandReply, StateReport};
use uavca_common::scenario::LinkMode;
use uavca_common::wire::Message;
use uavca_common::world_core::{Answer, FleetAbort, WorldCore};

/// A state in flight to one receiver, due at a wall-clock instant.
#[derive(Debug)]
struct InFlight {
    due: Instant,
    seq: u64,
    dst: u32,
    state: StateReport,
}

impl PartialEq for InFlight {
    fn eq(&self, o: &Self) -> bool {
        (self.due, self.seq) == (o.due, o.seq)
    }
}
impl Eq for InFlight {}
impl PartialOrd for InFlight {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for InFlight {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (self.due, self.seq).cmp(&(o.due, o.seq))
    }
}

struct Relay {
    model: LinkModel,
    queue: BinaryHeap<Reverse<InFlight>>,
    seq: u64,
}

impl Relay {
    /// Schedules `s` to every receiver in range, with its sampled delay.
    fn send(&mut self, core: &mut WorldCore, s: &StateReport, receivers: &[(u32, f64, f64)], now: Instant) {
        for (dst, delay, _) in self.model.route(core.link_stats_mut(), s, receivers) {
            self.seq += 1;
            let due = now + Duration::from_secs_f64(delay);
            self.queue.push(Reverse(InFlight { due, seq: self.seq, dst, state: *s }));
        }
    }

    fn next_due(&self) -> Option<Instant> {
        self.queue.peek().map(|r| r.0.due)
    }

    /// Forwards everything due by `now`, one picture per receiver.
    fn flush(
        &mut self,
        net: &WorldNet,
        core: &mut WorldCore,
        now: Instant,
        start: Instant,
        tick: u64,
    ) -> Result<(), FleetAbort> {
        let mut out: BTreeMap<u32, Vec<StateReport>> = BTreeMap::new();
        while self.queue.peek().is_some_and(|r| r.0.due <= now) {
            let f = self.queue.pop().expect("peeked").0;
            out.entry(f.dst).or_default().push(f.state);
        }
        let sim_now = (now - start).as_secs_f64();
        for (dst, states) in out {
            if !net.presence.is_live(dst) {
                continue;
            }
            let stats = core.link_stats_mut();
            for s in &states {
                stats.delivered(s, sim_now);
            }
            net.send_picture(dst, &Message::Picture { tick, states })?;
        }
        Ok(())
    }
}

/// An agent's answer, or why there is none: its agent is live (missing) or gone (absent).
pub(crate) fn answer<T>(net: &WorldNet, id: u32, got: Option<T>) -> Answer<T> {
    match got {
        Some(x) => Answer::Got(x),
        None if net.presence.is_live(id) => Answer::Missing,
        None => Answer::Absent,
    }
}

/// Runs the realtime loop until the run ends.
pub fn run_realtime(core: &mut WorldCore, net: &mut WorldNet) -> Result<(), FleetAbort> {
    let dt = Duration::from_secs_f64(core.scenario.sim.dt);
    let direct = core.scenario.link.mode == LinkMode::Direct;
    let mut relay = Relay { model: LinkModel::from_scenario(&core.scenario), queue: BinaryHeap::new(), seq: 0 };
    let start = Instant::now();
    while let Some(truths) = core.begin_tick() {
        let tick = core.tick();
        if tick.is_multiple_of(50) {
            tracing::info!("tick {tick}");
        }
        let tick_start = start + dt * tick as u32;
        let tick_end = tick_start + dt;
        let receivers = core.receivers();
        // Ticks are on an absolute schedule: a slow tick does not shift the next ones.
        for t in &truths {
            if net.presence.is_live(t.id) {
                net.send_truth(t.id, &Message::Truth(*t))?;
            }
        }
        // Intruders, and vehicles whose agent is gone (the others keep seeing
        // them, as they would a non-cooperative aircraft: SPEC 7).
        for s in core.truth_reports(|id, cooperative| !cooperative || !net.presence.is_live(id)) {
            if direct {
                net.send_state_for(&s)?;
            } else {
                relay.send(core, &s, &receivers, Instant::now());
            }
        }
        let mut states: BTreeMap<u32, StateReport> = BTreeMap::new();
        let mut commands: BTreeMap<u32, CommandReply> = BTreeMap::new();
        loop {
            let now = Instant::now();
            relay.flush(net, core, now, start, tick)?;
            if now >= tick_end {
                break;
            }
            let wake = relay.next_due().map_or(tick_end, |d| d.min(tick_end));
            let Some(m) = net.next(wake)? else { continue };
            match m {
                FromAgent::State(s) => {
                    if !direct {
                        relay.send(core, &s, &receivers, Instant::now());
                    }
                    if s.tick == tick {
                        states.insert(s.id, s);
                    }
                }
                FromAgent::Command(c) if c.tick == tick => {
                    commands.insert(c.id, c);
                }
                FromAgent::Command(c) => {
                    core.commands.late += 1;
                    core.record(uavca_common::record::EventRow {
                        tick,
                        t: tick as f64 * core.scenario.sim.dt,
                        id: c.id,
                        kind: "command_late",
                        other: String::new(),
                        detail: format!("command for tick {} arrived during tick {tick}", c.tick),
                    });
                }
                FromAgent::StepReply(..) => net.drops.count("unexpected_message"),
            }
        }
        let state_answers = truths.iter().map(|t| answer(net, t.id, states.remove(&t.id))).collect();
        core.check_states(&truths, state_answers);
        let command_answers = truths.iter().map(|t| answer(net, t.id, commands.remove(&t.id))).collect();
        core.apply_commands(&truths, command_answers);
        for e in net.drain_events(tick, tick as f64 * core.scenario.sim.dt) {
            core.record(e);
        }
    }
    core.finish();
    Ok(())
}
