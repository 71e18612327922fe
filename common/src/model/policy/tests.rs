//! Policy properties: (28)'s `u_i + u_j = pi/2`, (31)'s weights, symmetry of decisions.

use super::paper::influence_weights;
use super::*;
use crate::model::dynamics::Kinematics;
use crate::model::geometry::wrap_angle;
use crate::model::geometry::Vec2;
use crate::model::modes::Mode;
use crate::model::modes::Other;
use crate::model::params::Params;
use crate::model::params::{GammaReference, Influence};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn kin(x: f64, y: f64, psi: f64) -> Kinematics {
    Kinematics { x, y, psi, v: 5.0 }
}

/// Decides for `me` against the single neighbour `other` from an empty memory.
fn first_decision(id: u32, me: Kinematics, other_id: u32, other: Kinematics, params: &Params) -> (Decision, Memory) {
    let neighbours = [Neighbour::current(other_id, other, true)];
    let s = Situation {
        id,
        t: 0.0,
        own: me,
        target: Vec2::new(100.0, 100.0),
        neighbours: &neighbours,
        obstacles: &[],
        params,
    };
    let mut m = Memory::default();
    let d = policy_for(PolicyName::Paper).decide(&s, &mut m);
    (d, m)
}

proptest! {
    /// (28): the two latched turns of a cooperative pair add up to pi/2 (mod 2pi).
    #[test]
    fn cooperative_turns_sum_to_quarter_turn(
        xj in -1.4..1.4f64, yj in -1.4..1.4f64, psi_i in -PI..PI, psi_j in -PI..PI, literal in any::<bool>(),
    ) {
        let params = Params {
            gamma_reference: if literal { GammaReference::Literal } else { GammaReference::LineOfSight },
            ..Params::default()
        };
        let (a, b) = (kin(0.0, 0.0, psi_i), kin(xj, yj, psi_j));
        let d = (xj * xj + yj * yj).sqrt();
        prop_assume!(d > 1e-3);
        let (da, ma) = first_decision(3, a, 7, b, &params);
        let (db, mb) = first_decision(7, b, 3, a, &params);
        // Both or neither enter danger: the clear test is symmetric.
        prop_assert_eq!(da.mode, db.mode);
        if da.mode == Mode::Danger {
            let ui = wrap_angle(ma.pairs[&Other::Vehicle(7)].target_heading - psi_i);
            let uj = wrap_angle(mb.pairs[&Other::Vehicle(3)].target_heading - psi_j);
            prop_assert!(wrap_angle(ui + uj - FRAC_PI_2).abs() < 1e-9, "ui {ui} uj {uj}");
        }
    }

    #[test]
    fn normalised_weights_sum_to_one(ds in proptest::collection::vec(0.0..3.0f64, 1..12)) {
        let w = influence_weights(&ds, &Params::default());
        let sum: f64 = w.iter().sum();
        prop_assert!((sum - 1.0).abs() < 1e-12, "{w:?}");
        prop_assert!(w.iter().all(|x| (0.0..=1.0).contains(x)));
        let lit = influence_weights(&ds, &Params { influence: Influence::Literal, ..Params::default() });
        prop_assert!(lit.iter().all(|x| (0.0..=1.0).contains(x)));
    }
}

#[test]
fn influence_coefficient_matches_30() {
    let p = Params { influence: Influence::Literal, ..Params::default() };
    let w = influence_weights(&[0.5, 1.0, 1.35, 1.7, 2.0], &p);
    assert_eq!(w[0], 1.0);
    assert_eq!(w[1], 1.0);
    assert!((w[2] - 0.25).abs() < 1e-12, "{w:?}");
    assert_eq!(w[3], 0.0);
    assert_eq!(w[4], 0.0);
}

#[test]
fn head_on_pair_turns_as_23_says() {
    // Head on at 1.4 m: gamma = 0, so u = pi/4 for both (rho * 0), a left turn each.
    let p = Params::default();
    let (d, m) = first_decision(0, kin(0.0, 0.0, 0.0), 1, kin(1.4, 0.0, PI), &p);
    assert_eq!(d.mode, Mode::Danger);
    assert!((m.pairs[&Other::Vehicle(1)].target_heading - PI / 4.0).abs() < 1e-12);
    assert_eq!(d.command.omega, p.omega_max, "full left turn toward pi/4 at K_psi = 10");
    // Outside R_c_in: mission law, safe.
    let (d, m) = first_decision(0, kin(0.0, 0.0, 0.0), 1, kin(1.6, 0.0, PI), &p);
    assert_eq!(d.mode, Mode::Safe);
    assert!(m.pairs.is_empty());
}

#[test]
fn clear_pair_inside_conflict_radius_stays_safe() {
    // Parallel, same heading, 1.2 m apart: W = 0, never closer: Remark 2.
    let (d, _) = first_decision(0, kin(0.0, 0.0, 0.0), 1, kin(0.0, 1.2, 0.0), &Params::default());
    assert_eq!(d.mode, Mode::Safe);
}

#[test]
fn forgetting_a_neighbour_drops_its_pair() {
    let p = Params::default();
    let (_, mut m) = first_decision(0, kin(0.0, 0.0, 0.0), 1, kin(1.4, 0.0, PI), &p);
    let s = Situation {
        id: 0,
        t: 0.0,
        own: kin(0.0, 0.0, 0.0),
        target: Vec2::new(9.0, 0.0),
        neighbours: &[],
        obstacles: &[],
        params: &p,
    };
    let d = policy_for(PolicyName::Paper).decide(&s, &mut m);
    assert_eq!(d.mode, Mode::Safe);
    assert!(m.pairs.is_empty());
    assert_eq!(d.events.len(), 1);
    assert!(matches!(d.events[0].kind, crate::model::policy::decision::PairEventKind::Forgotten));
}
