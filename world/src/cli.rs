//! Command-line interface of `uavca-world`.

use crate::lab::gen::GenKind;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use uavca_common::model::scenario::Override;

#[derive(Debug, Parser)]
#[command(
    name = "uavca-world",
    version,
    about = "The uavca world: flies scenarios in process (sim) or with one agent process per UAV over Zenoh (run, serve)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The scenario and its overrides, shared by every command that flies one.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML, see scenarios/).
    pub scenario: PathBuf,
    /// Override a scenario key, e.g. `--set params.policy=none --set link.delay=0.05`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Run folder to write (default: a new folder under runs/). An existing non-empty folder is refused.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the run folder already at --out (only a folder holding a scenario.toml).
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Write the MCAP log here instead of run.mcap in the run folder.
    #[arg(long)]
    pub mcap: Option<PathBuf>,
    /// The MCAP log's profile: Foxglove's schemas, or ROS 2's (CDR, for `ros2 bag`).
    #[arg(long, value_enum, default_value_t)]
    pub mcap_profile: crate::run_folder::mcap::McapProfile,
    /// Watch the run in Foxglove while it flies: its WebSocket server on this
    /// loopback address (default 127.0.0.1:8765), the log's channels as they are written.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = crate::run_folder::mcap::live::DEFAULT_LIVE, value_parser = crate::run_folder::mcap::live::live_address)]
    pub live: Option<std::net::SocketAddr>,
}

impl ScenarioArgs {
    /// `--mcap`, `--mcap-profile` and `--live`.
    pub fn mcap_spec(&self) -> crate::run_folder::mcap::McapSpec {
        crate::run_folder::mcap::McapSpec { path: self.mcap.clone(), profile: self.mcap_profile, live: self.live }
    }
}

/// Zenoh options of `run` and `serve`.
#[derive(Debug, Clone, Args)]
pub struct NetArgs {
    /// Embed a Zenoh router listening here (default: a free loopback TCP port for `run`).
    #[arg(long, conflicts_with = "connect", value_name = "ENDPOINT")]
    pub listen: Option<String>,
    /// Join an existing Zenoh router (e.g. your own zenohd) instead of embedding one.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Option<String>,
    /// Run name, the `<run>` of every key `uavca/<run>/...` (default: from the scenario name).
    #[arg(long)]
    pub run: Option<String>,
    /// Longest wait for one lockstep phase's answers [s]; a missing answer holds the last command.
    #[arg(long, default_value_t = 2.0)]
    pub tick_timeout: f64,
    /// Publish the run to ROS 2 over rmw_zenoh in this domain (default 0): per
    /// vehicle `/uavca/<run>/vehicle_<id>/pose` and `.../odom`, and `/uavca/<run>/events`.
    #[arg(long, value_name = "DOMAIN", num_args = 0..=1, default_missing_value = "0")]
    pub ros2: Option<u32>,
    /// The ROS side's Zenoh router to publish through (rmw_zenohd's default endpoint).
    #[arg(long, value_name = "ENDPOINT", default_value = crate::runtime::ros2::DEFAULT_ROS2_ROUTER, requires = "ros2")]
    pub ros2_router: String,
    #[command(flatten)]
    pub security: SecurityArgs,
}

impl NetArgs {
    /// `--ros2` and `--ros2-router`, checked.
    pub fn ros2_target(&self) -> anyhow::Result<Option<crate::runtime::ros2::Ros2Target>> {
        use crate::runtime::ros2::{Ros2Target, MAX_DOMAIN};
        match self.ros2 {
            Some(d) if d > MAX_DOMAIN => anyhow::bail!("--ros2 {d}: expected a ROS 2 domain id from 0 to {MAX_DOMAIN}"),
            Some(domain) => Ok(Some(Ros2Target { domain, router: self.ros2_router.clone() })),
            None => Ok(None),
        }
    }
}

