//! Which losses of separation a law answers for (docs/MODEL.md §14): every
//! case is labelled from the physical limit (crate::model::feasibility) at the moment
//! a law could first act, and only the losses of pairs with a cooperative
//! vehicle in cases recoverable from detection count against the law.
//!
//! The moment a law could first act on a pair is the first tick at which
//! the pair is within `R_d` (centre distance; an obstacle's surface), on the
//! tracks the vehicles fly without avoidance (policy `none`, perfect link):
//! until then nothing is heard. From that state the limit asks whether a
//! full-rate turn at once keeps `R_s` ([`crate::model::feasibility::keeps_separation`],
//! every turn sense; both turn when both are cooperative, only the
//! cooperative one otherwise, an obstacle stands still). The pair is
//! recoverable from detection when some sense does; recoverable only from
//! farther out when not, but it was from the first state of the run; not
//! recoverable when not even that. A case takes its worst pair. The label is
//! pairwise: it does not see a third vehicle that blocks the escape.

use crate::engine::flight::Flight;

use crate::engine::virtual_fleet::InProcessError;
use crate::model::dynamics::Kinematics;
use crate::model::feasibility::{combinations, keeps_separation};
use crate::model::scenario::{Override, Scenario};
use crate::proto::to_world::StateReport;
use std::collections::BTreeMap;

/// The label of a pair or a case, best first (a case takes the largest of its pairs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Recoverable {
    /// A full-rate turn from the first state within `R_d` keeps `R_s`.
    FromDetection,
    /// Not from `R_d`, but from where the pair started: the law would have to act beyond detection.
    OnlyFromFarther,
    /// Not even from the start of the run.
    Not,
}

impl Recoverable {
    pub fn as_str(self) -> &'static str {
        match self {
            Recoverable::FromDetection => "from detection",
            Recoverable::OnlyFromFarther => "only from farther out",
            Recoverable::Not => "not recoverable",
        }
    }
}

/// Can the pair `(a, b)` keep `r_safe` (centre distance) by turning at full rate at once?
pub fn recoverable_from(a: Kinematics, b: Kinematics, both_cooperative: bool, omega_max: f64, r_safe: f64) -> bool {
    // The feasibility search's step (2e-4 R_s / v): the sampled minimum is within ~1e-8 R_s.
    let dt = 2e-4 * r_safe / a.v.max(b.v).max(f64::MIN_POSITIVE);
    combinations(both_cooperative).iter().any(|&t| keeps_separation(a, b, t, omega_max, r_safe, dt))
}

/// One party of a pair as the label sees it: its state per tick, or a fixed obstacle.
#[derive(Debug, Clone, Copy)]
enum Party {
    Vehicle(u32),
    Obstacle { at: Kinematics, radius: f64 },
}

/// The label of one pair from its tracks: `first` is a cooperative vehicle.
fn label_pair(
    first: &[(u64, Kinematics)],
    other: &dyn Fn(u64) -> Option<(Kinematics, f64, bool)>,
    omega_max: f64,
    r_safe: f64,
    r_detect: f64,
) -> Recoverable {
    let mut start = None;
    for &(tick, a) in first {
        let Some((b, radius, coop)) = other(tick) else { continue };
        let ok = |a: Kinematics, b: Kinematics| recoverable_from(a, b, coop, omega_max, r_safe + radius);
        let (a0, b0) = *start.get_or_insert((a, b));
        if (a.position() - b.position()).norm() - radius < r_detect {
            return if ok(a, b) {
                Recoverable::FromDetection
            } else if ok(a0, b0) {
                Recoverable::OnlyFromFarther
            } else {
                Recoverable::Not
            };
        }
    }
    // Never within detection: nothing to recover from.
    Recoverable::FromDetection
}

/// The tracks of a run, per vehicle: `(tick, state)` in tick order.
pub(crate) fn tracks(rows: &[StateReport]) -> BTreeMap<u32, Vec<(u64, Kinematics)>> {
    let mut out: BTreeMap<u32, Vec<(u64, Kinematics)>> = BTreeMap::new();
    for r in rows {
        out.entry(r.id).or_default().push((r.tick, r.kin));
    }
    out
}

/// Labels every pair with a cooperative vehicle from the tracks `rows` of a
/// run without avoidance, keyed by the pair's name (`"0-1"`, `"0-obstacle2"`),
/// for a law that first acts at distance `r_act` (`R_d` for a law acting on
/// detection; the paper's acts at `R_c^i`).
pub fn label_pairs(scenario: &Scenario, rows: &[StateReport], r_act: f64) -> BTreeMap<String, Recoverable> {
    let p = &scenario.params;
    let tracks = tracks(rows);
    let at = |id: u32, tick: u64| -> Option<Kinematics> {
        let t = tracks.get(&id)?;
        t.binary_search_by_key(&tick, |x| x.0).ok().map(|i| t[i].1)
    };
    let mut out = BTreeMap::new();
    let ids: Vec<u32> = tracks.keys().copied().collect();
    for (i, &a) in ids.iter().enumerate() {
        let a_coop = !scenario.is_intruder(a);
        let mut parties: Vec<(String, Party)> =
            ids[i + 1..].iter().map(|&b| (format!("{a}-{b}"), Party::Vehicle(b))).collect();
        for (k, o) in scenario.obstacles.iter().enumerate() {
            let at = Kinematics { x: o.center[0], y: o.center[1], psi: 0.0, v: 0.0 };
            parties.push((format!("{a}-obstacle{k}"), Party::Obstacle { at, radius: o.radius }));
        }
        for (name, party) in parties {
            // The cooperative vehicle of the pair goes first: it is the one that turns.
            let (first, other): (u32, Party) = match party {
                Party::Vehicle(b) if !a_coop && !scenario.is_intruder(b) => (b, Party::Vehicle(a)),
                _ => (a, party),
            };
            let first_coop = !scenario.is_intruder(first);
            if !first_coop {
                continue;
            }
            let lookup = |tick: u64| match other {
                Party::Vehicle(b) => at(b, tick).map(|k| (k, 0.0, !scenario.is_intruder(b))),
                Party::Obstacle { at, radius } => Some((at, radius, false)),
            };
            out.insert(name, label_pair(&tracks[&first], &lookup, p.omega_max, p.r_safe, r_act));
        }
    }
    out
}

