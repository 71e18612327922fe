//! The bench's section of BENCHMARKS.md: its tables, and checks whose verdict
//! is computed from the numbers in them (a sentence never states what a
//! table does not show).

use crate::lab::bench::goals::{self, Goal, FLOOR_GOAL_SIZES};
use crate::lab::bench::rows::{BenchResults, Checks, LockstepRow, RealtimeRow, WriteRow};
use crate::lab::bench_sim::SpeedRow;
use crate::lab::markdown::{Align, Table};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;

/// The markers the section lives between in BENCHMARKS.md.
pub const BEGIN: &str = "<!-- begin: written by `uavca-world bench` -->";
pub const END: &str = "<!-- end: written by `uavca-world bench` -->";

fn ms(x: Option<f64>) -> String {
    x.map_or("—".into(), |s| format!("{:.1}", 1e3 * s))
}

/// The lockstep table: each size and link delay, the run beside its floor.
pub fn lockstep_table(rows: &[LockstepRow]) -> Result<String> {
    use Align::{Default as L, Right as R};
    let mut table = Table::new([
        "agents",
        "link delay",
        "ticks",
        "states per picture",
        "bytes out / back",
        "run ticks/s",
        "floor ticks/s",
        "run / floor",
        "tight floor ticks/s",
        "run / tight floor",
        "private unix socket ticks/s",
        "socket / TCP run",
        "unix socket tight floor ticks/s",
        "socket / TCP tight floors",
    ])
    .align(&[R, L, R, R, L, R, R, R, R, R, R, R, R, R]);
    for row in rows {
        table.row([
            row.agents.to_string(),
            goals::delay_name(row.delayed).to_string(),
            row.ticks.to_string(),
            format!("{:.2}", row.states_per_picture),
            format!("{} / {}", row.round.out_bytes, row.round.back_bytes),
            format!("{:.0}", row.run_rate),
            format!("{:.0}", row.floor_rate),
            format!("{:.2}", row.ratio()),
            format!("{:.0}", row.tight_floor_rate),
            format!("{:.2}", row.tight_ratio()),
            format!("{:.0}", row.unix_rate),
            format!("{:.2}", row.unix_ratio()),
            format!("{:.0}", row.unix_tight_floor_rate),
            format!("{:.2}", row.unix_floor_ratio()),
        ]);
    }
    Ok(table.render())
}

/// How the run compares with the channel floor at the goal's sizes (empty
/// when the bench flew neither).
fn channel_floor(rows: &[LockstepRow]) -> String {
    let ratios: Vec<f64> =
        rows.iter().filter(|r| FLOOR_GOAL_SIZES.contains(&r.agents)).map(LockstepRow::ratio).collect();
    let (Some(low), Some(high)) = (ratios.iter().copied().reduce(f64::min), ratios.iter().copied().reduce(f64::max))
    else {
        return String::new();
    };
    format!(
        "\nAgainst the floor whose clients hand each message through a channel, the run reaches {low:.2}× to {high:.2}× at {} and {} agents.\n",
        FLOOR_GOAL_SIZES[0], FLOOR_GOAL_SIZES[1]
    )
}

/// The sentences of `goals` under their table, unless the bench is `--quick`
/// (whose smaller sizes state no goal: [`goals::all`]).
fn state(md: &mut String, r: &BenchResults, goals: impl IntoIterator<Item = Goal>) -> Result<()> {
    if !r.plan.quick {
        for goal in goals {
            writeln!(md, "\n{}", goal.sentence())?;
        }
    }
    Ok(())
}

/// The run folder's table.
pub fn write_table(w: &WriteRow) -> Result<String> {
    let mut md = String::new();
    writeln!(
        md,
        "`sim` of {} random crossings, {} ticks: the loop alone (each tick's records taken and dropped, as in the simulator table) against the loop streaming `trajectory.csv`, `metrics.csv`, `events.csv` and `run.mcap` to disk. Each {} times in turn, the fastest of each kept.\n",
        w.n, w.ticks, w.repeats
    )?;
    let mut table = Table::new([
        "vehicles",
        "ticks",
        "loop alone [s]",
        "loop writing the folder [s]",
        "writing adds",
        "summary and plots after the loop [s]",
    ])
    .right_aligned();
    table.row([
        w.n.to_string(),
        w.ticks.to_string(),
        format!("{:.3}", w.loop_only),
        format!("{:.3}", w.with_folder),
        format!("{:.0} %", 100.0 * w.share()),
        format!("{:.3}", w.finish),
    ]);
    md.push_str(&table.render());
    Ok(md)
}

