//! `uavca-world bench`: every performance figure beside its anchor, measured
//! in one run: lockstep ticks/s against the raw-Zenoh floor, realtime lateness
//! and delivered age against the injected delay, agent memory and threads,
//! the simulator's vehicle-ticks/s across sizes, and what writing the run
//! folder adds to the loop. It renders its section of BENCHMARKS.md and
//! fails when a figure falls below the documented thresholds ([`Checks`]).

use crate::lab::bench::flights::{circle_of, fly_agents};
use crate::lab::bench::floor::{floor_rate, FloorLink, FloorSpec, Round};
use crate::lab::bench::goals;
use crate::lab::bench::proc_sample::{sample_until, ProcSample};
use crate::lab::bench::rows::{BenchResults, LockstepRow, Plan, RealtimeRow, WriteRow};
use crate::lab::bench_sim::{crossings, loop_seconds, measure_sizes, SimSpeedSpec};
use crate::run_folder::mcap::McapSpec;
use crate::runtime::net_world::free_loopback_endpoint;
use crate::runtime::private::PrivateSocket;
use crate::runtime::security::Security;
use anyhow::{Context, Result};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use uavca_common::engine::link::nanos;
use uavca_common::model::dynamics::{Command, Kinematics};
use uavca_common::model::modes::Mode;
use uavca_common::model::params::PolicyName;
use uavca_common::model::policy::decision::Decision;
use uavca_common::proto::to_agent::Truth;
use uavca_common::proto::to_world::{CommandReply, StateReport};
use uavca_common::proto::wire::{encode, Message};

/// The encoded sizes of a lockstep tick's message and its answer, with
/// `states` neighbour states in the picture (one round trip at every delay).
pub fn tick_round(states: usize) -> Round {
    let kin = Kinematics { x: 12.5, y: -3.25, psi: 0.3, v: 5.0 };
    let truth = Truth { tick: 150, t: 1.5, id: 7, kin, waypoint: 0, omega: 0.5 };
    let state = truth.report(Mode::Safe);
    let picture: Vec<StateReport> = (0..states as u32).map(|i| StateReport { id: i + 8, ..state }).collect();
    let decision = Decision { command: Command { omega: 0.5, v: 5.0 }, mode: Mode::Safe, events: Vec::new() };
    let command = CommandReply { tick: 150, id: 7, decision };
    let size = |m: Message| encode(&m).len();
    Round {
        out_bytes: size(Message::Step { truth, picture }),
        back_bytes: size(Message::StepReply { state, command }) as u32,
    }
}

pub(crate) fn lockstep(plan: &Plan, agent_bin: &Path, scratch: &Path) -> Result<Vec<LockstepRow>> {
    let mut rows = Vec::new();
    for &n in &plan.lockstep_sizes {
        for delayed in [false, true] {
            let Some(row) = lockstep_row(plan, agent_bin, scratch, n, delayed)? else { continue };
            eprintln!(
                "bench: lockstep {n} agents, {}: {:.0} ticks/s, floor {:.0} ({:.2}×), tight floor {:.0} ({:.2}×), unix socket {:.0} ({:.2}×)",
                goals::delay_name(delayed),
                row.run_rate,
                row.floor_rate,
                row.ratio(),
                row.tight_floor_rate,
                row.tight_ratio(),
                row.unix_rate,
                row.unix_ratio()
            );
            rows.push(row);
        }
    }
    Ok(rows)
}

