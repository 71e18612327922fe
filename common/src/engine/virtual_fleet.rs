//! The in-process fleet: one [`AgentCore`] per cooperative vehicle behind the
//! [`Transport`] of the tick loop, on a virtual clock. It is the reference
//! simulator under both clocks: deterministic, no wall time, the same bits on
//! one thread or many.
//!
//! Every agent answers a message after `turnaround` nanoseconds of virtual
//! time (zero by default, `sim.turnaround` in a scenario): the time an agent
//! process would take to decide, which realtime must fit into its tick.
//!
//! Messages are handled when the world next asks for an answer, all those
//! sent since at once: on a pool of threads ([`VirtualFleet::on_threads`]),
//! each agent its own, as the agent processes of `run` decide side by side.
//! An agent's answer depends only on its own state and its messages, and the
//! answers are queued in send order, so the flight is the same bit for bit.

use crate::engine::agent_core::{AgentAction, AgentCore};
use crate::engine::link::nanos;
use crate::engine::pilot::{Airspace, PilotError};
use crate::engine::tick_loop::{FleetAbort, Transport};
use crate::model::scenario::{Clock, LinkMode, Scenario};
use crate::proto::drops::DropCounts;
use crate::proto::to_world::{FromAgent, StateReport};
use crate::proto::wire::{from_agent, Message};
use std::collections::VecDeque;

/// Fewest messages handled on the pool at once: below, handing them out costs
/// more than the threads save (a cheap answer is a fraction of a microsecond,
/// a hand-out a few).
const AT_ONCE_MIN: usize = 64;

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
    /// Messages sent and not yet handled, in send order, by agent index. The
    /// clock moves only in [`Transport::next`], which handles them first: all
    /// were sent at `now`.
    pending: Vec<(usize, Message)>,
    /// The threads the agents decide on; none: on the caller's.
    pool: Option<rayon::ThreadPool>,
    /// Realtime: an agent decides on its truth (lockstep: on its picture).
    realtime: bool,
}

impl VirtualFleet {
    pub fn new(scenario: &Scenario) -> Result<Self, PilotError> {
        let mut ids = scenario.vehicle_ids();
        ids.sort_unstable();
        let airspace = Airspace::of(scenario);
        let agents =
            ids.iter().map(|&id| AgentCore::in_airspace(scenario, id, airspace.clone())).collect::<Result<_, _>>()?;
        Ok(VirtualFleet {
            agents,
            ids,
            now: 0,
            turnaround: nanos(scenario.sim.turnaround),
            inbox: VecDeque::new(),
            pending: Vec::new(),
            pool: None,
            realtime: scenario.sim.clock == Clock::Realtime,
        })
    }

    /// The agents decide on `threads` threads (1: on the caller's, no pool).
    pub fn on_threads(self, threads: usize) -> Result<Self, InProcessError> {
        if threads <= 1 {
            return Ok(VirtualFleet { pool: None, ..self });
        }
        // The caller's thread takes a share too: the pool is the others.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads - 1)
            .thread_name(|i| format!("uavca-agents-{i}"))
            .build()
            .map_err(|e| InProcessError::Threads { threads, reason: e.to_string() })?;
        Ok(VirtualFleet { pool: Some(pool), ..self })
    }

    fn agent(&self, id: u32) -> Option<usize> {
        crate::model::by_id::position_by_id(&self.ids, id, |&i| i)
    }

    /// Handles every pending message and queues the answers, in send order.
    fn handle_pending(&mut self) {
        if self.pending.is_empty() {
            return;
        }
        // Drained, not taken: the buffer keeps its room for the next batch.
        let mut pending = std::mem::take(&mut self.pending);
        let at_once = self.pool.is_some() && self.worth_handing_out(&pending);
        let arrival = self.now.saturating_add(self.turnaround);
        let inbox = &mut self.inbox;
        let mut queue = |action: AgentAction| {
            if let AgentAction::Send(replies) = action {
                inbox.extend(replies.into_iter().filter_map(from_agent).map(|r| (arrival, r)));
            }
        };
        match &self.pool {
            Some(pool) if at_once => {
                handle_at_once(pool, &mut self.agents, pending.drain(..)).into_iter().for_each(queue);
            }
            _ => pending.drain(..).for_each(|(i, m)| queue(self.agents[i].handle(m))),
        }
        self.pending = pending;
    }

