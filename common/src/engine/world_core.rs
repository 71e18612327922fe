//! The world's truth and books (docs/MODEL.md §7): it integrates (1)–(2),
//! scripts intruders, checks what agents announce, runs the relay link,
//! records and scores. The tick loop that drives it under either clock is
//! [`crate::engine::tick_loop`]; nothing else changes the world's state.

use crate::engine::link::{nanos, LinkClock, LinkModel, Pictures, Receivers, RelayBuffer};
use crate::engine::pilot::advance_waypoint;
use crate::model::dynamics::{integrate, saturate, Command, Kinematics, Limits};
use crate::model::geometry::Vec2;
use crate::model::modes::{Mode, Other};
use crate::model::policy::decision::{PairEvent, PairEventKind};
use crate::model::scenario::Scenario;
use crate::model::spatial::PairSearch;
use crate::proto::drops::{DropCounts, DropReason};
use crate::proto::to_agent::Truth;
use crate::proto::to_world::{CommandReply, StateReport};
use crate::record::events::EventKind;
use crate::record::metrics::{Crossing, Metrics, Present, Sample};
use crate::record::rows::{EventRow, TrajectoryRow};
use serde::Serialize;
use std::collections::BTreeSet;

/// One agent's answer to one request.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer<T> {
    Got(T),
    /// The agent is live but did not answer in time: counted, the last command held.
    Missing,
    /// No agent flies this vehicle now (it died or left): it flies on its last command.
    Absent,
}

/// Late, missing and rejected messages, for `summary.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct CommandStats {
    /// Commands that did not arrive in time: the last one held.
    pub missing: u64,
    /// Non-finite commands: rejected, the last one held.
    pub rejected: u64,
    /// States that did not arrive: the world sent the truth on the agent's behalf.
    pub states_missing: u64,
    /// States that disagreed with the truth: the truth was used.
    pub states_mismatched: u64,
    /// Realtime: commands that arrived after their tick had closed.
    pub late: u64,
}

#[derive(Debug, Clone)]
struct Body {
    id: u32,
    cooperative: bool,
    kin: Kinematics,
    route: Vec<Vec2>,
    waypoint: usize,
    /// The command in force: the last valid one.
    cmd: Command,
    mode: Mode,
    present: bool,
}

impl Body {
    /// The body's state at `tick`, as the link should carry it.
    fn report(&self, tick: u64, t: f64) -> StateReport {
        StateReport { tick, t, id: self.id, kin: self.kin, omega: self.cmd.omega, mode: self.mode }
    }

    fn route_length(&self) -> f64 {
        let mut len = 0.0;
        let mut at = self.kin.position();
        for w in &self.route {
            len += (w - at).norm();
            at = *w;
        }
        len
    }
}

/// What the world recorded since the records were last taken.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Records {
    pub rows: Vec<TrajectoryRow>,
    pub samples: Vec<Sample>,
    pub events: Vec<EventRow>,
}

impl Records {
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty() && self.samples.is_empty() && self.events.is_empty()
    }
}

/// `(id, cooperative, route length)` of every vehicle and intruder, by id: what the metrics score.
pub fn registry(scenario: &Scenario) -> Vec<(u32, bool, f64)> {
    bodies(scenario).iter().map(|b| (b.id, b.cooperative, b.route_length())).collect()
}

/// The world's state and records.
pub struct WorldCore {
    scenario: Scenario,
    limits: Limits,
    bodies: Vec<Body>,
    relay: RelayBuffer,
    metrics: Metrics,
    rows: Vec<TrajectoryRow>,
    events: Vec<EventRow>,
    samples: Vec<Sample>,
    commands: CommandStats,
    drops: DropCounts,
    /// Vehicles whose command of the last tick was missing: only theirs can arrive late.
    missed_last_tick: BTreeSet<u32>,
    tick: u64,
    last_tick: u64,
    search: PairSearch,
    /// This tick's receivers and their grid, built at the first send: the
    /// bodies do not move within a tick, and realtime sends state by state.
    receivers: Option<Receivers>,
    /// This tick's states went into the link before the agents answered
    /// ([`WorldCore::relay_ahead`]): an announced state must then be the one relayed.
    relayed_ahead: bool,
}

