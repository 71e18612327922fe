//! The in-process fleet: one [`AgentCore`] per cooperative vehicle behind the
//! [`Transport`] of the tick loop, on a virtual clock. It is the reference
//! simulator under both clocks: deterministic, no threads, no wall time.
//!
//! Every agent answers a message after `turnaround` nanoseconds of virtual
//! time (zero by default, `sim.turnaround` in a scenario): the time an agent
//! process would take to decide, which realtime must fit into its tick.

use crate::engine::agent_core::{AgentAction, AgentCore};
use crate::engine::link::nanos;
use crate::engine::pilot::PilotError;
use crate::engine::tick_loop::{run_ticks, run_ticks_into, FleetAbort, Pace, TickSink, Transport};
use crate::engine::world_core::WorldCore;
use crate::model::scenario::{LinkMode, Scenario};
use crate::model::spatial::PairSearch;
use crate::proto::drops::DropCounts;
use crate::proto::to_world::{FromAgent, StateReport};
use crate::proto::wire::{from_agent, Message};
use std::collections::VecDeque;

pub struct VirtualFleet {
    /// By id.
    agents: Vec<AgentCore>,
    /// `agents`' ids, searched apart from the agents (which are large) to stay in cache.
    ids: Vec<u32>,
    now: u64,
    turnaround: u64,
    /// Answers in flight to the world, by arrival then send order. The clock
    /// never goes back and every answer takes the same turnaround, so the
    /// arrivals come in send order: a queue.
    inbox: VecDeque<(u64, FromAgent)>,
}

impl VirtualFleet {
    pub fn new(scenario: &Scenario) -> Result<Self, PilotError> {
        let mut ids = scenario.vehicle_ids();
        ids.sort_unstable();
        let agents = ids.iter().map(|&id| AgentCore::new(scenario, id)).collect::<Result<_, _>>()?;
        Ok(VirtualFleet { agents, ids, now: 0, turnaround: nanos(scenario.sim.turnaround), inbox: VecDeque::new() })
    }

    /// The agents by id, e.g. to read what they dropped.
    pub fn agents(&self) -> impl Iterator<Item = &AgentCore> {
        self.agents.iter()
    }

    fn agent(&self, id: u32) -> Option<usize> {
        crate::engine::by_id::position_by_id(&self.ids, id, |&i| i)
    }
}

impl Transport for VirtualFleet {
    fn now(&self) -> u64 {
        self.now
    }

    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        self.send_owned(id, message.clone())
    }

    fn send_owned(&mut self, id: u32, message: Message) -> Result<(), FleetAbort> {
        let Some(i) = self.agent(id) else { return Ok(()) };
        if let AgentAction::Send(replies) = self.agents[i].handle(message) {
            let arrival = self.now.saturating_add(self.turnaround);
            for r in replies.into_iter().filter_map(from_agent) {
                self.inbox.push_back((arrival, r));
            }
        }
        Ok(())
    }

    fn announce(&mut self, _state: &StateReport) -> Result<(), FleetAbort> {
        // `sim` refuses `link.mode = "direct"` before it starts: the real network is that link's delay.
        Err(FleetAbort::Unsupported("the in-process fleet has no direct link"))
    }

    fn next(&mut self, deadline: u64, _drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        match self.inbox.front() {
            Some(&(arrival, _)) if arrival <= deadline => {
                self.now = self.now.max(arrival);
                Ok(self.inbox.pop_front().map(|(_, m)| m))
            }
            _ => {
                self.now = self.now.max(deadline);
                Ok(None)
            }
        }
    }

    fn is_live(&self, id: u32) -> bool {
        self.agent(id).is_some()
    }

    fn agents_can_leave(&self) -> bool {
        // Every agent lives for the whole run.
        false
    }
}

/// Lockstep's phase timeout in process: answers come at once, or after the
/// turnaround; this only bounds a phase whose agent has nothing to say.
const IN_PROCESS_TIMEOUT_NS: u64 = 10_000_000_000;

/// Why the in-process simulator cannot fly a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InProcessError {
    #[error(transparent)]
    Pilot(#[from] PilotError),
    #[error(
        "link.mode = \"direct\": the in-process simulator has no direct link (there the real network is the delay); fly it with `uavca-world run`, or use link.mode = \"relay\""
    )]
    DirectLink,
    #[error("the in-process fleet gave up")]
    Abort(#[from] FleetAbort),
}

/// Can the in-process simulator fly this scenario? (Not on a direct link.)
pub fn check_flyable(scenario: &Scenario) -> Result<(), InProcessError> {
    match scenario.link.mode {
        LinkMode::Direct => Err(InProcessError::DirectLink),
        LinkMode::Relay => Ok(()),
    }
}

/// Flies a scenario in process under its own clock: the reference simulator, start to end.
pub fn fly_in_process(scenario: &Scenario) -> Result<WorldCore, InProcessError> {
    fly_in_process_searching(scenario, PairSearch::default())
}

/// Flies a scenario in process, its pairs found with `search` (the grid, or
/// every pair: the oracle the grid is tested and measured against).
pub fn fly_in_process_searching(scenario: &Scenario, search: PairSearch) -> Result<WorldCore, InProcessError> {
    check_flyable(scenario)?;
    let mut fleet = VirtualFleet::new(scenario)?;
    fly_searching(scenario, &mut fleet, search)
}

/// Flies a scenario in process, handing the world to `sink` after every tick
/// (the run folder streams the records). The world comes back beside the
/// flight's outcome: on an abort it holds what was flown until then.
pub fn fly_in_process_into(
    scenario: &Scenario,
    sink: &mut dyn TickSink,
) -> Result<(WorldCore, Result<(), FleetAbort>), InProcessError> {
    fly_in_process_searching_into(scenario, PairSearch::default(), sink)
}

/// [`fly_in_process_into`] with the pairs found by `search` (the bench flies both).
pub fn fly_in_process_searching_into(
    scenario: &Scenario,
    search: PairSearch,
    sink: &mut dyn TickSink,
) -> Result<(WorldCore, Result<(), FleetAbort>), InProcessError> {
    check_flyable(scenario)?;
    let mut fleet = VirtualFleet::new(scenario)?;
    let pace = Pace::of(scenario, IN_PROCESS_TIMEOUT_NS);
    let mut core = WorldCore::searching(scenario, pace.link_clock(), search);
    let flown = run_ticks_into(&mut core, &mut fleet, pace, sink);
    Ok((core, flown))
}

/// Flies a scenario against any in-process transport (tests wrap the fleet to watch it).
pub fn fly_with(scenario: &Scenario, transport: &mut dyn Transport) -> Result<WorldCore, InProcessError> {
    fly_searching(scenario, transport, PairSearch::default())
}

fn fly_searching(
    scenario: &Scenario,
    transport: &mut dyn Transport,
    search: PairSearch,
) -> Result<WorldCore, InProcessError> {
    let pace = Pace::of(scenario, IN_PROCESS_TIMEOUT_NS);
    let mut core = WorldCore::searching(scenario, pace.link_clock(), search);
    run_ticks(&mut core, transport, pace)?;
    Ok(core)
}
