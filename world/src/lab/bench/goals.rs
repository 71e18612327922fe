//! The performance goals the full bench states beside its tables, each
//! computed from the rows, and each a check of the bench: a goal not met
//! fails it (`--quick` flies smaller sizes and states none).

use crate::lab::bench::fleet::{JOIN_GOALS, RSS_GOAL_MB};
use crate::lab::bench::rows::{BenchResults, FleetRow, LiveRow, LockstepRow, WriteRow};
use crate::lab::bench_sim::SpeedRow;
use uavca_common::model::params::PolicyName;

/// One goal as measured: what it asks, the figure that decides it, and
/// whether the bench fails on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    pub met: bool,
    /// What is asked, e.g. "every law at least 1e6 vehicle-ticks/s at N = 1000".
    pub what: String,
    /// The figure that decides, e.g. "slowest `cone` at 233012".
    pub figure: String,
    /// The bench fails on it: not met, or (the tight floor's goal) below its
    /// stated tolerance.
    pub fails: bool,
}

impl Goal {
    fn new(met: bool, what: String, figure: String) -> Goal {
        Goal { met, what, figure, fails: !met }
    }

    /// The sentence beside the goal's table.
    pub fn sentence(&self) -> String {
        format!("Goal, {}: {} ({}).", self.what, if self.met { "met" } else { "not met" }, self.figure)
    }

    /// The goal as a check of the bench: whether it holds, and its text.
    pub fn check(&self) -> (bool, String) {
        (!self.fails, format!("goal: {} ({})", self.what, self.figure))
    }
}

/// The agent counts the lockstep goals are set for.
pub const FLOOR_GOAL_SIZES: [u32; 2] = [30, 100];
/// The run against the tight floor: the goal, and below what the bench fails
/// (the tolerance the goal was set with, for a noisy shared machine).
pub const TIGHT_FLOOR_GOAL: f64 = 1.0;
pub const TIGHT_FLOOR_FAILS_BELOW: f64 = 0.95;
/// The private unix socket run against loopback TCP's tight floor, at 100 agents.
pub const SOCKET_GOAL: f64 = 1.3;
pub const SOCKET_GOAL_AGENTS: u32 = 100;
/// Every law at N = 1000 [vehicle-ticks/s].
pub const LAW_RATE_GOAL: f64 = 1e6;
/// Every law's cost per vehicle-tick at N = 10^4 at most this many times its own at N = 100.
pub const FLAT_GOAL: f64 = 1.5;
/// Writing the run folder adds at most this share of the loop, at this many vehicles.
pub const WRITE_GOAL: f64 = 0.5;
pub const WRITE_GOAL_VEHICLES: u32 = 1000;
/// A viewer that never reads keeps the run at least this share of its ticks/s.
pub const LIVE_GOAL: f64 = 0.9;

/// A lockstep row's link delay, by name: zero, or one tick.
pub fn delay_name(delayed: bool) -> &'static str {
    if delayed {
        "one-tick delay"
    } else {
        "zero delay"
    }
}

/// "N agents, delay" of a lockstep row.
fn row_name(r: &LockstepRow) -> String {
    format!("{} agents {}", r.agents, delay_name(r.delayed))
}

/// The row of `rows` with the least `ratio`.
fn lowest<'a>(rows: impl Iterator<Item = &'a LockstepRow>, ratio: fn(&LockstepRow) -> f64) -> Option<&'a LockstepRow> {
    rows.min_by(|a, b| ratio(a).total_cmp(&ratio(b)))
}