fn bodies(scenario: &Scenario) -> Vec<Body> {
    let speed = scenario.params.speed;
    let body = |id, cooperative, start: Vec2, psi, route: Vec<Vec2>, v| Body {
        id,
        cooperative,
        kin: Kinematics { x: start.x, y: start.y, psi, v },
        route,
        waypoint: 0,
        cmd: Command { omega: 0.0, v },
        mode: Mode::Safe,
        present: true,
    };
    let mut bodies: Vec<Body> =
        scenario.vehicles.iter().map(|v| body(v.id, true, v.start, v.heading, v.route.clone(), speed)).collect();
    for t in &scenario.intruders {
        let to = t.goal - t.start;
        bodies.push(body(t.id, false, t.start, to.y.atan2(to.x), vec![t.goal], t.speed));
    }
    bodies.sort_by_key(|b| b.id);
    bodies
}

impl WorldCore {
    /// A world at tick 0 whose link keys its deliveries by `clock`.
    pub fn new(scenario: &Scenario, clock: LinkClock) -> Self {
        WorldCore::searching(scenario, clock, PairSearch::default())
    }

    /// A world that finds its pairs with `search`: the grid, or every pair (the test oracle).
    pub fn searching(scenario: &Scenario, clock: LinkClock, search: PairSearch) -> Self {
        let p = &scenario.params;
        let bodies = bodies(scenario);
        let registry = registry(scenario);
        WorldCore {
            limits: Limits { omega_max: p.omega_max, v_min: p.v_min, v_max: p.v_max },
            relay: RelayBuffer::new(LinkModel::from_scenario(scenario), clock),
            metrics: Metrics::new(p.r_safe, p.wingspan, scenario.sim.dt, &registry).searching(search),
            rows: Vec::new(),
            events: Vec::new(),
            samples: Vec::new(),
            commands: CommandStats::default(),
            drops: DropCounts::default(),
            missed_last_tick: BTreeSet::new(),
            tick: 0,
            last_tick: scenario.ticks(),
            search,
            receivers: None,
            relayed_ahead: false,
            bodies,
            scenario: scenario.clone(),
        }
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Sim time of the current tick.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.scenario.sim.dt
    }

    /// The tick length in nanoseconds.
    pub fn dt_nanos(&self) -> u64 {
        nanos(self.scenario.sim.dt)
    }

    pub fn link(&self) -> &RelayBuffer {
        &self.relay
    }

    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    pub fn rows(&self) -> &[TrajectoryRow] {
        &self.rows
    }

    pub fn events(&self) -> &[EventRow] {
        &self.events
    }

    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// Takes the rows, samples and events recorded since the last take
    /// (the run folder streams them to disk; `rows()` and friends then hold only what came after).
    pub fn take_records(&mut self) -> Records {
        // The next tick records about as many: room for them now, not a
        // doubling (and a copy) at every power of two.
        fn take_sized<T>(v: &mut Vec<T>) -> Vec<T> {
            let room = v.len();
            std::mem::replace(v, Vec::with_capacity(room))
        }
        Records {
            rows: take_sized(&mut self.rows),
            samples: take_sized(&mut self.samples),
            events: std::mem::take(&mut self.events),
        }
    }

    pub fn commands(&self) -> &CommandStats {
        &self.commands
    }

    /// Messages dropped by the loop and its transport, by reason.
    pub fn drops(&self) -> &DropCounts {
        &self.drops
    }

    pub fn drops_mut(&mut self) -> &mut DropCounts {
        &mut self.drops
    }

    /// Does picture(k) carry states of tick k itself (a link delay that
    /// rounds to zero ticks)? Then a lockstep tick relays them before it asks
    /// ([`WorldCore::relay_ahead`]), else it relays what the agents announce.
    pub fn delivers_within_tick(&self) -> bool {
        self.relay.model.min_delay_ticks() == 0
    }

