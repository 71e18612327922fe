//! The bench's section of BENCHMARKS.md: its tables, and checks whose verdict
//! is computed from the numbers in them (a sentence never states what a
//! table does not show).

use crate::lab::bench::rows::{BenchResults, Checks, LockstepRow, RealtimeRow, WriteRow};
use crate::lab::bench_sim::SpeedRow;
use crate::lab::markdown::{Align, Table};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use uavca_common::model::params::PolicyName;

/// The markers the section lives between in BENCHMARKS.md.
pub const BEGIN: &str = "<!-- begin: written by `uavca-world bench` -->";
pub const END: &str = "<!-- end: written by `uavca-world bench` -->";

fn ms(x: Option<f64>) -> String {
    x.map_or("—".into(), |s| format!("{:.1}", 1e3 * s))
}

/// The lockstep table: each size and tick shape, the run beside its floor.
pub fn lockstep_table(rows: &[LockstepRow]) -> Result<String> {
    use Align::{Default as L, Right as R};
    let mut table = Table::new([
        "agents",
        "tick",
        "ticks",
        "states per picture",
        "bytes out / back per round",
        "run ticks/s",
        "floor ticks/s",
        "run / floor",
        "tight floor ticks/s",
        "run / tight floor",
        "private unix socket ticks/s",
        "socket / TCP run",
    ])
    .align(&[R, L, R, R, L, R, R, R, R, R, R, R]);
    for row in rows {
        let bytes: Vec<String> = row.rounds.iter().map(|x| format!("{} / {}", x.out_bytes, x.back_bytes)).collect();
        table.row([
            row.agents.to_string(),
            shape_name(row.merged).to_string(),
            row.ticks.to_string(),
            format!("{:.2}", row.states_per_picture),
            bytes.join(", "),
            format!("{:.0}", row.run_rate),
            format!("{:.0}", row.floor_rate),
            format!("{:.2}", row.ratio()),
            format!("{:.0}", row.tight_floor_rate),
            format!("{:.2}", row.tight_ratio()),
            format!("{:.0}", row.unix_rate),
            format!("{:.2}", row.unix_ratio()),
        ]);
    }
    Ok(table.render())
}

/// A tick shape's name: one merged round or two phases.
fn shape_name(merged: bool) -> &'static str {
    if merged {
        "merged"
    } else {
        "two-phase"
    }
}

/// The agent counts the floor goal is stated for.
const GOAL_SIZES: [u32; 2] = [30, 100];

/// Whether the run reached its floor at [`GOAL_SIZES`], computed from the
/// rows (empty when the bench flew neither size).
fn floor_goal(rows: &[LockstepRow]) -> String {
    let at: Vec<&LockstepRow> = rows.iter().filter(|r| GOAL_SIZES.contains(&r.agents)).collect();
    let low = |ratio: fn(&LockstepRow) -> f64| at.iter().copied().min_by(|a, b| ratio(a).total_cmp(&ratio(b)));
    let (Some(low), Some(tight)) = (low(LockstepRow::ratio), low(LockstepRow::tight_ratio)) else {
        return String::new();
    };
    let shape = |r: &LockstepRow| format!("{} agents {}", r.agents, shape_name(r.merged));
    let high_tight = at.iter().map(|r| r.tight_ratio()).fold(f64::MIN, f64::max);
    format!(
        "\nGoal, at least 1.0× the floor at {} and {} agents in both tick shapes: {} (lowest {:.2}×, {}). \
         Against the tight floor the run reaches {:.2}× to {:.2}× there.\n",
        GOAL_SIZES[0],
        GOAL_SIZES[1],
        if low.ratio() >= 1.0 { "met" } else { "not met" },
        low.ratio(),
        shape(low),
        tight.tight_ratio(),
        high_tight
    )
}

/// The goal of writing the run folder: at most this share of the loop's time,
/// at this many vehicles.
const WRITE_GOAL: f64 = 0.5;
const WRITE_GOAL_VEHICLES: u32 = 1000;

