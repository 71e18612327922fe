//! What one agent does with each message from the world, whatever carries it:
//! the `uavca-agent` process and the in-process fleet both drive this type,
//! so the distributed run and the reference fly the same agent.

use crate::events::{DropCounts, DropReason};
use crate::messages::StateReport;
use crate::pilot::{Pilot, PilotError};
use crate::scenario::{Clock, LinkMode, Scenario};
use crate::wire::{Control, Message};

/// What the agent does after a message.
#[derive(Debug, Clone, PartialEq)]
pub enum AgentAction {
    /// Publish these (possibly none).
    Send(Vec<Message>),
    /// The run is over.
    End,
}

/// One agent: its pilot, and the neighbour states waiting for its next decision.
pub struct AgentCore {
    pilot: Pilot,
    realtime: bool,
    direct: bool,
    /// Realtime: states delivered since the last decision, used at the next truth.
    pending: Vec<StateReport>,
    drops: DropCounts,
}

impl AgentCore {
    pub fn new(scenario: &Scenario, id: u32) -> Result<Self, PilotError> {
        Ok(AgentCore {
            pilot: Pilot::new(scenario, id)?,
            realtime: scenario.sim.clock == Clock::Realtime,
            direct: scenario.link.mode == LinkMode::Direct,
            pending: Vec::new(),
            drops: DropCounts::default(),
        })
    }

    pub fn id(&self) -> u32 {
        self.pilot.id()
    }

    /// Messages the agent dropped, by reason.
    pub fn drops(&self) -> &DropCounts {
        &self.drops
    }

    /// Counts a payload dropped before it became a message (malformed, wrong version).
    pub fn dropped(&mut self, reason: DropReason) {
        self.drops.count(reason);
    }

    /// Truths and neighbour states the pilot dropped for a tick that makes no sense.
    pub fn nonsense_ticks(&self) -> u64 {
        self.pilot.dropped()
    }

    /// Reacts to one message from the world (or, direct link, from a neighbour).
    pub fn handle(&mut self, message: Message) -> AgentAction {
        let id = self.id();
        let mut out = Vec::new();
        match message {
            Message::Truth(truth) if truth.id == id => {
                out.push(Message::State(self.pilot.on_truth(&truth)));
                if self.realtime {
                    // Realtime: act at once on the newest information there is.
                    let pending = std::mem::take(&mut self.pending);
                    out.extend(self.pilot.on_picture(&pending).map(Message::Command));
                }
            }
            Message::Picture { states, .. } if self.realtime => self.pending.extend(states),
            // A picture before any truth (joined mid-tick) has no tick to answer: on_picture says None.
            Message::Picture { states, .. } => out.extend(self.pilot.on_picture(&states).map(Message::Command)),
            Message::State(s) if self.direct && s.id != id => self.pending.push(s),
            // Our own state, echoed back, or a relay run's broadcast: nothing to do.
            Message::State(_) => {}
            Message::Step { truth, picture } if truth.id == id => {
                let state = self.pilot.on_truth(&truth);
                if let Some(command) = self.pilot.on_picture(&picture) {
                    out.push(Message::StepReply { state, command });
                }
            }
            Message::Control(Control::End) => return AgentAction::End,
            Message::Admission(_) => {}
            _ => self.drops.count(DropReason::UnexpectedMessage),
        }
        AgentAction::Send(out)
    }
}