/// The section, and the checks that failed (empty: all held).
pub fn render(r: &BenchResults) -> Result<(String, Vec<String>)> {
    let mut md = String::new();
    opening(&mut md, r)?;
    lockstep_part(&mut md, r)?;
    writeln!(md, "\n### Realtime\n")?;
    md.push_str(&realtime_table(&r.realtime));
    crate::lab::bench::live::live_part(&mut md, &r.live)?;
    state(&mut md, r, [goals::live(&r.live)])?;
    crate::lab::bench::fleet::fleet_part(&mut md, &r.fleets)?;
    state(&mut md, r, goals::fleets(&r.fleets))?;
    simulator_part(&mut md, r)?;
    writeln!(md, "\n### Writing the run folder\n")?;
    md.push_str(&write_table(&r.write)?);
    state(&mut md, r, goals::write(&r.write))?;
    writeln!(md, "\n### Checks (the bench fails when one does not hold)\n")?;
    let mut failed = Vec::new();
    for (holds, text) in checks(r) {
        writeln!(md, "- {}: {text}", if holds { "holds" } else { "FAILS" })?;
        if !holds {
            failed.push(text);
        }
    }
    writeln!(md, "{END}")?;
    Ok((md, failed))
}

/// The opening marker, the title, how to reproduce the section and the machine.
fn opening(md: &mut String, r: &BenchResults) -> Result<()> {
    let command = if r.plan.quick { "uavca-world bench --quick" } else { "uavca-world bench" };
    writeln!(md, "{BEGIN}")?;
    writeln!(md, "## Measured by `{command}`\n")?;
    writeln!(
        md,
        "Reproduce with `cargo build --release && cargo build --profile agent -p uavca-agent && target/release/{command} --out BENCHMARKS.md`."
    )?;
    writeln!(md, "Machine: {}. Agents: {}. Every figure below comes from this one invocation.\n", r.machine, r.agents)?;
    Ok(())
}

/// The lockstep part: what the floors are, the table and the floor goal.
fn lockstep_part(md: &mut String, r: &BenchResults) -> Result<()> {
    writeln!(md, "### Lockstep against the raw-Zenoh floor\n")?;
    writeln!(
        md,
        "Agents on a circle (`gen circle`, wide enough that nobody arrives), one `uavca-agent` process each, loopback TCP, \
         at a link delay of zero and of one tick: a lockstep tick is one round trip at either (`Step` out, `StepReply` back; \
         at zero delay the world relays the tick's states before it asks, docs/MODEL.md §7). \
         The floor: the same number of bare Zenoh clients (`uavca-agent --floor-echo`, same session settings, thread layout and publishers), \
         sent one message per client per tick of the byte size the run's messages have (with the run's mean neighbour states per picture) \
         and answering each with one of the size of the run's answer; nothing else. \
         Its clients hand each message to their loop through a channel, as a plain Zenoh client does. \
         The tight floor's clients (`--floor-in-callback`) echo inside Zenoh's callback, as the agents answer their ticks: \
         that is Zenoh's own cost of one round trip, the floor the run's goal is set against. \
         The run and the tight floor are measured again over Zenoh's unix socket in a private folder, the transport of a default local `run`.\n"
    )?;
    writeln!(
        md,
        "Each run and its floors were measured {} times, in turn; the table keeps the best of each.\n",
        r.plan.repeats
    )?;
    md.push_str(&lockstep_table(&r.lockstep)?);
    state(md, r, goals::tight_floor(&r.lockstep))?;
    md.push_str(&channel_floor(&r.lockstep));
    state(md, r, goals::socket(&r.lockstep))?;
    if let Some(floor) = goals::socket_floor(&r.lockstep) {
        writeln!(md, "\n{floor}")?;
    }
    md.push_str(&socket_cost(&r.lockstep));
    Ok(())
}

