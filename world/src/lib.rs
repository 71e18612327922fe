//! The uavca world: loads scenarios, flies them in process or against agent
//! processes over Zenoh, and writes the run folder.

pub mod bench;
pub mod certs;
pub mod cli;
pub mod distributed;
pub mod feasibility_cmd;
pub mod gen;
pub mod mcap_log;
pub mod net_world;
pub mod output;
pub mod pool;
pub mod presence;
pub mod procs;
pub mod report;
pub mod router;
pub mod scenario_file;
pub mod sim;
pub mod sweep;
pub mod table;
pub mod zenoh_transport;

use anyhow::{bail, Result};
use cli::{Cli, Command, NetArgs, ScenarioArgs};
use std::path::Path;
use std::time::Duration;
use uavca_common::keys::Keys;

fn seconds(name: &str, s: f64) -> Result<Duration> {
    if !(s.is_finite() && s > 0.0) {
        bail!("--{name} = {s}: expected a positive number of seconds");
    }
    Ok(Duration::from_secs_f64(s))
}

fn fly_distributed(
    args: &ScenarioArgs,
    net: &NetArgs,
    spawn: Option<&Path>,
    join_timeout: f64,
    serve: bool,
) -> Result<()> {
    let scenario = scenario_file::load(&args.scenario, &args.overrides)?;
    let run = match &net.run {
        Some(r) => Keys::new(r)?.run().to_string(),
        None => Keys::sanitize(&scenario.name),
    };
    let attach = match (&net.listen, &net.connect) {
        (_, Some(c)) => net_world::Attach::Connect(c.clone()),
        (Some(l), None) => net_world::Attach::Listen(l.clone()),
        (None, None) if serve => bail!("serve needs --listen ENDPOINT (e.g. tcp/0.0.0.0:7447) or --connect ENDPOINT"),
        (None, None) => net_world::Attach::Listen(net_world::free_loopback_endpoint()?),
    };
    let setup = distributed::RunSetup {
        run,
        attach,
        spawn,
        join_timeout: seconds("join-timeout", join_timeout)?,
        tick_timeout: seconds("tick-timeout", net.tick_timeout)?,
        mcap: args.mcap.clone(),
    };
    let dir = output::run_dir(args.out.as_deref(), &scenario.name, "run")?;
    let out = distributed::fly_distributed(&scenario, &dir, setup)?;
    print!("{}", table::render(&out.summary));
    println!("run folder: {}", out.dir.display());
    Ok(())
}

/// Runs one command of the CLI.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Sim(args) => {
            let scenario = scenario_file::load(&args.scenario, &args.overrides)?;
            uavca_common::virtual_fleet::check_flyable(&scenario)?;
            let dir = output::run_dir(args.out.as_deref(), &scenario.name, "sim")?;
            let out = sim::simulate(&scenario, &dir, args.mcap.as_deref())?;
            print!("{}", table::render(&out.summary));
            println!("run folder: {}", out.dir.display());
            Ok(())
        }
        Command::Gen { kind } => gen::generate(&kind),
        Command::Certs { out, ids, hosts } => {
            let dir = certs::write_certs(&out, &ids.0, &hosts)?;
            println!("certificates for the world and vehicle(s) {:?} in {}", ids.0, dir.0.display());
            Ok(())
        }
        Command::Run { scenario, net, agent_bin, join_timeout } => {
            let bin = procs::agent_binary(agent_bin.as_deref())?;
            fly_distributed(&scenario, &net, Some(&bin), join_timeout, false)
        }
        Command::Serve { scenario, net, join_timeout } => fly_distributed(&scenario, &net, None, join_timeout, true),
        Command::Sweep { scenario, vary, overrides, seeds, start_jitter, engine, jobs, out, metric } => {
            if !sweep::HEADLINE.contains(&metric.as_str()) {
                bail!("--metric {metric}: expected one of {}", sweep::HEADLINE.join(", "));
            }
            let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let spec = sweep::SweepSpec { scenario, overrides, vary, seeds, start_jitter, engine, jobs, out, metric };
            let csv = sweep::sweep(&spec)?;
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
        Command::Report { repo, quick } => {
            let path = report::report(&repo, quick)?;
            println!("wrote {}", path.display());
            Ok(())
        }
        Command::Router { listen, seconds } => router::serve_router(&listen, seconds),
    }
}