/// One size and link delay: the run over loopback TCP and over the private
/// unix socket, and the floor and tight floor, each `plan.repeats` times in
/// turn, the best of each kept (on a shared machine the best is the least disturbed).
fn lockstep_row(plan: &Plan, agent_bin: &Path, scratch: &Path, n: u32, delayed: bool) -> Result<Option<LockstepRow>> {
    // At zero delay picture(k) carries states of tick k; at one tick it carries those of k - 1.
    let sets: Vec<String> = if delayed { vec!["link.delay=0.01".into()] } else { vec![] };
    let scenario = circle_of(n, plan.lockstep_ticks, 0.01, &sets)?;
    let tag = format!("n{n}{}", if delayed { "d" } else { "z" });
    let (mut run_rate, mut unix_rate, mut flown) = (0.0_f64, 0.0_f64, None);
    let mut floors = [0.0_f64; 3];
    let fly = |tag: &str, endpoint: &str| {
        fly_agents(&scenario, agent_bin, &scratch.join(tag), tag, endpoint, McapSpec::default()).map(|o| o.summary)
    };
    for k in 0..plan.repeats {
        let tag = format!("{tag}r{k}");
        let s = fly(&tag, &free_loopback_endpoint("tcp")?)?;
        run_rate = run_rate.max(s.ticks as f64 / s.wall_seconds);
        let socket = PrivateSocket::new()?;
        let u = fly(&format!("{tag}u"), &socket.endpoint())?;
        unix_rate = unix_rate.max(u.ticks as f64 / u.wall_seconds);
        let spp = s.link.counts.delivered as f64 / (s.ticks.max(1) * u64::from(n)) as f64;
        let round = tick_round(spp.round() as usize);
        for (best, rate) in floors.iter_mut().zip(floor_rates(agent_bin, n, round, s.ticks)?) {
            *best = best.max(rate);
        }
        flown = Some((s.ticks, spp, round));
    }
    let [floor_rate, tight_floor_rate, unix_tight_floor_rate] = floors;
    Ok(flown.map(|(ticks, states_per_picture, round)| LockstepRow {
        agents: n,
        delayed,
        ticks,
        states_per_picture,
        round,
        run_rate,
        floor_rate,
        tight_floor_rate,
        unix_rate,
        unix_tight_floor_rate,
    }))
}

/// One measurement of each floor of `n` clients for `ticks` rounds of `round`:
/// over TCP with the clients' loop answering, over TCP answering in Zenoh's
/// callback (the tight floor), and that tight floor over the private unix socket.
fn floor_rates(agent_bin: &Path, n: u32, round: Round, ticks: u64) -> Result<[f64; 3]> {
    let security = Security::default();
    let floor_of = |link, in_callback| {
        floor_rate(&FloorSpec {
            link,
            agent_bin,
            clients: n,
            round,
            warmup_ticks: 20,
            ticks,
            security: &security,
            in_callback,
        })
    };
    Ok([floor_of(FloorLink::Tcp, false)?, floor_of(FloorLink::Tcp, true)?, floor_of(FloorLink::UnixSocket, true)?])
}

fn realtime(plan: &Plan, agent_bin: &Path, scratch: &Path) -> Result<RealtimeRow> {
    let (dt, delay) = (0.02, 0.05);
    let ticks = (plan.realtime_seconds / dt).round() as u64;
    let n = plan.realtime_agents;
    let sets = vec!["sim.clock=\"realtime\"".to_string(), format!("link.delay={delay}")];
    let scenario = circle_of(n, ticks, dt, &sets)?;
    let stop = AtomicBool::new(false);
    let endpoint = free_loopback_endpoint("tcp")?;
    let (flown, samples) = std::thread::scope(|scope| {
        let sampler = scope.spawn(|| sample_until("uavca-agent", Duration::from_millis(500), &stop));
        let flown = fly_agents(&scenario, agent_bin, &scratch.join("realtime"), "rt", &endpoint, McapSpec::default())
            .map(|out| out.summary);
        stop.store(true, Ordering::Relaxed);
        (flown, sampler.join().unwrap_or_default())
    });
    let s = flown?;
    let expected = (s.ticks * u64::from(n)).max(1) as f64;
    let rss: Vec<f64> = samples.iter().map(|p: &ProcSample| p.rss_bytes as f64 / 1e6).collect();
    let row = RealtimeRow {
        agents: n,
        dt,
        delay,
        ticks: s.ticks,
        late_share: s.commands.late as f64 / expected,
        missing_share: s.commands.missing as f64 / expected,
        age_p50: s.link.age.p50,
        age_p99: s.link.age.p99,
        first_use: first_use(delay, dt),
        rss_mean: rss.iter().sum::<f64>() / rss.len().max(1) as f64,
        rss_max: rss.iter().copied().fold(0.0, f64::max),
        threads_max: samples.iter().map(|p| p.threads).max().unwrap_or(0),
        samples: samples.len(),
    };
    eprintln!(
        "bench: realtime {n} agents at {:.0} Hz: {:.2} % missing ({:.2} % late), age p50 {:?} s",
        1.0 / dt,
        100.0 * row.missing_share,
        100.0 * row.late_share,
        row.age_p50
    );
    Ok(row)
}