/// What a default local run's private unix socket costs against loopback
/// TCP, from the rows: the range of `socket / TCP run` and whether it is a cost.
fn socket_cost(rows: &[LockstepRow]) -> String {
    let ratios: Vec<f64> = rows.iter().map(LockstepRow::unix_ratio).filter(|r| r.is_finite()).collect();
    let (Some(low), Some(high)) = (ratios.iter().copied().reduce(f64::min), ratios.iter().copied().reduce(f64::max))
    else {
        return String::new();
    };
    let verdict = if low >= 1.0 {
        "no cost: it is at least as fast as TCP at every size"
    } else if high < 1.0 {
        "a cost at every size"
    } else {
        "faster at some sizes, slower at others"
    };
    format!(
        "\nA default local `run` meets its agents on Zenoh's unix socket in a private folder (no other local user can reach it): \
         {low:.2}× to {high:.2}× the loopback TCP run's ticks/s over these rows, {verdict}.\n"
    )
}

/// The realtime run's table: lateness, delivered age, the agents' memory and threads.
fn realtime_table(rt: &RealtimeRow) -> String {
    use Align::{Default as L, Right as R};
    let mut table = Table::new([
        "agents",
        "rate",
        "injected delay",
        "ticks",
        "missing commands",
        "of them late",
        "delivered age p50 [ms]",
        "p99 [ms]",
        "earliest use [ms]",
        "p50 − earliest [ms]",
        "agent RSS mean / max [MB]",
        "agent threads (max)",
    ])
    .align(&[R, R, R, R, R, R, R, R, R, R, L, R]);
    table.row([
        rt.agents.to_string(),
        format!("{:.0} Hz", 1.0 / rt.dt),
        format!("{:.0} ms", 1e3 * rt.delay),
        rt.ticks.to_string(),
        format!("{:.2} %", 100.0 * rt.missing_share),
        format!("{:.2} %", 100.0 * rt.late_share),
        ms(rt.age_p50),
        ms(rt.age_p99),
        ms(Some(rt.first_use)),
        ms(rt.age_p50.map(|a| a - rt.first_use)),
        format!("{:.1} / {:.1} ({} samples)", rt.rss_mean, rt.rss_max, rt.samples),
        rt.threads_max.to_string(),
    ]);
    table.render()
}

/// The simulator part: how it is flown, and its table.
fn simulator_part(md: &mut String, r: &BenchResults) -> Result<()> {
    writeln!(md, "\n### Simulator: vehicle-ticks per second at equal density\n")?;
    writeln!(
        md,
        "Seeded random crossings (`gen random -n N --size 8·√N`, `dt` 0.01, {} ticks), the in-process loop only, each tick's records taken away as the tick closes (as `sim` streams them), not kept; the all-pairs oracle beside the spatial index where flown. Every size flies the same work, flights back to back until they add up to the vehicle-ticks of one flight of the largest (`vehicle-ticks` below), so that a small fleet is not timed in a moment the shared machine happens to be quiet while a large one, whose one flight lasts seconds, always shares it; the oracle flies once. Measured in {} rounds, each size in turn in each round, the fastest round of each size kept.\n",
        r.plan.sim_ticks,
        r.plan.repeats
    )?;
    md.push_str(&crate::lab::bench_sim::render(&r.sim)?);
    writeln!(md, "\n### Every law through the loop\n")?;
    writeln!(
        md,
        "The same crossings and loop, each law in turn (`bench-sim --policy P --threads {}`), without the oracle; each law's costs against its own N = 100; beside, where the machine has more than one core, the same flight with the agents deciding on {} threads (`sim --threads`; the goals are judged on one, `sim`'s default). The same equal work per size and rounds.\n",
        r.plan.law_threads,
        r.plan.law_threads
    )?;
    md.push_str(&crate::lab::bench_sim::render(&r.laws)?);
    state(md, r, goals::law_rate(&r.laws))?;
    if let Some(sentence) = goals::against_paper(&r.laws) {
        writeln!(md, "\n{sentence}")?;
    }
    state(md, r, goals::flat(&r.laws))?;
    if let Some(sentence) = goals::on_threads(&r.laws) {
        writeln!(md, "\n{sentence}")?;
    }
    Ok(())
}

