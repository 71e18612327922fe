//! Which losses of separation and collisions a law answers for, pair by pair,
//! at the moment the law can act (docs/MODEL.md §14).
//!
//! Every pair that comes within `R_d` on the tracks flown without avoidance
//! (policy `none`, perfect link) is judged on its own: at its first tick
//! within `R_d` plus the lag of the link, `delay / dt + 1` ticks in lockstep
//! (the delayed state arrives `delay / dt` ticks late and the decision acts
//! from the next tick), is a full-rate turn at once, by the parties that
//! cooperate, able to keep `R_s`? If so the pair is the law's: each of its
//! entries into `d < R_s` and each collision counts against the law. If not,
//! it is excused as not recoverable at that delay. Pairs without a
//! cooperative vehicle are no law's: intruder–intruder and intruder–obstacle.
//! A pair that never comes within `R_d` on those tracks but meets in the
//! flown run was brought together by the law: the law's.

use crate::engine::flight::Flight;
use crate::model::dynamics::Kinematics;
use crate::model::modes::Other;
use crate::model::scenario::{Override, Scenario};
use crate::proto::to_world::StateReport;
use crate::record::metrics::Pair;
use crate::score::classify::{recoverable_from, tracks, ClassifyError};
use std::collections::BTreeMap;

/// Who answers for a pair's losses at one delay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    /// Recoverable when the law can first act: the law's.
    Law,
    /// Not recoverable by any turn of its cooperative parties from that moment.
    NotRecoverable,
    /// Two intruders: no law flies either.
    IntruderIntruder,
    /// An intruder and an obstacle: no law flies the intruder.
    IntruderObstacle,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Law => "the law's",
            Verdict::NotRecoverable => "not recoverable at that delay",
            Verdict::IntruderIntruder => "intruder-intruder",
            Verdict::IntruderObstacle => "intruder-obstacle",
        }
    }
}

/// The lag in ticks between a pair's first tick within `R_d` and the first
/// tick a law's answer to it is flown, in lockstep at link delay `delay`.
pub fn lag_ticks(delay: f64, dt: f64) -> u64 {
    (delay / dt).round().max(0.0) as u64 + 1
}

/// One pair of the run without avoidance from its first tick within `R_d`:
/// the state of each party per tick (`b` fixed for an obstacle), the one
/// that turns first.
#[derive(Debug, Clone)]
struct Met {
    states: Vec<(Kinematics, Kinematics)>,
    /// Extra separation: an obstacle's radius, else 0.
    radius: f64,
    /// Both parties cooperate (both turn); else only `a` does.
    both_cooperative: bool,
    /// The limit's answer at each lag asked for up front: `(lag, recoverable)`.
    known: Vec<(u64, bool)>,
}

impl Met {
    /// Can the pair still keep `R_s` from `lag` ticks after it met (its last state, if sooner)?
    fn recoverable(&self, lag: u64, omega_max: f64, r_safe: f64) -> bool {
        let (a, b) = self.states[(lag as usize).min(self.states.len() - 1)];
        recoverable_from(a, b, self.both_cooperative, omega_max, r_safe + self.radius)
    }
}

/// The pairs of a case as the run without avoidance met them: what every
/// delay's verdicts are computed from.
#[derive(Debug, Clone)]
pub struct NominalPairs {
    met: BTreeMap<Pair, Met>,
    cooperative: Vec<u32>,
    omega_max: f64,
    r_safe: f64,
}

/// The states of `a` and `b` (looked up per tick) from the first tick within
/// `r_act` (surface distance with `radius`), for at most `keep` ticks.
fn met_states(
    a: &[(u64, Kinematics)],
    b: &dyn Fn(u64) -> Option<Kinematics>,
    radius: f64,
    r_act: f64,
    keep: usize,
) -> Option<Vec<(Kinematics, Kinematics)>> {
    let both = a.iter().filter_map(|&(tick, ka)| b(tick).map(|kb| (ka, kb)));
    let mut from = both.skip_while(|(ka, kb)| (ka.position() - kb.position()).norm() - radius >= r_act).peekable();
    from.peek()?;
    Some(from.take(keep).collect())
}

impl NominalPairs {
    /// Flies `scenario` without avoidance over a perfect link and keeps every
    /// pair that comes within `R_d`, with states and the limit's answer for
    /// each lag of `lags` (other lags up to the largest are answered when asked).
    pub fn fly(scenario: &Scenario, lags: &[u64]) -> Result<Self, ClassifyError> {
        let nominal = scenario.with(&[Override::set("params.policy", "none"), Override::set("link.delay", 0.0)])?;
        let core = Flight::new(&nominal).in_process()?;
        Ok(Self::from_rows(&nominal, core.rows(), nominal.params.r_detect, lags))
    }