/// The youngest a state delivered at `delay` can be at `dt`: a realtime
/// agent is handed what the link delivered with its next truth, so the delay
/// rounded up to a whole tick [s].
fn first_use(delay: f64, dt: f64) -> f64 {
    let (delay, dt) = (nanos(delay), nanos(dt).max(1));
    (delay.div_ceil(dt) * dt) as f64 / 1e9
}

pub(crate) fn write_time(plan: &Plan, scratch: &Path) -> Result<WriteRow> {
    let scenario = crossings(plan.write_n, plan.write_ticks, 1)?;
    // Each `plan.repeats` times in turn, the fastest of each kept, as for lockstep.
    let (mut loop_only, mut with_folder, mut finish) = (f64::INFINITY, f64::INFINITY, 0.0);
    for k in 0..plan.repeats {
        loop_only = loop_only.min(loop_seconds(&scenario)?);
        let dir = scratch.join(format!("write-{k}"));
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let started = Instant::now();
        let out = crate::fly::sim::simulate(&scenario, &dir, &Default::default(), 1)?;
        let total = started.elapsed().as_secs_f64();
        if out.summary.wall_seconds < with_folder {
            with_folder = out.summary.wall_seconds;
            finish = total - with_folder;
        }
        // A 1000-vehicle folder is a few hundred MB: not kept for the next one.
        std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
    }
    let row =
        WriteRow { n: plan.write_n, ticks: plan.write_ticks, repeats: plan.repeats, loop_only, with_folder, finish };
    eprintln!("bench: writing the run folder of {} vehicles adds {:.0} % to the loop", row.n, 100.0 * row.share());
    Ok(row)
}

/// The machine, as the section states it.
pub(crate) fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find_map(|l| l.strip_prefix("model name").map(|m| m.trim_start_matches([' ', '\t', ':']).to_string()))
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "unknown".into());
    let when = humantime::format_rfc3339_seconds(std::time::SystemTime::now());
    format!("{when}, {cores} cores ({cpu}), load average {load} at the start")
}

/// Measures everything in `plan`.
pub fn measure(plan: &Plan, agent_bin: &Path) -> Result<BenchResults> {
    let scratch = tempfile::Builder::new().prefix("uavca-bench-").tempdir().context("making a scratch folder")?;
    let machine = machine();
    let lockstep = lockstep(plan, agent_bin, scratch.path())?;
    let realtime = realtime(plan, agent_bin, scratch.path())?;
    let sim = measure_sizes(&SimSpeedSpec {
        policies: vec![PolicyName::Paper],
        sizes: plan.sim_sizes.clone(),
        ticks: plan.sim_ticks,
        seed: 1,
        all_pairs_up_to: plan.all_pairs_up_to,
        repeats: plan.repeats,
        threads: 1,
    })?;
    let laws = measure_sizes(&SimSpeedSpec {
        policies: PolicyName::ALL.to_vec(),
        sizes: plan.law_sizes.clone(),
        ticks: plan.sim_ticks,
        seed: 1,
        all_pairs_up_to: 0,
        repeats: plan.repeats,
        threads: plan.law_threads,
    })?;
    let write = write_time(plan, scratch.path())?;
    let live = crate::lab::bench::live::live(plan, agent_bin, scratch.path())?;
    let fleets = crate::lab::bench::fleet::fleets(plan, agent_bin, scratch.path())?;
    let agents = crate::runtime::procs::agent_build_name(agent_bin);
    Ok(BenchResults { plan: plan.clone(), machine, agents, lockstep, realtime, sim, laws, write, live, fleets })
}

#[cfg(test)]
mod tests {
    use super::first_use;

    #[test]
    fn a_state_is_first_used_at_the_tick_at_or_after_its_delay() {
        assert_eq!(first_use(0.05, 0.02), 0.06);
        assert_eq!(first_use(0.1, 0.02), 0.1, "a whole number of ticks is not rounded up");
        assert_eq!(first_use(0.0, 0.02), 0.0);
        assert_eq!(first_use(0.0237, 0.01), 0.03);
    }
}