/// Every check of the bench, in the section's order: whether it holds, and its text.
fn checks(r: &BenchResults) -> Vec<(bool, String)> {
    let mut out: Vec<(bool, String)> = lockstep_check(&r.lockstep).into_iter().collect();
    out.extend(realtime_checks(&r.realtime));
    out.extend(simulator_check(&r.sim));
    out.push(write_check(&r.write));
    out.push((r.live.same_trajectory, "live view: a viewer that never reads changes no tick of the run".to_string()));
    out.extend(goals::all(r).iter().map(Goal::check));
    out
}

/// Lockstep at least [`Checks::MIN_FLOOR_RATIO`] of its floor at its lowest row (none without rows).
fn lockstep_check(rows: &[LockstepRow]) -> Option<(bool, String)> {
    let low = rows.iter().min_by(|a, b| a.ratio().total_cmp(&b.ratio()))?;
    let text = format!(
        "lockstep at least {:.2}× its floor at every size (lowest {:.2}×, {} agent{} {})",
        Checks::MIN_FLOOR_RATIO,
        low.ratio(),
        low.agents,
        if low.agents == 1 { "" } else { "s" },
        goals::delay_name(low.delayed)
    );
    Some((low.ratio() >= Checks::MIN_FLOOR_RATIO, text))
}

/// Realtime: few commands late or missing, and the delivered age near the
/// youngest it can be (the injected delay rounded up to the tick whose truth
/// the state comes with).
/// A late command was first missing at its own tick (the world held the last
/// command and counted it missing), so the missing share already holds the
/// late ones: adding the two counted each late command twice.
fn realtime_checks(rt: &RealtimeRow) -> [(bool, String); 2] {
    let error = rt.age_p50.map(|a| (a - rt.first_use).abs());
    [
        (
            rt.missing_share <= Checks::MAX_MISSING_SHARE,
            format!(
                "realtime: at most {:.0} % of commands late or missing ({:.2} %)",
                100.0 * Checks::MAX_MISSING_SHARE,
                100.0 * rt.missing_share
            ),
        ),
        (
            error.is_some_and(|e| e <= Checks::MAX_AGE_ERROR),
            format!(
                "realtime: median delivered age within {:.0} ms of the injected delay rounded up to a tick ({} ms off)",
                1e3 * Checks::MAX_AGE_ERROR,
                ms(error)
            ),
        ),
    ]
}

/// The simulator's cost per vehicle-tick at its largest size against its anchor (none without rows).
fn simulator_check(rows: &[SpeedRow]) -> Option<(bool, String)> {
    let last = rows.last()?;
    let first = crate::lab::bench_sim::anchor(rows, last.policy)?;
    let cost = first.rate() / last.rate();
    let text = format!(
        "simulator: a vehicle-tick at N = {} costs at most {:.1}× one at N = {} ({cost:.2}×)",
        last.n,
        Checks::MAX_COST_RATIO,
        first.n
    );
    Some((cost <= Checks::MAX_COST_RATIO, text))
}

/// Writing the run folder adds at most [`Checks::MAX_WRITE_SHARE`] to the loop.
fn write_check(w: &WriteRow) -> (bool, String) {
    let text = format!(
        "writing the run folder adds at most {:.0} % to the loop ({:.0} %)",
        100.0 * Checks::MAX_WRITE_SHARE,
        100.0 * w.share()
    );
    (w.share() <= Checks::MAX_WRITE_SHARE, text)
}

/// Puts `section` into the file at `path`: in place of the text between the
/// markers if it has them, else appended (a new file holds just the section).
pub fn write_section(path: &Path, section: &str) -> Result<()> {
    let old = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    let new = splice(&old, section);
    std::fs::write(path, new).with_context(|| format!("writing {}", path.display()))
}