    /// The pairs of `rows` (a run without avoidance) that come within `r_act`.
    pub fn from_rows(scenario: &Scenario, rows: &[StateReport], r_act: f64, lags: &[u64]) -> Self {
        let p = &scenario.params;
        let tracks = tracks(rows);
        let at = |id: u32, tick: u64| -> Option<Kinematics> {
            let t = tracks.get(&id)?;
            t.binary_search_by_key(&tick, |x| x.0).ok().map(|i| t[i].1)
        };
        let keep = lags.iter().copied().max().unwrap_or(0) as usize + 1;
        let coop = |id: u32| !scenario.is_intruder(id);
        let mut met = BTreeMap::new();
        let ids: Vec<u32> = tracks.keys().copied().collect();
        for (i, &a) in ids.iter().enumerate() {
            for &b in &ids[i + 1..] {
                // The cooperative party first: it is the one that turns.
                let (first, second) = if coop(a) { (a, b) } else { (b, a) };
                let found = met_states(&tracks[&first], &|t| at(second, t), 0.0, r_act, keep);
                if let Some(states) = found {
                    met.insert(
                        Pair(a, Other::Vehicle(b)),
                        Met { states, radius: 0.0, both_cooperative: coop(a) && coop(b), known: vec![] },
                    );
                }
            }
            for (k, o) in scenario.obstacles.iter().enumerate() {
                let fixed = Kinematics { x: o.center[0], y: o.center[1], psi: 0.0, v: 0.0 };
                if let Some(states) = met_states(&tracks[&a], &|_| Some(fixed), o.radius, r_act, keep) {
                    met.insert(
                        Pair(a, Other::Obstacle(k as u32)),
                        Met { states, radius: o.radius, both_cooperative: false, known: vec![] },
                    );
                }
            }
        }
        // Each lag's answer once per pair, not once per loss the runs count.
        for m in met.values_mut() {
            m.known = lags.iter().map(|&lag| (lag, m.recoverable(lag, p.omega_max, p.r_safe))).collect();
        }
        let cooperative = ids.iter().copied().filter(|&id| coop(id)).collect();
        NominalPairs { met, cooperative, omega_max: p.omega_max, r_safe: p.r_safe }
    }

    /// The verdict on `pair` when the law first acts `lag` ticks after the
    /// pair's first tick within `R_d` (its last state met, if the run ends sooner).
    pub fn verdict(&self, pair: Pair, lag: u64) -> Verdict {
        let coop = |id: u32| self.cooperative.binary_search(&id).is_ok();
        match pair.1 {
            Other::Vehicle(b) if !coop(pair.0) && !coop(b) => return Verdict::IntruderIntruder,
            Other::Obstacle(_) if !coop(pair.0) => return Verdict::IntruderObstacle,
            _ => {}
        }
        let Some(m) = self.met.get(&pair) else { return Verdict::Law };
        let known = m.known.iter().find(|k| k.0 == lag).map(|k| k.1);
        if known.unwrap_or_else(|| m.recoverable(lag, self.omega_max, self.r_safe)) {
            Verdict::Law
        } else {
            Verdict::NotRecoverable
        }
    }

    /// The verdicts at `lag` on every pair the run without avoidance met.
    pub fn verdicts(&self, lag: u64) -> BTreeMap<Pair, Verdict> {
        self.met.keys().map(|&pair| (pair, self.verdict(pair, lag))).collect()
    }

    /// How many pairs the run without avoidance brought within `R_d`.
    pub fn met(&self) -> usize {
        self.met.len()
    }
}

/// Losses (or collisions) split by who answers for them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Attribution {
    /// Every one counted.
    pub raw: u32,
    /// Those the law answers for.
    pub law: u32,
    /// Of `law`, those with a third party within `R_d` of the pair during
    /// its approach ([`crate::score::crowding`]): beyond the pairwise guarantee's premise.
    pub law_crowded: u32,
    pub not_recoverable: u32,
    pub intruder_intruder: u32,
    pub intruder_obstacle: u32,
}

impl Attribution {
    /// The pairs of `events` (one per entry into LoS, or per collision, with
    /// its tick) judged by `verdict`; the law's asked whether `crowded`.
    pub fn of(
        events: impl IntoIterator<Item = (Pair, u64)>,
        verdict: impl Fn(Pair) -> Verdict,
        crowded: impl Fn(Pair, u64) -> bool,
    ) -> Self {
        let mut a = Attribution::default();
        for (pair, tick) in events {
            a.raw += 1;
            *match verdict(pair) {
                Verdict::Law => {
                    a.law_crowded += crowded(pair, tick) as u32;
                    &mut a.law
                }
                Verdict::NotRecoverable => &mut a.not_recoverable,
                Verdict::IntruderIntruder => &mut a.intruder_intruder,
                Verdict::IntruderObstacle => &mut a.intruder_obstacle,
            } += 1;
        }
        a
    }

