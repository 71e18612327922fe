//! The world's tick loop (SPEC 7), with the transport to the agents as a parameter.
//!
//! `WorldCore` owns the truth: it integrates (1)–(2), scripts intruders, runs
//! the relay link, records and scores. [`run_ticks`] drives it against any
//! [`Fleet`]: the in-process one here (the reference simulator) or the Zenoh
//! one in `uavca-world`. One loop, so `run` equals `sim` bit for bit.

use crate::dynamics::{integrate, saturate, Command, Kinematics, Limits};
use crate::geometry::Vec2;
use crate::link::{LinkModel, RelayBuffer};
use crate::messages::{CommandReply, PairEventKind, StateReport, Truth};
use crate::metrics::{Crossing, Metrics, Present, Sample};
use crate::modes::Mode;
use crate::pilot::{advance_waypoint, Pilot, PilotError};
use crate::record::{EventRow, TrajectoryRow};
use crate::scenario::Scenario;
use serde::Serialize;
use std::collections::BTreeMap;

/// The fleet gave up (interrupted, or lost beyond recovery): the run stops.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("run aborted: {0}")]
pub struct FleetAbort(pub String);

/// One agent's answer to one request.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer<T> {
    Got(T),
    /// The agent is live but did not answer in time: counted, the last command held.
    Missing,
    /// No agent flies this vehicle now (it died or left): it flies on its last command.
    Absent,
}

impl<T> From<Option<T>> for Answer<T> {
    fn from(o: Option<T>) -> Self {
        o.map_or(Answer::Missing, Answer::Got)
    }
}

/// The answers of a merged step: states and commands, each aligned with the truths.
pub type StepAnswers = (Vec<Answer<StateReport>>, Vec<Answer<CommandReply>>);

/// The transport between the world and its agents, one lockstep tick at a time.
/// Each answer is aligned with its request.
pub trait Fleet {
    /// Phase 1: hand each vehicle its truth; collect the states they announce.
    fn states(&mut self, tick: u64, truths: &[Truth]) -> Result<Vec<Answer<StateReport>>, FleetAbort>;
    /// Phase 2: hand each vehicle its picture; collect their commands.
    fn commands(
        &mut self,
        tick: u64,
        pictures: &[(u32, Vec<StateReport>)],
    ) -> Result<Vec<Answer<CommandReply>>, FleetAbort>;
    /// Both phases in one round trip, allowed when the picture of tick k holds
    /// only states of earlier ticks (delay of at least one tick).
    fn step(
        &mut self,
        tick: u64,
        truths: &[Truth],
        pictures: &[(u32, Vec<StateReport>)],
    ) -> Result<StepAnswers, FleetAbort> {
        let s = self.states(tick, truths)?;
        let c = self.commands(tick, pictures)?;
        Ok((s, c))
    }
    /// Events the transport saw since the last call (joins, leaves, refusals), recorded at `tick`.
    fn drain_events(&mut self, _tick: u64, _t: f64) -> Vec<EventRow> {
        Vec::new()
    }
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

/// The world's state and records.
pub struct WorldCore {
    pub scenario: Scenario,
    limits: Limits,
    bodies: Vec<Body>,
    relay: RelayBuffer,
    pub metrics: Metrics,
    pub rows: Vec<TrajectoryRow>,
    pub events: Vec<EventRow>,
    pub samples: Vec<Sample>,
    pub commands: CommandStats,
    tick: u64,
    last_tick: u64,
}

impl WorldCore {
    pub fn new(scenario: &Scenario) -> Self {
        let p = &scenario.params;
        let mut bodies: Vec<Body> = scenario
            .vehicles
            .iter()
            .map(|v| {
                let route = v.route();
                let start = Vec2::new(v.start[0], v.start[1]);
                let to = route[0] - start;
                let psi = crate::geometry::wrap_angle(v.heading.unwrap_or_else(|| to.y.atan2(to.x)));
                Body {
                    id: v.id,
                    cooperative: true,
                    kin: Kinematics { x: start.x, y: start.y, psi, v: p.speed },
                    route,
                    waypoint: 0,
                    cmd: Command { omega: 0.0, v: p.speed },
                    mode: Mode::Safe,
                    present: true,
                }
            })
            .collect();
        for (i, t) in scenario.intruders.iter().enumerate() {
            let (start, goal) = (Vec2::new(t.start[0], t.start[1]), Vec2::new(t.goal[0], t.goal[1]));
            let to = goal - start;
            let speed = t.speed.unwrap_or(p.speed);
            bodies.push(Body {
                id: scenario.intruder_id(i),
                cooperative: false,
                kin: Kinematics { x: start.x, y: start.y, psi: to.y.atan2(to.x), v: speed },
                route: vec![goal],
                waypoint: 0,
                cmd: Command { omega: 0.0, v: speed },
                mode: Mode::Safe,
                present: true,
            });
        }
        bodies.sort_by_key(|b| b.id);
        let registry: Vec<(u32, bool, f64)> = bodies
            .iter()
            .map(|b| {
                let mut len = 0.0;
                let mut at = b.kin.position();
                for w in &b.route {
                    len += (w - at).norm();
                    at = *w;
                }
                (b.id, b.cooperative, len)
            })
            .collect();
        WorldCore {
            limits: Limits { omega_max: p.omega_max, v_min: p.v_min, v_max: p.v_max },
            relay: RelayBuffer::new(LinkModel::from_scenario(scenario)),
            metrics: Metrics::new(p.r_safe, p.wingspan, scenario.sim.dt, &registry),
            rows: Vec::new(),
            events: Vec::new(),
            samples: Vec::new(),
            commands: CommandStats::default(),
            tick: 0,
            last_tick: scenario.ticks(),
            bodies,
            scenario: scenario.clone(),
        }
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Sim time of the current tick.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.scenario.sim.dt
    }