    /// Lockstep, before the agents are asked: every flying vehicle's state of
    /// this tick into the link, as its agent will announce it. A state is the
    /// truth (everything a neighbour uses) and the mode of the agent's last
    /// decision, which the world already holds from that decision's command:
    /// so picture(k) can go out with truth(k), one round trip a tick, where
    /// asking for the states first would add nothing. The answers are still checked
    /// ([`WorldCore::check_state`]): one that differs, its mode included, is
    /// counted and recorded as a mismatch (docs/MODEL.md §7).
    pub fn relay_ahead(&mut self) {
        let (tick, t) = (self.tick, self.time());
        let states: Vec<StateReport> = self.bodies.iter().filter(|b| b.present).map(|b| b.report(tick, t)).collect();
        self.relay(&states, tick);
        self.relayed_ahead = true;
    }

    /// Records an event the transport saw (joins, leaves, refusals) at the current tick.
    pub fn record(&mut self, id: u32, kind: EventKind, detail: String) {
        self.event(id, kind, None, detail);
    }

    fn event(&mut self, id: u32, kind: EventKind, other: Option<Other>, detail: String) {
        let (tick, t) = (self.tick, self.time());
        self.events.push(EventRow { tick, t, id, kind, other, detail });
    }

    /// Starts a tick: vehicles that reached their goal leave the airspace.
    /// Returns the truths for the cooperative vehicles still flying, or
    /// `None` when the run is over (duration reached, or all arrived).
    pub fn begin_tick(&mut self) -> Option<Vec<Truth>> {
        if self.tick >= self.last_tick {
            return None;
        }
        let goal_radius = self.scenario.params.goal_radius;
        self.receivers = None;
        let mut arrived = Vec::new();
        for b in self.bodies.iter_mut().filter(|b| b.present) {
            b.waypoint = advance_waypoint(&b.route, b.waypoint, b.kin.position(), goal_radius);
            if b.waypoint + 1 == b.route.len() && (b.route[b.waypoint] - b.kin.position()).norm() <= goal_radius {
                b.present = false;
                arrived.push(b.id);
            }
        }
        for id in arrived {
            let t = self.time();
            self.metrics.arrived(id, t);
            self.event(id, EventKind::Arrived, None, String::new());
        }
        let (tick, t) = (self.tick, self.time());
        let truths: Vec<Truth> = self
            .bodies
            .iter()
            .filter(|b| b.present && b.cooperative)
            .map(|b| Truth { tick, t, id: b.id, kin: b.kin, waypoint: b.waypoint as u32, omega: b.cmd.omega })
            .collect();
        (!truths.is_empty()).then_some(truths)
    }

    /// Every flying cooperative vehicle: who the link delivers to.
    fn receivers(&self) -> Receivers {
        let list = self.bodies.iter().filter(|b| b.present && b.cooperative).map(|b| (b.id, b.kin.x, b.kin.y));
        Receivers::new(list.collect(), self.scenario.params.r_detect, self.search)
    }

    /// The body flying as `id` (bodies are kept by id).
    fn body(&self, id: u32) -> Option<usize> {
        crate::model::by_id::position_by_id(&self.bodies, id, |b| b.id)
    }

    /// `(id, cooperative)` of every vehicle flying this tick, by id.
    pub fn flying(&self) -> Vec<(u32, bool)> {
        self.bodies.iter().filter(|b| b.present).map(|b| (b.id, b.cooperative)).collect()
    }