    /// Adds `other` into this one.
    pub fn add(&mut self, other: &Attribution) {
        self.raw += other.raw;
        self.law += other.law;
        self.law_crowded += other.law_crowded;
        self.not_recoverable += other.not_recoverable;
        self.intruder_intruder += other.intruder_intruder;
        self.intruder_obstacle += other.intruder_obstacle;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::feasibility::head_on_cooperative_limit;

    fn parse(text: &str) -> Scenario {
        Scenario::parse(text, &[]).unwrap().0
    }

    /// A head-on pair started `d` apart, and (when `far`) a second head-on
    /// pair 50 m away started inside the head-on limit.
    fn head_ons(d: f64, far: bool) -> Scenario {
        let mut text = format!(
            "name = \"h\"\n[sim]\ndt = 0.01\nduration = 3.0\n[[vehicles]]\nid = 0\nstart = [{:?}, 0.0]\ngoal = [10.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [{:?}, 0.0]\ngoal = [-10.0, 0.0]\n",
            -d / 2.0,
            d / 2.0
        );
        if far {
            text.push_str("[[vehicles]]\nid = 2\nstart = [-1.0, 50.0]\ngoal = [10.0, 50.0]\n[[vehicles]]\nid = 3\nstart = [1.0, 50.0]\ngoal = [-10.0, 50.0]\n");
        }
        parse(&text)
    }

    #[test]
    fn a_far_unrecoverable_pair_does_not_excuse_a_loss_elsewhere() {
        let s = head_ons(10.0, true);
        let pairs = NominalPairs::fly(&s, &[1, 20]).unwrap();
        let v = pairs.verdicts(1);
        assert_eq!(v[&Pair(0, Other::Vehicle(1))], Verdict::Law);
        assert_eq!(v[&Pair(2, Other::Vehicle(3))], Verdict::NotRecoverable, "started 2 m apart");
        let events = [(Pair(0, Other::Vehicle(1)), 0), (Pair(2, Other::Vehicle(3)), 0)];
        let a = Attribution::of(events, |p| pairs.verdict(p, 1), |_, _| true);
        assert_eq!(a, Attribution { raw: 2, law: 1, law_crowded: 1, not_recoverable: 1, ..Default::default() });
        // A pair the run without avoidance never brought within R_d: the law brought it together.
        assert_eq!(pairs.verdict(Pair(0, Other::Vehicle(2)), 1), Verdict::Law);
    }

    #[test]
    fn a_pair_recoverable_at_detection_but_not_after_the_lag_is_excused_at_that_delay() {
        // Head-on, heard at R_d = 3 m, closing at 10 m/s: 0.1 m a tick. The
        // limit is sqrt(5) = 2.236 m, so 7 ticks after detection (2.3 m) it is
        // still recoverable and 8 ticks after (2.2 m) it is not.
        let limit = head_on_cooperative_limit(5.0, 5.0, 1.0);
        let pairs = NominalPairs::fly(&head_ons(10.0, false), &[20]).unwrap();
        let pair = Pair(0, Other::Vehicle(1));
        let distance = |lag: usize| {
            let (a, b) = pairs.met[&pair].states[lag];
            (a.position() - b.position()).norm()
        };
        let last_ok = (0..20).take_while(|&l| distance(l) >= limit + 0.01).last().unwrap();
        assert_eq!(pairs.verdict(pair, last_ok as u64), Verdict::Law);
        assert_eq!(pairs.verdict(pair, last_ok as u64 + 2), Verdict::NotRecoverable);
        // In delay terms: the lag of a delay of 0.06 s at dt 0.01 is 7 ticks.
        assert_eq!(lag_ticks(0.06, 0.01), 7);
        assert_eq!(lag_ticks(0.0, 0.01), 1);
    }

    #[test]
    fn pairs_without_a_cooperative_vehicle_are_no_laws() {
        let text = "name = \"io\"\n[sim]\ndt = 0.01\nduration = 3.0\n[[vehicles]]\nid = 0\nstart = [0.0, 20.0]\ngoal = [10.0, 20.0]\n[[obstacles]]\ncenter = [5.0, 0.0]\nradius = 0.5\n[[intruders]]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[[intruders]]\nstart = [10.0, 0.0]\ngoal = [0.0, 0.0]\n";
        let s = parse(text);
        let pairs = NominalPairs::fly(&s, &[1, 5]).unwrap();
        let ids: Vec<u32> = s.intruders.iter().map(|t| t.id).collect();
        assert_eq!(pairs.verdict(Pair(ids[0], Other::Vehicle(ids[1])), 1), Verdict::IntruderIntruder);
        assert_eq!(pairs.verdict(Pair(ids[0], Other::Obstacle(0)), 1), Verdict::IntruderObstacle);
    }
}