    pub fn link(&self) -> &RelayBuffer {
        &self.relay
    }

    /// Can the two phases of a tick merge into one round trip (SPEC 7)?
    pub fn can_merge_phases(&self) -> bool {
        self.relay.model.min_delay_ticks() >= 1
    }

    pub fn record(&mut self, e: EventRow) {
        self.events.push(e);
    }

    fn event(&mut self, id: u32, kind: &'static str, other: String, detail: String) {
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
            self.event(id, "arrived", String::new(), String::new());
        }
        let (tick, t) = (self.tick, self.time());
        let truths: Vec<Truth> = self
            .bodies
            .iter()
            .filter(|b| b.present && b.cooperative)
            .map(|b| Truth { tick, t, id: b.id, kin: b.kin, waypoint: b.waypoint as u32, omega: b.cmd.omega })
            .collect();
        if truths.is_empty() {
            return None;
        }
        Some(truths)
    }

    /// The pictures of this tick: what the relay delivers to each flying cooperative vehicle.
    pub fn pictures(&mut self) -> Vec<(u32, Vec<StateReport>)> {
        let mut delivered = self.relay.deliver(self.tick, self.time());
        self.bodies
            .iter()
            .filter(|b| b.present && b.cooperative)
            .map(|b| (b.id, delivered.remove(&b.id).unwrap_or_default()))
            .collect()
    }

    /// Takes the states the agents announced (aligned with `truths`) and sends
    /// every flying vehicle's state into the link. A missing or wrong state is
    /// replaced by the truth: the link carries what the vehicle really is.
    pub fn accept_states(&mut self, truths: &[Truth], states: Vec<Answer<StateReport>>) {
        let reports = self.check_states(truths, states);
        let receivers = self.receivers();
        self.relay.send(self.tick, &reports, &receivers);
    }

    /// `(id, x, y)` of every flying cooperative vehicle: who the link delivers to.
    pub fn receivers(&self) -> Vec<(u32, f64, f64)> {
        self.bodies.iter().filter(|b| b.present && b.cooperative).map(|b| (b.id, b.kin.x, b.kin.y)).collect()
    }

