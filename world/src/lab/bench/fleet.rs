//! Large fleets of agent processes: a lockstep `run` of N agents on a circle
//! as `run` flies it by default (its private unix socket), with how long the
//! fleet took to join, its ticks/s, and each agent's memory sampled from `/proc`.

use crate::lab::bench::flights::{circle_of, fly_agents};
use crate::lab::bench::proc_sample::sample_until;
use crate::lab::bench::rows::{FleetRow, Plan};
use crate::lab::markdown::Table;
use crate::run_folder::mcap::McapSpec;
use crate::runtime::private::PrivateSocket;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// The join goal at each fleet size it is set for [s].
pub const JOIN_GOALS: [(u32, f64); 2] = [(300, 2.0), (1000, 10.0)];
/// The resident-memory goal per agent at 1000 agents [MB].
pub const RSS_GOAL_MB: f64 = 12.0;

/// Flies each of the plan's fleet sizes once (a thousand processes is no
/// figure to repeat for a best: each run takes most of a minute here).
pub fn fleets(plan: &Plan, agent_bin: &Path, scratch: &Path) -> Result<Vec<FleetRow>> {
    plan.fleet_sizes.iter().map(|&n| fleet(n, plan.fleet_ticks, agent_bin, scratch)).collect()
}

fn fleet(n: u32, ticks: u64, agent_bin: &Path, scratch: &Path) -> Result<FleetRow> {
    let scenario = circle_of(n, ticks, 0.01, &[])?;
    let socket = PrivateSocket::new()?;
    let stop = AtomicBool::new(false);
    let (flown, samples) = std::thread::scope(|scope| {
        // A scan of a thousand processes in /proc costs the join it measures:
        // every 2 s at 1000, every 0.5 s up to 250.
        let every = Duration::from_secs_f64((f64::from(n) / 500.0).max(0.5));
        let stop = &stop;
        let sampler = scope.spawn(move || sample_until("uavca-agent", every, stop));
        let dir = scratch.join(format!("fleet{n}"));
        let flown = fly_agents(&scenario, agent_bin, &dir, &format!("f{n}"), &socket.endpoint(), McapSpec::default());
        stop.store(true, Ordering::Relaxed);
        (flown, sampler.join().unwrap_or_default())
    });
    let out = flown?;
    let mb = |b: u64| b as f64 / 1e6;
    let row = FleetRow {
        agents: n,
        ticks: out.summary.ticks,
        joined_seconds: out.joined_seconds.unwrap_or(f64::NAN),
        tick_rate: out.summary.ticks as f64 / out.summary.wall_seconds,
        rss_max_mb: samples.iter().map(|p| mb(p.rss_bytes)).fold(0.0, f64::max),
        private_max_mb: samples.iter().map(|p| mb(p.private_bytes)).fold(0.0, f64::max),
        threads_max: samples.iter().map(|p| p.threads).max().unwrap_or(0),
        samples: samples.len(),
    };
    eprintln!("bench: {n} agent processes joined in {:.2} s, {:.1} ticks/s", row.joined_seconds, row.tick_rate);
    Ok(row)
}

/// The fleet section: how it is flown, its table and its goals' sentences.
pub fn fleet_part(md: &mut String, rows: &[FleetRow]) -> Result<()> {
    writeln!(md, "\n### Fleets of agent processes\n")?;
    writeln!(
        md,
        "`run` of N agents on a circle, lockstep, one `uavca-agent` process each on the run's private unix socket (as a default `run`), flown once per size. \
         Joined: from the world's start (its session, the agents spawned) until every agent is admitted. \
         Agent memory sampled every N / 500 s, at least every 0.5 s: resident (VmRSS), and its private part (RssAnon); the rest is the binary's code, one copy in memory for every agent.\n"
    )?;
    let mut t = Table::new([
        "agents",
        "ticks",
        "joined [s]",
        "ticks/s",
        "agent RSS max [MB]",
        "private max [MB]",
        "agent threads (max)",
        "samples",
    ])
    .right_aligned();
    for r in rows {
        t.row([
            r.agents.to_string(),
            r.ticks.to_string(),
            format!("{:.2}", r.joined_seconds),
            format!("{:.1}", r.tick_rate),
            sampled(r.samples, format!("{:.1}", r.rss_max_mb)),
            sampled(r.samples, format!("{:.1}", r.private_max_mb)),
            sampled(r.samples, r.threads_max.to_string()),
            r.samples.to_string(),
        ]);
    }
    md.push_str(&t.render());
    Ok(())
}

/// A sampled figure, or a dash when nothing was sampled (a run shorter than one sampling period).
fn sampled(samples: usize, figure: String) -> String {
    if samples == 0 {
        "—".into()
    } else {
        figure
    }
}
