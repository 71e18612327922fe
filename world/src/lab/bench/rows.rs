//! What `bench` measures and what it fails below: the plan, the checks, and
//! one row type per table.

use crate::lab::bench::floor::Round;
use crate::lab::bench_sim::SpeedRow;

/// What `bench` measures: the full set, or `--quick` (under 2 minutes, for CI).
#[derive(Debug, Clone)]
pub struct Plan {
    pub quick: bool,
    /// How many times each figure and its anchor are measured, in turn (the
    /// best of each kept: on a shared machine the best is the least disturbed).
    pub repeats: u32,
    pub lockstep_sizes: Vec<u32>,
    pub lockstep_ticks: u64,
    pub realtime_agents: u32,
    pub realtime_seconds: f64,
    pub sim_sizes: Vec<u32>,
    pub sim_ticks: u64,
    /// Sizes at which every law is flown (the simulator table is the paper law's).
    pub law_sizes: Vec<u32>,
    /// Every law is flown on this many threads too (`sim --threads`; the
    /// machine's cores, 1: not).
    pub law_threads: usize,
    pub all_pairs_up_to: u32,
    pub write_n: u32,
    pub write_ticks: u64,
    /// The live view's row: agents and ticks.
    pub live_agents: u32,
    pub live_ticks: u64,
    /// Fleets of agent processes: sizes, and ticks each.
    pub fleet_sizes: Vec<u32>,
    pub fleet_ticks: u64,
}

impl Plan {
    pub fn new(quick: bool) -> Plan {
        if quick {
            Plan {
                quick,
                repeats: 2,
                lockstep_sizes: vec![1, 3, 10],
                lockstep_ticks: 400,
                realtime_agents: 10,
                realtime_seconds: 3.0,
                sim_sizes: vec![10, 100, 1000],
                sim_ticks: 100,
                law_sizes: vec![100, 1000],
                law_threads: crate::jobs_or_cores(None),
                all_pairs_up_to: 100,
                write_n: 300,
                write_ticks: 200,
                live_agents: 10,
                live_ticks: 300,
                fleet_sizes: vec![100],
                fleet_ticks: 50,
            }
        } else {
            Plan {
                quick,
                // Three: with two, the floor's best at 30 agents still moved by ±7 %
                // between invocations.
                repeats: 3,
                lockstep_sizes: vec![1, 3, 10, 30, 100],
                lockstep_ticks: 1000,
                realtime_agents: 100,
                realtime_seconds: 10.0,
                sim_sizes: vec![10, 100, 1000, 10000],
                sim_ticks: 500,
                law_sizes: vec![100, 1000, 10000],
                law_threads: crate::jobs_or_cores(None),
                all_pairs_up_to: 1000,
                write_n: 1000,
                write_ticks: 500,
                live_agents: 100,
                live_ticks: 1000,
                fleet_sizes: vec![300, 1000],
                fleet_ticks: 200,
            }
        }
    }
}

/// The regression thresholds a bench fails below, quick or full: loose, for
/// a noisy shared machine. The full bench also fails on every goal it
/// states ([`crate::lab::bench::goals`]).
pub struct Checks;

impl Checks {
    /// Lockstep ticks/s at least this share of the floor's, at every size and both link delays.
    pub const MIN_FLOOR_RATIO: f64 = 0.2;
    /// Realtime: at most this share of commands missing at their tick (late or never).
    pub const MAX_MISSING_SHARE: f64 = 0.1;
    /// Realtime: the median delivered age within this of the earliest an
    /// agent can use a state, the injected delay rounded up to a tick [s].
    pub const MAX_AGE_ERROR: f64 = 0.03;
    /// Simulator: cost per vehicle-tick at the largest size at most this many
    /// times that at N = 100 (the smallest size if 100 is not flown).
    pub const MAX_COST_RATIO: f64 = 3.0;
    /// Writing the run folder adds at most this share of the loop's own time
    /// (the goal is 0.5 at N = 1000 with a core free for the writer thread;
    /// this bound catches a regression on a loaded machine).
    pub const MAX_WRITE_SHARE: f64 = 2.5;
}

/// One lockstep size and link delay: the run and its floor.
#[derive(Debug, Clone)]
pub struct LockstepRow {
    pub agents: u32,
    /// A link delay of one tick (else zero): a tick is one round trip either way.
    pub delayed: bool,
    pub ticks: u64,
    /// Neighbour states in a picture, on average (sets the floor's message size).
    pub states_per_picture: f64,
    /// The bytes of a tick's message out and its answer back.
    pub round: Round,
    pub run_rate: f64,
    pub floor_rate: f64,
    /// The tight floor: its clients echo inside Zenoh's callback, as agents answer.
    pub tight_floor_rate: f64,
    /// The same run over a default local run's transport: Zenoh's unix socket
    /// in a private folder (the run above is over loopback TCP).
    pub unix_rate: f64,
    /// The tight floor over that unix socket: Zenoh's own round trip there.
    pub unix_tight_floor_rate: f64,
}

