//! The one tick loop under both clocks, in process: faults are handled the
//! same way whatever the clock, and virtual realtime is deterministic, exact
//! about delays, strict about deadlines, and equal to lockstep where it must be.

use std::collections::BTreeMap;
use uavca_common::engine::flight::Flight;
use uavca_common::engine::link::nanos;
use uavca_common::engine::tick_loop::{FleetAbort, Transport};
use uavca_common::engine::virtual_fleet::VirtualFleet;
use uavca_common::engine::world_core::WorldCore;
use uavca_common::model::modes::Mode;
use uavca_common::model::scenario::Override;
use uavca_common::proto::drops::DropCounts;
use uavca_common::proto::to_world::{FromAgent, StateReport};
use uavca_common::proto::wire::Message;
use uavca_common::record::events::EventKind;
use uavca_common::record::rows::{events_csv, metrics_csv, trajectory_csv};
use uavca_common::Scenario;

fn scenario(file: &str, sets: &[&str]) -> Scenario {
    let path = format!("{}/../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::parse(&text, &Override::all(&sets).unwrap()).unwrap().0
}

/// The vehicle whose agent misbehaves.
const BAD: u32 = 1;

/// The in-process fleet with a faulty agent for vehicle [`BAD`]: it announces
/// a false position every 7th tick, the other mode every 13th, and says
/// nothing at all every 11th. Everything the world hands the other agents is
/// kept, to check it.
struct Faulty {
    inner: VirtualFleet,
    forged: u64,
    /// States announced in the other mode than the agent's own.
    mode_forged: u64,
    /// Honest states whose mode is not that of the last decision the world
    /// received (its command was swallowed): at zero delay the world relayed that one.
    mode_drift: u64,
    /// The mode of the last command of [`BAD`] that reached the world.
    received_mode: Mode,
    swallowed_commands: Vec<u64>,
    swallowed_states: u64,
    /// Every state of [`BAD`] the other agents were handed.
    seen_by_others: Vec<StateReport>,
}

impl Faulty {
    fn new(s: &Scenario) -> Self {
        Faulty {
            inner: VirtualFleet::new(s).unwrap(),
            forged: 0,
            mode_forged: 0,
            mode_drift: 0,
            received_mode: Mode::Safe,
            swallowed_commands: Vec::new(),
            swallowed_states: 0,
            seen_by_others: Vec::new(),
        }
    }

    fn forge(&mut self, mut s: StateReport) -> StateReport {
        if s.tick % 7 == 3 {
            s.kin.x += 100.0;
            self.forged += 1;
        } else if s.tick % 13 == 6 {
            s.mode = if s.mode == Mode::Safe { Mode::Danger } else { Mode::Safe };
            self.mode_forged += 1;
        } else if s.mode != self.received_mode {
            self.mode_drift += 1;
        }
        s
    }
}

impl Transport for Faulty {
    fn now(&self) -> u64 {
        self.inner.now()
    }

    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        let states = match message {
            Message::Picture { states, .. } => states.as_slice(),
            Message::Step { picture, .. } => picture.as_slice(),
            _ => &[],
        };
        if id != BAD {
            self.seen_by_others.extend(states.iter().filter(|s| s.id == BAD));
        }
        self.inner.send(id, message)
    }

    fn announce(&mut self, state: &StateReport) -> Result<(), FleetAbort> {
        self.inner.announce(state)
    }

    fn next(&mut self, deadline: u64, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        loop {
            let Some(m) = self.inner.next(deadline, drops)? else { return Ok(None) };
            if m.id() != BAD {
                return Ok(Some(m));
            }
            let silent = m.tick() % 11 == 5;
            return Ok(Some(match m {
                FromAgent::State(s) => FromAgent::State(self.forge(s)),
                FromAgent::Command(c) if silent => {
                    self.swallowed_commands.push(c.tick);
                    continue;
                }
                FromAgent::StepReply(_, c) if silent => {
                    // One message carries both: the state goes missing with the command.
                    self.swallowed_commands.push(c.tick);
                    self.swallowed_states += 1;
                    continue;
                }
                FromAgent::StepReply(s, c) => {
                    let s = self.forge(s);
                    self.received_mode = c.decision.mode;
                    FromAgent::StepReply(s, c)
                }
                other => other,
            }));
        }
    }

    fn is_live(&self, id: u32) -> bool {
        self.inner.is_live(id)
    }
}

fn count(core: &WorldCore, kind: EventKind) -> usize {
    core.events().iter().filter(|e| e.kind == kind && e.id == BAD).count()
}