/// Why a case could not be labelled.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ClassifyError {
    #[error("flying the case without avoidance: {0}")]
    Fly(#[from] InProcessError),
    #[error("making the case fly without avoidance: {0}")]
    Scenario(#[from] crate::model::scenario::ScenarioError),
}

/// The label of a case: its worst pair, from a run without avoidance over a perfect link.
pub fn classify(scenario: &Scenario) -> Result<Recoverable, ClassifyError> {
    classify_from(scenario, scenario.params.r_detect)
}

/// The label of a case for a law that first acts at distance `r_act`.
pub fn classify_from(scenario: &Scenario, r_act: f64) -> Result<Recoverable, ClassifyError> {
    let nominal = scenario.with(&[Override::set("params.policy", "none"), Override::set("link.delay", 0.0)])?;
    let core = Flight::new(&nominal).in_process()?;
    Ok(label_pairs(&nominal, core.rows(), r_act).into_values().max().unwrap_or(Recoverable::FromDetection))
}

/// The losses of a run that count against the law: its cooperative pairs'
/// entries into `d < R_s` when the case is recoverable from detection, else none.
pub fn attributable_los(label: Recoverable, cooperative_los_events: u32) -> u32 {
    if label == Recoverable::FromDetection {
        cooperative_los_events
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::feasibility::{collision_course, head_on_cooperative_limit};
    use std::f64::consts::PI;

    fn head_on(d: f64) -> Scenario {
        let text = format!(
            "name = \"h\"\n[sim]\ndt = 0.01\nduration = 3.0\n[[vehicles]]\nid = 0\nstart = [{:?}, 0.0]\ngoal = [10.0, 0.0]\n[[vehicles]]\nid = 1\nstart = [{:?}, 0.0]\ngoal = [-10.0, 0.0]\n",
            -d / 2.0,
            d / 2.0
        );
        Scenario::parse(&text, &[]).unwrap().0
    }

    #[test]
    fn the_label_follows_the_head_on_limit() {
        let limit = head_on_cooperative_limit(5.0, 5.0, 1.0);
        let (a, b) = collision_course(5.0, PI, limit + 0.01);
        assert!(recoverable_from(a, b, true, 5.0, 1.0));
        let (a, b) = collision_course(5.0, PI, limit - 0.01);
        assert!(!recoverable_from(a, b, true, 5.0, 1.0));
        // One turning alone needs more room than both.
        let (a, b) = collision_course(5.0, PI, limit + 0.01);
        assert!(!recoverable_from(a, b, false, 5.0, 1.0));
    }

    #[test]
    fn a_head_on_case_started_inside_the_limit_is_not_recoverable() {
        // Started 2 m apart, inside sqrt(5) = 2.236 m.
        assert_eq!(classify(&head_on(2.0)).unwrap(), Recoverable::Not);
        // Started far out, it is first heard at R_d = 3 > 2.236: recoverable from detection.
        assert_eq!(classify(&head_on(10.0)).unwrap(), Recoverable::FromDetection);
        // With R_d below the limit it is recoverable only from farther out.
        let s =
            head_on(10.0).with(&Override::all(&["params.r_detect=2.1", "params.r_conflict_out=2.0"]).unwrap()).unwrap();
        assert_eq!(classify(&s).unwrap(), Recoverable::OnlyFromFarther);
        // Acting only at the paper's R_c^i = 1.5 m, below the limit, it is not recoverable from there.
        assert_eq!(classify_from(&head_on(10.0), 1.5).unwrap(), Recoverable::OnlyFromFarther);
    }

    #[test]
    fn an_intruder_meeting_an_obstacle_is_not_labelled_and_not_attributed() {
        // The cooperative vehicle far from both; the intruder flies straight through the obstacle.
        let text = "name = \"io\"\n[sim]\ndt = 0.01\nduration = 3.0\n[[vehicles]]\nid = 0\nstart = [0.0, 20.0]\ngoal = [10.0, 20.0]\n[[obstacles]]\ncenter = [5.0, 0.0]\nradius = 0.5\n[[intruders]]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n";
        let s = Scenario::parse(text, &Override::all(&["params.policy=cone"]).unwrap()).unwrap().0;
        let core = Flight::new(&s).in_process().unwrap();
        let m = core.metrics();
        assert!(m.los_events >= 1, "the intruder meets the obstacle");
        assert_eq!(m.cooperative_los_events, 0);
        let label = classify(&s).unwrap();
        assert_eq!(label, Recoverable::FromDetection);
        assert_eq!(attributable_los(label, m.cooperative_los_events), 0);
        // The labelled pairs are those of the cooperative vehicle only.
        let nominal = s.with(&[Override::set("params.policy", "none")]).unwrap();
        let pairs = label_pairs(&nominal, Flight::new(&nominal).in_process().unwrap().rows(), 3.0);
        assert!(pairs.keys().all(|k| k.starts_with("0-")), "{pairs:?}");
    }
}