    /// Checks one vehicle's answer for this tick and returns the state the
    /// link carries for it: the announced state when it is the truth, else the
    /// truth itself (a disagreeing or missing state is counted and recorded).
    /// `None` for an id that is not flying. The one place a state is accepted.
    pub fn check_state(&mut self, id: u32, answer: Answer<StateReport>) -> Option<StateReport> {
        let (tick, t) = (self.tick, self.time());
        let b = &self.bodies[self.body(id)?];
        let truth = b.present.then(|| b.report(tick, t))?;
        match answer {
            // Everything a neighbour uses must be the truth: position, heading,
            // speed, the time stamp (staleness, compensation) and the turn rate
            // in force (compensation). Only the mode is the agent's own to say,
            // but once the tick's states were relayed ahead the neighbours
            // hold the mode of its last decision: another one is a mismatch.
            Answer::Got(s)
                if s.tick == tick
                    && s.id == id
                    && s.kin == truth.kin
                    && s.t == truth.t
                    && s.omega == truth.omega
                    && (!self.relayed_ahead || s.mode == truth.mode) =>
            {
                Some(s)
            }
            Answer::Got(s) => {
                self.commands.states_mismatched += 1;
                let detail = if s.mode != truth.mode && s.kin == truth.kin {
                    format!(
                        "announced mode {}; the last decision received said {}",
                        s.mode.as_str(),
                        truth.mode.as_str()
                    )
                } else {
                    format!("announced tick {} at ({}, {})", s.tick, s.kin.x, s.kin.y)
                };
                self.event(id, EventKind::StateMismatch, None, detail);
                Some(truth)
            }
            Answer::Missing => {
                self.commands.states_missing += 1;
                self.event(id, EventKind::StateMissing, None, String::new());
                Some(truth)
            }
            Answer::Absent => Some(truth),
        }
    }

    /// Sends checked states into the link towards every flying cooperative
    /// vehicle; `at` is the send time in the link's keys (tick or nanoseconds).
    pub fn relay(&mut self, states: &[StateReport], at: u64) {
        let receivers = match self.receivers.take() {
            Some(r) => r,
            None => self.receivers(),
        };
        self.relay.send(states, &receivers, at);
        self.receivers = Some(receivers);
    }

    /// The states the link delivers by `now` (in its keys), per receiver.
    pub fn deliver(&mut self, now: u64) -> Pictures {
        self.relay.deliver(now)
    }

    /// Realtime: a command for an earlier tick arrived after that tick had
    /// closed. Counted late (once) when it is the missing command of the last
    /// tick; anything older, or a replay, is not: returns false, for the caller
    /// to drop it as stale.
    pub fn command_late(&mut self, c: &CommandReply) -> bool {
        if c.tick + 1 != self.tick || !self.missed_last_tick.remove(&c.id) {
            return false;
        }
        self.commands.late += 1;
        let detail = format!("command for tick {} arrived during tick {}", c.tick, self.tick);
        self.event(c.id, EventKind::CommandLate, None, detail);
        true
    }

    /// Takes the commands (aligned with the truths of this tick), records the
    /// tick, scores it, and integrates every flying vehicle to the next tick.
    pub fn apply_commands(&mut self, truths: &[Truth], replies: Vec<Answer<CommandReply>>) {
        let mut by_id = answers_by_id(truths, replies);
        let ids: Vec<u32> = self.bodies.iter().filter(|b| b.present && b.cooperative).map(|b| b.id).collect();
        self.missed_last_tick.clear();
        for id in ids {
            let answer = match crate::model::by_id::position_by_id(&by_id, id, |(i, _)| *i) {
                Some(k) => std::mem::replace(&mut by_id[k].1, Answer::Absent),
                None => Answer::Absent,
            };
            if matches!(answer, Answer::Missing) {
                self.missed_last_tick.insert(id);
            }
            self.take_command(id, answer);
        }
        self.record_and_score();
        let dt = self.scenario.sim.dt;
        for b in self.bodies.iter_mut().filter(|b| b.present) {
            let next = integrate(&b.kin, &b.cmd, dt);
            self.metrics.flown(b.id, (next.position() - b.kin.position()).norm(), b.cmd.omega);
            b.kin = next;
        }
        self.receivers = None;
        self.relayed_ahead = false;
        self.tick += 1;
    }

