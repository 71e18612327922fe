//! One way to fly a scenario, whatever carries it: in process on the virtual
//! fleet (`sim`, the suite, sweeps, tests) or over another transport (the
//! Zenoh one of `run`), with its records kept in the world or streamed to a sink.
//!
//! ```
//! # use uavca_common::engine::flight::Flight;
//! # let text = "name = \"x\"\n[sim]\ndt = 0.1\nduration = 1.0\n[[vehicles]]\nid = 0\nstart = [0.0, 0.0]\ngoal = [5.0, 0.0]\n";
//! # let scenario = uavca_common::Scenario::load(text, &[]).unwrap().scenario;
//! let world = Flight::new(&scenario).in_process().unwrap();
//! assert_eq!(world.tick(), scenario.ticks());
//! ```

use crate::engine::tick_loop::{run_ticks_into, FleetAbort, KeepInWorld, Pace, TickSink, Transport};
use crate::engine::virtual_fleet::{check_flyable, InProcessError, VirtualFleet};
use crate::engine::world_core::WorldCore;
use crate::model::scenario::Scenario;
use crate::model::spatial::PairSearch;

/// Lockstep's phase timeout in process: answers come at once, or after the
/// turnaround; this only bounds a phase whose agent has nothing to say [ns].
const IN_PROCESS_TIMEOUT_NS: u64 = 10_000_000_000;

/// A scenario about to be flown, and how.
#[derive(Debug, Clone, Copy)]
pub struct Flight<'a> {
    scenario: &'a Scenario,
    search: PairSearch,
    phase_timeout: u64,
    /// Threads the in-process agents decide on (1: the caller's alone).
    threads: usize,
}

impl<'a> Flight<'a> {
    /// `scenario` with the spatial index and the in-process phase timeout.
    pub fn new(scenario: &'a Scenario) -> Flight<'a> {
        Flight { scenario, search: PairSearch::default(), phase_timeout: IN_PROCESS_TIMEOUT_NS, threads: 1 }
    }

    /// Pairs found by `search` (the grid, or every pair: the oracle the grid
    /// is tested and measured against).
    pub fn searching(self, search: PairSearch) -> Flight<'a> {
        Flight { search, ..self }
    }

    /// How long a lockstep phase waits for its answers [ns] (`run --tick-timeout`).
    pub fn phase_timeout(self, nanos: u64) -> Flight<'a> {
        Flight { phase_timeout: nanos, ..self }
    }

    /// In process, the agents decide on `threads` threads (`sim --threads`);
    /// the flight is the same bit for bit on any number.
    pub fn threads(self, threads: usize) -> Flight<'a> {
        Flight { threads, ..self }
    }

    /// The pace of this flight: the scenario's clock with this phase timeout.
    pub fn pace(&self) -> Pace {
        Pace::of(self.scenario, self.phase_timeout)
    }

    /// The world this flight starts from (a transport that must gather its
    /// agents first counts their drops in it, then hands it to [`Flight::run`]).
    pub fn world(&self) -> WorldCore {
        WorldCore::searching(self.scenario, self.pace().link_clock(), self.search)
    }

    /// Flies `core` to its end over `transport`, handing it to `sink` after every tick.
    pub fn run(
        &self,
        core: &mut WorldCore,
        transport: &mut dyn Transport,
        sink: &mut dyn TickSink,
    ) -> Result<(), FleetAbort> {
        run_ticks_into(core, transport, self.pace(), sink)
    }

    /// Flies over `transport`, every record kept in the world (tests wrap the fleet to watch it).
    pub fn over(&self, transport: &mut dyn Transport) -> Result<WorldCore, FleetAbort> {
        let mut core = self.world();
        self.run(&mut core, transport, &mut KeepInWorld)?;
        Ok(core)
    }

    /// Flies in process under the scenario's own clock, start to end: the reference.
    pub fn in_process(&self) -> Result<WorldCore, InProcessError> {
        let (core, flown) = self.in_process_into(&mut KeepInWorld)?;
        flown?;
        Ok(core)
    }

    /// Flies in process, handing the world to `sink` after every tick (the run
    /// folder streams the records). The world comes back beside the flight's
    /// outcome: on an abort it holds what was flown until then.
    pub fn in_process_into(
        &self,
        sink: &mut dyn TickSink,
    ) -> Result<(WorldCore, Result<(), FleetAbort>), InProcessError> {
        check_flyable(self.scenario)?;
        let mut fleet = VirtualFleet::new(self.scenario)?.on_threads(self.threads)?;
        let mut core = self.world();
        let flown = self.run(&mut core, &mut fleet, sink);
        Ok((core, flown))
    }
}
