//! Delay compensation on the policy suite's head-on and crossing cases (issue 5):
//! with 50 ms of link delay, extrapolating neighbours along their reported
//! turn rate reduces loss of separation.

use std::path::PathBuf;
use uavca_common::model::params::PolicyName;
use uavca_common::score::attribution::NominalPairs;
use uavca_common::score::classify::{classify, Recoverable};
use uavca_world::lab::bench_policies::cases::{suite, Case};
use uavca_world::lab::bench_policies::runs::fly;

fn totals(policy: PolicyName, compensate: bool) -> (u32, u32) {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let cases = suite(&repo, false).unwrap();
    let mut los = 0;
    let mut collisions = 0;
    // The cases a law can answer for: recoverable from detection (not the head-on started inside the limit).
    let recoverable = |c: &&Case| classify(&c.scenario).unwrap() == Recoverable::FromDetection;
    for c in cases.iter().filter(|c| c.group == "head-on" || c.group == "crossing").filter(recoverable) {
        let pairs = NominalPairs::fly(&c.scenario, &[6]).unwrap();
        let s = fly(c, &pairs, policy, 0.05, compensate).unwrap().summary;
        los += s.los_events;
        collisions += s.collisions;
    }
    (los, collisions)
}

#[test]
fn compensation_reduces_loss_of_separation_at_50_ms() {
    // Measured (RESULTS.md): orca 7 -> 4 LoS; the paper's law loses
    // separation in these cases even without delay (it acts inside R_c_in,
    // below the feasibility limit), so its LoS count cannot fall, but
    // compensation removes its collisions (3 -> 0). `cone` extrapolates the
    // stamped states itself, so it keeps R_s at 50 ms either way.
    let (off, _) = totals(PolicyName::Orca, false);
    let (on, _) = totals(PolicyName::Orca, true);
    assert!(on < off, "orca: LoS {off} without compensation, {on} with");
    assert_eq!((totals(PolicyName::Cone, false).0, totals(PolicyName::Cone, true).0), (0, 0));
    let (los_off, coll_off) = totals(PolicyName::Paper, false);
    let (los_on, coll_on) = totals(PolicyName::Paper, true);
    assert!(los_on <= los_off, "paper LoS {los_off} -> {los_on}");
    assert!(coll_on < coll_off, "paper collisions {coll_off} -> {coll_on}");
}