    /// Puts one vehicle's answer in force: a valid command of this tick is
    /// saturated and adopted, anything else holds the last one.
    fn take_command(&mut self, id: u32, answer: Answer<CommandReply>) {
        let tick = self.tick;
        let Some(i) = self.body(id) else { return };
        match answer {
            Answer::Absent => {}
            Answer::Got(r) if r.tick == tick && r.id == id => {
                match saturate(r.decision.command, &self.limits) {
                    Ok(c) => self.bodies[i].cmd = c,
                    Err(e) => {
                        self.commands.rejected += 1;
                        self.event(id, EventKind::CommandRejected, None, e.to_string());
                    }
                }
                self.bodies[i].mode = r.decision.mode;
                for ev in &r.decision.events {
                    self.pair_event(id, ev);
                }
            }
            _ => {
                self.commands.missing += 1;
                self.event(id, EventKind::CommandMissing, None, "last command held".into());
            }
        }
    }

    fn pair_event(&mut self, id: u32, ev: &PairEvent) {
        let (kind, detail) = match ev.kind {
            PairEventKind::EnterDanger { distance, close: false } => {
                (EventKind::DangerEnter, format!("d={distance:.4}"))
            }
            PairEventKind::EnterDanger { distance, close: true } => {
                (EventKind::DangerEnterClose, format!("d={distance:.4} below Theorem 1's 2v/omega_max"))
            }
            PairEventKind::ExitDanger { distance } => (EventKind::DangerExit, format!("d={distance:.4}")),
            PairEventKind::Forgotten => (EventKind::NeighbourForgotten, String::new()),
        };
        self.event(id, kind, Some(ev.other), detail);
    }

    /// Records the state of this tick and scores it with (32)–(33).
    fn record_and_score(&mut self) {
        let (tick, t) = (self.tick, self.time());
        let flying: Vec<&Body> = self.bodies.iter().filter(|b| b.present).collect();
        let present: Vec<Present> =
            flying.iter().map(|b| Present { id: b.id, p: b.kin.position(), v: b.kin.velocity() }).collect();
        let modes: Vec<Mode> = flying.iter().map(|b| b.mode).collect();
        self.rows.extend(flying.iter().map(|b| b.report(tick, t)));
        let (samples, crossings) = self.metrics.observe(tick, t, &present, &modes, &self.scenario.obstacles);
        self.samples.extend(samples);
        for c in crossings {
            let (kind, pair, d) = match c {
                Crossing::LosStart { pair, distance } => (EventKind::LosStart, pair, distance),
                Crossing::LosEnd { pair, distance } => (EventKind::LosEnd, pair, distance),
                Crossing::Collision { pair, distance } => (EventKind::Collision, pair, distance),
            };
            self.event(pair.0, kind, Some(pair.1), format!("d={d:.4}"));
        }
    }

    /// Counts a message dropped by the loop.
    pub fn dropped(&mut self, reason: DropReason) {
        self.drops.count(reason);
    }

    /// Closes the books: per-vehicle path ratios.
    pub fn finish(&mut self) {
        self.metrics.finish(self.scenario.params.goal_radius);
    }
}

/// Each vehicle's answer by id, sorted, the last of a repeated id kept (the
/// truths come by id; sorted anyway): where ids are 0, 1, 2, ... an answer
/// is found at its id's place, with no search.
fn answers_by_id(truths: &[Truth], replies: Vec<Answer<CommandReply>>) -> Vec<(u32, Answer<CommandReply>)> {
    let mut sorted: Vec<(u32, Answer<CommandReply>)> = truths.iter().map(|tr| tr.id).zip(replies).collect();
    sorted.sort_by_key(|(id, _)| *id);
    let mut by_id: Vec<(u32, Answer<CommandReply>)> = Vec::with_capacity(sorted.len());
    for entry in sorted {
        match by_id.last_mut() {
            Some(last) if last.0 == entry.0 => *last = entry,
            _ => by_id.push(entry),
        }
    }
    by_id
}