    /// The states of this tick of the flying vehicles for which `pick(id, cooperative)`
    /// holds, from the truth: what the link carries for those that announce
    /// nothing themselves (scripted intruders, vehicles whose agent is gone).
    pub fn truth_reports(&self, pick: impl Fn(u32, bool) -> bool) -> Vec<StateReport> {
        let (tick, t) = (self.tick, self.time());
        self.bodies
            .iter()
            .filter(|b| b.present && pick(b.id, b.cooperative))
            .map(|b| StateReport { tick, t, id: b.id, kin: b.kin, omega: b.cmd.omega, mode: b.mode })
            .collect()
    }

    /// Link counters, for a transport that relays on its own clock (realtime).
    pub fn link_stats_mut(&mut self) -> &mut crate::link::LinkStats {
        &mut self.relay.stats
    }

    /// Counts missing and wrong states (aligned with `truths`) and returns the
    /// state of every flying vehicle as the link should carry it.
    pub fn check_states(&mut self, truths: &[Truth], states: Vec<Answer<StateReport>>) -> Vec<StateReport> {
        let (tick, t) = (self.tick, self.time());
        let mut by_id: BTreeMap<u32, Answer<StateReport>> = truths.iter().map(|tr| tr.id).zip(states).collect();
        let mut reports = Vec::new();
        let mut faults = Vec::new();
        for b in self.bodies.iter().filter(|b| b.present) {
            let truth_report = StateReport { tick, t, id: b.id, kin: b.kin, omega: b.cmd.omega, mode: b.mode };
            let report = match by_id.remove(&b.id) {
                Some(Answer::Got(s)) if s.tick == tick && s.id == b.id && s.kin == b.kin => s,
                Some(Answer::Got(s)) => {
                    faults.push((
                        b.id,
                        "state_mismatch",
                        format!("announced tick {} at ({}, {})", s.tick, s.kin.x, s.kin.y),
                    ));
                    truth_report
                }
                Some(Answer::Missing) => {
                    faults.push((b.id, "state_missing", String::new()));
                    truth_report
                }
                Some(Answer::Absent) | None => truth_report,
            };
            reports.push(report);
        }
        for (id, kind, detail) in faults {
            if kind == "state_missing" {
                self.commands.states_missing += 1;
            } else {
                self.commands.states_mismatched += 1;
            }
            self.event(id, kind, String::new(), detail);
        }
        reports
    }

    /// Takes the commands (aligned with the truths of this tick), records the
    /// tick, scores it, and integrates every flying vehicle to the next tick.
    pub fn apply_commands(&mut self, truths: &[Truth], replies: Vec<Answer<CommandReply>>) {
        let (tick, t, dt) = (self.tick, self.time(), self.scenario.sim.dt);
        let mut by_id: BTreeMap<u32, Answer<CommandReply>> = truths.iter().map(|tr| tr.id).zip(replies).collect();
        let mut new_events = Vec::new();
        for b in self.bodies.iter_mut().filter(|b| b.present && b.cooperative) {
            match by_id.remove(&b.id).unwrap_or(Answer::Absent) {
                Answer::Absent => {}
                Answer::Got(r) if r.tick == tick && r.id == b.id => {
                    match saturate(r.decision.command, &self.limits) {
                        Ok(c) => b.cmd = c,
                        Err(e) => {
                            self.commands.rejected += 1;
                            new_events.push((b.id, "command_rejected", String::new(), e.to_string()));
                        }
                    }
                    b.mode = r.decision.mode;
                    for ev in &r.decision.events {
                        let (kind, detail) = match ev.kind {
                            PairEventKind::EnterDanger { distance, close: false } => {
                                ("danger_enter", format!("d={distance:.4}"))
                            }
                            PairEventKind::EnterDanger { distance, close: true } => {
                                ("danger_enter_close", format!("d={distance:.4} below Theorem 1's 2v/omega_max"))
                            }
                            PairEventKind::ExitDanger { distance } => ("danger_exit", format!("d={distance:.4}")),
                            PairEventKind::Forgotten => ("neighbour_forgotten", String::new()),
                        };
                        new_events.push((b.id, kind, ev.other.to_string(), detail));
                    }
                }
                _ => {
                    self.commands.missing += 1;
                    new_events.push((b.id, "command_missing", String::new(), "last command held".into()));
                }
            }
        }
        for (id, kind, other, detail) in new_events {
            self.event(id, kind, other, detail);
        }
        // Record and score the state of this tick.
        let flying: Vec<&Body> = self.bodies.iter().filter(|b| b.present).collect();
        let present: Vec<Present> =
            flying.iter().map(|b| Present { id: b.id, p: b.kin.position(), v: b.kin.velocity() }).collect();
        let modes: Vec<Mode> = flying.iter().map(|b| b.mode).collect();
        for b in &flying {
            self.rows.push(TrajectoryRow { tick, t, id: b.id, kin: b.kin, omega: b.cmd.omega, mode: b.mode });
        }
        let (samples, crossings) = self.metrics.observe(tick, t, &present, &modes, &self.scenario.obstacles);
        self.samples.extend(samples);
        for c in crossings {
            let (kind, pair, d) = match c {
                Crossing::LosStart { pair, distance } => ("los_start", pair, distance),
                Crossing::LosEnd { pair, distance } => ("los_end", pair, distance),
                Crossing::Collision { pair, distance } => ("collision", pair, distance),
            };
            self.event(pair.0, kind, pair.1.to_string(), format!("d={d:.4}"));
        }
        for b in self.bodies.iter_mut().filter(|b| b.present) {
            let next = integrate(&b.kin, &b.cmd, dt);
            self.metrics.flown(b.id, (next.position() - b.kin.position()).norm(), b.cmd.omega);
            b.kin = next;
        }
        self.tick += 1;
    }