/// The same body under every clock and phase layout.
#[test]
fn faults_are_handled_the_same_way_under_both_clocks() {
    for sets in [
        vec!["link.delay=0.0"],
        vec!["link.delay=0.02"],
        vec!["link.delay=0.02", "sim.clock=\"realtime\""],
        vec!["link.delay=0.0237", "sim.clock=\"realtime\""],
    ] {
        let s = scenario("circle-8.toml", &sets);
        let mut fleet = Faulty::new(&s);
        let core = Flight::new(&s).over(&mut fleet).unwrap();
        let c = core.commands();
        assert!(fleet.forged > 10 && fleet.swallowed_commands.len() > 5, "{sets:?}: the faults happened");
        assert!(fleet.mode_forged > 5, "{sets:?}: modes were forged");
        // A state that disagrees with the truth is replaced and counted. The
        // mode is the agent's own to say, but at zero delay in lockstep the
        // world relays a state before the agent answers, with the mode of the
        // last decision it received: an announced mode that differs (forged,
        // or after a swallowed command) is a mismatch there (docs/MODEL.md §7).
        let relayed_ahead = sets == ["link.delay=0.0"];
        assert!(!relayed_ahead || fleet.mode_drift > 0, "{sets:?}: a swallowed command changed a mode");
        let mismatched = fleet.forged + if relayed_ahead { fleet.mode_forged + fleet.mode_drift } else { 0 };
        assert_eq!(c.states_mismatched, mismatched, "{sets:?}");
        assert_eq!(count(&core, EventKind::StateMismatch) as u64, mismatched, "{sets:?}");
        assert_eq!(c.states_missing, fleet.swallowed_states, "{sets:?}");
        // A missing command is held and recorded.
        assert_eq!(c.missing, fleet.swallowed_commands.len() as u64, "{sets:?}");
        assert_eq!(count(&core, EventKind::CommandMissing), fleet.swallowed_commands.len(), "{sets:?}");
        let omega: BTreeMap<u64, f64> = core.rows().iter().filter(|r| r.id == BAD).map(|r| (r.tick, r.omega)).collect();
        for k in &fleet.swallowed_commands {
            assert_eq!(omega[k], omega[&(k - 1)], "{sets:?}: tick {k} holds the command of tick {}", k - 1);
        }
        // Neighbours receive only checked states: each is the truth of its tick.
        let truth: BTreeMap<u64, StateReport> =
            core.rows().iter().filter(|r| r.id == BAD).map(|r| (r.tick, *r)).collect();
        assert!(fleet.seen_by_others.len() > 50, "{sets:?}: neighbours heard vehicle {BAD}");
        for s in &fleet.seen_by_others {
            assert_eq!(s.kin, truth[&s.tick].kin, "{sets:?}: a neighbour was handed an unchecked state {s:?}");
        }
    }
}

#[test]
fn virtual_realtime_holds_and_counts_a_command_that_misses_its_deadline() {
    // Agents take 1.5 ticks to answer: every command lands in the next tick.
    let s = scenario("paper-5.2.toml", &["sim.clock=\"realtime\"", "sim.turnaround=0.015", "sim.duration=1.0"]);
    let core = Flight::new(&s).in_process().unwrap();
    let c = core.commands();
    let vehicle_ticks = core.rows().iter().filter(|r| !s.is_intruder(r.id)).count() as u64;
    assert_eq!(c.missing, vehicle_ticks, "no command was in time");
    // Every command but those of the last tick arrives late, and is counted so.
    assert_eq!(c.late, vehicle_ticks - 3);
    assert_eq!(core.events().iter().filter(|e| e.kind == EventKind::CommandLate).count() as u64, c.late);
    // Held: each vehicle flies its initial command (straight) throughout.
    assert!(core.rows().iter().all(|r| r.omega == 0.0));
    // The states were late too: the truth stood in for each of them.
    assert_eq!(c.states_missing, vehicle_ticks);

    // Half a tick of turnaround is in time.
    let s = scenario("paper-5.2.toml", &["sim.clock=\"realtime\"", "sim.turnaround=0.005"]);
    let c = Flight::new(&s).in_process().unwrap().commands().clone();
    assert_eq!((c.missing, c.late, c.states_missing), (0, 0, 0));
}