/// TLS and zenoh config options of `run`, `serve` and `router`.
#[derive(Debug, Clone, Args)]
pub struct SecurityArgs {
    /// Mutual TLS with the certificates in DIR (`uavca-world certs`), and access
    /// control per vehicle on the router; endpoints are then tls/HOST:PORT.
    #[arg(long, value_name = "DIR")]
    pub tls: Option<PathBuf>,
    /// Listen beyond loopback in plain TCP anyway (anyone who reaches the port can steer every vehicle).
    #[arg(long)]
    pub insecure: bool,
    /// A zenoh config file (json5) as the base of this process's session; uavca's settings go on top.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Seconds a silent link lives before its peer counts as gone (zenoh's lease;
    /// default 2, and 10 for `run`, whose agents share its host; at least 0.2);
    /// spawned agents get the same.
    #[arg(long, value_name = "SECONDS")]
    pub lease: Option<f64>,
}

impl SecurityArgs {
    pub fn security(&self) -> anyhow::Result<crate::runtime::security::Security> {
        Ok(crate::runtime::security::Security {
            tls: self.tls.clone(),
            zenoh_config: self.zenoh_config.clone(),
            insecure: self.insecure,
            lease: self.lease.map(uavca_common::flags::lease).transpose()?,
        })
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly a scenario with the in-process reference simulator.
    Sim {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Threads the agents decide on, side by side (the flight is the same
        /// bit for bit on any number). Worth it for a law whose decisions
        /// cost more than handing them out (`cone`); BENCHMARKS.md measures each law.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
        threads: u16,
    },
    /// Fly a scenario with one uavca-agent process per vehicle over Zenoh (the main job).
    Run {
        #[command(flatten)]
        scenario: ScenarioArgs,
        #[command(flatten)]
        net: NetArgs,
        /// The uavca-agent binary (default: next to uavca-world).
        #[arg(long)]
        agent_bin: Option<PathBuf>,
        /// Secure this run with fresh certificates in a private temporary folder:
        /// mutual TLS and access control, on loopback.
        #[arg(long, conflicts_with = "tls")]
        secure: bool,
        /// Longest wait for every agent to join [s].
        #[arg(long, default_value_t = 30.0)]
        join_timeout: f64,
    },
    /// Serve a scenario to agents started elsewhere (other hosts), starting when all have joined.
    Serve {
        #[command(flatten)]
        scenario: ScenarioArgs,
        #[command(flatten)]
        net: NetArgs,
        /// Longest wait for every agent to join [s].
        #[arg(long, default_value_t = 300.0)]
        join_timeout: f64,
    },
    /// A grid of runs: every combination of the varied values, times the seeds.
    Sweep {
        /// Scenario file.
        scenario: PathBuf,
        /// A key and its values, e.g. `--vary params.r_conflict_in=1.2,1.5,1.8`; repeat for a grid.
        #[arg(long, required = true, value_name = "KEY=V1,V2,...")]
        vary: Vec<crate::lab::sweep::grid::Vary>,
        /// Override a scenario key for every run.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<Override>,
        /// Seeds per cell (sim.seed = 1..=N).
        #[arg(long, default_value_t = 1)]
        seeds: u64,
        /// Each seed moves every vehicle's start by up to this much in x and y [m].
        #[arg(long, default_value_t = 0.0)]
        start_jitter: f64,
        #[arg(long, value_enum, default_value_t = crate::lab::sweep::grid::SweepEngine::Sim)]
        engine: crate::lab::sweep::grid::SweepEngine,
        /// Runs in parallel (default: the number of cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Output folder (sweep.csv, the plot, and one folder per run).
        #[arg(long, default_value = "runs/sweep")]
        out: PathBuf,
        /// The summary number to plot against the first varied key.
        #[arg(long, default_value = "min_separation")]
        metric: String,
        /// Fly only the I-th of N interleaved slices of the grid (cells I-1, I-1+N, ...), for `sweep-merge`.
        #[arg(long, value_name = "I/N")]
        shard: Option<crate::lab::sweep::manifest::Shard>,
    },
    /// Join the folders of `sweep --shard I/N` (all N of them) into one sweep.csv and plot.
    SweepMerge {
        /// Output folder for the merged sweep.csv, sweep.json and the plot.
        #[arg(long)]
        out: PathBuf,
        /// The shard folders, in any order.
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
    },
    /// The physical limit: minimum start distance to keep R_s at full turn, against encounter angle.
    Feasibility {
        /// Scenario file (its speed, omega_max, R_s, R_c_in and R_d are used).
        scenario: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<Override>,
        /// Folder for feasibility.png / .svg.
        #[arg(long, default_value = "runs/feasibility")]
        out: PathBuf,
    },
    /// Rank the avoidance laws on one fixed, seeded suite at several delays, with and without compensation.
    BenchPolicies {
        /// Which cases: `tune`, the suite laws are tuned on, or `eval`, the
        /// held-out evaluation set (seeds 1000000 to 1002399), flown only to report.
        #[arg(long, value_enum, default_value = "tune")]
        cases: crate::lab::bench_policies::cases::Set,
        /// Override a scenario key in every case, e.g. `params.cone_guard=true` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<Override>,
        /// A small subset that runs in well under a minute.
        #[arg(long)]
        quick: bool,
        /// Fly only the I-th of N interleaved slices of the cases; the shards' bench.csv rows concatenate.
        #[arg(long, value_name = "I/N")]
        shard: Option<crate::lab::sweep::manifest::Shard>,
        #[arg(long, default_value = "runs/bench-policies")]
        out: PathBuf,
        /// The repository root (for scenarios/).
        #[arg(long, default_value = ".")]
        repo: PathBuf,
        /// Runs in parallel (default: the number of cores).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Rebuild summary.json of a run folder from its rows on disk (e.g. after the world was killed).
    Summarize {
        /// The run folder (scenario.toml, trajectory.csv, events.csv).
        dir: PathBuf,
    },
    /// The in-process loop's vehicle-ticks/s at equal density (random crossings, 8·√N m box), per law, grid and all pairs.
    BenchSim {
        /// The laws to fly, comma-separated (default: every law).
        #[arg(long, value_delimiter = ',')]
        policy: Vec<uavca_common::model::params::PolicyName>,
        /// Fleet sizes, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "100,1000,10000")]
        n: Vec<u32>,
        /// Ticks of one flight; every size flies flights back to back up to one flight of the largest.
        #[arg(long, default_value_t = 500)]
        ticks: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fly the all-pairs oracle too, for N up to this.
        #[arg(long, default_value_t = 1000)]
        all_pairs_up_to: u32,
        /// Rounds, each measuring every size in turn; each size's fastest round is reported.
        #[arg(long, default_value_t = 1)]
        repeats: u32,
        /// Fly each size on this many threads too (`sim --threads`), beside one; 1: not.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
        threads: u16,
    },
    /// Every performance figure beside its anchor: lockstep against a raw-Zenoh floor, realtime, agents, simulator, output.
    Bench {
        /// The CI subset (under 2 minutes); fails below the same documented thresholds.
        #[arg(long)]
        quick: bool,
        /// Write the section into this Markdown file (between its markers, e.g. BENCHMARKS.md) instead of printing it.
        #[arg(long, value_name = "FILE")]
        out: Option<std::path::PathBuf>,
        /// The uavca-agent binary (default: next to uavca-world).
        #[arg(long, value_name = "PATH")]
        agent_bin: Option<std::path::PathBuf>,
        /// Measure only lockstep against its floor, at these agent counts, and print that table
        /// (for studying one size; the section of BENCHMARKS.md needs the whole bench).
        #[arg(long, value_name = "N,...", value_delimiter = ',', conflicts_with_all = ["out", "quick"])]
        lockstep: Option<Vec<u32>>,
        /// Measure only the run folder's write time against the loop's, and print that table.
        #[arg(long, conflicts_with_all = ["out", "quick", "lockstep"])]
        writing: bool,
        /// Measure only fleets of agent processes of these sizes (join, ticks/s, memory), and print that table.
        #[arg(long, value_name = "N,...", value_delimiter = ',', conflicts_with_all = ["out", "quick", "lockstep", "writing"])]
        fleets: Option<Vec<u32>>,
    },
    /// Regenerate RESULTS.md and its figures (results/) from the shipped scenarios.
    Report {
        /// The repository root (where RESULTS.md and scenarios/ are).
        #[arg(long, default_value = ".")]
        repo: PathBuf,
        /// Use the quick policy suite (the file says so).
        #[arg(long)]
        quick: bool,
    },
    /// A plain Zenoh router (a stand-in for zenohd); with --tls and a scenario, it enforces the run's access control.
    Router {
        #[arg(long, value_name = "ENDPOINT")]
        listen: String,
        #[command(flatten)]
        security: SecurityArgs,
        /// With --tls: the scenario whose roster the access-control rules are generated for.
        #[arg(long, value_name = "SCENARIO", requires = "tls")]
        scenario: Option<PathBuf>,
        /// With --scenario: the run name (default: from the scenario name).
        #[arg(long, requires = "scenario")]
        run: Option<String>,
        /// Stop after this many seconds (default: until Ctrl-C).
        #[arg(long = "for")]
        seconds: Option<f64>,
    },
    /// Print a zenoh router config (json5) with mutual TLS and the run's access control, for your own zenohd.
    Acl {
        /// Scenario file (its roster and link mode decide the rules).
        scenario: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<Override>,
        /// The certificate folder (`uavca-world certs`); the router uses world.pem/world.key.
        #[arg(long, value_name = "DIR")]
        tls: PathBuf,
        /// Run name (default: from the scenario name).
        #[arg(long)]
        run: Option<String>,
        /// The endpoint zenohd listens on.
        #[arg(long, default_value = "tls/0.0.0.0:7447")]
        listen: String,
    },
    /// Write a certificate set for mutual TLS: a CA, the world, and one per vehicle id.
    Certs {
        /// Folder to write ca.pem, world.pem/.key and agent-<id>.pem/.key into.
        #[arg(long)]
        out: PathBuf,
        /// Vehicle ids, e.g. `0,1,2` or `0-7`.
        #[arg(long, value_parser = crate::cli::parse_ids)]
        ids: IdList,
        /// Another name the world's host is reached by (DNS name or IP address); repeat for several.
        #[arg(long = "host", value_name = "NAME")]
        hosts: Vec<String>,
        /// Days the new certificates are valid (there is no revocation: keep it short).
        #[arg(long, default_value_t = crate::runtime::certs::DEFAULT_DAYS)]
        days: u32,
        /// Sign new agents with the CA already in --out (ca.pem and ca.key), so a fleet can grow.
        #[arg(long)]
        reuse_ca: bool,
    },
    /// Write a generated scenario file.
    Gen {
        #[command(subcommand)]
        kind: GenKind,
    },
}

/// Vehicle ids given as `0,1,2`, `0-7` or a mix (`0-3,7`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IdList(pub Vec<u32>);

/// Parses an [`IdList`], refusing anything but ids and ascending ranges.
pub fn parse_ids(text: &str) -> Result<IdList, String> {
    let mut ids = Vec::new();
    for part in text.split(',').map(str::trim) {
        let bad = || format!("`{part}`: expected an id (e.g. 3) or a range (e.g. 0-7)");
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (u32, u32) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
                if a > b || b - a > 100_000 {
                    return Err(bad());
                }
                ids.extend(a..=b);
            }
            None => ids.push(part.parse().map_err(|_| bad())?),
        }
    }
    ids.sort_unstable();
    ids.dedup();
    Ok(IdList(ids))
}
