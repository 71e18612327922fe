//! The uavca world: loads scenarios, flies them in process or against agent
//! processes over Zenoh, and writes the run folder.

pub mod acl;
pub mod bench;
pub mod certs;
pub mod claims;
pub mod cli;
pub mod distributed;
pub mod feasibility_cmd;
pub mod floor;
pub mod folder_writer;
pub mod gen;
pub mod mcap_log;
pub mod net_world;
pub mod output;
pub mod perf;
pub mod perf_render;
pub mod pool;
pub mod presence;
pub mod proc_sample;
pub mod procs;
pub mod report;
pub mod report_delay;
pub mod report_rotation;
pub mod report_suite;
pub mod router;
pub mod scenario_file;
pub mod security;
pub mod sim;
pub mod sim_speed;
pub mod summarize;
pub mod sweep;
pub mod sweep_manifest;
pub mod sweep_merge;
pub mod table;
pub mod zenoh_transport;

use anyhow::{bail, Result};
use cli::{Cli, Command, NetArgs, ScenarioArgs};
use std::path::Path;
use std::time::Duration;
use uavca_common::keys::Keys;

/// A `--NAME` flag in seconds, bounded (see `uavca_common::flags`).
pub fn seconds(name: &str, s: f64) -> Result<Duration> {
    Ok(uavca_common::flags::seconds(name, s)?)
}

fn fly_distributed(
    args: &ScenarioArgs,
    net: &NetArgs,
    spawn: Option<&Path>,
    join_timeout: f64,
    security: security::Security,
) -> Result<()> {
    let scenario = scenario_file::load(&args.scenario, &args.overrides)?;
    let run = match &net.run {
        Some(r) => Keys::new(r)?.run().to_string(),
        None => Keys::sanitize(&scenario.name),
    };
    let scheme = if security.tls.is_some() { "tls" } else { "tcp" };
    let attach = match (&net.listen, &net.connect) {
        (_, Some(c)) => net_world::Attach::Connect(c.clone()),
        (Some(l), None) => {
            security.check_listen(l)?;
            net_world::Attach::Listen(l.clone())
        }
        (None, None) if spawn.is_none() => {
            bail!("serve needs --listen ENDPOINT (e.g. tls/0.0.0.0:7447 with --tls DIR) or --connect ENDPOINT")
        }
        (None, None) => net_world::Attach::Listen(net_world::free_loopback_endpoint(scheme)?),
    };
    let setup = distributed::RunSetup {
        run,
        attach,
        spawn,
        join_timeout: seconds("join-timeout", join_timeout)?,
        tick_timeout: seconds("tick-timeout", net.tick_timeout)?,
        mcap: args.mcap.clone(),
        security,
    };
    let dir = output::run_dir(args.out.as_deref(), &scenario.name, "run", args.force)?;
    let out = distributed::fly_distributed(&scenario, &dir, setup)?;
    print!("{}", table::render(&out.summary));
    println!("run folder: {}", out.dir.display());
    Ok(())
}

/// `run`: spawns the agents; `--secure` makes a fresh certificate set for this run only.
fn run_with_agents(scenario: &ScenarioArgs, net: &NetArgs, bin: &Path, join_timeout: f64, secure: bool) -> Result<()> {
    let mut security = net.security.security()?;
    let _certs = if secure {
        let ids = scenario_file::load(&scenario.scenario, &scenario.overrides)?.vehicle_ids();
        let certs = security::EphemeralCerts::new(&ids)?;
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
        Some(path) => Some(acl::rules_for(&scenario_file::load(path, &[])?, run)?),
        None => None,
    };
    if security.tls.is_some() && acl.is_none() {
        bail!("router --tls: give --scenario SCENARIO too, so the router knows whose certificates may do what");
    }
    router::serve_router(listen, seconds, &security.options(uavca_net::Who::World, acl)?)
}