/// The run folder's table and its goal's sentence, worked out from the row.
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
    // The goal is stated only where it was set (not for `--quick`'s smaller run).
    if w.n == WRITE_GOAL_VEHICLES {
        writeln!(
            md,
            "\nGoal, writing adds at most {:.0} % to the loop at {} vehicles: {} ({:.0} %).",
            100.0 * WRITE_GOAL,
            WRITE_GOAL_VEHICLES,
            if w.share() <= WRITE_GOAL { "met" } else { "not met" },
            100.0 * w.share()
        )?;
    }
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
    crate::lab::bench::fleet::fleet_part(&mut md, &r.fleets)?;
    simulator_part(&mut md, r)?;
    writeln!(md, "\n### Writing the run folder\n")?;
    md.push_str(&write_table(&r.write)?);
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
        "Agents on a circle (`gen circle`, wide enough that nobody arrives), one `uavca-agent` process each, loopback TCP. \
         The floor: the same number of bare Zenoh clients (`uavca-agent --floor-echo`, same session settings, thread layout and publishers), \
         sent one message per client per round of the byte size the run's messages have (with the run's mean neighbour states per picture) \
         and answering each with one of the size of the run's answer; nothing else. \
         Its clients hand each message to their loop through a channel, as a plain Zenoh client does. \
         The tight floor's clients (`--floor-in-callback`) echo inside Zenoh's callback, as the agents answer their ticks: \
         that is Zenoh's own cost of one round trip, which a run, doing the same and more, stays below.\n"
    )?;
    writeln!(
        md,
        "Each run and its floors were measured {} times, in turn; the table keeps the best of each.\n",
        r.plan.repeats
    )?;
    md.push_str(&lockstep_table(&r.lockstep)?);
    md.push_str(&floor_goal(&r.lockstep));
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
        "late commands",
        "missing commands",
        "delivered age p50 [ms]",
        "p99 [ms]",
        "p50 − injected [ms]",
        "agent RSS mean / max [MB]",
        "agent threads (max)",
    ])
    .align(&[R, R, R, R, R, R, R, R, R, L, R]);
    table.row([
        rt.agents.to_string(),
        format!("{:.0} Hz", 1.0 / rt.dt),
        format!("{:.0} ms", 1e3 * rt.delay),
        rt.ticks.to_string(),
        format!("{:.2} %", 100.0 * rt.late_share),
        format!("{:.2} %", 100.0 * rt.missing_share),
        ms(rt.age_p50),
        ms(rt.age_p99),
        ms(rt.age_p50.map(|a| a - rt.delay)),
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
        "Seeded random crossings (`gen random -n N --size 8·√N`, `dt` 0.01, {} ticks), the in-process loop only, each tick's records taken away as the tick closes (as `sim` streams them), not kept; the all-pairs oracle beside the spatial index where flown. Each flown {} times, the fastest kept.\n",
        r.plan.sim_ticks,
        r.plan.repeats
    )?;
    md.push_str(&crate::lab::bench_sim::render(&r.sim)?);
    writeln!(md, "\n### Every law through the loop\n")?;
    writeln!(
        md,
        "The same crossings and loop, each law in turn (`bench-sim --policy P`), without the oracle; each law's costs against its own N = 100. Each flown {} times, the fastest kept.\n",
        r.plan.repeats
    )?;
    md.push_str(&crate::lab::bench_sim::render(&r.laws)?);
    if let Some(sentence) = law_goal(&r.laws) {
        writeln!(md, "\n{sentence}")?;
    }
    if let Some(sentence) = flat_goal(&r.laws) {
        writeln!(md, "\n{sentence}")?;
    }
    Ok(())
}

/// Whether every law's cost per vehicle-tick at N = 10^4 is within
/// [`Checks::FLAT_GOAL`] of its own at N = 100, from the rows (none without both sizes).
fn flat_goal(rows: &[SpeedRow]) -> Option<String> {
    let mut ratios = Vec::new();
    for big in rows.iter().filter(|r| r.n == 10_000) {
        let small = rows.iter().find(|r| r.policy == big.policy && r.n == 100)?;
        ratios.push((big.policy, small.rate() / big.rate()));
    }
    let worst = ratios.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let each: Vec<String> = ratios.iter().map(|(law, k)| format!("`{law}` {k:.2}×")).collect();
    Some(format!(
        "Goal, every law's cost per vehicle-tick at N = 10000 within {:.1}× of its own at N = 100: {} (largest `{}` {:.2}×; {}).",
        Checks::FLAT_GOAL,
        if worst.1 <= Checks::FLAT_GOAL { "met" } else { "not met" },
        worst.0,
        worst.1,
        each.join(", ")
    ))
}

/// Whether every law flies at least [`Checks::LAW_RATE_GOAL`] at N = 1000, and
/// each law's rate there against the paper law's, from the rows (none without an N = 1000 row).
fn law_goal(rows: &[SpeedRow]) -> Option<String> {
    let at = |n: u32| rows.iter().filter(move |r| r.n == n);
    let slowest = at(1000).min_by(|a, b| a.rate().total_cmp(&b.rate()))?;
    let paper = at(1000).find(|r| r.policy == PolicyName::Paper)?;
    let against: Vec<String> = at(1000).map(|r| format!("`{}` {:.2}×", r.policy, r.rate() / paper.rate())).collect();
    let met = slowest.rate() >= Checks::LAW_RATE_GOAL;
    Some(format!(
        "Goal, every law at least {:.0e} vehicle-ticks/s at N = 1000: {} (slowest `{}` at {:.0}). Against the paper law at N = 1000: {}.",
        Checks::LAW_RATE_GOAL,
        if met { "met" } else { "not met" },
        slowest.policy,
        slowest.rate(),
        against.join(", ")
    ))
}