    /// Are `pending` worth the pool? Enough of them, each agent's at most
    /// once in agent order (as the tick loop sends), and decisions: the rest
    /// (a truth answered with a state, a delivery kept for later) costs less
    /// than its hand-out.
    fn worth_handing_out(&self, pending: &[(usize, Message)]) -> bool {
        let decides = |m: &Message| match m {
            Message::Step { .. } => true,
            Message::Picture { .. } => !self.realtime,
            Message::Truth(_) => self.realtime,
            _ => false,
        };
        pending.len() >= AT_ONCE_MIN && pending.iter().any(|(_, m)| decides(m)) && one_each_in_order(pending)
    }
}

/// Each agent at most once, in agent order (as the tick loop sends): each
/// message can go to its agent on its own thread.
fn one_each_in_order(pending: &[(usize, Message)]) -> bool {
    pending.windows(2).all(|w| w[0].0 < w[1].0)
}

/// Each message handled by its agent, in as many shares as the pool has
/// threads and one more, that one on the caller's thread (it would only wait
/// otherwise); the actions in send order. `pending` must name each agent at
/// most once, in agent order.
fn handle_at_once(
    pool: &rayon::ThreadPool,
    agents: &mut [AgentCore],
    pending: impl ExactSizeIterator<Item = (usize, Message)>,
) -> Vec<AgentAction> {
    let mut jobs: Vec<(&mut AgentCore, Option<Message>)> = Vec::with_capacity(pending.len());
    let mut rest = agents.iter_mut().enumerate();
    for (i, message) in pending {
        // Agent order: the agent is ahead in `rest`.
        let (_, agent) = rest.find(|(j, _)| *j == i).expect("pending messages name their agents in agent order");
        jobs.push((agent, Some(message)));
    }
    let mut actions: Vec<Option<AgentAction>> = Vec::new();
    actions.resize_with(jobs.len(), || None);
    let share = jobs.len().div_ceil(pool.current_num_threads() + 1);
    let handle = |jobs: &mut [(&mut AgentCore, Option<Message>)], out: &mut [Option<AgentAction>]| {
        for ((agent, message), action) in jobs.iter_mut().zip(out) {
            *action = message.take().map(|m| agent.handle(m));
        }
    };
    pool.in_place_scope(|scope| {
        let mut shares = jobs.chunks_mut(share).zip(actions.chunks_mut(share));
        let mine = shares.next();
        for (jobs, out) in shares {
            scope.spawn(move |_| handle(jobs, out));
        }
        if let Some((jobs, out)) = mine {
            handle(jobs, out);
        }
    });
    actions.into_iter().flatten().collect()
}

impl Transport for VirtualFleet {
    fn now(&self) -> u64 {
        self.now
    }

    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        self.send_owned(id, message.clone())
    }

    fn send_owned(&mut self, id: u32, message: Message) -> Result<(), FleetAbort> {
        if let Some(i) = self.agent(id) {
            self.pending.push((i, message));
        }
        Ok(())
    }

    fn announce(&mut self, _state: &StateReport) -> Result<(), FleetAbort> {
        // `sim` refuses `link.mode = "direct"` before it starts: the real network is that link's delay.
        Err(FleetAbort::Unsupported("the in-process fleet has no direct link"))
    }

    fn next(&mut self, deadline: u64, _drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        self.handle_pending();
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
    #[error("could not start {threads} threads for the agents: {reason}")]
    Threads { threads: usize, reason: String },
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
