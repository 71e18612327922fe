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
use crate::engine::tick_loop::{FleetAbort, Transport};
use crate::model::scenario::{LinkMode, Scenario};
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
        crate::model::by_id::position_by_id(&self.ids, id, |&i| i)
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

/// Why the in-process simulator cannot fly a scenario.
#[derive(Debug, Clone, thiserror::Error)]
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