/// Every check of the bench, in the section's order: whether it holds, and its text.
fn checks(r: &BenchResults) -> Vec<(bool, String)> {
    let mut out: Vec<(bool, String)> = lockstep_check(&r.lockstep).into_iter().collect();
    out.extend(realtime_checks(&r.realtime));
    out.extend(simulator_check(&r.sim));
    out.push(write_check(&r.write));
    out.push((r.live.same_trajectory, "live view: a viewer that never reads changes no tick of the run".to_string()));
    out.extend(crate::lab::bench::fleet::join_checks(&r.fleets));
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
        shape_name(low.merged)
    );
    Some((low.ratio() >= Checks::MIN_FLOOR_RATIO, text))
}

/// Realtime: few commands late or missing, and the delivered age near the injected delay.
fn realtime_checks(rt: &RealtimeRow) -> [(bool, String); 2] {
    let late = rt.late_share + rt.missing_share;
    let error = rt.age_p50.map(|a| (a - rt.delay).abs());
    [
        (
            late <= Checks::MAX_LATE_SHARE,
            format!(
                "realtime: at most {:.0} % of commands late or missing ({:.2} %)",
                100.0 * Checks::MAX_LATE_SHARE,
                100.0 * late
            ),
        ),
        (
            error.is_some_and(|e| e <= Checks::MAX_AGE_ERROR),
            format!(
                "realtime: median delivered age within {:.0} ms of the injected delay ({} ms off)",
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

    fn row(agents: u32, merged: bool, run_rate: f64, floor_rate: f64, tight_floor_rate: f64) -> LockstepRow {
        LockstepRow {
            unix_rate: run_rate * 1.1,
            agents,
            merged,
            ticks: 1000,
            states_per_picture: 1.0,
            rounds: Vec::new(),
            run_rate,
            floor_rate,
            tight_floor_rate,
        }
    }

    #[test]
    fn the_floor_goal_is_stated_from_the_rows_at_30_and_100_agents() {
        let mut rows = vec![row(3, true, 10.0, 100.0, 100.0), row(30, true, 120.0, 100.0, 150.0)];
        rows.push(row(100, false, 110.0, 100.0, 125.0));
        let text = floor_goal(&rows);
        assert!(text.contains(": met (lowest 1.10×, 100 agents two-phase)"), "{text}");
        assert!(text.contains("reaches 0.80× to 0.88×"), "{text}");
        rows.push(row(100, true, 99.0, 100.0, 100.0));
        let text = floor_goal(&rows);
        assert!(text.contains(": not met (lowest 0.99×, 100 agents merged)"), "{text}");
        assert_eq!(floor_goal(&rows[..1]), "", "no claim without the goal's sizes");
    }

    #[test]
    fn the_flat_goal_is_stated_from_each_laws_own_rows() {
        let speed = |policy, n, seconds| SpeedRow {
            policy,
            n,
            vehicle_ticks: u64::from(n) * 100,
            seconds,
            all_pairs_rate: None,
        };
        let mut rows = vec![
            speed(PolicyName::Paper, 100, 1.0),
            speed(PolicyName::Paper, 10_000, 140.0),
            speed(PolicyName::Cone, 100, 5.0),
            speed(PolicyName::Cone, 10_000, 300.0),
        ];
        let text = flat_goal(&rows).unwrap();
        assert!(text.contains(": met (largest `paper` 1.40×; `paper` 1.40×, `cone` 0.60×)"), "{text}");
        rows[1].seconds = 160.0;
        assert!(flat_goal(&rows).unwrap().contains(": not met (largest `paper` 1.60×"));
        assert_eq!(flat_goal(&rows[..1]), None, "no claim without N = 10000");
    }

    #[test]
    fn the_write_goal_is_stated_from_the_row() {
        let row = |n, with_folder| WriteRow { n, ticks: 500, repeats: 2, loop_only: 0.4, with_folder, finish: 1.0 };
        let text = write_table(&row(1000, 0.56)).unwrap();
        assert!(text.contains("| 1000 | 500 | 0.400 | 0.560 | 40 % | 1.000 |"), "{text}");
        assert!(text.contains("at most 50 % to the loop at 1000 vehicles: met (40 %)"), "{text}");
        let text = write_table(&row(1000, 0.64)).unwrap();
        assert!(text.contains(": not met (60 %)"), "{text}");
        let text = write_table(&row(300, 0.56)).unwrap();
        assert!(!text.contains("Goal"), "no claim where the goal was not set: {text}");
    }
}