/// A state is due `delay` after the world heard it (`turnaround` after its
/// truth went out) and is handed to its receiver with the first truth at or
/// after that: the age counted is its age when the receiver can first use it.
#[test]
fn virtual_realtime_delivers_with_the_first_truth_after_the_injected_delay_plus_turnaround() {
    let dt = nanos(0.01); // circle-8's tick
    for (delay, turnaround, ticks) in [(0.0237, 0.0, 3), (0.0237, 0.003, 3), (0.0237, 0.0071, 4), (0.05, 0.0071, 6)] {
        let sets = [
            "sim.clock=\"realtime\"".to_string(),
            format!("link.delay={delay}"),
            format!("sim.turnaround={turnaround}"),
        ];
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let core = Flight::new(&scenario("circle-8.toml", &sets)).in_process().unwrap();
        let ages = &core.link().stats.ages;
        let due = nanos(delay) + nanos(turnaround);
        assert_eq!(due.div_ceil(dt), ticks, "{delay} {turnaround}: the case's own arithmetic");
        let expected = (ticks * dt) as f64 / 1e9;
        assert!(ages.len() > 1000, "{delay} {turnaround}: {} deliveries", ages.len());
        let bins: Vec<(f64, u64)> = ages.bins().collect();
        assert_eq!(bins, vec![(expected, ages.len())], "{delay} {turnaround}: ages other than {expected}");
    }
}

/// `circle-8` in realtime over a link with delay, jitter, loss and a turnaround.
fn lossy_realtime_circle() -> Scenario {
    let sets =
        ["sim.clock=\"realtime\"", "link.delay=0.013", "link.jitter=0.02", "link.loss=0.2", "sim.turnaround=0.002"];
    scenario("circle-8.toml", &sets)
}

fn outputs(core: &WorldCore) -> (String, String, String) {
    (trajectory_csv(core.rows()), metrics_csv(core.samples()), events_csv(core.events()))
}

#[test]
fn virtual_realtime_is_byte_identical_run_to_run() {
    let s = lossy_realtime_circle();
    let a = Flight::new(&s).in_process().unwrap();
    let b = Flight::new(&s).in_process().unwrap();
    assert!(a.link().stats.dropped > 0);
    assert!(outputs(&a) == outputs(&b));
}

#[test]
fn virtual_realtime_equals_lockstep_at_whole_tick_delays() {
    for file in ["paper-5.1.toml", "paper-5.2.toml", "circle-8.toml"] {
        for link in [["link.delay=0.01", "link.loss=0.0"], ["link.delay=0.03", "link.loss=0.2"]] {
            let lockstep = Flight::new(&scenario(file, &link)).in_process().unwrap();
            let mut sets = link.to_vec();
            sets.push("sim.clock=\"realtime\"");
            let realtime = Flight::new(&scenario(file, &sets)).in_process().unwrap();
            assert!(trajectory_csv(lockstep.rows()) == trajectory_csv(realtime.rows()), "{file} {link:?}");
            assert!(metrics_csv(lockstep.samples()) == metrics_csv(realtime.samples()), "{file} {link:?}");
            assert_eq!(lockstep.link().stats.delivered, realtime.link().stats.delivered, "{file} {link:?}");
        }
    }
    // At zero delay a realtime agent answers its truth before its neighbours'
    // states of the same tick exist, so it hears them one tick later than
    // lockstep's two phases let it: the flights differ (docs/MODEL.md §7).
    let lockstep = Flight::new(&scenario("circle-8.toml", &[])).in_process().unwrap();
    let realtime = Flight::new(&scenario("circle-8.toml", &["sim.clock=\"realtime\""])).in_process().unwrap();
    assert!(trajectory_csv(lockstep.rows()) != trajectory_csv(realtime.rows()));
}

/// The in-process fleet, watched: how old each picture's states are against
/// the truth they travel with, whether anything but a `Step` goes out, and
/// whether anything but a `StepReply` comes back.
struct Watched {
    inner: VirtualFleet,
    steps: u64,
    states: u64,
    /// The ticks by which a picture's states are older than its truth.
    ages: BTreeMap<u64, u64>,
    others: u64,
    step_replies: u64,
    other_replies: u64,
}

impl Watched {
    fn new(s: &Scenario) -> Self {
        let inner = VirtualFleet::new(s).unwrap();
        Watched { inner, steps: 0, states: 0, ages: BTreeMap::new(), others: 0, step_replies: 0, other_replies: 0 }
    }
}