/// `old` with `section` in place of its marked part, or appended.
fn splice(old: &str, section: &str) -> String {
    match (old.find(BEGIN), old.find(END)) {
        (Some(b), Some(e)) if b < e => {
            let rest = old[e + END.len()..].trim_start_matches('\n');
            let gap = if rest.is_empty() { "" } else { "\n" };
            format!("{}{section}{gap}{rest}", &old[..b])
        }
        _ if old.is_empty() => section.to_string(),
        _ => format!("{}\n\n{section}", old.trim_end()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_socket_sentence_is_computed_from_the_rows() {
        let mut rows = vec![row(30, false, 100.0, 90.0, 120.0), row(100, true, 50.0, 40.0, 60.0)];
        let no_cost = socket_cost(&rows);
        assert!(no_cost.contains("1.10× to 1.10×") && no_cost.contains("no cost"), "{no_cost}");
        rows[1].unix_rate = 45.0;
        let mixed = socket_cost(&rows);
        assert!(
            mixed.contains("0.90× to 1.10×") && mixed.contains("faster at some sizes, slower at others"),
            "{mixed}"
        );
        rows[0].unix_rate = 99.0;
        assert!(socket_cost(&rows).contains("a cost at every size"));
        assert_eq!(socket_cost(&[]), "");
    }

    #[test]
    fn the_section_replaces_its_marked_part_and_nothing_else() {
        let section = format!("{BEGIN}\nnew\n{END}\n");
        let old = format!("# Benchmarks\nabove\n\n{BEGIN}\nold\n{END}\n\nbelow\n");
        assert_eq!(splice(&old, &section), format!("# Benchmarks\nabove\n\n{BEGIN}\nnew\n{END}\n\nbelow\n"));
        let again = splice(&splice(&old, &section), &section);
        assert_eq!(again, splice(&old, &section), "stable when written again");
        assert_eq!(splice("# Benchmarks\n", &section), format!("# Benchmarks\n\n{section}"));
        assert_eq!(splice("", &section), section);
    }

    #[test]
    fn the_channel_floor_sentence_is_computed_from_the_rows_at_the_goals_sizes() {
        let rows =
            [row(3, true, 10.0, 100.0, 100.0), row(30, true, 120.0, 100.0, 150.0), row(100, false, 110.0, 100.0, 1.0)];
        assert!(
            channel_floor(&rows).contains("reaches 1.10× to 1.20× at 30 and 100 agents"),
            "{}",
            channel_floor(&rows)
        );
        assert_eq!(channel_floor(&rows[..1]), "", "no claim without the goal's sizes");
    }

    #[test]
    fn a_late_command_counts_once_in_the_realtime_check() {
        let mut rt = RealtimeRow {
            agents: 1,
            dt: 0.02,
            delay: 0.05,
            ticks: 100,
            late_share: 0.06,
            missing_share: 0.08,
            age_p50: Some(0.06),
            age_p99: None,
            first_use: 0.06,
            rss_mean: 0.0,
            rss_max: 0.0,
            threads_max: 1,
            samples: 0,
        };
        let [(ok, sentence), _] = realtime_checks(&rt);
        assert!(ok && sentence.contains("(8.00 %)"), "{sentence}");
        rt.missing_share = 0.11;
        assert!(!realtime_checks(&rt)[0].0, "above the goal's share fails");
        // The age is judged against the earliest use, not the bare delay.
        rt.age_p50 = Some(0.085);
        assert!(realtime_checks(&rt)[1].0, "25 ms after the earliest use (35 ms after the delay)");
        rt.age_p50 = Some(0.095);
        assert!(!realtime_checks(&rt)[1].0, "35 ms after the earliest use");
    }

    fn row(agents: u32, delayed: bool, run_rate: f64, floor_rate: f64, tight_floor_rate: f64) -> LockstepRow {
        LockstepRow::of_rates(
            agents,
            delayed,
            [run_rate, floor_rate, tight_floor_rate, run_rate * 1.1, tight_floor_rate],
        )
    }
}
