//! The tick loop's transport over Zenoh: agent processes behind it, the wall
//! clock as its clock. Both clocks of `run` and `serve` use it; the loop
//! itself is `uavca_common::engine::tick_loop::run_ticks`.

use crate::runtime::net_world::WorldNet;
use std::time::{Duration, Instant};
use uavca_common::engine::tick_loop::{FleetAbort, Transport};
use uavca_common::proto::drops::DropCounts;
use uavca_common::proto::to_world::{FromAgent, StateReport};
use uavca_common::proto::wire::Message;
use uavca_common::record::events::EventKind;

pub struct ZenohTransport<'a> {
    net: &'a mut WorldNet,
    /// Time 0 of the run on the wall clock.
    epoch: Instant,
    /// The last tick logged (every 50th, once).
    logged: Option<u64>,
}

impl<'a> ZenohTransport<'a> {
    /// A transport whose clock starts now.
    pub fn new(net: &'a mut WorldNet) -> Self {
        ZenohTransport { net, epoch: Instant::now(), logged: None }
    }

    /// The wall-clock instant `ns` nanoseconds after the start (far in the future for huge values).
    fn instant(&self, ns: u64) -> Instant {
        let far = Duration::from_secs(86_400 * 365);
        self.epoch.checked_add(Duration::from_nanos(ns).min(far)).unwrap_or_else(|| Instant::now() + far)
    }
}

impl Transport for ZenohTransport<'_> {
    fn now(&self) -> u64 {
        u64::try_from(self.epoch.elapsed().as_nanos()).unwrap_or(u64::MAX)
    }

    fn send(&mut self, id: u32, message: &Message) -> Result<(), FleetAbort> {
        if let Message::Truth(t) | Message::Step { truth: t, .. } = message {
            if t.tick.is_multiple_of(50) && self.logged != Some(t.tick) {
                self.logged = Some(t.tick);
                tracing::info!("tick {}", t.tick);
            }
        }
        self.net.send_to(id, message)
    }

    fn announce(&mut self, state: &StateReport) -> Result<(), FleetAbort> {
        self.net.announce(state)
    }

    fn next(&mut self, deadline: u64, drops: &mut DropCounts) -> Result<Option<FromAgent>, FleetAbort> {
        let at = self.instant(deadline);
        self.net.next(at, drops)
    }

    fn is_live(&self, id: u32) -> bool {
        self.net.presence.is_live(id)
    }

    fn presence_events(&mut self) -> Vec<(u32, EventKind, String)> {
        self.net.drain_presence()
    }
}