    /// Closes the books: per-vehicle path ratios.
    pub fn finish(&mut self) {
        self.metrics.finish(self.scenario.params.goal_radius);
    }
}

/// Runs the whole lockstep loop against a fleet.
pub fn run_ticks(core: &mut WorldCore, fleet: &mut dyn Fleet) -> Result<(), FleetAbort> {
    while let Some(truths) = core.begin_tick() {
        let (tick, t) = (core.tick(), core.time());
        if core.can_merge_phases() {
            // Delay >= 1 tick: picture(k) needs no state of tick k (SPEC 7).
            let pictures = core.pictures();
            let (states, replies) = fleet.step(tick, &truths, &pictures)?;
            core.accept_states(&truths, states);
            core.apply_commands(&truths, replies);
        } else {
            let states = fleet.states(tick, &truths)?;
            core.accept_states(&truths, states);
            let pictures = core.pictures();
            let replies = fleet.commands(tick, &pictures)?;
            core.apply_commands(&truths, replies);
        }
        for e in fleet.drain_events(tick, t) {
            core.record(e);
        }
    }
    core.finish();
    Ok(())
}

/// Flies a scenario in process: the reference simulator, start to end.
pub fn fly_in_process(scenario: &Scenario) -> Result<WorldCore, PilotError> {
    let mut core = WorldCore::new(scenario);
    let mut fleet = InProcessFleet::new(scenario)?;
    run_ticks(&mut core, &mut fleet).expect("the in-process fleet never aborts");
    Ok(core)
}

/// The in-process fleet: one [`Pilot`] per cooperative vehicle, called directly.
pub struct InProcessFleet {
    pilots: BTreeMap<u32, Pilot>,
}

impl InProcessFleet {
    pub fn new(scenario: &Scenario) -> Result<Self, PilotError> {
        let mut pilots = BTreeMap::new();
        for id in scenario.vehicle_ids() {
            pilots.insert(id, Pilot::new(scenario, id)?);
        }
        Ok(InProcessFleet { pilots })
    }
}

impl Fleet for InProcessFleet {
    fn states(&mut self, _tick: u64, truths: &[Truth]) -> Result<Vec<Answer<StateReport>>, FleetAbort> {
        Ok(truths.iter().map(|tr| self.pilots.get_mut(&tr.id).map(|p| p.on_truth(tr)).into()).collect())
    }

    fn commands(
        &mut self,
        _tick: u64,
        pictures: &[(u32, Vec<StateReport>)],
    ) -> Result<Vec<Answer<CommandReply>>, FleetAbort> {
        Ok(pictures
            .iter()
            .map(|(id, states)| self.pilots.get_mut(id).and_then(|p| p.on_picture(states)).into())
            .collect())
    }
}
