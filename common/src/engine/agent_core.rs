//! What one agent does with each message from the world, whatever carries it:
//! the `uavca-agent` process and the in-process fleet both drive this type,
//! so the distributed run and the reference fly the same agent.

use crate::engine::pilot::{Airspace, Pilot, PilotError, RosterChange};
use crate::model::scenario::{Clock, LinkMode, Scenario};
use crate::proto::drops::{DropCounts, DropReason};
use crate::proto::to_world::{CommandReply, StateReport};
use crate::proto::wire::{Control, Message};
use std::sync::Arc;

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
        AgentCore::in_airspace(scenario, id, Airspace::of(scenario))
    }

    /// [`AgentCore::new`] in `airspace`, which must be [`Airspace::of`] `scenario`.
    pub fn in_airspace(scenario: &Scenario, id: u32, airspace: Arc<Airspace>) -> Result<Self, PilotError> {
        Ok(AgentCore {
            pilot: Pilot::in_airspace(scenario, id, airspace)?,
            realtime: scenario.sim.clock == Clock::Realtime,
            direct: scenario.link.mode == LinkMode::Direct,
            pending: Vec::new(),
            drops: DropCounts::default(),
        })
    }

    pub fn id(&self) -> u32 {
        self.pilot.id()
    }

    /// Messages the agent and its pilot dropped, by reason.
    pub fn drops(&self) -> DropCounts {
        let mut all = self.drops.clone();
        all.merge(self.pilot.drops());
        all
    }

    /// Counts a payload dropped before it became a message (malformed, wrong version).
    pub fn dropped(&mut self, reason: DropReason) {
        self.drops.count(reason);
    }

    /// The transport's own drops, before any payload was read: counted with the agent's.
    pub fn drops_mut(&mut self) -> &mut DropCounts {
        &mut self.drops
    }

    /// Neighbours heard, forgotten and heard again since the last call (see
    /// [`Pilot::take_roster_changes`]).
    pub fn take_roster_changes(&mut self) -> Vec<RosterChange> {
        self.pilot.take_roster_changes()
    }

    /// Reacts to one message from the world (or, direct link, from a neighbour).
    pub fn handle(&mut self, message: Message) -> AgentAction {
        let id = self.id();
        let mut out = Vec::with_capacity(2);
        match message {
            Message::Truth(truth) if truth.id == id => {
                // A truth it cannot expect next is dropped by the pilot (counted): no answer.
                if let Some(state) = self.pilot.on_truth(&truth) {
                    out.push(Message::State(state));
                    if self.realtime {
                        out.extend(self.decide_on_pending().map(Message::Command));
                    }
                }
            }
            Message::Picture { tick, states } => match self.pilot.check_picture_tick(tick, self.realtime) {
                Err(reason) => self.drops.count(reason),
                Ok(()) if self.realtime => self.pending.extend(states),
                // A picture before any truth (joined mid-tick) has no tick to answer: on_picture says None.
                Ok(()) => out.extend(self.pilot.on_picture(&states).map(Message::Command)),
            },
            Message::State(s) if self.direct && s.id != id => self.pending.push(s),
            // Our own state, echoed back, or a relay run's broadcast: nothing to do.
            Message::State(_) => {}
            // Realtime: what the link delivered since the last truth comes with
            // this one; kept with anything delivered alone, decided on at once,
            // answered in one message (a refused truth takes its picture with it).
            Message::Step { truth, picture } if truth.id == id && self.realtime => {
                if let Some(state) = self.pilot.on_truth(&truth) {
                    self.pending.extend(picture);
                    out.push(match self.decide_on_pending() {
                        Some(command) => Message::StepReply { state, command },
                        None => Message::State(state),
                    });
                }
            }
            Message::Step { truth, picture } if truth.id == id => {
                if let Some(state) = self.pilot.on_truth(&truth) {
                    out.extend(self.pilot.on_picture(&picture).map(|command| Message::StepReply { state, command }));
                }
            }
            Message::Control(Control::End) => return AgentAction::End,
            Message::Admission(_) => {}
            _ => self.drops.count(DropReason::UnexpectedMessage),
        }
        AgentAction::Send(out)
    }

    /// Realtime: decides at once, on the newest information there is (every
    /// state delivered since the last decision).
    fn decide_on_pending(&mut self) -> Option<CommandReply> {
        let pending = std::mem::take(&mut self.pending);
        self.pilot.on_picture(&pending)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::proto::drops::DropReason;
    use crate::proto::to_agent::Truth;

    fn scenario() -> Scenario {
        let text = "name = \"t\"\n[sim]\ndt = 0.01\nduration = 2.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [0.0, 5.0]\ngoal = [10.0, 5.0]\n";
        Scenario::parse(text, &[]).unwrap().0
    }

    fn truth(tick: u64) -> Truth {
        let kin = crate::model::dynamics::Kinematics { x: tick as f64 * 0.05, y: 0.0, psi: 0.0, v: 5.0 };
        Truth { tick, t: tick as f64 * 0.01, id: 0, kin, waypoint: 0, omega: 0.0 }
    }

    fn answers(a: AgentAction) -> Vec<Message> {
        match a {
            AgentAction::Send(m) => m,
            AgentAction::End => panic!("ended"),
        }
    }

    #[test]
    fn a_truth_from_far_ahead_is_dropped_and_does_not_wedge_the_pilot() {
        let mut agent = AgentCore::new(&scenario(), 0).unwrap();
        assert_eq!(answers(agent.handle(Message::Truth(truth(3)))).len(), 1);
        let mut forged = truth(u64::MAX);
        forged.t = u64::MAX as f64 * 0.01;
        assert!(answers(agent.handle(Message::Truth(forged))).is_empty(), "beyond the run");
        // A jump ahead within the bound is taken (ticks can be missed).
        assert_eq!(answers(agent.handle(Message::Truth(truth(199)))).len(), 1);
        let mut skewed = truth(199);
        skewed.t += 1.0;
        assert!(answers(agent.handle(Message::Truth(skewed))).is_empty(), "a time not its tick's");
        assert!(answers(agent.handle(Message::Truth(truth(150)))).is_empty(), "older than the last");
        let d = agent.drops();
        assert_eq!(d.get(DropReason::FutureTick), 1);
        assert_eq!(d.get(DropReason::InconsistentTime), 1);
        assert_eq!(d.get(DropReason::StaleTick), 1);
        // The pilot still flies on the newest real truth: no wedge.
        assert!(matches!(
            answers(agent.handle(Message::Picture { tick: 199, states: vec![] }))[..],
            [Message::Command(_)]
        ));
    }

    fn realtime_scenario() -> Scenario {
        let realtime = crate::model::scenario::Override::all(&["sim.clock=\"realtime\"".to_string()]).unwrap();
        scenario().with(&realtime).unwrap()
    }

    #[test]
    fn a_realtime_step_is_answered_in_one_message_and_its_picture_used() {
        let mut agent = AgentCore::new(&realtime_scenario(), 0).unwrap();
        let mut neighbour = truth(4).report(crate::model::modes::Mode::Safe);
        neighbour.id = 1;
        // A state delivered alone waits for the next truth, and is used with the step's.
        assert!(answers(agent.handle(Message::Picture { tick: 4, states: vec![neighbour] })).is_empty());
        let out = answers(agent.handle(Message::Step { truth: truth(4), picture: vec![] }));
        assert!(matches!(&out[..], [Message::StepReply { state, command }] if state.tick == 4 && command.tick == 4));
        assert_eq!(agent.take_roster_changes(), [RosterChange::Heard { id: 1 }]);
        // A lone truth (a world that sends them) is answered as before: a state, then a command.
        assert!(matches!(
            answers(agent.handle(Message::Truth(truth(5))))[..],
            [Message::State(_), Message::Command(_)]
        ));
        // A refused truth takes its picture with it: no answer, and the picture is not kept.
        let mut other = neighbour;
        other.id = 2;
        other.tick = 5;
        assert!(answers(agent.handle(Message::Step { truth: truth(3), picture: vec![other] })).is_empty());
        assert_eq!(agent.drops().get(DropReason::StaleTick), 1);
        answers(agent.handle(Message::Step { truth: truth(6), picture: vec![] }));
        assert!(agent.take_roster_changes().is_empty(), "vehicle 2 was never heard");
    }

    #[test]
    fn lockstep_pictures_of_another_tick_and_untimely_neighbour_states_are_dropped() {
        let mut agent = AgentCore::new(&scenario(), 0).unwrap();
        answers(agent.handle(Message::Truth(truth(10))));
        assert!(answers(agent.handle(Message::Picture { tick: 11, states: vec![] })).is_empty());
        assert!(answers(agent.handle(Message::Picture { tick: 9, states: vec![] })).is_empty());
        let mut liar = truth(10).report(crate::model::modes::Mode::Safe);
        liar.id = 1;
        liar.t = 1e9; // would never go stale
        let out = answers(agent.handle(Message::Picture { tick: 10, states: vec![liar] }));
        assert!(matches!(out[..], [Message::Command(_)]));
        let d = agent.drops();
        assert_eq!((d.get(DropReason::FutureTick), d.get(DropReason::StaleTick)), (1, 1));
        assert_eq!(d.get(DropReason::InconsistentTime), 1);
    }

    #[test]
    fn a_silent_neighbour_is_forgotten_after_stale_after_and_heard_again() {
        let mut agent = AgentCore::new(&scenario(), 0).unwrap();
        let neighbour = |tick: u64| {
            let mut s = truth(tick).report(crate::model::modes::Mode::Safe);
            s.id = 1;
            s
        };
        let mut fly = |tick: u64, states: Vec<StateReport>| {
            answers(agent.handle(Message::Truth(truth(tick))));
            answers(agent.handle(Message::Picture { tick, states }));
            agent.take_roster_changes()
        };
        assert_eq!(fly(10, vec![neighbour(10)]), [RosterChange::Heard { id: 1 }]);
        assert!(fly(11, vec![neighbour(11)]).is_empty(), "a known neighbour is no news");
        // Silent from tick 12: still held while its newest state (tick 11) is at most
        // `stale_after` (0.5 s = 50 ticks) old, forgotten the tick after.
        assert!(fly(61, vec![]).is_empty());
        match fly(62, vec![])[..] {
            [RosterChange::Forgotten { id: 1, silent, at }] => {
                assert!((silent - 0.51).abs() < 1e-9 && (at - 0.62).abs() < 1e-9, "{silent} {at}")
            }
            ref other => panic!("{other:?}"),
        }
        assert!(fly(63, vec![]).is_empty(), "forgotten once");
        // A backlog state too old to use is not adopted: no heard-again-and-forgotten flapping.
        assert!(fly(64, vec![neighbour(12)]).is_empty());
        assert_eq!(fly(65, vec![neighbour(65)]), [RosterChange::HeardAgain { id: 1, at: 0.65 }]);
        assert!(agent.take_roster_changes().is_empty(), "taken once");
    }
}
