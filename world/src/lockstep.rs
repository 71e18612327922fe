//! The lockstep clock over Zenoh: the core's [`Fleet`] with agent processes
//! behind it. Each phase publishes to every live agent, then gathers their
//! answers until all are in or the tick timeout passes.

use crate::net_world::{FromAgent, WorldNet};
use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};
use uavca_common::messages::{CommandReply, StateReport, Truth};
use uavca_common::record::EventRow;
use uavca_common::wire::Message;
use uavca_common::world_core::{Answer, Fleet, FleetAbort, StepAnswers};

pub struct ZenohFleet<'a> {
    pub net: &'a mut WorldNet,
    /// Longest wait for one phase's answers.
    pub timeout: Duration,
    /// Vehicles sent the truth of the current tick: only they get its picture.
    this_tick: BTreeSet<u32>,
}

impl<'a> ZenohFleet<'a> {
    pub fn new(net: &'a mut WorldNet, timeout: Duration) -> Self {
        ZenohFleet { net, timeout, this_tick: BTreeSet::new() }
    }

    /// Gathers one answer of tick `tick` from each of `waiting`, until all are
    /// in, their agents left, or the timeout passes.
    fn gather(
        &mut self,
        tick: u64,
        mut waiting: BTreeSet<u32>,
        wanted: fn(&FromAgent) -> bool,
    ) -> Result<BTreeMap<u32, FromAgent>, FleetAbort> {
        let deadline = Instant::now() + self.timeout;
        let mut got = BTreeMap::new();
        loop {
            waiting.retain(|id| self.net.presence.is_live(*id));
            if waiting.is_empty() {
                return Ok(got);
            }
            let Some(m) = self.net.next(deadline)? else { return Ok(got) };
            if m.tick() != tick {
                self.net.drops.count("stale_tick");
            } else if !wanted(&m) {
                // E.g. a state that missed phase 1 arriving in phase 2: not this phase's answer.
                self.net.drops.count("late_for_its_phase");
            } else if waiting.remove(&m.id()) {
                got.insert(m.id(), m);
            } else {
                self.net.drops.count("duplicate_or_unasked");
            }
        }
    }

    fn answer<T>(&self, id: u32, got: Option<T>) -> Answer<T> {
        crate::realtime::answer(self.net, id, got)
    }

    fn send_truths(&mut self, truths: &[Truth], make: impl Fn(&Truth) -> Message) -> Result<BTreeSet<u32>, FleetAbort> {
        self.this_tick.clear();
        for t in truths {
            if self.net.presence.is_live(t.id) {
                self.net.send_truth(t.id, &make(t))?;
                self.this_tick.insert(t.id);
            }
        }
        Ok(self.this_tick.clone())
    }
}

impl Fleet for ZenohFleet<'_> {
    fn states(&mut self, tick: u64, truths: &[Truth]) -> Result<Vec<Answer<StateReport>>, FleetAbort> {
        if tick.is_multiple_of(50) {
            tracing::info!("tick {tick}");
        }
        let sent = self.send_truths(truths, |t| Message::Truth(*t))?;
        let mut got = self.gather(tick, sent, |m| matches!(m, FromAgent::State(_)))?;
        Ok(truths
            .iter()
            .map(|t| {
                let s = match got.remove(&t.id) {
                    Some(FromAgent::State(s)) => Some(s),
                    _ => None,
                };
                self.answer(t.id, s)
            })
            .collect())
    }

    fn commands(
        &mut self,
        tick: u64,
        pictures: &[(u32, Vec<StateReport>)],
    ) -> Result<Vec<Answer<CommandReply>>, FleetAbort> {
        let mut sent = BTreeSet::new();
        for (id, states) in pictures {
            if self.this_tick.contains(id) && self.net.presence.is_live(*id) {
                self.net.send_picture(*id, &Message::Picture { tick, states: states.clone() })?;
                sent.insert(*id);
            }
        }
        let mut got = self.gather(tick, sent.clone(), |m| matches!(m, FromAgent::Command(_)))?;
        Ok(pictures
            .iter()
            .map(|(id, _)| {
                if !sent.contains(id) {
                    return Answer::Absent;
                }
                let c = match got.remove(id) {
                    Some(FromAgent::Command(c)) => Some(c),
                    _ => None,
                };
                self.answer(*id, c)
            })
            .collect())
    }

    fn step(
        &mut self,
        tick: u64,
        truths: &[Truth],
        pictures: &[(u32, Vec<StateReport>)],
    ) -> Result<StepAnswers, FleetAbort> {
        let by_id: BTreeMap<u32, &Vec<StateReport>> = pictures.iter().map(|(id, p)| (*id, p)).collect();
        let empty = Vec::new();
        let sent = self.send_truths(truths, |t| Message::Step {
            truth: *t,
            picture: by_id.get(&t.id).map_or(&empty, |p| *p).clone(),
        })?;
        let mut got = self.gather(tick, sent, |m| matches!(m, FromAgent::StepReply(..)))?;
        let mut states = Vec::new();
        let mut commands = Vec::new();
        for t in truths {
            let (s, c) = match got.remove(&t.id) {
                Some(FromAgent::StepReply(s, c)) => (Some(s), Some(c)),
                _ => (None, None),
            };
            states.push(self.answer(t.id, s));
            commands.push(self.answer(t.id, c));
        }
        Ok((states, commands))
    }

    fn drain_events(&mut self, tick: u64, t: f64) -> Vec<EventRow> {
        self.net.drain_events(tick, t)
    }
}