/// The run at least [`TIGHT_FLOOR_GOAL`] of its tight floor at [`FLOOR_GOAL_SIZES`]
/// at zero delay and at one tick's; the bench fails below [`TIGHT_FLOOR_FAILS_BELOW`].
pub fn tight_floor(rows: &[LockstepRow]) -> Option<Goal> {
    let low = lowest(rows.iter().filter(|r| FLOOR_GOAL_SIZES.contains(&r.agents)), LockstepRow::tight_ratio)?;
    let what = format!(
        "at least {TIGHT_FLOOR_GOAL:.1}× the tight floor at {} and {} agents at zero delay and at one tick's, the bench failing below {TIGHT_FLOOR_FAILS_BELOW:.2}×",
        FLOOR_GOAL_SIZES[0], FLOOR_GOAL_SIZES[1]
    );
    let mut goal = Goal::new(
        low.tight_ratio() >= TIGHT_FLOOR_GOAL,
        what,
        format!("lowest {:.2}×, {}", low.tight_ratio(), row_name(low)),
    );
    goal.fails = low.tight_ratio() < TIGHT_FLOOR_FAILS_BELOW;
    Some(goal)
}

/// The private unix socket run at least [`SOCKET_GOAL`] of loopback TCP's
/// tight floor at [`SOCKET_GOAL_AGENTS`] agents, at zero delay and at one tick's.
pub fn socket(rows: &[LockstepRow]) -> Option<Goal> {
    let over_tight = |r: &LockstepRow| r.unix_rate / r.tight_floor_rate;
    let low = lowest(rows.iter().filter(|r| r.agents == SOCKET_GOAL_AGENTS), over_tight)?;
    let what = format!(
        "the private unix socket run at least {SOCKET_GOAL:.1}× the loopback TCP tight floor at {SOCKET_GOAL_AGENTS} agents at zero delay and at one tick's"
    );
    Some(Goal::new(over_tight(low) >= SOCKET_GOAL, what, format!("lowest {:.2}×, {}", over_tight(low), row_name(low))))
}

/// Zenoh's own round trip over the private unix socket against over loopback
/// TCP at [`SOCKET_GOAL_AGENTS`] agents (the two tight floors), and whether
/// it is below [`SOCKET_GOAL`] itself (none without such rows).
pub fn socket_floor(rows: &[LockstepRow]) -> Option<String> {
    let at = || rows.iter().filter(|r| r.agents == SOCKET_GOAL_AGENTS).map(LockstepRow::unix_floor_ratio);
    let low = at().reduce(f64::min)?;
    let high = at().reduce(f64::max)?;
    let verdict = if high < SOCKET_GOAL { "below" } else { "at or above" };
    Some(format!(
        "Zenoh's own round trip over the private unix socket (its tight floor) is {low:.2}× to {high:.2}× the loopback TCP tight floor at {SOCKET_GOAL_AGENTS} agents: {verdict} the goal's {SOCKET_GOAL:.1}× itself."
    ))
}

/// Every law at least [`LAW_RATE_GOAL`] at N = 1000 (none without an N = 1000 row).
pub fn law_rate(rows: &[SpeedRow]) -> Option<Goal> {
    let slowest = rows.iter().filter(|r| r.n == 1000).min_by(|a, b| a.rate().total_cmp(&b.rate()))?;
    let what = format!("every law at least {LAW_RATE_GOAL:.0e} vehicle-ticks/s at N = 1000");
    Some(Goal::new(
        slowest.rate() >= LAW_RATE_GOAL,
        what,
        format!("slowest `{}` at {:.0}", slowest.policy, slowest.rate()),
    ))
}

/// Each law's rate at N = 1000 against the paper law's (none without both).
pub fn against_paper(rows: &[SpeedRow]) -> Option<String> {
    let at = || rows.iter().filter(|r| r.n == 1000);
    let paper = at().find(|r| r.policy == PolicyName::Paper)?;
    let each: Vec<String> = at().map(|r| format!("`{}` {:.2}×", r.policy, r.rate() / paper.rate())).collect();
    Some(format!("Against the paper law at N = 1000: {}.", each.join(", ")))
}

