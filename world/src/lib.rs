//! The uavca world: loads scenarios, flies them in process or against agent
//! processes over Zenoh, and writes the run folder.

pub mod cli;
pub mod fly;
pub mod lab;
pub mod run_folder;
pub mod runtime;

use anyhow::{bail, Result};
use cli::{Cli, Command, NetArgs, ScenarioArgs};
use std::path::Path;
use std::time::Duration;
use uavca_common::model::params::PolicyName;
use uavca_common::proto::keys::Keys;
use uavca_common::score::summary::Engine;
use uavca_common::Scenario;

/// A `--NAME` flag in seconds, bounded (see `uavca_common::flags`).
pub fn seconds(name: &str, s: f64) -> Result<Duration> {
    Ok(uavca_common::flags::seconds(name, s)?)
}

fn fly_distributed(
    args: &ScenarioArgs,
    net: &NetArgs,
    spawn: Option<&Path>,
    join_timeout: f64,
    security: runtime::security::Security,
) -> Result<()> {
    let scenario = fly::scenario_file::load(&args.scenario, &args.overrides)?;
    // Before the run folder or any agent: a fleet the open-file limit cannot hold is refused here.
    runtime::fd_limit::ensure_for(scenario.vehicle_ids().len())?;
    let security = security.for_own_agents(spawn.is_some());
    let run = match &net.run {
        Some(r) => Keys::new(r)?.run().to_string(),
        None => Keys::sanitize(&scenario.name),
    };
    let scheme = if security.tls.is_some() { "tls" } else { "tcp" };
    // Lives as long as the run: removed with its folder when the run ends.
    let mut private_socket = None;
    let attach = match (&net.listen, &net.connect) {
        (_, Some(c)) => runtime::net_world::Attach::Connect(c.clone()),
        (Some(l), None) => {
            security.check_listen(l)?;
            runtime::net_world::Attach::Listen(l.clone())
        }
        (None, None) if spawn.is_none() => {
            bail!("serve needs --listen ENDPOINT (e.g. tls/0.0.0.0:7447 with --tls DIR) or --connect ENDPOINT")
        }
        // Secured: TLS on a free loopback port, with the run's own certificates.
        (None, None) if security.tls.is_some() => {
            runtime::net_world::Attach::Listen(runtime::net_world::free_loopback_endpoint(scheme)?)
        }
        // Otherwise a unix socket only this user can reach (plain loopback TCP only when asked with --listen).
        (None, None) => {
            let s = private_socket.insert(runtime::private::PrivateSocket::new()?);
            runtime::net_world::Attach::Listen(s.endpoint())
        }
    };
    let setup = runtime::distributed::RunSetup {
        run,
        attach,
        spawn,
        join_timeout: seconds("join-timeout", join_timeout)?,
        tick_timeout: seconds("tick-timeout", net.tick_timeout)?,
        mcap: args.mcap_spec(),
        ros2: net.ros2_target()?,
        security,
    };
    let dir = run_folder_for(args, &scenario, Engine::Run)?;
    let out = runtime::distributed::fly_distributed(&scenario, &dir, setup)?;
    print_run(&out);
    Ok(())
}

/// `run`: spawns the agents; `--secure` makes a fresh certificate set for this run only.
fn run_with_agents(scenario: &ScenarioArgs, net: &NetArgs, bin: &Path, join_timeout: f64, secure: bool) -> Result<()> {
    let mut security = net.security.security()?;
    let _certs = if secure {
        let ids = fly::scenario_file::load(&scenario.scenario, &scenario.overrides)?.vehicle_ids();
        let certs = runtime::security::EphemeralCerts::new(&ids)?;
        security.tls = Some(certs.path().to_path_buf());
        Some(certs)
    } else {
        None
    };
    fly_distributed(scenario, net, Some(bin), join_timeout, security)
}

/// `router`: a plain router, or with `--tls` and a scenario, one that enforces its run's access control.
fn run_router(
    listen: &str,
    seconds: Option<f64>,
    sec: &cli::SecurityArgs,
    scenario: Option<&Path>,
    run: Option<&str>,
) -> Result<()> {
    let security = sec.security()?;
    security.check_listen(listen)?;
    let acl = match scenario {
        Some(path) => Some(runtime::acl::rules_for(&fly::scenario_file::load(path, &[])?, run)?),
        None => None,
    };
    if security.tls.is_some() && acl.is_none() {
        bail!("router --tls: give --scenario SCENARIO too, so the router knows whose certificates may do what");
    }
    runtime::router::serve_router(listen, seconds, &security.options(uavca_net::Who::World, acl)?)
}

/// Runs one command of the CLI.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sim { scenario, threads } => sim(&scenario, usize::from(threads)),
        Command::Gen { kind } => lab::gen::generate(&kind),
        Command::Certs { out, ids, hosts, days, reuse_ca } => {
            if days == 0 {
                bail!("certs --days 0: expected at least 1");
            }
            runtime::certs::write_certs(&runtime::certs::CertSpec {
                out: &out,
                ids: &ids.0,
                hosts: &hosts,
                days,
                reuse_ca,
            })?;
            println!("certificates for the world and vehicle(s) {:?} in {}", ids.0, out.display());
            Ok(())
        }
        Command::Run { scenario, net, agent_bin, join_timeout, secure } => {
            let bin = runtime::procs::agent_binary(agent_bin.as_deref())?;
            run_with_agents(&scenario, &net, &bin, join_timeout, secure)
        }
        Command::Serve { scenario, net, join_timeout } => {
            fly_distributed(&scenario, &net, None, join_timeout, net.security.security()?)
        }
        Command::Acl { scenario, overrides, tls, run, listen } => {
            let s = fly::scenario_file::load(&scenario, &overrides)?;
            println!("{}", runtime::acl::zenohd_config(&s, run.as_deref(), &tls, &listen)?);
            Ok(())
        }
        Command::Router { listen, seconds, security, scenario, run } => {
            run_router(&listen, seconds, &security, scenario.as_deref(), run.as_deref())
        }
        lab => run_lab(lab),
    }
}