impl LockstepRow {
    pub fn ratio(&self) -> f64 {
        self.run_rate / self.floor_rate
    }

    pub fn tight_ratio(&self) -> f64 {
        self.run_rate / self.tight_floor_rate
    }

    /// A row of these rates, for the tests of what is said from rows.
    #[cfg(test)]
    pub fn of_rates(agents: u32, delayed: bool, [run, floor, tight, unix, unix_tight]: [f64; 5]) -> LockstepRow {
        LockstepRow {
            agents,
            delayed,
            ticks: 1000,
            states_per_picture: 1.0,
            round: Round { out_bytes: 0, back_bytes: 0 },
            run_rate: run,
            floor_rate: floor,
            tight_floor_rate: tight,
            unix_rate: unix,
            unix_tight_floor_rate: unix_tight,
        }
    }

    /// The private unix socket's run against the TCP run.
    pub fn unix_ratio(&self) -> f64 {
        self.unix_rate / self.run_rate
    }

    /// Zenoh's own round trip over the private unix socket against over loopback TCP.
    pub fn unix_floor_ratio(&self) -> f64 {
        self.unix_tight_floor_rate / self.tight_floor_rate
    }
}

/// The realtime run's figures.
#[derive(Debug, Clone)]
pub struct RealtimeRow {
    pub agents: u32,
    pub dt: f64,
    pub delay: f64,
    pub ticks: u64,
    /// Commands that came after their tick had closed; each is also in `missing_share`.
    pub late_share: f64,
    /// Commands not there when their tick closed (the last one held), late or never.
    pub missing_share: f64,
    pub age_p50: Option<f64>,
    pub age_p99: Option<f64>,
    /// The youngest a delivered state can be: the injected delay rounded up
    /// to the tick whose truth it comes with [s].
    pub first_use: f64,
    pub rss_mean: f64,
    pub rss_max: f64,
    pub threads_max: u32,
    pub samples: usize,
}

/// What writing the run folder costs.
#[derive(Debug, Clone)]
pub struct WriteRow {
    pub n: u32,
    pub ticks: u64,
    pub repeats: u32,
    pub loop_only: f64,
    pub with_folder: f64,
    /// After the loop: summary, plots.
    pub finish: f64,
}

impl WriteRow {
    pub fn share(&self) -> f64 {
        (self.with_folder - self.loop_only) / self.loop_only
    }
}

/// The live view's cost: the same lockstep run plain, with `--live`, and
/// with a viewer that never reads.
#[derive(Debug, Clone)]
pub struct LiveRow {
    pub agents: u32,
    pub ticks: u64,
    pub plain_rate: f64,
    pub live_rate: f64,
    pub stalled_rate: f64,
    /// The stalled viewer's runs flew every tick as the plain ones did.
    pub same_trajectory: bool,
    /// Data messages queued for the stalled viewer over the repeats, and of
    /// those dropped (its queue full).
    pub stalled_queued: u64,
    pub stalled_dropped: u64,
}

impl LiveRow {
    /// What `--live` adds to a tick with no viewer [µs].
    pub fn live_cost_us(&self) -> f64 {
        1e6 / self.live_rate - 1e6 / self.plain_rate
    }

    /// Ticks/s with a viewer that never reads, against the plain run's.
    pub fn stalled_ratio(&self) -> f64 {
        self.stalled_rate / self.plain_rate
    }
}

/// A fleet of agent processes: how long it took to join, how fast it flew,
/// and each agent's memory.
#[derive(Debug, Clone)]
pub struct FleetRow {
    pub agents: u32,
    pub ticks: u64,
    pub joined_seconds: f64,
    pub tick_rate: f64,
    pub rss_max_mb: f64,
    /// The anonymous part of an agent's resident memory, at most.
    pub private_max_mb: f64,
    pub threads_max: u32,
    pub samples: usize,
}

/// Everything one bench measured.
#[derive(Debug, Clone)]
pub struct BenchResults {
    pub plan: Plan,
    pub machine: String,
    /// Which agent build every agent process of the bench ran ([`crate::runtime::procs::agent_build_name`]).
    pub agents: String,
    pub lockstep: Vec<LockstepRow>,
    pub realtime: RealtimeRow,
    pub sim: Vec<SpeedRow>,
    /// Every law at [`Plan::law_sizes`].
    pub laws: Vec<SpeedRow>,
    pub write: WriteRow,
    pub live: LiveRow,
    pub fleets: Vec<FleetRow>,
}