impl Transport for Watched {
    fn now(&self) -> u64 {
        self.inner.now()
    }

    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        match message {
            Message::Step { truth, picture } => {
                self.steps += 1;
                for s in picture {
                    self.states += 1;
                    *self.ages.entry(truth.tick - s.tick).or_default() += 1;
                }
            }
            _ => self.others += 1,
        }
        self.inner.send(id, message)
    }

    fn announce(&mut self, state: &StateReport) -> Result<(), FleetAbort> {
        self.inner.announce(state)
    }

    fn next(&mut self, deadline: u64, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        let m = self.inner.next(deadline, drops)?;
        match m {
            Some(FromAgent::StepReply(..)) => self.step_replies += 1,
            Some(_) => self.other_replies += 1,
            None => {}
        }
        Ok(m)
    }

    fn is_live(&self, id: u32) -> bool {
        self.inner.is_live(id)
    }
}

/// A lockstep tick is one `Step` to each agent at every delay: at zero delay
/// its picture holds the neighbours' states of that very tick (relayed before
/// the agents answer, and confirmed by their answers), at a delay of one tick
/// those of the tick before.
#[test]
fn a_lockstep_tick_is_one_step_whose_picture_is_as_old_as_the_delay() {
    for (sets, age) in [(vec![], 0u64), (vec!["link.delay=0.01"], 1)] {
        let s = scenario("circle-8.toml", &sets);
        let mut fleet = Watched::new(&s);
        let core = Flight::new(&s).over(&mut fleet).unwrap();
        assert_eq!(fleet.others, 0, "{sets:?}: only steps go out in lockstep");
        assert_eq!(fleet.steps, core.rows().len() as u64, "{sets:?}: one step per vehicle and tick");
        assert!(fleet.states > 1000, "{sets:?}: the vehicles met ({} states handed)", fleet.states);
        assert_eq!(fleet.ages, BTreeMap::from([(age, fleet.states)]), "{sets:?}");
        assert_eq!(core.commands().states_mismatched, 0, "{sets:?}: every answer was the state relayed");
    }
}

/// A realtime relay tick is one `Step` to each agent, its truth with what the
/// link delivered to it since the last one, and one `StepReply` back: a
/// delivery never goes out alone, as the agent would only hold it until its
/// next truth. The states travel a whole number of ticks: the injected delay
/// (2.37 to 3.37 ticks here) rounded up to the truth that follows it.
#[test]
fn a_realtime_relay_tick_is_one_step_each_way() {
    let s = scenario("circle-8.toml", &["sim.clock=\"realtime\"", "link.delay=0.0237", "link.jitter=0.01"]);
    let mut fleet = Watched::new(&s);
    let core = Flight::new(&s).over(&mut fleet).unwrap();
    let vehicle_ticks = core.rows().len() as u64;
    assert_eq!((fleet.others, fleet.other_replies), (0, 0), "only steps out, only step replies back");
    assert_eq!((fleet.steps, fleet.step_replies), (vehicle_ticks, vehicle_ticks), "one each way per vehicle and tick");
    assert!(fleet.states > 1000, "the vehicles met ({} states handed)", fleet.states);
    assert_eq!(fleet.ages.keys().copied().collect::<Vec<_>>(), vec![3, 4], "{:?}", fleet.ages);
    let c = core.commands();
    assert_eq!((c.missing, c.states_missing, c.states_mismatched), (0, 0, 0));
}

/// The in-process fleet handed each realtime `Step` as a picture, then its
/// truth, in two messages (as a world that hands deliveries out alone does):
/// the agents answer with a state and a command, two messages.
struct Split(VirtualFleet);

impl Transport for Split {
    fn now(&self) -> u64 {
        self.0.now()
    }

    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        match message {
            Message::Step { truth, picture } => {
                self.0.send(id, &Message::Picture { tick: truth.tick, states: picture.clone() })?;
                self.0.send(id, &Message::Truth(*truth))
            }
            m => self.0.send(id, m),
        }
    }

    fn announce(&mut self, state: &StateReport) -> Result<(), FleetAbort> {
        self.0.announce(state)
    }

    fn next(&mut self, deadline: u64, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        self.0.next(deadline, drops)
    }

    fn is_live(&self, id: u32) -> bool {
        self.0.is_live(id)
    }
}

/// An agent that is handed a realtime tick as one step flies as one handed a
/// picture and then its truth, bit for bit, and the world takes either answer.
#[test]
fn a_realtime_step_flies_as_a_picture_then_its_truth() {
    let s = lossy_realtime_circle();
    let whole = Flight::new(&s).in_process().unwrap();
    let mut split = Split(VirtualFleet::new(&s).unwrap());
    let parts = Flight::new(&s).over(&mut split).unwrap();
    assert!(outputs(&whole) == outputs(&parts));
    assert_eq!(whole.commands(), parts.commands());
    assert_eq!(whole.commands().states_missing, 0);
}