/// Each law's rate on threads against its own on one, at N = 1000 (none
/// without threaded rows there): what `sim --threads` buys on this machine.
pub fn on_threads(rows: &[SpeedRow]) -> Option<String> {
    let threaded: Vec<(PolicyName, usize, f64)> = rows
        .iter()
        .filter(|r| r.n == 1000)
        .filter_map(|r| r.threads_rate.map(|(t, rate)| (r.policy, t, rate / r.rate())))
        .collect();
    let threads = threaded.first()?.1;
    let each: Vec<String> = threaded.iter().map(|(law, _, k)| format!("`{law}` {k:.2}×")).collect();
    Some(format!("On {threads} threads (`sim --threads {threads}`) against one, at N = 1000: {}.", each.join(", ")))
}

/// Every law's cost per vehicle-tick at N = 10^4 within [`FLAT_GOAL`] of its
/// own at N = 100 (none without both sizes of some law).
pub fn flat(rows: &[SpeedRow]) -> Option<Goal> {
    let mut ratios = Vec::new();
    for big in rows.iter().filter(|r| r.n == 10_000) {
        let small = rows.iter().find(|r| r.policy == big.policy && r.n == 100)?;
        ratios.push((big.policy, small.rate() / big.rate()));
    }
    let worst = ratios.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let each: Vec<String> = ratios.iter().map(|(law, k)| format!("`{law}` {k:.2}×")).collect();
    Some(Goal::new(
        worst.1 <= FLAT_GOAL,
        format!("every law's cost per vehicle-tick at N = 10000 within {FLAT_GOAL:.1}× of its own at N = 100"),
        format!("largest `{}` {:.2}×; {}", worst.0, worst.1, each.join(", ")),
    ))
}

/// Writing adds at most [`WRITE_GOAL`] at [`WRITE_GOAL_VEHICLES`] (none at other sizes).
pub fn write(w: &WriteRow) -> Option<Goal> {
    (w.n == WRITE_GOAL_VEHICLES).then(|| {
        Goal::new(
            w.share() <= WRITE_GOAL,
            format!("writing adds at most {:.0} % to the loop at {WRITE_GOAL_VEHICLES} vehicles", 100.0 * WRITE_GOAL),
            format!("{:.0} %", 100.0 * w.share()),
        )
    })
}

/// A viewer that never reads keeps the run within 10 % of its ticks/s.
pub fn live(r: &LiveRow) -> Goal {
    Goal::new(
        r.stalled_ratio() >= LIVE_GOAL,
        format!("a viewer that never reads keeps the run within {:.0} % of its ticks/s", 100.0 * (1.0 - LIVE_GOAL)),
        format!("{:.2}×", r.stalled_ratio()),
    )
}

/// The fleets' goals at the sizes flown: joined within [`JOIN_GOALS`], and
/// at 1000 agents at most [`RSS_GOAL_MB`] resident per agent.
pub fn fleets(rows: &[FleetRow]) -> Vec<Goal> {
    let mut out = Vec::new();
    for r in rows {
        if let Some(&(_, goal)) = JOIN_GOALS.iter().find(|(n, _)| *n == r.agents) {
            let what = format!("{} agents joined within {goal:.0} s", r.agents);
            out.push(Goal::new(r.joined_seconds <= goal, what, format!("{:.2} s", r.joined_seconds)));
        }
        if r.agents == 1000 && r.samples > 0 {
            out.push(Goal::new(
                r.rss_max_mb <= RSS_GOAL_MB,
                format!("at most {RSS_GOAL_MB:.0} MB resident per agent at 1000 agents"),
                format!("{:.1} MB at most, of which {:.1} MB private", r.rss_max_mb, r.private_max_mb),
            ));
        }
    }
    out
}

/// Every goal of a full bench, in the section's order (none for `--quick`).
pub fn all(r: &BenchResults) -> Vec<Goal> {
    if r.plan.quick {
        return Vec::new();
    }
    let mut out: Vec<Goal> = [tight_floor(&r.lockstep), socket(&r.lockstep)].into_iter().flatten().collect();
    out.push(live(&r.live));
    out.extend(fleets(&r.fleets));
    out.extend([law_rate(&r.laws), flat(&r.laws), write(&r.write)].into_iter().flatten());
    out
}

#[cfg(test)]
mod tests;