/// `sim`: the in-process reference, its run folder written as it flies.
fn sim(args: &ScenarioArgs, threads: usize) -> Result<()> {
    let scenario = fly::scenario_file::load(&args.scenario, &args.overrides)?;
    uavca_common::engine::virtual_fleet::check_flyable(&scenario)?;
    let dir = run_folder_for(args, &scenario, Engine::Sim)?;
    let out = fly::sim::simulate(&scenario, &dir, &args.mcap_spec(), threads)?;
    print_run(&out);
    Ok(())
}

/// The run folder of a flight's `--out`, `--force` and `--mcap`, every path checked first.
fn run_folder_for(args: &ScenarioArgs, scenario: &Scenario, engine: Engine) -> Result<std::path::PathBuf> {
    run_folder::output::run_dir(args.out.as_deref(), &scenario.name, engine, args.force, args.mcap.as_deref())
}

/// A flown run's table and where its folder is.
fn print_run(out: &run_folder::output::RunOutput) {
    print!("{}", lab::table::render(&out.summary));
    println!("run folder: {}", out.dir.display());
}

/// The worker threads of a command that flies many runs: `--jobs`, else one per core.
pub(crate) fn jobs_or_cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// The lab's commands: they fly many runs, measure, or write documents.
fn run_lab(command: Command) -> Result<()> {
    match command {
        Command::Sweep { scenario, vary, overrides, seeds, start_jitter, engine, jobs, out, metric, shard } => {
            if !lab::sweep::grid::HEADLINE.contains(&metric.as_str()) {
                bail!("--metric {metric}: expected one of {}", lab::sweep::grid::HEADLINE.join(", "));
            }
            let start_jitter = uavca_common::flags::metres("start-jitter", start_jitter)?;
            let jobs = jobs_or_cores(jobs);
            let spec = lab::sweep::grid::SweepSpec {
                scenario,
                overrides,
                vary,
                seeds,
                start_jitter,
                engine,
                jobs,
                out,
                metric,
                shard,
            };
            let csv = lab::sweep::grid::sweep(&spec)?;
            println!("sweep: {}", csv.display());
            Ok(())
        }
        Command::SweepMerge { out, shards } => {
            let csv = lab::sweep::merge::merge(&out, &shards)?;
            println!("sweep: {}", csv.display());
            Ok(())
        }
        Command::Feasibility { scenario, overrides, out } => {
            let s = fly::scenario_file::load(&scenario, &overrides)?;
            print!("{}", lab::feasibility::feasibility(&s, &out)?);
            Ok(())
        }
        Command::BenchPolicies { cases, overrides, quick, shard, out, repo, jobs } => {
            let selection = lab::bench_policies::suite::Selection { set: cases, quick, shard, overrides };
            let b = lab::bench_policies::suite::bench(&repo, &out, selection, jobs_or_cores(jobs))?;
            println!("{}", b.table);
            println!("runs: {}", b.csv.display());
            Ok(())
        }
        Command::Summarize { dir } => {
            let summary = lab::summarize::summarize(&dir)?;
            print!("{}", lab::table::render(&summary));
            println!("rebuilt {}", dir.join("summary.json").display());
            Ok(())
        }
        other => run_measure(other),
    }
}

/// The lab's measurements: `bench-sim`, `bench`, and `report`, which measures every figure it writes.
fn run_measure(command: Command) -> Result<()> {
    match command {
        Command::BenchSim { policy, n, ticks, seed, all_pairs_up_to, repeats, threads } => {
            if ticks == 0 || n.contains(&0) || repeats == 0 {
                bail!("bench-sim: --ticks {ticks}, --n {n:?} and --repeats {repeats}: expected positive numbers");
            }
            let limit = uavca_common::model::scenario::MAX_VEHICLE_TICKS;
            if let Some(&big) = n.iter().find(|&&v| u64::from(v).saturating_mul(ticks) > limit) {
                bail!("bench-sim: --n {big} × --ticks {ticks}: expected at most {limit:e} vehicle-ticks a size");
            }
            let policies = if policy.is_empty() { PolicyName::ALL.to_vec() } else { policy };
            let threads = usize::from(threads);
            let spec =
                lab::bench_sim::SimSpeedSpec { policies, sizes: n, ticks, seed, all_pairs_up_to, repeats, threads };
            print!("{}", lab::bench_sim::sim_speed(&spec)?);
            Ok(())
        }
        Command::Bench { writing: true, .. } => lab::bench::command::bench_writing(),
        Command::Bench { quick, out, agent_bin, lockstep, writing: false, fleets } => {
            let agent_bin = runtime::procs::agent_binary(agent_bin.as_deref())?;
            match (lockstep, fleets) {
                (Some(sizes), _) => lab::bench::command::bench_lockstep(sizes, &agent_bin),
                (_, Some(sizes)) => lab::bench::command::bench_fleets(sizes, &agent_bin),
                (None, None) => lab::bench::command::bench(quick, &agent_bin, out.as_ref()),
            }
        }
        Command::Report { repo, quick } => {
            let path = lab::report::write::report(&repo, quick)?;
            println!("wrote {}", path.display());
            Ok(())
        }
        other => unreachable!("`run` and `run_lab` dispatch every other command: {other:?}"),
    }
}