/// Runs one command of the CLI.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sim(args) => {
            let scenario = scenario_file::load(&args.scenario, &args.overrides)?;
            uavca_common::virtual_fleet::check_flyable(&scenario)?;
            let dir = output::run_dir(args.out.as_deref(), &scenario.name, "sim", args.force)?;
            let out = sim::simulate(&scenario, &dir, args.mcap.as_deref())?;
            print!("{}", table::render(&out.summary));
            println!("run folder: {}", out.dir.display());
            Ok(())
        }
        Command::Gen { kind } => gen::generate(&kind),
        Command::Certs { out, ids, hosts } => {
            certs::write_certs(&out, &ids.0, &hosts)?;
            println!("certificates for the world and vehicle(s) {:?} in {}", ids.0, out.display());
            Ok(())
        }
        Command::Run { scenario, net, agent_bin, join_timeout, secure } => {
            let bin = procs::agent_binary(agent_bin.as_deref())?;
            run_with_agents(&scenario, &net, &bin, join_timeout, secure)
        }
        Command::Serve { scenario, net, join_timeout } => {
            fly_distributed(&scenario, &net, None, join_timeout, net.security.security()?)
        }
        Command::Acl { scenario, overrides, tls, run, listen } => {
            let s = scenario_file::load(&scenario, &overrides)?;
            println!("{}", acl::zenohd_config(&s, run.as_deref(), &tls, &listen)?);
            Ok(())
        }
        Command::Sweep { scenario, vary, overrides, seeds, start_jitter, engine, jobs, out, metric, shard } => {
            if !sweep::HEADLINE.contains(&metric.as_str()) {
                bail!("--metric {metric}: expected one of {}", sweep::HEADLINE.join(", "));
            }
            let start_jitter = uavca_common::flags::metres("start-jitter", start_jitter)?;
            let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let spec =
                sweep::SweepSpec { scenario, overrides, vary, seeds, start_jitter, engine, jobs, out, metric, shard };
            let csv = sweep::sweep(&spec)?;
            println!("sweep: {}", csv.display());
            Ok(())
        }
        Command::SweepMerge { out, shards } => {
            let csv = sweep_merge::merge(&out, &shards)?;
            println!("sweep: {}", csv.display());
            Ok(())
        }
        Command::Feasibility { scenario, overrides, out } => {
            let s = scenario_file::load(&scenario, &overrides)?;
            print!("{}", feasibility_cmd::feasibility(&s, &out)?);
            Ok(())
        }
        Command::BenchPolicies { quick, out, repo, jobs } => {
            let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let b = bench::bench(&repo, &out, quick, jobs)?;
            println!("{}", b.table);
            println!("runs: {}", b.csv.display());
            Ok(())
        }
        Command::Summarize { dir } => {
            let summary = summarize::summarize(&dir)?;
            print!("{}", table::render(&summary));
            println!("rebuilt {}", dir.join("summary.json").display());
            Ok(())
        }
        Command::BenchSim { n, ticks, seed, all_pairs_up_to, repeats } => {
            if ticks == 0 || n.contains(&0) || repeats == 0 {
                bail!("bench-sim: --ticks {ticks}, --n {n:?} and --repeats {repeats}: expected positive numbers");
            }
            let spec = sim_speed::SimSpeedSpec { sizes: n, ticks, seed, all_pairs_up_to, repeats };
            print!("{}", sim_speed::sim_speed(&spec)?);
            Ok(())
        }
        Command::Bench { writing: true, .. } => perf::bench_writing(),
        Command::Bench { quick, out, agent_bin, lockstep, writing: false } => {
            let agent_bin = procs::agent_binary(agent_bin.as_deref())?;
            match lockstep {
                Some(sizes) => perf::bench_lockstep(sizes, &agent_bin),
                None => perf::bench(quick, &agent_bin, out.as_ref()),
            }
        }
        Command::Report { repo, quick } => {
            let path = report::report(&repo, quick)?;
            println!("wrote {}", path.display());
            Ok(())
        }
        Command::Router { listen, seconds, security, scenario, run } => {
            run_router(&listen, seconds, &security, scenario.as_deref(), run.as_deref())
        }
    }
}
