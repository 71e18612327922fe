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
    for sentence in goals(rows) {
        writeln!(md, "\n{sentence}")?;
    }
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

/// The goals' sentences for the sizes flown: joined within [`JOIN_GOALS`],
/// and at 1000 agents at most [`RSS_GOAL_MB`] resident per agent.
pub fn goals(rows: &[FleetRow]) -> Vec<String> {
    let verdict = |met: bool| if met { "met" } else { "not met" };
    let mut out = Vec::new();
    for r in rows {
        if let Some(&(_, goal)) = JOIN_GOALS.iter().find(|(n, _)| *n == r.agents) {
            out.push(format!(
                "Goal, {} agents joined within {goal:.0} s: {} ({:.2} s).",
                r.agents,
                verdict(r.joined_seconds <= goal),
                r.joined_seconds
            ));
        }
        if r.agents == 1000 && r.samples > 0 {
            out.push(format!(
                "Goal, at most {RSS_GOAL_MB:.0} MB resident per agent at 1000 agents: {} ({:.1} MB at most, of which {:.1} MB private).",
                verdict(r.rss_max_mb <= RSS_GOAL_MB),
                r.rss_max_mb,
                r.private_max_mb
            ));
        }
    }
    out
}

/// The join goals as checks of the bench: a fleet that joins slower than
/// its goal fails it (sizes without a goal check nothing).
pub fn join_checks(rows: &[FleetRow]) -> Vec<(bool, String)> {
    rows.iter()
        .filter_map(|r| {
            let &(_, goal) = JOIN_GOALS.iter().find(|(n, _)| *n == r.agents)?;
            let text = format!("{} agent processes join within {goal:.0} s ({:.2} s)", r.agents, r.joined_seconds);
            Some((r.joined_seconds <= goal, text))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(agents: u32, joined_seconds: f64, rss_max_mb: f64) -> FleetRow {
        FleetRow {
            agents,
            ticks: 200,
            joined_seconds,
            tick_rate: 7.0,
            rss_max_mb,
            private_max_mb: 1.5,
            threads_max: 4,
            samples: 10,
        }
    }

    #[test]
    fn the_goals_and_checks_are_stated_from_the_rows_at_their_sizes_only() {
        let rows = [row(100, 0.5, 20.0), row(300, 2.5, 13.0), row(1000, 9.9, 12.5)];
        let goals = goals(&rows);
        assert_eq!(goals.len(), 3, "{goals:?}");
        assert!(goals[0].contains("300 agents joined within 2 s: not met (2.50 s)"), "{goals:?}");
        assert!(goals[1].contains("1000 agents joined within 10 s: met (9.90 s)"), "{goals:?}");
        assert!(goals[2].contains("at 1000 agents: not met (12.5 MB"), "{goals:?}");
        let checks = join_checks(&rows);
        assert_eq!(checks.iter().map(|c| c.0).collect::<Vec<_>>(), [false, true]);
        assert!(join_checks(&[row(100, 50.0, 1.0)]).is_empty());
    }
}
